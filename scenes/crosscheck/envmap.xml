<!-- Cross-check scene 8: an environment map (envmap, Mitsuba 3's plugin): a sky with a
     small bright sun (sky.exr, tools/gen_envmap.py), turned by to_world, over a diffuse
     floor, a rough metal sphere, a plastic cube and a small area light, so that `dms`
     mixes the BSDF, the environment and an area light. Rendered by Mitsuba 3 and ocv with
     `direct`, `path` and `dms`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 1.8, 4.5" target="0, 0.4, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="box"/></film>
    </sensor>
    <emitter type="envmap">
        <string name="filename" value="sky.exr"/>
        <float name="scale" value="0.8"/>
        <transform name="to_world"><rotate y="1" angle="-60"/></transform>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.55"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.7" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.15"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.35"/><rotate y="1" angle="25"/><translate x="0.8" y="0.35" z="0.3"/></transform>
        <bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.2, 0.4, 0.7"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.4" y="0.25" z="1"/><rotate x="1" angle="90"/><translate x="0.3" y="2.0" z="0.8"/></transform>
        <emitter type="area"><rgb name="radiance" value="6, 5, 4"/></emitter>
    </shape>
</scene>
