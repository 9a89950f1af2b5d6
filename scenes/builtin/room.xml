<!-- "Room" of Fan et al. 2006, Table 1: a furnished room lit by several small lights with
     little occlusion, where MIS is already good and OCV barely wins. Five small
     spherical lamps under the ceiling; matte walls, a glossy floor, a table, a metal
     ball and a plastic box (all glossy lobes rough: no mirror images of the lamps). -->
<scene version="3.0.0">
    <default name="spp" value="5"/>
    <default name="spe" value="18"/>
    <default name="estimator" value="ocv"/>
    <default name="width" value="448"/>
    <default name="height" value="336"/>
    <integrator type="dms">
        <string name="estimator" value="$estimator"/>
        <integer name="spe" value="$spe"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="62"/>
        <transform name="to_world"><lookat origin="2.4, 1.5, 2.6" target="-0.6, 0.35, -1" up="0, 1, 0"/></transform>
        <sampler type="stratified"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$width"/><integer name="height" value="$height"/><rfilter type="box"/></film>
    </sensor>
    <bsdf type="diffuse" id="plaster"><rgb name="reflectance" value="0.7, 0.68, 0.62"/></bsdf>
    <bsdf type="diffuse" id="accent"><rgb name="reflectance" value="0.35, 0.5, 0.6"/></bsdf>
    <!-- Room 6 × 3 × 6: floor, ceiling, four walls facing inwards. -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/><float name="alpha" value="0.2"/>
            <rgb name="diffuse_reflectance" value="0.45, 0.3, 0.18"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="90"/><translate y="3"/></transform>
        <ref id="plaster"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1.5"/><translate y="1.5" z="-3"/></transform>
        <ref id="accent"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1.5"/><rotate y="1" angle="180"/><translate y="1.5" z="3"/></transform>
        <ref id="plaster"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1.5"/><rotate y="1" angle="90"/><translate x="-3" y="1.5"/></transform>
        <ref id="plaster"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1.5"/><rotate y="1" angle="-90"/><translate x="3" y="1.5"/></transform>
        <ref id="plaster"/>
    </shape>
    <!-- A table: top and four legs. -->
    <shape type="cube">
        <transform name="to_world"><scale x="0.9" y="0.04" z="0.6"/><translate x="-0.8" y="0.78" z="-1.2"/></transform>
        <bsdf type="roughplastic"><string name="distribution" value="ggx"/><float name="alpha" value="0.12"/><rgb name="diffuse_reflectance" value="0.3, 0.16, 0.08"/></bsdf>
    </shape>
    <shape type="cube"><transform name="to_world"><scale x="0.04" y="0.38" z="0.04"/><translate x="-1.6" y="0.38" z="-1.7"/></transform><ref id="plaster"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.04" y="0.38" z="0.04"/><translate x="0" y="0.38" z="-1.7"/></transform><ref id="plaster"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.04" y="0.38" z="0.04"/><translate x="-1.6" y="0.38" z="-0.7"/></transform><ref id="plaster"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.04" y="0.38" z="0.04"/><translate x="0" y="0.38" z="-0.7"/></transform><ref id="plaster"/></shape>
    <!-- A metal ball on the table and a plastic box on the floor. -->
    <shape type="sphere">
        <point name="center" x="-0.5" y="1.07" z="-1.2"/><float name="radius" value="0.25"/>
        <bsdf type="roughconductor"><string name="material" value="Cu"/><string name="distribution" value="ggx"/><float name="alpha" value="0.1"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="30"/><translate x="1.2" y="0.3" z="-1.6"/></transform>
        <bsdf type="roughplastic"><string name="distribution" value="ggx"/><float name="alpha" value="0.15"/><rgb name="diffuse_reflectance" value="0.1, 0.35, 0.15"/></bsdf>
    </shape>
    <!-- Five small lamps. -->
    <shape type="sphere"><point name="center" x="-1.2" y="2.8" z="0.9"/><float name="radius" value="0.07"/>
        <emitter type="area"><rgb name="radiance" value="400, 340, 260"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.5" y="2.6" z="-2"/><float name="radius" value="0.07"/>
        <emitter type="area"><rgb name="radiance" value="260, 320, 400"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.6" y="2.75" z="1.8"/><float name="radius" value="0.07"/>
        <emitter type="area"><rgb name="radiance" value="380, 360, 330"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-2.2" y="2.4" z="1.5"/><float name="radius" value="0.06"/>
        <emitter type="area"><rgb name="radiance" value="420, 300, 220"/></emitter></shape>
    <shape type="sphere"><point name="center" x="2" y="2.5" z="1.2"/><float name="radius" value="0.06"/>
        <emitter type="area"><rgb name="radiance" value="300, 360, 380"/></emitter></shape>
</scene>
