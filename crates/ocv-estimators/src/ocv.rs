//! The optimizing control variate (OCV) estimator of Fan et al. 2006 (paper eqs. 7–11).
//!
//! The control variate is built from the mixture's own components, `g = Σ_j β_j p_j`, whose
//! integral is `Σ_j β_j`. With `y_i = f(X_i)/p_α(X_i)` and `w_ij = p_j(X_i)/p_α(X_i)`:
//!
//! `Î_CV(β) = Σ_j β_j + (1/N) Σ_i (y_i − Σ_j β_j w_ij)`
//!
//! is unbiased for any fixed β (β = α gives back balance MIS). OCV picks β by least squares
//! on the same samples. Because `Σ_j α_j w_ij = 1`, the columns `w_j` are collinear with a
//! constant, so the last component is dropped (`β_m = 0`) and an intercept `b_0` added:
//! rows `[1, w_i1, …, w_i(m−1)]`, target `y_i` per channel, ridge
//! `min ‖y − A b‖² + λ‖b‖²` with λ = 1 by default, and `Î_OCV = b_0 + Σ_{j<m} b_j`.
//!
//! By default the intercept is *not* penalised: then `b_0 = ȳ − Σ_j b_j w̄_j` and the
//! estimate is exactly `Î_CV(b)`. The paper's literal form (λI over all of b, eq. 11) has
//! two readings, both available for ablation with
//! [`OcvOptions::penalise_intercept`](crate::OcvOptions): (i) the penalised `b_0` summed
//! with the β's (eq. 10; shrinks the estimate towards zero: about −10% at N = 8), and,
//! with [`OcvOptions::penalised_cv`](crate::OcvOptions), (ii) the penalised β put into
//! `Î_CV` (eq. 7; biased only as the free form is, by fitting on its own samples).
//!
//! The normal equations are accumulated in `f64` as samples arrive; one Cholesky factor is
//! shared by the three colour channels. Components whose columns are dependent (e.g. all
//! samples identical) are left out of the fit (coefficient 0). The estimate is consistent,
//! not unbiased: β depends on the samples it is applied to (bias O(1/N)); see
//! [`crossfit`](crate::crossfit) for the unbiased variant. The ridge λ is in the units of
//! the sums (as in the paper): it matters relative to `Σ w²` ≈ N (the controls `w` are
//! dimensionless), so its pull on β weakens as N grows. It does not depend on the scale of
//! `y`: the ridge solution is linear in `y`, so scaling `f` by any constant scales the
//! estimate by the same constant (tested to 1e-12 relative over 24 decades).

use crate::core::{
    check_ocv, wrong_kind, Accumulator, Draws, EstimatorInfo, EstimatorKind, Fit, FitNames,
};
use crate::linalg::{Intercept, NormalEquations, Solution};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, OcvOptions, Rgb};

#[derive(Debug, Clone)]
pub(crate) struct Ocv {
    lambda: f64,
    intercept: Intercept,
    penalised_cv: bool,
    alphas: Vec<f64>,
    /// Components used as regressors: the active ones but the last.
    columns: Vec<usize>,
    row: Vec<f64>,
    eq: NormalEquations,
    sol: Solution,
    scratch: Vec<f64>,
    rhs: Vec<Rgb>,
}

/// The active components of `layout` but the last: the regressors of an OCV fit.
pub(crate) fn ocv_columns(layout: &MixtureLayout) -> Vec<usize> {
    let mut columns: Vec<usize> = layout.active().collect();
    columns.pop();
    columns
}

/// Ridge options as the linear solver sees them.
pub(crate) fn intercept_mode(options: &OcvOptions) -> Intercept {
    if options.penalise_intercept {
        Intercept::Penalised
    } else {
        Intercept::Free
    }
}

impl Ocv {
    pub(crate) fn new(layout: &MixtureLayout, options: &OcvOptions) -> Self {
        let columns = ocv_columns(layout);
        let d = columns.len();
        Self {
            lambda: options.lambda,
            intercept: intercept_mode(options),
            penalised_cv: options.penalised_cv,
            alphas: layout.alphas().to_vec(),
            row: vec![0.0; d],
            eq: NormalEquations::new(d),
            sol: Solution::new(d),
            scratch: Vec::with_capacity((d + 1) * (d + 1)),
            rhs: Vec::with_capacity(d + 1),
            columns,
        }
    }
}

impl Accumulator for Ocv {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "ocv",
        summary:
            "optimizing control variates, fitted per estimate (Fan et al. 2006; biased, O(1/N))",
        unbiased: false,
        min_per_component: 1,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: false,
        random_draws: true,
        deferred: false,
        adapts: false,
        fit: Some(FitNames {
            prefix: "ocv",
            intercept: true,
            symbol: "beta",
            last: false,
        }),
        kind: |o| EstimatorKind::Ocv(o.ocv),
    };

    fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        let EstimatorKind::Ocv(o) = kind else {
            return Err(wrong_kind());
        };
        check_ocv(o)?;
        Ok(Self::new(layout, o))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        self.eq
            .add_sample::<false>(s, &self.columns, &self.alphas, &mut self.row);
    }

    fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
        self.eq.solve(
            self.lambda,
            self.intercept,
            &mut self.scratch,
            &mut self.rhs,
            &mut self.sol,
        );
        // Free intercept: b_0 = ȳ − Σ b_j w̄_j, so this is Î_CV(b). Penalised: the paper's
        // literal b_0 + Σ b_j (eq. 10), or its β in the control-variate form (eq. 7).
        if self.penalised_cv && self.intercept == Intercept::Penalised {
            let v = self.eq.cv_estimate(&self.sol.beta);
            self.eq.reset();
            return v;
        }
        let mut v = self.sol.intercept;
        for b in &self.sol.beta {
            for c in 0..3 {
                v[c] += b[c];
            }
        }
        self.eq.reset();
        v
    }

    fn fit(&self) -> Option<Fit<'_>> {
        Some(Fit {
            intercept: Some(self.sol.intercept),
            coefficients: &self.sol.beta,
            components: &self.columns,
            dropped: self.sol.dropped,
        })
    }
}
