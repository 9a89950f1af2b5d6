//! At equal samples, OCV's error is below balance MIS's on Veach's glossy-plates scene
//! (`scenes/builtin/veach-plates.xml`), where BSDF and light sampling each win in different
//! regions. Both are rendered with the same seed (common random numbers) and compared with
//! a high-sample MIS reference; the reference's own per-pixel variance is subtracted from
//! the squared errors. The measured ratios are printed.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code"
)]

use std::collections::HashMap;
use std::path::Path;

use ocv_render::integrator::Integrator;
use ocv_render::render::render_with_variance;
use ocv_render::scene::{load_file, LoadOptions};

fn render_scene(
    path: &Path,
    estimator: &str,
    spp: u32,
    seed: u64,
    size: Option<(u32, u32)>,
) -> ocv_render::render::Rendered {
    // `light`: light sampling alone (`mis` with `bsdf_weight` 0).
    let light_only = estimator == "light";
    let (estimator, bsdf_weight) = if light_only {
        ("mis", "0")
    } else {
        (estimator, "0.5")
    };
    let params: HashMap<String, String> =
        [("estimator", estimator), ("width", "144"), ("height", "96")]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
    // Scenes of the wild (the Cornell box) get `dms` with the emitters hidden: their pixel
    // coverage noise is the same for every estimator and would hide the differences.
    let integrator = size.map(|_| {
        (
            "dms".to_string(),
            vec![
                ("estimator".to_string(), estimator.to_string()),
                ("spe".to_string(), "64".to_string()),
                ("hide_emitters".to_string(), "true".to_string()),
                ("bsdf_weight".to_string(), bsdf_weight.to_string()),
            ],
        )
    });
    // The file's own dms element, but light sampling alone.
    let integrator = integrator.or_else(|| {
        light_only.then(|| {
            let p = [
                ("estimator", estimator),
                ("spe", "64"),
                ("bsdf_weight", bsdf_weight),
            ];
            (
                "dms".to_string(),
                p.iter()
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect(),
            )
        })
    });
    let opts = LoadOptions {
        params,
        spp: Some(spp),
        seed: Some(seed),
        integrator,
        width: size.map(|s| s.0),
        height: size.map(|s| s.1),
        filter: size.map(|_| ocv_render::film::Filter::Box),
        ..Default::default()
    };
    let scene = load_file(path, &opts).unwrap();
    render_with_variance(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        0,
        0,
        &|_, _| {},
    )
    .unwrap()
}

fn render(estimator: &str, spp: u32, seed: u64) -> ocv_render::render::Rendered {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin/veach-plates.xml");
    render_scene(&path, estimator, spp, seed, None)
}

/// relMSE of `r` against `reference`, the reference's own variance subtracted.
fn relmse(r: &ocv_render::render::Rendered, reference: &ocv_render::render::Rendered) -> f64 {
    let mut sum = 0.0;
    for (i, p) in r.image.data.iter().enumerate() {
        let q = reference.image.data[i];
        let v = reference.variance.data[i];
        for c in 0..3 {
            sum += ((p[c] - q[c]).powi(2) - v[c]) / (q[c] * q[c] + 1e-2);
        }
    }
    sum / (3 * r.image.data.len()) as f64
}

/// Median over pixels of the estimated variance of the pixel value (all channels).
fn median_variance(r: &ocv_render::render::Rendered) -> f64 {
    let mut v: Vec<f64> = r.variance.data.iter().flat_map(|p| *p).collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn ocv_beats_mis_on_the_cornell_box() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/scenes/cornell-box/scene.xml");
    if !path.exists() {
        println!("skipped: ../shared/data is absent");
        return;
    }
    let size = Some((96, 96));
    let reference = render_scene(&path, "mis", 64, 1000, size);
    let (m, o) = (
        render_scene(&path, "mis", 4, 7, size),
        render_scene(&path, "ocv", 4, 7, size),
    );
    let (mis, ocv) = (relmse(&m, &reference), relmse(&o, &reference));
    println!(
        "Cornell box, SPE 64, 4 spp: relMSE ocv / mis = {:.3} (mis {mis:.4e}); median pixel variance ocv / mis = {:.3}",
        ocv / mis,
        median_variance(&o) / median_variance(&m)
    );
    assert!(ocv < mis, "OCV relMSE {ocv} not below MIS {mis}");
}

#[test]
fn ocv_beats_mis_on_veach_plates() {
    let reference = render("mis", 96, 1000);
    let m = render("mis", 4, 7);
    let mis = relmse(&m, &reference);
    let mut out = Vec::new();
    for e in ["ocv", "ocv-unbiased", "power", "omis", "single", "light"] {
        let r = render(e, 4, 7);
        let err = relmse(&r, &reference);
        println!(
            "veach plates, SPE 64, 4 spp: relMSE {e} / mis = {:.3} (mis {mis:.4e}); median pixel variance {e} / mis = {:.3}",
            err / mis,
            median_variance(&r) / median_variance(&m)
        );
        out.push((e, err));
    }
    let ocv = out[0].1;
    assert!(ocv < mis, "OCV relMSE {ocv} not below MIS {mis}");
}
