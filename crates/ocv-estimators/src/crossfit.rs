//! Unbiased OCV by two-fold cross-fitting.
//!
//! OCV is biased because β is fitted on the samples it corrects. Cross-fitting removes the
//! bias: the samples of every component are dealt alternately into two halves A and B (the
//! k-th sample of technique t goes to half `k mod 2`, so each half is itself a deterministic
//! mixture with counts `⌈n_t/2⌉` or `⌊n_t/2⌋`). β_A is fitted on A exactly as OCV fits it,
//! β_B on B, and each is applied to the *other* half:
//!
//! `Î = ½ [ Î_B(β_A) + Î_A(β_B) ]`,  `Î_H(β) = Σ_j β_j + m_H(y) − Σ_j β_j m_H(w_j)`,
//!
//! where `m_H(z) = Σ_t α_t · mean_{i ∈ H drawn by t}(z_i)` is the stratified mean over the
//! half (α the full mixture's weights, which define `y` and `w`). Each `Î_H(β)` is unbiased
//! because β is independent of the half it is applied to and `E[m_H(w_j)] = 1`, so `Î` is
//! unbiased. Needs at least two samples of every component. The price is a noisier β (each
//! fit sees half the samples).

use crate::core::{
    check_ocv, wrong_kind, Accumulator, Draws, EstimatorInfo, EstimatorKind, Fit, FitNames,
};
use crate::linalg::{Intercept, NormalEquations, Solution};
use crate::ocv::{intercept_mode, ocv_columns};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, OcvOptions, Rgb};

#[derive(Debug, Clone)]
struct Half {
    eq: NormalEquations,
    sol: Solution,
    /// Per technique: number of samples, Σ y, Σ w_k (row-major `m × d`).
    count: Vec<usize>,
    sum_y: Vec<Rgb>,
    sum_w: Vec<f64>,
}

impl Half {
    fn new(m: usize, d: usize) -> Self {
        Self {
            eq: NormalEquations::new(d),
            sol: Solution::new(d),
            count: vec![0; m],
            sum_y: vec![[0.0; 3]; m],
            sum_w: vec![0.0; m * d],
        }
    }

    fn reset(&mut self) {
        self.eq.reset();
        self.count.fill(0);
        self.sum_y.fill([0.0; 3]);
        self.sum_w.fill(0.0);
    }

    /// `Î_H(β)` on this half.
    fn apply(&self, beta: &[Rgb], alphas: &[f64]) -> Rgb {
        let d = beta.len();
        let mut v = [0.0; 3];
        for b in beta {
            for c in 0..3 {
                v[c] += b[c];
            }
        }
        for (t, &n) in self.count.iter().enumerate() {
            if n == 0 {
                continue;
            }
            let scale = alphas[t] / n as f64;
            let sw = &self.sum_w[t * d..t * d + d];
            for c in 0..3 {
                let mut r = self.sum_y[t][c];
                for k in 0..d {
                    r -= beta[k][c] * sw[k];
                }
                v[c] += scale * r;
            }
        }
        v
    }
}

#[derive(Debug, Clone)]
pub(crate) struct CrossFit {
    lambda: f64,
    intercept: Intercept,
    alphas: Vec<f64>,
    columns: Vec<usize>,
    row: Vec<f64>,
    halves: [Half; 2],
    mean_beta: Vec<Rgb>,
    scratch: Vec<f64>,
    rhs: Vec<Rgb>,
}

impl CrossFit {
    pub(crate) fn new(layout: &MixtureLayout, options: &OcvOptions) -> Self {
        let columns = ocv_columns(layout);
        let (m, d) = (layout.components(), columns.len());
        Self {
            lambda: options.lambda,
            intercept: intercept_mode(options),
            alphas: layout.alphas().to_vec(),
            row: vec![0.0; d],
            halves: [Half::new(m, d), Half::new(m, d)],
            mean_beta: vec![[0.0; 3]; d],
            scratch: Vec::with_capacity((d + 1) * (d + 1)),
            rhs: Vec::with_capacity(d + 1),
            columns,
        }
    }
}

impl Accumulator for CrossFit {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "ocv-unbiased",
        summary: "OCV made unbiased by two-fold cross-fitting",
        unbiased: true,
        min_per_component: 2,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: false,
        random_draws: false,
        deferred: false,
        adapts: false,
        fit: Some(FitNames {
            prefix: "ocv",
            intercept: false,
            symbol: "beta",
            last: false,
        }),
        kind: |o| EstimatorKind::OcvCrossFit(o.ocv),
    };

    fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        let EstimatorKind::OcvCrossFit(o) = kind else {
            return Err(wrong_kind());
        };
        check_ocv(o)?;
        if let Some(component) = layout.active().find(|j| layout.count(*j) < 2) {
            return Err(EstimatorError::CrossFitNeedsTwo {
                component,
                count: layout.count(component),
            });
        }
        Ok(Self::new(layout, o))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        let half = &mut self.halves[s.index & 1];
        half.eq
            .add_sample::<true, false>(s, &self.columns, &self.alphas, &mut self.row);
        let y = s.y();
        let t = s.technique;
        half.count[t] += 1;
        for c in 0..3 {
            half.sum_y[t][c] += y[c];
        }
        let d = self.row.len();
        for (acc, w) in half.sum_w[t * d..t * d + d].iter_mut().zip(&self.row) {
            *acc += w;
        }
    }

    fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
        for half in &mut self.halves {
            half.eq.solve(
                self.lambda,
                self.intercept,
                &mut self.scratch,
                &mut self.rhs,
                &mut half.sol,
            );
        }
        let [a, b] = &self.halves;
        let on_b = b.apply(&a.sol.beta, &self.alphas);
        let on_a = a.apply(&b.sol.beta, &self.alphas);
        for (k, mb) in self.mean_beta.iter_mut().enumerate() {
            for c in 0..3 {
                mb[c] = 0.5 * (a.sol.beta[k][c] + b.sol.beta[k][c]);
            }
        }
        for half in &mut self.halves {
            half.reset();
        }
        [0, 1, 2].map(|c| 0.5 * (on_a[c] + on_b[c]))
    }

    fn fit(&self) -> Option<Fit<'_>> {
        Some(Fit {
            intercept: None,
            coefficients: &self.mean_beta,
            components: &self.columns,
            dropped: self.halves[0].sol.dropped.max(self.halves[1].sol.dropped),
        })
    }
}
