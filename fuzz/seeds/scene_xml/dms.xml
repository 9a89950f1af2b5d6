<scene version="3.0.0">
<default name="spp" value="1"/>
<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
<integrator type="dms"><string name="estimator" value="ocv"/><integer name="spe" value="4"/></integrator><shape type="sphere"><bsdf type="bumpmap"><texture type="checkerboard"/><bsdf type="roughplastic"/></bsdf></shape><shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1"/></emitter><transform name="to_world"><translate z="2"/></transform></shape>
</scene>
