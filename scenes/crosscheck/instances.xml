<!-- Cross-check scene 8: Mitsuba 3's shapegroup and instance. A group of a mesh (the
     crosscheck icosphere), an analytic sphere and a rectangle, each with its own
     to_world and a BSDF (one by reference), placed four times by instances with
     rotations, a uniform scale and translations (the instance's transform applied
     after each member's own); the group itself is not rendered. Rendered by Mitsuba 3 and
     ocv with `direct` and `path`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 2.5, 5" target="0, 0.4, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <bsdf type="roughplastic" id="shiny">
        <rgb name="diffuse_reflectance" value="0.2, 0.3, 0.7"/><float name="alpha" value="0.1"/>
    </bsdf>
    <shape type="shapegroup" id="trio">
        <shape type="obj">
            <string name="filename" value="icosphere.obj"/>
            <transform name="to_world"><scale value="0.35"/><translate y="0.35"/></transform>
            <ref id="shiny"/>
        </shape>
        <shape type="sphere">
            <transform name="to_world"><scale value="0.2"/><translate x="0.55" y="0.2"/></transform>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.4, 0.1"/></bsdf>
        </shape>
        <shape type="rectangle">
            <transform name="to_world"><scale x="0.3" y="0.45" z="1"/><translate x="-0.5" y="0.45"/></transform>
            <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.7, 0.3"/></bsdf></bsdf>
        </shape>
    </shape>
    <shape type="instance"><ref id="trio"/></shape>
    <shape type="instance"><ref id="trio"/>
        <transform name="to_world"><rotate y="1" angle="60"/><translate x="-1.6" z="-0.8"/></transform>
    </shape>
    <shape type="instance"><ref id="trio"/>
        <transform name="to_world"><scale value="1.25"/><rotate y="1" angle="-40"/><translate x="1.5" z="-0.6"/></transform>
    </shape>
    <shape type="instance"><ref id="trio"/>
        <transform name="to_world"><rotate x="1" angle="15"/><translate x="0.2" y="0.05" z="1.4"/></transform>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.6"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="0.6" z="1"/><rotate x="1" angle="60"/><translate y="3" z="-0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="5, 4.5, 4"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="-2" y="2" z="2"/>
        <rgb name="intensity" value="3, 3, 3.5"/>
    </emitter>
</scene>
