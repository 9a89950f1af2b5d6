//! Optimal multiple importance sampling (Kondapaneni et al. 2019).
//!
//! The variance-optimal MIS weights follow from a per-estimate linear system in the
//! "α" of the paper: `A a = b` with `A_jk = Σ_i p_j p_k / q²`, `b_j = Σ_i f p_j / q²` and
//! `q = Σ_j n_j p_j = N p_α`, and the estimate
//!
//! `Î_OMIS = Σ_j a_j + (1/N) Σ_i (f(X_i) − Σ_j a_j p_j(X_i)) / p_α(X_i)`.
//!
//! In the notation of [`ocv`](crate::ocv) (`y = f/p_α`, `w_j = p_j/p_α`) this is the least-
//! squares fit of `y` on all `m` controls with no intercept and no ridge — the normal
//! equations of the same regression as OCV with λ = 0, in another parametrisation. It is
//! solved from its own system here, so the two implementations check each other. Dependent
//! columns are left out (coefficient 0). Consistent, bias O(1/N).

use crate::core::{Accumulator, Draws, EstimatorInfo, EstimatorKind, Fit, FitNames};
use crate::linalg::{Intercept, NormalEquations, Solution};
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

#[derive(Debug, Clone)]
pub(crate) struct OptimalMis {
    alphas: Vec<f64>,
    columns: Vec<usize>,
    row: Vec<f64>,
    eq: NormalEquations,
    sol: Solution,
    scratch: Vec<f64>,
    rhs: Vec<Rgb>,
}

impl OptimalMis {
    pub(crate) fn new(layout: &MixtureLayout) -> Self {
        let columns: Vec<usize> = layout.active().collect();
        let d = columns.len();
        Self {
            alphas: layout.alphas().to_vec(),
            row: vec![0.0; d],
            eq: NormalEquations::new(d),
            sol: Solution::new(d),
            scratch: Vec::with_capacity(d * d),
            rhs: Vec::with_capacity(d),
            columns,
        }
    }
}

impl Accumulator for OptimalMis {
    const INFO: EstimatorInfo = EstimatorInfo {
        name: "omis",
        summary: "optimal MIS weights, fitted per estimate (Kondapaneni et al. 2019)",
        unbiased: false,
        min_per_component: 1,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: false,
        random_draws: false,
        deferred: false,
        adapts: false,
        fit: Some(FitNames {
            prefix: "omis",
            intercept: false,
            symbol: "alpha",
            last: true,
        }),
        kind: |_| EstimatorKind::OptimalMis,
    };

    fn build(_kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        Ok(Self::new(layout))
    }

    #[inline]
    fn add(&mut self, s: &Prepared<'_>) {
        self.eq
            .add_sample::<false, false>(s, &self.columns, &self.alphas, &mut self.row);
    }

    fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
        self.eq.solve(
            0.0,
            Intercept::None,
            &mut self.scratch,
            &mut self.rhs,
            &mut self.sol,
        );
        let mut v = self.eq.residual_mean(&self.sol.beta);
        for a in &self.sol.beta {
            for c in 0..3 {
                v[c] += a[c];
            }
        }
        self.eq.reset();
        v
    }

    fn fit(&self) -> Option<Fit<'_>> {
        Some(Fit {
            intercept: None,
            coefficients: &self.sol.beta,
            components: &self.columns,
            dropped: self.sol.dropped,
        })
    }
}
