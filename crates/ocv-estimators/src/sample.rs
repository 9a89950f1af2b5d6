//! One sample of a deterministic mixture, and the rule for damaged samples.
//!
//! A sample is what a renderer knows after drawing a point `x` with technique `t`: the
//! integrand `f(x)` (RGB), `t`, and the density `p_j(x)` of *every* component `j` at `x`
//! (OCV needs them all, also where `f(x) = 0`). Correlated sampling also reads `g(x)`, the
//! value of its correlated function.
//!
//! # Damaged and failed samples
//! Samples are checked as they arrive; nothing a caller passes can make an estimate NaN.
//! - `f` (or `g`) with a NaN or infinite channel: that value is replaced by zero, the
//!   densities are kept, and the sample is counted in [`Estimate::invalid`](crate::Estimate).
//! - A density that is NaN, infinite or negative: the sample becomes a *null sample*
//!   (below) and is counted in `invalid`.
//! - The density of the sample's own technique is zero, `p_t(x) = 0`: the draw failed
//!   (e.g. a BSDF sample that left the hemisphere). The sample becomes a null sample and is
//!   counted in [`Estimate::null`](crate::Estimate).
//!
//! A null sample still counts as one of the `N` draws. It contributes zero to every sum
//! except the control of its own technique, whose weight `w_t` is set to `1/α_t`: a sampler
//! that fails with probability `d` is a density of mass `1 − d` plus a point mass `d` at a
//! "null point", where `p_t/p_α = d/(α_t d) = 1/α_t` and every complete component has density
//! zero. With this rule every control `w_j` keeps expectation exactly 1, so OCV stays
//! consistent (and cross-fitted OCV unbiased) even when a BSDF sampler's density integrates
//! to less than one.

use crate::Rgb;

/// One sample: value, the technique that drew it, and every component's density there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<'a> {
    /// The integrand `f(x)`, one value per colour channel.
    pub f: Rgb,
    /// Index of the component that drew `x`.
    pub technique: usize,
    /// `p_j(x)` for every component `j` of the mixture (length `m`), in the same measure.
    pub pdfs: &'a [f64],
    /// The correlated function `g(x)` (only [`EstimatorKind::Correlated`](crate::EstimatorKind)
    /// reads it; zero otherwise).
    pub g: Rgb,
}

impl<'a> Sample<'a> {
    /// A sample with value `f`, drawn by `technique`, with densities `pdfs`.
    #[inline]
    pub fn new(f: Rgb, technique: usize, pdfs: &'a [f64]) -> Self {
        Self {
            f,
            technique,
            pdfs,
            g: [0.0; 3],
        }
    }

    /// The same sample carrying the correlated function's value `g(x)`.
    #[inline]
    pub fn with_control(mut self, g: Rgb) -> Self {
        self.g = g;
        self
    }
}

/// A checked sample as the accumulators see it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prepared<'a> {
    /// Sanitised integrand (zero for a null sample).
    pub f: Rgb,
    /// Sanitised correlated function (zero for a null sample).
    pub g: Rgb,
    pub technique: usize,
    /// Index of this sample among those of its technique, in arrival order.
    pub index: usize,
    /// The densities (only meaningful when `!null`).
    pub pdfs: &'a [f64],
    /// A failed or damaged draw (see the module docs).
    pub null: bool,
    /// `1 / p_α(x)`, zero for a null sample.
    pub inv_p_alpha: f64,
}

/// Zero if any channel is not finite.
#[inline]
pub(crate) fn finite_or_zero(v: Rgb) -> (Rgb, bool) {
    if v[0].is_finite() && v[1].is_finite() && v[2].is_finite() {
        (v, true)
    } else {
        ([0.0; 3], false)
    }
}

impl Prepared<'_> {
    /// Writes the control weights `w_j = p_j(x) / p_α(x)` of the components in `columns` to
    /// `out` (null samples: `1/α_t` for their own technique, zero elsewhere).
    #[inline]
    pub(crate) fn controls(&self, columns: &[usize], alphas: &[f64], out: &mut [f64]) {
        for (o, &j) in out.iter_mut().zip(columns) {
            *o = self.control(j, alphas);
        }
    }

    /// The control weight `w_j` of component `j` alone (see [`controls`](Self::controls)).
    #[inline(always)]
    pub(crate) fn control(&self, j: usize, alphas: &[f64]) -> f64 {
        if self.null {
            if j == self.technique {
                1.0 / alphas[j]
            } else {
                0.0
            }
        } else {
            self.pdfs[j] * self.inv_p_alpha
        }
    }

    /// [`controls`](Self::controls) into a fixed-size row (`D == columns.len()`).
    #[inline(always)]
    pub(crate) fn controls_fixed<const D: usize>(
        &self,
        columns: &[usize],
        alphas: &[f64],
    ) -> [f64; D] {
        let mut row = [0.0; D];
        let Some(columns) = columns.first_chunk::<D>() else {
            return row;
        };
        for k in 0..D {
            row[k] = self.control(columns[k], alphas);
        }
        row
    }

    /// `y = f(x) / p_α(x)` (zero for a null sample).
    #[inline]
    pub(crate) fn y(&self) -> Rgb {
        let i = self.inv_p_alpha;
        [self.f[0] * i, self.f[1] * i, self.f[2] * i]
    }
}
