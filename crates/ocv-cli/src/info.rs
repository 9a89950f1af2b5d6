//! `ocv info`: what a scene file loads to.

use ocv_render::scene::load_file;

use crate::scene_args::SceneArgs;

/// Arguments of `ocv info`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
}

/// Prints the summary.
pub fn run(args: &Args) -> Result<(), String> {
    let s = load_file(&args.scene.scene, &args.scene.load_options()).map_err(|e| e.to_string())?;
    println!("scene       {}", s.path.display());
    println!(
        "shapes      {} ({} triangles)",
        s.shapes.len(),
        s.triangle_count()
    );
    for (i, sh) in s.shapes.iter().enumerate() {
        println!(
            "  [{i}] {:10} {:16} area {:10.4}  bsdf {:15}{}",
            sh.kind,
            sh.id.as_deref().unwrap_or("-"),
            s.geometry[i].area(),
            s.bsdfs[sh.bsdf].name(),
            if sh.emitter.is_some() {
                "  emitter"
            } else {
                ""
            }
        );
    }
    println!("bsdfs       {}", s.bsdfs.len());
    println!("emitters    {}", s.emitters.len());
    for (i, e) in s.emitters.iter().enumerate() {
        println!("  [{i}] {}", e.name());
    }
    let c = &s.camera;
    let o = c.to_world.point(ocv_render::math::Vec3::ZERO);
    let d = c
        .to_world
        .vector(ocv_render::math::Vec3::new(0.0, 0.0, 1.0))
        .normalize();
    println!("camera      perspective, fov_x {:.3}°, at ({:.3}, {:.3}, {:.3}) looking ({:.3}, {:.3}, {:.3})", c.fov_x, o.x, o.y, o.z, d.x, d.y, d.z);
    println!(
        "film        {}×{}, rfilter {}",
        s.film.width,
        s.film.height,
        s.film.filter.name()
    );
    println!(
        "sampler     {:?}, {} spp, seed {}",
        s.sampler.kind, s.sampler.sample_count, s.sampler.seed
    );
    let integrator =
        ocv_render::integrator::Integrator::from_scene(&s).map_err(|e| e.to_string())?;
    println!("integrator  {integrator:?}");
    println!("accel       {}", s.accel.name());
    Ok(())
}
