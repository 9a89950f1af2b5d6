//! What the fuzz targets share: a scratch folder per process with small valid files that
//! fuzzed scenes can include and name, and the limits the targets load under (small, so
//! that each input runs in milliseconds; the limits themselves are what is being tested).

use std::path::PathBuf;
use std::sync::OnceLock;

use ocv_render::scene::limits::Limits;

/// A folder holding `inc.xml`, `m.obj`, `m.ply`, `t.png` and `t.exr`, made once per
/// process.
pub fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("ocv-fuzz-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&d);
        let files: [(&str, &[u8]); 3] = [
            (
                "inc.xml",
                b"<scene version=\"3.0.0\"><bsdf type=\"diffuse\" id=\"inc\"/></scene>",
            ),
            ("m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n"),
            (
                "m.ply",
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            ),
        ];
        for (name, bytes) in files {
            let _ = std::fs::write(d.join(name), bytes);
        }
        let img = ocv_render::image::Image {
            width: 2,
            height: 2,
            data: vec![[0.25, 0.5, 0.75]; 4],
        };
        let _ = img.write_png(&d.join("t.png"));
        let _ = img.write_exr(&d.join("t.exr"));
        d
    })
}

/// Small limits: a fuzzed scene may claim anything, and must be refused quickly.
pub fn limits() -> Limits {
    let mut l = Limits::default();
    for (name, v) in [
        ("xml-bytes", 1 << 20),
        ("includes", 64),
        ("value-bytes", 1 << 16),
        ("material-nodes", 256),
        ("image-pixels", 1 << 16),
        ("film-pixels", 1 << 10),
        ("mesh-elements", 1 << 16),
    ] {
        let _ = l.set(name, v);
    }
    l
}

/// Writes `bytes` to a scratch file called `name` and returns its path.
pub fn scratch_file(name: &str, bytes: &[u8]) -> PathBuf {
    let p = scratch().join(name);
    let _ = std::fs::write(&p, bytes);
    p
}
