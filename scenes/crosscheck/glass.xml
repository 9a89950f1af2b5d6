<!-- Cross-check scene 4: thin glass (thindielectric, Mitsuba 3's plugin). A clear pane
     (named IORs) and a tinted, angled pane in front of an area light and a lit sphere:
     the light and the sphere are seen through the panes (straight transmission), the
     floor and the light are reflected in them, and the panes block shadow rays. Rendered
     by Mitsuba 3 and ocv with `direct` and `dms`; see crates/ocv-render/tests/mitsuba.rs.
     Box filter: with the Gaussian, the bright light's edges against the black background
     differ by up to ~5% per edge pixel between the two renderers (seen with and without
     the panes, a filter-level difference this scene exposes; left for a later issue). -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0.3, 1.2, 4" target="0, 0.6, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.7, 0.7, 0.6"/>
                <rgb name="color1" value="0.15, 0.2, 0.35"/>
                <transform name="to_uv"><scale x="8" y="8"/></transform>
            </texture>
        </bsdf>
    </shape>
    <!-- A clear pane facing the camera. -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.8" y="0.6" z="1"/><translate x="-0.5" y="0.7" z="0.8"/></transform>
        <bsdf type="thindielectric">
            <string name="int_ior" value="bk7"/>
            <string name="ext_ior" value="air"/>
        </bsdf>
    </shape>
    <!-- A tinted pane turned 40 degrees, with a numeric IOR. -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.6" y="0.6" z="1"/><rotate y="1" angle="40"/><translate x="0.9" y="0.7" z="0.6"/></transform>
        <bsdf type="thindielectric">
            <float name="int_ior" value="1.7"/>
            <rgb name="specular_transmittance" value="0.9, 0.5, 0.3"/>
            <rgb name="specular_reflectance" value="0.8, 0.9, 1.0"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.6" y="0.4" z="-0.6"/><float name="radius" value="0.4"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.3, 0.2"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.4" y="0.5" z="1"/><translate x="0.4" y="1.0" z="-1.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="4, 3.6, 3"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="-0.3" y="2.0" z="-1.0"/>
        <rgb name="intensity" value="3, 3, 3"/>
    </emitter>
</scene>
