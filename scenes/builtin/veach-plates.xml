<!-- Veach's multiple-importance test scene, after his thesis (fig. 9.2): four glossy
     plates of decreasing roughness under four spherical lights of increasing size and
     equal power. BSDF sampling wins on the sharp plates with the large lights, light
     sampling on the rough plates with the small lights; a mixture must handle both. -->
<scene version="3.0.0">
    <default name="spp" value="4"/>
    <default name="spe" value="64"/>
    <default name="estimator" value="ocv"/>
    <default name="width" value="96"/>
    <default name="height" value="64"/>
    <integrator type="dms">
        <string name="estimator" value="$estimator"/>
        <integer name="spe" value="$spe"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="38"/>
        <transform name="to_world"><lookat origin="0, 2, 15" target="0, -2, 2.5" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$width"/><integer name="height" value="$height"/><rfilter type="box"/></film>
    </sensor>
    <bsdf type="diffuse" id="wall"><rgb name="reflectance" value="0.2"/></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="20"/><rotate x="1" angle="-90"/><translate y="-4.5"/></transform>
        <ref id="wall"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="20"/><translate z="-6"/></transform>
        <ref id="wall"/>
    </shape>
    <!-- Plates, rotated to reflect the lights towards the camera. -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="4" y="0.9" z="1"/><rotate x="1" angle="-87"/><translate y="-3.8" z="4.6"/></transform>
        <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="4" y="0.9" z="1"/><rotate x="1" angle="-80.7"/><translate y="-2.9" z="2.4"/></transform>
        <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.12"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="4" y="0.9" z="1"/><rotate x="1" angle="-75.1"/><translate y="-1.9" z="0.6"/></transform>
        <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.05"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="4" y="0.9" z="1"/><rotate x="1" angle="-70.8"/><translate y="-0.7" z="-0.8"/></transform>
        <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.015"/></bsdf>
    </shape>
    <!-- Lights of radius 0.03, 0.1, 0.3, 0.9 and equal power. -->
    <shape type="sphere"><point name="center" x="-3.75" y="1.2" z="-2.5"/><float name="radius" value="0.03"/>
        <emitter type="area"><rgb name="radiance" value="900"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-1.25" y="1.2" z="-2.5"/><float name="radius" value="0.1"/>
        <emitter type="area"><rgb name="radiance" value="81"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.25" y="1.2" z="-2.5"/><float name="radius" value="0.3"/>
        <emitter type="area"><rgb name="radiance" value="9"/></emitter></shape>
    <shape type="sphere"><point name="center" x="3.75" y="1.2" z="-2.5"/><float name="radius" value="0.9"/>
        <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
</scene>
