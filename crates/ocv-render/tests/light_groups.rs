//! A plan's light groups seen from a shading point (`GroupsAt`, which `dms` uses: its
//! sphere lights' cones computed once for all the point's samples) sample and evaluate
//! exactly as the groups do, bit for bit: points outside, inside and on the surface of
//! sphere lights, quads, disks, meshes and an environment beside them, groups of one light
//! and of several, and more sphere lights than the point keeps cones for; for the lights
//! that are not spheres (culled by a bounding ball), directions at the corners of their
//! bounding boxes too.

mod common;

use ocv_estimators::testbed::Rng;
use ocv_render::emitter::Emitter;
use ocv_render::integrator::lights::{GroupsAt, LightComponents, CONES_AT};
use ocv_render::math::Vec3;

/// Five spheres (one large, to have points inside it), a quad, a disk, a small mesh and
/// an environment.
const LIGHTS: &str = r#"<scene version="3.0.0">
    <shape type="sphere"><point name="center" x="0" y="0" z="0"/><float name="radius" value="0.5"/>
        <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.2" y="0.4" z="-0.3"/><float name="radius" value="0.12"/>
        <emitter type="area"><rgb name="radiance" value="3, 2, 1"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-1.1" y="0.8" z="0.6"/><float name="radius" value="0.07"/>
        <emitter type="area"><rgb name="radiance" value="40, 30, 20"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.3" y="-1.2" z="1.0"/><float name="radius" value="0.2"/>
        <boolean name="flip_normals" value="true"/>
        <emitter type="area"><rgb name="radiance" value="2, 2, 2"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-0.5" y="1.3" z="-1.2"/><float name="radius" value="0.3"/>
        <emitter type="area"><rgb name="radiance" value="1, 1, 1"/></emitter></shape>
    <shape type="rectangle"><transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate y="1.6"/></transform>
        <emitter type="area"><rgb name="radiance" value="4, 3, 2"/></emitter></shape>
    <shape type="disk"><transform name="to_world"><scale value="0.2"/><rotate x="1" angle="45"/><translate x="-1.6" z="0.6"/></transform>
        <emitter type="area"><rgb name="radiance" value="2, 2, 2"/></emitter></shape>
    <shape type="cube"><transform name="to_world"><scale value="0.1"/><translate x="1.5" y="-1.0" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="5, 1, 1"/></emitter></shape>
    <emitter type="constant"><rgb name="radiance" value="0.5, 0.6, 0.7"/></emitter>
</scene>"#;

/// [`LIGHTS`] with `n` more small sphere lights on a ring around them.
fn ring_of(n: usize) -> String {
    let ring: String = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            format!(
                r#"<shape type="sphere"><point name="center" x="{:.4}" y="2.2" z="{:.4}"/><float name="radius" value="0.05"/>
                <emitter type="area"><rgb name="radiance" value="{}, 1, 1"/></emitter></shape>"#,
                2.5 * a.cos(),
                2.5 * a.sin(),
                1 + k % 5
            )
        })
        .collect();
    LIGHTS.replace("</scene>", &format!("{ring}</scene>"))
}

#[test]
fn groups_seen_from_a_point_sample_and_evaluate_as_the_groups() {
    let (mut cones_sampled, mut inside, mut past_cones, mut corners) = (0, 0, 0, 0);
    // The lights alone, then with more sphere lights than a point keeps cones for.
    for xml in [LIGHTS.to_string(), ring_of(CONES_AT)] {
        check_scene(
            &xml,
            &mut cones_sampled,
            &mut inside,
            &mut past_cones,
            &mut corners,
        );
    }
    assert!(
        cones_sampled > 1000 && inside > 100 && past_cones > 100 && corners > 1000,
        "{cones_sampled} {inside} {past_cones} {corners}"
    );
}

fn check_scene(
    xml: &str,
    cones_sampled: &mut usize,
    inside: &mut usize,
    past_cones: &mut usize,
    corners: &mut usize,
) {
    let scene = common::scene(xml);
    let bits = |v: Vec3| v.to_array().map(f64::to_bits);
    let mut rng = Rng::new(41, 0);
    // One light per group, then groups of several.
    for max_groups in [63, 16, 4, 2] {
        let lights = LightComponents::new(&scene.geometry, &scene.emitters, max_groups);
        assert!(lights.groups.iter().any(|g| g.lights.len() > 1) || max_groups >= 16);
        // The groups whose lights come after the first CONES_AT: (some of) these have no
        // cones at a point.
        let mut before = 0;
        let past: Vec<bool> = lights
            .groups
            .iter()
            .map(|g| {
                before += g.lights.len();
                before > CONES_AT
            })
            .collect();
        for i in 0..100 {
            let p = match i % 4 {
                // Inside the large sphere, and on its surface.
                0 => {
                    Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.5 - Vec3::splat(0.25)
                }
                1 => Vec3::new(0.0, 0.5, 0.0),
                _ => {
                    Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - Vec3::splat(2.0)
                }
            };
            *inside += usize::from(p.length() <= 0.5);
            let mut at = GroupsAt::new(&lights.groups, p);
            at.see(&scene);
            for (c, g) in lights.groups.iter().enumerate() {
                for _ in 0..8 {
                    let (u1, u2) = (rng.uniform(), [rng.uniform(), rng.uniform()]);
                    let want = g.sample_direction(&scene, p, u1, u2);
                    let got = at.sample_direction(&scene, c, u1, u2);
                    let case = format!("max {max_groups}, p {p:?}, lights {:?}", g.lights);
                    assert_eq!(format!("{got:?}"), format!("{want:?}"), "{case}");
                    // The density of the sampled direction and of a random one.
                    let random = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0
                        - Vec3::splat(1.0);
                    for d in want.map(|s| s.d).into_iter().chain([random.normalize()]) {
                        assert_eq!(
                            at.pdf(&scene, c, d).to_bits(),
                            g.pdf(&scene, p, d).to_bits(),
                            "{case}, d {:?}",
                            bits(d)
                        );
                    }
                    *cones_sampled += usize::from(want.is_some_and(|s| s.dist.is_finite()));
                    *past_cones += usize::from(past[c]);
                }
                // Directions at the corners of each non-sphere light's bounding box (a
                // cube's lie on the ball `GroupsAt` culls by): the grazing cases.
                for &l in &g.lights {
                    let Emitter::Area(a) = &scene.emitters[l] else {
                        continue;
                    };
                    let shape = &scene.geometry[a.shape];
                    let (mut lo, mut hi) =
                        (Vec3::splat(f64::INFINITY), Vec3::splat(-f64::INFINITY));
                    for i in 0..shape.primitive_count() {
                        let (a, b) = shape.bounds(i);
                        lo = lo.zip(a, f64::min);
                        hi = hi.zip(b, f64::max);
                    }
                    for corner in 0..8 {
                        let pick =
                            |bit: usize, a: f64, b: f64| if corner >> bit & 1 == 0 { a } else { b };
                        let q = Vec3::new(
                            pick(0, lo.x, hi.x),
                            pick(1, lo.y, hi.y),
                            pick(2, lo.z, hi.z),
                        );
                        let d = (q - p).normalize();
                        assert_eq!(
                            at.pdf(&scene, c, d).to_bits(),
                            g.pdf(&scene, p, d).to_bits(),
                            "max {max_groups}, p {p:?}, light {l}, corner {corner}"
                        );
                        *corners += 1;
                    }
                }
            }
        }
    }
}
