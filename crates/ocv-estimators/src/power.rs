//! Multiple importance sampling with the power heuristic (β = 2), multi-sample form.
//!
//! Veach's estimator `Î = Σ_j (1/n_j) Σ_{i drawn by j} w_j(X_i) f(X_i)/p_j(X_i)` with
//! `w_j = (n_j p_j)² / Σ_k (n_k p_k)²`, i.e. each sample adds
//! `n_t p_t(X_i) f(X_i) / Σ_k (n_k p_k(X_i))²`. This is the weighting of pbrt-v4 and of
//! Mitsuba 3's `direct` integrator (there with one sample per technique and pdfs scaled by
//! the sample fractions). Unbiased.

use crate::core::{Accumulator, Draws, EstimatorInfo, EstimatorKind};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

#[derive(Debug, Clone)]
pub(crate) struct Power {
    counts: Vec<f64>,
    sum: Rgb,
}

impl Power {
    pub(crate) fn new(layout: &MixtureLayout) -> Self {
        Self {
            counts: layout.counts().iter().map(|c| *c as f64).collect(),
            sum: [0.0; 3],
        }
    }
}

impl Accumulator for Power {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "power",
        summary: "power-heuristic (beta = 2) multi-sample MIS",
        unbiased: true,
        min_per_component: 1,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: false,
        random_draws: false,
        deferred: false,
        adapts: false,
        fit: None,
        kind: |_| EstimatorKind::Power,
    };

    fn build(_kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        Ok(Self::new(layout))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        if s.null {
            return;
        }
        // w = n_t p_t / Σ_k (n_k p_k)², computed through ratios to n_t p_t so that densities
        // spanning many decades neither overflow nor underflow.
        let q_t = self.counts[s.technique] * s.pdfs[s.technique];
        let inv_q_t = 1.0 / q_t;
        let mut sum_r2 = 0.0;
        for (n, p) in self.counts.iter().zip(s.pdfs) {
            let r = n * p * inv_q_t;
            sum_r2 += r * r;
        }
        let w = inv_q_t / sum_r2;
        if w.is_finite() {
            for c in 0..3 {
                self.sum[c] += s.f[c] * w;
            }
        }
    }

    fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
        std::mem::replace(&mut self.sum, [0.0; 3])
    }
}
