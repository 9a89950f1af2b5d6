<!-- "Checks" of Fan et al. 2006, Table 1: a checkerboard of differing materials (matte
     white tiles and glossy terracotta plastic tiles) lit by a large yellow and a smaller
     blue spherical light, with the large light's glossy reflection in the far tiles.
     Light sampling struggles with the glossy lobes, BSDF sampling with the small light. -->
<scene version="3.0.0">
    <default name="spp" value="4"/>
    <default name="spe" value="64"/>
    <default name="estimator" value="ocv"/>
    <default name="width" value="500"/>
    <default name="height" value="500"/>
    <integrator type="dms">
        <string name="estimator" value="$estimator"/>
        <integer name="spe" value="$spe"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, 3, 6.5" target="0, 0, 2" up="0, 1, 0"/></transform>
        <sampler type="stratified"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$width"/><integer name="height" value="$height"/><rfilter type="box"/></film>
    </sensor>
    <!-- 14 × 14 units, 7 × 7 tiles. -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="7"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="blendbsdf">
            <texture type="checkerboard" name="weight">
                <rgb name="color0" value="0"/><rgb name="color1" value="1"/>
                <transform name="to_uv"><scale value="3.5"/></transform>
            </texture>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
            <bsdf type="roughplastic">
                <string name="distribution" value="ggx"/>
                <float name="alpha" value="0.3"/>
                <rgb name="diffuse_reflectance" value="0.55, 0.25, 0.2"/>
            </bsdf>
        </bsdf>
    </shape>
    <!-- The large yellow light, behind the board, just above the top of the view. -->
    <shape type="sphere">
        <point name="center" x="0" y="2.2" z="-4.5"/><float name="radius" value="1"/>
        <emitter type="area"><rgb name="radiance" value="20, 16, 4"/></emitter>
    </shape>
    <!-- The smaller blue light, to the right. -->
    <shape type="sphere">
        <point name="center" x="3" y="1.6" z="1.5"/><float name="radius" value="0.25"/>
        <emitter type="area"><rgb name="radiance" value="4, 8, 40"/></emitter>
    </shape>
</scene>
