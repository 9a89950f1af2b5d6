//! The `ocv` command-line program as a library: the binary (`main.rs`) and the Python
//! package (`crates/ocv-python`, `python -m ocv`) run the same commands through [`run`].
//! A command given `--ray ADDRESS` renders its passes on a Ray cluster: the binary hands
//! such a command to the Python package, whose [`Remote`] sends the passes to Ray
//! workers, each of which renders them with [`worker::run_job`].
//!
//! Subcommands (one module each):
//! - `ocv render`: render a Mitsuba 3 scene to EXR + PNG.
//! - `ocv info`: what a scene file loads to.
//! - `ocv integrals`: every estimator on the built-in known-answer integrals, side by side.
//! - `ocv reference`: a scene's cached high-sample MIS reference.
//! - `ocv compare`: estimators side by side on a scene, written as a report.
//! - `ocv paper`: the paper's Table 1 on the built-in scenes.
//! - `ocv sweep`: every estimator × SPE and plain `direct` at equal time on a scene.
//! - `ocv metrics`: any renderer's EXR images scored against a reference.

use clap::{Parser, Subcommand};

pub mod cancel;
mod compare_cmd;
mod eval_args;
mod image_args;
mod info;
mod integrals;
mod metrics_cmd;
mod paper_cmd;
mod progress;
mod reference_cmd;
mod render_cmd;
pub mod scene_args;
mod sweep_cmd;
pub mod worker;

/// Optimizing control variate estimators for rendering, side by side.
#[derive(Debug, Parser)]
#[command(name = "ocv", version, about)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
/// A subcommand.
pub enum Command {
    /// Render a Mitsuba 3 scene to a linear EXR and an sRGB PNG.
    Render(render_cmd::Args),
    /// Show what a scene file loads to.
    Info(info::Args),
    /// Compare every estimator on the built-in integrals with known answers.
    Integrals(integrals::Args),
    /// Render (or resume, or find in the cache) a scene's high-sample MIS reference.
    Reference(reference_cmd::Args),
    /// Compare estimators on a scene at equal samples and equal time; write a report.
    Compare(compare_cmd::Args),
    /// Reproduce the paper's Table 1 on the built-in scenes and write the report.
    Paper(paper_cmd::Args),
    /// Every estimator at every samples-per-estimate, and plain direct, at equal time on
    /// a scene: where OCV pays; write a report.
    Sweep(sweep_cmd::Args),
    /// Score EXR images from any renderer against a reference: perceptual error, relMSE,
    /// MSE, FLIP, and the bias of independent renders.
    Metrics(metrics_cmd::Args),
}

/// Where a command given `--ray ADDRESS` sends its passes.
pub trait Remote {
    /// An executor sending jobs to the cluster at `address`; every job carries `context`
    /// (the flags a worker loads the scene with, see [`worker`]), the scene's content hash
    /// and the worker's render threads.
    fn executor(
        &self,
        address: &str,
        context: Vec<String>,
        scene_hash: u64,
        threads: usize,
    ) -> Result<Box<dyn ocv_eval::exec::Executor + '_>, String>;
}

impl Command {
    /// The `--ray` address of a command that takes one, when given.
    pub fn ray(&self) -> Option<&str> {
        match self {
            Self::Reference(a) => a.ray.address.as_deref(),
            Self::Sweep(a) => a.ray.address.as_deref(),
            _ => None,
        }
    }
}

/// Runs a parsed command; commands given `--ray` need `remote`.
pub fn run(cli: &Cli, remote: Option<&dyn Remote>) -> Result<(), String> {
    match &cli.command {
        Command::Render(args) => render_cmd::run(args),
        Command::Info(args) => info::run(args),
        Command::Integrals(args) => integrals::run(args),
        Command::Reference(args) => reference_cmd::run(args, remote),
        Command::Compare(args) => compare_cmd::run(args),
        Command::Paper(args) => paper_cmd::run_cmd(args),
        Command::Sweep(args) => sweep_cmd::run(args, remote),
        Command::Metrics(args) => metrics_cmd::run(args),
    }
}
