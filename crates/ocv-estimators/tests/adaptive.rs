//! Adaptive mixture weights on the known-answer testbed: 10⁵ estimates each, in "pixels"
//! of 16 consecutive estimates that learn their weights from their earlier estimates
//! ([`AlphaLearner`]). Unbiased, and never much worse than the fixed weights.

mod common;

use ocv_estimators::adaptive::AlphaLearner;
use ocv_estimators::testbed::{problems, Problem, Rng, Stats};
use ocv_estimators::{Estimator, EstimatorError, EstimatorKind, MixtureLayout, Pool};

const REPS: u64 = 100_000;
const PIXEL: u64 = 16;

/// Runs `kind` on `problem` with `n` samples per estimate, weights learned per pixel
/// (`adapt`) or fixed; returns the statistics and the mean learned weights.
fn run(
    problem: &Problem,
    kind: EstimatorKind,
    n: usize,
    adapt: bool,
) -> Result<(Stats, Vec<f64>), EstimatorError> {
    let base = &problem.weights;
    let m = base.len();
    let mut learner = AlphaLearner::new(base);
    let mut pool = Pool::default();
    // One estimator per layout (the counts change with the weights).
    let mut cache: Vec<(Vec<usize>, Estimator)> = Vec::new();
    let mut stats = Stats::default();
    let mut w = vec![0.0; m];
    let mut mean_w = vec![0.0; m];
    for r in 0..REPS {
        if r % PIXEL == 0 {
            learner.reset();
            pool = Pool::default();
        }
        if adapt {
            learner.weights(&mut w);
        } else {
            w.copy_from_slice(learner.base());
        }
        let layout = MixtureLayout::new(&w, n)?;
        let i = match cache.iter().position(|(c, _)| c == layout.counts()) {
            Some(i) => i,
            None => {
                cache.push((layout.counts().to_vec(), Estimator::new(kind, &layout)?));
                cache.len() - 1
            }
        };
        let est = &mut cache[i].1;
        est.swap_pool(&mut pool);
        let drawn = layout.alphas().to_vec();
        problem.draw(&layout, &mut Rng::new(31, r), |s| {
            est.add(s);
            learner.add(s.f, s.pdfs, &drawn);
        });
        let v = est.finish()?.value;
        est.swap_pool(&mut pool);
        learner.end_estimate();
        stats.add(v);
        for (a, d) in mean_w.iter_mut().zip(&drawn) {
            *a += d / REPS as f64;
        }
    }
    Ok((stats, mean_w))
}

#[test]
fn adaptive_weights_are_unbiased_and_defensive() -> Result<(), EstimatorError> {
    let ocv_adapt = EstimatorKind::OcvAdaptive(Default::default());
    let carry = EstimatorKind::OcvCarried(Default::default());
    let mut failures = Vec::new();
    let (mut cases, mut mis_gains) = (0, 0);
    for problem in problems() {
        for n in [8usize, 16] {
            if n < problem.weights.iter().filter(|w| **w > 0.0).count() {
                continue;
            }
            let (mis, _) = run(&problem, EstimatorKind::Balance, n, false)?;
            let (mis_a, w) = run(&problem, EstimatorKind::BalanceAdaptive, n, true)?;
            let (ocv, _) = run(&problem, carry, n, false)?;
            let (ocv_a, _) = run(&problem, ocv_adapt, n, true)?;
            let z = [&mis, &mis_a, &ocv, &ocv_a].map(|s| common::max_z(s, &problem.truth));
            let var = [&mis, &mis_a, &ocv, &ocv_a].map(Stats::total_variance);
            println!(
                "{:18} N={n:2} |z| mis {:.2} mis-adapt {:.2} carry {:.2} ocv-adapt {:.2}  var mis-adapt/mis {:.3} ocv-adapt/carry {:.3} ocv-adapt/mis {:.3}  mean α {:?} (base {:?})",
                problem.name, z[0], z[1], z[2], z[3], var[1] / var[0], var[3] / var[2], var[3] / var[0],
                w.iter().map(|a| (a * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
                problem.weights
            );
            for (name, zi) in [("mis-adapt", z[1]), ("ocv-adapt", z[3])] {
                if !(zi <= 4.0) {
                    failures.push(format!("{} N={n}: {name} |z| = {zi:.2}", problem.name));
                }
            }
            // The defensive mixture: never much worse than the fixed weights.
            if !(var[1] <= 1.05 * var[0]) {
                failures.push(format!(
                    "{} N={n}: mis-adapt variance {:.3}× fixed",
                    problem.name,
                    var[1] / var[0]
                ));
            }
            cases += 1;
            mis_gains += usize::from(var[1] < 0.95 * var[0]);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    // It adapts: a clear gain over the fixed weights on some problems.
    assert!(
        mis_gains >= 2,
        "mis-adapt gains on only {mis_gains} of {cases}"
    );
    Ok(())
}

/// The learner's step, by hand: two components on [0, 1], `p_0 = 1`, `p_1 = 2x`,
/// base weights ½, `f = x` (drawn at the base weights, so no importance weights).
#[test]
fn one_step_towards_the_better_component() {
    let mut l = AlphaLearner::new(&[0.5, 0.5]).with(0.0, 0.0);
    let mut want = [0.0f64; 2];
    for i in 0..1000 {
        let x = (f64::from(i) + 0.5) / 1000.0;
        let pdfs = [1.0, 2.0 * x];
        let pb = 0.5 + x;
        // The sample's luminance is x (grey f).
        l.add([x; 3], &pdfs, &[0.5, 0.5]);
        for j in 0..2 {
            want[j] += x * x * pdfs[j] / (pb * pb * pb);
        }
    }
    l.end_estimate();
    let second = 0.5 * want[0] + 0.5 * want[1];
    let mut w = [0.0; 2];
    l.weights(&mut w);
    for j in 0..2 {
        let t = 0.5 * want[j] / second;
        assert!((w[j] - t).abs() < 1e-12, "{w:?} vs {t}");
    }
    // f = x is better matched by p_1 = 2x: the step moves weight to it.
    assert!(w[1] > 0.5 && (w[0] + w[1] - 1.0).abs() < 1e-12, "{w:?}");
    // Defensive share φ: at least φ of the base weight stays.
    let mut d = AlphaLearner::new(&[0.5, 0.5]).with(0.6, 0.0);
    d.add([1.0; 3], &[0.0, 1.0], &[0.5, 0.5]);
    d.end_estimate();
    d.weights(&mut w);
    assert!((w[0] - 0.6 * 0.5).abs() < 1e-12, "{w:?}");
}
