//! `ocv`: the command-line program of the ocv project.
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

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cancel;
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
mod scene_args;
mod sweep_cmd;

/// Optimizing control variate estimators for rendering, side by side.
#[derive(Debug, Parser)]
#[command(name = "ocv", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render_cmd::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Integrals(args) => integrals::run(&args),
        Command::Reference(args) => reference_cmd::run(&args),
        Command::Compare(args) => compare_cmd::run(&args),
        Command::Paper(args) => paper_cmd::run_cmd(&args),
        Command::Sweep(args) => sweep_cmd::run(&args),
        Command::Metrics(args) => metrics_cmd::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
