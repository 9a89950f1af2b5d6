//! Multiple importance sampling with the balance heuristic — the DMS estimator.
//!
//! `Î_MIS = (1/N) Σ_i f(X_i) / p_α(X_i)`, with `p_α = Σ_j α_j p_j` and `α_j = n_j/N`: the
//! paper's eq. 6, and Veach's multi-sample balance heuristic. Unbiased.

use crate::core::{Accumulator, Draws, EstimatorInfo, EstimatorKind};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

#[derive(Debug, Clone, Default)]
pub(crate) struct Balance {
    sum: Rgb,
}

impl Accumulator for Balance {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "mis",
        summary: "balance-heuristic multiple importance sampling (the DMS estimator)",
        unbiased: true,
        min_per_component: 1,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: false,
        random_draws: true,
        deferred: false,
        adapts: false,
        fit: None,
        kind: |_| EstimatorKind::Balance,
    };

    fn build(_kind: &EstimatorKind, _layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        Ok(Self::default())
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        for c in 0..3 {
            self.sum[c] += s.f[c] * s.inv_p_alpha;
        }
    }

    fn finish(&mut self, layout: &MixtureLayout) -> Rgb {
        let n = layout.samples() as f64;
        let v = self.sum.map(|s| s / n);
        self.sum = [0.0; 3];
        v
    }
}
