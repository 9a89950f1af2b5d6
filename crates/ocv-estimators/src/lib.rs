//! # ocv-estimators
//!
//! Monte Carlo estimators for integrals sampled from a *deterministic mixture* of
//! importance functions: single-technique importance sampling, balance- and
//! power-heuristic multiple importance sampling, the **optimizing control variate (OCV)**
//! estimator of Fan, Chenney, Hu, Tsui and Lai (2006), an unbiased cross-fitted OCV,
//! optimal MIS (Kondapaneni et al. 2019) and correlated sampling (Szécsi et al. 2004).
//!
//! The crate knows nothing of scenes or geometry. Its input is a stream of samples: the
//! integrand's value `f(x)` (RGB), the component that drew `x`, and the density of *every*
//! component at `x`. That is all a renderer (or any other integrator) has to provide.
//!
//! - [`MixtureLayout`] turns mixture weights and a sample budget into integer per-component
//!   counts (DMS), and exposes the exact weights `α_j = n_j / N` the estimators use.
//! - [`Sample`] is one sample; [`sample`] documents the rule for damaged and failed samples.
//! - [`Estimator`] combines the samples of one estimate with the chosen [`EstimatorKind`];
//!   it accumulates running sums (the OCV normal equations in `f64`), never an N × m
//!   matrix, and allocates nothing per estimate.
//!
//! # Example: a 1-D integral with MIS and with OCV from two components
//!
//! `∫₀¹ (x² + 0.1) dx = 1/3 + 0.1`, sampled from a uniform component `p₀ = 1` and a linear
//! one `p₁ = 2x`, 32 samples per estimate split equally.
//!
//! ```
//! use ocv_estimators::{Estimator, EstimatorKind, MixtureLayout, Sample};
//!
//! let f = |x: f64| x * x + 0.1;
//! let pdfs = |x: f64| [1.0, 2.0 * x];
//! let layout = MixtureLayout::new(&[0.5, 0.5], 32)?;
//! let mut mis = Estimator::new(EstimatorKind::Balance, &layout)?;
//! let mut ocv = Estimator::new(EstimatorKind::OCV, &layout)?;
//!
//! // Any uniform random numbers will do; a tiny LCG keeps the example self-contained.
//! let mut state = 1u64;
//! let mut uniform = move || {
//!     state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     (state >> 11) as f64 / (1u64 << 53) as f64
//! };
//! let (mut sum_mis, mut sum_ocv, estimates) = (0.0, 0.0, 2000);
//! for _ in 0..estimates {
//!     for (technique, _) in layout.slots() {
//!         let u = uniform();
//!         let x = if technique == 0 { u } else { u.sqrt() }; // inverse CDFs
//!         let p = pdfs(x);
//!         let s = Sample::new([f(x); 3], technique, &p);
//!         mis.add(&s);
//!         ocv.add(&s);
//!     }
//!     sum_mis += mis.finish()?.value[0];
//!     sum_ocv += ocv.finish()?.value[0];
//! }
//! let truth = 1.0 / 3.0 + 0.1;
//! assert!((sum_mis / estimates as f64 - truth).abs() < 2e-3);
//! assert!((sum_ocv / estimates as f64 - truth).abs() < 2e-3);
//! // The fitted control-variate coefficients of the last estimate:
//! if let Some(fit) = ocv.fit() {
//!     assert_eq!(fit.components, &[0]); // β of component 0; the last one is dropped
//!     println!("b0 = {:?}, beta = {:?}", fit.intercept, fit.coefficients);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod adaptive;
pub mod balance;
mod core;
pub mod correlated;
pub mod crossfit;
mod error;
mod estimator;
mod layout;
mod linalg;
pub mod ocv;
pub mod omis;
pub mod pooled;
pub mod power;
pub mod registry;
pub mod sample;
pub mod single;
pub mod testbed;

pub use crate::core::{
    Draws, Estimate, EstimatorInfo, EstimatorKind, EstimatorOptions, Fit, FitNames, OcvOptions,
};
pub use error::{EstimatorError, LayoutError};
pub use estimator::Estimator;
pub use layout::MixtureLayout;
pub use pooled::Pool;
pub use registry::ESTIMATORS;
pub use sample::Sample;

/// A value per colour channel (linear RGB), in `f64`.
pub type Rgb = [f64; 3];
