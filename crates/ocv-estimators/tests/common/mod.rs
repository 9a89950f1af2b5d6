//! Shared helpers of the statistical tests.
#![allow(dead_code)]

use ocv_estimators::testbed::{Problem, Stats};
use ocv_estimators::{Estimator, EstimatorError, EstimatorKind, MixtureLayout};

/// Runs `reps` independent estimates of `problem` with every kind (common random numbers)
/// and returns the statistics of each.
pub fn run(
    problem: &Problem,
    layout: &MixtureLayout,
    kinds: &[EstimatorKind],
    reps: u64,
    seed: u64,
) -> Result<Vec<Stats>, EstimatorError> {
    run_pooled(problem, layout, kinds, reps, seed, POOL)
}

/// Estimates per pool of the pooled estimators (`ocv-carry`, `ocv-pool`, `ocv-shrink`): as a pixel of
/// 16 camera samples.
pub const POOL: u64 = 16;

/// [`run`] with the pools of pooled estimators emptied every `pool` estimates.
pub fn run_pooled(
    problem: &Problem,
    layout: &MixtureLayout,
    kinds: &[EstimatorKind],
    reps: u64,
    seed: u64,
    pool: u64,
) -> Result<Vec<Stats>, EstimatorError> {
    let mut estimators = kinds
        .iter()
        .map(|k| Estimator::new(*k, layout))
        .collect::<Result<Vec<_>, _>>()?;
    ocv_estimators::testbed::run_pooled(problem, layout, &mut estimators, reps, seed, pool)
}

/// Largest |z| = |mean − truth| / SE over the channels (channels with zero spread and an
/// exact mean count as 0).
pub fn max_z(stats: &Stats, truth: &[f64; 3]) -> f64 {
    let (m, se) = (stats.mean(), stats.std_error());
    (0..3)
        .map(|c| {
            let d = (m[c] - truth[c]).abs();
            if se[c] > 0.0 {
                d / se[c]
            } else if d <= 1e-12 * truth[c].abs().max(1e-300) {
                0.0
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// Largest relative bias |mean − truth| / |truth| over the channels.
pub fn max_relative_bias(stats: &Stats, truth: &[f64; 3]) -> f64 {
    let m = stats.mean();
    (0..3)
        .map(|c| (m[c] - truth[c]).abs() / truth[c].abs())
        .fold(0.0, f64::max)
}

/// The estimator kinds that are unbiased for a layout (cross-fitting needs two samples of
/// every component).
pub fn unbiased_kinds(problem: &Problem, layout: &MixtureLayout) -> Vec<EstimatorKind> {
    let mut kinds = vec![
        EstimatorKind::Single { technique: 0 },
        EstimatorKind::Balance,
        EstimatorKind::Power,
    ];
    if layout.active().all(|j| layout.count(j) >= 2) {
        kinds.push(EstimatorKind::OCV_UNBIASED);
    }
    kinds.push(EstimatorKind::OcvCarried(Default::default()));
    let _ = problem;
    kinds
}
