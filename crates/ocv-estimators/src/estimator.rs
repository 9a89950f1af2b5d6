//! The one interface to every estimator: build from a kind and a layout, add samples,
//! finish. Enum dispatch keeps the per-sample path free of virtual calls.

use crate::core::{Estimate, EstimatorKind, Fit};
use crate::registry::State;
use crate::sample::{finite_or_zero, Prepared};
use crate::{EstimatorError, MixtureLayout, Rgb, Sample};

/// An estimator for one mixture layout, reusable for any number of estimates.
///
/// Add exactly `n_j` samples of every component `j` (in any order), then call
/// [`finish`](Self::finish); the estimator is then ready for the next estimate. Building
/// one allocates; adding samples and finishing do not.
#[derive(Debug, Clone)]
pub struct Estimator {
    kind: EstimatorKind,
    layout: MixtureLayout,
    state: State,
    seen: Vec<usize>,
    invalid: u32,
    null: u32,
    error: Option<EstimatorError>,
}

impl Estimator {
    /// An estimator of `kind` for samples laid out as `layout`.
    pub fn new(kind: EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError> {
        let m = layout.components();
        if layout.is_random() && !kind.info().random_draws {
            return Err(EstimatorError::NeedsDeterministicMixture {
                estimator: kind.name(),
                samples: layout.samples(),
                components: layout.active().count(),
            });
        }
        let state = State::build(&kind, layout)?;
        Ok(Self {
            kind,
            layout: layout.clone(),
            state,
            seen: vec![0; m],
            invalid: 0,
            null: 0,
            error: None,
        })
    }

    /// The estimator's kind.
    pub fn kind(&self) -> &EstimatorKind {
        &self.kind
    }

    /// The layout the samples must follow.
    pub fn layout(&self) -> &MixtureLayout {
        &self.layout
    }

    /// Adds one sample. A malformed sample (technique out of range, wrong number of
    /// densities) is not added; [`finish`](Self::finish) then reports it.
    #[inline]
    pub fn add(&mut self, s: &Sample<'_>) {
        let m = self.layout.components();
        let t = s.technique;
        if t >= m {
            self.error
                .get_or_insert(EstimatorError::TechniqueOutOfRange {
                    technique: t,
                    components: m,
                });
            return;
        }
        if s.pdfs.len() != m {
            self.error.get_or_insert(EstimatorError::WrongPdfCount {
                expected: m,
                got: s.pdfs.len(),
            });
            return;
        }
        let index = self.seen[t];
        self.seen[t] += 1;
        let (mut f, f_ok) = finite_or_zero(s.f);
        let (mut g, g_ok) = finite_or_zero(s.g);
        let mut valid = f_ok && g_ok;
        let mut p_alpha = 0.0;
        let mut densities_ok = true;
        for (p, a) in s.pdfs.iter().zip(self.layout.alphas()) {
            densities_ok &= p.is_finite() && *p >= 0.0;
            p_alpha += a * p;
        }
        let inv_p_alpha = 1.0 / p_alpha;
        let mut null = false;
        if !densities_ok || !inv_p_alpha.is_finite() {
            valid = false;
            null = true;
        } else if s.pdfs[t] <= 0.0 {
            null = true;
            self.null += 1;
        }
        if !valid {
            self.invalid += 1;
        }
        if null {
            f = [0.0; 3];
            g = [0.0; 3];
        }
        let prepared = Prepared {
            f,
            g,
            technique: t,
            index,
            pdfs: s.pdfs,
            null,
            inv_p_alpha: if null { 0.0 } else { inv_p_alpha },
        };
        self.state.add(&prepared);
    }

    /// The estimate from the samples added since the last `finish`, which must follow the
    /// layout's counts. Resets the estimator for the next estimate (also on error).
    pub fn finish(&mut self) -> Result<Estimate, EstimatorError> {
        let mismatch = self.count_mismatch();
        let value = self.state.finish(&self.layout);
        self.finished(value, mismatch)
    }

    /// [`Self::finish`] fitted on `pool`: what [`Self::swap_pool`]`(pool)`, `finish`,
    /// `swap_pool(pool)` give, in one call (a renderer keeping a pool per pixel calls it
    /// once per estimate; the samples never read the pool, only the estimate does).
    #[inline]
    pub fn finish_with_pool(
        &mut self,
        pool: &mut crate::pooled::Pool,
    ) -> Result<Estimate, EstimatorError> {
        let mismatch = self.count_mismatch();
        let value = self.state.finish_with_pool(&self.layout, pool);
        self.finished(value, mismatch)
    }

    /// The error of samples added against the layout's counts, if any.
    fn count_mismatch(&self) -> Option<EstimatorError> {
        if self.layout.is_random() {
            // Random components: only the total is fixed.
            let got: usize = self.seen.iter().sum();
            (got != self.layout.samples()).then(|| EstimatorError::SampleCountMismatch {
                expected: self.layout.samples(),
                got,
            })
        } else {
            self.seen
                .iter()
                .zip(self.layout.counts())
                .enumerate()
                .find(|(_, (got, expected))| got != expected)
                .map(
                    |(technique, (&got, &expected))| EstimatorError::CountMismatch {
                        technique,
                        expected,
                        got,
                    },
                )
        }
    }

    /// The end of [`Self::finish`]: the estimate of `value`, or the first error, and the
    /// counts reset.
    fn finished(
        &mut self,
        value: Rgb,
        mismatch: Option<EstimatorError>,
    ) -> Result<Estimate, EstimatorError> {
        let estimate = Estimate {
            value,
            invalid: self.invalid,
            null: self.null,
        };
        self.seen.fill(0);
        self.invalid = 0;
        self.null = 0;
        if let Some(e) = self.error.take().or(mismatch) {
            return Err(e);
        }
        Ok(estimate)
    }

    /// Sets the known integral `G` of the correlated function for the next estimate
    /// (correlated sampling only; `g` may change from one estimate to the next, e.g. with
    /// the shading point). Ignored by the other estimators.
    pub fn set_control_integral(&mut self, integral: Rgb) {
        self.state.set_control_integral(integral);
    }

    /// Exchanges the pool the next estimates fit on with `pool` (pooled estimators, e.g.
    /// `ocv-carry`; a renderer with a pool per pixel calls [`Self::finish_with_pool`]
    /// instead, which swaps it in and out around the estimate). A pool of another size is
    /// emptied first. Other estimators ignore it.
    #[inline]
    pub fn swap_pool(&mut self, pool: &mut crate::pooled::Pool) {
        self.state.swap_pool(pool);
    }

    /// Empties the pool of a pooled estimator (its next estimate starts as balance MIS).
    pub fn reset_pool(&mut self) {
        self.state.reset_pool();
    }

    /// The last estimate's control deviations `1 − x̄_k`, one per regressor, for a
    /// [deferred](crate::EstimatorInfo::deferred) estimator (`ocv-pixel`); empty for the
    /// others. Its final value is
    /// [`apply_slopes`](crate::pooled::apply_slopes)`(value, controls, pool_slopes)`.
    pub fn controls(&self) -> &[f64] {
        self.state.controls()
    }

    /// The slopes fitted on the current pool (pooled estimators; empty for the others):
    /// for a deferred estimator, call it once the pool holds every estimate they apply to.
    pub fn pool_slopes(&mut self) -> &[Rgb] {
        self.state.pool_slopes()
    }

    /// The fitted coefficients of the last estimate (OCV, cross-fitted OCV, optimal MIS,
    /// correlated sampling); `None` for the estimators that fit nothing.
    pub fn fit(&self) -> Option<Fit<'_>> {
        self.state.fit()
    }

    /// Convenience: one estimate from a whole batch of samples.
    pub fn estimate<'a>(
        &mut self,
        samples: impl IntoIterator<Item = Sample<'a>>,
    ) -> Result<Estimate, EstimatorError> {
        for s in samples {
            self.add(&s);
        }
        self.finish()
    }
}
