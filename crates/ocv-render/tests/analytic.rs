//! Image tests against closed-form answers, with noise-aware tolerances (4 standard errors
//! of the mean over the pixels used):
//! - a camera inside a closed, uniformly emitting diffuse sphere: `L = Le (1 + ρ)`;
//! - a diffuse plane under a rectangle light and under a disk light: `L = ρ E / π` with
//!   the irradiance `E` in closed form;
//!
//! The image is also bit-identical for 1, 2 and 3 threads.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use std::f64::consts::PI;

use ocv_render::image::Image;
use ocv_render::integrator::Integrator;
use ocv_render::render::render;

fn stats(img: &Image, pixels: impl Iterator<Item = usize>) -> ([f64; 3], [f64; 3]) {
    let (mut s, mut s2, mut n) = ([0.0; 3], [0.0; 3], 0.0);
    for i in pixels {
        for c in 0..3 {
            s[c] += img.data[i][c];
            s2[c] += img.data[i][c] * img.data[i][c];
        }
        n += 1.0;
    }
    let mean = s.map(|v| v / n);
    let se = [0, 1, 2].map(|c| ((s2[c] / n - mean[c] * mean[c]).max(0.0) / n).sqrt());
    (mean, se)
}

fn assert_close(what: &str, mean: [f64; 3], se: [f64; 3], want: [f64; 3]) {
    for c in 0..3 {
        // 4 standard errors, plus 1e-6 relative for the ray-offset epsilons (these
        // estimators can be exact, with zero variance).
        let tol = 4.0 * se[c] + 1e-6 * want[c].abs();
        assert!(
            (mean[c] - want[c]).abs() <= tol,
            "{what}: channel {c}: {} vs {} (tolerance {tol})",
            mean[c],
            want[c]
        );
    }
}

fn integrator(e: u32, b: u32) -> String {
    format!(
        r#"<integrator type="direct"><integer name="emitter_samples" value="{e}"/><integer name="bsdf_samples" value="{b}"/></integrator>"#
    )
}

#[test]
fn inside_an_emitting_sphere() {
    let (le, rho) = ([1.0, 2.0, 0.5], 0.6);
    for (e, b) in [(1, 1), (1, 0), (0, 1), (3, 2)] {
        let xml = format!(
            r#"<scene version="3.0.0">{}
            <sensor type="perspective"><float name="fov" value="90"/>
                <transform name="to_world"><lookat origin="0.3,0.2,0" target="1,0.5,0.2" up="0,1,0"/></transform>
                <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/><rfilter type="box"/></film>
                <sampler type="independent"><integer name="sample_count" value="4"/></sampler></sensor>
            <shape type="sphere"><float name="radius" value="3"/><boolean name="flip_normals" value="true"/>
                <bsdf type="diffuse"><float name="reflectance" value="{rho}"/></bsdf>
                <emitter type="area"><rgb name="radiance" value="{}, {}, {}"/></emitter></shape>
            </scene>"#,
            integrator(e, b),
            le[0],
            le[1],
            le[2]
        );
        let scene = common::scene(&xml);
        let (img, st) = render(
            &scene,
            &Integrator::from_scene(&scene).unwrap(),
            2,
            0,
            &|_, _| {},
        )
        .unwrap();
        assert_eq!(st.invalid, 0);
        let (mean, se) = stats(&img, 0..img.data.len());
        let want = le.map(|l| l * (1.0 + rho));
        println!("sphere e={e} b={b}: {mean:?} ± {se:?}, expected {want:?}");
        assert_close(&format!("sphere e={e} b={b}"), mean, se, want);
    }
}

/// Irradiance at a point on the axis below the centre of a parallel rectangle of
/// half-sizes `a`, `b` at height `h`, radiance `l` (four corner form factors).
fn rectangle_irradiance(a: f64, b: f64, h: f64, l: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let f = (x / (1.0 + x * x).sqrt() * (y / (1.0 + x * x).sqrt()).atan()
        + y / (1.0 + y * y).sqrt() * (x / (1.0 + y * y).sqrt()).atan())
        / (2.0 * PI);
    4.0 * f * PI * l
}

fn plane_scene(light: &str, e: u32, b: u32) -> String {
    format!(
        r#"<scene version="3.0.0">{}
        <sensor type="perspective"><float name="fov" value="0.2"/>
            <transform name="to_world"><lookat origin="4,0,1.5" target="0,0,0" up="0,0,1"/></transform>
            <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="64"/></sampler></sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
            <bsdf type="diffuse"><float name="reflectance" value="0.5"/></bsdf></shape>
        {light}
        </scene>"#,
        integrator(e, b)
    )
}

#[test]
fn plane_under_a_rectangle_light() {
    let (a, b, h, l) = (0.6, 0.4, 1.0, 3.0);
    // Rectangle [-1,1]² scaled to half-sizes a, b, flipped to face down (−z), at height h.
    let light = format!(
        r#"<shape type="rectangle"><transform name="to_world"><scale x="{a}" y="{b}" z="1"/><rotate x="1" angle="180"/><translate z="{h}"/></transform>
           <emitter type="area"><rgb name="radiance" value="{l}"/></emitter></shape>"#
    );
    let want = 0.5 * rectangle_irradiance(a, b, h, l) / PI;
    for (e, bs) in [(1, 1), (1, 0), (0, 1)] {
        let scene = common::scene(&plane_scene(&light, e, bs));
        let (img, _) = render(
            &scene,
            &Integrator::from_scene(&scene).unwrap(),
            2,
            0,
            &|_, _| {},
        )
        .unwrap();
        let (mean, se) = stats(&img, 0..img.data.len());
        println!(
            "rectangle e={e} b={bs}: {:.6} ± {:.6}, expected {want:.6}",
            mean[0], se[0]
        );
        assert_close("rectangle", mean, se, [want; 3]);
    }
}

#[test]
fn plane_under_a_disk_light() {
    let (r, h, l) = (0.7, 1.2, 2.0);
    let light = format!(
        r#"<shape type="disk"><transform name="to_world"><scale value="{r}"/><rotate x="1" angle="180"/><translate z="{h}"/></transform>
           <emitter type="area"><rgb name="radiance" value="{l}"/></emitter></shape>"#
    );
    let e_disk = PI * l * r * r / (h * h + r * r);
    let want = 0.5 * e_disk / PI;
    for (e, bs) in [(1, 1), (2, 0), (0, 2)] {
        let scene = common::scene(&plane_scene(&light, e, bs));
        let (img, _) = render(
            &scene,
            &Integrator::from_scene(&scene).unwrap(),
            2,
            0,
            &|_, _| {},
        )
        .unwrap();
        let (mean, se) = stats(&img, 0..img.data.len());
        println!(
            "disk e={e} b={bs}: {:.6} ± {:.6}, expected {want:.6}",
            mean[0], se[0]
        );
        assert_close("disk", mean, se, [want; 3]);
    }
}

#[test]
fn same_bits_for_any_thread_count() {
    let light = r#"<shape type="sphere"><point name="center" x="0" y="0" z="1"/><float name="radius" value="0.3"/><emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>"#;
    let xml = plane_scene(light, 1, 1)
        .replace(r#"value="0.2""#, r#"value="40""#)
        .replace(r#"<rfilter type="box"/>"#, r#"<rfilter type="gaussian"/>"#);
    let scene = common::scene(&xml);
    let (a, _) = render(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        1,
        0,
        &|_, _| {},
    )
    .unwrap();
    let (b, _) = render(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        2,
        0,
        &|_, _| {},
    )
    .unwrap();
    let (c, _) = render(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        3,
        0,
        &|_, _| {},
    )
    .unwrap();
    assert!(a
        .data
        .iter()
        .zip(&b.data)
        .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits)));
    assert!(a
        .data
        .iter()
        .zip(&c.data)
        .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits)));
    assert!(a.mean()[0] > 0.0);
    // A different stream gives different numbers.
    let (d, _) = render(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        2,
        1,
        &|_, _| {},
    )
    .unwrap();
    assert!(a.data != d.data);
}
