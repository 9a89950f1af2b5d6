//! OCV with coefficients pooled over estimates: the answer to OCV's weakness at few
//! samples per estimate.
//!
//! Every control variate `w_j = p_j/p_α` has expectation 1 at *every* shading point, so the
//! control-variate estimate with fixed slopes β,
//!
//! `Î(β) = Σ_k β_k + ȳ − Σ_k β_k x̄_k`   (`x_k = w_j` for every active component but the last),
//!
//! is unbiased for *any* β that does not depend on the estimate's own samples, and the
//! slopes need not be fitted per estimate. These estimators fit them on a [`Pool`]: the
//! within-estimate regressions of earlier estimates (each estimate centred on its own
//! means, so estimates of different integrals share slopes, not levels), with the ridge
//! `λ` of [`OcvOptions`]. A renderer keeps one pool per pixel (the estimates of a pixel see
//! neighbouring shading points with similar integrands) and swaps it in with
//! [`Estimator::swap_pool`](crate::Estimator::swap_pool); used alone, an estimator keeps one
//! pool for all its estimates until [`Estimator::reset_pool`](crate::Estimator::reset_pool).
//!
//! - `ocv-carry` (carried coefficients): β from the pool of the *earlier* estimates only,
//!   then this estimate joins the pool. Exactly unbiased whenever the earlier estimates'
//!   samples are independent of this one's (independent random numbers); the first
//!   estimate of a pool has β = 0, i.e. balance MIS. Any SPE with at least one sample per
//!   component.
//! - `ocv-pool` (pooled coefficients): this estimate joins the pool first, so β also uses
//!   its own samples (like OCV, but diluted by the pool): biased, with a bias that falls
//!   as the pool grows.

use crate::core::{
    check_ocv, wrong_kind, Accumulator, Draws, EstimatorInfo, EstimatorKind, Fit, FitNames,
};
use crate::linalg::{NormalEquations, PooledEquations, Solution};
use crate::ocv::ocv_columns;
use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, OcvOptions, Rgb};

/// The pooled regression of earlier estimates that a pooled estimator fits its slopes on
/// (opaque; one per pixel in a renderer). Starts empty and takes its size from the first
/// estimator it is swapped into.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pool {
    eq: PooledEquations,
}

impl Pool {
    /// Estimates absorbed so far.
    pub fn estimates(&self) -> u64 {
        self.eq.estimates
    }
}

const FIT: Option<FitNames> = Some(FitNames {
    prefix: "ocv",
    intercept: false,
    symbol: "beta",
    last: false,
});

#[derive(Debug, Clone)]
pub(crate) struct Pooled {
    lambda: f64,
    /// β uses this estimate's own samples too (`ocv-pool`).
    own: bool,
    alphas: Vec<f64>,
    columns: Vec<usize>,
    row: Vec<f64>,
    eq: NormalEquations,
    pool: Pool,
    sol: Solution,
    scratch: Vec<f64>,
    rhs: Vec<Rgb>,
}

impl Pooled {
    fn new(layout: &MixtureLayout, options: &OcvOptions, own: bool) -> Self {
        let columns = ocv_columns(layout);
        let d = columns.len();
        Self {
            lambda: options.lambda,
            own,
            alphas: layout.alphas().to_vec(),
            row: vec![0.0; d],
            eq: NormalEquations::new(d),
            pool: Pool {
                eq: PooledEquations::new(d),
            },
            sol: Solution::new(d),
            scratch: Vec::with_capacity(d * d),
            rhs: Vec::with_capacity(d),
            columns,
        }
    }

    fn add_sample(&mut self, s: &Prepared<'_>) {
        self.eq
            .add_sample::<false>(s, &self.columns, &self.alphas, &mut self.row);
    }

    fn estimate(&mut self) -> Rgb {
        if self.own {
            self.pool.eq.absorb(&self.eq);
        }
        self.pool
            .eq
            .solve(self.lambda, &mut self.scratch, &mut self.rhs, &mut self.sol);
        let v = self.eq.cv_estimate(&self.sol.beta);
        if !self.own {
            self.pool.eq.absorb(&self.eq);
        }
        self.eq.reset();
        v
    }

    fn swap(&mut self, pool: &mut Pool) {
        if pool.eq.dim() != self.columns.len() {
            // A pool of another layout (or a fresh one): start it empty at this size.
            pool.eq = PooledEquations::new(self.columns.len());
        }
        std::mem::swap(&mut self.pool, pool);
    }

    /// Empties the pool in place (no allocation: `dms` without per-pixel pools calls this
    /// before every estimate).
    fn reset(&mut self) {
        self.pool.eq.clear();
    }

    fn fitted(&self) -> Option<Fit<'_>> {
        Some(Fit {
            intercept: None,
            coefficients: &self.sol.beta,
            components: &self.columns,
            dropped: self.sol.dropped,
        })
    }
}

/// Carried coefficients: unbiased.
#[derive(Debug, Clone)]
pub(crate) struct Carried(Pooled);

/// Pooled coefficients including the estimate's own samples.
#[derive(Debug, Clone)]
pub(crate) struct PoolWithOwn(Pooled);

macro_rules! pooled_accumulator {
    ($ty:ident, $variant:ident, $own:expr, $info:expr) => {
        impl Accumulator for $ty {
            const INFO: EstimatorInfo = $info;

            fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
                let EstimatorKind::$variant(o) = kind else {
                    return Err(wrong_kind());
                };
                check_ocv(o)?;
                Ok(Self(Pooled::new(layout, o, $own)))
            }

            #[inline]
            fn add(&mut self, s: &Prepared<'_>) {
                self.0.add_sample(s);
            }

            fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
                self.0.estimate()
            }

            fn fit(&self) -> Option<Fit<'_>> {
                self.0.fitted()
            }

            fn swap_pool(&mut self, pool: &mut Pool) {
                self.0.swap(pool);
            }

            fn reset_pool(&mut self) {
                self.0.reset();
            }
        }
    };
}

pooled_accumulator!(
    Carried,
    OcvCarried,
    false,
    EstimatorInfo {
        name: "ocv-carry",
        summary: "OCV with slopes carried from earlier estimates of the pixel (unbiased, any SPE)",
        unbiased: true,
        min_per_component: 1,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: true,
        random_draws: true,
        fit: FIT,
        kind: |o| EstimatorKind::OcvCarried(o.ocv),
    }
);

pooled_accumulator!(
    PoolWithOwn,
    OcvPooled,
    true,
    EstimatorInfo {
        name: "ocv-pool",
        summary: "OCV with slopes pooled over the pixel's estimates, its own included (biased, falling with the pool)",
        unbiased: false,
        min_per_component: 1,
        draws: Draws::Mixture,
        needs_control: false,
        pooled: true,
        random_draws: true,
        fit: FIT,
        kind: |o| EstimatorKind::OcvPooled(o.ocv),
    }
);
