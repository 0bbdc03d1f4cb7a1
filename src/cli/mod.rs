//! Command-line interface (clap). Each subcommand lives in its own file.

mod simulate;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// triax: triaxial-test import, analysis, DEM simulation and calibration.
#[derive(Debug, Parser)]
#[command(name = "triax", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a DEM scene file and write its history and summary.
    Simulate(simulate::SimulateArgs),
}

/// Parses the command line, runs the command and maps errors to `error: ...` and exit code 1.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Command::Simulate(args) => simulate::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
