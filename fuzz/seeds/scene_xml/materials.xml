<scene version="3.0.0">
<default name="spp" value="1"/>
<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
<integrator type="path"><integer name="max_depth" value="4"/></integrator><shape type="sphere"><bsdf type="roughconductor"><float name="alpha" value="0.2"/></bsdf></shape><shape type="cube"><bsdf type="dielectric"/></shape><shape type="disk"><bsdf type="blendbsdf"><float name="weight" value="0.3"/><bsdf type="plastic"/><bsdf type="roughdielectric"/></bsdf><emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
</scene>
