<?xml version="1.0" encoding="utf-8"?>
<!-- Cross-check scene 9: a scene in Mitsuba 0.6's dialect (version 0.6.0: camelCase
     names such as toWorld, sampleCount, fovAxis, intIOR, diffuseReflectance, flipNormals,
     and a texture's uscale/vscale/uoffset), which Mitsuba 3's parser upgrades and so does
     ocv (crates/ocv-render/src/scene/upgrade.rs). Rendered by Mitsuba 3 and ocv with
     `direct` and `path`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="0.6.0">
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fovAxis" value="smaller"/>
        <float name="nearClip" value="0.05"/>
        <transform name="toWorld"><lookat origin="0, 1.5, 4.2" target="0, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sampleCount" value="16"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/><integer name="height" value="64"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="toWorld"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.7, 0.65, 0.55"/>
                <rgb name="color1" value="0.15, 0.2, 0.35"/>
                <float name="uscale" value="8"/><float name="vscale" value="5"/>
                <float name="uoffset" value="0.25"/>
            </texture>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.7" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/><float name="alpha" value="0.15"/>
            <float name="intIOR" value="1.6"/>
            <rgb name="diffuseReflectance" value="0.6, 0.2, 0.1"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.7" y="0.45" z="0.3"/><float name="radius" value="0.45"/>
        <bsdf type="diffuse"><rgb name="diffuseReflectance" value="0.2, 0.6, 0.3"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="toWorld"><scale x="1.2" y="0.5" z="1"/><rotate x="1" angle="-70"/><translate y="2.6" z="0.2"/></transform>
        <boolean name="flipNormals" value="true"/>
        <emitter type="area"><rgb name="radiance" value="6, 5.5, 5"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="1.8" y="1.5" z="2.0"/>
        <rgb name="intensity" value="3, 3, 3.5"/>
    </emitter>
</scene>
