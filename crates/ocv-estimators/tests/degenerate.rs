//! Degenerate input never panics and never yields NaN: all-zero integrands, a component
//! whose density is zero at every sample, repeated samples, a single component, damaged
//! values and densities, values spanning 10^±8, and malformed calls.

mod common;

use ocv_estimators::testbed::{problem, problems, Density, Problem, Rng};
use ocv_estimators::{
    Estimator, EstimatorError, EstimatorKind, MixtureLayout, OcvOptions, Rgb, Sample,
};

fn all_kinds(problem: &Problem) -> Vec<EstimatorKind> {
    let mut kinds = vec![
        EstimatorKind::Single { technique: 0 },
        EstimatorKind::Balance,
        EstimatorKind::Power,
        EstimatorKind::OCV,
        EstimatorKind::Ocv(OcvOptions {
            lambda: 0.0,
            penalise_intercept: false,
            penalised_cv: false,
        }),
        EstimatorKind::Ocv(OcvOptions {
            lambda: 1.0,
            penalise_intercept: true,
            penalised_cv: false,
        }),
        EstimatorKind::OCV_UNBIASED,
        EstimatorKind::OptimalMis,
    ];
    if let Some(c) = problem.control {
        kinds.push(EstimatorKind::Correlated {
            technique: c.technique,
            integral: c.integral,
        });
    }
    kinds
}

fn build(
    kinds: &[EstimatorKind],
    layout: &MixtureLayout,
) -> Result<Vec<Estimator>, EstimatorError> {
    kinds.iter().map(|k| Estimator::new(*k, layout)).collect()
}

fn finite(v: &Rgb) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[test]
fn all_zero_integrand_gives_exactly_zero() -> Result<(), EstimatorError> {
    for mut p in problems() {
        p.f = |_| [0.0; 3];
        p.control = p.control.map(|mut c| {
            c.g = |_| [0.0; 3];
            c.integral = [0.0; 3];
            c
        });
        let layout = p.layout(24)?;
        let kinds = all_kinds(&p);
        let mut est = build(&kinds, &layout)?;
        let mut out = vec![[1.0; 3]; kinds.len()];
        for r in 0..50 {
            p.estimate_all(&layout, &mut Rng::new(1, r), &mut est, &mut out)?;
            for (k, v) in kinds.iter().zip(&out) {
                assert_eq!(*v, [0.0; 3], "{} {}", p.name, k.name());
            }
        }
    }
    Ok(())
}

#[test]
fn component_with_zero_density_everywhere() -> Result<(), EstimatorError> {
    // A light behind the surface: its density is reported as zero at every sample,
    // including its own (those draws are failed/null samples). Unbiased estimators stay
    // unbiased, the others finite. Last, it is the component OCV leaves out of its
    // regressors; first, its control is a regressor and rests on the null-sample rule
    // (`w_t = 1/α_t`), without which the unbiased estimators are biased.
    for first in [false, true] {
        component_with_zero_density(first)?;
    }
    Ok(())
}

fn component_with_zero_density(first: bool) -> Result<(), EstimatorError> {
    let mut p = problem("interval-smooth").ok_or(EstimatorError::NoSamplesFor { technique: 0 })?;
    let empty = Density::Cone {
        axis: [0.0, 0.0, -1.0],
        cos_max: 2.0,
    };
    let at = if first { 0 } else { p.components.len() };
    p.components.insert(at, empty);
    p.weights.insert(at, 0.25);
    let layout = p.layout(16)?;
    let kinds = all_kinds(&p);
    let stats = common::run(&p, &layout, &kinds, 20_000, 8)?;
    for (k, s) in kinds.iter().zip(&stats) {
        let z = common::max_z(s, &p.truth);
        println!(
            "zero-density component (first: {first}): {:13} mean {:?} |z| {z:.2}",
            k.name(),
            s.mean()
        );
        assert!(finite(&s.mean()) && finite(&s.variance()), "{}", k.name());
        // (First, it is the technique of the one-technique estimators: they see no integrand.)
        let one_technique = k.info().draws == ocv_estimators::Draws::One;
        if k.is_unbiased() && !(first && one_technique) {
            assert!(z <= 4.0, "{} biased (first: {first}): |z| = {z}", k.name());
        }
    }
    // And the null draws are reported.
    let mut e = Estimator::new(EstimatorKind::OCV, &layout)?;
    p.draw(&layout, &mut Rng::new(0, 0), |s| e.add(s));
    let est = e.finish()?;
    assert_eq!(est.null as usize, layout.count(at));
    assert_eq!(est.invalid, 0);
    Ok(())
}

#[test]
fn repeated_samples_are_finite() -> Result<(), EstimatorError> {
    for p in problems() {
        let layout = p.layout(20)?;
        let kinds = all_kinds(&p);
        let mut est = build(&kinds, &layout)?;
        // Every sample is the same point, the first draw of technique 0.
        let x = p.components[0].sample([0.3, 0.7]);
        let pdfs: Vec<f64> = p.components.iter().map(|c| c.pdf(&x)).collect();
        let f = (p.f)(&x);
        let g = p.control.map_or([0.0; 3], |c| (c.g)(&x));
        for (t, _) in layout.slots() {
            let s = Sample::new(f, t, &pdfs).with_control(g);
            for e in est.iter_mut() {
                e.add(&s);
            }
        }
        let y = layout.mixture_pdf(&pdfs);
        for e in est.iter_mut() {
            let v = e.finish();
            let name = e.kind().name();
            let v = match v {
                Ok(v) => v.value,
                Err(err) => panic!("{} {name}: {err}", p.name),
            };
            assert!(finite(&v), "{} {name}: {v:?}", p.name);
            let free_ocv = matches!(e.kind(), EstimatorKind::Ocv(o) if !o.penalise_intercept);
            if free_ocv || *e.kind() == EstimatorKind::Balance {
                // No spread to fit: OCV falls back to the MIS value f / p_α.
                for c in 0..3 {
                    assert!(
                        (v[c] - f[c] / y).abs() <= 1e-9 * (f[c] / y).abs().max(1e-300),
                        "{} {name}",
                        p.name
                    );
                }
            }
        }
    }
    Ok(())
}

#[test]
fn single_component_reduces_to_importance_sampling() -> Result<(), EstimatorError> {
    let p = Problem {
        name: "one",
        description: "one component",
        components: vec![Density::Power1(1.0)],
        weights: vec![1.0],
        f: |x| [x[0] * x[0], x[0], 1.0 + x[0]],
        truth: [1.0 / 3.0, 0.5, 1.5],
        control: None,
    };
    for n in [1, 2, 10] {
        let layout = p.layout(n)?;
        let mut kinds = vec![
            EstimatorKind::Single { technique: 0 },
            EstimatorKind::Balance,
            EstimatorKind::Power,
            EstimatorKind::OCV,
            EstimatorKind::OptimalMis,
        ];
        if n % 2 == 0 {
            kinds.push(EstimatorKind::OCV_UNBIASED);
        }
        let mut est = build(&kinds, &layout)?;
        let mut out = vec![[0.0; 3]; kinds.len()];
        for r in 0..100 {
            p.estimate_all(&layout, &mut Rng::new(4, r), &mut est, &mut out)?;
            for (k, v) in kinds.iter().zip(&out) {
                for c in 0..3 {
                    assert!(
                        (v[c] - out[0][c]).abs() <= 1e-12 * out[0][c].abs(),
                        "N={n} {}: {v:?} vs {:?}",
                        k.name(),
                        out[0]
                    );
                }
            }
        }
    }
    Ok(())
}

#[test]
fn damaged_values_and_densities_are_counted_not_propagated() -> Result<(), EstimatorError> {
    let p = problem("square-triangle").ok_or(EstimatorError::NoSamplesFor { technique: 0 })?;
    let layout = p.layout(16)?;
    let kinds = all_kinds(&p);
    let mut est = build(&kinds, &layout)?;
    let mut i = 0;
    let mut pdfs_buf = Vec::new();
    p.draw(&layout, &mut Rng::new(2, 0), |s| {
        let mut s = *s;
        pdfs_buf.clear();
        pdfs_buf.extend_from_slice(s.pdfs);
        match i {
            0 => s.f = [f64::NAN, 1.0, 1.0],
            1 => s.f = [f64::INFINITY, 1.0, 1.0],
            2 => pdfs_buf[1] = f64::NAN,
            3 => pdfs_buf[2] = -1.0,
            4 => pdfs_buf[0] = f64::INFINITY,
            5 => s.g = [f64::NEG_INFINITY; 3],
            _ => {}
        }
        i += 1;
        let s = Sample {
            pdfs: &pdfs_buf,
            ..s
        };
        for e in est.iter_mut() {
            e.add(&s);
        }
    });
    for e in est.iter_mut() {
        let name = e.kind().name();
        let r = e.finish()?;
        assert!(finite(&r.value), "{name}: {:?}", r.value);
        assert_eq!(r.invalid, 6, "{name}");
    }
    Ok(())
}

#[test]
fn values_spanning_sixteen_decades() -> Result<(), EstimatorError> {
    // Every estimator is scale-equivariant (the OCV ridge fit is linear in y, whatever λ):
    // scale × the unscaled estimate, to rounding.
    let base = problem("sphere-two-lights").ok_or(EstimatorError::NoSamplesFor { technique: 0 })?;
    let layout = base.layout(32)?;
    let equivariant = [
        EstimatorKind::Single { technique: 0 },
        EstimatorKind::Balance,
        EstimatorKind::Power,
        EstimatorKind::Ocv(OcvOptions {
            lambda: 0.0,
            penalise_intercept: false,
            penalised_cv: false,
        }),
        EstimatorKind::OcvCrossFit(OcvOptions {
            lambda: 0.0,
            penalise_intercept: false,
            penalised_cv: false,
        }),
        EstimatorKind::OptimalMis,
        EstimatorKind::OCV,
        EstimatorKind::OCV_UNBIASED,
    ];
    for scale in [1e-8, 1e8] {
        let mut reference = build(&equivariant, &layout)?;
        let mut scaled = build(&equivariant, &layout)?;
        let mut ocv = Estimator::new(EstimatorKind::OCV, &layout)?;
        for r in 0..200 {
            base.draw(&layout, &mut Rng::new(6, r), |s| {
                let big = Sample {
                    f: s.f.map(|v| v * scale),
                    ..*s
                };
                for (a, b) in reference.iter_mut().zip(scaled.iter_mut()) {
                    a.add(s);
                    b.add(&big);
                }
                ocv.add(&big);
            });
            for (a, b) in reference.iter_mut().zip(scaled.iter_mut()) {
                let (va, vb) = (a.finish()?.value, b.finish()?.value);
                for c in 0..3 {
                    let want = va[c] * scale;
                    assert!(
                        (vb[c] - want).abs() <= 1e-9 * want.abs().max(1e-300 * scale),
                        "{} scale {scale}: {vb:?} vs {va:?}",
                        a.kind().name()
                    );
                }
            }
            assert!(finite(&ocv.finish()?.value));
        }
    }
    // Densities spanning decades: a light with 1 − cos θ_max = 2⁻²⁴ (p ≈ 2.7·10⁶) next to
    // cosine sampling (p ≤ 0.32), radiance 10⁸, half of it occluded (so the estimates have
    // a spread far above rounding): integral ½ L sin²θ_max.
    let tiny = Problem {
        name: "tiny-light",
        description: "a tiny bright spherical light",
        components: vec![
            Density::CosineHemisphere,
            Density::Cone {
                axis: [0.0, 0.0, 1.0],
                cos_max: TINY_COS,
            },
        ],
        weights: vec![0.5, 0.5],
        f: |w| {
            let l = if w[2] >= TINY_COS && w[0] > 0.0 {
                1e8
            } else {
                0.0
            };
            [l * w[2].max(0.0) / std::f64::consts::PI; 3]
        },
        truth: [0.5e8 * (1.0 - TINY_COS * TINY_COS); 3],
        control: None,
    };
    let layout = tiny.layout(16)?;
    let kinds = [
        EstimatorKind::Balance,
        EstimatorKind::Power,
        EstimatorKind::OCV,
        EstimatorKind::OCV_UNBIASED,
        EstimatorKind::OptimalMis,
    ];
    let stats = common::run(&tiny, &layout, &kinds, 5_000, 3)?;
    for (k, s) in kinds.iter().zip(&stats) {
        let z = common::max_z(s, &tiny.truth);
        println!(
            "tiny light {:13} mean {:.6e} truth {:.6e} |z| {z:.2}",
            k.name(),
            s.mean()[0],
            tiny.truth[0]
        );
        assert!(finite(&s.mean()));
        if k.is_unbiased() {
            assert!(z <= 4.0, "{}: |z| {z}", k.name());
        } else {
            // Consistent estimators: a sanity bound only (N = 16 leaves them some bias).
            assert!(
                common::max_relative_bias(s, &tiny.truth) < 0.02,
                "{}",
                k.name()
            );
        }
    }
    Ok(())
}

const TINY_COS: f64 = 1.0 - 1.0 / (1u64 << 24) as f64; // exact in f64

#[test]
fn malformed_calls_are_errors_and_the_estimator_recovers() -> Result<(), EstimatorError> {
    let layout = MixtureLayout::new(&[0.5, 0.5], 4)?;
    let mut e = Estimator::new(EstimatorKind::OCV, &layout)?;
    e.add(&Sample::new([1.0; 3], 5, &[1.0, 1.0]));
    assert!(matches!(
        e.finish(),
        Err(EstimatorError::TechniqueOutOfRange {
            technique: 5,
            components: 2
        })
    ));
    e.add(&Sample::new([1.0; 3], 0, &[1.0]));
    assert!(matches!(
        e.finish(),
        Err(EstimatorError::WrongPdfCount {
            expected: 2,
            got: 1
        })
    ));
    e.add(&Sample::new([1.0; 3], 0, &[1.0, 1.0]));
    assert!(matches!(
        e.finish(),
        Err(EstimatorError::CountMismatch {
            technique: 0,
            expected: 2,
            got: 1
        })
    ));
    // Recovered: a full, correct batch works.
    for t in [0, 0, 1, 1] {
        e.add(&Sample::new([2.0; 3], t, &[1.0, 1.0]));
    }
    assert_eq!(e.finish()?.value, [2.0; 3]);

    let bad = |kind: EstimatorKind, layout: &MixtureLayout| Estimator::new(kind, layout).err();
    assert!(matches!(
        bad(EstimatorKind::Single { technique: 2 }, &layout),
        Some(EstimatorError::TechniqueOutOfRange { .. })
    ));
    let with_zero = MixtureLayout::new(&[1.0, 0.0], 4)?;
    assert!(matches!(
        bad(EstimatorKind::Single { technique: 1 }, &with_zero),
        Some(EstimatorError::NoSamplesFor { technique: 1 })
    ));
    assert!(matches!(
        bad(
            EstimatorKind::OCV_UNBIASED,
            &MixtureLayout::new(&[0.9, 0.1], 4)?
        ),
        Some(EstimatorError::CrossFitNeedsTwo {
            component: 1,
            count: 1
        })
    ));
    for lambda in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            bad(
                EstimatorKind::Ocv(OcvOptions {
                    lambda,
                    penalise_intercept: false,
                    penalised_cv: false,
                }),
                &layout
            ),
            Some(EstimatorError::InvalidParameter { name: "lambda", .. })
        ));
    }
    assert!(matches!(
        bad(
            EstimatorKind::Correlated {
                technique: 0,
                integral: [f64::NAN; 3]
            },
            &layout
        ),
        Some(EstimatorError::InvalidParameter {
            name: "integral",
            ..
        })
    ));
    // Error messages say how to fix.
    let msg = EstimatorError::CrossFitNeedsTwo {
        component: 1,
        count: 1,
    }
    .to_string();
    assert!(msg.contains("raise the samples"), "{msg}");
    Ok(())
}

#[test]
fn zero_weight_components_take_no_part() -> Result<(), EstimatorError> {
    // A zero-weight component draws nothing; its density (even infinite) is ignored by the
    // mixture but still checked, and the estimate equals that of the mixture without it.
    let p = problem("interval-smooth").ok_or(EstimatorError::NoSamplesFor { technique: 0 })?;
    let with = MixtureLayout::new(&[0.5, 0.5, 0.0], 16)?;
    let without = MixtureLayout::new(&[0.5, 0.5], 16)?;
    for kind in [
        EstimatorKind::Balance,
        EstimatorKind::Power,
        EstimatorKind::OCV,
        EstimatorKind::OCV_UNBIASED,
        EstimatorKind::OptimalMis,
    ] {
        let mut a = Estimator::new(kind, &with)?;
        let mut b = Estimator::new(kind, &without)?;
        p.draw(&without, &mut Rng::new(1, 1), |s| {
            let pdfs = [s.pdfs[0], s.pdfs[1], 7.0];
            a.add(&Sample { pdfs: &pdfs, ..*s });
            b.add(s);
        });
        let (va, vb) = (a.finish()?.value, b.finish()?.value);
        for c in 0..3 {
            assert!(
                (va[c] - vb[c]).abs() <= 1e-12 * vb[c].abs(),
                "{}: {va:?} vs {vb:?}",
                kind.name()
            );
        }
    }
    Ok(())
}

/// The OCV fit (ridge regression) is linear in `y`: scaling the integrand by `c` scales
/// every OCV-family estimate by `c`, whatever λ — the ridge does not depend on the
/// integrand's units.
#[test]
fn ocv_estimates_scale_with_the_integrand() -> Result<(), EstimatorError> {
    let layout = MixtureLayout::new(&[0.5, 0.5], 16)?;
    let mut rng = Rng::new(7, 0);
    let samples: Vec<(usize, f64, [f64; 2])> = layout
        .slots()
        .map(|(t, _)| {
            let u = rng.uniform();
            let x = if t == 0 { u } else { u.sqrt() };
            (t, x * x + 0.1, [1.0, 2.0 * x])
        })
        .collect();
    for kind in [
        EstimatorKind::OCV,
        EstimatorKind::OCV_UNBIASED,
        EstimatorKind::Ocv(OcvOptions {
            lambda: 100.0,
            penalise_intercept: true,
            penalised_cv: false,
        }),
    ] {
        let estimate = |c: f64| -> Result<f64, EstimatorError> {
            let mut e = Estimator::new(kind, &layout)?;
            for (t, f, p) in &samples {
                e.add(&Sample::new([c * f; 3], *t, p));
            }
            Ok(e.finish()?.value[0])
        };
        let base = estimate(1.0)?;
        for c in [1e-12, 1e-6, 1e6, 1e12] {
            let scaled = estimate(c)? / c;
            assert!(
                (scaled - base).abs() <= 1e-12 * base.abs(),
                "{}: estimate of {c}·f is {c} × {scaled}, of f {base}",
                kind.name()
            );
        }
    }
    Ok(())
}
