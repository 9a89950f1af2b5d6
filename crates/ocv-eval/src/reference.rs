//! Cached references: a high-sample balance-MIS render of a scene with its per-pixel
//! variance, rendered in independent passes, checkpointed after every pass (an interrupted
//! run resumes), and kept under a key of the scene's content and every setting that
//! changes the image.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Arc;

use ocv_render::integrator::DmsSettings;
use ocv_render::render::Pass;
use ocv_render::scene::content::{fnv1a, FNV_START};
use ocv_render::scene::Scene;

use crate::accum::Accum;
use crate::exec::{fingerprint, Event, Executor, Job, Local, Work};
use crate::metrics::Reference;

/// Reference passes use random streams from here on, so they never share numbers with the
/// test renders (streams 0, 1, 2, …).
pub const REFERENCE_STREAM_BASE: u64 = 1 << 40;

/// Bumped whenever the renderer changes what a reference holds.
const FORMAT: &str = "ocv-reference-2";

/// How a reference is rendered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReferenceSpec {
    /// Samples per pixel in all.
    pub spp: u32,
    /// Passes (at least 2, for the between-pass luminance variance).
    pub passes: u32,
    /// Samples per estimate of the reference's MIS.
    pub spe: u32,
}

impl ReferenceSpec {
    /// Samples per pixel of each pass (the total is rounded up to a whole number of them).
    pub fn pass_spp(&self) -> u32 {
        self.spp.div_ceil(self.passes.max(1)).max(1)
    }
}

/// What [`ensure`] did.
#[derive(Debug, Clone)]
pub struct ReferenceInfo {
    /// The checkpoint file.
    pub path: PathBuf,
    /// Passes found in the cache when it started.
    pub cached_passes: u32,
    /// Passes rendered now.
    pub rendered_passes: u32,
    /// Samples per pixel of the finished reference.
    pub spp: u64,
    /// Render seconds of the whole reference (all sessions).
    pub seconds: f64,
}

/// The cache key of a reference of `scene` rendered with balance MIS and the mixture
/// settings of `base`.
pub fn key(scene: &Scene, base: &DmsSettings, spec: &ReferenceSpec) -> u64 {
    let mut h = fnv1a(FNV_START, FORMAT.as_bytes());
    h = fnv1a(h, &scene.content_hash.to_le_bytes());
    let settings = format!(
        "{:?}|{:?}|{}|{:?}|{}|{}|{}",
        scene.film,
        scene.sampler.kind,
        scene.sampler.seed,
        scene.camera,
        spec.spe,
        spec.pass_spp(),
        spec.passes
    );
    h = fnv1a(h, settings.as_bytes());
    let mut d = format!(
        "{}|{:?}|{}|{}",
        base.bsdf_weight, base.light_weights, base.max_components, base.hide_emitters
    );
    // Global illumination (direct-lighting references keep their keys).
    if base.max_depth != Some(2) {
        d.push_str(&format!("|depth {:?} {}", base.max_depth, base.rr_depth));
    }
    fnv1a(h, d.as_bytes())
}

/// The checkpoint path of a reference of `scene` in `cache`.
pub fn path(cache: &Path, scene: &Scene, base: &DmsSettings, spec: &ReferenceSpec) -> PathBuf {
    let stem = scene
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    cache.join(format!("{stem}-{:016x}.ocvref", key(scene, base, spec)))
}

/// The default cache folder: `$OCV_CACHE`, else `$XDG_CACHE_HOME/ocv`, else
/// `~/.cache/ocv`, else `.ocv-cache`.
pub fn default_cache() -> PathBuf {
    if let Some(p) = std::env::var_os("OCV_CACHE") {
        return PathBuf::from(p);
    }
    if let Some(p) = std::env::var_os("XDG_CACHE_HOME") {
        return PathBuf::from(p).join("ocv");
    }
    if let Some(p) = std::env::var_os("HOME") {
        return PathBuf::from(p).join(".cache").join("ocv");
    }
    PathBuf::from(".ocv-cache")
}

/// Progress of a reference: `(passes done, passes total, tiles done, tiles total)`.
pub type ReferenceProgress<'a> = &'a (dyn Fn(u32, u32, usize, usize) + Sync);

/// Loads the reference of `scene` from `cache`, rendering the passes it lacks here (and
/// checkpointing after each), with the `dms` integrator of `base` and balance MIS. When
/// `cancel` is set it stops after the pass in flight, keeps the checkpoint and returns an
/// error saying how to resume.
pub fn ensure(
    scene: &Scene,
    base: &DmsSettings,
    cache: &Path,
    spec: &ReferenceSpec,
    threads: usize,
    progress: ReferenceProgress<'_>,
    cancel: &AtomicBool,
) -> Result<(Reference, ReferenceInfo), String> {
    let local = Local {
        scene,
        threads,
        cancel,
    };
    ensure_on(scene, base, cache, spec, &local, progress)
}

/// [`ensure`] with the missing passes rendered by `exec` (all at once, added and
/// checkpointed in order: the same file as a local run).
pub fn ensure_on(
    scene: &Scene,
    base: &DmsSettings,
    cache: &Path,
    spec: &ReferenceSpec,
    exec: &dyn Executor,
    progress: ReferenceProgress<'_>,
) -> Result<(Reference, ReferenceInfo), String> {
    if spec.passes < 2 {
        return Err("a reference needs at least 2 passes (for its variance)".into());
    }
    let work = Work::Reference { spe: spec.spe };
    let integrator = Arc::new(work.build(scene, base)?);
    std::fs::create_dir_all(cache)
        .map_err(|e| format!("cannot create the cache folder {}: {e}", cache.display()))?;
    let k = key(scene, base, spec);
    let file = path(cache, scene, base, spec);
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let pass_spp = spec.pass_spp();
    let mut acc = match Accum::load(&file, k) {
        Ok(Some(a))
            if (a.width, a.height) == (w, h)
                && a.spp == u64::from(a.passes) * u64::from(pass_spp) =>
        {
            a
        }
        Ok(Some(_)) => {
            eprintln!(
                "warning: {}: its size or sample count does not match its settings; starting the reference again",
                file.display()
            );
            Accum::new(w, h)
        }
        Ok(None) => Accum::new(w, h),
        Err(e) => {
            eprintln!("warning: {e}; starting the reference again");
            Accum::new(w, h)
        }
    };
    let cached = acc.passes;
    // Every pass is a complete, independent set (so passes give an unbiased between-pass
    // variance even with a stratified sampler).
    let fingerprint = fingerprint(&integrator);
    let jobs: Vec<Job> = (cached..spec.passes)
        .map(|p| Job {
            work: work.clone(),
            integrator: integrator.clone(),
            fingerprint,
            pass: Pass::whole(pass_spp, REFERENCE_STREAM_BASE + u64::from(p), false),
            chain: None,
        })
        .collect();
    let current = AtomicU32::new(cached);
    let complete = exec.run(
        &jobs,
        &|d, t| progress(current.load(Ordering::Relaxed), spec.passes, d, t),
        &mut |ev| match ev {
            Event::Started(i) => {
                let p = cached + i as u32;
                current.store(p, Ordering::Relaxed);
                progress(p, spec.passes, 0, 1);
                Ok(())
            }
            Event::Done(_, out) => {
                acc.add_output(&out, pass_spp)?;
                acc.save(&file, k)
            }
        },
    )?;
    if !complete {
        return Err(format!(
            "interrupted: the reference keeps {} of {} passes in {}; run the same command again to resume",
            acc.passes,
            spec.passes,
            file.display()
        ));
    }
    progress(spec.passes, spec.passes, 1, 1);
    if let Some(w) = acc.dropped_warning("the reference") {
        eprintln!("{w}");
    }
    let info = ReferenceInfo {
        path: file,
        cached_passes: cached,
        rendered_passes: acc.passes - cached,
        spp: acc.spp,
        seconds: acc.seconds,
    };
    Ok((acc.reference(), info))
}
