//! The one interface to every estimator: build from a kind and a layout, add samples,
//! finish. Enum dispatch keeps the per-sample path free of virtual calls.

use crate::balance::Balance;
use crate::correlated::Correlated;
use crate::crossfit::CrossFit;
use crate::ocv::Ocv;
use crate::omis::OptimalMis;
use crate::power::Power;
use crate::sample::{finite_or_zero, Prepared};
use crate::single::SingleTechnique;
use crate::{EstimatorError, MixtureLayout, Rgb, Sample};

/// Options of the OCV fit (paper §3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcvOptions {
    /// Ridge penalty λ ≥ 0 on the control coefficients (the paper's λ = 1).
    pub lambda: f64,
    /// Penalise the intercept too, as the paper literally writes (λI over all of b). This
    /// shrinks the estimate towards zero; off by default, kept for ablation.
    pub penalise_intercept: bool,
}

impl Default for OcvOptions {
    fn default() -> Self {
        Self {
            lambda: 1.0,
            penalise_intercept: false,
        }
    }
}

/// Which estimator to combine the samples of a mixture with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EstimatorKind {
    /// Importance sampling with one technique only ([`single`](crate::single)).
    Single {
        /// The technique whose samples are used.
        technique: usize,
    },
    /// Balance-heuristic MIS = the DMS estimator ([`balance`](crate::balance)).
    Balance,
    /// Power-heuristic (β = 2) multi-sample MIS ([`power`](crate::power)).
    Power,
    /// The optimizing control variate estimator ([`ocv`](crate::ocv)).
    Ocv(OcvOptions),
    /// OCV made unbiased by two-fold cross-fitting ([`crossfit`](crate::crossfit)).
    OcvCrossFit(OcvOptions),
    /// Optimal MIS of Kondapaneni et al. 2019 ([`omis`](crate::omis)).
    OptimalMis,
    /// Correlated sampling of Szécsi et al. 2004 ([`correlated`](crate::correlated)).
    Correlated {
        /// The single importance function.
        technique: usize,
        /// The known integral `G` of the correlated function `g`.
        integral: Rgb,
    },
}

impl EstimatorKind {
    /// OCV with the paper's defaults (λ = 1, unpenalised intercept).
    pub const OCV: Self = Self::Ocv(OcvOptions {
        lambda: 1.0,
        penalise_intercept: false,
    });

    /// Cross-fitted OCV with the paper's defaults.
    pub const OCV_UNBIASED: Self = Self::OcvCrossFit(OcvOptions {
        lambda: 1.0,
        penalise_intercept: false,
    });

    /// A short stable name (`single`, `mis`, `power`, `ocv`, `ocv-unbiased`, `omis`, `cs`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Single { .. } => "single",
            Self::Balance => "mis",
            Self::Power => "power",
            Self::Ocv(_) => "ocv",
            Self::OcvCrossFit(_) => "ocv-unbiased",
            Self::OptimalMis => "omis",
            Self::Correlated { .. } => "cs",
        }
    }

    /// True when the estimate's expectation is exactly the integral (for any N).
    pub fn is_unbiased(&self) -> bool {
        match self {
            // Cross-fitting applies only β fitted elsewhere (never b_0): unbiased for any
            // ridge option.
            Self::Single { .. } | Self::Balance | Self::Power | Self::OcvCrossFit(_) => true,
            Self::Ocv(_) | Self::OptimalMis | Self::Correlated { .. } => false,
        }
    }
}

/// The fitted coefficients of the last estimate, for diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit<'a> {
    /// The intercept `b_0` (OCV only).
    pub intercept: Option<Rgb>,
    /// One coefficient per entry of `components`, per colour channel: OCV's β, optimal
    /// MIS's α, correlated sampling's weight c (cross-fitted OCV: the mean of both halves).
    pub coefficients: &'a [Rgb],
    /// The component each coefficient belongs to.
    pub components: &'a [usize],
    /// Columns left out of the fit as linearly dependent (their coefficient is 0).
    pub dropped: usize,
}

/// One estimate and what happened to its samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The estimate of the integral, per colour channel.
    pub value: Rgb,
    /// Samples with a non-finite value or a non-finite/negative density (sanitised, see
    /// [`sample`](crate::sample)).
    pub invalid: u32,
    /// Failed draws (own density zero), treated as null samples.
    pub null: u32,
}

/// Per-sample dispatch to one accumulator.
pub(crate) trait Accumulator {
    /// Adds one checked sample.
    fn add(&mut self, s: &Prepared<'_>);
    /// The estimate from the samples added since the last call; resets the sums but keeps
    /// the fit for [`Accumulator::fit`].
    fn finish(&mut self, layout: &MixtureLayout) -> Rgb;
    /// Fitted coefficients of the last estimate.
    fn fit(&self) -> Option<Fit<'_>> {
        None
    }
}

// Estimators live long and are few (one per thread); boxing the large variant would only
// add an indirection to every sample.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum State {
    Single(SingleTechnique),
    Balance(Balance),
    Power(Power),
    Ocv(Ocv),
    CrossFit(CrossFit),
    OptimalMis(OptimalMis),
    Correlated(Correlated),
}

macro_rules! dispatch {
    ($state:expr, $acc:ident => $body:expr) => {
        match $state {
            State::Single($acc) => $body,
            State::Balance($acc) => $body,
            State::Power($acc) => $body,
            State::Ocv($acc) => $body,
            State::CrossFit($acc) => $body,
            State::OptimalMis($acc) => $body,
            State::Correlated($acc) => $body,
        }
    };
}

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
        let check_technique = |technique: usize| {
            if technique >= m {
                Err(EstimatorError::TechniqueOutOfRange {
                    technique,
                    components: m,
                })
            } else if layout.count(technique) == 0 {
                Err(EstimatorError::NoSamplesFor { technique })
            } else {
                Ok(())
            }
        };
        let check_ocv = |o: &OcvOptions| {
            if o.lambda.is_finite() && o.lambda >= 0.0 {
                Ok(())
            } else {
                Err(EstimatorError::InvalidParameter {
                    name: "lambda",
                    value: o.lambda,
                    hint: "the ridge penalty must be a finite number >= 0",
                })
            }
        };
        let state = match &kind {
            EstimatorKind::Single { technique } => {
                check_technique(*technique)?;
                State::Single(SingleTechnique::new(*technique))
            }
            EstimatorKind::Balance => State::Balance(Balance::default()),
            EstimatorKind::Power => State::Power(Power::new(layout)),
            EstimatorKind::Ocv(o) => {
                check_ocv(o)?;
                State::Ocv(Ocv::new(layout, o))
            }
            EstimatorKind::OcvCrossFit(o) => {
                check_ocv(o)?;
                if let Some(component) = layout.active().find(|j| layout.count(*j) < 2) {
                    return Err(EstimatorError::CrossFitNeedsTwo {
                        component,
                        count: layout.count(component),
                    });
                }
                State::CrossFit(CrossFit::new(layout, o))
            }
            EstimatorKind::OptimalMis => State::OptimalMis(OptimalMis::new(layout)),
            EstimatorKind::Correlated {
                technique,
                integral,
            } => {
                check_technique(*technique)?;
                if let Some(&value) = integral.iter().find(|v| !v.is_finite()) {
                    return Err(EstimatorError::InvalidParameter {
                        name: "integral",
                        value,
                        hint: "the correlated function's integral must be finite",
                    });
                }
                State::Correlated(Correlated::new(*technique, *integral))
            }
        };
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
        dispatch!(&mut self.state, acc => acc.add(&prepared));
    }

    /// The estimate from the samples added since the last `finish`, which must follow the
    /// layout's counts. Resets the estimator for the next estimate (also on error).
    pub fn finish(&mut self) -> Result<Estimate, EstimatorError> {
        let mismatch = self
            .seen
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
            );
        let value = dispatch!(&mut self.state, acc => acc.finish(&self.layout));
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
        if let State::Correlated(c) = &mut self.state {
            c.set_integral(integral);
        }
    }

    /// The fitted coefficients of the last estimate (OCV, cross-fitted OCV, optimal MIS,
    /// correlated sampling); `None` for the estimators that fit nothing.
    pub fn fit(&self) -> Option<Fit<'_>> {
        dispatch!(&self.state, acc => acc.fit())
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
