<!-- Cross-check scene 1: every BSDF (diffuse, roughconductor beckmann and anisotropic ggx,
     conductor, plastic, roughplastic, blendbsdf with a texture weight, twosided) and the checkerboard
     texture, a rectangle area light and a point light. Rendered by Mitsuba 3 and ocv with `direct`; see
     crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, 2.2, 5" target="0, 0.4, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="floor">
        <texture type="checkerboard" name="reflectance">
            <rgb name="color0" value="0.8, 0.8, 0.7"/>
            <rgb name="color1" value="0.1, 0.2, 0.4"/>
            <transform name="to_uv"><scale x="6" y="6"/></transform>
        </texture>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <ref id="floor"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1.3" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <float name="alpha" value="0.2"/>
            <rgb name="eta" value="0.2, 0.45, 1.45"/>
            <rgb name="k" value="3.6, 2.4, 1.8"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="distribution" value="ggx"/>
            <float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/>
            <rgb name="specular_reflectance" value="0.9, 0.6, 0.3"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="1.3" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="conductor">
            <string name="material" value="Cu"/>
        </bsdf>
    </shape>
    <shape type="disk">
        <transform name="to_world"><scale value="0.4"/><rotate y="1" angle="30"/><translate x="0.6" y="0.6" z="-1.2"/></transform>
        <bsdf type="twosided">
            <bsdf type="roughplastic">
                <string name="distribution" value="ggx"/><float name="alpha" value="0.15"/>
                <rgb name="diffuse_reflectance" value="0.2, 0.7, 0.3"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.7" y="0.35" z="1.1"/><float name="radius" value="0.35"/>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.1, 0.27, 0.36"/>
            <string name="int_ior" value="bk7"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.7" y="0.35" z="1.1"/><float name="radius" value="0.35"/>
        <bsdf type="blendbsdf">
            <texture type="checkerboard" name="weight">
                <rgb name="color0" value="0.2"/><rgb name="color1" value="0.9"/>
                <transform name="to_uv"><scale x="4" y="2"/></transform>
            </texture>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.2, 0.2"/></bsdf>
            <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.25"/></bsdf>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.2" y="0.5" z="1"/><rotate x="1" angle="110"/><translate y="3" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="6, 5.5, 4.5"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="-2" y="1.5" z="2"/>
        <rgb name="intensity" value="1.5, 2, 4"/>
    </emitter>
</scene>
