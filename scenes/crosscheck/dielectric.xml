<!-- Cross-check scene 5: glass (dielectric and roughdielectric, Mitsuba 3's plugins). A solid glass
     sphere (bk7 by name), a glass cube with a numeric IOR and a tint, and a one-sided
     water surface (ext_ior by name) over a checkered floor, lit by an area light and a
     point light: refraction with total internal reflection inside the sphere and the
     cube, reflections of the light in every interface, and the interfaces block shadow
     rays (as in Mitsuba's direct and path); a frosted GGX sphere and a rough Beckmann
     pane with a checkered (textured) roughness that lights are sampled through. Rendered by Mitsuba 3 and ocv with `direct`,
     `path` and `dms`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0.2, 1.6, 4.2" target="0, 0.5, 0" up="0, 1, 0"/></transform>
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
                <rgb name="color0" value="0.75, 0.7, 0.6"/>
                <rgb name="color1" value="0.1, 0.2, 0.4"/>
                <transform name="to_uv"><scale x="10" y="10"/></transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.7" y="0.5" z="0.2"/><float name="radius" value="0.5"/>
        <bsdf type="dielectric"><string name="int_ior" value="bk7"/></bsdf>
    </shape>
    <!-- The cube floats 1 cm above the floor. Resting on it (y = 0.35), its bottom face was
         coplanar with the floor, and which of the two a ray inside the glass hits first is
         decided by rounding: through the cube's front face Mitsuba 3 (f32) showed the floor
         and ocv (f64) the glass-air face, a band of pixels 13 sigma apart that failed this
         test on one machine and passed on others. Coplanar faces have no defined answer in
         either renderer, so the cross-check does not test them. -->
    <shape type="cube">
        <transform name="to_world"><scale value="0.35"/><rotate y="1" angle="30"/><translate x="0.8" y="0.36" z="0.4"/></transform>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.8"/>
            <rgb name="specular_transmittance" value="0.95, 0.8, 0.6"/>
        </bsdf>
    </shape>
    <!-- A water surface seen from above, the floor's far half under it. -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="0.6" z="1"/><rotate x="1" angle="-90"/><translate y="0.15" z="-1.2"/></transform>
        <bsdf type="dielectric">
            <string name="int_ior" value="water"/>
            <string name="ext_ior" value="air"/>
        </bsdf>
    </shape>
    <!-- Rough glass (roughdielectric): a frosted GGX sphere and a Beckmann pane whose
         roughness is a checkerboard texture. -->
    <shape type="sphere">
        <point name="center" x="0.05" y="0.3" z="1.0"/><float name="radius" value="0.3"/>
        <bsdf type="roughdielectric">
            <string name="distribution" value="ggx"/><float name="alpha" value="0.25"/>
            <string name="int_ior" value="bk7"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.4" y="0.35" z="1"/><rotate y="1" angle="-25"/><translate x="-0.2" y="0.9" z="-0.4"/></transform>
        <bsdf type="roughdielectric">
            <texture type="checkerboard" name="alpha">
                <float name="color0" value="0.03"/><float name="color1" value="0.3"/>
                <transform name="to_uv"><scale x="3" y="2"/></transform>
            </texture>
            <float name="int_ior" value="1.33"/>
            <rgb name="specular_transmittance" value="0.8, 0.9, 1.0"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="0.6" z="1"/><rotate x="1" angle="60"/><translate x="0.2" y="2.6" z="-0.8"/></transform>
        <emitter type="area"><rgb name="radiance" value="5, 4.5, 4"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="1.5" y="2.0" z="1.5"/>
        <rgb name="intensity" value="3, 3, 3.5"/>
    </emitter>
</scene>
