//! Adaptive mixture weights: each pixel (or any sequence of estimates of similar
//! integrands) learns its own `α` from its earlier samples — the paper's other
//! future-work item.
//!
//! The variance of the balance estimator is governed by the second moment
//! `M(α) = ∫ f²/p_α`, convex in `α` on the simplex, with gradient
//! `∂M/∂α_j = −∫ f² p_j / p_α²`. [`AlphaLearner`] estimates that gradient at the *base*
//! weights `b` (the paper's α) from every sample seen so far, whatever weights `q` it was
//! drawn with (each sample importance-weighted by `p_b/p_q`):
//! `T_j = mean(f² p_j / (p_b² p_q))` (luminance of `f`). One multiplicative step — the
//! EM-like update of minimum-variance population Monte Carlo (Douc et al. 2007), whose
//! fixed point is the optimum `T_j = M` for every component — gives
//! `α*_j = b_j T_j / Σ_k b_k T_k`. It is damped towards `b` while the pixel has few
//! estimates, `ρ = E/(E + E₀)`, and mixed defensively with `b` (Hesterberg 1995):
//!
//! `α = b + (1 − φ) ρ (α* − b)`,  so `α_j ≥ φ b_j`: no component is starved.
//!
//! Weights for an estimate come from *earlier* estimates only, so every estimate stays
//! exactly unbiased for an unbiased estimator (its samples are drawn with fixed weights
//! given the past). With a deterministic mixture the weights become sample counts
//! (largest remainder, one sample at least per active component), so they move in steps of
//! `1/SPE`. The step from `b` (not an iteration to the optimum) is deliberate: the
//! statistics are exact at `b` only, and a single step cannot run away.
//!
//! Compared with the published answers: variance-aware MIS (Grittmann et al. 2019) adapts
//! the *combination weights* to per-technique variance estimates with fixed sample counts;
//! adaptive MIS weights (Sbert & Havran 2017) choose the counts from per-technique moments
//! for the one-sample balance heuristic, which is the same first-order condition as here;
//! efficiency-aware MIS (Grittmann et al. 2022) adds each technique's cost, which this
//! learner leaves out (a shadow ray and a BSDF ray cost about the same in `dms`, where every
//! sample traces one closest-hit ray).
//!
//! The registry's adaptive estimators (`mis-adapt`, `ocv-adapt`) are balance MIS and
//! carried-coefficient OCV with [`EstimatorInfo::adapts`] set: the estimate is theirs, the
//! renderer owns one learner per pixel and re-lays the mixture before each estimate.

use crate::balance::Balance;
use crate::core::{Accumulator, EstimatorInfo, EstimatorKind, Fit};
use crate::pooled::{Carried, Pool};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

/// Default defensive share `φ` of the base weights.
pub const DEFENSIVE: f64 = 0.25;
/// Default damping `E₀`: estimates after which the learned step counts half.
pub const DAMPING: f64 = 4.0;

/// Learns a pixel's mixture weights from its samples (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaLearner {
    base: Vec<f64>,
    sums: Vec<f64>,
    samples: f64,
    estimates: u64,
    defensive: f64,
    damping: f64,
}

impl AlphaLearner {
    /// A learner starting from the (normalised) base weights `base`.
    pub fn new(base: &[f64]) -> Self {
        let total: f64 = base.iter().sum();
        Self {
            base: base
                .iter()
                .map(|b| if total > 0.0 { b / total } else { 0.0 })
                .collect(),
            sums: vec![0.0; base.len()],
            samples: 0.0,
            estimates: 0,
            defensive: DEFENSIVE,
            damping: DAMPING,
        }
    }

    /// The same with defensive share `φ ∈ [0, 1]` and damping `E₀ ≥ 0`.
    pub fn with(mut self, defensive: f64, damping: f64) -> Self {
        self.defensive = defensive.clamp(0.0, 1.0);
        self.damping = damping.max(0.0);
        self
    }

    /// The base weights (normalised).
    pub fn base(&self) -> &[f64] {
        &self.base
    }

    /// Estimates seen.
    pub fn estimates(&self) -> u64 {
        self.estimates
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        self.sums.fill(0.0);
        self.samples = 0.0;
        self.estimates = 0;
    }

    /// Adds one sample: its value `f`, the density of every component at it, and the
    /// weights `drawn` of the mixture it was drawn from. Non-finite input is ignored.
    #[inline]
    pub fn add(&mut self, f: Rgb, pdfs: &[f64], drawn: &[f64]) {
        let (mut pb, mut pq) = (0.0, 0.0);
        for ((p, b), q) in pdfs.iter().zip(&self.base).zip(drawn) {
            pb += b * p;
            pq += q * p;
        }
        self.samples += 1.0;
        let lum = 0.2126 * f[0] + 0.7152 * f[1] + 0.0722 * f[2];
        if !(pb > 0.0 && pq > 0.0 && lum.is_finite()) || lum == 0.0 {
            return;
        }
        let k = lum * lum / (pb * pb * pq);
        if !k.is_finite() {
            return;
        }
        for (s, p) in self.sums.iter_mut().zip(pdfs) {
            *s += k * p;
        }
    }

    /// Marks the end of one estimate (for the damping).
    pub fn end_estimate(&mut self) {
        self.estimates += 1;
    }

    /// The weights for the next estimate, into `out` (`out.len()` = components): the base
    /// weights until a sample with `f ≠ 0` was seen.
    pub fn weights(&self, out: &mut [f64]) {
        let m = self.base.len().min(out.len());
        out[..m].copy_from_slice(&self.base[..m]);
        let second: f64 = self.base.iter().zip(&self.sums).map(|(b, s)| b * s).sum();
        if !(second > 0.0 && second.is_finite()) || self.samples == 0.0 {
            return;
        }
        let e = self.estimates as f64;
        let rho = if e + self.damping > 0.0 {
            e / (e + self.damping)
        } else {
            1.0
        };
        let step = (1.0 - self.defensive) * rho;
        for j in 0..m {
            let target = self.base[j] * self.sums[j] / second;
            out[j] = self.base[j] + step * (target - self.base[j]);
        }
    }
}

/// Balance MIS with adaptive weights.
#[derive(Debug, Clone, Default)]
pub(crate) struct AdaptiveBalance(Balance);

/// Carried-coefficient OCV with adaptive weights.
#[derive(Debug, Clone)]
pub(crate) struct AdaptiveCarried(Carried);

impl Accumulator for AdaptiveBalance {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "mis-adapt",
        summary: "balance MIS with per-pixel adaptive mixture weights learned from the pixel's earlier samples (unbiased)",
        adapts: true,
        random_draws: false,
        kind: |_| EstimatorKind::BalanceAdaptive,
        ..Balance::INFO
    };

    fn build(_kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        Ok(Self(Balance::build(&EstimatorKind::Balance, layout)?))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        self.0.add(s);
    }

    fn finish(&mut self, layout: &MixtureLayout) -> Rgb {
        self.0.finish(layout)
    }
}

impl Accumulator for AdaptiveCarried {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "ocv-adapt",
        summary: "OCV with carried slopes and per-pixel adaptive mixture weights (unbiased)",
        adapts: true,
        random_draws: false,
        kind: |o| EstimatorKind::OcvAdaptive(o.ocv),
        ..Carried::INFO
    };

    fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        let EstimatorKind::OcvAdaptive(o) = kind else {
            return Err(crate::core::wrong_kind());
        };
        Ok(Self(Carried::build(
            &EstimatorKind::OcvCarried(*o),
            layout,
        )?))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        self.0.add(s);
    }

    fn finish(&mut self, layout: &MixtureLayout) -> Rgb {
        self.0.finish(layout)
    }

    fn fit(&self) -> Option<Fit<'_>> {
        self.0.fit()
    }

    fn swap_pool(&mut self, pool: &mut Pool) {
        self.0.swap_pool(pool);
    }

    fn reset_pool(&mut self) {
        self.0.reset_pool();
    }
}
