//! Types every estimator shares: the kinds with their options, the registry entry that
//! describes an estimator, the fitted coefficients, one estimate, and the crate-private
//! accumulator interface each estimator file implements. The estimator files depend on
//! this module only; [`registry`](crate::registry) lists them and
//! [`Estimator`](crate::Estimator) dispatches to them.

use crate::sample::Prepared;
use crate::{EstimatorError, MixtureLayout, Rgb};

/// What the registry says about one estimator: enough for a renderer, a command line, a
/// benchmark or a report to offer it without knowing it.
#[derive(Debug, Clone, Copy)]
pub struct EstimatorInfo {
    /// The one name every tool uses (`ocv`, `mis`, ...).
    pub name: &'static str,
    /// One line for help texts and reports.
    pub summary: &'static str,
    /// The estimate's expectation is exactly the integral, for any number of samples.
    pub unbiased: bool,
    /// Samples every component with a positive weight needs (cross-fitting: 2).
    pub min_per_component: usize,
    /// Which components it draws samples from.
    pub draws: Draws,
    /// It needs a correlated function `g` per sample ([`Sample::with_control`](crate::Sample::with_control))
    /// and its integral per estimate ([`Estimator::set_control_integral`](crate::Estimator::set_control_integral)).
    pub needs_control: bool,
    /// It fits across estimates on a [`Pool`](crate::pooled::Pool): a renderer gives it
    /// one pool per pixel ([`Estimator::swap_pool`](crate::Estimator::swap_pool)).
    pub pooled: bool,
    /// It works with a random mixture ([`MixtureLayout::random`](crate::MixtureLayout::random):
    /// fewer samples than components, each sample's component drawn at random).
    pub random_draws: bool,
    /// Its estimates are final only once the pool is complete (`ocv-pixel`): the value
    /// [`Estimator::finish`](crate::Estimator::finish) returns uses slopes 0 (balance
    /// MIS), and the caller adds [`apply_slopes`](crate::pooled::apply_slopes) of the
    /// estimate's [`Estimator::controls`](crate::Estimator::controls) with the pool's final
    /// [`Estimator::pool_slopes`](crate::Estimator::pool_slopes).
    pub deferred: bool,
    /// The renderer should adapt the mixture weights per pixel with an
    /// [`AlphaLearner`](crate::adaptive::AlphaLearner) (`mis-adapt`, `ocv-adapt`): the
    /// estimate itself is that of the estimator it wraps.
    pub adapts: bool,
    /// The coefficients [`Estimator::fit`](crate::Estimator::fit) reports, if any.
    pub fit: Option<FitNames>,
    /// The kind, from the options every estimator may read.
    pub kind: fn(&EstimatorOptions) -> EstimatorKind,
}

/// Entries are equal when their names are (a name is registered once).
impl PartialEq for EstimatorInfo {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl EstimatorInfo {
    /// The estimator's kind with `options`.
    pub fn make(&self, options: &EstimatorOptions) -> EstimatorKind {
        (self.kind)(options)
    }
}

/// Which components of a mixture an estimator uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Draws {
    /// Every component, with the caller's mixture weights.
    Mixture,
    /// One technique only ([`EstimatorOptions::technique`]): give it every sample.
    One,
}

/// How the fitted coefficients of an estimator are named (for diagnostics and AOVs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FitNames {
    /// Prefix of every coefficient's name (`ocv`, `omis`).
    pub prefix: &'static str,
    /// The fit has an intercept `b0` (reported first).
    pub intercept: bool,
    /// The coefficient's symbol (`beta`, `alpha`).
    pub symbol: &'static str,
    /// The last active component has a coefficient too (else it is dropped).
    pub last: bool,
}

/// The options an estimator may read when it is built from its registry name.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EstimatorOptions {
    /// The OCV fit.
    pub ocv: OcvOptions,
    /// The technique of the one-technique estimators (`single`, `cs`).
    pub technique: usize,
}

/// Options of the OCV fit (paper §3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcvOptions {
    /// Ridge penalty λ ≥ 0 on the control coefficients (the paper's λ = 1).
    pub lambda: f64,
    /// Penalise the intercept too, as the paper literally writes (λI over all of b). This
    /// shrinks the estimate towards zero; off by default, kept for ablation.
    pub penalise_intercept: bool,
    /// With `penalise_intercept`: the paper's *other* literal reading — the β of the
    /// penalised system (eq. 11) put into the control-variate estimate (eq. 7),
    /// `Σ_j β_j + mean(y − Σ_j β_j w_j)`, instead of summing the penalised `b_0` with
    /// the β's (eq. 10). Ignored without `penalise_intercept`.
    pub penalised_cv: bool,
}

impl Default for OcvOptions {
    fn default() -> Self {
        Self {
            lambda: 1.0,
            penalise_intercept: false,
            penalised_cv: false,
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
    /// OCV with slopes carried from earlier estimates ([`pooled`](crate::pooled)).
    OcvCarried(OcvOptions),
    /// OCV with slopes pooled over estimates, its own included ([`pooled`](crate::pooled)).
    OcvPooled(OcvOptions),
    /// OCV with its own slopes shrunk towards the carried ones ([`pooled`](crate::pooled)).
    OcvShrunk(OcvOptions),
    /// Balance MIS with adaptive weights ([`adaptive`](crate::adaptive)).
    BalanceAdaptive,
    /// Carried-coefficient OCV with adaptive weights ([`adaptive`](crate::adaptive)).
    OcvAdaptive(OcvOptions),
    /// OCV with slopes fitted on the whole pool, applied once it is complete
    /// ([`pooled`](crate::pooled)).
    OcvPixel(OcvOptions),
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
        penalised_cv: false,
    });

    /// Cross-fitted OCV with the paper's defaults.
    pub const OCV_UNBIASED: Self = Self::OcvCrossFit(OcvOptions {
        lambda: 1.0,
        penalise_intercept: false,
        penalised_cv: false,
    });

    /// The registry entry of this kind's estimator: its name, summary and properties.
    pub fn info(&self) -> &'static EstimatorInfo {
        crate::registry::info(self)
    }

    /// A short stable name (`single`, `mis`, `power`, `ocv`, `ocv-unbiased`, `omis`, `cs`),
    /// the one every tool uses.
    pub fn name(&self) -> &'static str {
        self.info().name
    }

    /// True when the estimate's expectation is exactly the integral (for any N).
    pub fn is_unbiased(&self) -> bool {
        self.info().unbiased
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
pub(crate) trait Accumulator: Sized {
    /// Its registry entry.
    const INFO: EstimatorInfo;
    /// Builds the accumulator for `kind` (always this accumulator's variant) and `layout`,
    /// checking the kind's parameters.
    fn build(kind: &EstimatorKind, layout: &MixtureLayout) -> Result<Self, EstimatorError>;
    /// Adds one checked sample.
    fn add(&mut self, s: &Prepared<'_>);
    /// The estimate from the samples added since the last call; resets the sums but keeps
    /// the fit for [`Accumulator::fit`].
    fn finish(&mut self, layout: &MixtureLayout) -> Rgb;
    /// Fitted coefficients of the last estimate.
    fn fit(&self) -> Option<Fit<'_>> {
        None
    }
    /// The known integral of the correlated function for the next estimate (estimators
    /// that [`EstimatorInfo::needs_control`]; the others ignore it).
    fn set_control_integral(&mut self, _integral: Rgb) {}
    /// Exchanges the pool the next estimates fit on with `pool` (pooled estimators; the
    /// others ignore it).
    fn swap_pool(&mut self, _pool: &mut crate::pooled::Pool) {}
    /// Empties the pool (pooled estimators).
    fn reset_pool(&mut self) {}
    /// The last estimate's control deviations `1 − x̄_k` (deferred estimators; empty for
    /// the others).
    fn controls(&self) -> &[f64] {
        &[]
    }
    /// The slopes of the current pool (pooled estimators; empty for the others).
    fn pool_slopes(&mut self) -> &[Rgb] {
        &[]
    }
}

/// `technique` exists and draws samples in `layout`.
pub(crate) fn check_technique(
    technique: usize,
    layout: &MixtureLayout,
) -> Result<(), EstimatorError> {
    let m = layout.components();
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
}

/// The OCV options are usable.
pub(crate) fn check_ocv(o: &OcvOptions) -> Result<(), EstimatorError> {
    if o.lambda.is_finite() && o.lambda >= 0.0 {
        Ok(())
    } else {
        Err(EstimatorError::InvalidParameter {
            name: "lambda",
            value: o.lambda,
            hint: "the ridge penalty must be a finite number >= 0",
        })
    }
}

/// An accumulator was built for another estimator's kind (a registry bug, never user input).
pub(crate) fn wrong_kind() -> EstimatorError {
    EstimatorError::InvalidParameter {
        name: "kind",
        value: f64::NAN,
        hint: "the estimator registry paired this kind with another estimator's accumulator",
    }
}
