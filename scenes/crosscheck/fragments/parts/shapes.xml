<scene version="3.0.0">
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <ref id="floor"/>
    </shape>
    <shape type="obj">
        <string name="filename" value="meshes/ball.obj"/>
        <transform name="to_world"><scale value="0.5"/><translate y="0.5"/></transform>
        <ref id="ball"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.8" y="0.5" z="1"/><rotate x="1" angle="90"/><translate y="2.2"/></transform>
        <ref id="lamp"/>
    </shape>
</scene>
