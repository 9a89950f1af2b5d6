//! A table of broken scene files: each must fail with a located error (file:line:col, an
//! excerpt with a caret) that names the problem — never a panic.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

use std::path::PathBuf;

use ocv_render::scene::{load_file, LoadOptions};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("ocv-scene-errors-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn wrap(body: &str) -> String {
    format!("<scene version=\"3.0.0\">\n{body}\n</scene>\n")
}

/// (case, files to write (name, contents), expected text in the message, expected "line:col" or "")
/// (case, files to write, expected text in the message, expected "line:col" or "").
type Case = (
    &'static str,
    Vec<(&'static str, String)>,
    &'static str,
    &'static str,
);

fn cases() -> Vec<Case> {
    vec![
        ("malformed XML", vec![("main.xml", "<scene version=\"3.0.0\">\n  <shape type=\"cube\">\n</scene>\n".into())], "malformed XML", "3:"),
        ("root is not scene", vec![("main.xml", "<shape type=\"cube\"/>\n".into())], "not <scene>", "1:1"),
        ("missing version", vec![("main.xml", "<scene>\n</scene>\n".into())], "needs a \"version\"", "1:1"),
        ("garbled version", vec![("main.xml", "<scene version=\"3garbage\">\n</scene>\n".into())], "\"3garbage\" is not a version number", "1:17"),
        ("unknown shape type", vec![("main.xml", wrap("  <shape type=\"teapot\"/>"))], "unknown shape type \"teapot\"", "2:16"),
        ("unknown property", vec![("main.xml", wrap("  <shape type=\"sphere\">\n    <float name=\"radiuss\" value=\"1\"/>\n  </shape>"))], "unused property \"radiuss\"", "3:5"),
        ("bad number", vec![("main.xml", wrap("  <shape type=\"sphere\"><float name=\"radius\" value=\"abc\"/></shape>"))], "\"abc\" is not a number", "2:52"),
        ("wrong property type", vec![("main.xml", wrap("  <shape type=\"sphere\"><rgb name=\"radius\" value=\"1\"/></shape>"))], "expected <float>", "2:24"),
        ("negative radius", vec![("main.xml", wrap("  <shape type=\"sphere\"><float name=\"radius\" value=\"-1\"/></shape>"))], "radius must be > 0", "2:3"),
        ("missing mesh", vec![("main.xml", wrap("  <shape type=\"obj\"><string name=\"filename\" value=\"nope.obj\"/></shape>"))], "cannot read mesh", "2:52"),
        ("broken obj", vec![("main.xml", wrap("  <shape type=\"obj\"><string name=\"filename\" value=\"bad.obj\"/></shape>")), ("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n".into())], "bad.obj:4: vertex index 7 out of range", "2:52"),
        ("truncated ply", vec![("main.xml", wrap("  <shape type=\"ply\"><string name=\"filename\" value=\"bad.ply\"/></shape>")), ("bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n".into())], "ends early", "2:52"),
        ("broken ref", vec![("main.xml", wrap("  <bsdf type=\"diffuse\" id=\"white\"/>\n  <shape type=\"cube\"><ref id=\"whit\"/></shape>"))], "unknown id \"whit\"", "3:31"),
        ("ref to wrong kind", vec![("main.xml", wrap("  <texture type=\"checkerboard\" id=\"tex\"/>\n  <shape type=\"cube\"><ref id=\"tex\"/></shape>"))], "a shape cannot hold a <texture>", "3:22"),
        ("duplicate id", vec![("main.xml", wrap("  <bsdf type=\"diffuse\" id=\"a\"/>\n  <bsdf type=\"diffuse\" id=\"a\"/>"))], "duplicate id \"a\"", "3:28"),
        ("undefined parameter", vec![("main.xml", wrap("  <shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape>"))], "undefined parameter $r", "2:52"),
        ("include cycle", vec![("main.xml", wrap("  <include filename=\"b.xml\"/>")), ("b.xml", wrap("  <include filename=\"main.xml\"/>"))], "include cycle", "2:22"),
        ("missing include", vec![("main.xml", wrap("  <include filename=\"gone.xml\"/>"))], "cannot include", "2:22"),
        ("singular transform", vec![("main.xml", wrap("  <shape type=\"cube\"><transform name=\"to_world\"><scale x=\"0\"/></transform></shape>"))], "singular transform", "2:49"),
        ("bad matrix", vec![("main.xml", wrap("  <shape type=\"cube\"><transform name=\"to_world\"><matrix value=\"1 0 0\"/></transform></shape>"))], "needs 16 (or 9) values", "2:64"),
        ("unknown transform op", vec![("main.xml", wrap("  <shape type=\"cube\"><transform name=\"to_world\"><shear/></transform></shape>"))], "unknown transform operation <shear>", "2:49"),
        ("unknown integrator", vec![("main.xml", wrap("  <integrator type=\"bdpt\"/>"))], "unknown integrator type \"bdpt\"", "2:21"),
        ("unknown element", vec![("main.xml", wrap("  <volume type=\"gridvolume\"/>"))], "unsupported element <volume>", "2:3"),
        ("medium", vec![("main.xml", wrap("  <medium type=\"homogeneous\"/>"))], "participating media (<medium>) are not supported", "2:3"),
        ("medium in a shape", vec![("main.xml", wrap("  <shape type=\"cube\"><medium type=\"homogeneous\" name=\"interior\"/></shape>"))], "participating media (<medium>) are not supported", "2:22"),
        ("area emitter alone", vec![("main.xml", wrap("  <emitter type=\"area\"><rgb name=\"radiance\" value=\"1\"/></emitter>"))], "must be nested in a <shape>", "2:3"),
        ("emitter without radiance", vec![("main.xml", wrap("  <shape type=\"cube\"><emitter type=\"area\"/></shape>"))], "needs a \"radiance\"", "2:22"),
        ("unknown rfilter", vec![("main.xml", wrap("  <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/><film type=\"hdrfilm\"><rfilter type=\"mitchell\"/></film></sensor>"))], "unknown rfilter type \"mitchell\"", "2:96"),
        ("bad fov", vec![("main.xml", wrap("  <sensor type=\"perspective\"><float name=\"fov\" value=\"190\"/></sensor>"))], "fov must be in (0, 180)", "2:3"),
        ("spectrum out of order", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"diffuse\"><spectrum name=\"reflectance\" value=\"400:0.1, 300:0.9\"/></bsdf></shape>"))], "wavelength 300 does not increase", "2:79"),
        ("spectrum of one pair", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"diffuse\"><spectrum name=\"reflectance\" value=\"400:0.1\"/></bsdf></shape>"))], "at least two wavelength:value pairs", "2:79"),
        ("spectrum pair not a number", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"diffuse\"><spectrum name=\"reflectance\" value=\"400:0.1, 500:x\"/></bsdf></shape>"))], "\"x\" is not a number", "2:79"),
        ("emitter in a shapegroup", vec![("main.xml", wrap("  <shape type=\"shapegroup\" id=\"g\"><shape type=\"cube\"><emitter type=\"area\"><rgb name=\"radiance\" value=\"1\"/></emitter></shape></shape>"))], "cannot be instanced", "2:54"),
        ("instance of a BSDF", vec![("main.xml", wrap("  <bsdf type=\"diffuse\" id=\"b\"/>\n  <shape type=\"instance\"><ref id=\"b\"/></shape>"))], "\"b\" is not a shapegroup", "3:35"),
        ("instance stretching a sphere", vec![("main.xml", wrap("  <shape type=\"shapegroup\" id=\"g\"><shape type=\"sphere\"/></shape>\n  <shape type=\"instance\"><ref id=\"g\"/><transform name=\"to_world\"><scale x=\"2\"/></transform></shape>"))], "renders an ellipsoid there", "3:39"),
        ("top-level sampler without id", vec![("main.xml", wrap("  <sampler type=\"independent\"/>"))], "without an id is not used", "2:3"),
        ("mask without a BSDF", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"mask\"><float name=\"opacity\" value=\"0.5\"/></bsdf></shape>"))], "mask needs exactly one nested BSDF, got 0", "2:22"),
        ("rawconstant without a value", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"diffuse\"><texture type=\"rawconstant\" name=\"reflectance\"/></bsdf></shape>"))], "rawconstant needs a \"value\"", "2:43"),
        ("bitmap in reduced precision", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"diffuse\"><texture type=\"bitmap\" name=\"reflectance\"><string name=\"filename\" value=\"x.png\"/><string name=\"format\" value=\"uint8\"/></texture></bsdf></shape>"))], "unknown format \"uint8\"", "2:"),
        ("instance of nothing", vec![("main.xml", wrap("  <shape type=\"instance\"/>"))], "an instance needs a shapegroup", "2:3"),
        ("shapegroup in a shapegroup", vec![("main.xml", wrap("  <shape type=\"shapegroup\" id=\"g\"><shape type=\"shapegroup\"/></shape>"))], "cannot be nested in a shapegroup", "2:35"),
        ("normalmap without a map", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"normalmap\"><bsdf type=\"diffuse\"/></bsdf></shape>"))], "needs a \"normalmap\" texture", "2:22"),
        ("bumpmap without a BSDF", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"bumpmap\"><texture type=\"checkerboard\"/></bsdf></shape>"))], "bumpmap needs exactly one nested BSDF, got 0", "2:22"),
        ("bumpmap with two textures", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"bumpmap\"><texture type=\"checkerboard\"/><texture type=\"checkerboard\"/><bsdf type=\"diffuse\"/></bsdf></shape>"))], "exactly one nested texture, got 2", "2:22"),
        ("bad focal length", vec![("main.xml", wrap("  <sensor type=\"perspective\"><string name=\"focal_length\" value=\"wide\"/></sensor>"))], "cannot read the focal length \"wide\"", "2:65"),
        ("fov and focal length", vec![("main.xml", wrap("  <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/><string name=\"focal_length\" value=\"35mm\"/></sensor>"))], "not both", "2:3"),
        ("moment of two", vec![("main.xml", wrap("  <integrator type=\"moment\"><integrator type=\"path\"/><integrator type=\"direct\"/></integrator>"))], "exactly one nested <integrator>, got 2", "2:3"),
        ("bad integer", vec![("main.xml", wrap("  <integrator type=\"direct\"><integer name=\"emitter_samples\" value=\"-3\"/></integrator>"))], "out of range", "2:68"),
        ("unexpected attribute", vec![("main.xml", wrap("  <shape type=\"cube\" colour=\"red\"/>"))], "unexpected attribute \"colour\"", "2:30"),
        ("stray text", vec![("main.xml", wrap("  hello"))], "unexpected text", "1:"),
        ("missing search folder", vec![("main.xml", wrap("  <path value=\"no-such-folder\"/>"))], "no folder \"no-such-folder\" to search", "2:16"),
        ("mesh named by a fragment, missing", vec![("main.xml", wrap("  <include filename=\"sub/frag.xml\"/>")), ("sub/frag.xml", wrap("  <shape type=\"obj\"><string name=\"filename\" value=\"gone.obj\"/></shape>"))], "cannot read mesh", "2:52"),
        ("directional with two directions", vec![("main.xml", wrap("  <emitter type=\"directional\"><vector name=\"direction\" x=\"0\" y=\"-1\" z=\"0\"/><transform name=\"to_world\"><rotate x=\"1\" angle=\"90\"/></transform></emitter>"))], "not both", "2:3"),
        ("directional of zero length", vec![("main.xml", wrap("  <emitter type=\"directional\"><vector name=\"direction\" x=\"0\" y=\"0\" z=\"0\"/></emitter>"))], "zero or non-finite length", "2:3"),
        ("spot beyond 90 degrees", vec![("main.xml", wrap("  <emitter type=\"spot\"><float name=\"cutoff_angle\" value=\"120\"/></emitter>"))], "cutoff_angle must lie in (0, 90)", "2:3"),
        ("spot beam wider than cutoff", vec![("main.xml", wrap("  <emitter type=\"spot\"><float name=\"cutoff_angle\" value=\"20\"/><float name=\"beam_width\" value=\"30\"/></emitter>"))], "beam_width must lie in", "2:3"),
        ("bad focus distance", vec![("main.xml", wrap("  <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/><float name=\"focus_distance\" value=\"-1\"/></sensor>"))], "focus_distance must be a positive", "2:3"),
        ("envmap without a file", vec![("main.xml", wrap("  <emitter type=\"envmap\"/>"))], "needs a \"filename\"", "2:3"),
        ("envmap file missing", vec![("main.xml", wrap("  <emitter type=\"envmap\"><string name=\"filename\" value=\"sky.exr\"/></emitter>"))], "sky.exr", "2:57"),
        ("envmap scaled", vec![("main.xml", wrap(&format!("  <emitter type=\"envmap\"><string name=\"filename\" value=\"{}/../../scenes/crosscheck/sky.exr\"/><transform name=\"to_world\"><scale value=\"2\"/></transform></emitter>", env!("CARGO_MANIFEST_DIR"))))], "must be a rotation", "2:3"),
        ("envmap negative scale", vec![("main.xml", wrap(&format!("  <emitter type=\"envmap\"><string name=\"filename\" value=\"{}/../../scenes/crosscheck/sky.exr\"/><float name=\"scale\" value=\"-1\"/></emitter>", env!("CARGO_MANIFEST_DIR"))))], "scale must be a finite number", "2:3"),
        ("preset material", vec![("main.xml", wrap("  <shape type=\"cube\"><bsdf type=\"conductor\"><string name=\"material\" value=\"Unobtainium\"/></bsdf></shape>"))], "unknown conductor material \"Unobtainium\"", "2:"),
    ]
}

#[test]
fn broken_scenes_give_located_errors() {
    let base = dir();
    let mut failures = Vec::new();
    for (i, (case, files, needle, at)) in cases().into_iter().enumerate() {
        let d = base.join(format!("case{i}"));
        std::fs::create_dir_all(&d).unwrap();
        for (name, text) in &files {
            let f = d.join(name);
            std::fs::create_dir_all(f.parent().unwrap()).unwrap();
            std::fs::write(f, text).unwrap();
        }
        let main = d.join("main.xml");
        let msg = match load_file(&main, &LoadOptions::default()) {
            Ok(_) => {
                failures.push(format!("{case}: loaded without error"));
                continue;
            }
            Err(e) => e.to_string(),
        };
        let first = msg.lines().next().unwrap_or("");
        println!("--- {case}\n{msg}");
        if !msg.contains(needle) {
            failures.push(format!("{case}: message lacks {needle:?}:\n{msg}"));
        }
        if !at.is_empty() && !first.contains(&format!(".xml:{at}")) {
            failures.push(format!("{case}: location is not {at}: {first}"));
        }
        if !msg.contains('^') {
            failures.push(format!("{case}: no caret excerpt:\n{msg}"));
        }
    }
    let _ = std::fs::remove_dir_all(&base);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `rawconstant` gives its float or vector as it is.
#[test]
fn rawconstant_values_are_used_as_given() {
    let text = r#"<scene version="3.0.0">
        <shape type="sphere"><bsdf type="diffuse"><texture type="rawconstant" name="reflectance"><vector name="value" value="0.1, 0.2, 0.3"/></texture></bsdf></shape>
        <shape type="sphere"><bsdf type="diffuse"><texture type="rawconstant" name="reflectance"><float name="value" value="0.4"/></texture></bsdf></shape>
    </scene>"#;
    let scene = ocv_render::scene::load_str(
        std::path::Path::new("raw.xml"),
        text,
        &LoadOptions::default(),
    )
    .unwrap();
    let at = ocv_render::bsdf::ShadingPoint::flat([0.0; 2]);
    let up = ocv_render::math::Vec3::new(0.0, 0.0, 1.0);
    assert_eq!(
        scene.bsdfs[0].diffuse_reflectance(&at, up).to_array(),
        [0.1, 0.2, 0.3]
    );
    assert_eq!(
        scene.bsdfs[1].diffuse_reflectance(&at, up).to_array(),
        [0.4; 3]
    );
}

/// A sampler and a film declared at the top level with ids and referenced from the sensor
/// (Mitsuba's documentation scenes do this) are the sensor's.
#[test]
fn sensors_use_referenced_samplers_and_films() {
    let text = r#"<scene version="3.0.0">
        <sampler type="stratified" id="s"><integer name="sample_count" value="9"/></sampler>
        <film type="hdrfilm" id="f"><integer name="width" value="30"/><integer name="height" value="20"/></film>
        <sensor type="perspective"><float name="fov" value="40"/><ref id="s"/><ref id="f"/></sensor>
        <shape type="sphere"/>
    </scene>"#;
    let scene = ocv_render::scene::load_str(
        std::path::Path::new("ref.xml"),
        text,
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(scene.sampler.sample_count, 9);
    assert_eq!((scene.film.width, scene.film.height), (30, 20));
}

#[test]
fn missing_scene_file_is_an_error() {
    let e = load_file(
        std::path::Path::new("/nonexistent/scene.xml"),
        &LoadOptions::default(),
    )
    .err()
    .map(|e| e.to_string());
    assert!(e.is_some_and(|m| m.contains("cannot read scene file")));
}

/// Mitsuba 3's file resolution (checked against Mitsuba 3 itself, see
/// `ocv_render::scene::resolve`): a fragment's mesh is found relative to the *main* file's
/// folder before its own; `<path>` folders come first; a fragment's include is found
/// relative to the fragment; a name found only beside the fragment still loads.
#[test]
fn files_are_found_as_mitsuba_finds_them() {
    let d = dir().join("resolution");
    let _ = std::fs::remove_dir_all(&d);
    let tri = |size: f64| format!("v 0 0 0\nv {size} 0 0\nv 0 {size} 0\nf 1 2 3\n");
    let files: Vec<(&str, String)> = vec![
        ("main.xml", wrap("  <path value=\"extra\"/>\n  <include filename=\"sub/frag.xml\"/>")),
        // meshes/a.obj exists beside the main file and beside the fragment: the main
        // file's (area 0.5) wins, as in Mitsuba.
        ("meshes/a.obj", tri(1.0)),
        ("sub/meshes/a.obj", tri(2.0)),
        // b.obj is in the <path> folder and beside the main file: the <path> one (area 4.5).
        ("extra/b.obj", tri(3.0)),
        ("b.obj", tri(1.0)),
        // c.obj exists only beside the inner fragment (Mitsuba would fail; ocv falls back).
        ("sub/inner/c.obj", tri(4.0)),
        (
            "sub/frag.xml",
            wrap("  <shape type=\"obj\" id=\"a\"><string name=\"filename\" value=\"meshes/a.obj\"/></shape>\n  <shape type=\"obj\" id=\"b\"><string name=\"filename\" value=\"b.obj\"/></shape>\n  <include filename=\"inner/frag.xml\"/>"),
        ),
        (
            "sub/inner/frag.xml",
            wrap("  <shape type=\"obj\" id=\"c\"><string name=\"filename\" value=\"c.obj\"/><ref id=\"lamp\"/></shape>"),
        ),
    ];
    for (name, text) in &files {
        let f = d.join(name);
        std::fs::create_dir_all(f.parent().unwrap()).unwrap();
        std::fs::write(f, text).unwrap();
    }
    // The emitter is declared at the top level after the shape that references it.
    let main = d.join("main.xml");
    let text = std::fs::read_to_string(&main).unwrap().replace(
        "</scene>",
        "  <emitter type=\"area\" id=\"lamp\"><rgb name=\"radiance\" value=\"1\"/></emitter>\n</scene>",
    );
    std::fs::write(&main, text).unwrap();
    let scene = load_file(&main, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let area = |id: &str| {
        let i = scene
            .shapes
            .iter()
            .position(|s| s.id.as_deref() == Some(id))
            .unwrap();
        scene.geometry[i].area()
    };
    assert!((area("a") - 0.5).abs() < 1e-12, "a: {}", area("a"));
    assert!((area("b") - 4.5).abs() < 1e-12, "b: {}", area("b"));
    assert!((area("c") - 8.0).abs() < 1e-12, "c: {}", area("c"));
    assert_eq!(scene.emitters.len(), 1);
    let c = scene
        .shapes
        .iter()
        .position(|s| s.id.as_deref() == Some("c"));
    assert_eq!(scene.shapes[c.unwrap()].emitter, Some(0));
    let _ = std::fs::remove_dir_all(&d);
}
