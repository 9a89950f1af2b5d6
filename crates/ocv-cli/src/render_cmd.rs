//! `ocv render`: render a Mitsuba 3 scene to a linear EXR and an sRGB PNG beside it.

use std::path::{Path, PathBuf};
use std::time::Instant;

use ocv_render::image::write_all_atomic;
use ocv_render::integrator::Integrator;
use ocv_render::render::{render_pass, Pass};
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

/// The files one render writes: the EXR, the PNG beside it, and optionally the variance
/// and the AOVs, all named from the EXR's stem.
fn outputs(exr: &Path, stem: &str, args: &Args, aovs: &[String]) -> Vec<PathBuf> {
    let mut v = vec![
        exr.with_file_name(format!("{stem}.exr")),
        exr.with_file_name(format!("{stem}.png")),
    ];
    if args.variance {
        v.push(exr.with_file_name(format!("{stem}_variance.exr")));
    }
    for a in aovs {
        v.push(exr.with_file_name(format!("{stem}_{a}.exr")));
    }
    v
}

/// The output's folder exists and takes a new file: checked before loading and
/// rendering, so that a typo costs nothing.
fn check_folder(output: &Path) -> Result<(), String> {
    let dir = match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(format!(
            "the output folder {} does not exist; create it first (ocv checks before rendering)",
            dir.display()
        ));
    }
    let probe = dir.join(format!(".ocv-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| format!("cannot write into the output folder {}: {e}", dir.display()))
}

/// No output may replace a file the scene was read from (`-o tex.exr` beside the scene's
/// own texture).
fn check_not_inputs(outputs: &[PathBuf], inputs: &[PathBuf]) -> Result<(), String> {
    let canon = |p: &Path| -> Option<PathBuf> {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(std::fs::canonicalize(dir).ok()?.join(p.file_name()?))
    };
    let inputs: Vec<PathBuf> = inputs
        .iter()
        .filter_map(|p| std::fs::canonicalize(p).ok())
        .collect();
    for o in outputs {
        if let Some(c) = canon(o) {
            if inputs.contains(&c) {
                return Err(format!(
                    "the output {} would overwrite a file the scene reads; choose another -o",
                    o.display()
                ));
            }
        }
    }
    Ok(())
}

/// A memory figure of this process from Linux's `/proc/self/status` (`VmHWM`: peak
/// resident, `VmRSS`: resident now), in bytes; `None` elsewhere.
fn memory(field: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / f64::from(1u32 << 20)
}

/// Renders.
pub fn run(args: &Args) -> Result<(), String> {
    if args.output.extension().and_then(|e| e.to_str()) != Some("exr") {
        return Err(format!(
            "the output {} must end in .exr (a .png preview is written beside it)",
            args.output.display()
        ));
    }
    check_folder(&args.output)?;
    let stem = args
        .output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("out")
        .to_string();
    let t0 = Instant::now();
    let scene =
        load_file(&args.scene.scene, &args.scene.load_options()).map_err(|e| e.to_string())?;
    let integrator = Integrator::from_scene(&scene).map_err(|e| e.to_string())?;
    let aov_names: Vec<String> = if args.aov {
        integrator.aov_names()
    } else {
        Vec::new()
    };
    for s in [stem.clone(), format!("{stem}.partial")] {
        check_not_inputs(&outputs(&args.output, &s, args, &aov_names), &scene.inputs)?;
    }
    let load_time = t0.elapsed();
    if !args.quiet {
        eprintln!(
            "loaded {} in {:.3}s (BVH {:.3}s{}): {} shapes ({} triangles), {} emitters, {}×{} at {} spp, integrator {}",
            args.scene.scene.display(),
            load_time.as_secs_f64(),
            scene.accel_build_seconds,
            memory("VmRSS:").map_or(String::new(), |b| format!(", resident {:.1} MiB", mib(b))),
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
    // Ctrl-C stops starting new tiles; what is finished is written, to separate files.
    let cancel = crate::cancel::on_ctrl_c(
        "finishing the tiles in flight and writing what is done to OUTPUT.partial.exr",
    );
    // The AOVs cost a second splat per sample (and OCV's fit report): only with --aov.
    // The only pass: a pooled estimator's pixels keep no state beyond their own samples.
    let pass = Pass::only(scene.sampler.sample_count, 0, args.aov);
    let r = render_pass(
        &scene,
        &integrator,
        &pass,
        args.threads,
        &|d, t| progress.update(d, t),
        &cancel,
    )?;
    let (image, stats) = (&r.image, r.stats);
    let render_time = t1.elapsed().as_secs_f64();
    let partial = stats.tiles_done < stats.tiles_total;
    // A partial image never replaces a good one: it goes to OUTPUT.partial.exr, marked.
    let stem = if partial {
        format!("{stem}.partial")
    } else {
        stem
    };
    let paths = outputs(&args.output, &stem, args, &aov_names);
    let meta = vec![
        ("scene".to_string(), args.scene.scene.display().to_string()),
        ("integrator".to_string(), integrator.name().to_string()),
        ("spp".to_string(), scene.sampler.sample_count.to_string()),
        ("samples".to_string(), stats.samples.to_string()),
        (
            "nonfinite_samples".to_string(),
            format!("{} (dropped)", stats.invalid),
        ),
        (
            "partial".to_string(),
            if partial {
                format!(
                    "yes: {} of {} tiles rendered; the others are black",
                    stats.tiles_done, stats.tiles_total
                )
            } else {
                "no".to_string()
            },
        ),
    ];
    let enc = |e: String| format!("cannot encode the output: {e}");
    let mut files = vec![
        (paths[0].clone(), image.exr_bytes(&meta).map_err(enc)?),
        (paths[1].clone(), image.png_bytes().map_err(enc)?),
    ];
    if args.variance {
        let path = args.output.with_file_name(format!("{stem}_variance.exr"));
        files.push((path, r.variance.exr_bytes(&meta).map_err(enc)?));
    }
    if args.aov && r.aovs.is_empty() {
        eprintln!(
            "note: integrator {} has no auxiliary outputs",
            integrator.name()
        );
    }
    for (name, values) in r.aovs.iter().filter(|_| args.aov) {
        let img = ocv_render::image::Image {
            width: r.image.width,
            height: r.image.height,
            data: values
                .iter()
                .map(|v| [if v.is_finite() { *v } else { 0.0 }; 3])
                .collect(),
        };
        let path = args.output.with_file_name(format!("{stem}_{name}.exr"));
        files.push((path, img.exr_bytes(&meta).map_err(enc)?));
    }
    {
        // A second Ctrl-C now waits for the files, which land together.
        let _hold = crate::cancel::hold();
        write_all_atomic(&files)?;
    }
    if partial {
        eprintln!(
            "warning: interrupted after {} of {} tiles; wrote them to {} (the unrendered tiles are black); {} is untouched",
            stats.tiles_done,
            stats.tiles_total,
            paths[0].display(),
            args.output.display()
        );
    }
    if stats.invalid > 0 {
        eprintln!(
            "warning: {} of {} samples were NaN or infinite and were dropped",
            stats.invalid, stats.samples
        );
    }
    let overflow = image.overflowing_pixels();
    if overflow > 0 {
        eprintln!(
            "warning: {overflow} pixels exceed the range of a 32-bit float and are infinite in {}",
            paths[0].display()
        );
    }
    eprintln!(
        "wrote {} and {}; render {:.3}s, {:.3} M samples/s ({} threads){}",
        paths[0].display(),
        paths[1].display(),
        render_time,
        stats.samples as f64 / render_time / 1e6,
        if args.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            args.threads
        },
        memory("VmHWM:").map_or(String::new(), |b| format!(
            ", peak memory {:.1} MiB",
            mib(b)
        ))
    );
    if let Some(report) = integrator.report() {
        eprintln!("{report}");
    }
    if partial {
        return Err(
            "the render was interrupted; the finished tiles are in the .partial files".into(),
        );
    }
    Ok(())
}
