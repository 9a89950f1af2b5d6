<!-- "Buddha" of Fan et al. 2006, Table 1: a detailed, self-occluding statue with tight
     glossy highlights, deep occlusion and soft shadows, lit by a large key light and a
     smaller fill light. The statue is `statue.ply` (procedural, tools/gen_statue.py) unless
     `statue` names another mesh in the same bounding box: `ocv paper` uses the Stanford
     bunny from ../shared/data/meshes when it is there. -->
<scene version="3.0.0">
    <default name="spp" value="4"/>
    <default name="spe" value="64"/>
    <default name="estimator" value="ocv"/>
    <default name="width" value="256"/>
    <default name="height" value="512"/>
    <default name="statue" value="statue.ply"/>
    <default name="alpha" value="0.15"/>
    <default name="key_radius" value="1"/>
    <default name="key" value="3.7, 3.5, 3.1"/>
    <default name="fill_x" value="2.2"/>
    <default name="fill_radius" value="0.3"/>
    <default name="fill" value="4, 4.4, 5.5"/>
    <integrator type="dms">
        <string name="estimator" value="$estimator"/>
        <integer name="spe" value="$spe"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="15"/>
        <transform name="to_world"><lookat origin="0.3, 1.2, 5.5" target="0, 0.8, 0" up="0, 1, 0"/></transform>
        <sampler type="stratified"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$width"/><integer name="height" value="$height"/><rfilter type="box"/></film>
    </sensor>
    <!-- The statue: mesh units × 10, base on the floor. -->
    <shape type="ply">
        <string name="filename" value="$statue"/>
        <transform name="to_world"><translate x="0.017" y="-0.033" z="0.0015"/><scale value="10"/></transform>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="$alpha"/>
            <rgb name="diffuse_reflectance" value="0.75, 0.6, 0.35"/>
        </bsdf>
    </shape>
    <!-- Floor and back wall. -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="6"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.45"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="6"/><translate z="-1.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.35, 0.38, 0.45"/></bsdf>
    </shape>
    <!-- Key light: upper left, in front (soft shadows). -->
    <shape type="sphere">
        <point name="center" x="-2" y="3" z="2"/><float name="radius" value="$key_radius"/>
        <emitter type="area"><rgb name="radiance" value="$key"/></emitter>
    </shape>
    <!-- Fill light: right, lower and dimmer. -->
    <shape type="sphere">
        <point name="center" x="$fill_x" y="1.4" z="2.4"/><float name="radius" value="$fill_radius"/>
        <emitter type="area"><rgb name="radiance" value="$fill"/></emitter>
    </shape>
</scene>
