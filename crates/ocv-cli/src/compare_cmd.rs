//! `ocv compare`: estimators side by side on one scene against its cached reference, at
//! equal samples and equal time, written as a report folder.

use std::path::PathBuf;

use ocv_eval::compare::{compare, CompareSpec};
use ocv_eval::metrics::DEFAULT_SCALE;
use ocv_eval::variant::parse_estimators;

use crate::eval_args::{load_dms, show_reference, RefArgs};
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
    /// Estimators to compare, comma-separated; the first is the baseline whose time sets
    /// the equal-time budget.
    #[arg(long, default_value = "mis,ocv")]
    pub estimators: String,
    /// Equal samples only, or also equal time.
    #[arg(long, value_enum, default_value = "both")]
    pub mode: Mode,
    /// Equal-time budget as a multiple of the baseline's equal-samples render time.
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
}

/// Compares.
pub fn run(args: &Args) -> Result<(), String> {
    args.compare.check()?;
    let estimators = parse_estimators(&args.compare.estimators)?;
    let path = &args.scene.scene;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let (scene, base) = load_dms(path, &args.scene.load_options_keep_integrator())?;
    let spe = args.scene.spe.unwrap_or(base.spe);
    let spp = args.scene.spp.unwrap_or(scene.sampler.sample_count);
    let cancel = crate::cancel::on_ctrl_c("stopping after the pass in flight");
    let progress = Progress::new(&name, !args.compare.quiet);
    let reference = ocv_eval::reference::ensure(
        &scene,
        &base,
        &args.reference.cache(),
        &args.reference.spec(spe),
        args.compare.threads,
        &|p, n, d, t| show_reference(&progress, "reference ", p, n, d, t),
        &cancel,
    );
    progress.finish();
    let (reference, info) = reference?;
    let spec = CompareSpec {
        base: base.clone(),
        estimators,
        spe: Some(spe),
        spp,
        equal_time: args.compare.mode == Mode::Both,
        budget_factor: args.compare.budget_factor,
        scale: args.compare.scale,
        threads: args.compare.threads,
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
    let c = c?;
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
    if let Some((base, rest)) = c.methods.split_first() {
        for m in rest {
            if let Some(r) = ocv_eval::compare::paired_time_ratio(m, base) {
                println!(
                    "{}: time per pass {r:.3}× {}'s (median over {} paired passes)",
                    m.estimator.name,
                    base.estimator.name,
                    m.curve.len().min(base.curve.len())
                );
            }
        }
    }
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!("wrote {}", out.join("index.html").display());
    Ok(())
}
