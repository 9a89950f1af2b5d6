//! Small dense linear algebra: normal equations of a least-squares fit and their solution.
//!
//! The regressions here have at most a few dozen columns and three right-hand sides (RGB),
//! so everything is plain `f64` loops over packed storage, allocated once per estimator.

use crate::sample::Prepared;
use crate::Rgb;

/// Running sums of a least-squares problem `y ≈ b_0 + Σ_k b_k x_k` with `d` regressors.
///
/// Accumulates `n`, `Σx`, `Σxxᵀ` (upper triangle), `Σy`, `Σy²` and `Σx yᵀ` in `f64` as
/// rows arrive; no design matrix is stored.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct NormalEquations {
    d: usize,
    n: f64,
    sy: Rgb,
    /// Per channel `Σy²` (a pool's residual variance; summed by `add_any` and by
    /// `add_sample` with `SQUARES`, which only the sums a pool absorbs need).
    syy: Rgb,
    /// `Σx` (`d`), `Σxxᵀ` (row-major `d × d`, only `k <= l` is written) and `Σx yᵀ`
    /// (`d` colours), in one [`Store`] (a renderer keeps pools of these per pixel); see
    /// [`Self::parts`].
    buf: Store,
}

/// Numbers of one fit's sums a one-regressor problem needs: `Σx`, `Σx²` and `Σx yᵀ` of
/// [`NormalEquations`], or `gxx`, `gxy` and `diag` of [`PooledEquations`] (5 either way).
const INLINE: usize = 5;

/// The storage of a problem's sums: held inline when they are [`INLINE`] numbers (the
/// one-regressor fits of a two-technique mixture: a pixel's pool is then one allocation
/// instead of three, 48 bytes smaller), on the heap otherwise. The length never changes.
///
/// Inline exactly when there is one regressor: `d + d² + 3d` (a [`NormalEquations`]) and
/// `d² + 3d + d` (a [`PooledEquations`]) are 5 only at `d = 1`. So matching
/// `Store::Inline` is the one-regressor test of the fused paths, with no check of `d`
/// besides.
#[derive(Debug, Clone, PartialEq)]
enum Store {
    Inline([f64; INLINE]),
    Heap(Vec<f64>),
}

impl Store {
    /// `len` zeros.
    fn zeros(len: usize) -> Self {
        if len == INLINE {
            Self::Inline([0.0; INLINE])
        } else {
            Self::Heap(vec![0.0; len])
        }
    }
}

impl std::ops::Deref for Store {
    type Target = [f64];

    #[inline(always)]
    fn deref(&self) -> &[f64] {
        match self {
            Self::Inline(a) => a,
            Self::Heap(v) => v,
        }
    }
}

impl std::ops::DerefMut for Store {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f64] {
        match self {
            Self::Inline(a) => a,
            Self::Heap(v) => v,
        }
    }
}

impl Default for Store {
    fn default() -> Self {
        Self::Heap(Vec::new())
    }
}

/// How the ridge penalty treats the intercept `b_0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Intercept {
    /// No intercept column at all (`y ≈ Σ b_k x_k`).
    None,
    /// Intercept fitted but not penalised (equivalently: centred columns).
    Free,
    /// Intercept penalised like every other coefficient (the paper's literal `λI`).
    Penalised,
}

/// The solution of a fit: intercept, coefficients, and how many columns were dropped as
/// linearly dependent (their coefficient is zero).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Solution {
    pub intercept: Rgb,
    pub beta: Vec<Rgb>,
    pub dropped: usize,
    /// Room for the intercept and the coefficients together (penalised-intercept solve).
    work: Vec<Rgb>,
    /// Per column, the magnitude its pivot is compared with.
    reference: Vec<f64>,
}

impl Solution {
    pub(crate) fn new(d: usize) -> Self {
        Self {
            intercept: [0.0; 3],
            beta: vec![[0.0; 3]; d],
            dropped: 0,
            work: vec![[0.0; 3]; d + 1],
            reference: Vec::with_capacity(d + 1),
        }
    }
}

impl NormalEquations {
    pub(crate) fn new(d: usize) -> Self {
        Self {
            d,
            n: 0.0,
            sy: [0.0; 3],
            syy: [0.0; 3],
            buf: Store::zeros(d + d * d + 3 * d),
        }
    }

    /// `(Σx, Σxxᵀ, Σx yᵀ)` for `d == D` regressors (any `d` for `D == 0`): slices of
    /// lengths the compiler knows when `D` is given.
    #[inline(always)]
    fn parts<const D: usize>(&self) -> (&[f64], &[f64], &[Rgb]) {
        let d = if D == 0 { self.d } else { D };
        let (sx, rest) = self.buf.split_at(d);
        let (sxx, sxy) = rest.split_at(d * d);
        (sx, sxx, &sxy.as_chunks::<3>().0[..d])
    }

    /// [`Self::parts`], mutable.
    #[inline(always)]
    fn parts_mut<const D: usize>(&mut self) -> (&mut [f64], &mut [f64], &mut [Rgb]) {
        let d = if D == 0 { self.d } else { D };
        let (sx, rest) = self.buf.split_at_mut(d);
        let (sxx, sxy) = rest.split_at_mut(d * d);
        (sx, sxx, &mut sxy.as_chunks_mut::<3>().0[..d])
    }

    /// Samples added.
    pub(crate) fn count(&self) -> f64 {
        self.n
    }

    /// Per regressor `1 − x̄_k` (the controls' expectation is 1), into `out`; zero
    /// without samples.
    pub(crate) fn control_deviations(&self, out: &mut [f64]) {
        for (o, sx) in out.iter_mut().zip(self.parts::<0>().0) {
            *o = if self.n > 0.0 { 1.0 - sx / self.n } else { 0.0 };
        }
    }

    #[inline]
    pub(crate) fn reset(&mut self) {
        // Once per estimate: for small fits, fills of a known length (plain stores, not
        // a `memset` call per array).
        match self.d {
            1 => self.reset_fixed::<1>(),
            2 => self.reset_fixed::<2>(),
            3 => self.reset_fixed::<3>(),
            4 => self.reset_fixed::<4>(),
            _ => self.reset_fixed::<0>(),
        }
    }

    /// [`Self::reset`] with `d == D`, or any `d` for `D == 0`.
    #[inline(always)]
    fn reset_fixed<const D: usize>(&mut self) {
        let len = if D == 0 {
            self.buf.len()
        } else {
            D + D * D + 3 * D
        };
        self.n = 0.0;
        self.sy = [0.0; 3];
        self.syy = [0.0; 3];
        self.buf[..len].fill(0.0);
    }

    /// The sums, borrowed.
    fn sums(&self) -> Sums<'_> {
        self.sums_fixed::<0>()
    }

    /// The sums, borrowed with lengths the compiler knows (`d == D`; any `d` for
    /// `D == 0`).
    #[inline(always)]
    fn sums_fixed<const D: usize>(&self) -> Sums<'_> {
        let (sx, sxx, sxy) = self.parts::<D>();
        Sums {
            d: sx.len(),
            n: self.n,
            sx,
            sxx,
            sy: self.sy,
            sxy,
        }
    }

    /// Adds the row of a sample: its controls `w_j` for the components in `columns`
    /// (`columns.len() == d`) and target `y = f/p_α`. With `KEEP`, the row is also written
    /// to `row` for callers that keep further sums of it (`row` is scratch otherwise).
    /// Without `SQUARES`, `Σy²` is not summed (it stays as it was): only a pool's
    /// residual variance reads it, so only the sums a pool absorbs need it.
    #[inline(always)]
    pub(crate) fn add_sample<const KEEP: bool, const SQUARES: bool>(
        &mut self,
        s: &Prepared<'_>,
        columns: &[usize],
        alphas: &[f64],
        row: &mut [f64],
    ) {
        // One regressor (a two-technique mixture, the renderer's usual case): inline in the
        // caller, on the inline sums, with `add_fixed::<1>`'s operations in its order per
        // sum (so the same sums to the bit).
        if let (Store::Inline(buf), Some(&column)) = (&mut self.buf, columns.first()) {
            let x = s.control(column, alphas);
            let y = s.y();
            self.n += 1.0;
            for c in 0..3 {
                self.sy[c] += y[c];
                if SQUARES {
                    self.syy[c] += y[c] * y[c];
                }
            }
            let [sx, sxx, sxy @ ..] = buf;
            *sx += x;
            for c in 0..3 {
                sxy[c] += x * y[c];
            }
            *sxx += x * x;
            if KEEP {
                if let Some(r) = row.first_mut() {
                    *r = x;
                }
            }
            return;
        }
        self.add_sample_sized::<KEEP, SQUARES>(s, columns, alphas, row);
    }

    /// [`Self::add_sample`] past its one-regressor path.
    #[inline(never)]
    fn add_sample_sized<const KEEP: bool, const SQUARES: bool>(
        &mut self,
        s: &Prepared<'_>,
        columns: &[usize],
        alphas: &[f64],
        row: &mut [f64],
    ) {
        // Fixed-size fast paths for the common small fits: the loops unroll and the bounds
        // checks vanish.
        match self.d {
            0 => self.add_fixed::<0, SQUARES>(&[], s.y()),
            1 => self.add_sample_fixed::<1, KEEP, SQUARES>(s, columns, alphas, row),
            2 => self.add_sample_fixed::<2, KEEP, SQUARES>(s, columns, alphas, row),
            3 => self.add_sample_fixed::<3, KEEP, SQUARES>(s, columns, alphas, row),
            4 => self.add_sample_fixed::<4, KEEP, SQUARES>(s, columns, alphas, row),
            5 => self.add_sample_fixed::<5, KEEP, SQUARES>(s, columns, alphas, row),
            _ => {
                s.controls(columns, alphas, row);
                self.add_any(row, s.y());
            }
        }
    }

    #[inline(always)]
    fn add_sample_fixed<const D: usize, const KEEP: bool, const SQUARES: bool>(
        &mut self,
        s: &Prepared<'_>,
        columns: &[usize],
        alphas: &[f64],
        row: &mut [f64],
    ) {
        let x = s.controls_fixed::<D>(columns, alphas);
        self.add_fixed::<D, SQUARES>(&x, s.y());
        if KEEP {
            if let Some(row) = row.first_chunk_mut::<D>() {
                *row = x;
            }
        }
    }

    #[inline(always)]
    fn add_fixed<const D: usize, const SQUARES: bool>(&mut self, x: &[f64], y: Rgb) {
        if D == 0 {
            // No regressors (one component): only the count and Σy (and `as_chunks_mut`
            // rejects a chunk size of zero).
            self.n += 1.0;
            for c in 0..3 {
                self.sy[c] += y[c];
                if SQUARES {
                    self.syy[c] += y[c] * y[c];
                }
            }
            return;
        }
        self.n += 1.0;
        for c in 0..3 {
            self.sy[c] += y[c];
            if SQUARES {
                self.syy[c] += y[c] * y[c];
            }
        }
        let (sx, sxx, sxy) = self.parts_mut::<D>();
        let (Some(x), Some(sx), Some(sxy), Some(sxx)) = (
            x.first_chunk::<D>(),
            sx.first_chunk_mut::<D>(),
            sxy.first_chunk_mut::<D>(),
            sxx.as_chunks_mut::<D>().0.first_chunk_mut::<D>(),
        ) else {
            return;
        };
        for k in 0..D {
            let xk = x[k];
            sx[k] += xk;
            for c in 0..3 {
                sxy[k][c] += xk * y[c];
            }
            for l in k..D {
                sxx[k][l] += xk * x[l];
            }
        }
    }

    /// Adds one row `x` (`x.len() == d`) with target `y`.
    pub(crate) fn add_any(&mut self, x: &[f64], y: Rgb) {
        let d = self.d;
        let x = &x[..d];
        self.n += 1.0;
        for c in 0..3 {
            self.sy[c] += y[c];
            self.syy[c] += y[c] * y[c];
        }
        let (sx, sxx, sxy) = self.parts_mut::<0>();
        for k in 0..d {
            let xk = x[k];
            sx[k] += xk;
            let sxy = &mut sxy[k];
            sxy[0] += xk * y[0];
            sxy[1] += xk * y[1];
            sxy[2] += xk * y[2];
            let row = &mut sxx[k * d + k..k * d + d];
            for (s, xl) in row.iter_mut().zip(&x[k..]) {
                *s += xk * xl;
            }
        }
    }

    /// Mean residual `(1/n) Σ_i (y_i − Σ_k b_k x_ik)` of coefficients `beta` (zero rows: 0).
    pub(crate) fn residual_mean(&self, beta: &[Rgb]) -> Rgb {
        self.sums().residual_mean(beta)
    }

    /// How far this problem's ridge slopes `β̂ = A g` (`A = (G + λI)⁻¹`, centred sums)
    /// lie from what they would be if its true slopes were `prior`, `A G prior`, for the
    /// method-of-moments estimate of the scatter of slopes between problems:
    /// `(‖A (g − G prior)‖², tr(A G A), tr((A G)ᵀ A G))`, the squared deviation (channels
    /// summed), its expectation per unit residual variance from sampling noise alone, and
    /// per unit scatter variance of the true slopes about `prior`. `None` above 16
    /// regressors or when `G + λI` is singular.
    pub(crate) fn ridge_scatter(&self, lambda: f64, prior: &[Rgb]) -> Option<(f64, f64, f64)> {
        const MAX: usize = 16;
        let d = self.d;
        if d == 0 || d > MAX || self.n == 0.0 || prior.len() != d {
            return None;
        }
        let inv_n = 1.0 / self.n;
        let (sx, sxx, sxy) = self.parts::<0>();
        let mut g = [0.0f64; MAX * MAX];
        let mut m = [0.0f64; MAX * MAX];
        let mut r = [[0.0f64; 3]; MAX];
        for k in 0..d {
            for l in 0..d {
                let (a, b) = (k.min(l), k.max(l));
                let v = sxx[a * d + b] - sx[a] * sx[b] * inv_n;
                g[k * d + l] = v;
                m[k * d + l] = v + if k == l { lambda } else { 0.0 };
            }
            for c in 0..3 {
                r[k][c] = sxy[k][c] - sx[k] * self.sy[c] * inv_n;
            }
        }
        for k in 0..d {
            for l in 0..d {
                for c in 0..3 {
                    r[k][c] -= g[k * d + l] * prior[l][c];
                }
            }
        }
        let a = invert_spd(&mut m, d)?;
        // A·r (deviation), A·G, and the traces.
        let mut dev2 = 0.0;
        for k in 0..d {
            let mut v = [0.0; 3];
            for l in 0..d {
                for c in 0..3 {
                    v[c] += a[k * d + l] * r[l][c];
                }
            }
            dev2 += v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        }
        let mut ag = [0.0f64; MAX * MAX];
        for k in 0..d {
            for l in 0..d {
                ag[k * d + l] = (0..d).map(|j| a[k * d + j] * g[j * d + l]).sum();
            }
        }
        let (mut noise, mut signal) = (0.0, 0.0);
        for k in 0..d {
            for l in 0..d {
                // tr(A G A) = Σ (A G)_kl A_lk; tr((AG)ᵀ AG) = Σ (AG)_kl².
                noise += ag[k * d + l] * a[l * d + k];
                signal += ag[k * d + l] * ag[k * d + l];
            }
        }
        (dev2.is_finite() && noise.is_finite() && signal > 0.0).then_some((dev2, noise, signal))
    }

    /// Slopes shrunk towards `prior`: `(G + (λ + q) I) β = g + q·prior` with `G`, `g`
    /// the centred sums ([`Self::centred_system`]), i.e. the ridge fit with the extra
    /// penalty `q‖β − prior‖²` (the posterior mean under both priors).
    pub(crate) fn solve_toward(
        &self,
        lambda: f64,
        q: f64,
        prior: &[Rgb],
        scratch: &mut Vec<f64>,
        rhs: &mut Vec<Rgb>,
        out: &mut Solution,
    ) {
        out.intercept = [0.0; 3];
        out.dropped = 0;
        if self.n == 0.0 {
            out.beta.fill([0.0; 3]);
            return;
        }
        self.centred_fit(lambda, q, prior, false, scratch, rhs, out);
    }

    /// The slopes of [`Self::solve_toward`] (`n > 0`) and, with `intercept`, the mean
    /// residual as the intercept. Fixed-size fast paths for the common small fits (one
    /// estimate per shading point): stack arrays, the loops unroll. The same operations in
    /// the same order as the general path, so the same result to the bit.
    #[allow(
        clippy::too_many_arguments,
        reason = "solve_toward's arguments and whether to add the intercept"
    )]
    fn centred_fit(
        &self,
        lambda: f64,
        q: f64,
        prior: &[Rgb],
        intercept: bool,
        scratch: &mut Vec<f64>,
        rhs: &mut Vec<Rgb>,
        out: &mut Solution,
    ) {
        match self.d {
            1 => self
                .sums_fixed::<1>()
                .fit_fixed::<1>(lambda, q, prior, intercept, out),
            2 => self
                .sums_fixed::<2>()
                .fit_fixed::<2>(lambda, q, prior, intercept, out),
            3 => self
                .sums_fixed::<3>()
                .fit_fixed::<3>(lambda, q, prior, intercept, out),
            4 => self
                .sums_fixed::<4>()
                .fit_fixed::<4>(lambda, q, prior, intercept, out),
            _ => {
                out.dropped = self.toward_any(lambda, q, prior, scratch, rhs, out);
                if intercept {
                    out.intercept = self.residual_mean(&out.beta);
                }
            }
        }
    }

    /// [`Self::solve_toward`] for any `d`, on the caller's scratch storage; returns the
    /// columns dropped.
    fn toward_any(
        &self,
        lambda: f64,
        q: f64,
        prior: &[Rgb],
        scratch: &mut Vec<f64>,
        rhs: &mut Vec<Rgb>,
        out: &mut Solution,
    ) -> usize {
        let d = self.d;
        scratch.clear();
        scratch.resize(d * d, 0.0);
        rhs.clear();
        rhs.resize(d, [0.0; 3]);
        out.reference.clear();
        out.reference.resize(d, 0.0);
        self.sums()
            .centred_system(lambda + q, scratch, rhs, &mut out.reference);
        add_prior(rhs, q, prior);
        solve_psd(scratch, d, rhs, &out.reference, &mut out.beta)
    }

    /// Solves the ridge problem `min ‖y − b_0 − X b‖² + λ‖b‖²` (and `+ λ b_0²` when the
    /// intercept is penalised) into `out`, using `scratch` (`(d+1)²` entries) for the matrix.
    pub(crate) fn solve(
        &self,
        lambda: f64,
        intercept: Intercept,
        scratch: &mut Vec<f64>,
        rhs: &mut Vec<Rgb>,
        out: &mut Solution,
    ) {
        let d = self.d;
        out.intercept = [0.0; 3];
        out.dropped = 0;
        if self.n == 0.0 {
            out.beta.fill([0.0; 3]);
            return;
        }
        match intercept {
            // One regressor (the usual two-technique mixture): fused on the inline sums.
            Intercept::Free if self.fit_one(lambda, out) => {}
            // The centred system with no prior (q = 0), and the mean residual.
            Intercept::Free => self.centred_fit(lambda, 0.0, &[], true, scratch, rhs, out),
            Intercept::Penalised => {
                // Full system over (b_0, b): [[n, sxᵀ], [sx, Sxx]] + λI.
                let e = d + 1;
                let (sx, sxx, sxy) = self.parts::<0>();
                scratch.clear();
                scratch.resize(e * e, 0.0);
                rhs.clear();
                scratch[0] = self.n + lambda;
                rhs.push(self.sy);
                for k in 0..d {
                    scratch[k + 1] = sx[k];
                    scratch[(k + 1) * e] = sx[k];
                    for l in k..d {
                        let v = sxx[k * d + l];
                        scratch[(k + 1) * e + l + 1] = v;
                        scratch[(l + 1) * e + k + 1] = v;
                    }
                    scratch[(k + 1) * e + k + 1] += lambda;
                    rhs.push(sxy[k]);
                }
                out.reference.clear();
                out.reference.extend((0..e).map(|k| scratch[k * e + k]));
                out.dropped = solve_psd(scratch, e, rhs, &out.reference, &mut out.work);
                out.intercept = out.work[0];
                out.beta.copy_from_slice(&out.work[1..]);
            }
            Intercept::None => {
                let (_, sxx, sxy) = self.parts::<0>();
                scratch.clear();
                scratch.resize(d * d, 0.0);
                rhs.clear();
                for k in 0..d {
                    for l in k..d {
                        let v = sxx[k * d + l];
                        scratch[k * d + l] = v;
                        scratch[l * d + k] = v;
                    }
                    scratch[k * d + k] += lambda;
                    rhs.push(sxy[k]);
                }
                out.reference.clear();
                out.reference.extend((0..d).map(|k| scratch[k * d + k]));
                out.dropped = solve_psd(scratch, d, rhs, &out.reference, &mut out.beta);
            }
        }
    }
}

impl NormalEquations {
    /// `ocv`'s whole estimate of one regressor with a free intercept, on the inline sums,
    /// in one pass: [`Self::solve`]`(λ, Intercept::Free, ..)` into `out`, the estimate
    /// `b_0 + b_1`, and the sums reset. It runs `solve`'s one-regressor path (inlined), so
    /// the same solution and estimate to the bit, without `solve`'s call and its frame
    /// (sized for the penalised and general fits). `None` for any other problem, or
    /// without samples: the sums are left as they were (and at most `out.dropped` zeroed,
    /// which `solve` writes anyway).
    #[inline(always)]
    pub(crate) fn free_estimate_one(&mut self, lambda: f64, out: &mut Solution) -> Option<Rgb> {
        if self.n == 0.0 {
            return None;
        }
        out.dropped = 0;
        if !self.fit_one(lambda, out) {
            return None;
        }
        let b = out.beta.first().copied().unwrap_or_default();
        let v = std::array::from_fn(|c| out.intercept[c] + b[c]);
        self.reset_fixed::<1>();
        Some(v)
    }

    /// The free-intercept fit of [`Self::solve`] (`n > 0`) of a one-regressor problem, on
    /// its inline sums without slices or scratch: `centred_fit`'s operations (the centred
    /// system, `solve_psd`'s pivot test and one-column division, the mean residual) in their
    /// order, so the same solution to the bit. `false` (nothing written) for any other
    /// problem.
    #[inline(always)]
    fn fit_one(&self, lambda: f64, out: &mut Solution) -> bool {
        let (Store::Inline([sx, sxx, sxy @ ..]), Some(beta)) = (&self.buf, out.beta.first_mut())
        else {
            return false;
        };
        let (sx, sxx, n) = (*sx, *sxx, self.n);
        // (`centred_fit`'s ridge is `λ + q`, here q = 0: that only turns λ = −0 into +0,
        // which adds the same to these sums, never −0.)
        let inv_n = 1.0 / n;
        let m = (sxx - sx * sx * inv_n) + lambda;
        let reference = sxx + lambda;
        let mut b = [0.0; 3];
        if pivot_kept(m, reference, m) {
            for c in 0..3 {
                let r = sxy[c] - sx * self.sy[c] * inv_n;
                // `solve_psd`'s one-column system.
                b[c] = r / m;
            }
        } else {
            out.dropped = 1;
        }
        *beta = b;
        let mut intercept = self.sy;
        for c in 0..3 {
            intercept[c] -= b[c] * sx;
        }
        out.intercept = intercept.map(|v| v / n);
        true
    }
}

/// One problem's sums, borrowed from a [`NormalEquations`]: with slices of the lengths
/// its `d` says, or ([`NormalEquations::sums_fixed`]) of lengths known at compile time, so
/// that the small fits unroll with one copy of the arithmetic.
#[derive(Debug, Clone, Copy)]
struct Sums<'a> {
    d: usize,
    n: f64,
    sx: &'a [f64],
    sxx: &'a [f64],
    sy: Rgb,
    sxy: &'a [Rgb],
}

impl Sums<'_> {
    /// Mean residual `(1/n) Σ_i (y_i − Σ_k b_k x_ik)` of coefficients `beta` (zero rows: 0).
    #[inline(always)]
    fn residual_mean(&self, beta: &[Rgb]) -> Rgb {
        if self.n == 0.0 {
            return [0.0; 3];
        }
        let mut r = self.sy;
        for (b, sx) in beta.iter().zip(self.sx) {
            for c in 0..3 {
                r[c] -= b[c] * sx;
            }
        }
        r.map(|v| v / self.n)
    }

    /// The centred normal equations with ridge `λ`: `(Sxx − sx sxᵀ/n + λI)` into `m`
    /// (row-major `d × d`, both triangles), `Sxy − sx syᵀ/n` into `rhs` (`d` entries), and
    /// per column the magnitude a pivot is compared with into `reference` (`d` entries).
    #[inline(always)]
    fn centred_system(&self, lambda: f64, m: &mut [f64], rhs: &mut [Rgb], reference: &mut [f64]) {
        let d = self.d;
        let inv_n = 1.0 / self.n;
        for k in 0..d {
            for l in k..d {
                let v = self.sxx[k * d + l] - self.sx[k] * self.sx[l] * inv_n;
                m[k * d + l] = v;
                m[l * d + k] = v;
            }
            m[k * d + k] += lambda;
            // Centring cancels: a column is constant when its centred square sum is
            // rounding noise next to the uncentred one.
            reference[k] = self.sxx[k * d + k] + lambda;
            let mut r = self.sxy[k];
            for c in 0..3 {
                r[c] -= self.sx[k] * self.sy[c] * inv_n;
            }
            rhs[k] = r;
        }
    }

    /// [`NormalEquations::centred_fit`] for `D` regressors (`self.d == D`), on stack
    /// arrays.
    #[inline(always)]
    fn fit_fixed<const D: usize>(
        &self,
        lambda: f64,
        q: f64,
        prior: &[Rgb],
        intercept: bool,
        out: &mut Solution,
    ) {
        let mut m = [[0.0; D]; D];
        let mut rhs = [[0.0; 3]; D];
        let mut reference = [0.0; D];
        self.centred_system(lambda + q, m.as_flattened_mut(), &mut rhs, &mut reference);
        add_prior(&mut rhs, q, prior);
        let beta = &mut out.beta[..D];
        out.dropped = solve_psd(m.as_flattened_mut(), D, &rhs, &reference, beta);
        if intercept {
            out.intercept = self.residual_mean(beta);
        }
    }
}

/// Within-estimate (centred) normal equations pooled over estimates: `Σ_e (Sxx − sx sxᵀ/n)`
/// and `Σ_e (Sxy − sx syᵀ/n)` over the estimates `e` absorbed, i.e. the regression of the
/// deviations of `y` from its estimate's mean on those of the controls. Every estimate
/// keeps its own intercept, so estimates of different integrals pool their slopes only.
/// Estimates of one sample have no deviations; when no estimate had two, the slopes come
/// from the plain regression over all samples with one shared intercept (`total`).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct PooledEquations {
    d: usize,
    /// Estimates absorbed.
    pub estimates: u64,
    /// Per channel `Σ_e (Syy − sy²/n)`, read only by [`Self::residual_variance`]
    /// (`ocv-shrink`); meaningless where the estimates' `Syy` is not summed (the other
    /// pooled estimators' samples skip it).
    gyy: Rgb,
    /// `gxx` (row-major `d × d`, both triangles), `gxy` (`d` colours) and `diag` (per
    /// column, the uncentred square sum: the pivot tolerance's scale), in one [`Store`];
    /// see [`Self::parts`].
    buf: Store,
    /// Degrees of freedom of the within-estimate sums, `Σ_e (n_e − 1)`.
    within: f64,
    /// Every sample's row, one shared intercept, while no estimate had two samples
    /// (`within == 0`): only then are the slopes fitted on it, and `within` never falls,
    /// so from the first estimate of two samples on it is neither read nor added to. Its
    /// `Σy²` is not summed: the fits on it do not read it.
    total: NormalEquations,
}

impl PooledEquations {
    /// Empty, for `d` regressors.
    pub(crate) fn new(d: usize) -> Self {
        Self {
            d,
            estimates: 0,
            gyy: [0.0; 3],
            buf: Store::zeros(d * d + 3 * d + d),
            within: 0.0,
            total: NormalEquations::new(d),
        }
    }

    /// `(gxx, gxy, diag)` for `d == D` regressors (any `d` for `D == 0`).
    #[inline(always)]
    fn parts<const D: usize>(&self) -> (&[f64], &[Rgb], &[f64]) {
        let d = if D == 0 { self.d } else { D };
        let (gxx, rest) = self.buf.split_at(d * d);
        let (gxy, diag) = rest.split_at(3 * d);
        (gxx, gxy.as_chunks::<3>().0, &diag[..d])
    }

    /// [`Self::parts`], mutable.
    #[inline(always)]
    fn parts_mut<const D: usize>(&mut self) -> (&mut [f64], &mut [Rgb], &mut [f64]) {
        let d = if D == 0 { self.d } else { D };
        let (gxx, rest) = self.buf.split_at_mut(d * d);
        let (gxy, diag) = rest.split_at_mut(3 * d);
        (gxx, gxy.as_chunks_mut::<3>().0, &mut diag[..d])
    }

    /// Empties the sums, keeping the size and the storage.
    pub(crate) fn clear(&mut self) {
        self.estimates = 0;
        self.buf.fill(0.0);
        self.gyy = [0.0; 3];
        self.within = 0.0;
        self.total.reset();
    }

    /// The number of regressors.
    pub(crate) fn dim(&self) -> usize {
        self.d
    }

    /// Adds one estimate's equations (`eq.d` must equal `self.d`; estimates without
    /// samples add nothing).
    pub(crate) fn absorb(&mut self, eq: &NormalEquations) {
        if eq.d != self.d || eq.n == 0.0 {
            return;
        }
        if self.absorb_one(eq) {
            return;
        }
        // Once per estimate: fixed sizes for the small fits, as in `NormalEquations::reset`.
        match self.d {
            1 => self.absorb_fixed::<1>(eq),
            2 => self.absorb_fixed::<2>(eq),
            3 => self.absorb_fixed::<3>(eq),
            4 => self.absorb_fixed::<4>(eq),
            _ => self.absorb_fixed::<0>(eq),
        }
    }

    /// [`Self::absorb`] of one regressor, on the inline sums: `absorb_fixed::<1>`'s
    /// operations, so the same sums to the bit. `false` (nothing added) for any other
    /// problem.
    #[inline(always)]
    fn absorb_one(&mut self, eq: &NormalEquations) -> bool {
        let (Store::Inline([gxx, gxy @ .., diag]), Store::Inline(e), Store::Inline(all)) =
            (&mut self.buf, &eq.buf, &mut self.total.buf)
        else {
            return false;
        };
        let [sx, sxx, sxy @ ..] = e;
        *diag += sxx;
        if eq.n != 1.0 {
            let inv_n = 1.0 / eq.n;
            *gxx += sxx - sx * sx * inv_n;
            for c in 0..3 {
                gxy[c] += sxy[c] - sx * eq.sy[c] * inv_n;
            }
            for c in 0..3 {
                self.gyy[c] += eq.syy[c] - eq.sy[c] * eq.sy[c] * inv_n;
            }
            self.within += eq.n - 1.0;
        }
        if self.within == 0.0 {
            self.total.n += eq.n;
            for c in 0..3 {
                self.total.sy[c] += eq.sy[c];
            }
            for (a, b) in all.iter_mut().zip(e) {
                *a += b;
            }
        }
        self.estimates += 1;
        true
    }

    /// [`Self::absorb`] with `d == D`, or any `d` for `D == 0`.
    #[inline(always)]
    fn absorb_fixed<const D: usize>(&mut self, eq: &NormalEquations) {
        let d = if D == 0 { self.d } else { D };
        let (gxx, gxy, diag) = self.parts_mut::<D>();
        let (sx, sxx, sxy) = eq.parts::<D>();
        for k in 0..d {
            diag[k] += sxx[k * d + k];
        }
        // An estimate of one sample has no deviations from its own mean: its centred
        // sums are zero (exactly, for finite sums: `x·x − x·x`), so it adds nothing to
        // them, and nothing to the degrees of freedom. At one sample per estimate this is
        // every estimate (`ocv-carry` at SPE 1: about 30 instructions an estimate).
        if eq.n == 1.0 {
            self.absorbed::<D>(eq);
            return;
        }
        let inv_n = 1.0 / eq.n;
        for k in 0..d {
            for l in k..d {
                let v = sxx[k * d + l] - sx[k] * sx[l] * inv_n;
                gxx[k * d + l] += v;
                if l != k {
                    gxx[l * d + k] += v;
                }
            }
            for c in 0..3 {
                gxy[k][c] += sxy[k][c] - sx[k] * eq.sy[c] * inv_n;
            }
        }
        for c in 0..3 {
            self.gyy[c] += eq.syy[c] - eq.sy[c] * eq.sy[c] * inv_n;
        }
        self.within += eq.n - 1.0;
        self.absorbed::<D>(eq);
    }

    /// The end of [`Self::absorb_fixed`]: the sums of every sample while no estimate had
    /// two, and the count.
    #[inline(always)]
    fn absorbed<const D: usize>(&mut self, eq: &NormalEquations) {
        if self.within == 0.0 {
            self.total.add_sums_fixed::<D>(eq);
        }
        self.estimates += 1;
    }

    /// `ocv-carry`'s whole estimate of one regressor on the inline sums, in one pass: the
    /// slopes of the pool as it stands ([`Self::solve`] into `out`), the estimate of `eq`
    /// with them ([`NormalEquations::cv_estimate`]), then `eq` absorbed ([`Self::absorb`])
    /// and reset. It calls those calls' one-regressor paths (inlined), so the same
    /// result to the bit, without their layers (a two-technique mixture at one sample per
    /// estimate spent more on those than on the arithmetic). `None`, and nothing done,
    /// for any other problem.
    #[inline]
    pub(crate) fn carry_one(
        &mut self,
        eq: &mut NormalEquations,
        lambda: f64,
        out: &mut Solution,
    ) -> Option<Rgb> {
        let inline = matches!(
            (&self.buf, &self.total.buf, &eq.buf),
            (Store::Inline(_), Store::Inline(_), Store::Inline(_))
        );
        if !(inline && out.beta.len() == 1) {
            return None;
        }
        // The slopes: `solve`'s one-regressor paths, called without its dispatch.
        out.intercept = [0.0; 3];
        out.dropped = 0;
        if self.estimates == 0 || self.within == 0.0 && self.total.n == 0.0 {
            out.beta[0] = [0.0; 3];
        } else if self.within == 0.0 {
            // `total.solve_toward(λ, 0, ..)`: the centred sums of every sample.
            self.total
                .sums_fixed::<1>()
                .fit_fixed::<1>(lambda, 0.0, &[], false, out);
        } else {
            out.dropped = self.solve_fixed::<1>(lambda, &mut out.beta);
        }
        if eq.n == 0.0 {
            eq.reset_fixed::<1>();
            return Some([0.0; 3]);
        }
        let estimate = eq.cv_estimate(&out.beta);
        self.absorb_one(eq);
        eq.reset_fixed::<1>();
        Some(estimate)
    }

    /// The residual variance per sample about slopes `beta`, summed over the channels:
    /// `Σ_c (gyy − 2 βᵀ gxy + βᵀ G β) / (Σ_e (n_e − 1) − d)`; `None` until the
    /// within-estimate sums have more degrees of freedom than regressors.
    pub(crate) fn residual_variance(&self, beta: &[Rgb]) -> Option<f64> {
        let d = self.d;
        let dof = self.within - d as f64;
        if !(dof >= 1.0) || beta.len() != d {
            return None;
        }
        let (gxx, gxy, _) = self.parts::<0>();
        let mut rss = 0.0;
        for c in 0..3 {
            let mut r = self.gyy[c];
            for k in 0..d {
                r -= 2.0 * beta[k][c] * gxy[k][c];
                for l in 0..d {
                    r += beta[k][c] * gxx[k * d + l] * beta[l][c];
                }
            }
            rss += r.max(0.0);
        }
        Some(rss / dof)
    }

    /// The pooled slopes with ridge `λ`: `(G + λI) β = g`, into `out.beta` (zero with
    /// nothing absorbed; dependent columns are left out as in [`solve_psd`]).
    pub(crate) fn solve(
        &self,
        lambda: f64,
        scratch: &mut Vec<f64>,
        rhs: &mut Vec<Rgb>,
        out: &mut Solution,
    ) {
        let d = self.d;
        out.intercept = [0.0; 3];
        out.dropped = 0;
        if self.estimates == 0 || out.beta.len() != d {
            out.beta.fill([0.0; 3]);
            return;
        }
        if self.within == 0.0 {
            // The free-intercept fit's slopes (its intercept is not needed).
            self.total.solve_toward(lambda, 0.0, &[], scratch, rhs, out);
            return;
        }
        out.dropped = match d {
            1 => self.solve_fixed::<1>(lambda, &mut out.beta),
            2 => self.solve_fixed::<2>(lambda, &mut out.beta),
            3 => self.solve_fixed::<3>(lambda, &mut out.beta),
            4 => self.solve_fixed::<4>(lambda, &mut out.beta),
            _ => self.solve_any(lambda, scratch, rhs, out),
        };
    }

    /// [`Self::solve`]'s system for any `d`, on the caller's scratch storage; returns the
    /// columns dropped.
    fn solve_any(
        &self,
        lambda: f64,
        scratch: &mut Vec<f64>,
        rhs: &mut Vec<Rgb>,
        out: &mut Solution,
    ) -> usize {
        let (gxx, gxy, diag) = self.parts::<0>();
        scratch.clear();
        scratch.extend_from_slice(gxx);
        rhs.clear();
        rhs.extend_from_slice(gxy);
        out.reference.clear();
        out.reference.extend_from_slice(diag);
        self.ridge_system(lambda, scratch, &mut out.reference);
        solve_psd(scratch, self.d, rhs, &out.reference, &mut out.beta)
    }

    /// [`Self::solve`]'s system for `D` regressors, on stack arrays; returns the columns
    /// dropped.
    #[inline(always)]
    fn solve_fixed<const D: usize>(&self, lambda: f64, beta: &mut [Rgb]) -> usize {
        let mut m = [[0.0; D]; D];
        let mut rhs = [[0.0; 3]; D];
        let mut reference = [0.0; D];
        let (gxx, gxy, diag) = self.parts::<D>();
        m.as_flattened_mut().copy_from_slice(gxx);
        rhs.copy_from_slice(gxy);
        reference.copy_from_slice(diag);
        self.ridge_system(lambda, m.as_flattened_mut(), &mut reference);
        solve_psd(m.as_flattened_mut(), D, &rhs, &reference, &mut beta[..D])
    }

    /// Adds the ridge `λ` to the diagonal of `m` (a copy of `gxx`) and to the pivot
    /// references (a copy of `diag`).
    #[inline(always)]
    fn ridge_system(&self, lambda: f64, m: &mut [f64], reference: &mut [f64]) {
        let d = reference.len();
        for k in 0..d {
            m[k * d + k] += lambda;
            reference[k] += lambda;
        }
    }
}

impl NormalEquations {
    /// Adds another problem's sums but `Σy²` (same `d`; only a pool's `total` is summed
    /// so, and its fits do not read `Σy²`), with `d == D`, or any `d` for `D == 0`.
    #[inline(always)]
    fn add_sums_fixed<const D: usize>(&mut self, o: &NormalEquations) {
        if o.d != self.d {
            return;
        }
        let len = if D == 0 {
            self.buf.len()
        } else {
            D + D * D + 3 * D
        };
        self.n += o.n;
        for c in 0..3 {
            self.sy[c] += o.sy[c];
        }
        for (a, b) in self.buf[..len].iter_mut().zip(&o.buf[..len]) {
            *a += b;
        }
    }

    /// The control-variate estimate with fixed slopes `beta` of the controls (whose
    /// expectation is 1 each): `Σ_k β_k + ȳ − Σ_k β_k x̄_k`, unbiased when `beta` does
    /// not depend on these samples. Zero without samples.
    #[inline]
    pub(crate) fn cv_estimate(&self, beta: &[Rgb]) -> Rgb {
        if self.n == 0.0 {
            return [0.0; 3];
        }
        if let (Store::Inline([sx, ..]), [b]) = (&self.buf, beta) {
            // One regressor on the inline sums: `residual_mean`'s operations, then `+ β`.
            let mut v = self.sy;
            for c in 0..3 {
                v[c] -= b[c] * sx;
            }
            return std::array::from_fn(|c| v[c] / self.n + b[c]);
        }
        let mut v = self.residual_mean(beta);
        for b in beta {
            for c in 0..3 {
                v[c] += b[c];
            }
        }
        v
    }
}

/// Relative size below which a Cholesky pivot counts as zero (the column is dependent).
const PIVOT_TOLERANCE: f64 = 1e-10;

/// Whether [`solve_psd`] keeps a column whose pivot is `s`: finite, and above
/// `PIVOT_TOLERANCE` times the larger of the column's `reference` magnitude and its
/// `diagonal` entry (and above the smallest normal float).
#[inline(always)]
pub(crate) fn pivot_kept(s: f64, reference: f64, diagonal: f64) -> bool {
    s.is_finite() && s > PIVOT_TOLERANCE * reference.max(diagonal) && s > f64::MIN_POSITIVE
}

/// `rhs += q · prior` (a prior shorter than `rhs`, e.g. none, adds nothing past its end).
#[inline(always)]
fn add_prior(rhs: &mut [Rgb], q: f64, prior: &[Rgb]) {
    for (r, p) in rhs.iter_mut().zip(prior) {
        for c in 0..3 {
            r[c] += q * p[c];
        }
    }
}

/// Solves `M x = b` for a symmetric positive semi-definite `d × d` matrix `m` (row-major,
/// both triangles filled; overwritten by its Cholesky factor for `d > 1`, left as it was
/// for `d = 1`, which is solved as `x = b / m`) and three right-hand sides.
///
/// Rank-revealing: a column whose pivot is below `PIVOT_TOLERANCE` times `reference[k]`
/// (normally its diagonal; it is then a linear combination of earlier columns, or all
/// zero) is fixed at `x_k = 0` and left out; the rest is solved exactly. Returns the number of columns left out. Never produces
/// NaN from finite input.
#[inline(always)]
pub(crate) fn solve_psd(
    m: &mut [f64],
    d: usize,
    b: &[Rgb],
    reference: &[f64],
    x: &mut [Rgb],
) -> usize {
    if d == 1 {
        // One column (a two-technique mixture): `x = b / m`, one division per channel,
        // where the steps below divide by `√m` twice (a square root and two roundings more,
        // in a chain of their latencies that `ocv-carry` at one sample per estimate waits
        // on). `m` is left as it was; nothing reads the factor.
        let s = m[0];
        if !pivot_kept(s, reference[0], s) {
            x[0] = [0.0; 3];
            return 1;
        }
        x[0] = b[0].map(|v| v / s);
        return 0;
    }
    let mut dropped = 0;
    // In-place Cholesky, lower triangle holds L. A left-out column k gets an all-zero row
    // and column in L, so later sums need no special case.
    for k in 0..d {
        let mut s = m[k * d + k];
        for j in 0..k {
            s -= m[k * d + j] * m[k * d + j];
        }
        if !pivot_kept(s, reference[k], m[k * d + k]) {
            dropped += 1;
            for j in 0..d {
                m[k * d + j] = 0.0;
            }
            for i in k + 1..d {
                m[i * d + k] = 0.0;
            }
            continue;
        }
        let lkk = s.sqrt();
        m[k * d + k] = lkk;
        for i in k + 1..d {
            let mut v = m[i * d + k];
            for j in 0..k {
                v -= m[i * d + j] * m[k * d + j];
            }
            m[i * d + k] = v / lkk;
        }
    }
    // Forward substitution L z = b, then back substitution Lᵀ x = z.
    for k in 0..d {
        let lkk = m[k * d + k];
        if lkk == 0.0 {
            x[k] = [0.0; 3];
            continue;
        }
        let mut z = b[k];
        for j in 0..k {
            let l = m[k * d + j];
            for c in 0..3 {
                z[c] -= l * x[j][c];
            }
        }
        x[k] = [z[0] / lkk, z[1] / lkk, z[2] / lkk];
    }
    for k in (0..d).rev() {
        let lkk = m[k * d + k];
        if lkk == 0.0 {
            continue;
        }
        let mut z = x[k];
        for i in k + 1..d {
            let l = m[i * d + k];
            for c in 0..3 {
                z[c] -= l * x[i][c];
            }
        }
        x[k] = [z[0] / lkk, z[1] / lkk, z[2] / lkk];
    }
    dropped
}

/// The inverse of a symmetric positive definite `d × d` matrix (`d ≤ 16`, row-major in
/// `m`, overwritten) by Gauss–Jordan elimination without pivoting (safe for SPD); `None`
/// when a pivot is not positive.
fn invert_spd(m: &mut [f64; 256], d: usize) -> Option<[f64; 256]> {
    let mut inv = [0.0f64; 256];
    for k in 0..d {
        inv[k * d + k] = 1.0;
    }
    for k in 0..d {
        let p = m[k * d + k];
        if !(p > 0.0 && p.is_finite()) {
            return None;
        }
        let ip = 1.0 / p;
        for j in 0..d {
            m[k * d + j] *= ip;
            inv[k * d + j] *= ip;
        }
        for i in 0..d {
            if i == k {
                continue;
            }
            let f = m[i * d + k];
            if f == 0.0 {
                continue;
            }
            for j in 0..d {
                m[i * d + j] -= f * m[k * d + j];
                inv[i * d + j] -= f * inv[k * d + j];
            }
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixed-size fits (d ≤ 4) give the general path's result to the bit, with and
    /// without a prior, and with a dependent column dropped.
    #[test]
    fn fixed_size_fits_equal_the_general_path_bit_for_bit() {
        let mut h = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            (h >> 11) as f64 / (1u64 << 53) as f64
        };
        for d in 1..=4 {
            for case in 0..60 {
                let mut eq = NormalEquations::new(d);
                let n = 1 + case % 7;
                for _ in 0..n {
                    let mut x: Vec<f64> = (0..d).map(|_| 3.0 * next()).collect();
                    if case % 5 == 0 && d > 1 {
                        x[d - 1] = 2.0 * x[0]; // a dependent column
                    }
                    let y = [next(), 10.0 * next() - 5.0, 1e3 * next()];
                    eq.add_any(&x, y);
                }
                let prior: Vec<Rgb> = (0..d).map(|_| [next(), next(), next()]).collect();
                let (lambda, q) = ([0.0, 1.0, 0.37][case % 3], [0.0, 2.5][case % 2]);
                let (mut m, mut r) = (Vec::new(), Vec::new());
                let (mut fixed, mut any) = (Solution::new(d), Solution::new(d));
                eq.solve_toward(lambda, q, &prior, &mut m, &mut r, &mut fixed);
                any.dropped = eq.toward_any(lambda, q, &prior, &mut m, &mut r, &mut any);
                assert_eq!(fixed.dropped, any.dropped, "d {d} case {case}");
                for (a, b) in fixed.beta.iter().zip(&any.beta) {
                    for c in 0..3 {
                        assert_eq!(a[c].to_bits(), b[c].to_bits(), "d {d} case {case}");
                    }
                }
                // The free-intercept fit: its fixed path against toward_any + the mean.
                eq.solve(lambda, Intercept::Free, &mut m, &mut r, &mut fixed);
                any.dropped = eq.toward_any(lambda, 0.0, &[], &mut m, &mut r, &mut any);
                let intercept = eq.residual_mean(&any.beta);
                for c in 0..3 {
                    assert_eq!(fixed.intercept[c].to_bits(), intercept[c].to_bits());
                    for (a, b) in fixed.beta.iter().zip(&any.beta) {
                        assert_eq!(a[c].to_bits(), b[c].to_bits(), "d {d} case {case}");
                    }
                }
                // The pooled sums: absorbed by the fixed and the general path, then solved.
                let mut fixed_pool = PooledEquations::new(d);
                let mut any_pool = PooledEquations::new(d);
                for _ in 0..3 {
                    fixed_pool.absorb(&eq);
                    any_pool.absorb_fixed::<0>(&eq);
                }
                assert_eq!(fixed_pool, any_pool, "d {d} case {case}");
                // (With one sample per estimate the pool solves its `total` instead.)
                fixed_pool.solve(lambda, &mut m, &mut r, &mut fixed);
                any.dropped = if n > 1 {
                    any_pool.solve_any(lambda, &mut m, &mut r, &mut any)
                } else {
                    any_pool
                        .total
                        .toward_any(lambda, 0.0, &[], &mut m, &mut r, &mut any)
                };
                assert_eq!(fixed.dropped, any.dropped, "d {d} case {case}");
                for (a, b) in fixed.beta.iter().zip(&any.beta) {
                    for c in 0..3 {
                        assert_eq!(a[c].to_bits(), b[c].to_bits(), "d {d} case {case}");
                    }
                }
                // Reset empties every sum, as a fresh problem.
                eq.reset();
                assert_eq!(eq, NormalEquations::new(d));
            }
        }
    }

    /// One-regressor sums are held inline (a pixel's pool in one allocation) and give the
    /// same fits as the same sums on the heap; larger ones are on the heap.
    #[test]
    fn one_regressor_sums_are_inline_and_fit_as_on_the_heap() {
        assert!(matches!(NormalEquations::new(1).buf, Store::Inline(_)));
        assert!(matches!(PooledEquations::new(1).buf, Store::Inline(_)));
        assert!(matches!(
            PooledEquations::new(1).total.buf,
            Store::Inline(_)
        ));
        // Inline exactly at one regressor: the fused paths test the store alone.
        for d in [0, 2, 3, 4, 5, 8, 16] {
            assert!(
                matches!(NormalEquations::new(d).buf, Store::Heap(_)),
                "d {d}"
            );
            assert!(
                matches!(PooledEquations::new(d).buf, Store::Heap(_)),
                "d {d}"
            );
        }
        let heap = |mut eq: NormalEquations| {
            eq.buf = Store::Heap(eq.buf.to_vec());
            eq
        };
        let (mut inline, mut on_heap) = (NormalEquations::new(1), heap(NormalEquations::new(1)));
        let (mut pool_inline, mut pool_heap) = (PooledEquations::new(1), PooledEquations::new(1));
        pool_heap.buf = Store::Heap(pool_heap.buf.to_vec());
        pool_heap.total = heap(pool_heap.total.clone());
        let (mut m, mut r) = (Vec::new(), Vec::new());
        let (mut a, mut b) = (Solution::new(1), Solution::new(1));
        for e in 0..5 {
            for i in 0..=e {
                let x = [0.5 + 0.3 * f64::from(i) - 0.1 * f64::from(e)];
                let y = [
                    f64::from(i * i),
                    2.0 - f64::from(e),
                    0.25 * f64::from(i + e),
                ];
                inline.add_any(&x, y);
                on_heap.add_any(&x, y);
            }
            pool_inline.absorb(&inline);
            pool_heap.absorb(&on_heap);
            inline.solve(1.0, Intercept::Free, &mut m, &mut r, &mut a);
            on_heap.solve(1.0, Intercept::Free, &mut m, &mut r, &mut b);
            assert_eq!(a, b, "estimate {e}");
            pool_inline.solve(0.5, &mut m, &mut r, &mut a);
            pool_heap.solve(0.5, &mut m, &mut r, &mut b);
            assert_eq!(a, b, "pool after estimate {e}");
            assert_eq!(*pool_inline.buf, *pool_heap.buf);
            assert!(e == 0 || a.beta[0][0] != 0.0, "a real fit");
            inline.reset();
            on_heap.reset();
        }
    }

    /// The one-regressor paths (the sums added inline by `add_sample`, the fused
    /// free-intercept fit, control-variate estimate and pool absorb) give the general
    /// paths' sums and solution to the bit, on
    /// awkward values: huge, tiny, zero and overflowing controls and targets, a constant
    /// control (its column dropped), one sample, null samples, λ of ±0, 1 and 5e-324.
    #[test]
    fn one_regressor_paths_equal_the_general_ones_bit_for_bit() {
        let values: [f64; 8] = [0.7, 0.0, 1e160, 1e-170, 3.5e200, 2.0, 1.25, 1e-310];
        let alphas = [0.5, 0.5];
        let (mut m, mut r) = (Vec::new(), Vec::new());
        let mut cases = [0, 0];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        // (−0 is a valid λ: `check_ocv` takes any λ ≥ 0.)
        for lambda in [0.0, -0.0, 1.0, 5e-324] {
            for start in 0..values.len() {
                for n in 1..=4 {
                    let (mut fused, mut general) =
                        (NormalEquations::new(1), NormalEquations::new(1));
                    let mut unsquared = NormalEquations::new(1);
                    for i in 0..n {
                        let v = |k: usize| values[(start + k * i + k) % values.len()];
                        // Every other case, one control value for every sample; every
                        // fourth, values nearly equal (centred sums of rounding size).
                        let p0 = match start % 4 {
                            0 | 2 => values[start],
                            1 => 1.0 + 1e-6 * (i % 2) as f64,
                            _ => v(1),
                        };
                        let pdfs = [p0, 1.0];
                        let null = i == 2 && start % 3 == 0;
                        let inv_p_alpha = if null {
                            0.0
                        } else {
                            1.0 / (0.5 * pdfs[0] + 0.5)
                        };
                        let s = Prepared {
                            f: if null { [0.0; 3] } else { [v(2), -v(3), 0.5] },
                            g: [0.0; 3],
                            technique: i % 2,
                            index: 0,
                            pdfs: &pdfs,
                            null,
                            inv_p_alpha,
                        };
                        let mut row = [f64::NAN];
                        fused.add_sample::<true, true>(&s, &[0], &alphas, &mut row);
                        unsquared.add_sample::<false, false>(&s, &[0], &alphas, &mut [0.0]);
                        let mut x = [0.0];
                        s.controls(&[0], &alphas, &mut x);
                        assert_eq!(row[0].to_bits(), x[0].to_bits(), "the kept row");
                        general.add_any(&x, s.y());
                    }
                    let bits = |eq: &NormalEquations| {
                        let mut b: Vec<u64> = eq.buf.iter().map(|v| v.to_bits()).collect();
                        b.extend(eq.sy.iter().chain(&eq.syy).map(|v| v.to_bits()));
                        b.push(eq.n.to_bits());
                        b
                    };
                    assert_eq!(
                        bits(&fused),
                        bits(&general),
                        "λ {lambda} start {start} n {n}"
                    );
                    assert_eq!(unsquared.syy, [0.0; 3]);
                    assert_eq!(*unsquared.buf, *fused.buf);
                    let mut fit = Solution::new(1);
                    fused.solve(lambda, Intercept::Free, &mut m, &mut r, &mut fit);
                    let mut any = Solution::new(1);
                    any.dropped = general.toward_any(lambda, 0.0, &[], &mut m, &mut r, &mut any);
                    any.intercept = general.residual_mean(&any.beta);
                    let case = format!("λ {lambda} start {start} n {n}: {fit:?} {any:?}");
                    assert_eq!(fit.dropped, any.dropped, "{case}");
                    for c in 0..3 {
                        assert!(same(fit.intercept[c], any.intercept[c]), "{case}");
                        assert!(same(fit.beta[0][c], any.beta[0][c]), "{case}");
                    }
                    // `ocv`'s one-pass estimate: this solution, `b_0 + b_1`, and the sums
                    // reset (into a solution holding garbage).
                    let mut once = fused.clone();
                    let mut one_fit = Solution::new(1);
                    one_fit.intercept = [f64::NAN; 3];
                    one_fit.beta[0] = [f64::NAN; 3];
                    one_fit.dropped = 7;
                    let v = once.free_estimate_one(lambda, &mut one_fit);
                    let v = v.unwrap_or_else(|| panic!("{case}: not fused"));
                    assert_eq!(one_fit.dropped, fit.dropped, "{case}");
                    for c in 0..3 {
                        assert!(same(one_fit.intercept[c], fit.intercept[c]), "{case}");
                        assert!(same(one_fit.beta[0][c], fit.beta[0][c]), "{case}");
                        assert!(same(v[c], fit.intercept[c] + fit.beta[0][c]), "{case}");
                    }
                    assert_eq!(bits(&once), bits(&NormalEquations::new(1)), "{case}");
                    // The control-variate estimate with these slopes, and the sums a
                    // pool absorbs, against the general paths.
                    let mut cv = general.residual_mean(&any.beta);
                    for c in 0..3 {
                        cv[c] += any.beta[0][c];
                    }
                    let estimate = fused.cv_estimate(&fit.beta);
                    let (mut one, mut sized) = (PooledEquations::new(1), PooledEquations::new(1));
                    for _ in 0..2 {
                        one.absorb(&fused);
                        sized.absorb_fixed::<0>(&general);
                    }
                    let pool_bits = |p: &PooledEquations| {
                        let mut b: Vec<u64> =
                            p.buf.iter().chain(&p.gyy).map(|v| v.to_bits()).collect();
                        b.extend([p.within.to_bits(), p.estimates]);
                        b.extend(bits(&p.total));
                        b
                    };
                    assert_eq!(pool_bits(&one), pool_bits(&sized), "{case}");
                    for c in 0..3 {
                        assert!(same(estimate[c], cv[c]), "{case}");
                    }
                    cases[usize::from(fit.dropped == 1)] +=
                        usize::from(fit.dropped == 1 || fit.beta[0][0] != 0.0);
                }
            }
        }
        assert!(
            cases[0] > 20 && cases[1] > 20,
            "real fits and dropped columns: {cases:?}"
        );
    }

    /// `ocv`'s one-pass estimate declines what it does not fuse: no samples, more than
    /// one regressor, sums on the heap; and leaves them as they were.
    #[test]
    fn the_free_one_regressor_estimate_declines_other_problems() {
        let mut sol = Solution::new(1);
        let mut empty = NormalEquations::new(1);
        assert_eq!(empty.free_estimate_one(1.0, &mut sol), None);
        let mut two = NormalEquations::new(2);
        two.add_any(&[0.5, 1.5], [1.0, 2.0, 3.0]);
        let before = two.clone();
        let mut sol2 = Solution::new(2);
        assert_eq!(two.free_estimate_one(1.0, &mut sol2), None);
        assert_eq!(two.n, before.n);
        assert_eq!(*two.buf, *before.buf);
        let mut heap = NormalEquations {
            buf: Store::Heap(vec![0.0; 5]),
            ..NormalEquations::new(1)
        };
        heap.add_any(&[0.5], [1.0, 2.0, 3.0]);
        assert_eq!(heap.free_estimate_one(1.0, &mut sol), None);
        assert_eq!(heap.n, 1.0);
    }

    /// `ocv-carry`'s one-pass estimate of one regressor against the calls it fuses
    /// (`solve`, `cv_estimate`, `absorb`, `reset`), bit for bit, over runs of estimates
    /// that start with one sample each (the slopes from the sums of every sample) and then
    /// have several (the within-estimate sums), with estimates of no samples, constant
    /// and overflowing controls and the λ of the test above.
    #[test]
    fn carry_one_equals_the_calls_it_fuses_bit_for_bit() {
        let values: [f64; 8] = [0.7, 0.0, 1e160, 1e-170, 3.5e200, 2.0, 1.25, 1e-310];
        let alphas = [0.5, 0.5];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        let (mut scratch, mut rhs) = (Vec::new(), Vec::new());
        let (mut fits, mut dropped) = (0, 0);
        for lambda in [0.0, -0.0, 1.0, 5e-324] {
            for start in 0..values.len() {
                let (mut fused_pool, mut pool) = (PooledEquations::new(1), PooledEquations::new(1));
                let (mut fused_eq, mut eq) = (NormalEquations::new(1), NormalEquations::new(1));
                let (mut fused_sol, mut sol) = (Solution::new(1), Solution::new(1));
                for (e, n) in [1usize, 1, 0, 1, 2, 3, 1, 4, 2].into_iter().enumerate() {
                    for i in 0..n {
                        let v = |k: usize| values[(start + k * i + k + e) % values.len()];
                        let p0 = if start % 3 == 0 { values[start] } else { v(1) };
                        let pdfs = [p0, 1.0];
                        let s = Prepared {
                            f: [v(2), -v(3), 0.5],
                            g: [0.0; 3],
                            technique: i % 2,
                            index: 0,
                            pdfs: &pdfs,
                            null: false,
                            inv_p_alpha: 1.0 / (0.5 * pdfs[0] + 0.5),
                        };
                        fused_eq.add_sample::<false, true>(&s, &[0], &alphas, &mut [0.0]);
                        eq.add_sample::<false, true>(&s, &[0], &alphas, &mut [0.0]);
                    }
                    let fused = fused_pool.carry_one(&mut fused_eq, lambda, &mut fused_sol);
                    pool.solve(lambda, &mut scratch, &mut rhs, &mut sol);
                    let plain = eq.cv_estimate(&sol.beta);
                    pool.absorb(&eq);
                    eq.reset();
                    let case =
                        format!("λ {lambda} start {start} estimate {e}: {fused:?} {plain:?}");
                    let Some(fused) = fused else {
                        panic!("{case}: not taken");
                    };
                    for c in 0..3 {
                        assert!(same(fused[c], plain[c]), "{case}");
                        assert!(same(fused_sol.beta[0][c], sol.beta[0][c]), "{case}");
                    }
                    assert_eq!(fused_sol.dropped, sol.dropped, "{case}");
                    // (Debug prints every f64 exactly, and NaN as NaN.)
                    assert_eq!(format!("{fused_pool:?}"), format!("{pool:?}"), "{case}");
                    assert_eq!(format!("{fused_eq:?}"), format!("{eq:?}"), "{case}");
                    fits += usize::from(sol.beta[0][0] != 0.0);
                    dropped += sol.dropped;
                }
            }
        }
        assert!(
            fits > 20 && dropped > 5,
            "real fits and dropped columns: {fits} {dropped}"
        );
        // Any other problem is left to the general path.
        let (mut p, mut q) = (PooledEquations::new(2), NormalEquations::new(2));
        assert_eq!(p.carry_one(&mut q, 1.0, &mut Solution::new(2)), None);
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn inverts_spd_and_measures_ridge_scatter() {
        let m0 = [4.0, 2.0, 0.0, 2.0, 3.0, 1.0, 0.0, 1.0, 2.0];
        let mut m = [0.0; 256];
        m[..9].copy_from_slice(&m0);
        let inv = invert_spd(&mut m, 3).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| m0[i * 3 + k] * inv[k * 3 + j]).sum();
                assert!(close(v, if i == j { 1.0 } else { 0.0 }), "{i} {j} {v}");
            }
        }
        // One regressor: A = 1/(G + λ), by hand.
        let mut eq = NormalEquations::new(1);
        let rows = [(0.2, 1.0), (0.9, 2.5), (1.4, 2.0), (0.5, 0.7)];
        for (x, y) in rows {
            eq.add_any(&[x], [y, 2.0 * y, 0.0]);
        }
        let n = rows.len() as f64;
        let mx = rows.iter().map(|r| r.0).sum::<f64>() / n;
        let my = rows.iter().map(|r| r.1).sum::<f64>() / n;
        let g: f64 = rows.iter().map(|r| (r.0 - mx).powi(2)).sum();
        let gy: f64 = rows.iter().map(|r| (r.0 - mx) * (r.1 - my)).sum();
        let (lambda, prior) = (0.5, 0.3);
        let (dev2, noise, signal) = eq.ridge_scatter(lambda, &[[prior, prior, prior]]).unwrap();
        let a = 1.0 / (g + lambda);
        let want_dev2 = [gy, 2.0 * gy, 0.0]
            .iter()
            .map(|gyc| (a * (gyc - g * prior)).powi(2))
            .sum::<f64>();
        assert!(close(dev2, want_dev2), "{dev2} {want_dev2}");
        assert!(close(noise, a * g * a));
        assert!(close(signal, (a * g).powi(2)));
    }

    #[test]
    fn solves_spd_system() {
        // M = [[4,2,0],[2,3,1],[0,1,2]], x = [1,-2,3] per channel scaled.
        let m0 = [4.0, 2.0, 0.0, 2.0, 3.0, 1.0, 0.0, 1.0, 2.0];
        let xs = [[1.0, 2.0, -1.0], [-2.0, 0.5, 0.0], [3.0, 1.0, 4.0]];
        let mut b = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for c in 0..3 {
                    b[i][c] += m0[i * 3 + j] * xs[j][c];
                }
            }
        }
        let mut m = m0;
        let mut x = [[0.0; 3]; 3];
        assert_eq!(solve_psd(&mut m, 3, &b, &[4.0, 3.0, 2.0], &mut x), 0);
        for j in 0..3 {
            for c in 0..3 {
                assert!(close(x[j][c], xs[j][c]), "{x:?}");
            }
        }
    }

    #[test]
    fn drops_dependent_and_zero_columns() {
        // Column 1 = 2 × column 0, column 2 all zero.
        let mut eq = NormalEquations::new(3);
        for i in 0..10 {
            let t = i as f64 * 0.1;
            eq.add_any(&[t, 2.0 * t, 0.0], [1.0 + 3.0 * t, 0.0, -t]);
        }
        let mut sol = Solution::new(3);
        eq.solve(
            0.0,
            Intercept::Free,
            &mut Vec::new(),
            &mut Vec::new(),
            &mut sol,
        );
        assert_eq!(sol.dropped, 2);
        assert!(
            close(sol.intercept[0], 1.0) && close(sol.beta[0][0], 3.0),
            "{sol:?}"
        );
        assert!(close(sol.beta[0][2], -1.0) && sol.beta[1] == [0.0; 3] && sol.beta[2] == [0.0; 3]);
    }

    #[test]
    fn free_intercept_matches_penalised_at_zero_lambda() {
        let mut eq = NormalEquations::new(2);
        let mut s = 7u64;
        for _ in 0..50 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            let a = (s >> 40) as f64 / (1u64 << 24) as f64;
            let b = (s >> 16 & 0xffff) as f64 / 65536.0;
            eq.add_any(&[a, b], [2.0 + a - 3.0 * b + 0.1 * a * b, a * a, b]);
        }
        let (mut s1, mut s2) = (Solution::new(2), Solution::new(2));
        let (mut m, mut r) = (Vec::new(), Vec::new());
        eq.solve(0.0, Intercept::Free, &mut m, &mut r, &mut s1);
        eq.solve(0.0, Intercept::Penalised, &mut m, &mut r, &mut s2);
        for c in 0..3 {
            assert!(close(s1.intercept[c], s2.intercept[c]));
            for k in 0..2 {
                assert!(close(s1.beta[k][c], s2.beta[k][c]));
            }
        }
        // A ridge shrinks the coefficients.
        eq.solve(10.0, Intercept::Free, &mut m, &mut r, &mut s2);
        assert!(s2.beta[1][0].abs() < s1.beta[1][0].abs());
    }

    #[test]
    fn fixed_size_rows_match_the_generic_path() {
        let mut state = 99u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for d in 0..=5 {
            let (mut fixed, mut generic) = (NormalEquations::new(d), NormalEquations::new(d));
            for _ in 0..20 {
                let x: Vec<f64> = (0..d).map(|_| next()).collect();
                let y = [next(), next(), -next()];
                match d {
                    0 => fixed.add_fixed::<0, true>(&x, y),
                    1 => fixed.add_fixed::<1, true>(&x, y),
                    2 => fixed.add_fixed::<2, true>(&x, y),
                    3 => fixed.add_fixed::<3, true>(&x, y),
                    4 => fixed.add_fixed::<4, true>(&x, y),
                    _ => fixed.add_fixed::<5, true>(&x, y),
                }
                generic.add_any(&x, y);
            }
            assert_eq!(fixed.n, generic.n);
            assert_eq!(fixed.sy, generic.sy);
            let ((fx, fxx, fxy), (gx, gxx, gxy)) = (fixed.parts::<0>(), generic.parts::<0>());
            assert_eq!(fx, gx, "d = {d}");
            assert_eq!(fxy, gxy, "d = {d}");
            for k in 0..d {
                assert_eq!(fxx[k * d + k..(k + 1) * d], gxx[k * d + k..(k + 1) * d]);
            }
        }
    }

    #[test]
    fn non_finite_matrix_does_not_produce_nan() {
        let mut m = [f64::NAN, 0.0, 0.0, 1.0];
        let mut x = [[0.0; 3]; 2];
        let dropped = solve_psd(&mut m, 2, &[[1.0; 3], [2.0; 3]], &[f64::NAN, 1.0], &mut x);
        assert_eq!(dropped, 1);
        assert_eq!(x, [[0.0; 3], [2.0; 3]]);
    }
}
