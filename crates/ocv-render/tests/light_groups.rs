//! A light group seen from a shading point (`Group::at`, which `dms` uses: its sphere
//! lights' cones computed once for all the point's samples) samples and evaluates exactly
//! as the group does, bit for bit: points outside, inside and on the surface of sphere
//! lights, quads, disks, meshes and an environment beside them, groups of one light and
//! groups larger than the point keeps cones for.

mod common;

use ocv_estimators::testbed::Rng;
use ocv_render::integrator::lights::LightComponents;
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

#[test]
fn a_group_seen_from_a_point_samples_and_evaluates_as_the_group() {
    let scene = common::scene(LIGHTS);
    let bits = |v: Vec3| v.to_array().map(f64::to_bits);
    let mut rng = Rng::new(41, 0);
    let (mut cones_sampled, mut inside) = (0, 0);
    // One light per group, then groups of several (more than a point keeps cones for).
    for max_groups in [16, 4, 2] {
        let lights = LightComponents::new(&scene.geometry, &scene.emitters, max_groups);
        assert!(lights.groups.iter().any(|g| g.lights.len() > 1) || max_groups == 16);
        for i in 0..400 {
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
            inside += usize::from(p.length() <= 0.5);
            for g in &lights.groups {
                let at = g.at(&scene, p);
                for _ in 0..8 {
                    let (u1, u2) = (rng.uniform(), [rng.uniform(), rng.uniform()]);
                    let want = g.sample_direction(&scene, p, u1, u2);
                    let got = at.sample_direction(&scene, u1, u2);
                    let case = format!("max {max_groups}, p {p:?}, lights {:?}", g.lights);
                    assert_eq!(format!("{got:?}"), format!("{want:?}"), "{case}");
                    // The density of the sampled direction and of a random one.
                    let random = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0
                        - Vec3::splat(1.0);
                    for d in want.map(|s| s.d).into_iter().chain([random.normalize()]) {
                        assert_eq!(
                            at.pdf(&scene, d).to_bits(),
                            g.pdf(&scene, p, d).to_bits(),
                            "{case}, d {:?}",
                            bits(d)
                        );
                    }
                    cones_sampled += usize::from(want.is_some_and(|s| s.dist.is_finite()));
                }
            }
        }
    }
    assert!(
        cones_sampled > 1000 && inside > 100,
        "{cones_sampled} {inside}"
    );
}
