//! Refactoring guard: small renders of the built-in scenes with every integrator and
//! estimator must stay bit-identical to the hashes recorded in `tests/golden/hashes.txt`
//! (recorded before the architecture change of issue 12). A change that alters an image
//! on purpose re-records them with `OCV_RECORD_GOLDEN=1 cargo test --test golden_images`
//! and says why in its commit.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ocv_render::integrator::Integrator;
use ocv_render::render::{render_pass, Pass};
use ocv_render::scene::{load_file, LoadOptions};

/// (scene, integrator, params, width, height, spp).
type Case = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
    u32,
    u32,
    u32,
);

const CASES: &[Case] = &[
    ("veach-plates", "direct", &[], 48, 32, 4),
    (
        "veach-plates",
        "dms",
        &[("estimator", "mis"), ("spe", "16")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "ocv"), ("spe", "16")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "ocv-unbiased"), ("spe", "16")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "omis"), ("spe", "16")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "power"), ("spe", "16")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "single"), ("spe", "16")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "mis"), ("spe", "16"), ("bsdf_weight", "0")],
        48,
        32,
        2,
    ),
    (
        "veach-plates",
        "dms",
        &[("estimator", "cs"), ("spe", "16")],
        48,
        32,
        2,
    ),
    ("checkers", "direct", &[], 40, 40, 4),
    (
        "checkers",
        "dms",
        &[("estimator", "ocv"), ("spe", "8")],
        40,
        40,
        2,
    ),
    (
        "room",
        "dms",
        &[("estimator", "mis"), ("spe", "18")],
        40,
        30,
        2,
    ),
    (
        "room",
        "dms",
        &[("estimator", "ocv"), ("spe", "18")],
        40,
        30,
        2,
    ),
    ("cbox", "direct", &[], 32, 32, 4),
    (
        "cbox",
        "dms",
        &[("estimator", "ocv"), ("spe", "18")],
        32,
        32,
        2,
    ),
    (
        "buddha",
        "dms",
        &[("estimator", "ocv"), ("spe", "16")],
        24,
        48,
        2,
    ),
];

fn builtin(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/builtin")
        .join(format!("{name}.xml"))
}

/// FNV-1a over the bits of the image, its variance and its AOVs.
fn fnv(acc: &mut u64, v: f64) {
    for b in v.to_bits().to_le_bytes() {
        *acc ^= u64::from(b);
        *acc = acc.wrapping_mul(0x0100_0000_01b3);
    }
}

fn case_line(case: &Case) -> String {
    let (scene, integrator, params, w, h, spp) = *case;
    let opts = LoadOptions {
        integrator: Some((
            integrator.to_string(),
            params
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        )),
        width: Some(w),
        height: Some(h),
        spp: Some(spp),
        ..LoadOptions::default()
    };
    let s = load_file(&builtin(scene), &opts).unwrap_or_else(|e| panic!("{scene}: {e}"));
    let pass = Pass {
        first: 0,
        spp,
        count: spp,
        stream: 0,
        aov: true,
        last: false,
    };
    let r = render_pass(
        &s,
        &Integrator::from_scene(&s).unwrap(),
        &pass,
        2,
        &|_, _| {},
        &AtomicBool::new(false),
    )
    .unwrap();
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for v in r.image.data.iter().chain(&r.variance.data) {
        for c in v {
            fnv(&mut hash, *c);
        }
    }
    for (name, a) in &r.aovs {
        for b in name.bytes() {
            fnv(&mut hash, f64::from(b));
        }
        for v in a {
            fnv(&mut hash, *v);
        }
    }
    let label: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    format!(
        "{scene} {integrator} {} {w}x{h}x{spp} {hash:016x}",
        label.join(",")
    )
}

#[test]
fn renders_match_the_recorded_hashes() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/hashes.txt");
    let lines: Vec<String> = CASES.iter().map(case_line).collect();
    if std::env::var_os("OCV_RECORD_GOLDEN").is_some() {
        std::fs::write(&file, lines.join("\n") + "\n").unwrap();
        return;
    }
    let recorded = std::fs::read_to_string(&file).unwrap();
    let recorded: Vec<&str> = recorded.lines().collect();
    let bad: Vec<String> = lines
        .iter()
        .zip(&recorded)
        .filter(|(now, then)| now != then)
        .map(|(now, then)| format!("now {now}\n was {then}"))
        .collect();
    assert!(bad.is_empty(), "images changed:\n{}", bad.join("\n"));
    assert_eq!(
        lines.len(),
        recorded.len(),
        "cases and recorded hashes differ in number"
    );
}
