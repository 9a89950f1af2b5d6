//! Comparing methods (integrators with their settings, [`crate::method`]) on one scene
//! against its reference: equal samples (the paper's Table 1; methods with other samples
//! per camera sample get as many shading samples per pixel) and equal time (every method
//! gets the same wall-clock budget), with the error after every pass for convergence
//! curves, the error ratio to plain `direct`, and the measured bias ([`crate::bias`]).
//!
//! Every method renders its equal-samples spp in at most SPP passes, the parts of one
//! stratified set, so methods at the same settings see common random numbers and those
//! passes are exactly one render. At equal time a method then renders one more complete
//! stratified set, sized from its measured time per camera sample to fill the budget
//! ([`plan_set`]); without an equal-samples render, [`PROBE_PASSES`] small complete sets
//! time it first. Every render is therefore a union of complete sets: a render that ends
//! part-way through a stratified set is noisier than one that ends on a complete set, and
//! splitting a budget into many small sets throws stratification away (measured on
//! checkers, 128×128: plain `direct` at 252 spp, one set: relMSE 7.3e-5; 63 sets of 4:
//! 1.34e-4; `ocv-carry@spe=4` at 92 spp, one set: 2.8e-5; 92 sets of 1: 1.24e-4). The passes of the methods are interleaved so that a noisy
//! machine slows all of them alike.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use ocv_render::image::Image;
use ocv_render::integrator::{DmsSettings, Integrator};
use ocv_render::render::Pass;
use ocv_render::scene::Scene;

use crate::accum::Accum;
use crate::bias::{Bias, MIN_PASSES_FOR_Z};
use crate::exec::{fingerprint, new_chain, Event, Executor, Job, Local, PassOutput, Work};
use crate::method::Method;
use crate::metrics::{errors, Errors, Reference};

/// What to compare.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// The `dms` settings every `dms` method shares (see [`crate::variant::base_dms`]);
    /// each replaces the estimator and, when it says so, the samples per estimate.
    pub base: DmsSettings,
    /// Methods ([`crate::method`]); the first one's equal-samples time sets the
    /// equal-time budget unless [`CompareSpec::budget_seconds`] does.
    pub methods: Vec<Method>,
    /// Samples per estimate of the `dms` methods that set none (`None`: the base
    /// settings').
    pub spe: Option<u32>,
    /// Samples per pixel at equal samples of a method at the comparison's SPE; the others
    /// get as many shading samples per pixel (see [`crate::method`]).
    pub spp: u32,
    /// Compare at equal samples.
    pub equal_samples: bool,
    /// Also compare at equal time.
    pub equal_time: bool,
    /// Equal-time budget as a multiple of the first method's equal-samples time.
    pub budget_factor: f64,
    /// Equal-time budget in seconds (replaces `budget_factor`; needed without equal
    /// samples).
    pub budget_seconds: Option<f64>,
    /// Luminance scale, cd/m² per unit.
    pub scale: f64,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Render exactly these passes at equal time instead of planning them from timings
    /// (a [`Plan`] recorded by an earlier comparison: the same images and errors, bit for
    /// bit, on any machine); needs `equal_time` without `equal_samples`.
    pub replay: Option<Plan>,
}

pub use crate::plan::Plan;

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

/// A method's render at one budget, with its errors and measured bias.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The render.
    pub acc: Accum,
    /// Its errors.
    pub errors: Errors,
    /// Its measured bias.
    pub bias: Bias,
}

/// One method's results.
#[derive(Debug, Clone)]
pub struct MethodResult {
    /// The method.
    pub method: Method,
    /// Samples per estimate (`dms` methods).
    pub spe: Option<u32>,
    /// Shading samples per camera sample.
    pub shading_samples: u32,
    /// Camera samples per pixel of each pass.
    pub pass_spp: u32,
    /// At equal samples.
    pub samples: Option<Outcome>,
    /// At equal time.
    pub time: Option<Outcome>,
    /// Errors after every pass.
    pub curve: Vec<CurvePoint>,
    /// Its passes, in the order they were added (see [`Plan`]).
    pub passes: Vec<Pass>,
}

impl MethodResult {
    /// Its label.
    pub fn label(&self) -> &str {
        &self.method.label
    }

    /// The outcome the report shows: equal samples when there is one, else equal time.
    pub fn shown(&self) -> Option<&Outcome> {
        self.samples.as_ref().or(self.time.as_ref())
    }
}

/// The comparison of one scene.
#[derive(Debug, Clone)]
pub struct SceneComparison {
    /// Scene name (for tables and file names).
    pub name: String,
    /// Samples per estimate of the methods that set none.
    pub spe: u32,
    /// Samples per pixel at equal samples (of a method at that SPE).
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
    /// Method label.
    pub method: String,
    /// "equal samples" or "equal time".
    pub mode: &'static str,
    /// Samples per estimate (`dms` methods).
    pub spe: Option<u32>,
    /// Samples per pixel.
    pub spp: u64,
    /// Render seconds.
    pub seconds: f64,
    /// The errors.
    pub errors: Errors,
    /// `1 / (E² · t)` with `E` the perceptual error.
    pub efficiency: f64,
    /// Perceptual error and relMSE over plain `direct`'s in the same mode (when the
    /// comparison has it). At equal time, normalised to `direct`'s time (relMSE × t/t₀,
    /// perceptual error × √(t/t₀): the ratio at exactly equal time when error² falls as
    /// 1/t), since planned sets end near the budget, not on it.
    pub vs_plain: Option<(f64, f64)>,
    /// The measured bias.
    pub bias: Bias,
}

/// Perceptual error and relMSE of `o` over those of the plain method's `p`; at equal time
/// normalised to `p`'s time (see [`Row::vs_plain`]).
pub fn vs_plain(o: &Outcome, p: &Outcome, equal_time: bool) -> (f64, f64) {
    let t = if equal_time && o.acc.seconds > 0.0 && p.acc.seconds > 0.0 {
        o.acc.seconds / p.acc.seconds
    } else {
        1.0
    };
    (
        o.errors.perceptual / p.errors.perceptual * t.sqrt(),
        o.errors.rel_mse / p.errors.rel_mse * t,
    )
}

/// [`Row::mode`] at equal time.
pub const EQUAL_TIME: &str = "equal time";
/// The mode of images made elsewhere (`ocv compare --images`).
pub const EXTERNAL: &str = "external image";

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
        let plain = self.plain();
        let row = |m: &MethodResult, mode, o: &Outcome, p: Option<&Outcome>| {
            // Images made elsewhere have no render time here.
            let external = m.method.kind == crate::method::Kind::External;
            let seconds = if external { f64::NAN } else { o.acc.seconds };
            Row {
                scene: self.name.clone(),
                method: m.label().to_string(),
                mode: if external { EXTERNAL } else { mode },
                spe: m.spe,
                spp: o.acc.spp,
                seconds,
                errors: o.errors,
                efficiency: if external {
                    f64::NAN
                } else {
                    efficiency(o.errors.perceptual, seconds)
                },
                vs_plain: p.map(|p| vs_plain(o, p, mode == EQUAL_TIME)),
                bias: o.bias.clone(),
            }
        };
        let mut rows = Vec::new();
        for m in &self.methods {
            if let Some(o) = &m.samples {
                rows.push(row(
                    m,
                    "equal samples",
                    o,
                    plain.and_then(|p| p.samples.as_ref()),
                ));
            }
        }
        for m in &self.methods {
            if let Some(o) = &m.time {
                rows.push(row(m, EQUAL_TIME, o, plain.and_then(|p| p.time.as_ref())));
            }
        }
        rows
    }

    /// A comparison of images made elsewhere only, against `reference` (add them with
    /// [`SceneComparison::add_external`]): for scoring and viewing other renderers'
    /// images without rendering.
    pub fn of_images(name: &str, reference: Reference, scale: f64) -> Self {
        Self {
            name: name.to_string(),
            spe: 0,
            spp: 0,
            reference,
            reference_spp: 0,
            methods: Vec::new(),
            budget: None,
            scale,
            warnings: Vec::new(),
        }
    }

    /// Adds images made elsewhere (`images`: independent renders of one method at `spp`
    /// samples per pixel, e.g. Mitsuba 3's with different seeds) as the row `label`,
    /// scored against this comparison's reference like its methods: their mean image's
    /// errors and, from their spread, the measured bias (z-scores from 8 images).
    pub fn add_external(&mut self, label: &str, images: &[Image], spp: u64) -> Result<(), String> {
        if images.is_empty() {
            return Err(format!("{label}: no images"));
        }
        if self.methods.iter().any(|m| m.label() == label) {
            return Err(format!(
                "{label}: a method of the comparison has that label already; name the images \
                 LABEL=FILE,..."
            ));
        }
        let (w, h) = (self.reference.image.width, self.reference.image.height);
        let mut acc = Accum::new(w, h);
        for (k, img) in images.iter().enumerate() {
            acc.add_image(img, spp)
                .map_err(|e| format!("{label}, image {}: {e}", k + 1))?;
        }
        let errors = errors(&acc.image(), &self.reference, self.scale)?;
        let bias = acc.bias(&self.reference);
        self.methods.push(MethodResult {
            method: crate::method::Method::external(label),
            spe: None,
            shading_samples: 0,
            pass_spp: 0,
            samples: Some(Outcome { acc, errors, bias }),
            time: None,
            curve: Vec::new(),
            passes: Vec::new(),
        });
        Ok(())
    }

    /// The result of the method labelled `label`.
    pub fn method(&self, label: &str) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.label() == label)
    }

    /// The plain baseline (`direct` with its defaults), when compared.
    pub fn plain(&self) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.method.is_plain())
    }
}

/// Progress messages: `(what, fraction done)`.
pub type CompareProgress<'a> = &'a (dyn Fn(&str, f64) + Sync);

struct Run {
    method: Method,
    spe: Option<u32>,
    shading: u32,
    integrator: Arc<Integrator>,
    /// What a worker builds the integrator from.
    work: Work,
    /// [`crate::exec::fingerprint`] of `integrator`.
    fingerprint: u64,
    /// Its passes' chain (see [`Job::chain`]): a method's passes share one integrator.
    chain: u64,
    /// Camera samples per pixel of each pass.
    pass_spp: u32,
    /// Passes at equal samples (the parts of one stratified set).
    set: u32,
    /// The passes still to render, in order.
    queue: std::collections::VecDeque<Pass>,
    /// The passes added so far, in order.
    done: Vec<Pass>,
    acc: Accum,
    curve: Vec<CurvePoint>,
}

impl Run {
    /// Seconds per pass so far (not finite before any pass), over the passes the bias z-score
    /// counts ([`Accum::passes`]).
    fn seconds_per_pass(&self) -> f64 {
        self.acc.seconds / f64::from(self.acc.passes)
    }

    fn new(
        scene: &Scene,
        method: &Method,
        spec: &CompareSpec,
        spe: u32,
        (w, h): (usize, usize),
    ) -> Result<Self, String> {
        let integrator = method.build(scene, &spec.base, spe)?;
        let shading = integrator.shading_samples();
        let spe_of = match &integrator {
            Integrator::Dms(s) => Some(s.spe),
            Integrator::Irrcache(s) => Some(s.dms.spe),
            _ => None,
        };
        // Equal shading samples per pixel unless the method sets its spp.
        let spp = method.spp.unwrap_or_else(|| {
            let n = (f64::from(spec.spp) * f64::from(spe) / f64::from(shading)).round();
            n.clamp(1.0, f64::from(u32::MAX)) as u32
        });
        let (pass_spp, set) = pass_plan(spp, spec.spp);
        Ok(Self {
            method: method.clone(),
            spe: spe_of,
            shading,
            fingerprint: fingerprint(&integrator),
            chain: new_chain(),
            integrator: Arc::new(integrator),
            work: Work::Method {
                label: method.label.clone(),
                spe,
            },
            pass_spp,
            set,
            queue: Default::default(),
            done: Vec::new(),
            acc: Accum::new(w, h),
            curve: Vec::new(),
        })
    }

    fn label(&self) -> &str {
        &self.method.label
    }
}

/// Splits `spp` samples per pixel into at most `passes` passes of equal size (fewer when
/// `spp` has no divisor that fits): `(samples per pass, passes)`.
fn pass_plan(spp: u32, passes: u32) -> (u32, u32) {
    let passes = passes.max(1);
    if spp <= passes {
        return (1, spp.max(1));
    }
    let d = (spp.div_ceil(passes)..=spp)
        .find(|d| spp.is_multiple_of(*d))
        .unwrap_or(spp);
    (d, spp / d)
}

/// Small complete sets a method renders to time itself when equal time has no
/// equal-samples render to plan from (kept: they are part of its render).
pub const PROBE_PASSES: u32 = 2;

/// Random stream of a method's equal-samples set; its probe sets take the next
/// [`PROBE_PASSES`], its equal-time set [`TIME_STREAM`].
const SAMPLES_STREAM: u64 = 0;
/// Random stream of a method's first equal-time set (the next ones follow).
pub const TIME_STREAM: u64 = 1 + PROBE_PASSES as u64;

/// The `parts` passes of `part_spp` camera samples that make one stratified set of
/// `parts · part_spp` samples of `stream`: together exactly one render of that set.
fn set_passes(parts: u32, part_spp: u32, stream: u64) -> impl Iterator<Item = Pass> {
    (0..parts).map(move |k| Pass {
        first: k * part_spp,
        spp: part_spp,
        count: parts * part_spp,
        stream,
        aov: false,
        last: false,
    })
}

/// The equal-time budget a comparison without `budget_seconds` gives: `factored` (the
/// first method's equal-samples time × the budget factor), or more where a method's
/// passes, at the `seconds_per_pass` it took at equal samples, would not reach
/// [`MIN_PASSES_FOR_Z`] in it. A method with fewer passes gets no bias z-score; at equal
/// time the slower methods got 6–7 of the 8 a z needs, so their rows had none. The
/// budget is then the time of `MIN_PASSES_FOR_Z + ½` passes of the slowest method (the
/// half: a plan rounds to whole passes, and timings move).
pub fn factor_budget(factored: f64, seconds_per_pass: impl IntoIterator<Item = f64>) -> f64 {
    let z = (f64::from(MIN_PASSES_FOR_Z) + 0.5)
        * seconds_per_pass
            .into_iter()
            .filter(|t| t.is_finite())
            .fold(0.0, f64::max);
    factored.max(z)
}

/// Passes of `pass_spp` camera samples that fill `remaining` seconds at `seconds_per_spp`:
/// the parts of one complete set whose size is the nearest multiple of `pass_spp` (none
/// when that is 0). Public so that a test can check a comparison's rendered sets against
/// the plan its own recorded timings give.
pub fn plan_set(remaining: f64, seconds_per_spp: f64, pass_spp: u32) -> u32 {
    if !(remaining > 0.0 && seconds_per_spp > 0.0) {
        return 0;
    }
    let parts = (remaining / seconds_per_spp / f64::from(pass_spp.max(1))).round();
    parts.clamp(0.0, f64::from(u32::MAX / pass_spp.max(1))) as u32
}

/// Adds a rendered pass to `run`, with the errors of its image so far.
fn add_pass(
    run: &mut Run,
    pass: Pass,
    out: &PassOutput,
    reference: &Reference,
    spec: &CompareSpec,
) -> Result<(), String> {
    run.acc.add_output(out, pass.spp)?;
    run.done.push(pass);
    let e = errors(&run.acc.image(), reference, spec.scale)?;
    run.curve.push(CurvePoint {
        spp: run.acc.spp,
        seconds: run.acc.seconds,
        errors: e,
    });
    Ok(())
}

fn outcome(run: &Run, reference: &Reference) -> Outcome {
    if let Some(w) = run.acc.dropped_warning(run.label()) {
        eprintln!("{w}");
    }
    Outcome {
        acc: run.acc.clone(),
        errors: run.curve.last().map(|c| c.errors).unwrap_or(Errors {
            perceptual: f64::NAN,
            perceptual_raw: f64::NAN,
            reference_noise: f64::NAN,
            mse: f64::NAN,
            rel_mse: f64::NAN,
        }),
        bias: run.acc.bias(reference),
    }
}

/// The order of the methods in round `r`: forwards in even rounds, backwards in odd ones.
fn round_order(n: usize, r: u32) -> Vec<usize> {
    if r.is_multiple_of(2) {
        (0..n).collect()
    } else {
        (0..n).rev().collect()
    }
}

/// One line per method after the first: its time per shading sample over the first
/// method's (the median of its paired per-pass time ratios, scaled by the passes' shading
/// samples).
pub fn time_ratio_notes(c: &SceneComparison) -> Vec<String> {
    let mut notes = Vec::new();
    if let Some((base, rest)) = c.methods.split_first() {
        let per_pass = |m: &MethodResult| f64::from(m.shading_samples) * f64::from(m.pass_spp);
        for m in rest {
            if let Some(r) = paired_time_ratio(m, base) {
                let r = r * per_pass(base) / per_pass(m);
                notes.push(format!(
                    "{}: time per shading sample {r:.3}× {}'s (median over {} paired passes).",
                    m.label(),
                    base.label(),
                    m.curve.len().min(base.curve.len()),
                ));
            }
        }
    }
    notes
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

/// Compares `spec.methods` on `scene` against `reference`, rendering here with
/// `spec.threads` threads.
pub fn compare(
    scene: &Scene,
    name: &str,
    reference: Reference,
    reference_spp: u64,
    spec: &CompareSpec,
    progress: CompareProgress<'_>,
    cancel: &AtomicBool,
) -> Result<SceneComparison, String> {
    let local = Local {
        scene,
        threads: spec.threads,
        cancel,
    };
    compare_on(
        scene,
        name,
        reference,
        reference_spp,
        spec,
        &local,
        progress,
    )
}

/// [`compare`] with the passes rendered by `exec` (here or elsewhere: the same numbers,
/// since the passes are added in the same order).
pub fn compare_on(
    scene: &Scene,
    name: &str,
    reference: Reference,
    reference_spp: u64,
    spec: &CompareSpec,
    exec: &dyn Executor,
    progress: CompareProgress<'_>,
) -> Result<SceneComparison, String> {
    if spec.methods.is_empty() {
        return Err("no methods to compare".into());
    }
    if spec.spp == 0 {
        return Err("--spp must be at least 1".into());
    }
    if !(spec.equal_samples || (spec.equal_time && spec.budget_seconds.is_some())) {
        return Err(
            "without equal samples a comparison needs an equal-time budget in seconds".into(),
        );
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
        .methods
        .iter()
        .map(|m| Run::new(scene, m, spec, spe, (w, h)))
        .collect::<Result<_, String>>()?;
    let mut methods: Vec<MethodResult> = runs
        .iter()
        .map(|r| MethodResult {
            method: r.method.clone(),
            spe: r.spe,
            shading_samples: r.shading,
            pass_spp: r.pass_spp,
            samples: None,
            time: None,
            curve: Vec::new(),
            passes: Vec::new(),
        })
        .collect();
    if spec.replay.is_some() && (spec.equal_samples || !spec.equal_time) {
        return Err(
            "a replayed plan is an equal-time render: it cannot be combined with equal samples"
                .into(),
        );
    }
    if spec.equal_samples {
        for run in &mut runs {
            run.queue
                .extend(set_passes(run.set, run.pass_spp, SAMPLES_STREAM));
        }
        render_queues(
            exec,
            &mut runs,
            &reference,
            spec,
            0,
            &|run, k, of| format!("{name}: {} pass {k}/{of} (equal samples)", run.label()),
            progress,
        )?;
        for (m, r) in methods.iter_mut().zip(&runs) {
            m.samples = Some(outcome(r, &reference));
        }
    }
    let mut budget = None;
    if spec.equal_time {
        let b = spec.budget_seconds.unwrap_or_else(|| {
            factor_budget(
                runs[0].acc.seconds * spec.budget_factor,
                runs.iter().map(Run::seconds_per_pass),
            )
        });
        budget = Some(b);
        match &spec.replay {
            Some(plan) => replay_passes(exec, &mut runs, plan, &reference, spec, name, progress)?,
            None => equal_time_passes(exec, &mut runs, b, &reference, spec, name, progress)?,
        }
        for (m, r) in methods.iter_mut().zip(&runs) {
            m.time = Some(outcome(r, &reference));
        }
    }
    for (m, r) in methods.iter_mut().zip(&mut runs) {
        m.curve = std::mem::take(&mut r.curve);
        m.passes = std::mem::take(&mut r.done);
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
    c.warnings.extend(few_passes_warnings(&c));
    Ok(c)
}

/// Renders every run's queued passes on `exec`, interleaved round by round in
/// alternating order (so no method always runs first in a round and a noisy machine slows
/// all alike), and adds each to its run in that order.
#[allow(
    clippy::too_many_arguments,
    reason = "the state of one comparison, passed through"
)]
fn render_queues(
    exec: &dyn Executor,
    runs: &mut [Run],
    reference: &Reference,
    spec: &CompareSpec,
    first_round: u32,
    label: &dyn Fn(&Run, usize, usize) -> String,
    progress: CompareProgress<'_>,
) -> Result<(), String> {
    let n = runs.len();
    let lengths: Vec<usize> = runs.iter().map(|r| r.queue.len()).collect();
    // (run, its pass number from 1, the pass) in the order they are added.
    let mut order: Vec<(usize, usize, Pass)> = Vec::new();
    for round in 0u32.. {
        if runs.iter().all(|r| r.queue.is_empty()) {
            break;
        }
        for i in round_order(n, first_round + round) {
            if let Some(p) = runs[i].queue.pop_front() {
                order.push((i, lengths[i] - runs[i].queue.len(), p));
            }
        }
    }
    let jobs: Vec<Job> = order
        .iter()
        .map(|&(i, _, pass)| Job {
            work: runs[i].work.clone(),
            integrator: runs[i].integrator.clone(),
            fingerprint: runs[i].fingerprint,
            pass,
            chain: Some(runs[i].chain),
        })
        .collect();
    let total = jobs.len().max(1) as f64;
    let complete = exec.run(&jobs, &|_, _| {}, &mut |ev| match ev {
        Event::Started(j) => {
            let (i, k, _) = order[j];
            progress(&label(&runs[i], k, lengths[i]), j as f64 / total);
            Ok(())
        }
        Event::Done(j, out) => {
            let (i, _, pass) = order[j];
            add_pass(&mut runs[i], pass, &out, reference, spec)
        }
    })?;
    if !complete {
        return Err("interrupted".into());
    }
    Ok(())
}

/// After the equal-samples passes (or, without them, [`PROBE_PASSES`] small complete sets
/// that time each method): every method renders one more complete stratified set sized
/// from its time per camera sample so far to end near `budget` seconds ([`plan_set`]),
/// and, while that fell short by a pass or more, up to [`TIME_SETS`] − 1 further sets for
/// the time still left.
#[allow(
    clippy::too_many_arguments,
    reason = "the state of one comparison, passed through"
)]
fn equal_time_passes(
    exec: &dyn Executor,
    runs: &mut [Run],
    b: f64,
    reference: &Reference,
    spec: &CompareSpec,
    name: &str,
    progress: CompareProgress<'_>,
) -> Result<(), String> {
    if runs.iter().any(|r| r.acc.spp == 0) {
        for run in runs.iter_mut().filter(|r| r.acc.spp == 0) {
            run.queue.extend(
                (0..PROBE_PASSES)
                    .map(|k| Pass::whole(run.pass_spp, SAMPLES_STREAM + 1 + u64::from(k), false)),
            );
        }
        render_queues(
            exec,
            runs,
            reference,
            spec,
            spec.spp,
            &|run, k, of| format!("{name}: {} timing pass {k}/{of} (equal time)", run.label()),
            progress,
        )?;
    }
    // A planned set may end short of the budget (timing noise, per-pass overheads that
    // small timing passes overstate): up to TIME_SETS sets, each planned for the time
    // still left, each complete.
    for set in 0..TIME_SETS {
        let mut any = false;
        for run in runs.iter_mut() {
            let per_spp = run.acc.seconds / run.acc.spp.max(1) as f64;
            let parts = plan_set(b - run.acc.seconds, per_spp, run.pass_spp);
            any |= parts > 0;
            run.queue.extend(set_passes(
                parts,
                run.pass_spp,
                TIME_STREAM + u64::from(set),
            ));
        }
        if !any {
            break;
        }
        render_queues(
            exec,
            runs,
            reference,
            spec,
            spec.spp + 1 + set,
            &|run, k, of| {
                format!(
                    "{name}: {} pass {k}/{of} (equal time, {:.1}s of {b:.1}s)",
                    run.label(),
                    run.acc.seconds
                )
            },
            progress,
        )?;
    }
    Ok(())
}

/// Queues and renders the passes `plan` gives each method (every method needs an entry,
/// and the plan no other).
fn replay_passes(
    exec: &dyn Executor,
    runs: &mut [Run],
    plan: &Plan,
    reference: &Reference,
    spec: &CompareSpec,
    name: &str,
    progress: CompareProgress<'_>,
) -> Result<(), String> {
    for (label, _) in plan {
        if !runs.iter().any(|r| r.label() == label) {
            return Err(format!(
                "the plan has passes of \"{label}\", which this comparison does not render (replay it with the same estimators and SPEs)"
            ));
        }
    }
    for run in runs.iter_mut() {
        let (_, passes) = plan
            .iter()
            .find(|(l, _)| l == run.label())
            .ok_or_else(|| format!("the plan has no passes of \"{}\"", run.label()))?;
        run.queue.extend(passes.iter().copied());
    }
    render_queues(
        exec,
        runs,
        reference,
        spec,
        0,
        &|run, k, of| format!("{name}: {} pass {k}/{of} (replayed plan)", run.label()),
        progress,
    )
}

/// Complete sets at most a method renders at equal time after its equal-samples or
/// timing sets (each planned for the time still left).
pub const TIME_SETS: u32 = 3;

/// A warning per equal-time row with too few passes for a bias z-score (a budget in
/// seconds can be too short; [`factor_budget`] plans enough).
fn few_passes_warnings(c: &SceneComparison) -> Vec<String> {
    c.methods
        .iter()
        .filter_map(|m| {
            let t = m.time.as_ref()?;
            let n = t.acc.passes;
            (n < MIN_PASSES_FOR_Z).then(|| {
                format!(
                    "{}: {} got {n} passes at equal time, and a bias z-score needs \
                     {MIN_PASSES_FOR_Z}: its bias is reported without one (give a longer budget)",
                    c.name, m.method.label
                )
            })
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_split_the_samples_evenly_into_at_most_the_given_number() {
        // (spp, passes) → (samples per pass, passes)
        for (spp, passes, want) in [
            (128, 4, (32, 4)),
            (4, 4, (1, 4)),
            (2, 4, (1, 2)),
            (10, 4, (5, 2)),
            (7, 4, (7, 1)),
            (1, 16, (1, 1)),
            (64, 0, (64, 1)),
        ] {
            let got = pass_plan(spp, passes);
            assert_eq!(got, want, "pass_plan({spp}, {passes})");
            assert_eq!(got.0 * got.1, spp.max(1));
            assert!(got.1 <= passes.max(1));
        }
    }

    /// A set's passes cover it exactly once; a planned set fills the time left to the
    /// nearest whole pass.
    #[test]
    fn sets_are_covered_exactly_and_planned_to_the_budget() {
        let passes: Vec<Pass> = set_passes(5, 3, 7).collect();
        let mut seen = vec![0; 15];
        for p in &passes {
            assert_eq!((p.count, p.stream, p.spp), (15, 7, 3));
            for i in p.first..p.first + p.spp {
                seen[i as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "{seen:?}");
        // 10 s left at 0.1 s per camera sample, passes of 4: 100 samples = 25 passes.
        assert_eq!(plan_set(10.0, 0.1, 4), 25);
        assert_eq!(plan_set(10.0, 0.1, 3), 33);
        assert_eq!(plan_set(0.1, 0.1, 4), 0);
        assert_eq!(plan_set(-1.0, 0.1, 4), 0);
        assert_eq!(plan_set(1.0, 0.0, 4), 0);
    }

    /// The factored budget stands unless the slowest method's passes would fall short of
    /// a z-score's in it; an unmeasured (NaN) time is ignored.
    #[test]
    fn a_factored_budget_gives_every_method_a_z_scores_passes() {
        let z = f64::from(MIN_PASSES_FOR_Z) + 0.5;
        assert_eq!(factor_budget(10.0, [0.5, 1.0]), 10.0);
        assert_eq!(factor_budget(10.0, [0.5, 2.0, f64::NAN]), 2.0 * z);
        assert_eq!(factor_budget(10.0, []), 10.0);
        // Every method's plan from its own rate then reaches the passes (no method first).
        for per_pass in [[0.5, 2.0, 1.3], [2.0, 0.5, 1.3]] {
            let b = factor_budget(per_pass[0] * 4.0 * 2.0, per_pass);
            for t in per_pass {
                let more = plan_set(b - 4.0 * t, t, 1);
                assert!(4 + more >= MIN_PASSES_FOR_Z, "{t} s per pass: {more} more");
            }
        }
    }

    #[test]
    fn round_order_alternates() {
        assert_eq!(round_order(3, 0), vec![0, 1, 2]);
        assert_eq!(round_order(3, 1), vec![2, 1, 0]);
    }
}
