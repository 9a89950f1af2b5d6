//! Single-technique importance sampling.
//!
//! `Î_IS = (1/n_t) Σ_{i drawn by t} f(X_i) / p_t(X_i)` — the classic estimator, using only
//! the samples of technique `t` (samples of other techniques are ignored; give `t` all the
//! samples in the layout to use it alone). Unbiased wherever `p_t > 0` on the support of `f`.

use crate::core::{check_technique, wrong_kind, Accumulator, Draws, EstimatorInfo, EstimatorKind};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

#[derive(Debug, Clone)]
pub(crate) struct SingleTechnique {
    technique: usize,
    sum: Rgb,
}

impl SingleTechnique {
    pub(crate) fn new(technique: usize) -> Self {
        Self {
            technique,
            sum: [0.0; 3],
        }
    }
}

impl Accumulator for SingleTechnique {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "single",
        summary: "importance sampling with one technique (in dms: the BSDF)",
        unbiased: true,
        min_per_component: 1,
        draws: Draws::One,
        needs_control: false,
        pooled: false,
        random_draws: false,
        deferred: false,
        adapts: false,
        fit: None,
        kind: |o| EstimatorKind::Single {
            technique: o.technique,
        },
    };

    fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        let EstimatorKind::Single { technique } = *kind else {
            return Err(wrong_kind());
        };
        check_technique(technique, layout)?;
        Ok(Self::new(technique))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        if s.technique == self.technique && !s.null {
            let inv = 1.0 / s.pdfs[self.technique];
            for c in 0..3 {
                self.sum[c] += s.f[c] * inv;
            }
        }
    }

    fn finish(&mut self, layout: &MixtureLayout) -> Rgb {
        let n = layout.count(self.technique) as f64;
        let v = self.sum.map(|s| s / n);
        self.sum = [0.0; 3];
        v
    }
}
