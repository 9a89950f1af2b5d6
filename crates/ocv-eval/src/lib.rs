//! # ocv-eval
//!
//! Measuring which estimator wins: the perceptual error of Fan et al. 2006 and other
//! metrics ([`metrics`]), NVIDIA's FLIP ([`flip`]), progressive renders ([`accum`]), cached references
//! ([`reference`]), equal-sample and equal-time comparisons ([`compare`]) with their passes run here or
//! elsewhere ([`exec`]), plots and
//! false-colour maps ([`plot`], [`canvas`]), the report folder ([`report`]) and the
//! paper's Table 1 on the built-in scenes ([`paper`]).

pub mod accum;
pub mod bias;
pub mod canvas;
pub mod compare;
pub mod exec;
pub mod flip;
pub mod method;
pub mod metrics;
pub mod paper;
pub mod plan;
pub mod plot;
pub mod reference;
pub mod report;
pub mod score;
pub mod sweep;
pub mod variant;
