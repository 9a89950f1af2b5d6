//! Comparing estimators on one scene against its reference: equal samples (the paper's
//! Table 1) and equal time (every estimator gets the same wall-clock budget), with the
//! error after every pass for convergence curves.
//!
//! Every method renders the same passes of one sample per pixel each (pass k: sample
//! k mod SPP of the SPP-sample set of stream k / SPP), so they see common random numbers
//! and the first SPP passes are exactly one SPP-sample render; the passes of the methods
//! are interleaved so that a noisy machine slows all of them alike.

use std::sync::atomic::AtomicBool;

use ocv_estimators::EstimatorInfo;
use ocv_render::integrator::{DmsSettings, Integrator};
use ocv_render::render::Pass;
use ocv_render::scene::Scene;

use crate::accum::Accum;
use crate::metrics::{errors, Errors, Reference};
use crate::variant::dms_with;

/// What to compare.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// The `dms` settings every method shares (see [`crate::variant::base_dms`]); each
    /// method replaces the estimator and the samples per estimate.
    pub base: DmsSettings,
    /// Estimators, the first being the baseline (its time sets the equal-time budget).
    pub estimators: Vec<&'static EstimatorInfo>,
    /// Samples per estimate (`None`: the base settings').
    pub spe: Option<u32>,
    /// Samples per pixel at equal samples.
    pub spp: u32,
    /// Also compare at equal time.
    pub equal_time: bool,
    /// Equal-time budget as a multiple of the baseline's equal-samples time.
    pub budget_factor: f64,
    /// Luminance scale, cd/m² per unit.
    pub scale: f64,
    /// Worker threads (0: all cores).
    pub threads: usize,
}

/// The error after one more pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Samples per pixel so far.
    pub spp: u64,
    /// Render seconds so far.
    pub seconds: f64,
    /// The errors of the image so far.
    pub errors: Errors,
}

/// One estimator's results.
#[derive(Debug, Clone)]
pub struct MethodResult {
    /// The estimator.
    pub estimator: &'static EstimatorInfo,
    /// Its render at equal samples.
    pub samples: Accum,
    /// Its errors at equal samples.
    pub samples_errors: Errors,
    /// Its render and errors at equal time.
    pub time: Option<(Accum, Errors)>,
    /// Errors after every pass.
    pub curve: Vec<CurvePoint>,
}

/// The comparison of one scene.
#[derive(Debug, Clone)]
pub struct SceneComparison {
    /// Scene name (for tables and file names).
    pub name: String,
    /// Samples per estimate used.
    pub spe: u32,
    /// Samples per pixel at equal samples.
    pub spp: u32,
    /// The reference.
    pub reference: Reference,
    /// Samples per pixel of the reference.
    pub reference_spp: u64,
    /// Methods, in the order given.
    pub methods: Vec<MethodResult>,
    /// The equal-time budget in seconds.
    pub budget: Option<f64>,
    /// The luminance scale of the errors.
    pub scale: f64,
    /// What a reader must know (reference noise above 1% of an error, …).
    pub warnings: Vec<String>,
}

/// One line of a results table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Scene.
    pub scene: String,
    /// Estimator name.
    pub method: String,
    /// "equal samples" or "equal time".
    pub mode: &'static str,
    /// Samples per estimate.
    pub spe: u32,
    /// Samples per pixel.
    pub spp: u64,
    /// Render seconds.
    pub seconds: f64,
    /// The errors.
    pub errors: Errors,
    /// `1 / (E² · t)` with `E` the perceptual error.
    pub efficiency: f64,
}

/// Efficiency `1 / (E² t)`.
pub fn efficiency(e: f64, t: f64) -> f64 {
    if e > 0.0 && t > 0.0 {
        1.0 / (e * e * t)
    } else {
        f64::INFINITY
    }
}

impl SceneComparison {
    /// The table rows: every method at equal samples, then at equal time.
    pub fn rows(&self) -> Vec<Row> {
        let row = |m: &MethodResult, mode, a: &Accum, e: &Errors| Row {
            scene: self.name.clone(),
            method: m.estimator.name.to_string(),
            mode,
            spe: self.spe,
            spp: a.spp,
            seconds: a.seconds,
            errors: *e,
            efficiency: efficiency(e.perceptual, a.seconds),
        };
        let mut rows: Vec<Row> = self
            .methods
            .iter()
            .map(|m| row(m, "equal samples", &m.samples, &m.samples_errors))
            .collect();
        for m in &self.methods {
            if let Some((a, e)) = &m.time {
                rows.push(row(m, "equal time", a, e));
            }
        }
        rows
    }

    /// The result of the estimator called `name`.
    pub fn method(&self, name: &str) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.estimator.name == name)
    }
}

/// Progress messages: `(what, fraction done)`.
pub type CompareProgress<'a> = &'a (dyn Fn(&str, f64) + Sync);

struct Run {
    estimator: &'static EstimatorInfo,
    integrator: Integrator,
    acc: Accum,
    curve: Vec<CurvePoint>,
    last_pass: f64,
}

fn pass(
    scene: &Scene,
    run: &mut Run,
    reference: &Reference,
    spec: &CompareSpec,
    cancel: &AtomicBool,
) -> Result<(), String> {
    let before = run.acc.seconds;
    // Pass k takes sample k mod SPP of the SPP-sample set of stream k / SPP: the first
    // SPP passes are exactly one SPP render (stratified when the scene's sampler is), later
    // ones add further independent sets.
    let k = run.acc.passes;
    let pass = Pass {
        first: k % spec.spp,
        spp: 1,
        count: spec.spp,
        stream: u64::from(k / spec.spp),
        aov: false,
    };
    if !run.acc.render_pass(
        scene,
        &run.integrator,
        &pass,
        spec.threads,
        &|_, _| {},
        cancel,
    )? {
        return Err("interrupted".into());
    }
    run.last_pass = run.acc.seconds - before;
    let e = errors(&run.acc.image(), reference, spec.scale)?;
    run.curve.push(CurvePoint {
        spp: run.acc.spp,
        seconds: run.acc.seconds,
        errors: e,
    });
    Ok(())
}

/// The order of the methods in round `r`: forwards in even rounds, backwards in odd ones.
fn round_order(n: usize, r: u32) -> Vec<usize> {
    if r.is_multiple_of(2) {
        (0..n).collect()
    } else {
        (0..n).rev().collect()
    }
}

/// The median over rounds of `a`'s pass time over `b`'s, pairing the passes both
/// rendered (same samples, adjacent in time): the per-sample cost ratio, robust to the
/// load spikes of a shared machine.
pub fn paired_time_ratio(a: &MethodResult, b: &MethodResult) -> Option<f64> {
    let times = |m: &MethodResult| -> Vec<f64> {
        let mut prev = 0.0;
        m.curve
            .iter()
            .map(|c| {
                let d = c.seconds - prev;
                prev = c.seconds;
                d
            })
            .collect()
    };
    let (ta, tb) = (times(a), times(b));
    let mut r: Vec<f64> = ta
        .iter()
        .zip(&tb)
        .filter(|(x, y)| **x > 0.0 && **y > 0.0)
        .map(|(x, y)| x / y)
        .collect();
    if r.is_empty() {
        return None;
    }
    r.sort_by(f64::total_cmp);
    let k = r.len();
    Some(if k % 2 == 1 {
        r[k / 2]
    } else {
        0.5 * (r[k / 2 - 1] + r[k / 2])
    })
}

/// Compares `spec.estimators` on `scene` against `reference`, each with the `dms`
/// integrator of `spec.base` and its own estimator.
pub fn compare(
    scene: &Scene,
    name: &str,
    reference: Reference,
    reference_spp: u64,
    spec: &CompareSpec,
    progress: CompareProgress<'_>,
    cancel: &AtomicBool,
) -> Result<SceneComparison, String> {
    if spec.estimators.is_empty() {
        return Err("no estimators to compare".into());
    }
    if spec.spp == 0 {
        return Err("--spp must be at least 1".into());
    }
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    if (reference.image.width, reference.image.height) != (w, h) {
        return Err(format!(
            "the reference is {}×{}, the scene {w}×{h}",
            reference.image.width, reference.image.height
        ));
    }
    let spe = spec.spe.unwrap_or(spec.base.spe);
    let mut runs: Vec<Run> = spec
        .estimators
        .iter()
        .map(|&e| {
            Ok(Run {
                estimator: e,
                integrator: dms_with(scene, &spec.base, e, Some(spe))?,
                acc: Accum::new(w, h),
                curve: Vec::new(),
                last_pass: 0.0,
            })
        })
        .collect::<Result<_, String>>()?;
    let n = runs.len();
    let total = f64::from(spec.spp) * n as f64;
    // Equal samples, methods interleaved pass by pass, in alternating order (so no
    // method always runs first in a round).
    for p in 0..spec.spp {
        for i in round_order(n, p) {
            let run = &mut runs[i];
            progress(
                &format!(
                    "{name}: {} pass {}/{} (equal samples)",
                    run.estimator.name,
                    p + 1,
                    spec.spp
                ),
                (f64::from(p) * n as f64 + i as f64) / total,
            );
            pass(scene, run, &reference, spec, cancel)?;
        }
    }
    let mut methods: Vec<MethodResult> = runs
        .iter()
        .map(|r| MethodResult {
            estimator: r.estimator,
            samples: r.acc.clone(),
            samples_errors: r.curve.last().map(|c| c.errors).unwrap_or(Errors {
                perceptual: f64::NAN,
                perceptual_raw: f64::NAN,
                reference_noise: f64::NAN,
                mse: f64::NAN,
                rel_mse: f64::NAN,
            }),
            time: None,
            curve: Vec::new(),
        })
        .collect();
    let mut budget = None;
    if spec.equal_time {
        let b = runs[0].acc.seconds * spec.budget_factor;
        budget = Some(b);
        equal_time_passes(
            scene, &mut runs, b, &reference, spec, name, progress, cancel,
        )?;
        for (m, r) in methods.iter_mut().zip(&runs) {
            let e = errors(&r.acc.image(), &reference, spec.scale)?;
            m.time = Some((r.acc.clone(), e));
        }
    }
    for (m, r) in methods.iter_mut().zip(&mut runs) {
        m.curve = std::mem::take(&mut r.curve);
    }
    let mut c = SceneComparison {
        name: name.to_string(),
        spe,
        spp: spec.spp,
        reference: reference.clone(),
        reference_spp,
        methods,
        budget,
        scale: spec.scale,
        warnings: Vec::new(),
    };
    c.warnings.extend(reference_noise_warning(&c));
    Ok(c)
}

/// After the equal-samples passes: every method takes further passes while that brings
/// its render time closer to `budget` seconds.
#[allow(
    clippy::too_many_arguments,
    reason = "the state of one comparison, passed through"
)]
fn equal_time_passes(
    scene: &Scene,
    runs: &mut [Run],
    b: f64,
    reference: &Reference,
    spec: &CompareSpec,
    name: &str,
    progress: CompareProgress<'_>,
    cancel: &AtomicBool,
) -> Result<(), String> {
    let n = runs.len();
    // Each method takes passes while that brings its time closer to the budget.
    for round in 0..100_000u32 {
        let mut any = false;
        for i in round_order(n, spec.spp + round) {
            let run = &mut runs[i];
            let t = run.acc.seconds;
            if t + 0.5 * run.last_pass < b {
                progress(
                    &format!(
                        "{name}: {} pass {} (equal time, {:.1}s of {:.1}s)",
                        run.estimator.name,
                        run.acc.passes + 1,
                        t,
                        b
                    ),
                    (t / b).min(1.0),
                );
                pass(scene, run, reference, spec, cancel)?;
                any = true;
            }
        }
        if !any || round == 99_999 {
            break;
        }
    }
    Ok(())
}

/// One warning per scene, for the error the reference's noise affects most (when it
/// would raise the uncorrected error by more than 1%).
fn reference_noise_warning(c: &SceneComparison) -> Option<String> {
    // One warning per scene, for the error the reference's noise affects most.
    let worst = c.rows().into_iter().max_by(|a, b| {
        a.errors
            .reference_inflation()
            .total_cmp(&b.errors.reference_inflation())
    });
    if let Some(r) = worst.filter(|r| r.errors.reference_inflation() > 0.01) {
        return Some(format!(
            "{}: the reference's own noise ({:.3}) is {:.0}% of the smallest error it measures \
             ({} at {}, {:.3}) and would raise it by {:.1}% (over 1%); the tables report \
             noise-corrected errors, which stay unbiased — a reference with more samples \
             makes them less noisy",
            r.scene,
            r.errors.reference_noise,
            100.0 * r.errors.reference_noise / r.errors.perceptual,
            r.method,
            r.mode,
            r.errors.perceptual,
            100.0 * r.errors.reference_inflation()
        ));
    }
    None
}
