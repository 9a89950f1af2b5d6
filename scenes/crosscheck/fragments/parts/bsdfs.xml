<scene version="3.0.0">
    <bsdf type="diffuse" id="floor">
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="grid.png"/>
            <transform name="to_uv"><scale x="3" y="3"/></transform>
        </texture>
    </bsdf>
    <include filename="more/balls.xml"/>
</scene>
