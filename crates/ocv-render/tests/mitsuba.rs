//! Cross-check against Mitsuba 3 (the peer): the same XML rendered by both with `direct`
//! must agree within noise.
//!
//! Each renderer makes K independent renders (different seeds / streams); per pixel and
//! channel the means are compared with Welch's t statistic using both renderers' variances
//! (t ≈ t-distributed with ≈ 2(K−1) degrees of freedom). Multiple comparisons: the count
//! of |t| > 3 must stay near its expectation, and at most one pixel may reach |t| > 8
//! (heavy-tailed pixels make single large values possible between correct renderers). The image means must agree
//! within 1% (relative).
//!
//! Mitsuba comes from `tools/mitsuba_render.py` with the Python found in
//! `$OCV_PEER_PYTHON` or `.venv-peer/bin/python` (see `.ci/run`). Without it the test is
//! skipped, unless `OCV_REQUIRE_MITSUBA=1` (CI), where it fails. Mitsuba's side of each
//! case is recorded in `tests/peer_record/data/` under a key of Mitsuba's version, the
//! script, the scene's content and the command line, and rendered again only when the key
//! changes (or with `OCV_PEER_RERENDER=1`; see [`peer_record`]); ours is rendered every run.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

use std::path::{Path, PathBuf};
use std::process::Command;

use ocv_render::image::Image;
use ocv_render::integrator::Integrator;
use ocv_render::render::render;
use ocv_render::scene::{load_file, LoadOptions};

mod peer_record;
use peer_record::stats;

const K: usize = 12;
const RES: u32 = 48;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn python() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("OCV_PEER_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let p = repo().join(".venv-peer/bin/python");
    p.exists().then_some(p)
}

/// The peer's Python, or `None` (the test is skipped) when there is none; with
/// `OCV_REQUIRE_MITSUBA` set (CI) a missing peer fails the test instead.
fn peer_or_skip() -> Option<PathBuf> {
    let py = python();
    if py.is_none() {
        assert!(
            std::env::var("OCV_REQUIRE_MITSUBA").is_err(),
            "OCV_REQUIRE_MITSUBA is set but no Mitsuba Python was found"
        );
        println!("skipped: no Mitsuba 3 Python (.venv-peer/bin/python or $OCV_PEER_PYTHON)");
    }
    py
}

/// Our integrator for a comparison: Mitsuba's `direct` or `path` (with `max_depth`), or
/// `dms` with an estimator (direct lighting, or at every path vertex: `DmsPath`).
#[derive(Clone, Copy)]
enum Ours {
    Direct,
    Dms(&'static str, u32),
    Path(i32),
    DmsPath(&'static str, u32, i32),
    /// Mitsuba's `volpath` (with `max_depth`), both sides.
    Volpath(i32),
    /// `path` (with `max_depth`) with `hide_emitters` on both sides.
    PathHidden(i32),
}

impl Ours {
    /// Mitsuba's integrator for the comparison and its parameters.
    fn peer(self) -> (&'static str, Vec<String>) {
        match self {
            Self::Direct => ("direct", Vec::new()),
            Self::Dms(..) => ("direct", vec!["hide_emitters=true".into()]),
            Self::Path(d) => ("path", vec![format!("max_depth={d}")]),
            Self::Volpath(d) => ("volpath", vec![format!("max_depth={d}")]),
            Self::PathHidden(d) => (
                "path",
                vec![format!("max_depth={d}"), "hide_emitters=true".into()],
            ),
            Self::DmsPath(_, _, d) => (
                "path",
                vec![format!("max_depth={d}"), "hide_emitters=true".into()],
            ),
        }
    }
}

fn compare(
    label: &str,
    scene: &Path,
    spp: u32,
    ours_as: Ours,
    py: &Path,
    tmp: &Path,
) -> Result<(), String> {
    compare_on(Peer::SCALAR, label, scene, spp, ours_as, py, tmp)
}

/// How the peer renders: Mitsuba's variant (`scalar_rgb`, `llvm_ad_rgb`) and whether both
/// sides replace the scene's reconstruction filter with a box.
#[derive(Clone, Copy)]
struct Peer {
    variant: &'static str,
    box_filter: bool,
    /// Largest relative difference of the image means (the test must resolve it: the
    /// difference's relative standard error at most 0.3 of it).
    mean_bound: f64,
}

impl Peer {
    const SCALAR: Self = Self {
        variant: "scalar_rgb",
        box_filter: false,
        mean_bound: 0.01,
    };
}

/// [`compare`] with the peer rendering as `peer` says.
fn compare_on(
    peer_as: Peer,
    label: &str,
    scene: &Path,
    spp: u32,
    ours_as: Ours,
    py: &Path,
    tmp: &Path,
) -> Result<(), String> {
    let dms = |estimator: &str, spe: u32, depth: Option<i32>| {
        let mut p = vec![
            ("estimator".to_string(), estimator.to_string()),
            ("spe".into(), spe.to_string()),
            ("hide_emitters".into(), "true".into()),
        ];
        if let Some(d) = depth {
            p.push(("max_depth".into(), d.to_string()));
        }
        // Similar work per pixel: one estimate of SPE samples per camera sample.
        ((2 * spp / spe).max(4), ("dms".to_string(), p))
    };
    let (ours_spp, integrator) = match ours_as {
        Ours::Direct => (spp, ("direct".to_string(), Vec::new())),
        Ours::Dms(estimator, spe) => dms(estimator, spe, None),
        Ours::Path(d) => (
            spp,
            (
                "path".to_string(),
                vec![("max_depth".into(), d.to_string())],
            ),
        ),
        Ours::DmsPath(estimator, spe, d) => dms(estimator, spe, Some(d)),
        Ours::Volpath(d) => (
            spp,
            (
                "volpath".to_string(),
                vec![("max_depth".into(), d.to_string())],
            ),
        ),
        Ours::PathHidden(d) => (
            spp,
            (
                "path".to_string(),
                vec![
                    ("max_depth".into(), d.to_string()),
                    ("hide_emitters".into(), "true".into()),
                ],
            ),
        ),
    };
    let opts = LoadOptions {
        integrator: Some(integrator),
        spp: Some(ours_spp),
        width: Some(RES),
        height: Some(RES),
        filter: peer_as.box_filter.then_some(ocv_render::film::Filter::Box),
        ..Default::default()
    };
    let s = load_file(scene, &opts).map_err(|e| e.to_string())?;

    let seeds: Vec<String> = (0..K).map(|k| k.to_string()).collect();
    let (peer, peer_params) = ours_as.peer();
    // Comparisons of `dms` hide directly seen emitters on both sides: their pixel
    // coverage noise would drown the lighting estimates being compared.
    let mut args: Vec<String> = Vec::new();
    for p in peer_params {
        args.extend(["--param".into(), p]);
    }
    if peer_as.box_filter {
        args.push("--box-filter".into());
    }
    for (flag, value) in [
        ("--integrator", peer.to_string()),
        ("--spp", spp.to_string()),
        ("--width", RES.to_string()),
        ("--height", RES.to_string()),
        ("--seeds", seeds.join(",")),
        ("--variant", peer_as.variant.to_string()),
    ] {
        args.extend([flag.to_string(), value]);
    }
    let theirs = peer_record::peer_stats(
        py,
        &repo().join("tools/mitsuba_render.py"),
        scene,
        s.content_hash,
        &args,
        K,
        (RES as usize, RES as usize),
        tmp,
        label,
    )?;
    let (ma, va) = (&theirs.0, &theirs.1);

    let integrator = Integrator::from_scene(&s).map_err(|e| e.to_string())?;
    let ours: Vec<Image> = (0..K as u64)
        .map(|k| render(&s, &integrator, 0, k, &|_, _| {}).map(|r| r.0))
        .collect::<Result<_, _>>()?;
    let (mb, vb) = stats(&ours);
    let image_mean: Vec<f64> = (0..3)
        .map(|c| ma.iter().map(|p| p[c].abs()).sum::<f64>() / ma.len() as f64)
        .collect();
    let (mut over3, mut over8, mut worst, mut worst_at, mut tests) =
        (0usize, 0usize, 0.0f64, 0usize, 0usize);
    for i in 0..ma.len() {
        // The three channels of a pixel see the same paths: one heavy pixel is one pixel
        // over the |t| > 8 bound, not three.
        let mut pixel_over8 = false;
        for c in 0..3 {
            // Mitsuba computes in f32: differences below f32 resolution (1e-6 of the
            // pixel) or f32 geometric leaks (1e-5 of the image mean, seen where a light
            // sits flush with a wall) are not evidence of bias.
            let floor = 1e-6 * ma[i][c].abs().max(mb[i][c].abs()) + 1e-5 * image_mean[c];
            let v = va[i][c] + vb[i][c] + floor * floor;
            let d = ma[i][c] - mb[i][c];
            let t = if v > 0.0 { d / v.sqrt() } else { 0.0 };
            tests += 1;
            if t.abs() > 3.0 {
                over3 += 1;
            }
            if t.abs() > 8.0 {
                pixel_over8 = true;
            }
            if t.abs() > worst {
                worst = t.abs();
                worst_at = i;
            }
        }
        over8 += usize::from(pixel_over8);
    }
    let mean_a: Vec<f64> = (0..3)
        .map(|c| ma.iter().map(|p| p[c]).sum::<f64>() / ma.len() as f64)
        .collect();
    let mean_b: Vec<f64> = (0..3)
        .map(|c| mb.iter().map(|p| p[c]).sum::<f64>() / mb.len() as f64)
        .collect();
    let rel: Vec<f64> = (0..3)
        .map(|c| (mean_a[c] - mean_b[c]).abs() / mean_a[c].abs().max(1e-12))
        .collect();
    // Standard error of the difference of the image means.
    let n = ma.len() as f64;
    let z_mean: Vec<f64> = (0..3)
        .map(|c| {
            let se = (va.iter().zip(&vb).map(|(a, b)| a[c] + b[c]).sum::<f64>()).sqrt() / n;
            (mean_a[c] - mean_b[c]) / se.max(1e-300)
        })
        .collect();
    // P(|t| > 3) for ≈ 2(K−1) = 22 degrees of freedom is ≈ 0.0066.
    let expected = 0.0066 * tests as f64;
    println!(
        "{label:10} Mitsuba mean {mean_a:.5?}, ocv mean {mean_b:.5?}, relative difference {rel:.4?} (z {z_mean:.2?}); |t| > 3 in {over3} of {tests} (expected ≈ {expected:.0}); max |t| {worst:.2} at pixel ({}, {})",
        worst_at % RES as usize,
        worst_at / RES as usize
    );
    let mut problems = Vec::new();
    let bound = peer_as.mean_bound;
    if rel.iter().any(|r| *r > bound) {
        problems.push(format!("image means differ by {rel:?}"));
    }
    // The bound must be able to fail: the noise of the difference must be well below it.
    let se_rel: Vec<f64> = (0..3)
        .map(|c| (rel[c] / z_mean[c].abs().max(1e-300)).min(1.0))
        .collect();
    if se_rel.iter().any(|s| *s > 0.3 * bound) {
        problems.push(format!(
            "too noisy to resolve {}%: relative standard error {se_rel:.4?}; raise the samples",
            100.0 * bound
        ));
    }
    if over3 as f64 > 3.0 * expected + 10.0 {
        problems.push(format!(
            "{over3} pixels with |t| > 3, expected ≈ {expected:.0}"
        ));
    }
    // Pixel values are heavy-tailed (a rare bright path in one of K renders), which makes
    // t heavier-tailed than Student's: a single |t| > 8 was seen in CI between two correct
    // renderers (Mitsuba's renders also vary from run to run). More than one is a failure.
    if over8 > 1 {
        problems.push(format!("{over8} pixels with |t| > 8 (worst {worst:.2})"));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("{label}: {}", problems.join("; ")))
    }
}

#[test]
fn agrees_with_mitsuba_direct() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("ocv-mitsuba-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // Samples per pixel per render, enough to resolve 1% in the image mean.
    let mut scenes: Vec<(&str, PathBuf, u32)> = vec![
        (
            "materials",
            repo().join("scenes/crosscheck/materials.xml"),
            64,
        ),
        ("meshes", repo().join("scenes/crosscheck/meshes.xml"), 32),
        ("lights", repo().join("scenes/crosscheck/lights.xml"), 384),
        ("glass", repo().join("scenes/crosscheck/glass.xml"), 64),
    ];
    let cbox = repo().join("../shared/data/scenes/cornell-box/scene.xml");
    if cbox.exists() {
        scenes.push(("cbox", cbox, 192));
    } else {
        println!("note: ../shared/data is absent; the Cornell box is not compared");
    }
    let failures: Vec<String> = scenes
        .iter()
        .filter_map(|(label, path, spp)| compare(label, path, *spp, Ours::Direct, &py, &tmp).err())
        .collect();
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `path` (and `dms` at every vertex) against Mitsuba's `path`, and `volpath` against
/// Mitsuba's `volpath`: the shared Cornell box and the cross-check scenes with glossy,
/// Dirac and thin-glass surfaces.
#[test]
fn agrees_with_mitsuba_path() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("ocv-mitsuba-path-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let glass = repo().join("scenes/crosscheck/glass.xml");
    let materials = repo().join("scenes/crosscheck/materials.xml");
    let mut cases: Vec<(String, PathBuf, u32, Ours)> = vec![
        ("glass-path".into(), glass.clone(), 64, Ours::Path(-1)),
        // Thin panes are null surfaces for `volpath`: its shadow rays cross them.
        ("glass-volpath".into(), glass.clone(), 64, Ours::Volpath(-1)),
        (
            "materials-path".into(),
            materials.clone(),
            128,
            Ours::Path(-1),
        ),
        ("materials-path3".into(), materials, 128, Ours::Path(3)),
        (
            "glass-dmspath".into(),
            glass,
            64,
            Ours::DmsPath("ocv-carry", 8, -1),
        ),
    ];
    let cbox = repo().join("../shared/data/scenes/cornell-box/scene.xml");
    if cbox.exists() {
        cases.push(("cbox-path".into(), cbox.clone(), 128, Ours::Path(-1)));
        cases.push((
            "cbox-dmspath".into(),
            cbox,
            128,
            Ours::DmsPath("ocv-carry", 8, -1),
        ));
    } else {
        println!("note: ../shared/data is absent; the Cornell box is not compared");
    }
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|(label, path, spp, ours)| compare(label, path, *spp, *ours, &py, &tmp).err())
        .collect();
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn dms_estimators_converge_to_mitsuba_direct() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("ocv-mitsuba-dms-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut cases: Vec<(String, PathBuf, u32, Ours)> = Vec::new();
    let lights = repo().join("scenes/crosscheck/lights.xml");
    let materials = repo().join("scenes/crosscheck/materials.xml");
    for (e, spe) in [("mis", 16), ("ocv-unbiased", 24), ("ocv", 16)] {
        cases.push((
            format!("lights-{e}"),
            lights.clone(),
            192,
            Ours::Dms(e, spe),
        ));
    }
    cases.push(("materials-ocv".into(), materials, 64, Ours::Dms("ocv", 16)));
    let glass = repo().join("scenes/crosscheck/glass.xml");
    cases.push(("glass-ocv".into(), glass, 64, Ours::Dms("ocv", 16)));
    let cbox = repo().join("../shared/data/scenes/cornell-box/scene.xml");
    if cbox.exists() {
        cases.push(("cbox-ocv".into(), cbox.clone(), 192, Ours::Dms("ocv", 16)));
        cases.push(("cbox-mis".into(), cbox, 192, Ours::Dms("mis", 16)));
    }
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|(label, path, spp, ours)| compare(label, path, *spp, *ours, &py, &tmp).err())
        .collect();
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The plugins and file rules public scenes need (issue 15): `envmap` (with `dms`'s
/// estimators: the environment as a mixture component), smooth `dielectric`,
/// `directional` and `spot` lights, and Mitsuba's file resolution with fragments, each
/// with `direct`, `path` and `dms` against Mitsuba's `direct` and `path`.
#[test]
fn agrees_with_mitsuba_on_real_scene_plugins() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let dielectric = repo().join("scenes/crosscheck/dielectric.xml");
    let delta = repo().join("scenes/crosscheck/delta-lights.xml");
    let fragments = repo().join("scenes/crosscheck/fragments/scene.xml");
    let envmap = repo().join("scenes/crosscheck/envmap.xml");
    let cases: Vec<(&str, &PathBuf, u32, Ours)> = vec![
        ("envmap-direct", &envmap, 64, Ours::Direct),
        ("envmap-path", &envmap, 64, Ours::Path(-1)),
        ("envmap-mis", &envmap, 64, Ours::Dms("mis", 16)),
        (
            "envmap-ocv-unbiased",
            &envmap,
            64,
            Ours::Dms("ocv-unbiased", 16),
        ),
        ("envmap-ocv-carry", &envmap, 64, Ours::Dms("ocv-carry", 8)),
        ("dielectric-direct", &dielectric, 256, Ours::Direct),
        ("dielectric-path", &dielectric, 256, Ours::Path(-1)),
        // 384: with the cube lifted off the floor (see the scene) the red channel's
        // relative standard error was 0.0030 at 256, at the bound of the 1% check.
        (
            "dielectric-dmspath",
            &dielectric,
            384,
            Ours::DmsPath("ocv-carry", 8, -1),
        ),
        ("delta-lights-direct", &delta, 64, Ours::Direct),
        ("delta-lights-path", &delta, 64, Ours::Path(-1)),
        ("delta-lights-ocv", &delta, 64, Ours::Dms("ocv", 16)),
        ("fragments-path", &fragments, 64, Ours::Path(-1)),
    ];
    compare_all("wild", &cases, &py);
}

/// `bumpmap` and `normalmap` (issue 15) on floors, spheres, a mesh with texture
/// coordinates and vertex normals, and a mirror (Dirac lobes through the perturbed frame),
/// with `direct`, `path` and `dms` against Mitsuba's `direct` and `path`. Without
/// Mitsuba's shadowing term the image is 1.4% brighter (cells up to 5%), which this test
/// sees.
#[test]
fn agrees_with_mitsuba_on_bump_and_normal_maps() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let bumps = repo().join("scenes/crosscheck/bumps.xml");
    compare_all(
        "bumps",
        &[
            ("bumps-direct", &bumps, 64, Ours::Direct),
            ("bumps-path", &bumps, 64, Ours::Path(-1)),
            ("bumps-ocv-carry", &bumps, 64, Ours::Dms("ocv-carry", 8)),
        ],
        &py,
    );
}

/// Bitterli's public scenes (issue 15), committed unchanged (CC0, `scenes/bitterli`): Veach's
/// MIS plates (rough conductors of four roughnesses, four sphere lights) and Veach's
/// bidirectional room (a lamp of glass around its light, a rough-metal teapot, OBJ meshes),
/// with `path` (and `dms` on the plates), emitters hidden from the camera (the
/// plates' small bright spheres in view would drown the comparison in pixel-coverage
/// noise). The files name an integrator of their own repository; both sides replace it.
#[test]
fn agrees_with_mitsuba_on_bitterli_scenes() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let plates = repo().join("scenes/bitterli/veach-mis/scene.xml");
    let bidir = repo().join("scenes/bitterli/veach-bidir/scene.xml");
    // With a box filter on both sides: both scenes use `tent`, which Mitsuba's scalar
    // variants evaluate from a 31-entry table (`eval_discretized`, each entry the value
    // at the left end of its bin), a slightly wider filter than the tent itself. At 1024
    // spp the per-pixel test saw it (214 pixels at |t| > 3 where 46 are expected, on
    // edges and gradients); with `llvm_ad_rgb`, which evaluates the filter exactly as
    // `ocv` does, the count was as expected (78 of 6912 at 6 seeds, ≈ 92 expected). The
    // tent itself is checked on the shared Cornell box, where the difference is below noise.
    compare_all_on(
        // Image means within 3%: the highlights of the smallest lights are rare, bright
        // samples whose heavy tail keeps the mean's standard error at 0.4–0.7% whatever
        // the samples (1024 and 2048 spp measured the same); the per-pixel test is the
        // sharper one here.
        Peer {
            variant: "scalar_rgb",
            box_filter: true,
            mean_bound: 0.03,
        },
        "bitterli",
        &[
            ("veach-mis-path", &plates, 512, Ours::PathHidden(-1)),
            (
                "veach-mis-ocv-carry",
                &plates,
                1024,
                Ours::Dms("ocv-carry", 8),
            ),
            // The room is lit through the lamp's glass: `path` (direct light alone is
            // a few noisy patches).
            ("veach-bidir-path", &bidir, 512, Ours::PathHidden(7)),
        ],
        &py,
    );
}

/// Every case compared (in a temporary folder named after `tag`); one failure message per
/// case that disagrees.
fn compare_all(tag: &str, cases: &[(&str, &PathBuf, u32, Ours)], py: &Path) {
    compare_all_on(Peer::SCALAR, tag, cases, py);
}

/// [`compare_all`] with the peer rendering as `peer` says.
fn compare_all_on(peer: Peer, tag: &str, cases: &[(&str, &PathBuf, u32, Ours)], py: &Path) {
    let tmp = std::env::temp_dir().join(format!("ocv-mitsuba-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|(label, path, spp, ours)| {
            compare_on(peer, label, path, *spp, *ours, py, &tmp).err()
        })
        .collect();
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `shapegroup` and `instance` (issue 15): a group of a mesh, a sphere and a rectangle placed
/// four times with rotations, a uniform scale and translations (a non-uniform one would make
/// Mitsuba's sphere an ellipsoid, which is refused: see `scene_errors`).
#[test]
fn agrees_with_mitsuba_on_instances() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let scene = repo().join("scenes/crosscheck/instances.xml");
    compare_all(
        "instances",
        &[
            ("instances-direct", &scene, 64, Ours::Direct),
            ("instances-path", &scene, 64, Ours::Path(-1)),
        ],
        &py,
    );
}

/// Wavelength:value and uniform spectra (issue 15): our conversion to RGB equals Mitsuba 3's
/// `spectrum_list_to_srgb` for reflectances, unbounded values and emission, and a scene
/// made of spectra renders as Mitsuba renders it.
#[test]
fn agrees_with_mitsuba_on_spectra() {
    use ocv_render::spectrum::{list_to_srgb, Use};
    let Some(py) = peer_or_skip() else {
        return;
    };
    let spectra: [&[(f64, f64)]; 3] = [
        &[(400.0, 0.78), (500.0, 0.78), (600.0, 0.78), (700.0, 0.78)],
        &[
            (400.0, 0.04),
            (550.0, 0.063),
            (600.0, 0.287),
            (650.0, 0.61),
            (700.0, 0.642),
        ],
        &[(400.0, 0.0), (500.0, 8.0), (600.0, 15.6), (700.0, 18.4)],
    ];
    // (bounded, d65) as Mitsuba's parser passes them for each use.
    let uses = [
        (Use::Reflectance, true, true),
        (Use::Unbounded, false, true),
        (Use::Emission, false, false),
    ];
    let mut script = String::from(
        "import mitsuba as mi\nmi.set_variant('scalar_rgb')\nmi.set_log_level(mi.LogLevel.Error)\n",
    );
    for s in &spectra {
        let (w, v): (Vec<f64>, Vec<f64>) = s.iter().copied().unzip();
        for (_, bounded, d65) in uses {
            let b = |x: bool| if x { "True" } else { "False" };
            script += &format!(
                "c = mi.spectrum_list_to_srgb({w:?}, {v:?}, {}, {})\nprint(c[0], c[1], c[2])\n",
                b(bounded),
                b(d65)
            );
        }
    }
    let out = Command::new(&py).args(["-c", &script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Vec<Vec<f64>> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect();
    let mut i = 0;
    for s in &spectra {
        for (u, _, _) in uses {
            let ours = list_to_srgb(s, u).to_array();
            for c in 0..3 {
                // Mitsuba integrates in single precision.
                assert!(
                    (ours[c] - theirs[i][c]).abs() <= 2e-5 * theirs[i][c].abs().max(1.0),
                    "{s:?} as {u:?}: ours {ours:?}, Mitsuba {:?}",
                    theirs[i]
                );
            }
            i += 1;
        }
    }
    let scene = repo().join("scenes/crosscheck/spectra.xml");
    compare_all(
        "spectra",
        &[
            ("spectra-direct", &scene, 64, Ours::Direct),
            ("spectra-path", &scene, 64, Ours::Path(-1)),
        ],
        &py,
    );
}

/// A scene in Mitsuba 0.6's dialect (issue 15), upgraded by both parsers: camelCase names,
/// `diffuseReflectance` of `diffuse`, a texture's `uscale`/`vscale`/`uoffset`.
#[test]
fn agrees_with_mitsuba_on_a_version_0_6_scene() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let scene = repo().join("scenes/crosscheck/legacy-0.6.xml");
    compare_all(
        "legacy",
        &[
            ("legacy-direct", &scene, 64, Ours::Direct),
            ("legacy-path", &scene, 64, Ours::Path(-1)),
        ],
        &py,
    );
}

/// `mask` (issue 15): a fence of opacity 1 / 0.2 between the light and the floor, a
/// half-transparent sphere and a masked metal pane, with Mitsuba's rules (camera and
/// sampled rays pass through along the null lobe; shadow rays are blocked in `direct`,
/// `path` and `dms`, and attenuated by `1 − opacity` in `volpath`).
#[test]
fn agrees_with_mitsuba_on_masks() {
    let Some(py) = peer_or_skip() else {
        return;
    };
    let scene = repo().join("scenes/crosscheck/masks.xml");
    compare_all(
        "masks",
        &[
            ("masks-direct", &scene, 64, Ours::Direct),
            ("masks-path", &scene, 256, Ours::Path(-1)),
            ("masks-ocv-carry", &scene, 64, Ours::Dms("ocv-carry", 8)),
            ("masks-volpath", &scene, 128, Ours::Volpath(-1)),
            ("masks-volpath2", &scene, 64, Ours::Volpath(2)),
        ],
        &py,
    );
}
