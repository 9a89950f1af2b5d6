//! `ocv reference`: render (or resume, or find in the cache) a scene's high-sample
//! balance-MIS reference with its per-pixel variance.

use std::path::PathBuf;

use crate::eval_args::{load_dms, show_reference, RayArgs, RefArgs};
use crate::progress::Progress;
use crate::scene_args::SceneArgs;

/// Arguments of `ocv reference`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    reference: RefArgs,
    /// Also write the reference as this EXR (and OUTPUT_variance.exr beside it).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    #[command(flatten)]
    pub(crate) ray: RayArgs,
}

/// Renders or loads the reference (on the Ray cluster of `--ray`, through `remote`).
pub fn run(args: &Args, remote: Option<&dyn crate::Remote>) -> Result<(), String> {
    if let Some(o) = &args.output {
        if o.extension().and_then(|e| e.to_str()) != Some("exr") {
            return Err(format!("the output {} must end in .exr", o.display()));
        }
    }
    args.scene.refuse_estimator(
        "reference",
        "a reference is always rendered with balance-heuristic MIS",
    )?;
    let (scene, base) = load_dms(
        &args.scene.scene,
        &args.scene.load_options_keep_integrator(),
    )?;
    let spe = args.scene.spe.unwrap_or(base.spe);
    let spec = args.reference.spec(spe);
    let cache = args.reference.cache();
    let progress = Progress::new("reference", !args.quiet);
    let cancel = crate::cancel::on_ctrl_c(
        "stopping after the pass in flight; the checkpoint keeps every finished pass",
    );
    let exec = args
        .ray
        .executor(remote, &args.scene, &scene, args.threads, &cancel)?;
    let result = ocv_eval::reference::ensure_on(
        &scene,
        &base,
        &cache,
        &spec,
        exec.as_ref(),
        &|p, n, d, t| show_reference(&progress, "", p, n, d, t),
    );
    progress.finish();
    let (r, info) = result?;
    eprintln!(
        "reference {}: {} spp in {:.1}s of rendering ({} passes from the cache, {} rendered now)",
        info.path.display(),
        info.spp,
        info.seconds,
        info.cached_passes,
        info.rendered_passes
    );
    if let Some(o) = &args.output {
        r.image.write_exr(o)?;
        let stem = o
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("reference");
        r.variance
            .write_exr(&o.with_file_name(format!("{stem}_variance.exr")))?;
        r.image.write_png(&o.with_extension("png"))?;
        eprintln!("wrote {}", o.display());
    }
    Ok(())
}
