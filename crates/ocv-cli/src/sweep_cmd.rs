//! `ocv sweep`: every estimator × samples per estimate, and plain `direct`, at the same
//! time budget on one scene; where OCV pays and where it does not, written as a report.

use std::path::PathBuf;

use ocv_eval::metrics::DEFAULT_SCALE;
use ocv_eval::sweep::{sweep_on, SweepSpec, DEFAULT_SPES};

use crate::eval_args::{ensure_reference, load_dms, scene_name, RayArgs, RefArgs};
use crate::progress::Progress;
use crate::scene_args::SceneArgs;

/// Arguments of `ocv sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Seconds of rendering per configuration (all run interleaved, so the whole sweep
    /// takes about this times the number of configurations).
    #[arg(long, default_value_t = 4.0)]
    budget: f64,
    /// Estimators to sweep, comma-separated [default: every registered estimator].
    #[arg(long)]
    estimators: Option<String>,
    /// Samples per estimate to try, comma-separated.
    #[arg(long, default_value = "1,2,4,8,16,32,64")]
    spes: String,
    #[command(flatten)]
    reference: RefArgs,
    /// Absolute luminance scale of the perceptual error: cd/m² per unit of Y.
    #[arg(long, default_value_t = DEFAULT_SCALE)]
    scale: f64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Report folder [default: sweep-<scene file stem>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Render exactly the passes of an earlier sweep's `plan.json` (same estimators and
    /// SPEs) instead of planning them from timings: the same images, errors and bias,
    /// bit for bit, on any machine.
    #[arg(long, value_name = "PLAN.json")]
    replay: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) ray: RayArgs,
}

fn parse_spes(list: &str) -> Result<Vec<u32>, String> {
    let mut v = Vec::new();
    for s in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let n = s
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=65_536).contains(n))
            .ok_or_else(|| format!("--spes: \"{s}\" is not a whole number from 1 to 65536"))?;
        if !v.contains(&n) {
            v.push(n);
        }
    }
    if v.is_empty() {
        return Err(format!(
            "--spes needs at least one number, e.g. {}",
            DEFAULT_SPES.map(|s| s.to_string()).join(",")
        ));
    }
    Ok(v)
}

fn parse_estimators(
    list: Option<&str>,
) -> Result<Vec<&'static ocv_estimators::EstimatorInfo>, String> {
    let Some(list) = list else {
        return Ok(ocv_estimators::ESTIMATORS.iter().collect());
    };
    let mut v: Vec<&'static ocv_estimators::EstimatorInfo> = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let e = ocv_estimators::registry::lookup(name).map_err(|e| format!("--estimators: {e}"))?;
        if !v.contains(&e) {
            v.push(e);
        }
    }
    if v.is_empty() {
        return Err("--estimators needs at least one estimator, e.g. mis,ocv".into());
    }
    Ok(v)
}

/// Sweeps (on the Ray cluster of `--ray`, through `remote`).
pub fn run(args: &Args, remote: Option<&dyn crate::Remote>) -> Result<(), String> {
    if !(args.budget > 0.0) || !args.budget.is_finite() {
        return Err(format!(
            "--budget must be a positive number of seconds, got {}",
            args.budget
        ));
    }
    if !(args.scale > 0.0) || !args.scale.is_finite() {
        return Err(format!(
            "--scale must be a positive number of cd/m², got {}",
            args.scale
        ));
    }
    let spes = parse_spes(&args.spes)?;
    let estimators = parse_estimators(args.estimators.as_deref())?;
    let path = &args.scene.scene;
    let name = scene_name(path);
    args.scene.refuse_estimator(
        "sweep",
        "name the estimators to sweep with --estimators, e.g. --estimators mis,ocv",
    )?;
    let replay = match &args.replay {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            let (of, plan) = ocv_eval::plan::from_json(&text, &p.display().to_string())?;
            if of != name {
                return Err(format!(
                    "{} is the plan of scene \"{of}\", not of \"{name}\"",
                    p.display()
                ));
            }
            Some(plan)
        }
        None => None,
    };
    let (scene, base) = load_dms(path, &args.scene.load_options_keep_integrator())?;
    let spe = args.scene.spe.unwrap_or(base.spe);
    let cancel = crate::cancel::on_ctrl_c("stopping after the pass in flight");
    let exec = args
        .ray
        .executor(remote, &args.scene, &scene, args.threads, &cancel)?;
    let (reference, info) = ensure_reference(
        &scene,
        &base,
        &args.reference,
        spe,
        exec.as_ref(),
        &name,
        args.quiet,
    )?;
    let spec = SweepSpec {
        base,
        estimators,
        spes,
        budget: args.budget,
        scale: args.scale,
        threads: args.threads,
        replay,
    };
    let progress = Progress::new(&name, !args.quiet);
    let s = sweep_on(
        &scene,
        &name,
        reference,
        info.spp,
        &spec,
        exec.as_ref(),
        &|m, f| progress.status(m, f),
    );
    progress.finish();
    let s = s?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sweep-{name}")));
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    ocv_render::image::write_atomic(
        &out.join("plan.json"),
        ocv_eval::plan::to_json(&s.comparison)?.as_bytes(),
    )?;
    let summary = s.summary_markdown();
    let figures = s.write_plots(&out)?;
    let intro = format!(
        "Scene `{}`; every configuration given {:.2} s of rendering (equal time): two small \
         timing sets, then one complete stratified set planned to end near the budget, \
         rendered in passes of about {} shading samples per pixel (parts of that set, so \
         the bias z-scores are conservative); luminance scale {} cd/m² per unit. \
         Best configuration per estimator (highest efficiency 1/(E²t)), with its error \
         ratios to plain `direct` (below 1: better than what renderers do today) and its \
         measured bias (mean signed error and z-score over the image and the worst of \
         4×4 cells):\n\n{summary}",
        path.display(),
        args.budget,
        ocv_eval::sweep::PASS_SHADING_SAMPLES,
        args.scale
    );
    ocv_eval::report::write_with(
        &out,
        &format!("ocv sweep: {name}"),
        &intro,
        std::slice::from_ref(&s.comparison),
        &ocv_eval::report::Extras {
            figures,
            shown: Some(s.shown()),
        },
    )?;
    println!("{}", ocv_eval::report::markdown(&s.comparison.rows()));
    println!("{summary}");
    for w in &s.comparison.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!("wrote {}", out.join("index.html").display());
    Ok(())
}
