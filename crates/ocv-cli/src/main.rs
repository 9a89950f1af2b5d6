//! `ocv`: the command-line program of the ocv project.
//!
//! Subcommands (one module each):
//! - `ocv render`: render a Mitsuba 3 scene to EXR + PNG.
//! - `ocv info`: what a scene file loads to.
//! - `ocv integrals`: every estimator on the built-in known-answer integrals, side by side.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod info;
mod integrals;
mod progress;
mod render_cmd;
mod scene_args;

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render_cmd::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Integrals(args) => integrals::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
