//! Every unbiased estimator's mean of 2·10⁴ independent estimates lies within 4 standard
//! errors of the exact integral, on every testbed problem (interval, square, sphere; 2–5
//! components, poor and half-zero components, occluded integrands) and several N.

mod common;

use ocv_estimators::testbed::problems;
use ocv_estimators::EstimatorError;

const REPS: u64 = 20_000;

#[test]
fn unbiased_estimators_hit_the_truth() -> Result<(), EstimatorError> {
    let mut failures = Vec::new();
    for problem in problems() {
        for n in [8, 17, 64] {
            let layout = match problem.layout(n) {
                Ok(l) => l,
                Err(_) => continue, // fewer samples than components
            };
            let kinds = common::unbiased_kinds(&problem, &layout);
            let stats = common::run(&problem, &layout, &kinds, REPS, 11)?;
            for (kind, s) in kinds.iter().zip(&stats) {
                let z = common::max_z(s, &problem.truth);
                println!(
                    "{:18} N={n:3} {:13} mean {:?} truth {:?} max|z| {z:.2}",
                    problem.name,
                    kind.name(),
                    s.mean(),
                    problem.truth
                );
                if z.is_nan() || z > 4.0 {
                    failures.push(format!(
                        "{} N={n} {}: |z| = {z:.2}",
                        problem.name,
                        kind.name()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "biased estimates: {failures:#?}");
    Ok(())
}
