<scene version="3.0.0">
    <bsdf type="diffuse" id="ball"><rgb name="reflectance" value="0.2, 0.5, 0.8"/></bsdf>
</scene>
