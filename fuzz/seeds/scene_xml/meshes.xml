<scene version="3.0.0">
<default name="spp" value="1"/>
<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
<shape type="obj"><string name="filename" value="m.obj"/></shape><shape type="ply"><string name="filename" value="m.ply"/><transform name="to_world"><scale value="2"/></transform></shape><emitter type="directional"><vector name="direction" x="0" y="0" z="-1"/></emitter>
</scene>
