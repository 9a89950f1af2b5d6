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
//! neighbouring shading points with similar integrands) and hands it in at each estimate
//! with [`Estimator::finish_with_pool`](crate::Estimator::finish_with_pool) (or swaps it
//! in and out with [`Estimator::swap_pool`](crate::Estimator::swap_pool)); used alone, an
//! estimator keeps one pool for all its estimates until
//! [`Estimator::reset_pool`](crate::Estimator::reset_pool).
//!
//! - `ocv-carry` (carried coefficients): β from the pool of the *earlier* estimates only,
//!   then this estimate joins the pool. Exactly unbiased whenever the earlier estimates'
//!   samples are independent of this one's (independent random numbers); the first
//!   estimate of a pool has β = 0, i.e. balance MIS. Any SPE with at least one sample per
//!   component.
//! - `ocv-pool` (pooled coefficients): this estimate joins the pool first, so β also uses
//!   its own samples (like OCV, but diluted by the pool): biased, with a bias that falls
//!   as the pool grows.
//! - `ocv-shrink` (shrinkage): the estimate's own OCV slopes shrunk towards the carried
//!   ones with a data-chosen weight, the posterior mean of a normal model (empirical
//!   Bayes): the estimate's slopes scatter about the pool's with variance `τ²` per
//!   coefficient, its least-squares slopes about its own with `σ² (G + λI)⁻¹`, so
//!   `β = (G + (λ + q) I)⁻¹ (g + q β_pool)` with `q = σ²/τ²`. `σ²` is the pool's residual
//!   variance per sample about `β_pool`; `τ²` the pool's method-of-moments estimate over its
//!   earlier estimates: with `A = (G_e + λI)⁻¹`, the deviation `A (g_e − G_e β_pool)` of
//!   an estimate's ridge slopes from where they would be if its true slopes were the
//!   pool's has expectation `σ² tr(A G A) + τ² tr((AG)ᵀ AG)` (channels summed; the pool
//!   slopes' own noise is neglected, which overstates `τ²` for young pools). `q` comes from earlier estimates only, so β
//!   depends on the estimate's samples only through the shrunk fit: biased like OCV, less.
//!   `τ² ≤ 0` (the pixel's estimates agree with their pool) gives `ocv-carry`'s slopes;
//!   until the pool can tell (fewer than [`SHRINK_MIN_ESTIMATES`] estimates with enough
//!   samples) the estimate uses its own slopes, as `ocv` does; estimates of one sample use
//!   the pool's.
//! - `ocv-pixel` (pixel-pooled, two-pass): one slope vector per pool, fitted on *all* its
//!   estimates and applied to every one of them afterwards. It is
//!   [deferred](crate::EstimatorInfo::deferred): `finish` returns the estimate with slopes
//!   0 (balance MIS) and keeps its control deviations `δ_k = 1 − x̄_k`
//!   ([`Estimator::controls`](crate::Estimator::controls)); once the pool is complete the
//!   caller takes [`Estimator::pool_slopes`](crate::Estimator::pool_slopes) and completes
//!   each estimate with [`apply_slopes`] (`Î_CV(β) = ȳ + Σ β_k δ_k`, exact, nothing
//!   re-sampled). Biased (every estimate's own samples are in β), by O(1/samples of the
//!   pool) rather than OCV's O(1/SPE). `dms` completes a pixel's samples after each pass
//!   with the slopes of everything the pixel has seen so far.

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
///
/// Boxed, so that swapping a pixel's pool in and out of an estimator moves a pointer, and
/// an unused pool (`Pool::default()`, one per pixel before its first estimate) holds no
/// storage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pool(Option<Box<PoolData>>);

/// A sized pool's sums.
#[derive(Debug, Clone, PartialEq)]
struct PoolData {
    eq: PooledEquations,
    /// `ocv-shrink`'s moments of the scatter of estimates' own slopes about the pool's.
    scatter: Scatter,
}

impl PoolData {
    fn new(d: usize) -> Box<Self> {
        Box::new(Self {
            eq: PooledEquations::new(d),
            scatter: Scatter::default(),
        })
    }
}

/// Method-of-moments sums for the between-estimate variance `τ²` of the slopes (see
/// `NormalEquations::ridge_scatter`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Scatter {
    /// `Σ_e ‖A_e (g_e − G_e β_pool,e)‖²`: how far each estimate's ridge slopes fell from
    /// where they would be if its true slopes were the pool's (channels summed).
    deviations: f64,
    /// `Σ_e σ² tr(A_e G_e A_e)`: the part of the deviations sampling noise explains.
    noise: f64,
    /// `Σ_e tr((A_e G_e)ᵀ A_e G_e)`: the deviations per unit `τ²`.
    signal: f64,
    /// Estimates counted.
    estimates: u64,
}

impl Scatter {
    /// `τ²` per coefficient (channels summed), once enough estimates were counted.
    fn tau2(&self) -> Option<f64> {
        (self.estimates >= SHRINK_MIN_ESTIMATES && self.signal > 0.0)
            .then(|| (self.deviations - self.noise) / self.signal)
    }
}

/// Estimates (with at least two samples each) an `ocv-shrink` pool needs before it
/// chooses a shrinkage weight; before that an estimate uses its own slopes.
pub const SHRINK_MIN_ESTIMATES: u64 = 2;

impl Pool {
    /// Estimates absorbed so far.
    pub fn estimates(&self) -> u64 {
        self.0.as_ref().map_or(0, |d| d.eq.estimates)
    }

    /// Empties the pool and keeps its storage: to every estimator the same as a fresh
    /// pool (a renderer hands one pixel's pool on to the next instead of allocating).
    pub fn clear(&mut self) {
        if let Some(d) = &mut self.0 {
            d.eq.clear();
            d.scatter = Scatter::default();
        }
    }
}

const FIT: Option<FitNames> = Some(FitNames {
    prefix: "ocv",
    intercept: false,
    symbol: "beta",
    last: false,
});

/// A deferred estimate completed with the pool's final slopes: `value + Σ_k β_k δ_k`
/// (`value` with slopes 0 and the control deviations `δ_k = 1 − x̄_k` of the estimate,
/// [`Estimator::controls`](crate::Estimator::controls)), i.e. `Î_CV(β)`.
pub fn apply_slopes(value: Rgb, controls: &[f64], slopes: &[Rgb]) -> Rgb {
    let mut v = value;
    for (d, b) in controls.iter().zip(slopes) {
        for c in 0..3 {
            v[c] += b[c] * d;
        }
    }
    v
}

/// How a pooled estimator uses the pool.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Slopes of the earlier estimates only (`ocv-carry`).
    Carry,
    /// Slopes of the pool with this estimate in it (`ocv-pool`).
    Own,
    /// This estimate's own slopes shrunk towards the earlier estimates' (`ocv-shrink`).
    Shrink,
    /// Slopes of the complete pool, applied by the caller afterwards (`ocv-pixel`).
    Pixel,
}

#[derive(Debug, Clone)]
pub(crate) struct Pooled {
    lambda: f64,
    mode: Mode,
    /// The pool's slopes (`ocv-shrink`'s prior).
    prior: Vec<Rgb>,
    /// The last estimate's control deviations (`ocv-pixel`).
    controls: Vec<f64>,
    alphas: Vec<f64>,
    columns: Vec<usize>,
    row: Vec<f64>,
    eq: NormalEquations,
    pool: Box<PoolData>,
    sol: Solution,
    scratch: Vec<f64>,
    rhs: Vec<Rgb>,
}

impl Pooled {
    fn new(layout: &MixtureLayout, options: &OcvOptions, mode: Mode) -> Self {
        let columns = ocv_columns(layout);
        let d = columns.len();
        Self {
            lambda: options.lambda,
            mode,
            prior: vec![[0.0; 3]; d],
            controls: vec![0.0; d],
            alphas: layout.alphas().to_vec(),
            row: vec![0.0; d],
            eq: NormalEquations::new(d),
            pool: PoolData::new(d),
            sol: Solution::new(d),
            scratch: Vec::with_capacity(d * d),
            rhs: Vec::with_capacity(d),
            columns,
        }
    }

    /// Sums a sample's row; `Σy²` only for `ocv-shrink`, the one mode whose pool's
    /// residual variance is read (`PooledEquations::residual_variance`, which alone reads
    /// the pooled `Σy²`; in the other modes' pools it is then meaningless, and unread).
    /// `mode` is `self.mode`, passed by the accumulator of each mode as a constant, so
    /// that the test folds away on the per-sample path.
    #[inline(always)]
    fn add_sample(&mut self, mode: Mode, s: &Prepared<'_>) {
        debug_assert_eq!(mode, self.mode);
        if mode == Mode::Shrink {
            self.eq
                .add_sample::<false, true>(s, &self.columns, &self.alphas, &mut self.row);
        } else {
            self.eq
                .add_sample::<false, false>(s, &self.columns, &self.alphas, &mut self.row);
        }
    }

    /// `ocv-carry`'s one-regressor estimate in a small frame of its own; every other case
    /// in [`Self::estimate_any`] (whose stack frame, sized for the general fits, is
    /// several kilobytes).
    /// `mode` is `self.mode`, a constant as in [`Self::add_sample`].
    #[inline]
    fn estimate(&mut self, mode: Mode) -> Rgb {
        debug_assert_eq!(mode, self.mode);
        if mode == Mode::Carry {
            if let Some(v) = self
                .pool
                .eq
                .carry_one(&mut self.eq, self.lambda, &mut self.sol)
            {
                return v;
            }
        }
        self.estimate_any()
    }

    /// [`Self::estimate`] of any pooled estimator and problem size (`ocv-carry`'s through
    /// the general calls that `carry_one` fuses).
    #[inline(never)]
    fn estimate_any(&mut self) -> Rgb {
        if self.mode == Mode::Pixel {
            // Slopes 0 now; the caller applies the complete pool's.
            self.eq.control_deviations(&mut self.controls);
            self.pool.eq.absorb(&self.eq);
            self.sol.beta.fill([0.0; 3]);
            let v = self.eq.cv_estimate(&self.sol.beta);
            self.eq.reset();
            return v;
        }
        if self.mode == Mode::Own {
            self.pool.eq.absorb(&self.eq);
        }
        self.pool
            .eq
            .solve(self.lambda, &mut self.scratch, &mut self.rhs, &mut self.sol);
        if self.mode == Mode::Shrink {
            self.shrink();
        }
        let v = self.eq.cv_estimate(&self.sol.beta);
        if self.mode != Mode::Own {
            self.pool.eq.absorb(&self.eq);
        }
        self.eq.reset();
        v
    }

    /// `ocv-shrink`: replaces the pool's slopes in `self.sol` by this estimate's own
    /// shrunk towards them, and counts this estimate's scatter into the pool.
    fn shrink(&mut self) {
        if self.eq.count() < 2.0 {
            return; // no slopes of its own: the pool's
        }
        self.prior.copy_from_slice(&self.sol.beta);
        let sigma2 = (self.pool.eq.estimates > 0)
            .then(|| self.pool.eq.residual_variance(&self.prior))
            .flatten();
        let tau2 = self.pool.scatter.tau2();
        if let Some(s2) = sigma2 {
            if let Some((dev2, noise, signal)) = self.eq.ridge_scatter(self.lambda, &self.prior) {
                let s = &mut self.pool.scatter;
                s.deviations += dev2;
                s.noise += s2 * noise;
                s.signal += signal;
                s.estimates += 1;
            }
        }
        let q = match (sigma2, tau2) {
            // The estimates agree with their pool beyond what noise explains: the pool's.
            (Some(_), Some(t2)) if !(t2 > 0.0) => return,
            (Some(s2), Some(t2)) => s2 / t2,
            // The pool cannot tell yet: the estimate's own slopes, as `ocv`'s.
            _ => 0.0,
        };
        if !q.is_finite() {
            return;
        }
        self.eq.solve_toward(
            self.lambda,
            q,
            &self.prior,
            &mut self.scratch,
            &mut self.rhs,
            &mut self.sol,
        );
    }

    /// Called twice per estimate by a renderer's pixels (in and out, in
    /// `Estimator::finish_with_pool`): inlined, so a swap is a check and two pointer moves.
    #[inline]
    fn swap(&mut self, pool: &mut Pool) {
        match &mut pool.0 {
            Some(data) if data.eq.dim() == self.columns.len() => {
                std::mem::swap(&mut self.pool, data);
            }
            _ => self.swap_fresh(pool),
        }
    }

    /// [`Self::swap`] with a pool of another layout (or a fresh one): it starts empty at
    /// this size.
    #[cold]
    #[inline(never)]
    fn swap_fresh(&mut self, pool: &mut Pool) {
        let mut fresh = PoolData::new(self.columns.len());
        std::mem::swap(&mut self.pool, &mut fresh);
        pool.0 = Some(fresh);
    }

    /// Empties the pool in place (no allocation: `dms` without per-pixel pools calls this
    /// before every estimate).
    fn reset(&mut self) {
        self.pool.eq.clear();
        self.pool.scatter = Scatter::default();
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

/// Own coefficients shrunk towards the carried ones.
#[derive(Debug, Clone)]
pub(crate) struct Shrunk(Pooled);

/// Coefficients of the complete pool, applied afterwards.
#[derive(Debug, Clone)]
pub(crate) struct PixelPooled(Pooled);

macro_rules! pooled_accumulator {
    ($ty:ident, $variant:ident, $mode:expr, $info:expr) => {
        impl Accumulator for $ty {
            const INFO: EstimatorInfo = $info;

            fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
                let EstimatorKind::$variant(o) = kind else {
                    return Err(wrong_kind());
                };
                check_ocv(o)?;
                Ok(Self(Pooled::new(layout, o, $mode)))
            }

            #[inline]
            fn add(&mut self, s: &Prepared<'_>) {
                self.0.add_sample($mode, s);
            }

            #[inline]
            fn finish(&mut self, _layout: &MixtureLayout) -> Rgb {
                self.0.estimate($mode)
            }

            fn fit(&self) -> Option<Fit<'_>> {
                self.0.fitted()
            }

            #[inline]
            fn swap_pool(&mut self, pool: &mut Pool) {
                self.0.swap(pool);
            }

            fn reset_pool(&mut self) {
                self.0.reset();
            }

            fn controls(&self) -> &[f64] {
                if self.0.mode == Mode::Pixel {
                    &self.0.controls
                } else {
                    &[]
                }
            }

            fn pool_slopes(&mut self) -> &[Rgb] {
                let p = &mut self.0;
                p.pool
                    .eq
                    .solve(p.lambda, &mut p.scratch, &mut p.rhs, &mut p.sol);
                &p.sol.beta
            }
        }
    };
}

/// What the pooled estimators' registry entries share (each sets its name, summary,
/// bias and kind).
const POOLED: EstimatorInfo = EstimatorInfo {
    name: "",
    summary: "",
    unbiased: false,
    min_per_component: 1,
    draws: Draws::Mixture,
    needs_control: false,
    pooled: true,
    random_draws: true,
    deferred: false,
    adapts: false,
    fit: FIT,
    kind: |o| EstimatorKind::OcvCarried(o.ocv),
};

pooled_accumulator!(
    Carried,
    OcvCarried,
    Mode::Carry,
    EstimatorInfo {
        name: "ocv-carry",
        summary: "OCV with slopes carried from earlier estimates of the pixel (unbiased, any SPE)",
        unbiased: true,
        kind: |o| EstimatorKind::OcvCarried(o.ocv),
        ..POOLED
    }
);

pooled_accumulator!(
    PoolWithOwn,
    OcvPooled,
    Mode::Own,
    EstimatorInfo {
        name: "ocv-pool",
        summary: "OCV with slopes pooled over the pixel's estimates, its own included (biased, falling with the pool)",
        unbiased: false,
        kind: |o| EstimatorKind::OcvPooled(o.ocv),
        ..POOLED
    }
);

pooled_accumulator!(
    Shrunk,
    OcvShrunk,
    Mode::Shrink,
    EstimatorInfo {
        name: "ocv-shrink",
        summary: "OCV with its own slopes shrunk towards the pixel's carried ones, data-chosen weight (biased, less than ocv)",
        unbiased: false,
        kind: |o| EstimatorKind::OcvShrunk(o.ocv),
        ..POOLED
    }
);

pooled_accumulator!(
    PixelPooled,
    OcvPixel,
    Mode::Pixel,
    EstimatorInfo {
        name: "ocv-pixel",
        summary: "OCV with one slope vector per pixel, fitted on all its samples and applied to every estimate afterwards (two-pass; biased, O(1/samples per pixel))",
        unbiased: false,
        deferred: true,
        fit: None,
        kind: |o| EstimatorKind::OcvPixel(o.ocv),
        ..POOLED
    }
);
