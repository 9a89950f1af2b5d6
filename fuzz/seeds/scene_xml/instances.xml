<scene version="3.0.0">
<default name="spp" value="1"/>
<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
<shape type="shapegroup" id="g"><shape type="sphere"/></shape><shape type="instance"><ref id="g"/><transform name="to_world"><translate x="1"/></transform></shape><emitter type="constant"><spectrum name="radiance" value="400:1, 700:2"/></emitter>
</scene>
