//! The `ocv` program end to end: a small run works, bad flags fail with a clear message
//! and a non-zero exit code, never a panic.

#![allow(
    clippy::expect_used,
    reason = "a test helper: failing to start the binary fails the test"
)]
mod common;
use common::ocv;
use std::process::Command;

#[test]
fn integrals_prints_a_table_for_every_estimator() {
    let (ok, stdout, stderr) = ocv(&["integrals", "--estimates", "300", "--samples", "16"]);
    assert!(ok, "{stderr}");
    for name in ["mis", "power", "ocv", "ocv-unbiased", "omis", "cs"] {
        assert!(
            stdout.contains(&format!("| {name} |")),
            "{name} missing:\n{stdout}"
        );
    }
    for problem in [
        "interval-smooth",
        "interval-occluded",
        "square-triangle",
        "sphere-two-lights",
    ] {
        assert!(stdout.contains(problem), "{problem} missing");
    }
}

#[test]
fn integrals_csv_and_one_problem() {
    let (ok, stdout, stderr) = ocv(&[
        "integrals",
        "--estimates",
        "100",
        "--problem",
        "square-triangle",
        "--format",
        "csv",
    ]);
    assert!(ok, "{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        "problem,estimator,rel_error_of_mean,max_abs_z,variance,variance_vs_mis"
    );
    // One row per registered estimator (the problem has a correlated function, so `cs` runs).
    assert_eq!(
        lines.len(),
        1 + ocv_estimators::ESTIMATORS.len(),
        "{stdout}"
    );
    assert!(lines[1..].iter().all(|l| l.starts_with("square-triangle,")));
    for e in ocv_estimators::ESTIMATORS {
        let row = format!("square-triangle,{},", e.name);
        assert!(
            lines.iter().any(|l| l.starts_with(&row)),
            "{} missing",
            e.name
        );
    }
}

#[test]
fn bad_flags_fail_cleanly() {
    let table: &[(&[&str], &str)] = &[
        (&["integrals", "--samples", "0"], "--samples"),
        (&["integrals", "--samples", "lots"], "--samples"),
        (&["integrals", "--estimates", "1"], "--estimates"),
        (
            &["integrals", "--problem", "nope"],
            "no problem called \"nope\"",
        ),
        (
            &["integrals", "--lambda=-1"],
            "lambda must be finite and >= 0",
        ),
        (
            &["integrals", "--lambda", "inf"],
            "lambda must be finite and >= 0",
        ),
        (
            &["integrals", "--samples", "3"],
            "3 samples cannot cover 4 components",
        ),
        (&["integrals", "--format", "xml"], "--format"),
        (&["frobnicate"], "frobnicate"),
    ];
    for (args, needle) in table {
        let (ok, _, stderr) = ocv(args);
        assert!(!ok, "{args:?} should fail");
        assert!(
            stderr.contains(needle),
            "{args:?}: stderr lacks {needle:?}:\n{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?} panicked:\n{stderr}");
    }
}

fn repo() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn render_writes_exr_png_and_variance() {
    let dir = std::env::temp_dir().join(format!("ocv-cli-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("meshes.exr");
    let scene = repo().join("scenes/crosscheck/meshes.xml");
    let (ok, _, stderr) = ocv(&[
        "render",
        scene.to_str().unwrap(),
        "--spp",
        "2",
        "--width",
        "24",
        "--height",
        "16",
        "--variance",
        "--threads",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        out.exists() && dir.join("meshes.png").exists() && dir.join("meshes_variance.exr").exists()
    );
    let last = stderr.lines().last().unwrap_or("");
    assert!(
        last.contains("samples/s") && last.contains("render"),
        "last line: {last}"
    );
    let img = ocv_render::image::Image::read_exr(&out).unwrap();
    assert_eq!((img.width, img.height), (24, 16));
    assert!(img.mean()[0] > 0.0);
    // No temporary files left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_overrides_the_integrator_of_a_scene_that_names_an_unknown_one() {
    let cbox = repo().join("../shared/data/scenes/cornell-box/scene.xml");
    if !cbox.exists() {
        println!("skipped: ../shared/data is absent");
        return;
    }
    let (ok, _, stderr) = ocv(&["info", cbox.to_str().unwrap()]);
    assert!(
        !ok && stderr.contains("path_guiding_integrator") && stderr.contains("--integrator"),
        "{stderr}"
    );
    let (ok, stdout, stderr) = ocv(&[
        "info",
        cbox.to_str().unwrap(),
        "--integrator",
        "direct",
        "--param",
        "emitter_samples=4",
        "-D",
        "resx=32",
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("emitter_samples: 4") && stdout.contains("32×1024"),
        "{stdout}"
    );
    assert!(stdout.contains("shapes      8 (36 triangles)"), "{stdout}");
}

#[test]
fn bad_render_flags_fail_cleanly() {
    let scene = repo().join("scenes/crosscheck/materials.xml");
    let s = scene.to_str().unwrap();
    let table: &[(&[&str], &str)] = &[
        (&["render", s, "--spp", "0"], "--spp"),
        (&["render", s, "--width", "0"], "--width"),
        (&["render", s, "--height", "x"], "--height"),
        (&["render", s, "--threads", "many"], "--threads"),
        (&["render", s, "-D", "novalue"], "NAME=VALUE"),
        (&["render", s, "--param", "a=1"], "--integrator"),
        (&["render", s, "-o", "out.png"], "must end in .exr"),
        (&["render", "/nonexistent.xml"], "cannot read scene file"),
        (&["render", s, "--rfilter", "mitchell"], "--rfilter"),
        (
            &["render", s, "--integrator", "bdpt"],
            "unknown integrator type \"bdpt\"",
        ),
        (
            &[
                "render",
                s,
                "--integrator",
                "direct",
                "--param",
                "emitter_samples=lots",
            ],
            "not an integer",
        ),
        (
            &[
                "render",
                s,
                "--integrator",
                "direct",
                "--param",
                "max_depth=8",
            ],
            "unused property \"max_depth\"",
        ),
        (&["info"], "SCENE"),
        (&["render", s, "-D", "typo=1"], "-D typo=... is not used"),
        (
            &["render", s, "--limit", "xml-dpth=3"],
            "unknown limit \"xml-dpth\"",
        ),
        (&["render", s, "--limit", "includes=many"], "whole number"),
        (
            &["render", s, "-o", "/nonexistent-folder/x.exr"],
            "does not exist",
        ),
        (&["compare", s, "--estimator", "ocv"], "--methods"),
        (&["sweep", s, "--estimator", "ocv"], "--estimators"),
        (
            &["reference", s, "--estimator", "ocv"],
            "always rendered with",
        ),
    ];
    for (args, needle) in table {
        let (ok, _, stderr) = ocv(args);
        assert!(!ok, "{args:?} should fail");
        assert!(
            stderr.contains(needle),
            "{args:?}: stderr lacks {needle:?}:\n{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?} panicked:\n{stderr}");
    }
}

#[test]
fn an_interrupted_render_keeps_what_it_has() {
    let dir = std::env::temp_dir().join(format!("ocv-cli-interrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("long.exr");
    // A good image from an earlier run: the interrupted one must not replace it.
    std::fs::write(&out, b"an earlier good image").unwrap();
    let scene = repo().join("scenes/crosscheck/materials.xml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ocv"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--spp",
            "4000",
            "--width",
            "128",
            "--height",
            "128",
            "-o",
            out.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once rendering has started (a fixed sleep raced the scene loading on a
    // loaded machine): read stderr on a thread until the progress line appears.
    let mut pipe = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let reader = std::thread::spawn(move || {
        use std::io::Read;
        let mut all = Vec::new();
        let mut buf = [0u8; 4096];
        while let Ok(n) = pipe.read(&mut buf) {
            if n == 0 {
                break;
            }
            all.extend_from_slice(&buf[..n]);
            let _ = tx.send(String::from_utf8_lossy(&all).into_owned());
        }
        String::from_utf8_lossy(&all).into_owned()
    });
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let seen = rx
            .recv_timeout(std::time::Duration::from_secs(1))
            .unwrap_or_default();
        if seen.contains("rendering") || std::time::Instant::now() > deadline {
            break;
        }
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    let stderr = reader.join().unwrap();
    assert!(
        !status.success(),
        "an interrupted render must not report success"
    );
    assert!(stderr.contains("interrupted after"), "{stderr}");
    assert_eq!(std::fs::read(&out).unwrap(), b"an earlier good image");
    let partial = dir.join("long.partial.exr");
    assert!(
        partial.exists() && dir.join("long.partial.png").exists(),
        "{stderr}"
    );
    let bytes = std::fs::read(&partial).unwrap();
    let header = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]).into_owned();
    assert!(
        header.contains("partial: yes: "),
        "the partial EXR is not marked"
    );
    // stderr is a pipe: plain progress lines, no carriage returns or escape codes.
    assert!(
        !stderr.contains('\r') && !stderr.contains('\x1b'),
        "{stderr:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dms_writes_coefficient_aovs() {
    let dir = std::env::temp_dir().join(format!("ocv-cli-aov-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = repo().join("scenes/crosscheck/lights.xml");
    // The same OCV render into `out`, with or without --aov.
    let render = |out: &std::path::Path, aov: bool| {
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "--estimator",
            "ocv",
            "--spe",
            "16",
            "--spp",
            "1",
            "--width",
            "16",
            "--height",
            "12",
            "-o",
            out.to_str().unwrap(),
        ];
        if aov {
            args.push("--aov");
        }
        let (ok, _, stderr) = ocv(&args);
        assert!(ok, "{stderr}");
    };
    let out = dir.join("ocv.exr");
    render(&out, true);
    // lights.xml: BSDF + 5 lights → b0 and β of every component but the last.
    for name in [
        "ocv_b0",
        "ocv_beta_bsdf",
        "ocv_beta_light0",
        "ocv_beta_light3",
    ] {
        let p = dir.join(format!("ocv_{name}.exr"));
        assert!(p.exists(), "{name} missing");
        let img = ocv_render::image::Image::read_exr(&p).unwrap();
        assert!(img.data.iter().all(|v| v[0].is_finite()));
    }
    assert!(!dir.join("ocv_ocv_beta_light4.exr").exists());
    // Without --aov the fit is not reported (no AOV is computed), and the image is the
    // same to the bit.
    let plain = dir.join("plain.exr");
    render(&plain, false);
    assert!(!dir.join("plain_ocv_b0.exr").exists());
    let a = ocv_render::image::Image::read_exr(&out).unwrap();
    let b = ocv_render::image::Image::read_exr(&plain).unwrap();
    assert_eq!(a.data, b.data);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `-o` naming one of the scene's own files (its environment map) is refused before
/// rendering, and the file is untouched.
#[test]
fn render_never_overwrites_its_inputs() {
    let dir = std::env::temp_dir().join(format!("ocv-cli-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = repo().join("scenes/crosscheck");
    for f in ["envmap.xml", "sky.exr"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let before = std::fs::read(dir.join("sky.exr")).unwrap();
    let scene = dir.join("envmap.xml");
    let target = dir.join("sky.exr");
    let (ok, _, stderr) = ocv(&[
        "render",
        scene.to_str().unwrap(),
        "--spp",
        "1",
        "-o",
        target.to_str().unwrap(),
    ]);
    assert!(
        !ok && stderr.contains("would overwrite a file the scene reads"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(dir.join("sky.exr")).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}
