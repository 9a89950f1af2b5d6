<!-- The Cornell box ("Box" of Fan et al. 2006, Table 1), after Mitsuba 3's cbox: red
     and green side walls, two boxes, a square light under the ceiling. The paper renders
     it with irradiance caching (a later issue); here it is direct lighting only, for
     `ocv compare`. -->
<scene version="3.0.0">
    <default name="spp" value="9"/>
    <default name="spe" value="18"/>
    <default name="estimator" value="ocv"/>
    <default name="width" value="256"/>
    <default name="height" value="256"/>
    <integrator type="dms">
        <string name="estimator" value="$estimator"/>
        <integer name="spe" value="$spe"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="39.3077"/>
        <transform name="to_world"><lookat origin="0, 0, 4.1" target="0, 0, 0" up="0, 1, 0"/></transform>
        <sampler type="stratified"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$width"/><integer name="height" value="$height"/><rfilter type="box"/></film>
    </sensor>
    <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.885809, 0.698859, 0.666422"/></bsdf>
    <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.570068, 0.0430135, 0.0443706"/></bsdf>
    <bsdf type="diffuse" id="green"><rgb name="reflectance" value="0.105421, 0.37798, 0.076425"/></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.23" y="0.19"/><rotate x="1" angle="90"/><translate y="0.99" z="0.01"/></transform>
        <ref id="white"/>
        <emitter type="area"><rgb name="radiance" value="18.387, 13.9873, 6.75357"/></emitter>
    </shape>
    <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="-90"/><translate y="-1"/></transform><ref id="white"/></shape>
    <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="90"/><translate y="1"/></transform><ref id="white"/></shape>
    <shape type="rectangle"><transform name="to_world"><translate z="-1"/></transform><ref id="white"/></shape>
    <shape type="rectangle"><transform name="to_world"><rotate y="1" angle="90"/><translate x="-1"/></transform><ref id="red"/></shape>
    <shape type="rectangle"><transform name="to_world"><rotate y="1" angle="-90"/><translate x="1"/></transform><ref id="green"/></shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="-17"/><translate x="0.335" y="-0.7" z="0.38"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.3" y="0.61" z="0.3"/><rotate y="1" angle="17"/><translate x="-0.33" y="-0.39" z="-0.28"/></transform>
        <ref id="white"/>
    </shape>
</scene>
