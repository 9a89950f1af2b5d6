<!-- Cross-check scene 7: spectra as Mitsuba 3's RGB variants read them. Wavelength:value
     reflectances (a measured-looking red and a flat grey, D65-weighted and clipped to
     [0, 1]), a conductor whose eta and k are spectra (unbounded) and whose alpha_u is an image (textured
     anisotropic roughness), an area light with a
     wavelength:value radiance (not D65-weighted), a point light with a uniform spectrum
     (Mitsuba's purple-ish sRGB of a flat spectrum) and a float-valued diffuse, rendered by
     Mitsuba 3 and ocv with `direct` and `path`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0, 1.6, 4.0" target="0, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <spectrum name="reflectance" value="400:0.78, 500:0.78, 600:0.78, 700:0.78"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="2"/><translate y="1" z="-1.5"/></transform>
        <bsdf type="diffuse">
            <spectrum name="reflectance" value="400:0.04, 450:0.05, 500:0.058, 550:0.063, 575:0.085, 600:0.287, 625:0.56, 650:0.61, 700:0.642"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.7" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <spectrum name="eta" value="300:1.8, 400:1.65, 500:0.9, 600:0.2, 700:0.16, 800:0.18"/>
            <spectrum name="k" value="300:1.92, 400:1.95, 500:1.95, 600:2.97, 700:3.8, 800:5.12"/>
            <texture type="bitmap" name="alpha_u">
                <string name="filename" value="heights.png"/><boolean name="raw" value="true"/>
            </texture>
            <float name="alpha_v" value="0.15"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.7" y="0.45" z="0.3"/><float name="radius" value="0.45"/>
        <bsdf type="diffuse"><float name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.2" y="0.5" z="1"/><rotate x="1" angle="70"/><translate y="2.6" z="0.2"/></transform>
        <emitter type="area">
            <spectrum name="radiance" value="400:0, 500:8, 600:15.6, 700:18.4"/>
        </emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="1.8" y="1.5" z="2.0"/>
        <spectrum name="intensity" value="4"/>
    </emitter>
</scene>
