//! `ocv reference`, `ocv compare` and `ocv paper` end to end, and the report opened in
//! headless Chromium (Debian's `chromium`): every image must load and the tables must be
//! there. Without Chromium the browser check is skipped with a message, unless
//! `OCV_REQUIRE_CHROMIUM=1` (CI sets it) makes that a failure.

#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;
use common::ocv;
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ocv-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/builtin")
        .join(format!("{name}.xml"))
        .display()
        .to_string()
}

fn chromium() -> Option<String> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .map(str::to_string)
}

/// The DOM of `page` after it loaded, from headless Chromium.
fn dump_dom(browser: &str, page: &Path) -> String {
    let profile = temp("chromium-profile");
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--allow-file-access-from-files",
            "--virtual-time-budget=10000",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
        ])
        .arg(format!("file://{}", page.canonicalize().unwrap().display()))
        .output()
        .expect("chromium runs");
    let _ = std::fs::remove_dir_all(&profile);
    let dom = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success() && !dom.is_empty(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    dom
}

fn attr(dom: &str, name: &str) -> Option<usize> {
    let i = dom.find(&format!("{name}=\""))? + name.len() + 2;
    dom[i..].split('"').next()?.parse().ok()
}

fn check_in_browser(index: &Path) {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var("OCV_REQUIRE_CHROMIUM").as_deref() != Ok("1"),
            "OCV_REQUIRE_CHROMIUM=1 but no chromium is installed (apt-get install chromium)"
        );
        println!("skipped the browser check: no chromium (apt-get install chromium)");
        return;
    };
    let html = std::fs::read_to_string(index).unwrap();
    let images = html.matches("<img ").count();
    let dom = dump_dom(&browser, index);
    let total = attr(&dom, "data-images-total").expect("the page's load script ran");
    let loaded = attr(&dom, "data-images-loaded").unwrap();
    let failed = attr(&dom, "data-images-failed").unwrap();
    assert_eq!(total, images, "the browser saw {total} of {images} images");
    assert_eq!(failed, 0, "{failed} images failed to load in the browser");
    assert_eq!(loaded, images);
    assert!(dom.contains("<table>") && dom.contains("Perceptual error"));
    assert!(dom.contains(&format!("{images} of {images} images loaded")));
}

#[test]
fn compare_writes_a_report_that_opens_in_a_browser() {
    let dir = temp("compare");
    let cache = dir.join("cache");
    let out = dir.join("report");
    let (ok, stdout, stderr) = ocv(&[
        "compare",
        &scene("checkers"),
        "-D",
        "width=48",
        "-D",
        "height=40",
        "--spp",
        "2",
        "--spe",
        "16",
        "--methods",
        "mis,ocv,power,ocv@spe=4",
        "--ref-spp",
        "8",
        "--ref-passes",
        "4",
        "--cache",
        cache.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(ok, "{stderr}");
    for m in ["mis", "ocv", "power"] {
        assert!(
            stdout.contains(&format!("| checkers | {m} | equal samples | 16 | 2 |")),
            "{stdout}"
        );
        assert!(
            stdout.contains(&format!("| checkers | {m} | equal time |")),
            "{stdout}"
        );
    }
    // Plain direct is added (16 × 2 / 2 = 16 spp at equal samples), and SPE 4 gets 8 spp.
    assert!(
        stdout.contains("| checkers | direct | equal samples | — | 16 |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| checkers | ocv@spe=4 | equal samples | 4 | 8 |"),
        "{stdout}"
    );
    for f in [
        "index.html",
        "results.md",
        "results.csv",
        "results.json",
        "checkers/ocv.exr",
        "checkers/direct.exr",
        "checkers/ocv_spe4.exr",
        "viewer.html",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The viewer holds every shown image's data (its interaction is tested with
    // Playwright in python/tests/test_viewer.py).
    let viewer = std::fs::read_to_string(out.join("viewer.html")).unwrap();
    for label in ["\"reference\"", "\"ocv@spe=4\"", "\"direct\""] {
        assert!(viewer.contains(label), "{label} missing from viewer.html");
    }
    assert!(
        !viewer.contains("OCV-VIEWER-DATA"),
        "the data slot was not filled"
    );
    check_in_browser(&out.join("index.html"));
    // The reference is cached now: `ocv reference` with the same settings renders nothing.
    let (ok, _, stderr) = ocv(&[
        "reference",
        &scene("checkers"),
        "-D",
        "width=48",
        "-D",
        "height=40",
        "--spe",
        "16",
        "--ref-spp",
        "8",
        "--ref-passes",
        "4",
        "--cache",
        cache.to_str().unwrap(),
        "-o",
        dir.join("ref.exr").to_str().unwrap(),
        "-q",
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("(4 passes from the cache, 0 rendered now)"),
        "{stderr}"
    );
    assert!(dir.join("ref.exr").is_file() && dir.join("ref_variance.exr").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn paper_runs_one_scene_and_writes_the_side_by_side_table() {
    let dir = temp("paper");
    let out = dir.join("report");
    let (ok, stdout, stderr) = ocv(&[
        "paper",
        "--quick",
        "--only",
        "room,cbox",
        // References at a quarter of the quick preset's samples (room 48 spp, the Box 512):
        // the report's pipeline is what this checks, and the errors stay corrected for the
        // reference's noise; CI's run of the main command renders the preset's own. At the
        // preset's samples, `paper --quick --only room,cbox` took 132 s from an empty cache
        // and 31 s with its references cached (release build, a CI run busy beside it).
        "--ref-scale",
        "0.25",
        "--cache",
        dir.join("cache").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("| Room (room) | 18 | 5 | 37.4 / 43.2 | 0.75 / 0.68 | 0.907 |"),
        "{stdout}"
    );
    // The Box row: irrcache with MIS and OCV against path, our cells filled in.
    let boxrow = stdout
        .lines()
        .find(|l| l.starts_with("| Box, irradiance cache (cbox) | 18 | 9 | 196.5 / 207 | 4.90 / 4.00 | 0.816 | 1.053 | "))
        .unwrap_or_else(|| panic!("no Box row: {stdout}"));
    assert!(!boxrow.contains("not run"), "{boxrow}");
    assert!(
        boxrow.contains("path ahead") || boxrow.contains("OCV ahead"),
        "{boxrow}"
    );
    for m in [
        "irrcache@estimator=mis",
        "irrcache@estimator=ocv",
        "| path |",
    ] {
        assert!(
            stdout.contains(&format!("| cbox | {}", m.trim_start_matches("| "))),
            "{m}: {stdout}"
        );
    }
    assert!(stdout.contains("| Checks (checkers) | 64 | 4 | 172.8 / 180.8 | 0.60 / 0.48 | 0.800 | 1.046 | not run |"), "{stdout}");
    let md = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(md.contains("Paper OCV/MIS error"));
    assert!(
        md.contains("quick preset, references at 0.25× its samples"),
        "{md}"
    );
    // The references were rendered at a quarter of the preset's 160 and 2048 spp (room's
    // 40 rounded up to whole passes: 16 of 3).
    let json = std::fs::read_to_string(out.join("results.json")).unwrap();
    for spp in [48, 512] {
        assert!(
            json.contains(&format!("\"reference_spp\": {spp}")),
            "no reference of {spp} spp in results.json"
        );
    }
    check_in_browser(&out.join("index.html"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_evaluation_flags_fail_with_a_message() {
    let s = scene("checkers");
    for (args, want) in [
        (
            vec!["compare", s.as_str(), "--methods", "mis,nope"],
            "unknown method \"nope\"",
        ),
        (
            vec!["compare", s.as_str(), "--estimators", "mis,mis"],
            "listed twice",
        ),
        (
            vec!["compare", s.as_str(), "--methods", "direct@spe=8"],
            "setting of dms",
        ),
        (
            vec!["compare", s.as_str(), "--methods", "direct@nonsense=1"],
            "nonsense",
        ),
        (vec!["paper", "--methods", "ocv@spp=x"], "whole number"),
        (
            vec!["paper", "--quick", "--ref-scale", "0"],
            "--ref-scale must be a positive number",
        ),
        (
            vec!["paper", "--ref-scale", "NaN"],
            "--ref-scale must be a positive",
        ),
        (
            vec!["paper", "--ref-scale", "1e9"],
            "at most 16777216 are allowed",
        ),
        (
            vec!["compare", s.as_str(), "--budget-factor=-1"],
            "--budget-factor",
        ),
        (vec!["compare", s.as_str(), "--scale", "0"], "--scale"),
        (vec!["compare", s.as_str(), "--ref-spp", "1"], "ref-spp"),
        (vec!["compare", "/nonexistent.xml"], "nonexistent.xml"),
        (
            vec!["paper", "--scenes", "/nonexistent"],
            "no built-in scenes",
        ),
        (vec!["paper", "--only", "nope"], "unknown scene \"nope\""),
        (
            vec!["paper", "--statue", "/nonexistent.ply"],
            "does not exist",
        ),
        (vec!["paper", "--scale=-3"], "--scale"),
        (
            vec!["reference", s.as_str(), "-o", "x.png"],
            "must end in .exr",
        ),
    ] {
        let (ok, _, stderr) = ocv(&args);
        assert!(!ok, "{args:?} succeeded");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn sweep_writes_every_configuration_and_the_best_per_estimator() {
    let dir = temp("sweep");
    let out = dir.join("report");
    let cache = dir.join("cache");
    // The sweep's flags; the replay below repeats them.
    let sweep_args: Vec<String> = [
        "sweep",
        &scene("checkers"),
        "-D",
        "width=32",
        "-D",
        "height=24",
        "--budget",
        "0.05",
        "--estimators",
        "mis,ocv",
        "--spes",
        "2,8",
        "--ref-spp",
        "8",
        "--ref-passes",
        "4",
        "--cache",
        cache.to_str().unwrap(),
        "-q",
    ]
    .map(String::from)
    .to_vec();
    let run = |base: &[String], extra: &[&str]| {
        let mut a: Vec<&str> = base.iter().map(String::as_str).collect();
        a.extend(extra);
        ocv(&a)
    };
    let (ok, stdout, stderr) = run(&sweep_args, &["--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    for m in ["direct", "mis@spe=2", "mis@spe=8", "ocv@spe=2", "ocv@spe=8"] {
        assert!(
            stdout.contains(&format!("| checkers | {m} | equal time |")),
            "{m}: {stdout}"
        );
    }
    assert!(stdout.contains("| direct (plain) | — |"), "{stdout}");
    for f in [
        "index.html",
        "results.csv",
        "sweep_error.png",
        "sweep_efficiency.png",
        "checkers/direct.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    check_in_browser(&out.join("index.html"));
    // plan.json replays to the same errors and bias, on one thread.
    let plan = out.join("plan.json");
    let replayed = dir.join("replayed");
    let mut again = sweep_args.clone();
    again.extend(["--threads", "1", "--replay", plan.to_str().unwrap()].map(String::from));
    let (ok, _, stderr) = run(&again, &["--out", replayed.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let rows = |d: &std::path::Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("results.json")).unwrap())
                .unwrap();
        v["scenes"][0]["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                [
                    "method",
                    "spp",
                    "rel_mse",
                    "perceptual_error",
                    "bias_image_z",
                ]
                .map(|k| r[k].to_string())
                .join(" ")
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(&out), rows(&replayed));
    assert_eq!(rows(&out).len(), 5);
    // A plan of other configurations, a missing plan, and --ray without Python.
    let narrowed: Vec<String> = again
        .iter()
        .map(|a| if a == "2,8" { "2".into() } else { a.clone() })
        .collect();
    let (ok, _, stderr) = run(&narrowed, &["--out", replayed.to_str().unwrap()]);
    assert!(!ok && stderr.contains("@spe=8"), "{stderr}");
    let last = again.len() - 1;
    again[last] = "/nonexistent/plan.json".into();
    let (ok, _, stderr) = run(&again, &[]);
    assert!(
        !ok && stderr.contains("cannot read /nonexistent/plan.json"),
        "{stderr}"
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ocv"))
        .args(["sweep", &scene("checkers"), "--ray", "local"])
        .env("OCV_PYTHON", "/nonexistent/python3")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("OCV_PYTHON") && !stderr.contains("panicked"),
        "{stderr}"
    );
    for (args, want) in [
        (vec!["--spes", "0"], "--spes"),
        (vec!["--estimators", "nope"], "unknown estimator"),
        (vec!["--budget", "0"], "--budget"),
    ] {
        let mut a = vec!["sweep", "/nonexistent-but-flags-first.xml"];
        a.extend(args);
        let (ok, _, stderr) = ocv(&a);
        assert!(!ok && stderr.contains(want), "{a:?}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
