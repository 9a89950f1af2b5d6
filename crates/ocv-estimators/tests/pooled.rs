//! The pooled OCV estimators on the known-answer testbed, 10⁵ estimates each, pools of 16
//! estimates (as the camera samples of one pixel): carried coefficients are unbiased at
//! every N down to one sample per component, where per-estimate OCV is biased; pooled
//! coefficients (own samples included) and shrunk ones (own slopes shrunk towards the
//! carried, data-chosen weight) are biased far less than OCV.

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
    let shrink = EstimatorKind::OcvShrunk(Default::default());
    let pixel = EstimatorKind::OcvPixel(Default::default());
    let kinds = [
        EstimatorKind::Balance,
        EstimatorKind::OCV,
        carry,
        pool,
        shrink,
        pixel,
    ];
    let mut failures = Vec::new();
    let (mut ocv_biased, mut pool_less_biased, mut cases) = (0, 0, 0);
    let (mut shrink_less_biased, mut pixel_less_biased) = (0, 0);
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
                "{:18} N={n:2} |z| mis {:5.2} ocv {:6.1} carry {:5.2} pool {:5.1} shrink {:5.1} pixel {:5.1}  bias ocv {:.2e} pool {:.2e} shrink {:.2e} pixel {:.2e}  var/mis ocv {:.3} carry {:.3} pool {:.3} shrink {:.3} pixel {:.3}",
                problem.name, z[0], z[1], z[2], z[3], z[4], z[5], bias[1], bias[3], bias[4], bias[5],
                var[1] / var[0], var[2] / var[0], var[3] / var[0], var[4] / var[0], var[5] / var[0]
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
            shrink_less_biased += usize::from(bias[4] < bias[1]);
            pixel_less_biased += usize::from(bias[5] < bias[1]);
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
        pixel_less_biased * 2 > cases,
        "pixel-pooled OCV less biased than OCV on only {pixel_less_biased} of {cases} cases"
    );
    assert!(
        shrink_less_biased * 2 > cases,
        "shrunk OCV less biased than OCV on only {shrink_less_biased} of {cases} cases"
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

/// Draws one estimate of `f` on [0, 1] from two components, `p_0 = 1` and `p_1 = 2x`,
/// 8 samples each (stratified in `u`), into every estimator; returns each one's slope.
fn estimate_slopes(
    estimators: &mut [ocv_estimators::Estimator],
    f: impl Fn(f64) -> f64,
    rng: &mut ocv_estimators::testbed::Rng,
) -> Result<Vec<f64>, EstimatorError> {
    use ocv_estimators::Sample;
    for t in 0..2 {
        for i in 0..8 {
            let u = (f64::from(i) + rng.uniform()) / 8.0;
            let x = if t == 0 { u } else { u.sqrt() };
            let pdfs = [1.0, 2.0 * x];
            let v = f(x);
            for e in estimators.iter_mut() {
                e.add(&Sample::new([v; 3], t, &pdfs));
            }
        }
    }
    estimators
        .iter_mut()
        .map(|e| {
            e.finish()?;
            Ok(e.fit().map_or(f64::NAN, |fit| fit.coefficients[0][0]))
        })
        .collect()
}

/// The shrinkage weight follows the data: when a pool's estimates share one integrand,
/// `ocv-shrink`'s slopes stay near the carried ones; when the estimates' integrands have
/// different slopes, they follow each estimate's own fit (per-estimate OCV).
#[test]
fn shrinkage_weight_is_chosen_by_the_scatter_of_the_slopes() -> Result<(), EstimatorError> {
    use ocv_estimators::testbed::Rng;
    use ocv_estimators::{Estimator, MixtureLayout};
    let layout = MixtureLayout::new(&[0.5, 0.5], 16)?;
    let kinds = [
        EstimatorKind::OCV,
        EstimatorKind::OcvCarried(Default::default()),
        EstimatorKind::OcvShrunk(Default::default()),
    ];
    let wiggle = |x: f64| 0.3 * (25.0 * x).sin();
    let same = [|x: f64| 1.0 + x, |x: f64| 1.0 + x];
    let apart = [|x: f64| 1.0 + 3.0 * x, |x: f64| 3.0 - 2.0 * x];
    let mut closer_to_own = Vec::new();
    for integrands in [&same as &[fn(f64) -> f64; 2], &apart] {
        let mut est: Vec<Estimator> = kinds
            .iter()
            .map(|k| Estimator::new(*k, &layout))
            .collect::<Result<_, _>>()?;
        let (mut to_own, mut to_carry) = (0.0, 0.0);
        for r in 0..400u64 {
            let g = integrands[(r % 2) as usize];
            let b = estimate_slopes(&mut est, |x| g(x) + wiggle(x), &mut Rng::new(9, r))?;
            if r >= 20 {
                to_own += (b[2] - b[0]).abs();
                to_carry += (b[2] - b[1]).abs();
            }
        }
        println!("shrink: distance to own slopes {to_own:.3}, to carried {to_carry:.3}");
        closer_to_own.push(to_own < to_carry);
    }
    assert_eq!(
        closer_to_own,
        [false, true],
        "one integrand: near the carried slopes; two: near the own"
    );
    Ok(())
}

/// `finish_with_pool(pool)` gives what `swap_pool(pool)`, `finish`, `swap_pool(pool)` give,
/// to the bit, for every estimator of the registry (the pooled ones fit on the pool, the
/// others ignore it): the estimates (or errors), the fitted coefficients and the pools,
/// over two pixels' pools interleaved, at one and at eight samples per component.
#[test]
fn finishing_with_a_pool_equals_swapping_it_around_finish() -> Result<(), EstimatorError> {
    use ocv_estimators::testbed::{problem, Rng};
    use ocv_estimators::{Estimator, EstimatorOptions, Pool, ESTIMATORS};
    let p = problem("interval-smooth").unwrap();
    let mut compared = 0;
    for info in ESTIMATORS {
        for n in [2, 16] {
            let layout = p.layout(n)?;
            let Ok(mut swapped) = Estimator::new(info.make(&EstimatorOptions::default()), &layout)
            else {
                continue;
            };
            let mut fused = swapped.clone();
            let mut pools = [Pool::default(), Pool::default()];
            let mut fused_pools = [Pool::default(), Pool::default()];
            for r in 0..12u64 {
                let k = (r % 2) as usize;
                swapped.set_control_integral([0.5; 3]);
                fused.set_control_integral([0.5; 3]);
                swapped.swap_pool(&mut pools[k]);
                p.draw(&layout, &mut Rng::new(9, r), |s| swapped.add(s));
                let a = swapped.finish();
                swapped.swap_pool(&mut pools[k]);
                p.draw(&layout, &mut Rng::new(9, r), |s| fused.add(s));
                let b = fused.finish_with_pool(&mut fused_pools[k]);
                // (Debug prints every f64 exactly.)
                let case = format!("{} at {n} samples, estimate {r}", info.name);
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "{case}");
                assert_eq!(
                    format!("{:?}", swapped.fit()),
                    format!("{:?}", fused.fit()),
                    "{case}"
                );
                assert_eq!(format!("{pools:?}"), format!("{fused_pools:?}"), "{case}");
                compared += usize::from(a.is_ok());
            }
        }
    }
    assert!(compared > 200, "estimates compared: {compared}");
    Ok(())
}
