//! `ocv`: the command-line program of the ocv project.
//!
//! Subcommands (one module each):
//! - `ocv integrals`: every estimator on the built-in known-answer integrals, side by side.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod integrals;

/// Optimizing control variate estimators for rendering, side by side.
#[derive(Debug, Parser)]
#[command(name = "ocv", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Compare every estimator on the built-in integrals with known answers.
    Integrals(integrals::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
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
