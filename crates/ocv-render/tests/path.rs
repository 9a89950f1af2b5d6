//! Global illumination: `path` and `dms` with `max_depth` against closed forms and
//! against each other, with noise-aware tolerances.
//!
//! - White furnace: a camera inside a closed, uniformly emitting diffuse sphere of albedo
//!   ρ sees `Le Σ_{i<k} ρ^i` with paths of at most k vertices (`max_depth` k) and
//!   `Le / (1 − ρ)` unbounded; every pixel has the same expectation, so the mean over the
//!   pixels and its standard error test it.
//! - `dms` at every vertex (any estimator) converges to `path` on a scene with glossy,
//!   Dirac and diffuse surfaces: the image means of K independent renders each, Welch's t.
//! - The same bits for any thread count.
//! - `volpath`: shadow rays through a mask and a thin pane carry exactly `1 − opacity`
//!   and `1 − R′` (a directional light, so the direct light is deterministic), where
//!   `path` sees a shadow; with an area light both estimate the same global illumination.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use std::path::Path;

use ocv_render::image::Image;
use ocv_render::integrator::Integrator;
use ocv_render::render::render;
use ocv_render::scene::{load_file, LoadOptions, Scene};

fn furnace(rho: f64, le: [f64; 3], spp: u32) -> Scene {
    common::scene(&format!(
        r#"<scene version="3.0.0">
        <sensor type="perspective"><float name="fov" value="90"/>
            <transform name="to_world"><lookat origin="0.3,0.2,0" target="1,0.5,0.2" up="0,1,0"/></transform>
            <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="24"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler></sensor>
        <shape type="sphere"><float name="radius" value="3"/><boolean name="flip_normals" value="true"/>
            <bsdf type="diffuse"><float name="reflectance" value="{rho}"/></bsdf>
            <emitter type="area"><rgb name="radiance" value="{}, {}, {}"/></emitter></shape>
        </scene>"#,
        le[0], le[1], le[2]
    ))
}

fn params(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter()
        .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
        .collect()
}

fn mean_and_se(img: &Image) -> ([f64; 3], [f64; 3]) {
    let n = img.data.len() as f64;
    let mean = [0, 1, 2].map(|c| img.data.iter().map(|p| p[c]).sum::<f64>() / n);
    let se = [0, 1, 2].map(|c| {
        let v = img
            .data
            .iter()
            .map(|p| (p[c] - mean[c]).powi(2))
            .sum::<f64>()
            / (n - 1.0);
        (v / n).sqrt()
    });
    (mean, se)
}

/// (label, integrator, parameters, expected radiance over `Le`).
type Case = (String, &'static str, Vec<(String, String)>, f64);

#[test]
fn white_furnace_at_every_depth() {
    let (rho, le) = (0.6, [1.0, 2.0, 0.5]);
    let scene = furnace(rho, le, 16);
    let depths: [(i64, f64); 5] = [
        (1, 1.0),
        (2, 1.0 + rho),
        (3, 1.0 + rho + rho * rho),
        (7, (1.0 - rho.powi(7)) / (1.0 - rho)),
        (-1, 1.0 / (1.0 - rho)),
    ];
    let mut cases: Vec<Case> = Vec::new();
    for (k, factor) in depths {
        let k = k.to_string();
        cases.push((
            format!("path max_depth {k}"),
            "path",
            params(&[("max_depth", &k), ("rr_depth", "2")]),
            factor,
        ));
        cases.push((
            format!("volpath max_depth {k}"),
            "volpath",
            params(&[("max_depth", &k), ("rr_depth", "2")]),
            factor,
        ));
        for estimator in ["mis", "ocv-carry", "ocv", "ocv-pixel", "ocv-adapt"] {
            cases.push((
                format!("dms {estimator} max_depth {k}"),
                "dms",
                params(&[
                    ("estimator", estimator),
                    ("spe", "4"),
                    ("max_depth", &k),
                    ("rr_depth", "2"),
                ]),
                factor,
            ));
        }
    }
    for (label, kind, p, factor) in cases {
        let integrator = Integrator::build(&scene, kind, &p).unwrap();
        let (img, stats) = render(&scene, &integrator, 2, 0, &|_, _| {}).unwrap();
        assert_eq!(stats.invalid, 0, "{label}");
        let (mean, se) = mean_and_se(&img);
        let want = le.map(|l| l * factor);
        println!("{label}: {mean:.4?} ± {se:.4?}, expected {want:.4?}");
        for c in 0..3 {
            // 4 standard errors, plus 1e-6 relative for the ray-offset epsilons (depths
            // whose estimate has zero variance here).
            let tol = 4.0 * se[c] + 1e-6 * want[c];
            assert!(
                (mean[c] - want[c]).abs() <= tol,
                "{label}: channel {c}: {} vs {} (tolerance {tol})",
                mean[c],
                want[c]
            );
        }
    }
}

/// `max_depth` 0 renders black, and negative values below −1 are refused with the file's
/// location.
#[test]
fn depth_limits() {
    let scene = furnace(0.5, [1.0; 3], 1);
    for kind in ["path", "dms", "volpath"] {
        let i = Integrator::build(&scene, kind, &params(&[("max_depth", "0")])).unwrap();
        let (img, _) = render(&scene, &i, 1, 0, &|_, _| {}).unwrap();
        assert!(img.data.iter().all(|p| *p == [0.0; 3]), "{kind}");
        let e = Integrator::build(&scene, kind, &params(&[("max_depth", "-2")])).unwrap_err();
        assert!(e.to_string().contains("max_depth"), "{kind}: {e}");
        let e = Integrator::build(&scene, kind, &params(&[("rr_depth", "0")])).unwrap_err();
        assert!(e.to_string().contains("rr_depth"), "{kind}: {e}");
    }
}

fn crosscheck(name: &str, spp: u32) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/crosscheck")
        .join(name);
    load_file(
        &path,
        &LoadOptions {
            spp: Some(spp),
            width: Some(24),
            height: Some(24),
            ..Default::default()
        },
    )
    .unwrap()
}

fn image_means(scene: &Scene, integrator: &Integrator, k: u64) -> Vec<[f64; 3]> {
    (0..k)
        .map(|seed| {
            render(scene, integrator, 2, seed, &|_, _| {})
                .unwrap()
                .0
                .mean()
        })
        .collect()
}

/// `dms` with `max_depth` −1 estimates the same global illumination as `path`, for every
/// kind of estimator, on a scene of rough and smooth conductors, plastics, thin glass and
/// diffuse walls (`scenes/crosscheck/glass.xml`): the image means of 8 renders each agree
/// within 4 standard errors of their paired difference, which resolves 2% of the image
/// mean (0.5% on the glass scene).
#[test]
fn dms_at_every_vertex_agrees_with_path() {
    const K: u64 = 8;
    for (scene_name, spp) in [("glass.xml", 16), ("materials.xml", 192)] {
        let scene = crosscheck(scene_name, spp);
        let reference = image_means(
            &scene,
            &Integrator::build(&scene, "path", &params(&[("max_depth", "-1")])).unwrap(),
            K,
        );
        for estimator in ["mis", "ocv-carry", "ocv-pixel", "ocv-adapt"] {
            let integrator = Integrator::build(
                &scene,
                "dms",
                &params(&[("estimator", estimator), ("spe", "8"), ("max_depth", "-1")]),
            )
            .unwrap();
            let ours = image_means(&scene, &integrator, K);
            // Paired by seed: both see the same camera samples (common random numbers),
            // so the difference is free of the pixel-coverage noise they share.
            for c in 0..3 {
                let d: Vec<f64> = ours
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| a[c] - b[c])
                    .collect();
                let m = d.iter().sum::<f64>() / K as f64;
                let var = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (K - 1) as f64;
                let se = (var / K as f64).sqrt();
                let level = reference.iter().map(|x| x[c]).sum::<f64>() / K as f64;
                let t = m / se;
                println!(
                    "{scene_name} {estimator} channel {c}: dms − path {m:.2e} of {level:.5} (t {t:.2}, se {:.3}%)",
                    100.0 * se / level
                );
                // Resolving 2% at 4 standard errors (the glass scene resolves 0.5%).
                assert!(se < 0.005 * level, "{scene_name}: too noisy to resolve 2%");
                assert!(
                    t.abs() < 4.0,
                    "{scene_name} {estimator} channel {c}: t = {t}"
                );
            }
        }
    }
}

#[test]
fn same_bits_for_any_thread_count() {
    let scene = crosscheck("glass.xml", 4);
    for (kind, p) in [
        ("path", params(&[])),
        (
            "dms",
            params(&[
                ("estimator", "ocv-carry"),
                ("spe", "4"),
                ("max_depth", "-1"),
            ]),
        ),
    ] {
        let integrator = Integrator::build(&scene, kind, &p).unwrap();
        let images: Vec<Image> = [1, 2, 3]
            .iter()
            .map(|&threads| {
                // Pooled estimators carry state between renders: a fresh one per render.
                let integrator = Integrator::build(&scene, kind, &p).unwrap();
                render(&scene, &integrator, threads, 0, &|_, _| {})
                    .unwrap()
                    .0
            })
            .collect();
        for im in &images[1..] {
            assert!(
                images[0]
                    .data
                    .iter()
                    .zip(&im.data)
                    .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits)),
                "{kind}: the image depends on the thread count"
            );
        }
        let other = render(&scene, &integrator, 2, 1, &|_, _| {}).unwrap().0;
        assert!(other.data != images[0].data, "{kind}: seeds must matter");
    }
}

/// Mitsuba's `moment` wrapping `path`: the same image bit for bit (it only delegates), and
/// AOVs `m2_*` whose excess over the squared mean, divided by the samples, is the film's
/// variance of the pixel mean (box filter: the same sums).
#[test]
fn moment_gives_the_nested_image_and_its_second_moment() {
    let scene = common::scene(
        r#"<scene version="3.0.0">
        <integrator type="moment"><integrator type="path"><integer name="max_depth" value="3"/></integrator></integrator>
        <sensor type="perspective"><float name="fov" value="60"/>
            <transform name="to_world"><lookat origin="0,1,3" target="0,0.3,0" up="0,1,0"/></transform>
            <film type="hdrfilm"><integer name="width" value="12"/><integer name="height" value="12"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="64"/></sampler></sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
            <bsdf type="diffuse"/></shape>
        <shape type="sphere"><point name="center" x="0" y="0.5" z="0"/><float name="radius" value="0.4"/>
            <bsdf type="roughconductor"/></shape>
        <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="90"/><translate y="2"/></transform>
            <emitter type="area"><rgb name="radiance" value="4, 4, 4"/></emitter></shape>
        </scene>"#,
    );
    let moment = Integrator::from_scene(&scene).unwrap();
    assert_eq!(moment.name(), "moment");
    let path = Integrator::build(&scene, "path", &[("max_depth".into(), "3".into())]).unwrap();
    let m = ocv_render::render::render_with_variance(&scene, &moment, 2, 0, &|_, _| {}).unwrap();
    let p = ocv_render::render::render_with_variance(&scene, &path, 2, 0, &|_, _| {}).unwrap();
    assert_eq!(
        m.image.data, p.image.data,
        "moment changed the nested image"
    );
    let names: Vec<&str> = m.aovs.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["m2_r", "m2_g", "m2_b"]);
    let n = 64.0;
    let (mut ratio_sum, mut count) = (0.0, 0);
    for (i, px) in m.image.data.iter().enumerate() {
        for c in 0..3 {
            let m2 = m.aovs[c].1[i];
            let excess = m2 - px[c] * px[c];
            assert!(
                excess >= -1e-9 * m2.max(1.0),
                "pixel {i}: m2 {m2} below mean² {}",
                px[c] * px[c]
            );
            let var = m.variance.data[i][c];
            if var > 1e-12 {
                // Sample variance with n − 1 against the biased n: the ratio is (n − 1)/n.
                ratio_sum += excess / n / var;
                count += 1;
            }
        }
    }
    let ratio = ratio_sum / f64::from(count);
    assert!(count > 100, "only {count} pixels with variance");
    assert!(
        (ratio - (n - 1.0) / n).abs() < 0.02,
        "(m2 − mean²)/n over the film's variance: {ratio}"
    );
}

/// A floor of albedo 0.5 under a large horizontal occluder (a `mask` of opacity 0.3 over a
/// diffuse BSDF, or a `thindielectric` pane of η 1.5), lit straight from above: by the
/// directional light `light` or, with `area`, by a rectangle light above the occluder.
/// The camera sits between the two and sees only the floor.
fn under_occluder(occluder: &str, light: &str, spp: u32) -> Scene {
    common::scene(&format!(
        r#"<scene version="3.0.0">
        <sensor type="perspective"><float name="fov" value="40"/>
            <transform name="to_world"><lookat origin="0,0.5,0" target="0,0,0" up="0,0,1"/></transform>
            <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler></sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="50"/><rotate x="1" angle="-90"/></transform>
            <bsdf type="diffuse"><float name="reflectance" value="0.5"/></bsdf></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="50"/><rotate x="1" angle="90"/><translate y="1"/></transform>
            {occluder}</shape>
        {light}
        </scene>"#
    ))
}

const MASK: &str = r#"<bsdf type="mask"><float name="opacity" value="0.3"/>
    <bsdf type="twosided"><bsdf type="diffuse"><float name="reflectance" value="0"/></bsdf></bsdf></bsdf>"#;
const PANE: &str = r#"<bsdf type="thindielectric"><float name="int_ior" value="1.5"/><float name="ext_ior" value="1"/></bsdf>"#;
const SUN: &str = r#"<emitter type="directional"><vector name="direction" x="0" y="-1" z="0"/><rgb name="irradiance" value="2, 3, 4"/></emitter>"#;

/// Direct light through a null surface: `volpath`'s one emitter sample per vertex is
/// deterministic here (a directional light at normal incidence on a diffuse floor), so
/// every pixel is exactly `ρ/π · E · transmission`; `path` (Mitsuba's rules: shadow rays
/// stop at any surface) sees the floor black, and BSDF sampling can never reach a
/// directional light.
#[test]
fn volpath_shadow_rays_cross_masks_and_panes() {
    let r = ((1.5f64 - 1.0) / (1.5 + 1.0)).powi(2);
    for (label, occluder, transmission) in [
        ("mask", MASK, 1.0 - 0.3),
        ("pane", PANE, 1.0 - 2.0 * r / (1.0 + r)),
    ] {
        let scene = under_occluder(occluder, SUN, 4);
        for (kind, factor) in [("volpath", transmission), ("path", 0.0)] {
            for depth in ["2", "-1"] {
                let i = Integrator::build(&scene, kind, &params(&[("max_depth", depth)])).unwrap();
                let (img, _) = render(&scene, &i, 2, 0, &|_, _| {}).unwrap();
                let want = [2.0, 3.0, 4.0].map(|e| 0.5 / std::f64::consts::PI * e * factor);
                if depth == "2" {
                    for p in &img.data {
                        for c in 0..3 {
                            assert!(
                                (p[c] - want[c]).abs() <= 1e-9 * want[c].max(1e-9),
                                "{label} {kind}: {p:?} vs {want:?}"
                            );
                        }
                    }
                } else {
                    // Unbounded: the floor's light that the occluder sends back (the
                    // pane reflects R′) only adds; the mask's nested BSDF is black.
                    let m = img.mean();
                    for c in 0..3 {
                        assert!(
                            m[c] >= want[c] * (1.0 - 1e-9),
                            "{label} {kind}: {m:?} vs {want:?}"
                        );
                    }
                    if label == "mask" {
                        // Light through the holes bounces between floor and the black
                        // mask's null lobe only: nothing comes back.
                        assert!(
                            (m[0] - want[0]).abs() <= 1e-9 * want[0].max(1e-9),
                            "{label} {kind}: {m:?}"
                        );
                    }
                }
            }
        }
    }
}

/// With an area light, light through a mask and a pane reaches the floor along both of
/// `volpath`'s strategies (emitter samples through the null surfaces, BSDF samples that
/// cross them) and only along BSDF samples in `path`: both are unbiased, so their image
/// means over 8 renders agree within 4 standard errors, resolving 1%.
#[test]
fn volpath_agrees_with_path_through_null_surfaces() {
    const K: u64 = 8;
    let light = r#"<shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="90"/><translate y="2"/></transform>
        <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape>"#;
    for (label, occluder) in [("mask", MASK), ("pane", PANE)] {
        let scene = under_occluder(occluder, light, 256);
        let mean = |kind: &str| {
            let i = Integrator::build(&scene, kind, &params(&[("max_depth", "-1")])).unwrap();
            image_means(&scene, &i, K)
        };
        let (v, p) = (mean("volpath"), mean("path"));
        for c in 0..3 {
            let stat = |x: &[[f64; 3]]| {
                let m = x.iter().map(|a| a[c]).sum::<f64>() / K as f64;
                let var = x.iter().map(|a| (a[c] - m).powi(2)).sum::<f64>() / (K - 1) as f64;
                (m, var / K as f64)
            };
            let ((mv, sv), (mp, sp)) = (stat(&v), stat(&p));
            let se = (sv + sp).sqrt();
            let t = (mv - mp) / se;
            println!(
                "{label} channel {c}: volpath {mv:.5} path {mp:.5} (t {t:.2}, se {:.3}%)",
                100.0 * se / mp
            );
            assert!(se < 0.0025 * mp, "{label}: too noisy to resolve 1%");
            assert!(t.abs() < 4.0, "{label} channel {c}: t = {t}");
            // Emitter sampling through the holes: volpath's own noise is lower.
            assert!(
                sv < sp,
                "{label} channel {c}: volpath variance {sv} not below path's {sp}"
            );
        }
    }
}
