//! Statistical tests of every light's sampling: chi-square of `sample_direction` against
//! the light's solid-angle density, the density integrates to one over the sphere
//! (rectangles, disks, spheres from outside and inside, and a cube light that rays cross
//! twice), and the density a sample reports equals the density the scene computes for its
//! direction (for convex lights; for the cube it is one crossing's share).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use std::f64::consts::PI;

use ocv_estimators::testbed::Rng;
use ocv_render::math::Vec3;

fn light_scene(shape: &str) -> String {
    format!(
        r#"<scene version="3.0.0">
            <shape type="rectangle"><transform name="to_world"><scale value="0.01"/><translate x="0" y="0" z="-30"/></transform></shape>
            {shape}
        </scene>"#
    )
}

fn cases() -> Vec<(&'static str, String, Vec3)> {
    let emit = r#"<emitter type="area"><rgb name="radiance" value="1"/></emitter>"#;
    vec![
        (
            "rectangle",
            light_scene(&format!(
                r#"<shape type="rectangle"><transform name="to_world"><scale x="1.5" y="0.8" z="1"/><rotate x="1" angle="200"/><translate z="1.2"/></transform>{emit}</shape>"#
            )),
            Vec3::new(0.2, 0.1, 0.0),
        ),
        (
            "disk",
            light_scene(&format!(
                r#"<shape type="disk"><transform name="to_world"><scale value="1.2"/><rotate y="1" angle="160"/><translate x="0.3" z="1"/></transform>{emit}</shape>"#
            )),
            Vec3::ZERO,
        ),
        (
            "sphere outside",
            light_scene(&format!(
                r#"<shape type="sphere"><point name="center" x="0.5" y="0" z="2"/><float name="radius" value="1"/>{emit}</shape>"#
            )),
            Vec3::ZERO,
        ),
        (
            "sphere inside",
            light_scene(&format!(
                r#"<shape type="sphere"><point name="center" x="0.5" y="0" z="0.3"/><float name="radius" value="2"/><boolean name="flip_normals" value="true"/>{emit}</shape>"#
            )),
            Vec3::ZERO,
        ),
        (
            "envmap (sky with a sun, rotated)",
            light_scene(&format!(
                r#"<emitter type="envmap"><string name="filename" value="{}/../../scenes/crosscheck/sky.exr"/><transform name="to_world"><rotate x="1" angle="70"/><rotate y="1" angle="20"/></transform></emitter>"#,
                env!("CARGO_MANIFEST_DIR")
            )),
            Vec3::new(0.3, -0.2, 0.5),
        ),
        (
            "cube (two crossings)",
            light_scene(&format!(
                r#"<shape type="cube"><transform name="to_world"><scale value="0.7"/><rotate x="1" y="1" angle="30"/><translate z="1.5"/></transform>{emit}</shape>"#
            )),
            Vec3::new(0.1, 0.0, 0.0),
        ),
    ]
}

#[test]
fn light_sampling_matches_its_density() {
    let mut failures = Vec::new();
    for (name, xml, p) in cases() {
        let scene = common::scene(&xml);
        let e = 0;
        let r = common::chi2_test(
            300_000,
            3,
            48,
            |u, _| {
                scene.emitters[e]
                    .sample_direction(&scene.geometry, p, u)
                    .map(|s| s.d)
            },
            |d| scene.emitter_pdf(e, p, d),
        );
        println!(
            "{name:22} chi2 {:8.1} dof {:3} p {:.3e} ∫pdf (quadrature) {:.4} failed {}",
            r.chi2, r.dof, r.p, r.integral, r.failed
        );
        if r.p < 1e-5 {
            failures.push(format!("{name}: p = {:.2e}", r.p));
        }
        if r.failed > 0 {
            failures.push(format!("{name}: {} failed draws", r.failed));
        }
        if (r.integral - 1.0).abs() > 0.01 {
            failures.push(format!(
                "{name}: density integrates to {} by quadrature",
                r.integral
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn density_integrates_to_one_monte_carlo() {
    // ∫ p(d) dω = E[p(d) / q(d)] with d uniform on the sphere (q = 1/4π).
    for (name, xml, p) in cases() {
        let scene = common::scene(&xml);
        let mut rng = Rng::new(21, 0);
        let n = 2_000_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = 1.0 - 2.0 * rng.uniform();
            let d = common::dir(z, 2.0 * PI * rng.uniform());
            let v = scene.emitter_pdf(0, p, d) * 4.0 * PI;
            s += v;
            s2 += v * v;
        }
        let mean = s / n as f64;
        let se = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
        println!("{name:22} ∫pdf = {mean:.4} ± {se:.4}");
        assert!(
            (mean - 1.0).abs() <= 4.0 * se,
            "{name}: ∫pdf = {mean} ± {se}"
        );
    }
}

#[test]
fn reported_density_matches_the_scene_density() {
    for (name, xml, p) in cases() {
        let scene = common::scene(&xml);
        let mut rng = Rng::new(2, 0);
        for _ in 0..5000 {
            let u = [rng.uniform(), rng.uniform()];
            let Some(s) = scene.emitters[0].sample_direction(&scene.geometry, p, u) else {
                panic!("{name}: failed draw")
            };
            let total = scene.emitter_pdf(0, p, s.d);
            if name.starts_with("cube") {
                assert!(
                    s.pdf <= total * (1.0 + 1e-9),
                    "{name}: one crossing {} exceeds the total {total}",
                    s.pdf
                );
            } else {
                assert!(
                    (s.pdf - total).abs() <= 1e-6 * total,
                    "{name}: sampled pdf {} vs density {total}",
                    s.pdf
                );
            }
            assert!(s.weight.is_finite());
        }
    }
}
