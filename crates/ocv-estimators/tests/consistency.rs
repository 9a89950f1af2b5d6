//! OCV is consistent, not unbiased: its bias must shrink with N (measured at N = 8, 32,
//! 128), while cross-fitted OCV shows no bias even at small N. Optimal MIS and correlated
//! sampling are consistent too: their bias at large N must be small.

mod common;

use ocv_estimators::testbed::{problems, Density, Problem, Rng};
use ocv_estimators::{Estimator, EstimatorError, EstimatorKind, OcvOptions};

const REPS: u64 = 100_000;

#[test]
fn ocv_bias_shrinks_with_samples() -> Result<(), EstimatorError> {
    let mut biased_at_8 = 0;
    for problem in problems() {
        let mut rel = Vec::new();
        for n in [8, 32, 128] {
            let layout = problem.layout(n)?;
            let s = common::run(&problem, &layout, &[EstimatorKind::OCV], REPS, 5)?;
            let r = common::max_relative_bias(&s[0], &problem.truth);
            let z = common::max_z(&s[0], &problem.truth);
            println!(
                "{:18} N={n:3} ocv max relative bias {r:.3e} (max |z| {z:.1})",
                problem.name
            );
            if n == 8 && z > 4.0 {
                biased_at_8 += 1;
            }
            rel.push(r);
        }
        assert!(
            rel[1] < rel[0] && rel[2] < rel[1],
            "{}: OCV bias does not shrink with N: {rel:?}",
            problem.name
        );
        // O(1/N) predicts a 16-fold drop from N = 8 to 128; demand at least 4-fold.
        assert!(rel[2] <= rel[0] / 4.0, "{}: bias {rel:?}", problem.name);
    }
    // The test has power: the bias it tracks is really there at N = 8.
    assert!(
        biased_at_8 >= 2,
        "OCV showed significant bias on only {biased_at_8} problems"
    );
    Ok(())
}

#[test]
fn cross_fitted_ocv_is_unbiased_where_ocv_is_not() -> Result<(), EstimatorError> {
    for problem in problems() {
        // Smallest N giving every component two samples.
        let layout = (4..64)
            .filter_map(|n| problem.layout(n).ok())
            .find(|l| l.active().all(|j| l.count(j) >= 2))
            .ok_or(EstimatorError::NoSamplesFor { technique: 0 })?;
        let kinds = [EstimatorKind::OCV, EstimatorKind::OCV_UNBIASED];
        let s = common::run(&problem, &layout, &kinds, REPS, 9)?;
        let (z_ocv, z_cf) = (
            common::max_z(&s[0], &problem.truth),
            common::max_z(&s[1], &problem.truth),
        );
        println!(
            "{:18} N={:3} |z| ocv {z_ocv:6.1}  ocv-unbiased {z_cf:4.2}",
            problem.name,
            layout.samples()
        );
        assert!(
            z_cf <= 4.0,
            "{}: cross-fitted OCV biased, |z| = {z_cf}",
            problem.name
        );
        assert!(
            z_ocv > 4.0,
            "{}: no OCV bias to remove at N = {}",
            problem.name,
            layout.samples()
        );
    }
    Ok(())
}

#[test]
fn paper_literal_ridge_is_biased_and_free_intercept_is_not() -> Result<(), EstimatorError> {
    // Penalising the intercept shrinks the estimate towards zero. Cross-fitting uses only
    // the fitted β (never b_0), so with it even the literal form is unbiased.
    let problem = problems().remove(0);
    let layout = problem.layout(8)?;
    let literal = OcvOptions {
        lambda: 1.0,
        penalise_intercept: true,
        penalised_cv: false,
    };
    let kinds = [
        EstimatorKind::Ocv(literal),
        EstimatorKind::OCV,
        EstimatorKind::OcvCrossFit(literal),
    ];
    let s = common::run(&problem, &layout, &kinds, REPS, 2)?;
    let bias: Vec<f64> = s
        .iter()
        .map(|s| common::max_relative_bias(s, &problem.truth))
        .collect();
    println!(
        "relative bias at N=8: literal {:.3e}, free {:.3e}, literal cross-fit {:.3e}",
        bias[0], bias[1], bias[2]
    );
    assert!(
        bias[0] > 2.0 * bias[1],
        "literal λI should bias more: {bias:?}"
    );
    assert!(common::max_z(&s[0], &problem.truth) > 4.0);
    assert!(common::max_z(&s[2], &problem.truth) <= 4.0);
    // The other literal reading, eq. 11's β in eq. 7, is biased only as the free form is
    // (by its own samples), far less than the summed b_0.
    let cv = OcvOptions {
        penalised_cv: true,
        ..literal
    };
    let s2 = common::run(&problem, &layout, &[EstimatorKind::Ocv(cv)], REPS, 2)?;
    let b2 = common::max_relative_bias(&s2[0], &problem.truth);
    println!("relative bias at N=8: literal β in eq. 7 {b2:.3e}");
    assert!(b2 < 0.5 * bias[0] && b2 < 3.0 * bias[1], "{b2} vs {bias:?}");
    Ok(())
}

#[test]
fn penalised_beta_in_the_control_variate_form_matches_a_hand_solution() -> Result<(), EstimatorError>
{
    // Two components, four samples: rows [1, w_i0], targets y_i. Solve the 2×2 penalised
    // system (AᵀA + λI) b = Aᵀy by hand, then Î = β + mean(y) − β mean(w_0).
    use ocv_estimators::{Estimator, MixtureLayout, Sample};
    let layout = MixtureLayout::new(&[0.5, 0.5], 4)?;
    let pts: [(usize, [f64; 2], f64); 4] = [
        (0, [1.0, 0.5], 0.7),
        (0, [0.8, 1.6], 1.1),
        (1, [0.3, 1.9], 0.4),
        (1, [1.2, 0.6], 0.9),
    ];
    let lambda = 1.0;
    let opts = OcvOptions {
        lambda,
        penalise_intercept: true,
        penalised_cv: true,
    };
    let mut e = Estimator::new(EstimatorKind::Ocv(opts), &layout)?;
    let (mut s11, mut s1w, mut sww, mut sy, mut swy, mut sw) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (t, pdfs, f) in pts {
        e.add(&Sample::new([f; 3], t, &pdfs));
        let pa = 0.5 * pdfs[0] + 0.5 * pdfs[1];
        let (w, y) = (pdfs[0] / pa, f / pa);
        s11 += 1.0;
        s1w += w;
        sww += w * w;
        sy += y;
        swy += w * y;
        sw += w;
    }
    let (a, b, d) = (s11 + lambda, s1w, sww + lambda);
    let det = a * d - b * b;
    let beta = (a * swy - b * sy) / det;
    let want = beta + sy / 4.0 - beta * sw / 4.0;
    let got = e.finish()?.value[0];
    assert!((got - want).abs() < 1e-12 * want.abs(), "{got} vs {want}");
    // And reading (i) differs: it sums the shrunk b_0 with β.
    let b0 = (d * sy - b * swy) / det;
    let mut e1 = Estimator::new(
        EstimatorKind::Ocv(OcvOptions {
            penalised_cv: false,
            ..opts
        }),
        &layout,
    )?;
    for (t, pdfs, f) in pts {
        e1.add(&Sample::new([f; 3], t, &pdfs));
    }
    let got1 = e1.finish()?.value[0];
    assert!(
        (got1 - (b0 + beta)).abs() < 1e-12 * got1.abs(),
        "{got1} vs {}",
        b0 + beta
    );
    assert!((got1 - got).abs() > 1e-6);
    Ok(())
}

#[test]
fn optimal_mis_and_correlated_sampling_converge() -> Result<(), EstimatorError> {
    for problem in problems() {
        let Some(control) = problem.control else {
            continue;
        };
        let cs = EstimatorKind::Correlated {
            technique: control.technique,
            integral: control.integral,
        };
        let kinds = [EstimatorKind::OptimalMis, cs];
        let mut rel = Vec::new();
        let mut z = Vec::new();
        for n in [16, 256] {
            let layout = problem.layout(n)?;
            let s = common::run(&problem, &layout, &kinds, 20_000, 4)?;
            rel.push([0, 1].map(|k| common::max_relative_bias(&s[k], &problem.truth)));
            z.push([0, 1].map(|k| common::max_z(&s[k], &problem.truth)));
            println!(
                "{:18} N={n:3} relative bias omis {:.3e} (|z| {:.1}) cs {:.3e} (|z| {:.1})",
                problem.name,
                rel.last().map_or(0.0, |r| r[0]),
                z.last().map_or(0.0, |z| z[0]),
                rel.last().map_or(0.0, |r| r[1]),
                z.last().map_or(0.0, |z| z[1])
            );
        }
        for k in 0..2 {
            // Either unmeasurable at N = 256 or smaller than at N = 16.
            assert!(
                z[1][k] <= 4.0 || rel[1][k] < rel[0][k],
                "{} {}: bias does not shrink: {rel:?}",
                problem.name,
                kinds[k].name()
            );
        }
        assert!(
            rel[1][0] < 0.01,
            "{}: optimal MIS bias {:.3e} at N=256",
            problem.name,
            rel[1][0]
        );
        // Correlated sampling converges late where BSDF samples rarely reach the light its
        // correlated function stands for (sphere-two-lights: 12% at N = 256, 1.1% at
        // 1024): at N = 4096 its bias must be gone or below 1%, so an estimator that
        // merely shrinks towards a wrong value fails.
        let layout = problem.layout(4096)?;
        let s = common::run(&problem, &layout, &[cs], 2_000, 5)?;
        let (r, zz) = (
            common::max_relative_bias(&s[0], &problem.truth),
            common::max_z(&s[0], &problem.truth),
        );
        println!(
            "{:18} N=4096 cs relative bias {r:.3e} (|z| {zz:.1})",
            problem.name
        );
        assert!(
            zz <= 4.0 || r < 0.01,
            "{}: cs bias {r:.3e} at N=4096",
            problem.name
        );
    }
    Ok(())
}

#[test]
fn ocv_without_ridge_equals_optimal_mis() -> Result<(), EstimatorError> {
    // The same least-squares projection in two parametrisations (intercept + m−1 controls
    // vs all m controls), solved by two code paths: the estimates must agree.
    let lambda0 = EstimatorKind::Ocv(OcvOptions {
        lambda: 0.0,
        penalise_intercept: false,
        penalised_cv: false,
    });
    for problem in problems() {
        let layout = problem.layout(64)?;
        let mut est = [
            Estimator::new(lambda0, &layout)?,
            Estimator::new(EstimatorKind::OptimalMis, &layout)?,
        ];
        let mut out = [[0.0; 3]; 2];
        for r in 0..200 {
            problem.estimate_all(&layout, &mut Rng::new(12, r), &mut est, &mut out)?;
            for c in 0..3 {
                let scale = problem.truth[c].abs();
                assert!(
                    (out[0][c] - out[1][c]).abs() <= 1e-8 * scale,
                    "{} estimate {r}: OCV(λ=0) {:?} vs optimal MIS {:?}",
                    problem.name,
                    out[0],
                    out[1]
                );
            }
        }
    }
    Ok(())
}

#[test]
fn many_components_take_the_generic_path() -> Result<(), EstimatorError> {
    // Eight components: OCV's fit has 7 regressors and optimal MIS 8, beyond the
    // fixed-size fast paths. Cross-fitted OCV must stay unbiased, OCV close.
    let mut components = vec![Density::Uniform1, Density::Falling1];
    components.extend((1..=6).map(|k| Density::Power1(f64::from(k))));
    let problem = Problem {
        name: "eight-components",
        description: "x^2 + 0.1 with eight components",
        weights: vec![1.0; components.len()],
        components,
        f: |x| [x[0] * x[0] + 0.1, x[0], 1.0],
        truth: [1.0 / 3.0 + 0.1, 0.5, 1.0],
        control: None,
    };
    let layout = problem.layout(48)?;
    let kinds = [
        EstimatorKind::Balance,
        EstimatorKind::OCV,
        EstimatorKind::OCV_UNBIASED,
        EstimatorKind::OptimalMis,
    ];
    let s = common::run(&problem, &layout, &kinds, 20_000, 3)?;
    for (k, st) in kinds.iter().zip(&s) {
        let (z, rel) = (
            common::max_z(st, &problem.truth),
            common::max_relative_bias(st, &problem.truth),
        );
        println!(
            "eight components {:13} |z| {z:.2} relative bias {rel:.2e} Var {:.3e}",
            k.name(),
            st.total_variance()
        );
        if k.is_unbiased() {
            assert!(z <= 4.0, "{}: |z| = {z}", k.name());
        } else {
            assert!(rel < 0.02, "{}: relative bias {rel}", k.name());
        }
    }
    assert!(s[1].total_variance() < s[0].total_variance());
    Ok(())
}
