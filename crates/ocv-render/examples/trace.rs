//! Ray-tracing throughput of every intersection backend on one scene, nothing else timed:
//! the camera rays of every pixel (nearest hit), then from each hit a diffuse bounce
//! (nearest hit) and a shadow segment towards a point inside the scene's bounds
//! (occlusion), the ray mix of a `direct` render. The backends trace the same rays,
//! taking turns; each figure is the best of the repeats. Each backend's hit counts are
//! compared with brute force's where the scene is small (at most 1000 primitives): obvhs
//! must agree (the program fails otherwise); Embree's disagreements are reported.
//!
//! ```text
//! cargo run --release -p ocv-render --example trace -- SCENE.xml [-D name=value]... [--repeats N]
//! ```

#![allow(clippy::print_stdout, reason = "a benchmark program reports on stdout")]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use ocv_estimators::testbed::Rng;
use ocv_render::accel::{BruteForce, Intersector, ObvhsBvh};
use ocv_render::math::{Ray, Vec3};
use ocv_render::sampling::square_to_cosine_hemisphere;
use ocv_render::scene::{load_file, LoadOptions, Scene};

/// The rays: camera rays (nearest hit), bounces (nearest hit), shadow segments.
fn rays(scene: &Scene) -> (Vec<Ray>, Vec<Ray>, Vec<Ray>) {
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    for g in &scene.geometry {
        for p in 0..g.primitive_count() {
            let (a, b) = g.bounds(p);
            lo = lo.zip(a, f64::min);
            hi = hi.zip(b, f64::max);
        }
    }
    let (mut camera, mut bounce, mut shadow) = (Vec::new(), Vec::new(), Vec::new());
    let mut rng = Rng::new(1, 0);
    for y in 0..h {
        for x in 0..w {
            let r = scene.camera.ray(
                (x as f64 + rng.uniform()) / w as f64,
                (y as f64 + rng.uniform()) / h as f64,
            );
            camera.push(r);
            let Some(si) = scene.intersect(&r) else {
                continue;
            };
            let n = si.sp.ng * if si.sp.ng.dot(r.d) > 0.0 { -1.0 } else { 1.0 };
            let f = ocv_render::math::Frame::from_normal(n);
            let local = square_to_cosine_hemisphere([rng.uniform(), rng.uniform()]);
            bounce.push(Scene::spawn_ray(si.sp.p, si.sp.ng, f.to_world(local)));
            let target = lo + (hi - lo) * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
            let mut seg = Scene::spawn_ray(si.sp.p, si.sp.ng, (target - si.sp.p).normalize());
            seg.t_max = (target - si.sp.p).length() * (1.0 - 1e-6);
            shadow.push(seg);
        }
    }
    (camera, bounce, shadow)
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mut file, mut opts, mut repeats) = (None, LoadOptions::default(), 3);
    while let Some(a) = args.next() {
        match a.as_str() {
            "-D" => {
                let Some((k, v)) = args.next().and_then(|d| {
                    d.split_once('=')
                        .map(|(k, v)| (k.to_string(), v.to_string()))
                }) else {
                    eprintln!("error: -D needs name=value");
                    return ExitCode::FAILURE;
                };
                opts.params.insert(k, v);
            }
            "--repeats" => match args.next().and_then(|n| n.parse().ok()) {
                Some(n) => repeats = n,
                None => {
                    eprintln!("error: --repeats needs a number");
                    return ExitCode::FAILURE;
                }
            },
            _ => file = Some(PathBuf::from(a)),
        }
    }
    let Some(file) = file else {
        eprintln!("usage: trace SCENE.xml [-D name=value]... [--repeats N]");
        return ExitCode::FAILURE;
    };
    let scene = match load_file(&file, &opts) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let (camera, bounce, shadow) = rays(&scene);
    let triangles: usize = scene.geometry.iter().map(|g| g.primitive_count()).sum();
    println!(
        "{}: {} primitives; {} camera, {} bounce, {} shadow rays",
        file.display(),
        triangles,
        camera.len(),
        bounce.len(),
        shadow.len()
    );
    let t = Instant::now();
    let obvhs = ObvhsBvh::build(&scene.geometry);
    let obvhs_build = t.elapsed().as_secs_f64();
    #[allow(unused_mut, reason = "more backends with the embree feature")]
    let mut backends: Vec<(&str, &dyn Intersector, f64)> = vec![("obvhs", &obvhs, obvhs_build)];
    #[cfg(feature = "embree")]
    let (embree, embree_build) = {
        let t = Instant::now();
        let e = ocv_render::accel_embree::EmbreeBvh::build(&scene.geometry);
        (e, t.elapsed().as_secs_f64())
    };
    #[cfg(feature = "embree")]
    backends.push(("embree", &embree, embree_build));
    // Brute force, the reference, where it takes no time.
    let brute = BruteForce;
    if triangles <= 1000 {
        backends.push(("brute", &brute, 0.0));
    }
    let mut best = vec![[f64::INFINITY; 3]; backends.len()];
    let mut checks = vec![[0usize; 3]; backends.len()];
    for _ in 0..repeats {
        for (b, (_, accel, _)) in backends.iter().enumerate() {
            let g = &scene.geometry;
            for (k, set) in [&camera, &bounce, &shadow].into_iter().enumerate() {
                let t = Instant::now();
                let n = if k < 2 {
                    set.iter()
                        .filter(|r| accel.intersect(g, r).is_some())
                        .count()
                } else {
                    set.iter().filter(|r| accel.occluded(g, r)).count()
                };
                best[b][k] = best[b][k].min(t.elapsed().as_secs_f64());
                checks[b][k] = n;
            }
        }
    }
    // The reference: brute force where it ran, else the default backend.
    let reference = checks[checks.len() - 1];
    let ref_name = backends[backends.len() - 1].0;
    println!("backend  build    camera Mrays/s  bounce Mrays/s  shadow Mrays/s  hits (camera, bounce, shadow)");
    for (b, (name, _, build)) in backends.iter().enumerate() {
        let rate = |k: usize, n: usize| n as f64 / best[b][k] / 1e6;
        let verdict = if b + 1 == backends.len() {
            String::new()
        } else if checks[b] == reference {
            format!(" same as {ref_name}")
        } else {
            format!(" DIFFERS from {ref_name}")
        };
        println!(
            "{name:<8} {build:.3} s  {:>14.2}  {:>14.2}  {:>14.2}  {:?}{verdict}",
            rate(0, camera.len()),
            rate(1, bounce.len()),
            rate(2, shadow.len()),
            checks[b]
        );
    }
    // The default backend must find what brute force finds; Embree's own f32 answers
    // (its occlusion has no f64 step) are reported, not fatal.
    if triangles <= 1000 && checks[0] != reference {
        eprintln!("error: obvhs disagrees with brute force on the number of hits");
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
