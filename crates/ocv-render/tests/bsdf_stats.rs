//! Statistical tests of every BSDF: chi-square of `sample` against `pdf`, the sampled pdf
//! equals `pdf()`, the weight equals `eval/pdf`, `pdf` integrates to at most 1, and the
//! white furnace (albedo ≤ 1; exactly 1 for a white Lambertian).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use ocv_estimators::testbed::Rng;
use ocv_render::bitmap::{Bitmap, FilterType, WrapMode};
use ocv_render::bsdf::conductor::Ior;
use ocv_render::bsdf::microfacet::{Kind, Microfacet};
use ocv_render::bsdf::{
    Blend, Bsdf, BumpMap, Diffuse, Mask, NormalMap, Plastic, RoughConductor, RoughDielectric,
    RoughPlastic, ShadingPoint, TwoSided,
};
use ocv_render::math::{Color, Transform, Vec3};
use ocv_render::texture::Texture;
use std::sync::Arc;

fn rough(kind: Kind, au: f64, av: f64, visible: bool) -> Bsdf {
    Bsdf::RoughConductor(RoughConductor {
        distribution: Microfacet {
            kind,
            alpha_u: au,
            alpha_v: av,
            sample_visible: visible,
        },
        alpha_textures: None,
        ior: Ior::None,
        specular_reflectance: Texture::Constant(Color::ONE),
    })
}

fn cases() -> Vec<(&'static str, Bsdf)> {
    let diffuse = Bsdf::Diffuse(Diffuse {
        reflectance: Texture::Constant(Color::ONE),
    });
    let glass = |kind: Kind, alpha: f64| {
        Bsdf::RoughDielectric(RoughDielectric {
            distribution: Microfacet {
                kind,
                alpha_u: alpha,
                alpha_v: alpha,
                sample_visible: true,
            },
            alpha_textures: None,
            eta: 1.5,
            specular_reflectance: Texture::Constant(Color::ONE),
            specular_transmittance: Texture::Constant(Color::ONE),
        })
    };
    // A normal map tilted 30° (constant), and a height ramp whose slope tilts the normal
    // by about 35°: the perturbed frames must keep every property.
    let tilted = |nested: Bsdf| {
        let n = Vec3::new(0.4, -0.3, 0.75f64.sqrt()).normalize();
        Bsdf::NormalMap(NormalMap {
            normalmap: Texture::Constant(Color::new(
                (n.x + 1.0) / 2.0,
                (n.y + 1.0) / 2.0,
                (n.z + 1.0) / 2.0,
            )),
            nested: Arc::new(nested),
            flip_invalid_normals: true,
            use_shadowing_function: true,
        })
    };
    let ramp = Texture::Bitmap(Box::new(Bitmap::new(
        4,
        4,
        (0..16)
            .map(|i| Color::splat(0.7 * (((i % 4) + (i / 4)) as f64) / 4.0))
            .collect(),
        FilterType::Bilinear,
        WrapMode::Clamp,
        Transform::IDENTITY,
    )));
    let bumped = |nested: Bsdf| {
        Bsdf::BumpMap(BumpMap {
            height: ramp.clone(),
            scale: 1.0,
            nested: Arc::new(nested),
            flip_invalid_normals: true,
            use_shadowing_function: true,
        })
    };
    vec![
        (
            "mask diffuse 0.3",
            Bsdf::Mask(Mask {
                opacity: Texture::Constant(Color::splat(0.3)),
                nested: Arc::new(diffuse.clone()),
            }),
        ),
        ("normalmap diffuse", tilted(diffuse.clone())),
        (
            "normalmap ggx 0.3",
            tilted(rough(Kind::Ggx, 0.3, 0.3, true)),
        ),
        ("bumpmap diffuse", bumped(diffuse.clone())),
        (
            "bumpmap roughplastic",
            bumped(Bsdf::RoughPlastic(RoughPlastic::new(
                Microfacet {
                    kind: Kind::Beckmann,
                    alpha_u: 0.2,
                    alpha_v: 0.2,
                    sample_visible: true,
                },
                Texture::Constant(Color::new(0.8, 0.5, 0.2)),
                Texture::Constant(Color::ONE),
                1.49,
                false,
            ))),
        ),
        ("roughdielectric ggx 0.3", glass(Kind::Ggx, 0.3)),
        ("roughdielectric beckmann 0.15", glass(Kind::Beckmann, 0.15)),
        ("diffuse", diffuse.clone()),
        (
            "twosided diffuse",
            Bsdf::TwoSided(TwoSided {
                front: Arc::new(diffuse.clone()),
                back: Arc::new(diffuse),
            }),
        ),
        (
            // Rough on both sides (its flag asks both): from below it mirrors the back.
            "twosided ggx/roughplastic",
            Bsdf::TwoSided(TwoSided {
                front: Arc::new(rough(Kind::Ggx, 0.3, 0.3, true)),
                back: Arc::new(checkers_plastic()),
            }),
        ),
        ("beckmann 0.3", rough(Kind::Beckmann, 0.3, 0.3, true)),
        (
            "beckmann aniso 0.15/0.5",
            rough(Kind::Beckmann, 0.15, 0.5, true),
        ),
        ("ggx 0.2 visible", rough(Kind::Ggx, 0.2, 0.2, true)),
        ("ggx 0.5 full NDF", rough(Kind::Ggx, 0.5, 0.5, false)),
        (
            "ggx aniso 0.1/0.4 visible",
            rough(Kind::Ggx, 0.1, 0.4, true),
        ),
        (
            "plastic",
            Bsdf::Plastic(Plastic::new(
                Texture::Constant(Color::new(0.8, 0.5, 0.2)),
                Texture::Constant(Color::ONE),
                1.49,
                false,
            )),
        ),
        (
            "plastic nonlinear",
            Bsdf::Plastic(Plastic::new(
                Texture::Constant(Color::splat(0.9)),
                Texture::Constant(Color::splat(0.5)),
                1.9,
                true,
            )),
        ),
        (
            "roughplastic beckmann 0.2",
            Bsdf::RoughPlastic(RoughPlastic::new(
                Microfacet {
                    kind: Kind::Beckmann,
                    alpha_u: 0.2,
                    alpha_v: 0.2,
                    sample_visible: true,
                },
                Texture::Constant(Color::new(0.8, 0.5, 0.2)),
                Texture::Constant(Color::ONE),
                1.49,
                false,
            )),
        ),
        (
            "roughplastic ggx 0.1 nonlinear",
            Bsdf::RoughPlastic(RoughPlastic::new(
                Microfacet {
                    kind: Kind::Ggx,
                    alpha_u: 0.1,
                    alpha_v: 0.1,
                    sample_visible: true,
                },
                Texture::Constant(Color::splat(0.9)),
                Texture::Constant(Color::splat(0.6)),
                1.7,
                true,
            )),
        ),
        (
            "blend diffuse/ggx",
            Bsdf::Blend(Blend {
                weight: Texture::Constant(Color::splat(0.35)),
                b0: Arc::new(Bsdf::Diffuse(Diffuse {
                    reflectance: Texture::Constant(Color::ONE),
                })),
                b1: Arc::new(rough(Kind::Ggx, 0.3, 0.3, true)),
            }),
        ),
    ]
}

fn wos() -> Vec<Vec3> {
    vec![
        Vec3::new(0.0, 0.0, 1.0),
        common::dir(0.7, 0.3),
        common::dir(0.25, 2.0),
        common::dir(-0.6, 1.0), // from below: only twosided answers
    ]
}

#[test]
fn sampling_matches_pdf_chi_square() {
    let mut failures = Vec::new();
    for (name, bsdf) in cases() {
        for (k, wo) in wos().into_iter().enumerate() {
            let r = common::chi2_test(
                200_000,
                k as u64 + 1,
                10,
                // Dirac lobes have no density: their draws count as "failed" for the test.
                |u, u1| {
                    bsdf.sample(&ShadingPoint::flat([0.5, 0.5]), wo, u1, u)
                        .filter(|s| !s.delta)
                        .map(|s| s.wi)
                },
                |wi| bsdf.pdf(&ShadingPoint::flat([0.5, 0.5]), wo, wi),
            );
            println!(
                "{name:28} wo {k}: chi2 {:9.1} dof {:3} p {:.3e} ∫pdf {:.4} failed {}",
                r.chi2, r.dof, r.p, r.integral, r.failed
            );
            if r.p < 1e-5 {
                failures.push(format!("{name} wo {k}: p = {:.2e}", r.p));
            }
            if r.integral > 1.0 + 0.01 {
                failures.push(format!("{name} wo {k}: pdf integrates to {}", r.integral));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn sampled_pdf_and_weight_agree_with_pdf_and_eval() {
    for (name, bsdf) in cases() {
        for wo in wos() {
            let mut rng = Rng::new(5, 0);
            for _ in 0..20_000 {
                let u = [rng.uniform(), rng.uniform()];
                let Some(s) = bsdf.sample(&ShadingPoint::flat([0.5, 0.5]), wo, rng.uniform(), u)
                else {
                    continue;
                };
                if s.delta {
                    continue;
                }
                let pdf = bsdf.pdf(&ShadingPoint::flat([0.5, 0.5]), wo, s.wi);
                assert!(
                    (s.pdf - pdf).abs() <= 1e-9 * pdf.max(1.0),
                    "{name}: sampled pdf {} vs pdf() {pdf}",
                    s.pdf
                );
                let w = bsdf.eval(&ShadingPoint::flat([0.5, 0.5]), wo, s.wi) / pdf;
                for c in 0..3 {
                    assert!(
                        (s.weight[c] - w[c]).abs() <= 1e-9 * w[c].abs().max(1.0),
                        "{name}: weight {:?} vs eval/pdf {w:?}",
                        s.weight
                    );
                }
                assert!((s.wi.length() - 1.0).abs() < 1e-9);
            }
        }
    }
}

/// `n` shading points at random uv, each with a direction to evaluate at: every other one
/// sampled from `bsdf` (skipped where it samples none), the rest uniform over the whole
/// sphere (zero values, the other side). The same points for the same `seed`.
fn directions(bsdf: &Bsdf, wo: Vec3, seed: u64, n: usize) -> Vec<(ShadingPoint, Vec3)> {
    let mut rng = Rng::new(seed, 0);
    (0..n)
        .filter_map(|i| {
            let at = ShadingPoint::flat([rng.uniform(), rng.uniform()]);
            let wi = if i % 2 == 0 {
                bsdf.sample(&at, wo, rng.uniform(), [rng.uniform(), rng.uniform()])?
                    .wi
            } else {
                common::dir(
                    2.0 * rng.uniform() - 1.0,
                    std::f64::consts::TAU * rng.uniform(),
                )
            };
            Some((at, wi))
        })
        .collect()
}

/// `eval_pdf` is the fused form of `eval` and `pdf` (one half vector, one `D(m)`, one
/// perturbed frame): it must return their values bit for bit, on directions the BSDF
/// samples and on directions all over the sphere (zero values, the other side).
#[test]
fn eval_pdf_is_eval_and_pdf_bit_for_bit() {
    let mut checked = 0;
    for (name, bsdf) in cases() {
        for wo in wos() {
            for (at, wi) in directions(&bsdf, wo, 11, 4000) {
                let (f, p) = bsdf.eval_pdf(&at, wo, wi);
                let (f1, p1) = (bsdf.eval(&at, wo, wi), bsdf.pdf(&at, wo, wi));
                assert_eq!(
                    p.to_bits(),
                    p1.to_bits(),
                    "{name}: pdf {p} vs {p1} at wo {wo:?} wi {wi:?}"
                );
                for c in 0..3 {
                    assert_eq!(
                        f[c].to_bits(),
                        f1[c].to_bits(),
                        "{name}: eval {f:?} vs {f1:?} at wo {wo:?} wi {wi:?}"
                    );
                }
                checked += usize::from(p > 0.0);
            }
        }
    }
    // Most pairs must have a density, or the comparison says little.
    assert!(checked > 50_000, "only {checked} pairs with a density");
}

/// The rough plastic of the paper's checkers floor (built-in `checkers.xml`).
fn checkers_plastic() -> Bsdf {
    Bsdf::RoughPlastic(RoughPlastic::new(
        Microfacet {
            kind: Kind::Ggx,
            alpha_u: 0.3,
            alpha_v: 0.3,
            sample_visible: true,
        },
        Texture::Constant(Color::new(0.55, 0.25, 0.2)),
        Texture::Constant(Color::ONE),
        1.49,
        false,
    ))
}

/// A BSDF whose `sample_is_eval_pdf()` says so samples exactly what its `eval_pdf` gives
/// at the drawn direction: density bit for bit, weight `value / pdf` bit for bit (a blend
/// of weight 0 or 1 keeps such a nested BSDF's sample instead of evaluating it again).
/// Blends of weight 0, 1 and between over rough plastic are among the cases.
#[test]
fn a_sample_that_says_so_is_its_eval_pdf_bit_for_bit() {
    let plastic = checkers_plastic();
    let mut all = cases();
    for (name, w) in [("blend 0", 0.0), ("blend 1", 1.0), ("blend 0.6", 0.6)] {
        all.push((
            name,
            Bsdf::Blend(Blend {
                weight: Texture::Constant(Color::splat(w)),
                b0: Arc::new(rough(Kind::Beckmann, 0.2, 0.2, true)),
                b1: Arc::new(plastic.clone()),
            }),
        ));
    }
    let mut checked = 0;
    for (name, bsdf) in all.iter().filter(|(_, b)| b.sample_is_eval_pdf()) {
        for wo in wos() {
            let mut rng = Rng::new(17, 0);
            for _ in 0..4000 {
                let at = ShadingPoint::flat([rng.uniform(), rng.uniform()]);
                let Some(s) = bsdf.sample(&at, wo, rng.uniform(), [rng.uniform(), rng.uniform()])
                else {
                    continue;
                };
                if s.delta {
                    continue;
                }
                let (value, pdf) = bsdf.eval_pdf(&at, wo, s.wi);
                let weight = value / pdf;
                assert_eq!(
                    (s.pdf.to_bits(), s.weight.to_array().map(f64::to_bits)),
                    (pdf.to_bits(), weight.to_array().map(f64::to_bits)),
                    "{name}: sampled {:?} against eval_pdf's {:?} at wo {wo:?} wi {:?}",
                    (s.weight, s.pdf),
                    (weight, pdf),
                    s.wi
                );
                checked += 1;
            }
        }
    }
    // Rough conductors, rough plastics, blends and a two-sided pair of them.
    assert!(checked > 40_000, "only {checked} samples checked");
    let flagged: Vec<&str> = all
        .iter()
        .filter(|(_, b)| b.sample_is_eval_pdf())
        .map(|(name, _)| *name)
        .collect();
    assert!(
        flagged.contains(&"twosided ggx/roughplastic") && !flagged.contains(&"twosided diffuse"),
        "a twosided BSDF's flag is its nested BSDFs': flagged {flagged:?}"
    );
}

/// A blend whose weight is 0 or 1 (a checkerboard of two materials) evaluates only the
/// BSDF it weighs, and is that BSDF at the point (`at_point`, what `dms` evaluates): its
/// value and density must still be `b0 · (1 − w) + b1 · w` of its nested BSDFs bit for
/// bit, for a weight of 0, of 1 and between, on sampled directions and directions all
/// over the sphere.
#[test]
fn blend_is_its_weighted_sum_bit_for_bit() {
    let plastic = checkers_plastic();
    let diffuse = Bsdf::Diffuse(Diffuse {
        reflectance: Texture::Constant(Color::splat(0.6)),
    });
    let mut checked = [0usize; 3];
    for (k, w) in [0.0, 1.0, 0.35].into_iter().enumerate() {
        let blend = Bsdf::Blend(Blend {
            weight: Texture::Constant(Color::splat(w)),
            b0: Arc::new(diffuse.clone()),
            b1: Arc::new(plastic.clone()),
        });
        for wo in wos() {
            for (at, wi) in directions(&blend, wo, 13, 4000) {
                let (f0, p0) = (diffuse.eval(&at, wo, wi), diffuse.pdf(&at, wo, wi));
                let (f1, p1) = (plastic.eval(&at, wo, wi), plastic.pdf(&at, wo, wi));
                let (f, p) = (f0 * (1.0 - w) + f1 * w, p0 * (1.0 - w) + p1 * w);
                let (fb, pb) = blend.eval_pdf(&at, wo, wi);
                // What the blend evaluates as at the point: the nested BSDF it weighs.
                let resolved = blend.at_point(&at);
                let expected: &Bsdf = match k {
                    0 => &diffuse,
                    1 => &plastic,
                    _ => &blend,
                };
                assert_eq!(resolved, expected, "weight {w}");
                for (what, got) in [
                    ("eval_pdf", (fb, pb)),
                    (
                        "eval, pdf",
                        (blend.eval(&at, wo, wi), blend.pdf(&at, wo, wi)),
                    ),
                    ("at_point's eval_pdf", resolved.eval_pdf(&at, wo, wi)),
                ] {
                    assert_eq!(
                        (got.1.to_bits(), got.0.to_array().map(f64::to_bits)),
                        (p.to_bits(), f.to_array().map(f64::to_bits)),
                        "weight {w}, {what}: {got:?} against {:?} at wo {wo:?} wi {wi:?}",
                        (f, p)
                    );
                }
                checked[k] += usize::from(p > 0.0);
            }
        }
    }
    assert!(
        checked.iter().all(|&n| n > 8000),
        "pairs with a density: {checked:?}"
    );
}

#[test]
fn white_furnace() {
    for (name, bsdf) in cases() {
        for wo in wos() {
            let mut rng = Rng::new(9, 0);
            let n = 100_000;
            let mut sum = 0.0;
            let mut sum2 = 0.0;
            for _ in 0..n {
                let u = [rng.uniform(), rng.uniform()];
                let w = bsdf
                    .sample(&ShadingPoint::flat([0.5, 0.5]), wo, rng.uniform(), u)
                    .map_or(0.0, |s| s.weight.r);
                sum += w;
                sum2 += w * w;
            }
            let mean = sum / n as f64;
            let se = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
            println!("{name:28} wo.z {:+.2}: albedo {mean:.4} ± {se:.4}", wo.z);
            // A dielectric's radiance-mode albedo is ≤ 1 from outside and ≤ η² (1.5²) from
            // inside, where refraction concentrates radiance (Mitsuba's radiance scale).
            let dielectric = name.starts_with("roughdielectric");
            let bound = if dielectric && wo.z < 0.0 { 2.25 } else { 1.0 };
            assert!(
                mean <= bound + 4.0 * se + 1e-12,
                "{name}: albedo {mean} > {bound}"
            );
            if dielectric && wo.z > 0.0 {
                // From outside: about F + (1 − F)/η² (transmitted radiance is divided by
                // η² = 2.25), less what shadowing and masking lose.
                assert!(mean > 0.4, "{name}: albedo {mean} from wo.z {}", wo.z);
            }
            let lambertian = name == "diffuse" || name == "twosided diffuse";
            if lambertian && (wo.z > 0.0 || name.contains("twosided")) {
                assert!(
                    (mean - 1.0).abs() < 1e-12,
                    "{name}: white Lambertian albedo {mean}"
                );
            }
            // A mask lets 1 − opacity through from either side (weight 1), on top of what
            // its nested BSDF reflects: the white furnace is then exactly 1 from above.
            if name.starts_with("mask") {
                let want = if wo.z > 0.0 { 1.0 } else { 0.7 };
                assert!(
                    (mean - want).abs() < 4.0 * se + 1e-12,
                    "{name}: albedo {mean}, want {want}"
                );
            }
            if wo.z < 0.0 && !name.contains("twosided") && !dielectric && !name.starts_with("mask")
            {
                assert_eq!(mean, 0.0, "{name}: one-sided BSDF reflects from below");
            }
        }
    }
}
