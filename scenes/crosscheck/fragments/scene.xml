<!-- Cross-check scene 7: Mitsuba 3's file-resolution rules, laid out as Mitsuba's own
     Cornell box (mitsuba-data scenes/cbox/cbox-rgb.xml): the main file includes
     fragments; the fragments name meshes and textures relative to *this* file's folder
     (Mitsuba's search path), or through a <path> folder; a fragment includes another
     relative to its own folder; the area emitter is declared at the top level with an
     id, after the shapes that reference it. The sensor is here, not in a fragment, only
     because tools/mitsuba_render.py edits it in the main file. Rendered by Mitsuba 3 and
     ocv with `path`; see crates/ocv-render/tests/mitsuba.rs. -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="64"/>
    <integrator type="path"/>
    <sensor type="perspective">
        <string name="fov_axis" value="smaller"/>
        <float name="focus_distance" value="4"/>
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0, 1.5, 4" target="0, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="box"/></film>
    </sensor>
    <path value="textures"/>
    <include filename="parts/bsdfs.xml"/>
    <include filename="parts/shapes.xml"/>
    <emitter type="area" id="lamp">
        <rgb name="radiance" value="9, 8, 6"/>
    </emitter>
</scene>
