//! `ocv metrics`: scores of EXR images against a reference, checked against values computed
//! here, FLIP against NVIDIA's own Python package (`flip-evaluator`, installed beside
//! Mitsuba 3 in `.venv-peer`), and bad input refused with a message.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failure fails the test"
)]
mod common;
use common::ocv;
use ocv_render::image::Image;
use std::path::{Path, PathBuf};

fn folder(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ocv-metrics-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A smooth test picture: a gradient with a bright disc (values above 1 included).
fn picture(w: usize, h: usize, gain: f64, noise_seed: u64, noise: f64) -> Image {
    let mut s = noise_seed;
    let mut uniform = move || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        2.0 * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 1.0
    };
    let data = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f64 / w as f64, (i / w) as f64 / h as f64);
            let disc = if (x - 0.6).powi(2) + (y - 0.4).powi(2) < 0.04 {
                1.5
            } else {
                0.0
            };
            let n = noise * uniform();
            [
                gain * (0.1 + 0.5 * x + disc) * (1.0 + n),
                gain * (0.2 + 0.3 * y + disc) * (1.0 + n),
                gain * (0.3 + 0.2 * x * y) * (1.0 + n),
            ]
        })
        .collect();
    Image {
        width: w,
        height: h,
        data,
    }
}

fn write(dir: &Path, name: &str, img: &Image) -> String {
    let p = dir.join(name);
    img.write_exr(&p).unwrap();
    p.to_str().unwrap().to_string()
}

fn json(args: &[&str]) -> serde_json::Value {
    let (ok, stdout, stderr) = ocv(args);
    assert!(ok, "{stderr}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn scores_match_values_computed_here_and_bias_is_seen() {
    let d = folder("scores");
    let reference = picture(40, 30, 1.0, 0, 0.0);
    let r = write(&d, "ref.exr", &reference);
    // 2% brighter everywhere: relMSE is known in closed form.
    let bright = picture(40, 30, 1.02, 0, 0.0);
    let b = write(&d, "bright.exr", &bright);
    let want: f64 = reference
        .data
        .iter()
        .zip(&bright.data)
        .flat_map(|(r, t)| (0..3).map(move |c| (t[c] - r[c]).powi(2) / (r[c] * r[c] + 0.01)))
        .sum::<f64>()
        / (3.0 * 1200.0);
    let v = json(&["metrics", "--ref", &r, &b, "--json", "-"]);
    let s = &v["scores"][0];
    assert_eq!(s["label"], "bright");
    // The EXR holds f32.
    let got = s["rel_mse"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 1e-4, "{got} vs {want}");
    assert!(s["flip"].as_f64().unwrap() > 0.0);
    assert!(s["bias"]["z"].is_null(), "one render has no z");
    let rel = s["bias"]["relative"].as_f64().unwrap();
    assert!((rel - 0.02).abs() < 1e-4, "{rel}");

    // Eight noisy renders around the reference: unbiased; around 1% brighter: seen.
    let renders = |name: &str, gain: f64| -> Vec<String> {
        (0..8)
            .map(|k| {
                write(
                    &d,
                    &format!("{name}_{k}.exr"),
                    &picture(40, 30, gain, k + 1, 0.1),
                )
            })
            .collect()
    };
    let (fair, off) = (renders("fair", 1.0), renders("off", 1.01));
    let v = json(&[
        "metrics",
        "--ref",
        &r,
        &format!("fair={}", fair.join(",")),
        &format!("off={}", off.join(",")),
        "--json",
        "-",
    ]);
    let (fair, off) = (&v["scores"][0], &v["scores"][1]);
    assert_eq!(fair["renders"], 8);
    let zf = fair["bias"]["z"].as_f64().unwrap();
    let zo = off["bias"]["z"].as_f64().unwrap();
    assert!(zf.abs() < 4.0, "unbiased renders, z {zf}");
    assert!(zo > 6.0, "1% bias, z {zo}");
    // One render's error is about 8 times the error of the mean of eight.
    let each = fair["rel_mse_each"].as_f64().unwrap() / fair["rel_mse"].as_f64().unwrap();
    assert!((each / 8.0 - 1.0).abs() < 0.25, "{each}");

    // The table names every row.
    let (ok, stdout, stderr) = ocv(&["metrics", "--ref", &r, &b, &format!("off={}", off_list(&d))]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("| bright | 1 |") && stdout.contains("| off | 8 |"),
        "{stdout}"
    );
    assert!(stdout.contains("No --ref-variance"), "{stdout}");
    let _ = std::fs::remove_dir_all(&d);
}

fn off_list(d: &Path) -> String {
    (0..8)
        .map(|k| d.join(format!("off_{k}.exr")).to_str().unwrap().to_string())
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn a_reference_variance_removes_the_references_noise() {
    let d = folder("variance");
    let truth = picture(64, 64, 1.0, 0, 0.0);
    let sigma = 0.05;
    // A noisy reference (relative noise `sigma`, uniform) and its variance image.
    let noisy = picture(64, 64, 1.0, 77, sigma * 3f64.sqrt());
    let var = Image {
        width: 64,
        height: 64,
        data: truth
            .data
            .iter()
            .map(|p| p.map(|v| (v * sigma).powi(2)))
            .collect(),
    };
    let test = write(&d, "test.exr", &picture(64, 64, 1.0, 5, 0.1));
    let t = write(&d, "truth.exr", &truth);
    let n = write(&d, "noisy.exr", &noisy);
    let vv = write(&d, "noisy_variance.exr", &var);
    let mse = |v: serde_json::Value| v["scores"][0]["mse"].as_f64().unwrap();
    let exact = mse(json(&["metrics", "--ref", &t, &test, "--json", "-"]));
    let raw = mse(json(&["metrics", "--ref", &n, &test, "--json", "-"]));
    let corrected = mse(json(&[
        "metrics",
        "--ref",
        &n,
        "--ref-variance",
        &vv,
        &test,
        "--json",
        "-",
    ]));
    assert!(raw > 1.5 * exact, "{raw} vs {exact}");
    assert!(
        (corrected / exact - 1.0).abs() < 0.1,
        "{corrected} vs {exact}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_input_is_refused_with_a_message() {
    let d = folder("bad");
    let r = write(&d, "ref.exr", &picture(8, 8, 1.0, 0, 0.0));
    let small = write(&d, "small.exr", &picture(4, 8, 1.0, 0, 0.0));
    let png = d.join("x.png");
    std::fs::write(&png, b"not really").unwrap();
    let garbage = d.join("garbage.exr");
    std::fs::write(&garbage, b"not an exr").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![small.clone()], "is 4×8 but its reference is 8×8"),
        (vec![png.to_str().unwrap().into()], "is not an EXR"),
        (
            vec![d.join("none.exr").to_str().unwrap().into()],
            "does not exist",
        ),
        (vec![garbage.to_str().unwrap().into()], "cannot read"),
        (vec![format!("m={r},{small}")], "image 2 is 4×8"),
        (vec!["m=".into()], "names no files"),
    ];
    for (tests, want) in cases {
        let mut args = vec!["metrics".to_string(), "--ref".into(), r.clone()];
        args.extend(tests);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, stderr) = ocv(&a);
        assert!(!ok, "{args:?} was accepted");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let (ok, _, stderr) = ocv(&["metrics", "--ref", &r, "--ref-variance", &small, &r]);
    assert!(!ok && stderr.contains("variance image is 4×8"), "{stderr}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The peer's Python (Mitsuba 3 and flip-evaluator), as in the Mitsuba cross-check.
fn python() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("OCV_PEER_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv-peer/bin/python");
    p.exists().then_some(p)
}

/// Our FLIP (nv-flip's bindings) against NVIDIA's `flip-evaluator` on the same 8-bit sRGB
/// display of the same EXRs, at two exposures.
#[test]
fn flip_agrees_with_nvidias_python_package() {
    let py = python().filter(|p| {
        std::process::Command::new(p)
            .args(["-c", "import flip_evaluator, numpy"])
            .status()
            .is_ok_and(|s| s.success())
    });
    let Some(py) = py else {
        assert!(
            std::env::var("OCV_REQUIRE_MITSUBA").is_err(),
            "OCV_REQUIRE_MITSUBA is set but .venv-peer has no flip_evaluator"
        );
        println!("skipped: no Python with flip_evaluator");
        return;
    };
    let d = folder("flip");
    let r = write(&d, "ref.exr", &picture(96, 64, 1.0, 0, 0.0));
    let t = write(&d, "test.exr", &picture(96, 64, 1.0, 3, 0.2));
    let script = r#"
import sys, numpy as np, flip_evaluator as fe
import mitsuba as mi
mi.set_variant('scalar_rgb')
def disp(p, ex):
    a = np.array(mi.Bitmap(p))[..., :3].astype(np.float64) * 2.0 ** ex
    a = np.clip(np.nan_to_num(a), 0, 1)
    s = np.where(a <= 0.0031308, 12.92 * a, 1.055 * a ** (1 / 2.4) - 0.055)
    return (np.round(s * 255) / 255).astype(np.float32)
for ex in (0.0, -1.0):
    _, mean, _ = fe.evaluate(disp(sys.argv[1], ex), disp(sys.argv[2], ex), "LDR", applyMagma=False)
    print(mean)
"#;
    let out = std::process::Command::new(&py)
        .args(["-c", script, &r, &t])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect();
    for (ex, want) in ["0", "-1"].iter().zip(&theirs) {
        let v = json(&["metrics", "--ref", &r, &t, "--exposure", ex, "--json", "-"]);
        let ours = v["scores"][0]["flip"].as_f64().unwrap();
        // 1.7e-4 apart on a render of scenes/crosscheck/dielectric.xml (both are NVIDIA's
        // C++ code; nv-flip-sys and flip-evaluator 1.7 need not vendor the same release).
        assert!(
            (ours / want - 1.0).abs() < 5e-3,
            "exposure {ex}: ours {ours}, flip-evaluator {want}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `ocv compare --images`: renders made elsewhere (here by `ocv render` with plain
/// `direct`, as another renderer would) join the report as rows of their own, scored
/// against the comparison's reference with their measured bias, and in its images and
/// viewer; a 10% brighter set is seen as biased; a wrong size is refused before rendering.
#[test]
fn compare_puts_images_made_elsewhere_into_the_report() {
    let d = folder("compare-images");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin/cbox.xml");
    let scene = scene.to_str().unwrap();
    let mut fair = Vec::new();
    let mut bright = Vec::new();
    for k in 0..8 {
        let out = d.join(format!("ext_{k}.exr"));
        let (ok, _, stderr) = ocv(&[
            "render",
            scene,
            "--integrator",
            "direct",
            "--spp",
            "16",
            "--width",
            "40",
            "--height",
            "30",
            "--seed",
            &k.to_string(),
            "-o",
            out.to_str().unwrap(),
            "-q",
        ]);
        assert!(ok, "{stderr}");
        let mut img = Image::read_exr(&out).unwrap();
        fair.push(out.to_str().unwrap().to_string());
        for p in &mut img.data {
            *p = p.map(|v| 1.1 * v);
        }
        bright.push(write(&d, &format!("bright_{k}.exr"), &img));
    }
    let rep = d.join("rep");
    let (ok, stdout, stderr) = ocv(&[
        "compare",
        scene,
        "--methods",
        "mis,ocv",
        "--spp",
        "2",
        "--width",
        "40",
        "--height",
        "30",
        "--ref-spp",
        "256",
        "--mode",
        "samples",
        "--out",
        rep.to_str().unwrap(),
        "--cache",
        d.join("cache").to_str().unwrap(),
        "-q",
        "--images",
        &format!("theirs={}", fair.join(",")),
        "--images",
        &format!("brighter={}", bright.join(",")),
        "--images",
        &fair[0],
        "--images-spp",
        "16",
    ]);
    assert!(ok, "{stderr}");
    let row = |label: &str| {
        stdout
            .lines()
            .find(|l| l.starts_with(&format!("| cbox | {label} |")))
            .unwrap_or_else(|| panic!("no row {label}:\n{stdout}"))
            .to_string()
    };
    let theirs = row("theirs");
    assert!(
        theirs.contains("| external image | — | 128 | — |"),
        "{theirs}"
    );
    let z = |row: &str| -> f64 {
        let cell = row.split('|').nth(12).unwrap();
        cell.split("(z ")
            .nth(1)
            .unwrap()
            .trim_end_matches([')', ' '])
            .parse()
            .unwrap()
    };
    assert!(z(&theirs).abs() < 4.0, "{theirs}");
    assert!(z(&row("brighter")) > 6.0, "{}", row("brighter"));
    assert!(row("ext_0").contains("| 16 |"));
    for f in [
        "cbox/theirs.exr",
        "cbox/theirs.png",
        "cbox/brighter.exr",
        "viewer.html",
    ] {
        assert!(rep.join(f).is_file(), "{f} missing");
    }
    let viewer = std::fs::read_to_string(rep.join("viewer.html")).unwrap();
    assert!(viewer.contains("\"theirs\"") && viewer.contains("\"brighter\""));
    let json = std::fs::read_to_string(rep.join("results.json")).unwrap();
    assert!(json.contains("external image"), "{json}");

    // Another size is refused before anything renders, naming the sizes.
    let small = write(&d, "small.exr", &picture(20, 15, 1.0, 0, 0.0));
    let (ok, _, stderr) = ocv(&[
        "compare",
        scene,
        "--width",
        "40",
        "--height",
        "30",
        "--out",
        rep.to_str().unwrap(),
        "--images",
        &small,
        "-q",
    ]);
    assert!(
        !ok && stderr.contains("is 20×15 but the scene renders 40×30"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
