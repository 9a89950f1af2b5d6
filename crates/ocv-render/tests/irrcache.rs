//! `irrcache` against closed forms and against `path`, with noise-aware tolerances.
//!
//! - A diffuse plane under a rectangle light, direct lighting only (`max_depth` 2): every
//!   record's irradiance matches the closed form at its position (each within 5 standard
//!   errors of the mean, over independent fills), and the interpolated cache between
//!   records is off by little more than the records' own noise.
//! - Ward & Heckbert's gradients match finite differences of the closed form
//!   (translational) and of a quadrature of the irradiance with tilted normals
//!   (rotational).
//! - The Cornell box with global illumination: as Ward's a falls, the image converges to
//!   a `path` reference (relative error of the image falls; the image mean agrees).
//! - The same records and the same bits for any thread count; and a second stream fills a
//!   new cache.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use std::f64::consts::PI;
use std::path::Path;

use ocv_render::image::Image;
use ocv_render::integrator::{Integrator, IrrcacheSettings};
use ocv_render::math::Vec3;
use ocv_render::render::render;
use ocv_render::scene::{load_file, LoadOptions, Scene};

fn params(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter()
        .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
        .collect()
}

/// Irradiance at the origin from the parallel rectangle [0, x] × [0, y] at height `h`
/// (radiance 1), for x, y ≥ 0: the corner form factor times π.
fn corner(x: f64, y: f64, h: f64) -> f64 {
    let (a, b) = (x / h, y / h);
    0.5 * (a / (1.0 + a * a).sqrt() * (b / (1.0 + a * a).sqrt()).atan()
        + b / (1.0 + b * b).sqrt() * (a / (1.0 + b * b).sqrt()).atan())
}

/// Irradiance at `(px, py, 0)` (normal +z) from the rectangle [−a, a] × [−b, b] at
/// height `h` facing down with radiance `l`: four signed corner rectangles.
fn rectangle_irradiance(px: f64, py: f64, a: f64, b: f64, h: f64, l: f64) -> f64 {
    let g = |x: f64, y: f64| x.signum() * y.signum() * corner(x.abs(), y.abs(), h);
    let (x1, x2, y1, y2) = (-a - px, a - px, -b - py, b - py);
    l * (g(x2, y2) - g(x1, y2) - g(x2, y1) + g(x1, y1))
}

const LIGHT: (f64, f64, f64, f64) = (0.6, 0.4, 1.0, 3.0);

fn plane_scene() -> Scene {
    let (a, b, h, l) = LIGHT;
    common::scene(&format!(
        r#"<scene version="3.0.0">
        <sensor type="perspective"><float name="fov" value="60"/>
            <transform name="to_world"><lookat origin="0,-2.2,0.9" target="0,0,0" up="0,0,1"/></transform>
            <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="1"/></sampler></sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
            <bsdf type="diffuse"><float name="reflectance" value="0.5"/></bsdf></shape>
        <shape type="rectangle"><transform name="to_world"><scale x="{a}" y="{b}" z="1"/><rotate x="1" angle="180"/><translate z="{h}"/></transform>
           <emitter type="area"><rgb name="radiance" value="{l}"/></emitter></shape>
        </scene>"#
    ))
}

fn irrcache(scene: &Scene, list: &[(&str, &str)]) -> IrrcacheSettings {
    match Integrator::build(scene, "irrcache", &params(list)).unwrap() {
        Integrator::Irrcache(s) => s,
        other => panic!("built {}", other.name()),
    }
}

#[test]
fn records_and_lookups_match_the_closed_form_on_a_plane() {
    let scene = plane_scene();
    let (a, b, h, l) = LIGHT;
    let want = |p: Vec3| rectangle_irradiance(p.x, p.y, a, b, h, l) / PI;
    let settings = [
        ("max_depth", "2"),
        ("estimator", "mis"),
        ("spe", "256"),
        ("max_error", "0.1"),
        ("min_pixel_spacing", "0.5"),
        ("max_pixel_spacing", "1.5"),
        ("indirect_samples", "16"),
    ];
    // Per-record relative errors over K independent fills (streams): their mean must be 0
    // within its standard error, and the spread must be what one estimate has.
    let k = 6;
    let mut rel = Vec::new();
    for stream in 0..k {
        let ic = irrcache(&scene, &settings);
        let integrator = Integrator::Irrcache(ic.clone());
        render(&scene, &integrator, 2, stream, &|_, _| {}).unwrap();
        let cache = ic.current_cache().unwrap();
        assert!(cache.records.len() > 20, "{} records", cache.records.len());
        for r in &cache.records {
            assert!((r.n.z - 1.0).abs() < 1e-9, "record normal {:?}", r.n);
            rel.push(r.e[0] / want(r.p) - 1.0);
        }
        // Between records: the interpolated value along a line across the lit area.
        let (mut sum, mut abs, mut m) = (0.0, 0.0, 0.0);
        for i in 0..100 {
            let p = Vec3::new(-0.8 + 0.016 * i as f64, 0.4 - 0.008 * i as f64, 0.0);
            if let Some(e) = cache.lookup(p, Vec3::new(0.0, 0.0, 1.0), 0.1, false) {
                let d = e[0] / want(p) - 1.0;
                (sum, abs, m) = (sum + d, abs + d.abs(), m + 1.0);
            }
        }
        println!(
            "stream {stream}: {} records; {m} lookups, mean error {:.4}, mean |error| {:.4}",
            cache.records.len(),
            sum / m,
            abs / m
        );
        assert!(m > 50.0, "only {m} of 100 points found records");
        // A record's own noise plus what interpolating a smooth E costs.
        let own: Vec<f64> = rel
            .iter()
            .rev()
            .take(cache.records.len())
            .copied()
            .collect();
        let own_abs = own.iter().map(|d| d.abs()).sum::<f64>() / own.len() as f64;
        println!("  records: mean |error| {own_abs:.4}");
        // Interpolating a smooth E between dense records adds little to their own noise.
        assert!(
            abs / m < 1.5 * own_abs + 0.01,
            "interpolated irradiance off by {} on average, the records by {own_abs}",
            abs / m
        );
    }
    let n = rel.len() as f64;
    let mean = rel.iter().sum::<f64>() / n;
    let sd = (rel.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    println!(
        "{} records: relative error {mean:.5} ± {:.5} (sd {sd:.4})",
        rel.len(),
        sd / n.sqrt()
    );
    assert!(
        mean.abs() < 5.0 * sd / n.sqrt() + 1e-4,
        "records are biased: {mean}"
    );
}

fn cbox(size: u32, spp: u32) -> Scene {
    let mut opts = LoadOptions::default();
    for (k, v) in [("width", size), ("height", size), ("spp", spp)] {
        opts.params.insert(k.into(), v.to_string());
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin/cbox.xml");
    load_file(&path, &opts).unwrap()
}

fn rel_mse(img: &Image, reference: &Image) -> f64 {
    let lum = |p: &[f64; 3]| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    img.data
        .iter()
        .zip(&reference.data)
        .map(|(a, b)| (lum(a) - lum(b)).powi(2) / (lum(b).powi(2) + 1e-2))
        .sum::<f64>()
        / img.data.len() as f64
}

fn mean_lum(img: &Image) -> f64 {
    img.data
        .iter()
        .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2])
        .sum::<f64>()
        / img.data.len() as f64
}

#[test]
fn converges_to_path_as_the_accuracy_parameter_falls() {
    // Emitters hidden from the camera in both: at 4 spp, how many camera samples land on
    // the small light's edge pixels moved the image mean by 3.5-4.7% from stream to
    // stream (measured over 8 streams), more than the 2% checked below; hidden, by 0.7%.
    // What is left is the cache's own error.
    let reference_scene = cbox(24, 2048);
    let path = Integrator::build(
        &reference_scene,
        "path",
        &params(&[("hide_emitters", "true")]),
    )
    .unwrap();
    let (reference, _) = render(&reference_scene, &path, 2, 99, &|_, _| {}).unwrap();
    let scene = cbox(24, 4);
    let mut errors = Vec::new();
    for a in ["0.8", "0.3", "0.1"] {
        let ic = Integrator::build(
            &scene,
            "irrcache",
            &params(&[
                ("max_error", a),
                ("min_pixel_spacing", "0.5"),
                ("estimator", "mis"),
                ("spe", "32"),
                ("indirect_samples", "128"),
                ("hide_emitters", "true"),
            ]),
        )
        .unwrap();
        let (img, _) = render(&scene, &ic, 2, 0, &|_, _| {}).unwrap();
        let (e, m) = (
            rel_mse(&img, &reference),
            mean_lum(&img) / mean_lum(&reference),
        );
        println!(
            "a = {a}: relMSE {e:.5}, mean / reference {m:.4}; {}",
            ic.report().unwrap()
        );
        errors.push((e, m));
    }
    assert!(
        errors[2].0 < 0.6 * errors[0].0,
        "no convergence as a falls: {errors:?}"
    );
    // The image mean converges too: within 2% at the smallest a.
    assert!((errors[2].1 - 1.0).abs() < 0.02, "mean off: {errors:?}");
}

#[test]
fn same_records_and_bits_for_any_thread_count() {
    let scene = cbox(40, 2);
    let list = [
        ("estimator", "ocv"),
        ("spe", "18"),
        ("indirect_samples", "16"),
    ];
    let runs: Vec<(Vec<[f64; 3]>, usize)> = [1, 2, 3]
        .iter()
        .map(|&threads| {
            let ic = irrcache(&scene, &list);
            let integrator = Integrator::Irrcache(ic.clone());
            let (img, _) = render(&scene, &integrator, threads, 0, &|_, _| {}).unwrap();
            (img.data, ic.stats().records)
        })
        .collect();
    assert!(runs[0].1 > 50, "{} records", runs[0].1);
    for r in &runs[1..] {
        assert_eq!(r.1, runs[0].1, "record count differs");
        assert!(r.0 == runs[0].0, "image differs across thread counts");
    }
    // Another stream fills another cache: another image.
    let ic = irrcache(&scene, &list);
    let integrator = Integrator::Irrcache(ic.clone());
    let (img, _) = render(&scene, &integrator, 2, 1, &|_, _| {}).unwrap();
    assert!(img.data != runs[0].0);
    // And the same stream again reuses it (one fill in all).
    render(&scene, &integrator, 2, 1, &|_, _| {}).unwrap();
    assert_eq!(ic.stats().fills, 1);
}

#[test]
fn estimators_that_learn_per_pixel_are_refused() {
    let scene = cbox(8, 1);
    for e in ["ocv-pixel", "ocv-adapt"] {
        let err = Integrator::build(&scene, "irrcache", &params(&[("estimator", e)]))
            .unwrap_err()
            .to_string();
        assert!(err.contains("learns per pixel"), "{e}: {err}");
    }
    let err = Integrator::build(&scene, "irrcache", &params(&[("max_error", "0")]))
        .unwrap_err()
        .to_string();
    assert!(err.contains("max_error"), "{err}");
}

/// Irradiance at `p` with normal `n` from the light of [`plane_scene`], by midpoint
/// quadrature over the light (for tilted normals, which the closed form does not cover).
fn quadrature_irradiance(p: Vec3, n: Vec3) -> f64 {
    let (a, b, h, l) = LIGHT;
    let k = 400;
    let (dx, dy) = (2.0 * a / k as f64, 2.0 * b / k as f64);
    let mut e = 0.0;
    for i in 0..k {
        for j in 0..k {
            let q = Vec3::new(-a + (i as f64 + 0.5) * dx, -b + (j as f64 + 0.5) * dy, h);
            let d = q - p;
            let r2 = d.length_squared();
            let w = d / r2.sqrt();
            e += l * n.dot(w).max(0.0) * w.z * dx * dy / r2;
        }
    }
    e
}

#[test]
fn gradients_match_finite_differences_of_the_closed_form() {
    let scene = plane_scene();
    let (a, b, h, l) = LIGHT;
    let want = |p: Vec3| rectangle_irradiance(p.x, p.y, a, b, h, l) / PI;
    let ic = irrcache(
        &scene,
        &[
            ("max_depth", "2"),
            ("estimator", "mis"),
            ("spe", "256"),
            ("gradients", "true"),
            ("indirect_samples", "4096"),
        ],
    );
    let integrator = Integrator::Irrcache(ic.clone());
    render(&scene, &integrator, 2, 0, &|_, _| {}).unwrap();
    let cache = ic.current_cache().unwrap();
    let near: Vec<_> = cache
        .records
        .iter()
        .filter(|r| r.p.x.abs() < 1.2 && r.p.y.abs() < 1.0)
        .take(8)
        .collect();
    assert!(near.len() >= 4, "{} records under the light", near.len());
    let e = 1e-4;
    for r in near {
        let fd = |d: Vec3| (want(r.p + d) - want(r.p - d)) / (2.0 * e);
        let (gx, gy) = (fd(Vec3::new(e, 0.0, 0.0)), fd(Vec3::new(0.0, e, 0.0)));
        let g = r.trans[0];
        let scale = (gx * gx + gy * gy).sqrt();
        let off = ((g.x - gx).powi(2) + (g.y - gy).powi(2)).sqrt();
        // Rotation by ε about x turns n = z into (0, −sin ε, cos ε): n_i × n = (sin ε, 0, 0).
        let t = 1e-3;
        let tilted = |s: f64| Vec3::new(0.0, -s.sin(), s.cos());
        let rx = (quadrature_irradiance(r.p, tilted(t)) - quadrature_irradiance(r.p, tilted(-t)))
            / (2.0 * t.sin())
            / PI;
        println!(
            "p ({:.3}, {:.3}): translational {:.4}, {:.4} vs {gx:.4}, {gy:.4}; rotational x {:.4} vs {rx:.4}",
            r.p.x, r.p.y, g.x, g.y, r.rot[0].x
        );
        assert!(
            off < 0.06 * scale + 0.01,
            "translational gradient off by {off} (|∇E| {scale})"
        );
        assert!(
            (r.rot[0].x - rx).abs() < 0.06 * rx.abs() + 0.01,
            "rotational gradient {} vs {rx}",
            r.rot[0].x
        );
    }
}

/// A pass marked last renders the pixels that miss the cache (the glossy plates of
/// veach-plates) with a state of their own, as `dms` does: the same bits as a pass that
/// keeps the plan's per-pixel states, which it never allocates. (Until 2026-12-24
/// `irrcache` locked the plan's state of the pixel at every camera sample that missed the
/// cache, so a last pass allocated them all.)
#[test]
fn a_last_pass_keeps_no_pixel_state_and_renders_the_same_bits() {
    use ocv_render::render::{render_pass, Pass};
    use std::sync::atomic::AtomicBool;
    let opts = LoadOptions {
        width: Some(48),
        height: Some(32),
        spp: Some(4),
        ..Default::default()
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin/veach-plates.xml");
    let scene = load_file(&path, &opts).unwrap();
    let list = [
        ("estimator", "ocv-carry"),
        ("spe", "2"),
        ("indirect_samples", "8"),
    ];
    let run = |last: bool| {
        let integrator = Integrator::Irrcache(irrcache(&scene, &list));
        let pass = if last {
            Pass::only(4, 0, false)
        } else {
            Pass::whole(4, 0, false)
        };
        let r = render_pass(
            &scene,
            &integrator,
            &pass,
            2,
            &|_, _| {},
            &AtomicBool::new(false),
        );
        let Integrator::Irrcache(s) = &integrator else {
            unreachable!()
        };
        let pools = s.dms.plan.as_ref().unwrap().pools.as_ref().unwrap();
        (r.unwrap().image, pools.holding(), pools.allocated())
    };
    let ((kept, held, allocated), (released, left, allocated_last)) = (run(false), run(true));
    let pixels = (scene.film.width * scene.film.height) as usize;
    assert!(allocated && !allocated_last, "per-pixel states allocated");
    assert!(
        held > pixels / 4,
        "{held} of {pixels} pixels kept state: too few miss the cache to test this"
    );
    assert_eq!(left, 0, "pixels still hold state after the last pass");
    let bits =
        |img: &Image| -> Vec<[u64; 3]> { img.data.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert!(bits(&kept) == bits(&released), "the image changed");
}
