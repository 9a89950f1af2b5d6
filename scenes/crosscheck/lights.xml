<!-- Cross-check scene 3: five lights of different sizes and shapes (disk, cube, small
     sphere, flipped rectangle, and a large dim rectangle), heavy occlusion by a wall with a
     gap, diffuse and glossy surfaces. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 3, 5.5" target="0, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="box"/></film>
    </sensor>
    <bsdf type="twosided" id="white"><bsdf type="diffuse"><rgb name="reflectance" value="0.75"/></bsdf></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="1.2" y="0.8" z="0.05"/><translate x="-0.9" y="0.8" z="0.3"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="1.2" y="0.8" z="0.05"/><translate x="1.7" y="0.8" z="0.3"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.3" y="0.45" z="1.4"/><float name="radius" value="0.45"/>
        <bsdf type="roughconductor"><float name="alpha" value="0.3"/></bsdf>
    </shape>
    <shape type="disk">
        <transform name="to_world"><scale value="0.5"/><rotate x="1" angle="90"/><translate x="-1.5" y="2.5" z="-1"/></transform>
        <emitter type="area"><rgb name="radiance" value="8, 7, 6"/></emitter>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.15"/><rotate x="1" y="1" angle="40"/><translate x="1.2" y="1.8" z="-1.2"/></transform>
        <emitter type="area"><rgb name="radiance" value="2, 6, 3"/></emitter>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.3" y="1.2" z="-1.5"/><float name="radius" value="0.08"/>
        <emitter type="area"><rgb name="radiance" value="40, 30, 60"/></emitter>
    </shape>
    <shape type="rectangle">
        <boolean name="flip_normals" value="true"/>
        <transform name="to_world"><scale x="0.6" y="0.3" z="1"/><rotate x="1" angle="-90"/><translate x="1.5" y="3" z="1"/></transform>
        <emitter type="area"><rgb name="radiance" value="5, 4, 3"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="4" y="1.5" z="1"/><translate y="1.5" z="-3"/></transform>
        <emitter type="area"><rgb name="radiance" value="0.3, 0.3, 0.4"/></emitter>
    </shape>
</scene>
