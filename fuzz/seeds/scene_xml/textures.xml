<scene version="3.0.0">
<default name="spp" value="1"/>
<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
<texture type="bitmap" id="t"><string name="filename" value="t.png"/></texture><shape type="rectangle"><bsdf type="twosided"><bsdf type="diffuse"><ref name="reflectance" id="t"/></bsdf></bsdf></shape><emitter type="envmap"><string name="filename" value="t.exr"/></emitter>
</scene>
