//! References, comparisons and reports on real (small) scenes: the cache and its
//! checkpoints, common random numbers, the equal-time budget, the error against a known
//! answer, and the report's files.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use ocv_eval::compare::{self, compare, CompareSpec};
use ocv_eval::method::parse_methods;
use ocv_eval::metrics::{errors, Reference};
use ocv_eval::reference::{ensure, ReferenceSpec};
use ocv_eval::variant::base_dms;
use ocv_render::integrator::Integrator;
use ocv_render::scene::{load_file, load_str, LoadOptions, Scene};

mod common;
use common::{builtin, temp};

const SPEC: ReferenceSpec = ReferenceSpec {
    spp: 8,
    passes: 4,
    spe: 16,
};

#[test]
fn an_interrupted_reference_resumes_to_the_same_image_and_is_cached() {
    let cache = temp("resume");
    let scene = builtin("checkers", 40, 40);
    let base = base_dms(&scene).unwrap();
    // Stop during the second pass: the first is kept.
    let cancel = AtomicBool::new(false);
    let err = ensure(
        &scene,
        &base,
        &cache,
        &SPEC,
        0,
        &|p, _, _, _| {
            if p == 1 {
                cancel.store(true, Ordering::SeqCst);
            }
        },
        &cancel,
    )
    .unwrap_err();
    assert!(err.contains("run the same command again"), "{err}");
    let never = AtomicBool::new(false);
    let (resumed, info) =
        ensure(&scene, &base, &cache, &SPEC, 0, &|_, _, _, _| {}, &never).unwrap();
    assert_eq!((info.cached_passes, info.rendered_passes), (1, 3));
    assert_eq!(info.spp, 8);
    // The same passes rendered in one go (another cache) give the same bits.
    let other = temp("resume-fresh");
    let (fresh, _) = ensure(&scene, &base, &other, &SPEC, 1, &|_, _, _, _| {}, &never).unwrap();
    assert_eq!(resumed.image, fresh.image);
    assert_eq!(resumed.lum_variance, fresh.lum_variance);
    // Now cached: nothing to render.
    let (again, info) = ensure(&scene, &base, &cache, &SPEC, 0, &|_, _, _, _| {}, &never).unwrap();
    assert_eq!((info.cached_passes, info.rendered_passes), (4, 0));
    assert_eq!(again.image, fresh.image);
    // The scene still describes its own integrator (ocv): the MIS reference built its own.
    match Integrator::from_scene(&scene).unwrap() {
        Integrator::Dms(s) => assert_eq!(s.estimator.name, "ocv"),
        other => panic!("{other:?}"),
    }
    let _ = std::fs::remove_dir_all(&cache);
    let _ = std::fs::remove_dir_all(&other);
}

#[test]
fn the_cache_key_follows_content_and_settings() {
    let a = builtin("checkers", 40, 40);
    let b = builtin("checkers", 40, 40);
    let c = builtin("checkers", 41, 40);
    let k =
        |s: &Scene, spec: &ReferenceSpec| ocv_eval::reference::key(s, &base_dms(s).unwrap(), spec);
    assert_eq!(k(&a, &SPEC), k(&b, &SPEC));
    assert_ne!(k(&a, &SPEC), k(&c, &SPEC));
    assert_ne!(k(&a, &SPEC), k(&a, &ReferenceSpec { spp: 16, ..SPEC }));
    // The mixture settings the reference's MIS uses change it.
    let mut hidden = base_dms(&a).unwrap();
    hidden.hide_emitters = !hidden.hide_emitters;
    assert_ne!(
        ocv_eval::reference::key(&a, &hidden, &SPEC),
        ocv_eval::reference::key(&a, &base_dms(&a).unwrap(), &SPEC)
    );
    // The estimator the scene names does not change its MIS reference.
    let mut p = HashMap::new();
    p.insert("width".to_string(), "40".to_string());
    p.insert("height".to_string(), "40".to_string());
    p.insert("estimator".to_string(), "mis".to_string());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin/checkers.xml");
    let d = load_file(
        &path,
        &LoadOptions {
            params: p,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    // (It is part of the hashed description, so it does change the key: conservative.)
    assert_ne!(k(&a, &SPEC), k(&d, &SPEC));
    // A different mesh file under the same name changes the key.
    let dir = temp("key-mesh");
    let xml = |dir: &Path| {
        format!(
            r#"<scene version="3.0.0"><integrator type="dms"/><shape type="obj"><string name="filename" value="{}/m.obj"/></shape>
            <emitter type="point"><point name="position" x="0" y="0" z="3"/></emitter></scene>"#,
            dir.display()
        )
    };
    std::fs::write(dir.join("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let m1 = load_str(&dir.join("s.xml"), &xml(&dir), &LoadOptions::default()).unwrap();
    std::fs::write(dir.join("m.obj"), "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let m2 = load_str(&dir.join("s.xml"), &xml(&dir), &LoadOptions::default()).unwrap();
    assert_ne!(m1.content_hash, m2.content_hash);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A diffuse plane under a constant environment: every pixel is exactly `ρ · L`.
fn furnace(spp: u32) -> Scene {
    let xml = format!(
        r#"<scene version="3.0.0">
        <integrator type="dms"><string name="estimator" value="ocv"/><integer name="spe" value="64"/></integrator>
        <sensor type="perspective"><float name="fov" value="30"/>
            <transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
            <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler>
            <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/><rfilter type="box"/></film>
        </sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>
        <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
        </scene>"#
    );
    load_str(Path::new("furnace.xml"), &xml, &LoadOptions::default()).unwrap()
}

/// Per method, whether its equal-time row has fewer passes than a bias z-score needs.
fn few_passes(c: &compare::SceneComparison) -> Vec<bool> {
    c.methods
        .iter()
        .map(|m| m.time.as_ref().unwrap().acc.passes < ocv_eval::bias::MIN_PASSES_FOR_Z)
        .collect()
}

/// Per method, whether a warning of the comparison says its row is short of passes.
fn few_passes_warned(c: &compare::SceneComparison) -> Vec<bool> {
    c.methods
        .iter()
        .map(|m| {
            let named = format!("{}: {} got ", c.name, m.method.label);
            c.warnings
                .iter()
                .any(|w| w.starts_with(&named) && w.contains("a bias z-score needs"))
        })
        .collect()
}

#[test]
fn compare_measures_errors_against_the_truth_with_equal_time_and_curves() {
    let scene = furnace(4);
    let base = base_dms(&scene).unwrap();
    let truth = Reference::exact(ocv_render::image::Image {
        width: 16,
        height: 16,
        data: vec![[0.5; 3]; 256],
    });
    let spec = CompareSpec {
        base: base.clone(),
        methods: parse_methods("mis,ocv,single", Some("direct")).unwrap(),
        spe: Some(64),
        spp: 4,
        equal_samples: true,
        equal_time: true,
        budget_factor: 3.0,
        budget_seconds: None,
        scale: 80.0,
        threads: 0,
        replay: None,
    };
    let never = AtomicBool::new(false);
    let c = compare(
        &scene,
        "furnace",
        truth.clone(),
        0,
        &spec,
        &|_, _| {},
        &never,
    )
    .unwrap();
    // Cosine-sampled diffuse under a constant environment is exact for BSDF sampling
    // (f ∝ p): the bsdf estimator has zero error, OCV (which can fit f = β p, up to its
    // ridge λ = 1) far less than balance MIS.
    let at_samples = |name: &str| c.method(name).unwrap().samples.as_ref().unwrap();
    let bsdf = at_samples("single");
    assert!(bsdf.errors.perceptual < 1e-9, "{:?}", bsdf.errors);
    let (ocv, mis, direct) = (at_samples("ocv"), at_samples("mis"), at_samples("direct"));
    println!(
        "furnace: mis {:.4}, ocv {:.4}, direct {:.4}",
        mis.errors.perceptual, ocv.errors.perceptual, direct.errors.perceptual
    );
    assert!(mis.errors.perceptual > 0.01);
    assert!(ocv.errors.perceptual < 0.2 * mis.errors.perceptual);
    // The stored errors are those of the stored image.
    let again = errors(&mis.acc.image(), &truth, 80.0).unwrap();
    assert_eq!(again, mis.errors);
    // Plain direct was added, with as many shading samples: 4 spp × SPE 64 / 2 samples
    // per camera sample, in 4 passes of 32.
    let plain = c.plain().unwrap();
    assert_eq!((plain.shading_samples, plain.pass_spp), (2, 32));
    assert_eq!(direct.acc.spp, 128);
    assert!(direct.errors.perceptual > 0.0 && direct.errors.perceptual.is_finite());
    // A curve point per pass; equal samples then more passes for equal time.
    for m in &c.methods {
        let s = m.samples.as_ref().unwrap();
        assert_eq!(s.acc.passes, 4);
        let t = m.time.as_ref().unwrap();
        assert!(t.acc.spp >= s.acc.spp);
        assert_eq!(m.curve.len() as u32, t.acc.passes);
        assert!(m.curve.windows(2).all(|w| w[1].seconds >= w[0].seconds));
    }
    let rows = c.rows();
    assert_eq!(rows.len(), 8);
    assert!(rows[4..].iter().all(|r| r.mode == "equal time"));
    // Every row carries its error ratio to plain direct in the same mode; at equal time
    // normalised to direct's time.
    for r in &rows {
        let (e, rel) = r.vs_plain.unwrap();
        let p = rows
            .iter()
            .find(|q| q.method == "direct" && q.mode == r.mode)
            .unwrap();
        let t = if r.mode == "equal time" {
            r.seconds / p.seconds
        } else {
            1.0
        };
        assert!((e - r.errors.perceptual / p.errors.perceptual * t.sqrt()).abs() < 1e-12);
        assert!((rel - r.errors.rel_mse / p.errors.rel_mse * t).abs() < 1e-12 * rel.abs().max(1.0));
    }
    // Equal time: the equal-samples set, then complete sets each planned from the method's
    // own time per camera sample so far to fill what is left of the budget (3× the first
    // method's equal-samples time). Checked against the recorded timings, not the clock
    // (a loaded machine makes any wall-clock bound flaky): set k of a method is stream
    // TIME_STREAM + k, has exactly plan_set's count of passes, and the sets stop when the
    // plan gives none or after TIME_SETS. The budget is 3× the first method's time, or
    // more where the slowest method's equal-samples time per pass would not give it the
    // passes a bias z-score needs.
    let budget = c.budget.unwrap();
    let per_pass = |m: &compare::MethodResult| {
        let s = m.samples.as_ref().unwrap();
        s.acc.seconds / f64::from(s.acc.passes)
    };
    let slowest = c.methods.iter().map(per_pass).fold(0.0, f64::max);
    let factored = 3.0 * c.methods[0].samples.as_ref().unwrap().acc.seconds;
    let z_passes = f64::from(ocv_eval::bias::MIN_PASSES_FOR_Z) + 0.5;
    assert!((budget - factored.max(z_passes * slowest)).abs() < 1e-12);
    assert_eq!(
        budget,
        compare::factor_budget(factored, c.methods.iter().map(per_pass))
    );
    for m in &c.methods {
        let t = m.time.as_ref().unwrap();
        println!(
            "{}: {:.3} s of {budget:.3} s, {} spp",
            m.label(),
            t.acc.seconds,
            t.acc.spp
        );
        let mut i = m.samples.as_ref().unwrap().acc.passes as usize;
        let mut sets = 0;
        loop {
            let before = m.curve[i - 1];
            let per_spp = before.seconds / before.spp as f64;
            let want = compare::plan_set(budget - before.seconds, per_spp, m.pass_spp) as usize;
            if sets == compare::TIME_SETS || want == 0 {
                assert_eq!(
                    i,
                    m.passes.len(),
                    "{}: a set after the plan ended",
                    m.label()
                );
                break;
            }
            let stream = compare::TIME_STREAM + u64::from(sets);
            let got = m.passes[i..]
                .iter()
                .take_while(|p| p.stream == stream)
                .count();
            assert_eq!(
                got,
                want,
                "{}: set {sets} at {:.3} s",
                m.label(),
                before.seconds
            );
            // One complete set: its passes cover its samples once, in order.
            for (k, p) in m.passes[i..i + got].iter().enumerate() {
                assert_eq!((p.first, p.spp), (k as u32 * m.pass_spp, m.pass_spp));
                assert_eq!(p.count, got as u32 * m.pass_spp);
            }
            // Planned to end within half a pass of the budget, at the rate measured.
            let planned = before.seconds + (got as u32 * m.pass_spp) as f64 * per_spp;
            assert!((planned - budget).abs() <= 0.5 * f64::from(m.pass_spp) * per_spp + 1e-12);
            i += got;
            sets += 1;
        }
        // A method whose own equal-samples render already used the budget (on a loaded
        // machine, `direct`'s 128 spp once took 0.065 s of 0.056) gets no set: the plan's
        // stop rule, checked above. The first method always has 2/3 of it left.
        if std::ptr::eq(m, &c.methods[0]) {
            assert!(sets >= 1, "{}: no equal-time set", m.label());
        }
        assert_eq!(t.acc.passes as usize, m.passes.len());
    }
    // A row short of a z-score's passes is named in a warning, and only such a row.
    assert_eq!(few_passes_warned(&c), few_passes(&c));
    // A budget in seconds is the user's: one too short for a z-score (none of the
    // equal-time sets fits) is kept, and every row is warned of.
    let short = compare(
        &scene,
        "furnace",
        truth.clone(),
        0,
        &CompareSpec {
            budget_seconds: Some(1e-9),
            ..spec.clone()
        },
        &|_, _| {},
        &never,
    )
    .unwrap();
    assert_eq!(short.budget, Some(1e-9));
    assert_eq!(few_passes(&short), vec![true; 4]);
    assert_eq!(few_passes_warned(&short), vec![true; 4]);
    // The scene still describes its own integrator (ocv): the comparison built its own.
    match Integrator::from_scene(&scene).unwrap() {
        Integrator::Dms(s) => assert_eq!(s.estimator.name, "ocv"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn equal_samples_passes_are_one_render_of_all_samples() {
    // The first SPP one-sample passes are exactly one SPP-sample render (stratified
    // sampler): what Table 1's equal-samples rows mean.
    let scene = builtin("room", 24, 18);
    let base = base_dms(&scene).unwrap();
    let spp = scene.sampler.sample_count;
    let never = AtomicBool::new(false);
    let whole = ocv_render::render::render_with_variance(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        0,
        0,
        &|_, _| {},
    )
    .unwrap();
    let spec = CompareSpec {
        base: base.clone(),
        methods: parse_methods("ocv", None).unwrap(),
        spe: None,
        spp,
        equal_samples: true,
        equal_time: false,
        budget_factor: 1.0,
        budget_seconds: None,
        scale: 80.0,
        threads: 1,
        replay: None,
    };
    let reference = Reference::exact(whole.image.clone());
    let c = compare(&scene, "room", reference, 0, &spec, &|_, _| {}, &never).unwrap();
    let img = c.methods[0].samples.as_ref().unwrap().acc.image();
    let max_diff = img
        .data
        .iter()
        .zip(&whole.image.data)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs() / b[k].abs().max(1e-3)))
        .fold(0.0, f64::max);
    assert!(
        max_diff < 1e-9,
        "passes differ from one render by {max_diff}"
    );
}

#[test]
fn a_report_folder_has_every_file_it_links() {
    let dir = temp("report");
    let scene = builtin("checkers", 32, 32);
    let base = base_dms(&scene).unwrap();
    let never = AtomicBool::new(false);
    let (reference, info) = ensure(
        &scene,
        &base,
        &dir.join("cache"),
        &SPEC,
        0,
        &|_, _, _, _| {},
        &never,
    )
    .unwrap();
    let spec = CompareSpec {
        base: base.clone(),
        methods: parse_methods("mis,ocv@spe=4", Some("direct")).unwrap(),
        spe: Some(16),
        spp: 2,
        equal_samples: true,
        equal_time: true,
        budget_factor: 2.0,
        budget_seconds: None,
        scale: 80.0,
        threads: 0,
        replay: None,
    };
    let c = compare(
        &scene,
        "checkers",
        reference,
        info.spp,
        &spec,
        &|_, _| {},
        &never,
    )
    .unwrap();
    let out = dir.join("report");
    ocv_eval::report::write(
        &out,
        "test",
        "intro\n\n| a | b |\n|---|---|\n| 1 | 2 |",
        &[c],
    )
    .unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let mut n = 0;
    for part in html.split("src=\"").skip(1) {
        let src = &part[..part.find('"').unwrap()];
        assert!(out.join(src).is_file(), "{src} is missing");
        n += 1;
    }
    // Reference + 3 renders (mis, ocv@spe=4, direct), 3 error and 3 std-dev maps, crops
    // (reference + 3 × 2 per crop, at least one crop), 2 plots.
    assert!(n >= 1 + 3 + 3 + 3 + 7 + 2, "{n} images");
    assert!(out.join("checkers/ocv_spe4.png").is_file());
    assert!(html.contains("<table>"));
    for f in ["results.md", "results.csv", "results.json"] {
        let t = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(t.contains("ocv") && t.contains("checkers"), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
    // The JSON parses, with every row and a curve per method.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let scene = &json["scenes"][0];
    assert_eq!(scene["scene"], "checkers");
    assert_eq!(scene["rows"].as_array().unwrap().len(), 6);
    assert!(scene["rows"][0]["bias_image"].is_number());
    assert!(scene["rows"][0]["perceptual_error_over_direct"].is_number());
    assert!(scene["curves"]["ocv@spe=4"]
        .as_array()
        .is_some_and(|c| !c.is_empty()));
    // The intro's table is a table, its paragraph a paragraph; nothing is escaped twice.
    assert!(html.contains("<p>intro</p>"));
    assert!(html.contains("<th>a</th><th>b</th>"));
    assert!(!html.contains("&amp;amp;") && !html.contains("&#x2f;"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_runs_every_configuration_at_equal_time_and_names_the_best() {
    let scene = builtin("checkers", 24, 24);
    let base = base_dms(&scene).unwrap();
    let truth = {
        let mut a = ocv_eval::accum::Accum::new(24, 24);
        let mis = ocv_eval::variant::dms_with(
            &scene,
            &base,
            ocv_estimators::registry::find("mis").unwrap(),
            Some(16),
        )
        .unwrap();
        let never = AtomicBool::new(false);
        for k in 0..4 {
            let pass = ocv_render::render::Pass {
                first: 0,
                spp: 16,
                count: 16,
                stream: 1000 + k,
                aov: false,
                last: false,
            };
            assert!(a
                .render_pass(&scene, &mis, &pass, 0, &|_, _| {}, &never)
                .unwrap());
        }
        a.reference()
    };
    let spec = ocv_eval::sweep::SweepSpec {
        base,
        estimators: ["mis", "ocv", "ocv-unbiased"]
            .iter()
            .map(|n| ocv_estimators::registry::find(n).unwrap())
            .collect(),
        spes: vec![1, 4, 16],
        budget: 0.05,
        scale: 80.0,
        threads: 0,
        replay: None,
    };
    let never = AtomicBool::new(false);
    let s =
        ocv_eval::sweep::sweep(&scene, "checkers", truth, 64, &spec, &|_, _| {}, &never).unwrap();
    // SPE 1 cannot cover BSDF + light deterministically: MIS and OCV draw components at
    // random; cross-fitted OCV needs 2 samples per component and is refused.
    let refused: Vec<&str> = s.refused.iter().map(|r| r.label.as_str()).collect();
    assert!(refused.contains(&"ocv-unbiased@spe=1") && !refused.contains(&"mis@spe=1"));
    assert!(s.comparison.method("mis@spe=1").is_some());
    assert!(s.refused.iter().all(|r| !r.why.is_empty()));
    // Plain direct first, then every configuration that runs, each at equal time only.
    let c = &s.comparison;
    assert!(c.methods[0].method.is_plain());
    assert_eq!(c.methods.len() + s.refused.len(), 1 + 3 * 3);
    for m in &c.methods {
        assert!(m.samples.is_none());
        let t = m.time.as_ref().unwrap();
        assert!(t.acc.passes >= 1 && t.errors.perceptual.is_finite());
    }
    // The best of each estimator is one of its configurations, the most efficient.
    for name in ["mis", "ocv"] {
        let e = ocv_estimators::registry::find(name).unwrap();
        let best = s.best(e).unwrap();
        assert_eq!(best.method.estimator(), Some(e));
        let eff = |m: &ocv_eval::compare::MethodResult| {
            let o = m.time.as_ref().unwrap();
            ocv_eval::compare::efficiency(o.errors.perceptual, o.acc.seconds)
        };
        assert!(s.of(e).iter().all(|m| eff(m) <= eff(best)));
    }
    let md = s.summary_markdown();
    assert!(md.contains("| direct (plain) |") && md.contains("Refused configurations"));
    assert_eq!(s.shown()[0], "direct");
    let dir = temp("sweep");
    let plots = s.write_plots(&dir).unwrap();
    assert_eq!(plots.len(), 2);
    assert!(plots.iter().all(|(f, _)| dir.join(f).is_file()));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A reference's per-pixel RGB variance (what the MSE and relMSE noise corrections
/// subtract) matches the true variance of its image on a stratified scene: the variance
/// across 12 independent references of 8 passes each. The samples' own variance (the
/// i.i.d. formula of `ocv render --variance`) overstates it about tenfold here, which made
/// the corrected relMSE of good methods too small.
#[test]
fn a_references_variance_is_the_variance_of_its_image_on_a_stratified_scene() {
    use ocv_eval::accum::Accum;
    use ocv_render::render::Pass;
    let scene = builtin("cbox", 24, 18);
    assert_eq!(
        scene.sampler.kind,
        ocv_render::sampler::SamplerKind::Stratified
    );
    let integrator = Integrator::from_scene(&scene).unwrap();
    let (k, p) = (12u64, 8u64);
    let accs: Vec<Accum> = (0..k)
        .map(|r| {
            let mut a = Accum::new(24, 18);
            for q in 0..p {
                let pass = Pass {
                    first: 0,
                    spp: 4,
                    count: 4,
                    stream: 1000 + r * p + q,
                    aov: false,
                    last: false,
                };
                assert!(a
                    .render_pass(
                        &scene,
                        &integrator,
                        &pass,
                        0,
                        &|_, _| {},
                        &AtomicBool::new(false)
                    )
                    .unwrap());
            }
            a
        })
        .collect();
    let images: Vec<_> = accs.iter().map(Accum::image).collect();
    let n = images[0].data.len();
    let (mut empirical, mut reported) = (0.0, 0.0);
    for i in 0..n {
        for c in 0..3 {
            let m = images.iter().map(|im| im.data[i][c]).sum::<f64>() / k as f64;
            empirical += images
                .iter()
                .map(|im| (im.data[i][c] - m).powi(2))
                .sum::<f64>()
                / (k - 1) as f64;
            reported += accs.iter().map(|a| a.variance().data[i][c]).sum::<f64>() / k as f64;
        }
    }
    let ratio = reported / empirical;
    assert!(
        (0.75..1.33).contains(&ratio),
        "reported / true variance = {ratio}"
    );
}
