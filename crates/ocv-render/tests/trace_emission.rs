//! Emission-only tracing (`trace_emission`: the nearest emitter from the BVH over the
//! emitters alone, then one occlusion test up to it) finds exactly what a full trace
//! finds: the same emitter, radiance, hit point and normals, bit for bit, on rays from anywhere and on
//! rays leaving surfaces as `direct` and `dms` spawn them. Scenes with area lights behind
//! occluders, sphere and disk lights, a small emissive mesh, an environment, point lights
//! only, the built-in scenes, and a mesh light too large to be looked for first (then
//! the full trace, whose light densities are checked against every triangle).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use std::path::Path;

use ocv_estimators::testbed::Rng;
use ocv_render::integrator::emitter_sampling::{
    emitting_spheres, trace, trace_emission, trace_emission_at, EmittersAt,
};
use ocv_render::math::{Ray, Vec3};
use ocv_render::scene::{load_file, LoadOptions, Scene};

/// How the rays of one check ended, by the full trace.
#[derive(Debug, Default)]
struct Outcomes {
    /// Reached an emitting surface.
    surface: usize,
    /// Left the scene into the environment.
    environment: usize,
    /// Reached nothing that emits (a surface that does not, or nothing at all).
    nothing: usize,
}

fn random_ray(scene: &Scene, rng: &mut Rng, i: usize) -> Ray {
    let d = common::dir(
        rng.uniform() * 2.0 - 1.0,
        rng.uniform() * std::f64::consts::TAU,
    );
    if i.is_multiple_of(2) {
        // From a surface, as the integrators spawn BSDF rays: the hit of a ray from
        // outside, pushed off it.
        let o = Vec3::new(
            rng.uniform() * 4.0 - 2.0,
            rng.uniform() * 4.0 - 2.0,
            rng.uniform() * 4.0 - 2.0,
        );
        let aim = Ray::new(
            o,
            (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.5 - o).normalize(),
        );
        if let Some(h) = scene.intersect(&aim) {
            return Scene::spawn_ray(h.sp.p, h.sp.ng, d);
        }
    }
    let o = Vec3::new(
        rng.uniform() * 3.0 - 1.5,
        rng.uniform() * 3.0 - 1.5,
        rng.uniform() * 3.0 - 1.5,
    );
    let emitting: Vec<usize> = (0..scene.shapes.len())
        .filter(|&s| scene.shapes[s].emitter.is_some())
        .collect();
    let mut ray = if i % 4 == 1 && !emitting.is_empty() {
        // At a point of a light (then often reached, or blocked on the way).
        let s = emitting[(rng.uniform() * emitting.len() as f64) as usize % emitting.len()];
        let q = scene.geometry[s]
            .sample_area([rng.uniform(), rng.uniform()])
            .p;
        Ray::new(o, (q - o).normalize())
    } else {
        Ray::new(o, d)
    };
    if i % 7 == 3 {
        ray.t_max = 0.2 + rng.uniform();
    }
    ray
}

/// Compares the two ways on `rays` random rays of `scene`.
fn check(scene: &Scene, rays: usize, label: &str) -> Outcomes {
    let mut rng = Rng::new(29, 0);
    let mut seen = Outcomes::default();
    for i in 0..rays {
        let ray = random_ray(scene, &mut rng, i);
        let full = trace(scene, &ray);
        let want = full.emission.map(|(e, le)| (e, le, full.hit));
        let got = trace_emission(scene, &ray);
        match (&got, &want) {
            (None, None) => seen.nothing += 1,
            (Some((e, le, hit)), Some((we, wle, whit))) => {
                assert_eq!(e, we, "{label}: ray {i}: emitter");
                assert_eq!(
                    le.to_array().map(f64::to_bits),
                    wle.to_array().map(f64::to_bits),
                    "{label}: ray {i}: radiance"
                );
                match (hit, whit) {
                    (Some(h), Some(w)) => {
                        // The point and normals of the full trace's surface, to the bit.
                        let bits = |v: ocv_render::math::Vec3| v.to_array().map(f64::to_bits);
                        assert_eq!(bits(h.p), bits(w.sp.p), "{label}: ray {i}: point");
                        assert_eq!(bits(h.ng), bits(w.sp.ng), "{label}: ray {i}: normal");
                        assert_eq!(bits(h.ns), bits(w.sp.ns), "{label}: ray {i}: shading");
                        seen.surface += 1;
                    }
                    (None, None) => seen.environment += 1,
                    _ => panic!("{label}: ray {i}: {hit:?} against the full trace's {whit:?}"),
                }
            }
            _ => panic!(
                "{label}: ray {i} ({ray:?}): emission-only {:?} against the full trace's {:?}",
                got.as_ref().map(|g| g.0),
                want.as_ref().map(|w| w.0)
            ),
        }
    }
    println!("{label}: {seen:?}");
    seen
}

/// Occluders in front of and around the lights: a box, a sphere, a floor.
const OCCLUDERS: &str = r#"
    <shape type="cube"><transform name="to_world"><scale value="0.25"/><rotate x="1" y="2" angle="25"/><translate y="0.1"/></transform></shape>
    <shape type="sphere"><point name="center" x="-0.4" y="0.3" z="0.2"/><float name="radius" value="0.2"/></shape>
    <shape type="rectangle"><transform name="to_world"><scale value="1.5"/><rotate x="1" angle="-90"/><translate y="-0.5"/></transform></shape>
"#;

/// Lights of every shape: a quad, a sphere, a disk and a mesh (the cube's 12 triangles).
const LIGHTS: &str = r#"
    <shape type="rectangle"><transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate y="0.9"/></transform>
        <emitter type="area"><rgb name="radiance" value="4, 3, 2"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.6" y="0.4" z="-0.3"/><float name="radius" value="0.12"/>
        <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape>
    <shape type="disk"><transform name="to_world"><scale value="0.2"/><rotate x="1" angle="45"/><translate x="-0.6" z="0.6"/></transform>
        <emitter type="area"><rgb name="radiance" value="2, 2, 2"/></emitter></shape>
    <shape type="cube"><transform name="to_world"><scale value="0.1"/><rotate y="1" angle="30"/><translate x="0.2" y="0.5" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="5, 1, 1"/></emitter></shape>
"#;

fn scene(body: &str) -> Scene {
    common::scene(&format!(r#"<scene version="3.0.0">{body}</scene>"#))
}

/// [`check`] on the occluders with `lights` (XML) among them, which are small enough to
/// be looked for first.
fn check_among_occluders(lights: &str, rays: usize, label: &str) -> Outcomes {
    let scene = scene(&format!("{OCCLUDERS}{lights}"));
    assert!(scene.emitter_accel.is_some(), "{label}: emitters first");
    check(&scene, rays, label)
}

const ENVIRONMENT: &str =
    r#"<emitter type="constant"><rgb name="radiance" value="0.5, 0.6, 0.7"/></emitter>"#;

#[test]
fn area_lights_behind_occluders() {
    let s = check_among_occluders(LIGHTS, 20_000, "area lights");
    assert!(
        s.surface > 1000 && s.nothing > 1000,
        "{s:?}: too few of either"
    );
}

#[test]
fn area_lights_under_an_environment() {
    let s = check_among_occluders(
        &format!("{LIGHTS}{ENVIRONMENT}"),
        20_000,
        "area lights and sky",
    );
    let every = s.surface > 1000 && s.environment > 1000 && s.nothing > 1000;
    assert!(every, "{s:?}");
}

#[test]
fn an_environment_alone() {
    let s = check_among_occluders(ENVIRONMENT, 5_000, "environment only");
    assert!(
        s.environment > 500 && s.nothing > 500 && s.surface == 0,
        "{s:?}"
    );
}

#[test]
fn nothing_to_reach_with_point_lights_only() {
    let point = r#"<emitter type="point"><point name="position" x="0" y="1" z="0"/><rgb name="intensity" value="1, 1, 1"/></emitter>"#;
    let s = check_among_occluders(point, 2_000, "point light only");
    assert_eq!(s.nothing, 2_000, "{s:?}");
}

#[test]
fn the_builtin_scenes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin");
    for name in ["cbox", "veach-plates", "checkers", "room", "buddha"] {
        let scene = load_file(&dir.join(format!("{name}.xml")), &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = check(&scene, 5_000, name);
        assert!(s.surface > 0, "{name}: {s:?}: no ray reached a light");
    }
}

/// A light too large to be looked for first (more than `EMITTERS_FIRST` primitives):
/// emission-only tracing is the full trace, and the light's density (every crossing of
/// the light along a direction, `Scene::emitter_pdf`, through the scene's BVH) is the
/// same sum as over every one of its triangles.
#[test]
fn a_mesh_lights_density_counts_every_crossing() {
    let statue = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin/statue.ply");
    let scene = scene(&format!(
        r#"{OCCLUDERS}<shape type="ply"><string name="filename" value="{}"/>
            <transform name="to_world"><scale value="0.5"/><translate x="0.6" y="0.3"/></transform>
            <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>"#,
        statue.display()
    ));
    let s = scene.shapes.len() - 1;
    let e = scene.shapes[s].emitter.expect("the statue emits");
    assert!(
        scene.emitter_accel.is_none(),
        "a light this large is found by one nearest hit among everything"
    );
    // Emission-only tracing then is the full trace.
    let seen = check(&scene, 4_000, "large mesh light");
    assert!(seen.surface > 100, "{seen:?}");
    let g = &scene.geometry[s];
    assert!(g.primitive_count() > 1000, "a large mesh light");
    let mut rng = Rng::new(5, 0);
    let mut crossed = 0;
    for i in 0..400 {
        let p = Vec3::new(rng.uniform() * 4.0 - 2.0, rng.uniform() * 4.0 - 2.0, 2.0);
        let q = g.sample_area([rng.uniform(), rng.uniform()]).p;
        let d = (q - p).normalize();
        let got = scene.emitter_pdf(e, p, d);
        // Every triangle of the light, in order.
        let ray = Ray::new(p, d);
        let mut want = 0.0;
        let mut crossings = 0;
        for prim in 0..g.primitive_count() {
            if let Some(t) = g.intersect(prim, &ray, 1e-9) {
                let cos = g.surface(prim, &ray, t).ng.dot(d).abs();
                let pdf = t * t / (cos * g.area());
                if pdf.is_finite() {
                    want += pdf;
                    crossings += 1;
                }
            }
        }
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "direction {i}: {got} against {want} over {crossings} crossings"
        );
        crossed += usize::from(crossings >= 2);
    }
    assert!(
        crossed > 100,
        "{crossed} directions crossed the statue twice or more"
    );
}

/// Sphere lights seen from a shading point ([`EmittersAt`], as `dms` traces its samples):
/// the emission ray of every direction finds what the emitters' BVH finds, bit for bit.
/// Five sphere lights among the occluders (one large and near, so that some points see
/// it uncut), points on every surface, directions uniform, towards points of each light,
/// and at each light's silhouette to within 10⁻¹² of its angle. With a light that is not
/// a sphere there is no such view.
#[test]
fn sphere_lights_seen_from_a_shading_point() {
    let spheres = [
        (0.6, 0.4, -0.3, 0.12),
        (-0.7, 0.8, 0.1, 0.05),
        (0.1, 0.9, 0.6, 0.2),
        (0.0, 0.35, -0.9, 0.6),
        (-0.2, 1.4, -0.2, 0.02),
    ];
    let lights: String = spheres
        .iter()
        .map(|(x, y, z, r)| {
            format!(
                r#"<shape type="sphere"><point name="center" x="{x}" y="{y}" z="{z}"/><float name="radius" value="{r}"/>
                   <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape>"#
            )
        })
        .collect();
    let lit = scene(&format!("{OCCLUDERS}{lights}"));
    let scene = &lit;
    let emitting = emitting_spheres(&scene.geometry, &scene.emitters).expect("all spheres");
    assert_eq!(emitting.len(), spheres.len());
    let mut rng = Rng::new(41, 0);
    let (mut points, mut reached, mut edges) = (0, 0, 0);
    while points < 1500 {
        let o = Vec3::new(
            rng.uniform() * 3.0 - 1.5,
            rng.uniform() * 3.0 - 1.5,
            rng.uniform() * 3.0 - 1.5,
        );
        let aim = Ray::new(
            o,
            common::dir(
                rng.uniform() * 2.0 - 1.0,
                rng.uniform() * std::f64::consts::TAU,
            ),
        );
        let Some(si) = scene.intersect(&aim) else {
            continue;
        };
        points += 1;
        let mut at = EmittersAt::new();
        assert!(at.see(scene, &emitting, si.sp.p), "a view of the spheres");
        for k in 0..40 {
            let d = match k % 4 {
                0 | 1 => common::dir(
                    rng.uniform() * 2.0 - 1.0,
                    rng.uniform() * std::f64::consts::TAU,
                ),
                2 => {
                    let s = &scene.geometry[emitting[k / 4 % emitting.len()]];
                    (s.sample_area([rng.uniform(), rng.uniform()]).p - si.sp.p).normalize()
                }
                _ => {
                    // At the silhouette: the edge of the cone from the point.
                    let (x, y, z, r) = spheres[k / 4 % spheres.len()];
                    let c = Vec3::new(x, y, z);
                    let to = c - si.sp.p;
                    let side = to
                        .cross(Vec3::new(
                            rng.uniform() - 0.5,
                            rng.uniform() - 0.5,
                            rng.uniform() - 0.5,
                        ))
                        .normalize();
                    let rel = [0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6][k / 4 % 6];
                    edges += 1;
                    (c + side * r * (1.0 + rel) - si.sp.p).normalize()
                }
            };
            let ray = Scene::spawn_ray(si.sp.p, si.sp.ng, d);
            let want = trace_emission(scene, &ray);
            let got = trace_emission_at(scene, &ray, Some(&at));
            let key = |x: &Option<(
                usize,
                ocv_render::math::Color,
                Option<ocv_render::shape::SurfaceNormals>,
            )>| {
                x.as_ref().map(|(e, le, q)| {
                    (
                        *e,
                        le.to_array().map(f64::to_bits),
                        q.map(|q| q.p.to_array().map(f64::to_bits)),
                    )
                })
            };
            assert_eq!(
                key(&got),
                key(&want),
                "point {points}, direction {k}: {ray:?}"
            );
            reached += usize::from(want.is_some());
        }
    }
    println!("{reached} reached a light, {edges} at an edge");
    assert!(
        reached > 5_000 && edges > 10_000,
        "{reached} reached a light, {edges} at an edge"
    );
    // A quad light among the spheres: no view.
    let mixed = crate::scene(&format!("{OCCLUDERS}{lights}{LIGHTS}"));
    assert!(emitting_spheres(&mixed.geometry, &mixed.emitters).is_none());
}
