//! The pooled OCV estimators on the known-answer testbed, 10⁵ estimates each, pools of 16
//! estimates (as the camera samples of one pixel): carried coefficients are unbiased at
//! every N down to one sample per component, where per-estimate OCV is biased; pooled
//! coefficients (own samples included) are biased far less than OCV.

mod common;

use ocv_estimators::testbed::problems;
use ocv_estimators::{EstimatorError, EstimatorKind, MixtureLayout};

const REPS: u64 = 100_000;

/// Every problem's layouts with one sample per component, and with 8 and 16 samples.
fn layouts(problem: &ocv_estimators::testbed::Problem) -> Vec<MixtureLayout> {
    let active = problem.weights.iter().filter(|w| **w > 0.0).count();
    let mut v: Vec<MixtureLayout> = [active, 8, 16]
        .iter()
        .filter_map(|n| problem.layout(*n).ok())
        .collect();
    v.dedup_by_key(|l| l.samples());
    v
}

#[test]
fn carried_ocv_is_unbiased_at_every_n_and_pooled_ocv_nearly() -> Result<(), EstimatorError> {
    let carry = EstimatorKind::OcvCarried(Default::default());
    let pool = EstimatorKind::OcvPooled(Default::default());
    let kinds = [EstimatorKind::Balance, EstimatorKind::OCV, carry, pool];
    let mut failures = Vec::new();
    let (mut ocv_biased, mut pool_less_biased, mut cases) = (0, 0, 0);
    let mut carry_wins = 0;
    for problem in problems() {
        for layout in layouts(&problem) {
            let n = layout.samples();
            let s = common::run(&problem, &layout, &kinds, REPS, 21)?;
            let z: Vec<f64> = s.iter().map(|s| common::max_z(s, &problem.truth)).collect();
            let bias: Vec<f64> = s
                .iter()
                .map(|s| common::max_relative_bias(s, &problem.truth))
                .collect();
            let var: Vec<f64> = s.iter().map(|s| s.total_variance()).collect();
            println!(
                "{:18} N={n:2} |z| mis {:5.2} ocv {:6.1} carry {:5.2} pool {:5.1}  bias ocv {:.2e} pool {:.2e}  var/mis ocv {:.3} carry {:.3} pool {:.3}",
                problem.name, z[0], z[1], z[2], z[3], bias[1], bias[3],
                var[1] / var[0], var[2] / var[0], var[3] / var[0]
            );
            if !(z[2] <= 4.0) {
                failures.push(format!(
                    "{} N={n}: ocv-carry |z| = {:.2}",
                    problem.name, z[2]
                ));
            }
            cases += 1;
            ocv_biased += usize::from(z[1] > 4.0);
            pool_less_biased += usize::from(bias[3] < bias[1]);
            carry_wins += usize::from(var[2] < var[0]);
        }
    }
    assert!(failures.is_empty(), "biased: {failures:#?}");
    // The test can tell a biased estimator: per-estimate OCV is caught on several cases.
    assert!(
        ocv_biased >= 3,
        "OCV caught biased on only {ocv_biased} cases"
    );
    assert!(
        pool_less_biased * 2 > cases,
        "pooled OCV less biased than OCV on only {pool_less_biased} of {cases} cases"
    );
    assert!(
        carry_wins * 2 > cases,
        "carried OCV beats MIS on only {carry_wins} of {cases} cases"
    );
    Ok(())
}

#[test]
fn a_carried_pool_starts_as_balance_mis_and_pools_swap() -> Result<(), EstimatorError> {
    use ocv_estimators::testbed::{problem, Rng};
    use ocv_estimators::{Estimator, Pool};
    let p = problem("interval-smooth").unwrap();
    let layout = p.layout(8)?;
    let mut carry = Estimator::new(EstimatorKind::OcvCarried(Default::default()), &layout)?;
    let mis = Estimator::new(EstimatorKind::Balance, &layout)?;
    let mut out = [[0.0; 3]; 2];
    let mut both = [carry.clone(), mis];
    p.estimate_all(&layout, &mut Rng::new(3, 0), &mut both, &mut out)?;
    // An empty pool: β = 0, balance MIS.
    for c in 0..3 {
        assert!(
            (out[0][c] - out[1][c]).abs() <= 1e-12 * out[1][c].abs(),
            "{out:?}"
        );
    }
    // Two pixels' pools, interleaved, give the same estimates as each pixel alone.
    let (mut a, mut b) = (Pool::default(), Pool::default());
    let mut interleaved = Vec::new();
    for r in 0..6u64 {
        let pool = if r % 2 == 0 { &mut a } else { &mut b };
        carry.swap_pool(pool);
        p.draw(&layout, &mut Rng::new(5, r), |s| carry.add(s));
        interleaved.push(carry.finish()?.value);
        carry.swap_pool(pool);
    }
    assert_eq!((a.estimates(), b.estimates()), (3, 3));
    for parity in 0..2u64 {
        carry.reset_pool();
        for r in (parity..6).step_by(2) {
            p.draw(&layout, &mut Rng::new(5, r), |s| carry.add(s));
            assert_eq!(carry.finish()?.value, interleaved[r as usize]);
        }
    }
    Ok(())
}

#[test]
fn random_mixtures_below_one_sample_per_component_stay_unbiased() -> Result<(), EstimatorError> {
    let carry = EstimatorKind::OcvCarried(Default::default());
    let kinds = [EstimatorKind::Balance, carry];
    let mut carry_wins = 0;
    let mut cases = 0;
    for problem in problems() {
        for n in [1, 2] {
            let layout = MixtureLayout::random(&problem.weights, n)?;
            let active = layout.active().count();
            if n >= active {
                continue;
            }
            let s = common::run(&problem, &layout, &kinds, REPS, 23)?;
            let z: Vec<f64> = s.iter().map(|s| common::max_z(s, &problem.truth)).collect();
            let var: Vec<f64> = s.iter().map(|s| s.total_variance()).collect();
            println!(
                "{:18} N={n} of {active} components, random: |z| mis {:.2} carry {:.2}  var carry/mis {:.3}",
                problem.name, z[0], z[1], var[1] / var[0]
            );
            assert!(z[0] <= 4.0 && z[1] <= 4.0, "{}: biased", problem.name);
            cases += 1;
            carry_wins += usize::from(var[1] < var[0]);
        }
    }
    assert!(
        cases >= 4 && carry_wins * 2 > cases,
        "{carry_wins} of {cases}"
    );
    // Estimators that count samples per component refuse a random mixture, saying why.
    let layout = MixtureLayout::random(&[0.5, 0.5], 1)?;
    for kind in [
        EstimatorKind::Power,
        EstimatorKind::OCV_UNBIASED,
        EstimatorKind::OptimalMis,
    ] {
        let e = ocv_estimators::Estimator::new(kind, &layout).unwrap_err();
        assert!(e.to_string().contains("deterministic mixture"), "{e}");
    }
    Ok(())
}
