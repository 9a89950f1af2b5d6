<!-- Cross-check scene 2: OBJ and binary PLY meshes (smooth normals computed, normals from
     the file, face_normals), a bitmap (PNG) texture, a spherical area light seen from
     outside, a constant environment. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world"><lookat origin="3, 2.5, 3.5" target="0, 0.3, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="tent"/></film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="5"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="grid.png"/>
                <transform name="to_uv"><scale x="3" y="2"/></transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="obj">
        <string name="filename" value="icosphere.obj"/>
        <transform name="to_world"><scale value="0.6"/><translate x="-0.8" y="0.6" z="0.3"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.3, 0.2"/></bsdf>
    </shape>
    <shape type="obj">
        <string name="filename" value="icosphere.obj"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world"><scale value="0.4"/><translate x="0.9" y="0.4" z="1.2"/></transform>
        <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.15"/></bsdf>
    </shape>
    <shape type="ply">
        <string name="filename" value="torus.ply"/>
        <transform name="to_world"><scale value="0.5"/><rotate x="1" angle="70"/><translate x="0.6" y="0.45" z="-0.6"/></transform>
        <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.8"/></bsdf></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1" y="2.6" z="-1"/><float name="radius" value="0.35"/>
        <emitter type="area"><rgb name="radiance" value="12, 10, 8"/></emitter>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="0.15, 0.2, 0.3"/></emitter>
</scene>
