//! `ocv sweep`: where OCV pays. Every estimator × samples per estimate (1, 2, 4, …, 64)
//! and plain `direct` get the same wall-clock budget on one scene, against one cached
//! reference; each configuration's error, efficiency `1/(E²·t)`, error ratio to plain
//! `direct` and measured bias, and the best configuration per estimator.
//!
//! Every configuration first renders two small complete sets that time it
//! ([`crate::compare::PROBE_PASSES`]), then one complete stratified set of the scene's
//! sampler sized to end near the budget, in passes of about [`PASS_SHADING_SAMPLES`]
//! shading samples per pixel (at least one camera sample) interleaved with the other
//! configurations'. A render is so as stratified as one render of its samples would be:
//! neither cut part-way through a set nor split into many small sets, both of which cost
//! a configuration luck-dependent or systematic error (see [`crate::compare`]). Ratios
//! to plain `direct` are normalised to its time. The bias z-scores come from the spread
//! between the passes, which are parts of one set and so vary more than independent
//! renders of their size would: z is conservative (a large |z| is a real bias). A
//! configuration the estimator refuses (e.g. cross-fitted OCV with fewer than 2 samples
//! per component) is listed with the reason.

use std::fmt::Write as _;
use std::sync::atomic::AtomicBool;

use ocv_estimators::EstimatorInfo;
use ocv_render::integrator::DmsSettings;
use ocv_render::scene::Scene;

use crate::compare::{compare_on, CompareProgress, CompareSpec, MethodResult, SceneComparison};
use crate::exec::{Executor, Local};
use crate::method::{plain_name, Method};
use crate::metrics::Reference;
use crate::plot::{Plot, Series, PALETTE};
use crate::report::tables::{fmt_bias, fmt_sig};

/// Shading samples per pixel of one pass (for configurations whose camera sample takes
/// fewer; one camera sample otherwise).
pub const PASS_SHADING_SAMPLES: u32 = 8;

/// The default samples per estimate: 1, 2, 4, …, 64.
pub const DEFAULT_SPES: [u32; 7] = [1, 2, 4, 8, 16, 32, 64];

/// What to sweep.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// Shared `dms` settings.
    pub base: DmsSettings,
    /// Estimators.
    pub estimators: Vec<&'static EstimatorInfo>,
    /// Samples per estimate.
    pub spes: Vec<u32>,
    /// Seconds of rendering per configuration.
    pub budget: f64,
    /// Luminance scale, cd/m² per unit.
    pub scale: f64,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Render exactly these passes instead of planning them from timings (see
    /// [`crate::plan`]).
    pub replay: Option<crate::plan::Plan>,
}

/// A configuration the estimator refused, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Refused {
    /// The method label.
    pub label: String,
    /// The reason.
    pub why: String,
}

/// A sweep's results.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Every configuration at equal time (plain `direct` first).
    pub comparison: SceneComparison,
    /// The configurations that could not run.
    pub refused: Vec<Refused>,
    /// The estimators swept, in order.
    pub estimators: Vec<&'static EstimatorInfo>,
}

/// The methods of a sweep: the plain baseline `plain` (see
/// [`crate::method::plain_name`]), then every estimator at every SPE.
pub fn methods(
    estimators: &[&EstimatorInfo],
    spes: &[u32],
    plain: &str,
) -> Result<Vec<Method>, String> {
    let mut out = vec![Method::parse(plain)?];
    for e in estimators {
        for s in spes {
            out.push(Method::parse(&format!("{}@spe={s}", e.name))?);
        }
    }
    Ok(out)
}

/// Runs the sweep on `scene` against `reference`, rendering here.
pub fn sweep(
    scene: &Scene,
    name: &str,
    reference: Reference,
    reference_spp: u64,
    spec: &SweepSpec,
    progress: CompareProgress<'_>,
    cancel: &AtomicBool,
) -> Result<Sweep, String> {
    let local = Local {
        scene,
        threads: spec.threads,
        cancel,
    };
    sweep_on(
        scene,
        name,
        reference,
        reference_spp,
        spec,
        &local,
        progress,
    )
}

/// [`sweep`] with the passes rendered by `exec` (see [`crate::exec`]).
pub fn sweep_on(
    scene: &Scene,
    name: &str,
    reference: Reference,
    reference_spp: u64,
    spec: &SweepSpec,
    exec: &dyn Executor,
    progress: CompareProgress<'_>,
) -> Result<Sweep, String> {
    if !(spec.budget > 0.0 && spec.budget.is_finite()) {
        return Err(format!(
            "the budget must be a positive number of seconds, got {}",
            spec.budget
        ));
    }
    if spec.spes.is_empty() || spec.estimators.is_empty() {
        return Err("a sweep needs at least one estimator and one SPE".into());
    }
    let mut ok = Vec::new();
    let mut refused = Vec::new();
    for m in methods(&spec.estimators, &spec.spes, plain_name(&spec.base))? {
        match m.build(scene, &spec.base, PASS_SHADING_SAMPLES) {
            Ok(_) => ok.push(m),
            Err(why) => refused.push(Refused {
                label: m.label.clone(),
                why,
            }),
        }
    }
    if !ok.iter().any(Method::is_plain) {
        return Err(refused
            .first()
            .map(|r| r.why.clone())
            .unwrap_or_else(|| "the plain baseline cannot render this scene".into()));
    }
    let cspec = CompareSpec {
        base: spec.base.clone(),
        methods: ok,
        // One pass of a method: PASS_SHADING_SAMPLES / its shading samples per camera
        // sample camera samples (at least 1).
        spe: Some(PASS_SHADING_SAMPLES),
        spp: 1,
        equal_samples: false,
        equal_time: true,
        budget_factor: 1.0,
        budget_seconds: Some(spec.budget),
        scale: spec.scale,
        threads: spec.threads,
        replay: spec.replay.clone(),
    };
    let comparison = compare_on(
        scene,
        name,
        reference,
        reference_spp,
        &cspec,
        exec,
        progress,
    )?;
    Ok(Sweep {
        comparison,
        refused,
        estimators: spec.estimators.clone(),
    })
}

/// Efficiency `1/(E²·t)` of a method's equal-time render (perceptual error).
fn efficiency(m: &MethodResult) -> f64 {
    m.time.as_ref().map_or(f64::NAN, |o| {
        crate::compare::efficiency(o.errors.perceptual, o.acc.seconds)
    })
}

impl Sweep {
    /// Every configuration of `estimator`, by SPE.
    pub fn of(&self, estimator: &EstimatorInfo) -> Vec<&MethodResult> {
        let mut v: Vec<&MethodResult> = self
            .comparison
            .methods
            .iter()
            .filter(|m| m.method.estimator() == Some(estimator))
            .collect();
        v.sort_by_key(|m| m.spe);
        v
    }

    /// The configuration of `estimator` with the highest efficiency.
    pub fn best(&self, estimator: &EstimatorInfo) -> Option<&MethodResult> {
        self.of(estimator)
            .into_iter()
            .filter(|m| efficiency(m).is_finite())
            .max_by(|a, b| efficiency(a).total_cmp(&efficiency(b)))
    }

    /// The labels of plain `direct` and of every estimator's best configuration.
    pub fn shown(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .comparison
            .plain()
            .map(|m| m.label().to_string())
            .into_iter()
            .collect();
        for e in &self.estimators {
            if let Some(b) = self.best(e) {
                v.push(b.label().to_string());
            }
        }
        v
    }

    /// The summary: the best configuration per estimator with its error ratios to plain
    /// `direct` (normalised to its time) and its bias, then the refused configurations.
    pub fn summary_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "| Estimator | Best SPE | SPP reached | Time (s) | Perceptual error | relMSE | Efficiency 1/(E²t) | Error / plain | relMSE / plain | Bias, image (z) | Bias, worst of 4×4 cells (z) | Passes |"
        );
        s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        let plain = self.comparison.plain().and_then(|p| p.time.as_ref());
        let mut line = |label: &str, spe: String, m: &MethodResult| {
            let Some(o) = &m.time else { return };
            let ratios = plain.map(|p| crate::compare::vs_plain(o, p, true));
            let ratio = |r: Option<f64>| r.map_or_else(|| "—".into(), |r| format!("{r:.3}"));
            let _ = writeln!(
                s,
                "| {label} | {spe} | {} | {:.2} | {:.4} | {} | {} | {} | {} | {} | {} | {} |",
                o.acc.spp,
                o.acc.seconds,
                o.errors.perceptual,
                fmt_sig(o.errors.rel_mse),
                fmt_sig(efficiency(m)),
                ratio(ratios.map(|r| r.0)),
                ratio(ratios.map(|r| r.1)),
                fmt_bias(&o.bias.image),
                fmt_bias(&o.bias.worst_cell()),
                o.bias.passes
            );
        };
        if let Some(p) = self.comparison.plain() {
            line(&format!("{} (plain)", p.label()), "—".into(), p);
        }
        for e in &self.estimators {
            if let Some(b) = self.best(e) {
                line(
                    e.name,
                    b.spe.map_or_else(|| "—".into(), |v| v.to_string()),
                    b,
                );
            }
        }
        if !self.refused.is_empty() {
            s.push_str("\nRefused configurations:\n\n");
            for r in &self.refused {
                let _ = writeln!(s, "- `{}`: {}", r.label, r.why);
            }
        }
        s
    }

    /// The plots: perceptual error and efficiency against SPE, one line per estimator and
    /// plain `direct` as a flat line. Returns `(file, caption)`.
    pub fn write_plots(&self, dir: &std::path::Path) -> Result<Vec<(String, String)>, String> {
        let (lo, hi) = self
            .comparison
            .methods
            .iter()
            .filter_map(|m| m.spe)
            .fold((u32::MAX, 0), |(a, b), s| (a.min(s), b.max(s)));
        type Value = fn(&MethodResult) -> f64;
        let plots: [(&str, &str, Value); 2] = [
            ("sweep_error.png", "perceptual error at equal time", |m| {
                m.time.as_ref().map_or(f64::NAN, |o| o.errors.perceptual)
            }),
            ("sweep_efficiency.png", "efficiency 1/(E²t)", efficiency),
        ];
        let mut out = Vec::new();
        for (file, what, value) in plots {
            let mut series: Vec<Series> = self
                .estimators
                .iter()
                .enumerate()
                .map(|(i, e)| Series {
                    label: e.name.to_string(),
                    colour: PALETTE[i % PALETTE.len()],
                    points: self
                        .of(e)
                        .iter()
                        .filter_map(|m| m.spe.map(|s| (f64::from(s), value(m))))
                        .collect(),
                })
                .collect();
            if let (Some(p), true) = (self.comparison.plain(), lo <= hi) {
                let v = value(p);
                series.push(Series {
                    label: format!("{} (plain)", p.label()),
                    colour: [110, 110, 110],
                    points: vec![(f64::from(lo), v), (f64::from(hi.max(lo + 1)), v)],
                });
            }
            Plot {
                title: format!("{}: {what} vs samples per estimate", self.comparison.name),
                x_label: "samples per estimate".into(),
                y_label: what.into(),
                series,
            }
            .write_png(&dir.join(file), 640, 400)?;
            out.push((file.to_string(), format!("{what} against SPE")));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_has_plain_direct_and_every_estimator_at_every_spe() {
        let e = [
            ocv_estimators::registry::find("mis").unwrap(),
            ocv_estimators::registry::find("ocv").unwrap(),
        ];
        let m = methods(&e, &[1, 8], crate::method::PLAIN).unwrap();
        let labels: Vec<&str> = m.iter().map(|m| m.label.as_str()).collect();
        assert_eq!(
            labels,
            ["direct", "mis@spe=1", "mis@spe=8", "ocv@spe=1", "ocv@spe=8"]
        );
    }
}
