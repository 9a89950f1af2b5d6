//! Correlated sampling (Szécsi, Sbert, Szirmay-Kalos 2004).
//!
//! One importance function `p_t` (chosen before rendering, typically BSDF sampling) and a
//! correlated function `g ≈ f` whose integral `G` is known in closed form. Two estimates
//! from the same samples, `Î_IS = mean(f/p_t)` and `Î_corr = G + mean((f − g)/p_t)`, are
//! combined as `(1 − c) Î_IS + c Î_corr = mean(y) + c (G − mean(h))` with `y = f/p_t`,
//! `h = g/p_t`, and the variance-minimising weight `c = Cov(y, h) / Var(h)`, estimated per
//! colour channel from the same samples. When `h` does not vary over the samples (e.g. no
//! sample reached the support of `g`) the data cannot estimate `c`, and the pure correlated
//! estimate `c = 1` is used — it trusts `g ≈ f`, the premise of the method. Only the samples
//! of technique `t` are used. Consistent (c is fitted on the samples, bias O(1/N)); with a
//! fixed c it would be unbiased. Each sample must carry `g(x)` (see
//! [`Sample::with_control`](crate::Sample::with_control)).

use crate::core::{
    check_technique, wrong_kind, Accumulator, Draws, EstimatorInfo, EstimatorKind, Fit,
};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

#[derive(Debug, Clone)]
pub(crate) struct Correlated {
    technique: usize,
    integral: Rgb,
    n: f64,
    sy: Rgb,
    sh: Rgb,
    syh: Rgb,
    shh: Rgb,
    weight: [Rgb; 1],
}

impl Correlated {
    pub(crate) fn set_integral(&mut self, integral: Rgb) {
        self.integral = integral;
    }

    pub(crate) fn new(technique: usize, integral: Rgb) -> Self {
        Self {
            technique,
            integral,
            n: 0.0,
            sy: [0.0; 3],
            sh: [0.0; 3],
            syh: [0.0; 3],
            shh: [0.0; 3],
            weight: [[0.0; 3]],
        }
    }
}

/// Relative variance below which `h` counts as constant.
const CONSTANT_TOLERANCE: f64 = 1e-12;

impl Accumulator for Correlated {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "cs",
        summary: "correlated sampling with one technique and a correlated function of known integral (Szecsi et al. 2004)",
        unbiased: false,
        min_per_component: 1,
        draws: Draws::One,
        needs_control: true,
        pooled: false,
        random_draws: false,
        deferred: false,
        adapts: false,
        fit: None,
        kind: |o| EstimatorKind::Correlated {
            technique: o.technique,
            integral: [0.0; 3],
        },
    };

    fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        let EstimatorKind::Correlated {
            technique,
            integral,
        } = *kind
        else {
            return Err(wrong_kind());
        };
        check_technique(technique, layout)?;
        if let Some(&value) = integral.iter().find(|v| !v.is_finite()) {
            return Err(EstimatorError::InvalidParameter {
                name: "integral",
                value,
                hint: "the correlated function's integral must be finite",
            });
        }
        Ok(Self::new(technique, integral))
    }

    fn set_control_integral(&mut self, integral: Rgb) {
        self.set_integral(integral);
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        if s.technique != self.technique {
            return;
        }
        self.n += 1.0;
        if s.null {
            return;
        }
        let inv = 1.0 / s.pdfs[self.technique];
        for c in 0..3 {
            let y = s.f[c] * inv;
            let h = s.g[c] * inv;
            self.sy[c] += y;
            self.sh[c] += h;
            self.syh[c] += y * h;
            self.shh[c] += h * h;
        }
    }

    fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
        let n = self.n;
        let mut v = [0.0; 3];
        for c in 0..3 {
            let (my, mh) = (self.sy[c] / n, self.sh[c] / n);
            let var = self.shh[c] / n - mh * mh;
            let cov = self.syh[c] / n - my * mh;
            let w = if var > CONSTANT_TOLERANCE * (self.shh[c] / n) && var.is_finite() {
                cov / var
            } else {
                1.0
            };
            let w = if w.is_finite() { w } else { 1.0 };
            self.weight[0][c] = w;
            v[c] = my + w * (self.integral[c] - mh);
        }
        *self = Self {
            weight: self.weight,
            ..Self::new(self.technique, self.integral)
        };
        v
    }

    fn fit(&self) -> Option<Fit<'_>> {
        Some(Fit {
            intercept: None,
            coefficients: &self.weight,
            components: std::slice::from_ref(&self.technique),
            dropped: 0,
        })
    }
}
