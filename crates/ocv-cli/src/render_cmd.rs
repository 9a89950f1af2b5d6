//! `ocv render`: render a Mitsuba 3 scene to a linear EXR and an sRGB PNG beside it.

use std::path::PathBuf;
use std::time::Instant;

use ocv_render::integrator::Integrator;
use ocv_render::render::render_cancellable;
use ocv_render::scene::load_file;

use crate::progress::Progress;
use crate::scene_args::SceneArgs;

/// Arguments of `ocv render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output EXR file (a PNG preview is written beside it).
    #[arg(short, long, default_value = "out.exr")]
    output: PathBuf,
    /// Worker threads (0: one per core). The image is the same for any count.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Also write the per-pixel variance of the image as OUTPUT_variance.exr.
    #[arg(long)]
    variance: bool,
    /// Also write the integrator's auxiliary outputs (dms with ocv, ocv-unbiased, omis:
    /// the mean fitted coefficients per pixel) as OUTPUT_<name>.exr (0 where none).
    #[arg(long)]
    aov: bool,
}

/// Renders.
pub fn run(args: &Args) -> Result<(), String> {
    if args.output.extension().and_then(|e| e.to_str()) != Some("exr") {
        return Err(format!(
            "the output {} must end in .exr (a .png preview is written beside it)",
            args.output.display()
        ));
    }
    let t0 = Instant::now();
    let scene =
        load_file(&args.scene.scene, &args.scene.load_options()).map_err(|e| e.to_string())?;
    let integrator = Integrator::from_scene(&scene).map_err(|e| e.to_string())?;
    let load_time = t0.elapsed();
    if !args.quiet {
        eprintln!(
            "loaded {} in {:.2}s: {} shapes ({} triangles), {} emitters, {}×{} at {} spp, integrator {}",
            args.scene.scene.display(),
            load_time.as_secs_f64(),
            scene.shapes.len(),
            scene.triangle_count(),
            scene.emitters.len(),
            scene.film.width,
            scene.film.height,
            scene.sampler.sample_count,
            integrator.name()
        );
    }
    let progress = Progress::new("rendering", !args.quiet);
    let t1 = Instant::now();
    // Ctrl-C stops starting new tiles; what is finished is written as usual.
    let cancel = crate::cancel::on_ctrl_c("finishing the tiles in flight and writing what is done");
    let r = render_cancellable(
        &scene,
        &integrator,
        args.threads,
        0,
        &|d, t| progress.update(d, t),
        &cancel,
    )?;
    let (image, stats) = (&r.image, r.stats);
    let render_time = t1.elapsed().as_secs_f64();
    image.write_exr(&args.output)?;
    let stem = args
        .output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("out");
    if args.variance {
        let var_path = args.output.with_file_name(format!("{stem}_variance.exr"));
        r.variance.write_exr(&var_path)?;
    }
    if args.aov {
        if r.aovs.is_empty() {
            eprintln!(
                "note: integrator {} has no auxiliary outputs",
                integrator.name()
            );
        }
        for (name, values) in &r.aovs {
            let img = ocv_render::image::Image {
                width: r.image.width,
                height: r.image.height,
                data: values
                    .iter()
                    .map(|v| [if v.is_finite() { *v } else { 0.0 }; 3])
                    .collect(),
            };
            img.write_exr(&args.output.with_file_name(format!("{stem}_{name}.exr")))?;
        }
    }
    let png = args.output.with_extension("png");
    image.write_png(&png)?;
    if stats.tiles_done < stats.tiles_total {
        eprintln!(
            "warning: interrupted after {} of {} tiles; the unrendered tiles are black in the output",
            stats.tiles_done, stats.tiles_total
        );
    }
    if stats.invalid > 0 {
        eprintln!(
            "warning: {} of {} samples were NaN or infinite and were dropped",
            stats.invalid, stats.samples
        );
    }
    eprintln!(
        "wrote {} and {}; render {:.2}s, {:.3} M samples/s ({} threads)",
        args.output.display(),
        png.display(),
        render_time,
        stats.samples as f64 / render_time / 1e6,
        if args.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            args.threads
        }
    );
    if let Some(report) = integrator.report() {
        eprintln!("{report}");
    }
    if stats.tiles_done < stats.tiles_total {
        return Err("the render was interrupted; the files hold the finished tiles".into());
    }
    Ok(())
}
