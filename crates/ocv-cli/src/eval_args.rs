//! Flags and setup shared by `ocv reference`, `ocv compare` and `ocv paper`.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use ocv_eval::exec::{Executor, Local};
use ocv_eval::reference::{default_cache, ReferenceSpec};
use ocv_render::integrator::DmsSettings;
use ocv_render::scene::{load_file, LoadOptions, Scene};

use crate::progress::Progress;
use crate::scene_args::SceneArgs;
use crate::Remote;

/// Reference settings.
#[derive(Debug, clap::Args)]
pub struct RefArgs {
    /// Samples per pixel of the reference (balance MIS).
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(2..=16_777_216))]
    pub ref_spp: u32,
    /// Passes the reference is rendered in (checkpointed after each; its luminance
    /// variance is estimated between them).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(2..=65_536))]
    pub ref_passes: u32,
    /// Cache folder for references [default: $OCV_CACHE, $XDG_CACHE_HOME/ocv or ~/.cache/ocv].
    #[arg(long)]
    pub cache: Option<PathBuf>,
}

/// Rendering on a Ray cluster.
#[derive(Debug, clap::Args)]
pub struct RayArgs {
    /// Render the passes on the Ray cluster at ADDRESS (`host:port` of its head, `auto`
    /// for the one this machine belongs to, `local` to start one here). Needs Python's
    /// `ocv` package and `ray` (the command runs through `$OCV_PYTHON -m ocv`); every node
    /// needs the scene's files at the same path. The numbers are those of a local run of
    /// the same passes.
    #[arg(long = "ray", value_name = "ADDRESS")]
    pub address: Option<String>,
    /// Render threads of each Ray actor (each asks Ray for as many CPUs; the cluster gets
    /// one actor per that many CPUs).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub ray_threads: u32,
}

impl RayArgs {
    /// Where the passes of a command on `scene` (loaded from `scene_args`) run: on the Ray
    /// cluster when `--ray` was given (through `remote`), else here with `threads`.
    pub fn executor<'a>(
        &self,
        remote: Option<&'a dyn Remote>,
        scene_args: &SceneArgs,
        scene: &'a Scene,
        threads: usize,
        cancel: &'a AtomicBool,
    ) -> Result<Box<dyn Executor + 'a>, String> {
        let Some(address) = &self.address else {
            return Ok(Box::new(Local {
                scene,
                threads,
                cancel,
            }));
        };
        let remote = remote.ok_or(
            "--ray runs through Python's ocv package: use `python -m ocv` (the ocv binary does so itself)",
        )?;
        remote.executor(
            address,
            scene_args.context()?,
            scene.content_hash,
            self.ray_threads as usize,
        )
    }
}

impl RefArgs {
    /// The cache folder.
    pub fn cache(&self) -> PathBuf {
        self.cache.clone().unwrap_or_else(default_cache)
    }

    /// The reference spec for a scene whose estimates take `spe` samples.
    pub fn spec(&self, spe: u32) -> ReferenceSpec {
        ReferenceSpec {
            spp: self.ref_spp,
            passes: self.ref_passes.min(self.ref_spp),
            spe,
        }
    }
}

/// Loads `path` for comparing estimators (once), with the `dms` settings they share: the
/// scene's own when its integrator is `dms`, else dms's defaults.
pub fn load_dms(
    path: &std::path::Path,
    opts: &LoadOptions,
) -> Result<(Scene, DmsSettings), String> {
    let scene = load_file(path, opts).map_err(|e| e.to_string())?;
    let base = ocv_eval::variant::base_dms(&scene)?;
    Ok((scene, base))
}

/// Shows a reference's progress `(pass, passes, tiles done, tiles)` on `progress`.
pub fn show_reference(progress: &Progress, label: &str, p: u32, n: u32, d: usize, t: usize) {
    let frac = (f64::from(p) + d as f64 / t.max(1) as f64) / f64::from(n.max(1));
    progress.status(&format!("{label}pass {}/{n}", (p + 1).min(n)), frac);
}

/// A scene's name for reports: its file stem.
pub fn scene_name(path: &std::path::Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into())
}

/// The reference of `scene` for estimates of `spe` samples: from the cache of `args`,
/// rendering the passes it lacks with a progress bar (unless `quiet`).
#[allow(
    clippy::too_many_arguments,
    reason = "the settings of one reference, passed through"
)]
pub fn ensure_reference(
    scene: &Scene,
    base: &DmsSettings,
    args: &RefArgs,
    spe: u32,
    exec: &dyn Executor,
    name: &str,
    quiet: bool,
) -> Result<
    (
        ocv_eval::metrics::Reference,
        ocv_eval::reference::ReferenceInfo,
    ),
    String,
> {
    let progress = Progress::new(name, !quiet);
    let reference = ocv_eval::reference::ensure_on(
        scene,
        base,
        &args.cache(),
        &args.spec(spe),
        exec,
        &|p, n, d, t| show_reference(&progress, "reference ", p, n, d, t),
    );
    progress.finish();
    reference
}
