//! Error types of the estimator library.

use thiserror::Error;

/// Why a [`MixtureLayout`](crate::MixtureLayout) could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LayoutError {
    /// The mixture has no components.
    #[error("a mixture needs at least one component")]
    NoComponents,
    /// A weight is negative, NaN or infinite.
    #[error("mixture weight {index} is {value}: weights must be finite and >= 0")]
    InvalidWeight {
        /// Index of the component.
        index: usize,
        /// The weight given.
        value: f64,
    },
    /// Every weight is zero, so no component would draw a sample.
    #[error("all mixture weights are zero: give at least one component a positive weight")]
    AllZero,
    /// Fewer samples than components with a positive weight.
    #[error(
        "{samples} samples cannot cover {needed} components with positive weight: \
         use at least {needed} samples per estimate, or fewer components (group lights)"
    )]
    TooFewSamples {
        /// Samples asked for.
        samples: usize,
        /// Components with a positive weight (each needs one sample).
        needed: usize,
    },
}

/// Why an estimator could not be built or could not produce an estimate.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EstimatorError {
    /// The mixture layout is invalid.
    #[error(transparent)]
    Layout(#[from] LayoutError),
    /// A technique index outside the mixture.
    #[error("technique {technique} does not exist: the mixture has {components} components")]
    TechniqueOutOfRange {
        /// The index given.
        technique: usize,
        /// Number of components of the mixture.
        components: usize,
    },
    /// A single-technique estimator was asked for a technique that draws no samples.
    #[error("technique {technique} draws no samples in this layout (its weight is zero)")]
    NoSamplesFor {
        /// The technique.
        technique: usize,
    },
    /// Cross-fitting needs two samples of every component (one per half).
    #[error(
        "unbiased (cross-fitted) OCV needs at least 2 samples of every component, \
         component {component} has {count}: raise the samples per estimate"
    )]
    CrossFitNeedsTwo {
        /// The component.
        component: usize,
        /// Its sample count.
        count: usize,
    },
    /// A sample carried the wrong number of densities.
    #[error("a sample carried {got} densities, the mixture has {expected} components")]
    WrongPdfCount {
        /// Number of components.
        expected: usize,
        /// Number of densities in the sample.
        got: usize,
    },
    /// The samples added do not match the layout's counts.
    #[error(
        "technique {technique} contributed {got} samples, the layout asks for {expected}: \
         draw exactly the layout's count from every component"
    )]
    CountMismatch {
        /// The technique.
        technique: usize,
        /// Its count in the layout.
        expected: usize,
        /// Samples actually added.
        got: usize,
    },
    /// A random-mixture estimate got another number of samples than its layout's.
    #[error("the estimate got {got} samples, the random mixture layout has {expected}")]
    SampleCountMismatch {
        /// Samples in the layout.
        expected: usize,
        /// Samples actually added.
        got: usize,
    },
    /// The estimator needs every component's samples counted in advance.
    #[error(
        "estimator {estimator} needs a deterministic mixture, but {samples} samples per \
         estimate cannot cover {components} components: use at least {components} samples \
         per estimate, or an estimator that takes random components (mis, ocv, ocv-carry, \
         ocv-pool, ocv-shrink)"
    )]
    NeedsDeterministicMixture {
        /// The estimator.
        estimator: &'static str,
        /// Samples per estimate.
        samples: usize,
        /// Components with positive weight.
        components: usize,
    },
    /// An estimator parameter is out of range.
    #[error("estimator parameter {name} = {value} is invalid: {hint}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        hint: &'static str,
    },
}
