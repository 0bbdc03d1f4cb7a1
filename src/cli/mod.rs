//! Command-line interface (clap). Each subcommand lives in its own file.

mod analyze;
mod bench;
mod calibrate;
mod fidelity;
mod fit;
mod progress;
mod simulate;
mod study;
mod synth;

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
    /// Import load-frame records and derive properties and failure envelopes.
    Analyze(analyze::AnalyzeArgs),
    /// Time the DEM engine on a triaxial-like scene.
    Bench(bench::BenchArgs),
    /// Calibrate DEM micro-properties against lab peaks.
    Calibrate(calibrate::CalibrateArgs),
    /// Measure speed against accuracy: one triaxial scene at a ladder of numerical settings.
    Fidelity(fidelity::FidelityArgs),
    /// Fit failure envelopes to a table of peak stresses.
    Fit(fit::FitArgs),
    /// Write synthetic load-frame files (a preset, or one explicit test).
    Synth(synth::SynthArgs),
    /// Run a DEM scene file (free or triaxial) and write its outputs.
    Simulate(simulate::SimulateArgs),
    /// Sweep scene fields over packings: tables, figures and trends (docs/studies.md).
    Study(study::StudyArgs),
    /// Run one Slurm array task of a study (written into the array script by `study`).
    StudyTask(study::StudyTaskArgs),
}

/// The worker pool of `--threads N` (default: all cores).
fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        anyhow::ensure!(n > 0, "--threads must be at least 1");
        pool = pool.num_threads(n);
    }
    anyhow::Context::context(pool.build(), "cannot start the thread pool")
}

/// Parses the command line, runs the command and maps errors to `error: ...` and exit code 1.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Command::Analyze(args) => analyze::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Calibrate(args) => calibrate::run(args),
        Command::Fidelity(args) => fidelity::run(args),
        Command::Fit(args) => fit::run(args),
        Command::Synth(args) => synth::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Study(args) => study::run(args),
        Command::StudyTask(args) => study::run_task(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
