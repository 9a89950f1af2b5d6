//! The `ocv` program end to end: a small run works, bad flags fail with a clear message
//! and a non-zero exit code, never a panic.

#![allow(
    clippy::expect_used,
    reason = "a test helper: failing to start the binary fails the test"
)]
use std::process::Command;

fn ocv(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ocv"))
        .args(args)
        .output()
        .expect("the ocv binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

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
    assert_eq!(lines.len(), 1 + 6, "{stdout}");
    assert!(lines[1..].iter().all(|l| l.starts_with("square-triangle,")));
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
