//! Hostile and broken inputs (issue 13's classes, each found by mutating real scenes): every
//! one must be refused quickly, with a message that says what and where — never a panic,
//! a stack overflow, a hang, or gigabytes of memory. Each case runs on its own thread with
//! a deadline, so a hang fails the test instead of stalling it.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use ocv_render::scene::limits::Limits;
use ocv_render::scene::{load_file, LoadOptions};

/// A scratch folder of one test, removed with what it holds when the test ends, so test
/// runs leave nothing in the temp dir.
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn dir(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("ocv-hostile-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

const HEAD: &str = r#"<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
"#;

fn scene(body: &str) -> String {
    format!("{HEAD}{body}\n</scene>\n")
}

/// Loads `main` (with `opts`) on a thread and returns the error message; fails on success,
/// on a panic and after `secs` seconds.
fn refused_with(main: &Path, opts: LoadOptions, secs: u64) -> String {
    let (tx, rx) = mpsc::channel();
    let path = main.to_path_buf();
    // A large stack of its own would hide a recursion; the default thread stack is 2 MiB.
    std::thread::spawn(move || {
        let r = load_file(&path, &opts)
            .map(|_| ())
            .map_err(|e| e.to_string());
        let _ = tx.send(r);
    });
    match rx.recv_timeout(Duration::from_secs(secs)) {
        Ok(Ok(())) => panic!("{} loaded without an error", main.display()),
        Ok(Err(msg)) => msg,
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!("{} did not finish in {secs} s", main.display())
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("{} panicked", main.display()),
    }
}

fn refused(main: &Path) -> String {
    refused_with(main, LoadOptions::default(), 20)
}

/// Writes `files` into a fresh folder and loads its `main.xml`; returns the message.
fn case(name: &str, files: &[(&str, Vec<u8>)]) -> String {
    let d = dir(name);
    for (f, bytes) in files {
        std::fs::write(d.join(f), bytes).unwrap();
    }
    let msg = refused(&d.join("main.xml"));
    println!("--- {name}\n{msg}");
    msg
}

fn main_xml(body: &str) -> (&'static str, Vec<u8>) {
    ("main.xml", scene(body).into_bytes())
}

fn assert_has(msg: &str, needles: &[&str]) {
    for n in needles {
        assert!(msg.contains(n), "message lacks {n:?}:\n{msg}");
    }
}

#[test]
fn huge_coordinates_are_refused_not_a_bvh_panic() {
    let msg = case(
        "huge-rect",
        &[main_xml(
            r#"<shape type="rectangle"><transform name="to_world"><scale value="1e19"/></transform></shape>"#,
        )],
    );
    assert_has(
        &msg,
        &[
            "main.xml:4:1",
            "reaches coordinate 1e19",
            "scale the scene down",
        ],
    );
    let msg = case(
        "huge-sphere",
        &[main_xml(
            r#"<shape type="sphere"><point name="center" x="1e39" y="0" z="0"/></shape>"#,
        )],
    );
    assert_has(&msg, &["reaches coordinate 1e39"]);
}

#[test]
fn self_references_are_cycles_not_stack_overflows() {
    let msg = case(
        "self-ref",
        &[main_xml(
            r#"<bsdf type="blendbsdf" id="a"><float name="weight" value="0.5"/><ref id="a"/><ref id="a"/></bsdf>
<shape type="sphere"><ref id="a"/></shape>"#,
        )],
    );
    assert_has(&msg, &["main.xml:4:", "\"a\" contains itself: a → a"]);
    let msg = case(
        "ref-cycle",
        &[main_xml(
            r#"<bsdf type="blendbsdf" id="a"><float name="weight" value="0.5"/><ref id="b"/><bsdf type="diffuse"/></bsdf>
<bsdf type="blendbsdf" id="b"><float name="weight" value="0.5"/><ref id="a"/><bsdf type="diffuse"/></bsdf>
<shape type="sphere"><ref id="a"/></shape>"#,
        )],
    );
    assert_has(&msg, &["contains itself: a → b → a"]);
}

#[test]
fn deep_nesting_is_refused_at_the_depth_limit() {
    let n = 200_000;
    let body = format!(
        "<shape type=\"sphere\">{}<bsdf type=\"diffuse\"/>{}</shape>",
        "<bsdf type=\"twosided\">".repeat(n),
        "</bsdf>".repeat(n)
    );
    let msg = case("deep", &[main_xml(&body)]);
    assert_has(
        &msg,
        &["nested too deeply", "xml-depth=100", "--limit xml-depth="],
    );
}

#[test]
fn exponential_blowups_stop_at_their_limits() {
    // <default>s that double through $name: 2^40 bytes from a 2 KB file.
    let mut body = String::from("<default name=\"a0\" value=\"xx\"/>\n");
    for i in 1..40 {
        body += &format!("<default name=\"a{i}\" value=\"$a{p}$a{p}\"/>\n", p = i - 1);
    }
    let text = format!("<scene version=\"3.0.0\">\n{body}<shape type=\"sphere\"/></scene>");
    let msg = case("defaults", &[("main.xml", text.into_bytes())]);
    assert_has(
        &msg,
        &[
            "grows too long by $name substitution",
            "value-bytes=1048576",
        ],
    );

    // A blendbsdf chain where each link references the next twice: 2^40 evaluations.
    let mut body = String::from("<bsdf type=\"diffuse\" id=\"b40\"/>");
    for i in (0..40).rev() {
        body += &format!(
            "<bsdf type=\"blendbsdf\" id=\"b{i}\"><float name=\"weight\" value=\"0.5\"/><ref id=\"b{j}\"/><ref id=\"b{j}\"/></bsdf>",
            j = i + 1
        );
    }
    body += "<shape type=\"sphere\"><ref id=\"b0\"/></shape>";
    let msg = case("blend-chain", &[main_xml(&body)]);
    assert_has(
        &msg,
        &[
            "material-nodes=1000",
            "each <ref> counts its target's whole tree",
        ],
    );

    // An include fan-out of 4^12 files.
    let d = dir("fanout");
    for level in 0..12 {
        let inc = format!("<include filename=\"l{}.xml\"/>", level + 1).repeat(4);
        std::fs::write(
            d.join(format!("l{level}.xml")),
            format!("<scene version=\"3.0.0\">{inc}</scene>"),
        )
        .unwrap();
    }
    std::fs::write(
        d.join("l12.xml"),
        "<scene version=\"3.0.0\"><shape type=\"sphere\"/></scene>",
    )
    .unwrap();
    std::fs::write(d.join("main.xml"), scene("<include filename=\"l0.xml\"/>")).unwrap();
    let msg = refused(&d.join("main.xml"));
    assert_has(
        &msg,
        &[
            "too many files included",
            "includes=10000",
            "in the file included at",
        ],
    );
}

/// Forty nested single-child `twosided`s share their child (front and back) instead of
/// copying it: 2^40 copies before. The scene loads, and an explicit limit is honoured.
#[test]
fn nested_twosided_share_their_child() {
    let n = 40;
    let body = format!(
        "<shape type=\"sphere\">{}<bsdf type=\"diffuse\"/>{}</shape>",
        "<bsdf type=\"twosided\">".repeat(n),
        "</bsdf>".repeat(n)
    );
    let d = dir("twosided40");
    std::fs::write(d.join("main.xml"), scene(&body)).unwrap();
    let (tx, rx) = mpsc::channel();
    let p = d.join("main.xml");
    std::thread::spawn(move || {
        let _ = tx.send(load_file(&p, &LoadOptions::default()).map(|s| s.bsdfs.len()));
    });
    let loaded = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("loads in time");
    assert!(loaded.is_ok(), "{:?}", loaded.err().map(|e| e.to_string()));
    let mut limits = Limits::default();
    limits.set("material-nodes", 20).unwrap();
    let msg = refused_with(
        &d.join("main.xml"),
        LoadOptions {
            limits,
            ..LoadOptions::default()
        },
        20,
    );
    assert_has(&msg, &["material-nodes=20"]);
}

/// A PNG header claiming 100000×100000 pixels is refused from its header (it aborted with
/// "memory allocation of 30000000000 bytes failed"); one just under the pixel limit is
/// refused as damaged (its 65 bytes cannot hold the pixels).
#[test]
fn image_headers_are_checked_before_allocating() {
    fn png(w: u32, h: u32) -> Vec<u8> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, 1, 1);
        enc.set_color(png::ColorType::Rgb);
        enc.write_header()
            .unwrap()
            .write_image_data(&[0, 0, 0])
            .unwrap();
        // Patch the IHDR's width and height (bytes 16..24) and its CRC (29..33).
        out[16..20].copy_from_slice(&w.to_be_bytes());
        out[20..24].copy_from_slice(&h.to_be_bytes());
        let crc = crc32(&out[12..29]);
        out[29..33].copy_from_slice(&crc.to_be_bytes());
        out
    }
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let body = r#"<shape type="sphere"><bsdf type="diffuse"><texture type="bitmap" name="reflectance"><string name="filename" value="bomb.png"/></texture></bsdf></shape>"#;
    let msg = case(
        "png-bomb",
        &[main_xml(body), ("bomb.png", png(100_000, 100_000))],
    );
    assert_has(&msg, &["100000×100000", "image-pixels=268435456"]);
    let msg = case(
        "png-bomb-2",
        &[main_xml(body), ("bomb.png", png(16_000, 16_000))],
    );
    assert_has(&msg, &["damaged PNG", "16000×16000"]);
}

#[test]
fn films_are_checked_before_rendering() {
    let d = dir("big-film");
    std::fs::write(
        d.join("main.xml"),
        HEAD.replace("value=\"8\"", "value=\"65536\"") + "<shape type=\"sphere\"/></scene>",
    )
    .unwrap();
    let msg = refused(&d.join("main.xml"));
    assert_has(
        &msg,
        &[
            "65536×65536",
            "film-pixels=134217728",
            "lower the film's width",
        ],
    );
}

#[test]
fn meshes_never_hang() {
    // An element with no properties and a count of 10^18 looped forever.
    let ply = b"ply\nformat binary_little_endian 1.0\nelement junk 1000000000000000000\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let body = r#"<shape type="ply"><string name="filename" value="m.ply"/></shape>"#;
    let msg = case("ply-junk", &[main_xml(body), ("m.ply", ply.to_vec())]);
    assert_has(
        &msg,
        &["m.ply:3:", "element \"junk\" claims too many entries"],
    );
    // Within the element limit, but more entries than the bytes after the header hold.
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 100000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
    let msg = case("ply-count", &[main_xml(body), ("m.ply", ply.to_vec())]);
    assert_has(&msg, &["claims 100000000 entries", "hold at most 0"]);
    // A device as a mesh never ends.
    let msg = case(
        "urandom",
        &[main_xml(
            r#"<shape type="obj"><string name="filename" value="/dev/urandom"/></shape>"#,
        )],
    );
    assert_has(&msg, &["main.xml:4:", "not a regular file"]);
}

#[test]
fn values_beyond_f32_or_physics_are_refused() {
    for (name, body, needle) in [
        (
            "radiance-1e300",
            r#"<shape type="sphere"><emitter type="area"><rgb name="radiance" value="1e300"/></emitter></shape>"#,
            "radiance is beyond the range of a 32-bit float",
        ),
        (
            "intensity-1e308",
            r#"<emitter type="point"><point name="position" x="0" y="0" z="2"/><rgb name="intensity" value="1e308"/></emitter>"#,
            "intensity is beyond the range",
        ),
        (
            "negative-radiance",
            r#"<shape type="sphere"><emitter type="area"><rgb name="radiance" value="-1"/></emitter></shape>"#,
            "radiance is negative",
        ),
        (
            "negative-reflectance",
            r#"<shape type="sphere"><bsdf type="diffuse"><rgb name="reflectance" value="-0.5"/></bsdf></shape>"#,
            "reflectance is negative",
        ),
    ] {
        let msg = case(name, &[main_xml(body)]);
        assert_has(&msg, &["main.xml:4:", needle]);
    }
}

#[test]
fn broken_structure_is_refused_not_dropped() {
    for (name, body, needle) in [
        (
            "shape-in-default",
            r#"<default name="x" value="1"><shape type="sphere"/></default><shape type="sphere"/>"#,
            "<shape> inside <default>",
        ),
        (
            "transform-in-float",
            r#"<shape type="sphere"><float name="radius" value="1"><transform name="to_world"/></float></shape>"#,
            "<transform> inside <float>",
        ),
        (
            "matrix-as-colour",
            r#"<shape type="sphere"><bsdf type="diffuse"><matrix name="reflectance" value="0.5 0.5 0.5"/></bsdf></shape>"#,
            "is <matrix>, expected a colour",
        ),
    ] {
        let msg = case(name, &[main_xml(body)]);
        assert_has(&msg, &["main.xml:4:", needle]);
    }
    let two_films = scene("<shape type=\"sphere\"/>").replace(
        "</sensor>",
        "<film type=\"hdrfilm\"><integer name=\"width\" value=\"4\"/></film></sensor>",
    );
    let msg = case("two-films", &[("main.xml", two_films.into_bytes())]);
    assert_has(&msg, &["a second <film> in the sensor", "the first is at"]);
}

#[test]
fn errors_say_where() {
    // Invalid UTF-8: located at the bad byte.
    let mut text = format!("{HEAD}<shape type=\"sphere\"/>\n<!-- ").into_bytes();
    let at = text.len();
    text.extend_from_slice(b"\xff\xfe -->\n</scene>\n");
    let msg = case("utf8", &[("main.xml", text)]);
    assert_has(&msg, &["main.xml:5:6", &format!("bad byte at offset {at}")]);
    // An <include> of a folder points at the <include>, with the right rule for paths.
    let d = dir("include-dir");
    std::fs::create_dir_all(d.join("adir")).unwrap();
    std::fs::write(d.join("main.xml"), scene("<include filename=\"adir\"/>")).unwrap();
    let msg = refused(&d.join("main.xml"));
    assert_has(
        &msg,
        &[
            "main.xml:4:20",
            "is a folder",
            "relative to the including file's folder",
        ],
    );
    // An error inside an included file names the <include> that led there.
    let d = dir("include-chain");
    std::fs::write(
        d.join("inner.xml"),
        "<scene version=\"3.0.0\">\n<shape type=\"teapot\"/>\n</scene>",
    )
    .unwrap();
    std::fs::write(
        d.join("main.xml"),
        scene("<include filename=\"inner.xml\"/>"),
    )
    .unwrap();
    let msg = refused(&d.join("main.xml"));
    assert_has(
        &msg,
        &[
            "inner.xml:2:14",
            "unknown shape type",
            "note: in the file included at",
            "main.xml:4:20",
        ],
    );
}

/// A `-D` that no `$name` uses is most likely misspelt.
#[test]
fn unused_command_line_parameters_are_refused() {
    let d = dir("unused-d");
    std::fs::write(
        d.join("main.xml"),
        scene("<default name=\"r\" value=\"1\"/><shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape>"),
    )
    .unwrap();
    let mut opts = LoadOptions {
        strict_params: true,
        ..LoadOptions::default()
    };
    opts.params.insert("typo".into(), "1".into());
    let msg = refused_with(&d.join("main.xml"), opts, 20);
    assert_has(&msg, &["-D typo=... is not used", "the scene uses: $r"]);
    let mut opts = LoadOptions {
        strict_params: true,
        ..LoadOptions::default()
    };
    opts.params.insert("r".into(), "2".into());
    assert!(load_file(&d.join("main.xml"), &opts).is_ok());
    // Programs that pass one set of parameters to many scenes may leave it lenient.
    opts.params.insert("typo".into(), "1".into());
    opts.strict_params = false;
    assert!(load_file(&d.join("main.xml"), &opts).is_ok());
}

/// A texture with an id is made once and shared by every reference (it was read from disk
/// and copied per use).
#[test]
fn referenced_textures_and_bsdfs_are_shared() {
    let d = dir("shared");
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, 2, 2);
    enc.set_color(png::ColorType::Rgb);
    enc.write_header()
        .unwrap()
        .write_image_data(&[9; 12])
        .unwrap();
    std::fs::write(d.join("t.png"), out).unwrap();
    let shapes: String = (0..50)
        .map(|_| "<shape type=\"sphere\"><bsdf type=\"diffuse\"><ref name=\"reflectance\" id=\"t\"/></bsdf></shape>")
        .collect();
    std::fs::write(
        d.join("main.xml"),
        scene(&format!("<texture type=\"bitmap\" id=\"t\"><string name=\"filename\" value=\"t.png\"/></texture>{shapes}")),
    )
    .unwrap();
    let s = load_file(&d.join("main.xml"), &LoadOptions::default()).unwrap();
    let pixels: Vec<*const ocv_render::math::Color> = s
        .bsdfs
        .iter()
        .filter_map(|b| match b {
            ocv_render::bsdf::Bsdf::Diffuse(d) => match &d.reflectance {
                ocv_render::texture::Texture::Bitmap(b) => Some(b.data.as_ptr()),
                _ => None,
            },
            _ => None,
        })
        .collect();
    assert_eq!(pixels.len(), 50);
    assert!(
        pixels.iter().all(|p| *p == pixels[0]),
        "the texture's pixels were copied"
    );
}
