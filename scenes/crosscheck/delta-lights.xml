<!-- Cross-check scene 6: Dirac lights beyond `point` (Mitsuba 3's plugins): a
     directional light (the sun without its disk) through a gap in a wall, a spot light
     with a soft edge (beam_width < cutoff_angle) on a diffuse floor and a glossy sphere,
     a second spot projecting a checkerboard texture, and one dim area light so that
     `dms` has a mixture. Rendered by Mitsuba 3 and ocv with `direct`, `path` and `dms`;
     see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 3, 5" target="0, 0.4, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="box"/></film>
    </sensor>
    <bsdf type="twosided" id="white"><bsdf type="diffuse"><rgb name="reflectance" value="0.7"/></bsdf></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <ref id="white"/>
    </shape>
    <!-- A wall with a gap: the sun's shadow with a lit stripe. -->
    <shape type="cube">
        <transform name="to_world"><scale x="1.0" y="0.7" z="0.05"/><translate x="-1.2" y="0.7" z="-1.2"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="1.0" y="0.7" z="0.05"/><translate x="1.0" y="0.7" z="-1.2"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.6" y="0.4" z="0.8"/><float name="radius" value="0.4"/>
        <bsdf type="roughplastic"><float name="alpha" value="0.2"/><rgb name="diffuse_reflectance" value="0.6, 0.3, 0.2"/></bsdf>
    </shape>
    <emitter type="directional">
        <vector name="direction" x="0.3" y="-1" z="0.8"/>
        <rgb name="irradiance" value="1.5, 1.4, 1.2"/>
    </emitter>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="-1.2, 2.5, 1.5" target="-0.3, 0, 0.6" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="12, 10, 6"/>
        <float name="cutoff_angle" value="28"/>
        <float name="beam_width" value="15"/>
    </emitter>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="1.5, 2.2, 2" target="0.8, 0, 0" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="8"/>
        <float name="cutoff_angle" value="20"/>
        <texture type="checkerboard" name="texture">
            <rgb name="color0" value="1, 0.2, 0.1"/>
            <rgb name="color1" value="0.1, 0.4, 1"/>
            <transform name="to_uv"><scale x="4" y="4"/></transform>
        </texture>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1" z="1"/><translate y="1" z="-3"/></transform>
        <emitter type="area"><rgb name="radiance" value="0.4, 0.4, 0.5"/></emitter>
    </shape>
</scene>
