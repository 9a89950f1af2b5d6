//! `ocv paper`: the paper's Table 1 (direct-lighting rows and the Box row) on the built-in scenes, with
//! cached references, printed next to the paper's numbers and written as a report.

use std::fmt::Write as _;
use std::path::PathBuf;

use ocv_eval::metrics::DEFAULT_SCALE;
use ocv_eval::paper::{
    default_scenes, default_statue, run, summary_markdown, PaperOptions, FULL, QUICK,
};
use ocv_eval::reference::default_cache;

use crate::progress::Progress;

/// Arguments of `ocv paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Reduced resolutions and references (a few minutes on two cores) instead of the
    /// paper's resolutions.
    #[arg(long)]
    quick: bool,
    /// Report folder.
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Only these scenes (comma-separated: checkers, buddha, room, cbox).
    #[arg(long)]
    only: Option<String>,
    /// Folder of the built-in scenes [default: the source tree's scenes/builtin].
    #[arg(long)]
    scenes: Option<PathBuf>,
    /// Mesh for the buddha scene's statue [default: ../shared/data/meshes/bunny.ply when
    /// present, else the procedural statue.ply].
    #[arg(long, conflicts_with = "procedural_statue")]
    statue: Option<PathBuf>,
    /// Use the procedural statue even when the bunny is present.
    #[arg(long)]
    procedural_statue: bool,
    /// Cache folder for references [default: $OCV_CACHE, $XDG_CACHE_HOME/ocv or ~/.cache/ocv].
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Reference samples as a multiple of the preset's: above 1 less reference noise in
    /// the errors (they are corrected for it either way), below 1 a quicker first look.
    #[arg(long, default_value_t = 1.0)]
    ref_scale: f64,
    /// Absolute luminance scale of the perceptual error: cd/m² per unit of Y.
    #[arg(long, default_value_t = DEFAULT_SCALE)]
    scale: f64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Methods to compare besides Table 1's mis and ocv, comma-separated
    /// (`NAME[@KEY=VALUE]...`, as `ocv compare --methods`); plain `direct` is always
    /// added.
    #[arg(long, default_value = "")]
    methods: String,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs Table 1.
pub fn run_cmd(args: &Args) -> Result<(), String> {
    if !(args.scale > 0.0) || !args.scale.is_finite() {
        return Err(format!(
            "--scale must be a positive number of cd/m², got {}",
            args.scale
        ));
    }
    let scenes = args.scenes.clone().unwrap_or_else(default_scenes);
    if !scenes.join("checkers.xml").exists() {
        return Err(format!(
            "no built-in scenes in {}: run from the repository root or pass --scenes DIR",
            scenes.display()
        ));
    }
    let statue = if args.procedural_statue {
        None
    } else {
        args.statue.clone().or_else(|| default_statue(&scenes))
    };
    if let Some(s) = &statue {
        if !s.exists() {
            return Err(format!("--statue {} does not exist", s.display()));
        }
    }
    let preset = if args.quick { QUICK } else { FULL }.with_ref_scale(args.ref_scale)?;
    let methods = if args.methods.trim().is_empty() {
        Vec::new()
    } else {
        ocv_eval::method::parse_methods(&args.methods, None)?
    };
    let opts = PaperOptions {
        methods,
        scenes,
        statue: statue.clone(),
        preset,
        only: args
            .only
            .as_deref()
            .map(|s| {
                s.split(',')
                    .map(|x| x.trim().to_string())
                    .filter(|x| !x.is_empty())
                    .collect()
            })
            .unwrap_or_default(),
        cache: args.cache.clone().unwrap_or_else(default_cache),
        scale: args.scale,
        threads: args.threads,
    };
    eprintln!(
        "ocv paper ({}): references cached in {}; buddha's statue: {}",
        preset.label(),
        opts.cache.display(),
        statue.as_ref().map_or_else(
            || "procedural statue.ply".to_string(),
            |s| s.display().to_string()
        )
    );
    let cancel = crate::cancel::on_ctrl_c(
        "stopping after the pass in flight (references keep their finished passes)",
    );
    let progress = Progress::new("paper", !args.quiet);
    let results = run(&opts, &|m, f| progress.status(m, f), &cancel);
    progress.finish();
    let results = results?;
    let summary = summary_markdown(&results, &preset);
    let mut intro = String::new();
    let _ = write!(
        intro,
        "Fan et al. 2006, Table 1, on ocv's built-in scenes, {}: three direct-lighting \
         rows (`dms`), and the Box with irradiance caching (`irrcache`, global illumination, \
         against a `dms` reference of unbounded paths). \
         Errors: noise-corrected perceptual RMS error (eq. 12), luminance scale {} cd/m² per unit, \
         so absolute errors are not comparable with the paper's; ratios are. \
         Times are measured here, interleaving the methods pass by pass. Plain `direct` \
         (one light and one BSDF sample per camera sample, power heuristic, as many shading \
         samples per pixel; for the Box, Mitsuba 3's `path`) is the baseline users run today: \
         every row gives its error over the baseline's, and its measured bias.\n\n{summary}",
        preset.label(),
        args.scale
    );
    let comparisons: Vec<_> = results.into_iter().map(|(_, c)| c).collect();
    ocv_eval::report::write(&args.out, "ocv paper: Table 1", &intro, &comparisons)?;
    println!("{summary}");
    let rows: Vec<_> = comparisons.iter().flat_map(|c| c.rows()).collect();
    println!("{}", ocv_eval::report::markdown(&rows));
    for c in &comparisons {
        for w in &c.warnings {
            eprintln!("warning: {w}");
        }
    }
    eprintln!("wrote {}", args.out.join("index.html").display());
    Ok(())
}
