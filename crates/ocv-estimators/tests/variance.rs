//! Variance: OCV beats balance MIS where a component matches f well, never loses to it
//! once N is large, and stays within the Owen–Zhou bound of the best single component
//! (`Var_OCV ≤ min_j Var_j / α_j`, "at least as good as the best among them" up to the
//! share of samples that component gets). The measured ratios are printed.

mod common;

use ocv_estimators::testbed::{problems, Density, Problem};
use ocv_estimators::{EstimatorError, EstimatorKind, MixtureLayout};

const REPS: u64 = 20_000;

#[test]
fn ocv_beats_mis_when_a_component_matches_f() -> Result<(), EstimatorError> {
    // f = 5x⁴ on [0,1]; p₁ = 4x³ matches it well, p₀ = 1 does not.
    let problem = Problem {
        name: "matched",
        description: "f = 5x^4 with uniform and 4x^3 components",
        components: vec![Density::Uniform1, Density::Power1(3.0)],
        weights: vec![0.5, 0.5],
        f: |x| [5.0 * x[0].powi(4); 3],
        truth: [1.0; 3],
        control: None,
    };
    for n in [16, 64] {
        let layout = problem.layout(n)?;
        let kinds = [
            EstimatorKind::Balance,
            EstimatorKind::OCV,
            EstimatorKind::OCV_UNBIASED,
        ];
        let s = common::run(&problem, &layout, &kinds, REPS, 1)?;
        let ratio = s[1].total_variance() / s[0].total_variance();
        let ratio_cf = s[2].total_variance() / s[0].total_variance();
        println!("matched N={n}: Var(OCV)/Var(MIS) = {ratio:.3}, Var(OCV-unbiased)/Var(MIS) = {ratio_cf:.3}");
        assert!(
            ratio < 0.5,
            "OCV should clearly beat MIS here, ratio {ratio}"
        );
        assert!(
            ratio_cf < 0.9,
            "cross-fitted OCV should beat MIS here, ratio {ratio_cf}"
        );
    }
    Ok(())
}

/// Variance of single-technique IS with all N samples on technique j, or None when j does
/// not cover f's support (then it is biased and out of the comparison).
fn single_variance(problem: &Problem, j: usize, n: usize) -> Result<Option<f64>, EstimatorError> {
    let mut counts = vec![0; problem.components.len()];
    counts[j] = n;
    let layout = MixtureLayout::from_counts(&counts)?;
    let s = common::run(
        problem,
        &layout,
        &[EstimatorKind::Single { technique: j }],
        REPS,
        3,
    )?;
    Ok((common::max_z(&s[0], &problem.truth) <= 6.0).then(|| s[0].total_variance()))
}

#[test]
fn ocv_is_near_the_best_component_and_never_worse_than_mis() -> Result<(), EstimatorError> {
    let n = 128;
    for problem in problems() {
        let layout = problem.layout(n)?;
        let s = common::run(
            &problem,
            &layout,
            &[EstimatorKind::Balance, EstimatorKind::OCV],
            REPS,
            7,
        )?;
        let (v_mis, v_ocv) = (s[0].total_variance(), s[1].total_variance());
        let mut bound = f64::INFINITY;
        let mut best = f64::INFINITY;
        for j in 0..problem.components.len() {
            if let Some(v) = single_variance(&problem, j, n)? {
                best = best.min(v);
                bound = bound.min(v / layout.alpha(j));
            }
        }
        println!(
            "{:18} N={n}: Var(OCV)/Var(MIS) = {:.3}, Var(OCV)/Var(best single) = {:.3}, \
             Owen–Zhou bound/Var(best single) = {:.3}",
            problem.name,
            v_ocv / v_mis,
            v_ocv / best,
            bound / best
        );
        assert!(
            v_ocv < v_mis,
            "{}: OCV variance {v_ocv} above MIS {v_mis}",
            problem.name
        );
        // Owen & Zhou's bound holds for the optimal β; fitting β on the samples costs a
        // factor ≈ 1 + (m+1)/N, and the variances are measured to ≈ 2%.
        let m = problem.components.len() as f64;
        let slack = (1.0 + (m + 1.0) / n as f64) * 1.05;
        assert!(
            v_ocv <= bound * slack,
            "{}: Var(OCV) {v_ocv} above the bound {bound} × {slack}",
            problem.name
        );
    }
    Ok(())
}
