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
use crate::linalg::{pivot_kept, Intercept, NormalEquations, Solution};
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
    /// One sample per estimate (a random layout of one sample) with a free intercept: the
    /// estimate's one sample is held here (its controls in `row`) instead of summed.
    one_sample: bool,
    /// The held sample's `y`.
    pending: Option<Rgb>,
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
            one_sample: layout.samples() == 1 && intercept_mode(options) == Intercept::Free,
            pending: None,
        }
    }

    /// The fit of the one held sample (`y`, controls in `row`) without sums or a solve:
    /// its centred sums are exactly zero (`x x − x x · 1`), so the solver's slopes are
    /// exactly `+0`, its pivots exactly `λ`, its intercept `y`. Writes the solution the
    /// solver would, bit for bit (the same operations on the same values), and returns the
    /// estimate; `None` (nothing written) where some `x y` is not finite (NaN slopes).
    fn one_sample_fit(&mut self, y: Rgb) -> Option<Rgb> {
        let (lambda, sol) = (self.lambda, &mut self.sol);
        // One regressor (the usual two-technique mixture): slices the compiler knows to be
        // of length one, so that the loops below unroll; the same operations.
        let fit = match (self.row.as_slice(), sol.beta.as_mut_slice()) {
            ([x], [b]) => held_fit(lambda, std::slice::from_ref(x), std::slice::from_mut(b), y),
            (row, beta) => held_fit(lambda, row, beta, y),
        };
        let (intercept, dropped, v) = fit?;
        sol.intercept = intercept;
        sol.dropped = dropped;
        Some(v)
    }
}

/// [`Ocv::one_sample_fit`] on the held controls `row` into the coefficients `beta`:
/// `(intercept, dropped, estimate)`, or `None` (nothing written) where some `x y` is not
/// finite.
#[inline(always)]
fn held_fit(lambda: f64, row: &[f64], beta: &mut [Rgb], y: Rgb) -> Option<(Rgb, usize, Rgb)> {
    // The sums of one row, as `NormalEquations` would hold them.
    let sy = y.map(|v| 0.0 + v);
    if !row
        .iter()
        .all(|x| sy.iter().all(|v| (0.0 + x * v).is_finite()))
    {
        return None;
    }
    let mut dropped = 0;
    let mut intercept = sy;
    for (x, b) in row.iter().zip(beta.iter_mut()) {
        // The solver's pivot is `λ`, its reference `x² + λ`, its diagonal `λ`.
        if !pivot_kept(lambda, (0.0 + x * x) + lambda, lambda) {
            dropped += 1;
        }
        *b = [0.0; 3];
        for c in 0..3 {
            intercept[c] -= 0.0 * (0.0 + x);
        }
    }
    let intercept = intercept.map(|v| v / 1.0);
    let mut v = intercept;
    for b in beta.iter() {
        for c in 0..3 {
            v[c] += b[c];
        }
    }
    Some((intercept, dropped, v))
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
        if self.one_sample && self.pending.is_none() && self.eq.count() == 0.0 {
            if let ([x], [j]) = (self.row.as_mut_slice(), self.columns.as_slice()) {
                *x = s.control(*j, &self.alphas);
            } else {
                s.controls(&self.columns, &self.alphas, &mut self.row);
            }
            self.pending = Some(s.y());
            return;
        }
        // A second sample after all: the held one is summed first.
        if let Some(y) = self.pending.take() {
            self.eq.add_any(&self.row, y);
        }
        self.eq
            .add_sample::<false, false>(s, &self.columns, &self.alphas, &mut self.row);
    }

    fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
        if let Some(y) = self.pending.take() {
            if let Some(v) = self.one_sample_fit(y) {
                return v;
            }
            self.eq.add_any(&self.row, y);
        }
        // One regressor with a free intercept (the usual two-technique mixture): the
        // calls below in one pass, the same estimate to the bit.
        if self.intercept == Intercept::Free {
            if let Some(v) = self.eq.free_estimate_one(self.lambda, &mut self.sol) {
                return v;
            }
        }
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code: a failure is a test failure")]

    use super::*;

    /// One sample per estimate, held instead of summed, gives the summed fit's estimate
    /// and solution bit for bit: awkward values (huge, tiny, zero, non-finite products),
    /// λ of 0, 1 and near the smallest float, one and two regressors, null samples; and a
    /// second sample after all falls back to the sums.
    #[test]
    fn one_sample_estimates_equal_the_summed_fit() {
        let values: [f64; 7] = [0.7, 0.0, 1e160, 1e-170, 3.5e200, -0.0, 2.0];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        let mut held = 0;
        for weights in [vec![0.5, 0.5], vec![0.2, 0.3, 0.5]] {
            let layout = MixtureLayout::random(&weights, 1).unwrap();
            for lambda in [0.0, 1.0, 1e-300, 5e-324] {
                let options = OcvOptions {
                    lambda,
                    ..OcvOptions::default()
                };
                for (i, &f) in values
                    .iter()
                    .enumerate()
                    .flat_map(|(i, _)| values.iter().map(move |f| (i, f)))
                {
                    for samples in [1, 2] {
                        let (mut fast, mut summed) =
                            (Ocv::new(&layout, &options), Ocv::new(&layout, &options));
                        assert!(fast.one_sample);
                        summed.one_sample = false;
                        for k in 0..samples {
                            let pdfs: Vec<f64> = (0..weights.len())
                                .map(|j| values[(i + 2 * j + k) % values.len()].abs())
                                .collect();
                            let p_alpha: f64 = pdfs.iter().zip(&weights).map(|(p, a)| p * a).sum();
                            let null = !(1.0f64 / p_alpha).is_finite();
                            let s = Prepared {
                                f: [f, 1.0, -2.5],
                                g: [0.0; 3],
                                technique: k % weights.len(),
                                index: 0,
                                pdfs: &pdfs,
                                null,
                                inv_p_alpha: if null { 0.0 } else { 1.0 / p_alpha },
                            };
                            fast.add(&s);
                            summed.add(&s);
                        }
                        held += usize::from(samples == 1 && fast.pending.is_some());
                        let (a, b) = (fast.finish(&layout), summed.finish(&layout));
                        let case = format!("w {weights:?} λ {lambda} f {f} samples {samples}");
                        assert!((0..3).all(|c| same(a[c], b[c])), "{case}: {a:?} {b:?}");
                        assert_eq!(fast.sol.dropped, summed.sol.dropped, "{case}");
                        for c in 0..3 {
                            assert!(
                                same(fast.sol.intercept[c], summed.sol.intercept[c]),
                                "{case}"
                            );
                            for (x, y) in fast.sol.beta.iter().zip(&summed.sol.beta) {
                                assert!(same(x[c], y[c]), "{case}");
                            }
                        }
                        assert!(fast.pending.is_none() && fast.eq.count() == 0.0);
                    }
                }
            }
        }
        assert_eq!(held, 2 * 4 * values.len() * values.len());
    }
}
