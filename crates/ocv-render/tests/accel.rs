//! The BVH finds exactly the hits brute force finds (same surface, same distance), on a
//! real scanned mesh when `../shared/data` is present and on procedural geometry always,
//! including degenerate rays and an empty scene.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

mod common;

use std::path::Path;

use ocv_estimators::testbed::Rng;
use ocv_render::accel::{BruteForce, Intersector, ObvhsBvh};
use ocv_render::math::{Ray, Vec3};

fn check(xml: &str, rays: usize, label: &str) {
    let scene = common::scene(xml);
    check_backend(&scene, &ObvhsBvh::build(&scene.geometry), rays, label);
    // The chunked build (meant for scenes of 2^18 primitives and more) on small chunks:
    // the chunks' trees grafted under the top's leaves must find the same hits.
    check_backend(
        &scene,
        &ObvhsBvh::build_chunked(&scene.geometry, 5),
        rays,
        &format!("{label}, chunks of 5"),
    );
    check_backend(
        &scene,
        &ObvhsBvh::build_chunked(&scene.geometry, 4096),
        rays,
        &format!("{label}, chunks of 4096"),
    );
    #[cfg(feature = "embree")]
    check_backend(
        &scene,
        &ocv_render::accel_embree::EmbreeBvh::build(&scene.geometry),
        rays,
        &format!("{label}, embree"),
    );
}

fn check_backend(
    scene: &ocv_render::scene::Scene,
    bvh: &dyn Intersector,
    rays: usize,
    label: &str,
) {
    let brute = BruteForce;
    let mut rng = Rng::new(17, 0);
    let (mut hits, mut same) = (0, 0);
    for i in 0..rays {
        let o = Vec3::new(
            rng.uniform() * 4.0 - 2.0,
            rng.uniform() * 4.0 - 2.0,
            rng.uniform() * 4.0 - 2.0,
        );
        let target = Vec3::new(
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
        ) * 0.6;
        let mut ray = Ray::new(o, (target - o).normalize());
        if i % 5 == 1 {
            // Axis-aligned, the other components negative zeros (what negating an
            // axis-aligned light direction gives): these once missed everything.
            let k = (i / 5) % 3;
            let (mut o, t) = (o.to_array(), target.to_array());
            let mut d = [-0.0; 3];
            d[k] = if t[k] > o[k] { 1.0 } else { -1.0 };
            for j in 0..3 {
                if j != k {
                    o[j] = t[j];
                }
            }
            ray = Ray::new(Vec3::new(o[0], o[1], o[2]), Vec3::new(d[0], d[1], d[2]));
        }
        if i % 7 == 0 {
            ray.t_max = 1.0 + rng.uniform();
        }
        let (a, b) = (
            bvh.intersect(&scene.geometry, &ray),
            brute.intersect(&scene.geometry, &ray),
        );
        match (a, b) {
            (Some(a), Some(b)) => {
                hits += 1;
                assert!(
                    (a.t - b.t).abs() <= 1e-9 * b.t.max(1.0),
                    "{label}: ray {i}: t {} vs {}",
                    a.t,
                    b.t
                );
                same += usize::from(a.shape == b.shape && a.prim == b.prim);
            }
            (None, None) => {}
            (a, b) => panic!("{label}: ray {i}: BVH {a:?} vs brute force {b:?}"),
        }
        assert_eq!(
            bvh.occluded(&scene.geometry, &ray),
            b.is_some(),
            "{label}: ray {i} occlusion"
        );
        if let Some(b) = b {
            // Every hit on the nearest hit's shape, as mesh lights' densities need.
            let all = |x: &dyn Intersector| {
                let mut ts = Vec::new();
                x.for_each_hit(&scene.geometry, &ray, b.shape, &mut |h| {
                    ts.push((h.prim, h.t))
                });
                ts.sort_by_key(|p| p.0);
                ts
            };
            assert_eq!(all(bvh), all(&brute), "{label}: ray {i}: every hit");
        }
    }
    println!("{label}: {hits} of {rays} rays hit; {same} on the identical primitive (others: ties at equal t)");
    assert!(hits > rays / 10, "{label}: too few hits to test anything");
}

#[test]
fn bvh_matches_brute_force_on_procedural_shapes() {
    check(
        r#"<scene version="3.0.0">
            <shape type="cube"><transform name="to_world"><scale value="0.3"/><rotate x="1" y="2" angle="25"/></transform></shape>
            <shape type="sphere"><point name="center" x="0.3" y="0.2" z="0"/><float name="radius" value="0.25"/></shape>
            <shape type="disk"><transform name="to_world"><scale value="0.4"/><rotate x="1" angle="70"/><translate y="-0.2"/></transform></shape>
            <shape type="rectangle"><transform name="to_world"><scale value="0.5"/><translate z="-0.3"/></transform></shape>
        </scene>"#,
        20_000,
        "procedural",
    );
}

#[test]
fn bvh_matches_brute_force_on_the_bunny() {
    let bunny = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/meshes/bunny.ply");
    if !bunny.exists() {
        println!("skipped: {} is absent", bunny.display());
        return;
    }
    let xml = format!(
        r#"<scene version="3.0.0"><shape type="ply"><string name="filename" value="{}"/>
            <transform name="to_world"><translate x="0.0168" y="-0.110" z="-0.0015"/><scale value="6"/></transform></shape></scene>"#,
        bunny.display()
    );
    check(&xml, 3_000, "bunny (69,451 triangles)");
}

#[test]
fn empty_scene_and_degenerate_rays() {
    let scene = common::scene(r#"<scene version="3.0.0"/>"#);
    let ray = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0));
    assert!(scene.intersect(&ray).is_none());
    let scene = common::scene(r#"<scene version="3.0.0"><shape type="cube"/></scene>"#);
    // Zero direction, NaN origin: no hit and no panic.
    assert!(scene.intersect(&Ray::new(Vec3::ZERO, Vec3::ZERO)).is_none());
    assert!(scene
        .intersect(&Ray::new(Vec3::splat(f64::NAN), Vec3::new(0.0, 0.0, 1.0)))
        .is_none());
    assert!(scene
        .intersect(&Ray::new(Vec3::ZERO, Vec3::new(f64::INFINITY, 0.0, 0.0)))
        .is_none());
    // From inside the cube every direction hits.
    assert!(scene
        .intersect(&Ray::new(
            Vec3::ZERO,
            Vec3::new(0.3, 0.4, 0.866).normalize()
        ))
        .is_some());
}

#[cfg(feature = "embree")]
#[test]
fn embree_and_obvhs_render_the_same_bits() {
    use ocv_render::integrator::Integrator;
    use ocv_render::render::render;
    use ocv_render::scene::{load_file, AccelKind, LoadOptions, Scene};
    let render_scene = |s: &Scene, threads, stream, progress: &(dyn Fn(usize, usize) + Sync)| {
        render(
            s,
            &Integrator::from_scene(s).unwrap(),
            threads,
            stream,
            progress,
        )
    };
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/crosscheck/meshes.xml");
    let img = |accel| {
        let opts = LoadOptions {
            accel,
            spp: Some(4),
            width: Some(48),
            height: Some(32),
            ..Default::default()
        };
        render_scene(&load_file(&scene, &opts).unwrap(), 2, 0, &|_, _| {})
            .unwrap()
            .0
    };
    let (a, b) = (img(AccelKind::Obvhs), img(AccelKind::Embree));
    let differing = a.data.iter().zip(&b.data).filter(|(x, y)| x != y).count();
    println!(
        "embree vs obvhs: {differing} of {} pixels differ",
        a.data.len()
    );
    assert_eq!(differing, 0);
}

/// Many copies of one triangle (a broken export, or a hostile file): obvhs's PLOC ties on
/// every cost among identical boxes, merged one pair per sweep and built a chain — 40k
/// copies took 55 s. The boxes are jittered, so the tree stays shallow, and rays still
/// find exactly what brute force finds.
#[test]
fn identical_triangles_build_a_shallow_bvh() {
    use ocv_render::math::Transform;
    use ocv_render::shape::mesh::MeshData;
    use ocv_render::shape::{Geometry, Mesh};
    let n = 20_000;
    let data = MeshData {
        positions: vec![
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        indices: vec![[0, 1, 2]; n],
        ..MeshData::default()
    };
    let shapes = vec![Geometry::Mesh(Mesh::new(
        data,
        &Transform::IDENTITY,
        false,
        false,
    ))];
    let bvh = ObvhsBvh::build(&shapes);
    // log₈ 20000 ≈ 4.8; the quadratic build made a tree thousands of levels deep.
    let depth = bvh.depth();
    assert!(
        depth <= 24,
        "CWBVH depth {depth} over {n} identical triangles"
    );
    let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::new(0.0, 0.0, -1.0));
    let hit = bvh.intersect(&shapes, &ray).expect("the triangle is hit");
    assert!((hit.t - 1.0).abs() < 1e-12);
    assert_eq!(
        hit.t,
        BruteForce
            .intersect(&shapes, &ray)
            .map(|h| h.t)
            .unwrap_or(-1.0)
    );
    let miss = Ray::new(Vec3::new(0.8, 0.8, 1.0), Vec3::new(0.0, 0.0, -1.0));
    assert!(bvh.intersect(&shapes, &miss).is_none());
    // Chunked, the equal Morton codes are cut by count, and the top over the chunks
    // stays shallow too.
    let chunked = ObvhsBvh::build_chunked(&shapes, 1000);
    let depth = chunked.depth();
    assert!(depth <= 24, "chunked CWBVH depth {depth}");
    assert_eq!(chunked.intersect(&shapes, &ray).map(|h| h.t), Some(hit.t));
    assert!(chunked.intersect(&shapes, &miss).is_none());
}

/// Rays leaving a wall of a closed room near its corners, as every bounce and shadow ray
/// does: the adjacent wall lies 10⁻⁶ to 10⁻³ away. obvhs's f32 traversal with the origin
/// on the wall's own flat box lost such hits (15 of 786k bounce rays in the shared Cornell
/// box escaped through the corners, found by `examples/trace.rs`); the traversal now starts
/// a little behind the origin. Every ray must agree with brute force.
#[test]
fn rays_leaving_a_wall_near_a_corner_find_the_next_wall() {
    let scene = common::scene(
        r#"<scene version="3.0.0"><shape type="cube"><boolean name="flip_normals" value="true"/>
            <transform name="to_world"><scale x="1" y="2" z="1.5"/><translate y="1"/></transform></shape></scene>"#,
    );
    let mut rng = Rng::new(5, 0);
    let (mut checked, mut near) = (0, 0);
    for _ in 0..200_000 {
        // A point on one face of the box [-1,1]×[-1,3]×[-1.5,1.5], close to an edge.
        let (lo, hi) = ([-1.0, -1.0, -1.5], [1.0, 3.0, 1.5]);
        let axis = (rng.uniform() * 3.0) as usize % 3;
        let mut p = [0.0; 3];
        for a in 0..3 {
            p[a] = lo[a] + (hi[a] - lo[a]) * rng.uniform();
        }
        p[axis] = if rng.uniform() < 0.5 {
            lo[axis]
        } else {
            hi[axis]
        };
        let other = (axis + 1 + (rng.uniform() * 2.0) as usize % 2) % 3;
        let gap = 10f64.powf(-6.0 + 3.0 * rng.uniform());
        p[other] = if rng.uniform() < 0.5 {
            lo[other] + gap
        } else {
            hi[other] - gap
        };
        let mut ng = [0.0; 3];
        ng[axis] = if p[axis] == lo[axis] { 1.0 } else { -1.0 };
        let ng = Vec3::new(ng[0], ng[1], ng[2]);
        // A direction into the room.
        let mut d = Vec3::new(
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
        );
        if d.dot(ng) < 0.0 {
            d = -d;
        }
        let ray =
            ocv_render::scene::Scene::spawn_ray(Vec3::new(p[0], p[1], p[2]), ng, d.normalize());
        let a = scene.accel.intersect(&scene.geometry, &ray).map(|h| h.t);
        let b = BruteForce.intersect(&scene.geometry, &ray).map(|h| h.t);
        assert_eq!(a, b, "ray {ray:?}");
        checked += 1;
        near += usize::from(b.is_some_and(|t| t < 1e-2));
    }
    println!("{checked} rays, {near} hitting the next wall within 0.01");
    assert!(near > 1000, "too few rays reach the adjacent wall close by");
}
