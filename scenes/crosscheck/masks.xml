<!-- Cross-check scene 10: Mitsuba 3's mask (opacity). A fence-like rectangle whose opacity
     is a checkerboard of 1 and 0.2 stands between the area light and the floor, a sphere
     of constant opacity 0.5 and a masked rough-metal pane are seen in front of a coloured
     wall: camera rays see through masks along their null lobe, and, as in Mitsuba's
     `direct` and `path`, shadow rays are blocked by masked surfaces (light through the
     holes arrives only along paths that pass through them). Rendered by Mitsuba 3 and
     ocv with `direct`, `path` and `dms`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0.5, 1.8, 4.2" target="0, 0.6, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.55"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="2.5" y="1.5" z="1"/><translate y="1.5" z="-1.2"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.35, 0.6"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.9" y="0.9" z="1"/><rotate x="1" angle="90"/><translate x="-0.4" y="1.6" z="0.3"/></transform>
        <bsdf type="mask">
            <texture type="checkerboard" name="opacity">
                <float name="color0" value="1"/><float name="color1" value="0.2"/>
                <transform name="to_uv"><scale x="4" y="4"/></transform>
            </texture>
            <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.5, 0.2"/></bsdf></bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.6" y="0.5" z="0.4"/><float name="radius" value="0.45"/>
        <bsdf type="mask">
            <float name="opacity" value="0.5"/>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.2, 0.2"/></bsdf>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.4" y="0.5" z="1"/><rotate y="1" angle="20"/><translate x="-0.9" y="0.5" z="0.6"/></transform>
        <bsdf type="mask">
            <texture type="checkerboard" name="opacity">
                <float name="color0" value="0.9"/><float name="color1" value="0"/>
                <transform name="to_uv"><scale x="3" y="3"/></transform>
            </texture>
            <bsdf type="roughconductor"><string name="material" value="Al"/><float name="alpha" value="0.2"/></bsdf>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.0" y="0.5" z="1"/><rotate x="1" angle="90"/><translate x="-0.3" y="2.8" z="0.3"/></transform>
        <emitter type="area"><rgb name="radiance" value="7, 6.5, 6"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="2.0" y="1.8" z="2.2"/>
        <rgb name="intensity" value="2, 2, 2.2"/>
    </emitter>
</scene>
