//! `ocv`: the command-line program of the ocv project (the commands are in the library,
//! `lib.rs`). A command given `--ray ADDRESS` is handed to the Python package (`python -m
//! ocv`, with the interpreter `$OCV_PYTHON` or `python3`), which runs the same command
//! with its passes on the Ray cluster.

use std::process::ExitCode;

use clap::Parser;
use ocv_cli::{run, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command.ray() {
        Some(_) => ray_via_python(),
        None => run(&cli, None),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs this command line with `python -m ocv` (which has Ray), passing its exit status on.
fn ray_via_python() -> Result<(), String> {
    let python = std::env::var("OCV_PYTHON").unwrap_or_else(|_| "python3".into());
    let status = std::process::Command::new(&python)
        .args(["-m", "ocv"])
        .args(std::env::args_os().skip(1))
        .status()
        .map_err(|e| {
            format!(
                "--ray runs the command with Python's ocv package and Ray, but {python} could not start ({e}); install them (pip install ./python ray) and set OCV_PYTHON to that interpreter"
            )
        })?;
    match status.code() {
        Some(0) => Ok(()),
        Some(c) => std::process::exit(c),
        None => Err(format!("{python} -m ocv was stopped by a signal")),
    }
}
