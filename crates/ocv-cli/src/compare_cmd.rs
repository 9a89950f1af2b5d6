//! `ocv compare`: estimators side by side on one scene against its cached reference, at
//! equal samples and equal time, written as a report folder.

use std::path::PathBuf;

use ocv_eval::compare::{compare, CompareSpec};
use ocv_eval::metrics::DEFAULT_SCALE;

use crate::eval_args::{ensure_reference, load_dms, scene_name, RefArgs};
use crate::image_args::read_all;
use crate::progress::Progress;
use crate::scene_args::SceneArgs;

/// Which comparisons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Equal samples per pixel (the paper's Table 1).
    Samples,
    /// Equal samples, then equal wall-clock time.
    Both,
}

/// Comparison settings shared with `ocv paper`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Methods to compare, comma-separated: an estimator (the dms integrator with it) or
    /// an integrator, each optionally with @key=value settings, e.g.
    /// `direct,mis@spe=64,ocv@spe=8@spp=32` (see the README). The first one's time sets
    /// the equal-time budget; the plain baseline is added when missing (`direct`; `path` when
    /// the `dms` settings render global illumination, `--param max_depth=-1`).
    #[arg(long, alias = "estimators", default_value = "mis,ocv")]
    pub methods: String,
    /// Equal samples only, or also equal time.
    #[arg(long, value_enum, default_value = "both")]
    pub mode: Mode,
    /// Equal-time budget as a multiple of the baseline's equal-samples render time (raised
    /// to 8½ passes of the slowest method where that is more: a bias z-score needs 8).
    #[arg(long, default_value_t = 2.0)]
    pub budget_factor: f64,
    /// Absolute luminance scale of the perceptual error: cd/m² per unit of Y.
    #[arg(long, default_value_t = DEFAULT_SCALE)]
    pub scale: f64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

impl CompareArgs {
    /// Checks the numbers.
    pub fn check(&self) -> Result<(), String> {
        if !(self.budget_factor > 0.0) || !self.budget_factor.is_finite() {
            return Err(format!(
                "--budget-factor must be a positive number, got {}",
                self.budget_factor
            ));
        }
        if !(self.scale > 0.0) || !self.scale.is_finite() {
            return Err(format!(
                "--scale must be a positive number of cd/m², got {}",
                self.scale
            ));
        }
        Ok(())
    }
}

/// Arguments of `ocv compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    compare: CompareArgs,
    #[command(flatten)]
    reference: RefArgs,
    /// Report folder [default: report-<scene file stem>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Images made elsewhere (Mitsuba 3's, pbrt's) to put into the report beside the
    /// methods, scored against the same reference: `A.exr,B.exr` (a row each) or
    /// `LABEL=A.exr,B.exr,...` (independent renders of one method, different seeds: their
    /// mean, and their measured bias from 8). Repeatable. They must have the scene's size.
    #[arg(long, value_name = "FILES")]
    images: Vec<String>,
    /// Samples per pixel of each image given with --images, for the tables [default: the
    /// comparison's --spp].
    #[arg(long, value_name = "N")]
    images_spp: Option<u64>,
}

/// Compares.
pub fn run(args: &Args) -> Result<(), String> {
    args.compare.check()?;
    let path = &args.scene.scene;
    let name = scene_name(path);
    args.scene.refuse_estimator(
        "compare",
        "name the methods to compare with --methods, e.g. --methods mis,ocv",
    )?;
    // Images made elsewhere are read before anything renders, so a bad file fails fast.
    let external = read_all(&args.images)?;
    let (scene, base) = load_dms(path, &args.scene.load_options_keep_integrator())?;
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    for (label, images) in &external {
        if let Some(i) = images.iter().find(|i| (i.width, i.height) != (w, h)) {
            return Err(format!(
                "--images {label}: the image is {}×{} but the scene renders {w}×{h}; render \
                 it at the scene's size, or give --width/--height",
                i.width, i.height
            ));
        }
    }
    let methods = ocv_eval::method::parse_methods(
        &args.compare.methods,
        Some(ocv_eval::method::plain_name(&base)),
    )?;
    let spe = args.scene.spe.unwrap_or(base.spe);
    let spp = args.scene.spp.unwrap_or(scene.sampler.sample_count);
    ocv_eval::method::check_all(&methods, &scene, &base, spe)?;
    let cancel = crate::cancel::on_ctrl_c("stopping after the pass in flight");
    let local = ocv_eval::exec::Local {
        scene: &scene,
        threads: args.compare.threads,
        cancel: &cancel,
    };
    let (reference, info) = ensure_reference(
        &scene,
        &base,
        &args.reference,
        spe,
        &local,
        &name,
        args.compare.quiet,
    )?;
    let spec = CompareSpec {
        base: base.clone(),
        methods,
        spe: Some(spe),
        spp,
        equal_samples: true,
        equal_time: args.compare.mode == Mode::Both,
        budget_factor: args.compare.budget_factor,
        budget_seconds: None,
        scale: args.compare.scale,
        threads: args.compare.threads,
        replay: None,
    };
    let progress = Progress::new(&name, !args.compare.quiet);
    let c = compare(
        &scene,
        &name,
        reference,
        info.spp,
        &spec,
        &|m, f| progress.status(m, f),
        &cancel,
    );
    progress.finish();
    let mut c = c?;
    for (label, images) in &external {
        c.add_external(
            label,
            images,
            args.images_spp.unwrap_or_else(|| u64::from(spp)),
        )?;
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("report-{name}")));
    let rows = c.rows();
    ocv_eval::report::write(
        &out,
        &format!("ocv compare: {name}"),
        &format!(
            "Scene `{}`; luminance scale {} cd/m² per unit.",
            path.display(),
            args.compare.scale
        ),
        std::slice::from_ref(&c),
    )?;
    println!("{}", ocv_eval::report::markdown(&rows));
    for n in ocv_eval::compare::time_ratio_notes(&c) {
        println!("{n}");
    }
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!("wrote {}", out.join("index.html").display());
    Ok(())
}
