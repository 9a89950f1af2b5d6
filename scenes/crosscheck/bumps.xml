<!-- Cross-check scene 6: bump and normal maps (Mitsuba 3's bumpmap and normalmap, with
     their defaults: invalid normals flipped, the shadowing term on). A bump-mapped
     checkered floor (a tiled sine height field), a normal-mapped rough plastic sphere
     (the map's x follows the sphere's dp/du), a bump-mapped diffuse sphere (the sphere's
     dp/du, dp/dv lengths), a normal-mapped rough metal on a curved mesh with texture
     coordinates and vertex normals, and a normal-mapped smooth mirror (Dirac lobes seen
     through the perturbed frame), lit by an area light and a point light. Inputs from
     tools/gen_bumpmaps.py. Rendered by Mitsuba 3 and ocv with `direct`, `path` and `dms`;
     see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0.3, 2.2, 4.0" target="0, 0.45, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <texture type="bitmap" id="normals">
        <string name="filename" value="normals.png"/><boolean name="raw" value="true"/>
    </texture>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="bumpmap">
            <texture type="bitmap">
                <string name="filename" value="heights.png"/><boolean name="raw" value="true"/>
                <transform name="to_uv"><scale x="4" y="4"/></transform>
            </texture>
            <float name="scale" value="0.06"/>
            <bsdf type="diffuse">
                <texture type="checkerboard" name="reflectance">
                    <rgb name="color0" value="0.75, 0.7, 0.6"/>
                    <rgb name="color1" value="0.2, 0.3, 0.5"/>
                    <transform name="to_uv"><scale x="6" y="6"/></transform>
                </texture>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.9" y="0.55" z="0.3"/><float name="radius" value="0.55"/>
        <bsdf type="normalmap">
            <ref name="normalmap" id="normals"/>
            <bsdf type="roughplastic">
                <rgb name="diffuse_reflectance" value="0.7, 0.3, 0.2"/>
                <float name="alpha" value="0.15"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.35" y="0.35" z="1.1"/><float name="radius" value="0.35"/>
        <bsdf type="bumpmap">
            <texture type="bitmap">
                <string name="filename" value="heights.png"/><boolean name="raw" value="true"/>
            </texture>
            <float name="scale" value="0.04"/>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.7, 0.4"/></bsdf>
        </bsdf>
    </shape>
    <shape type="obj">
        <string name="filename" value="bumpgrid.obj"/>
        <transform name="to_world"><scale value="0.6"/><rotate y="1" angle="-20"/><translate x="0.8" y="0.75" z="-0.6"/></transform>
        <bsdf type="normalmap">
            <ref name="normalmap" id="normals"/>
            <bsdf type="roughconductor">
                <string name="material" value="Au"/>
                <string name="distribution" value="ggx"/><float name="alpha" value="0.2"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.45" y="0.3" z="1"/><rotate y="1" angle="35"/><translate x="-0.3" y="0.55" z="-1.0"/></transform>
        <bsdf type="normalmap">
            <ref name="normalmap" id="normals"/>
            <bsdf type="conductor"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="0.6" z="1"/><rotate x="1" angle="60"/><translate x="0.2" y="2.8" z="-0.6"/></transform>
        <emitter type="area"><rgb name="radiance" value="5, 4.5, 4"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="2.0" y="1.6" z="2.0"/>
        <rgb name="intensity" value="4, 4, 4.5"/>
    </emitter>
</scene>
