//! `triax calibrate`: fit DEM micro-properties to lab peaks (config: `docs/calibration.md`).

use super::progress::Bar;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use triax::calibrate::outputs::summary;
use triax::calibrate::surrogate::Surrogate;
use triax::calibrate::table::table_markdown;
use triax::calibrate::targets::lab_targets;
use triax::calibrate::{Method, Options, TriaxialModel, calibrate, config, dem_model, slurm_model};
use triax::scene::triaxial::fidelity::Preset;
use triax::study::Backend;

/// Calibrate DEM micro-properties against lab peak stresses (and optionally E and nu).
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The calibration config (TOML; see docs/calibration.md).
    #[arg(value_name = "CONFIG.toml")]
    config: PathBuf,
    /// Output folder: run log, calibrated.toml, summary.json, table.md/csv, figures.
    #[arg(long, value_name = "DIR", default_value = "calibration")]
    out: PathBuf,
    /// Continue from the run log in DIR: logged runs are not run again.
    #[arg(long)]
    resume: bool,
    /// Fidelity preset of the answer: fast, balanced or accurate. The config's `fidelity` or
    /// a cheaper preset is calibrated at directly; a costlier one is reached by multi-fidelity
    /// (the config's preset first, its answer then carried to PRESET in at most
    /// `refine.evaluations` evaluations of `refine.packings` packings, default 3 and 3).
    /// Recorded per run, so a resumed run with another preset is not replayed.
    #[arg(long, value_name = "PRESET")]
    fidelity: Option<Preset>,
    /// Worker threads for the runs of one evaluation (0: all cores).
    #[arg(long, default_value_t = 0, value_name = "N")]
    workers: usize,
    /// Optimiser (overrides the config's `method`).
    #[arg(long, value_enum, ignore_case = true)]
    method: Option<Method>,
    /// Simulator: `dem` (the DEM triaxial runner) or `surrogate`, a closed-form TEST DOUBLE
    /// for trying the loop out; its numbers are not rock behaviour.
    #[arg(long, value_enum, ignore_case = true, default_value_t = ModelArg::Dem)]
    model: ModelArg,
    /// Where the DEM runs execute: `local` (this machine) or `slurm` (each run a Slurm job
    /// through the config's `[slurm]` settings; its plan and result in DIR/slurm_runs/, which
    /// the nodes must share; `--workers` runs are queued at once).
    #[arg(long, default_value = "local")]
    backend: Backend,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModelArg {
    Dem,
    Surrogate,
}

/// Runs `triax calibrate`.
pub fn run(args: CalibrateArgs) -> Result<()> {
    let mut cal = config::load(&args.config)?;
    if let Some(f) = args.fidelity {
        cal = cal.at_fidelity(f);
    }
    if let Some(m) = args.method {
        cal.method = m;
    }
    let slurm_dir = match (args.model, args.backend) {
        (ModelArg::Dem, Backend::Slurm) => Some(
            std::path::absolute(args.out.join("slurm_runs"))
                .context("parameter `--out`: cannot make it absolute")?,
        ),
        _ => None,
    };
    let model_at = |preset: Preset| -> Box<dyn TriaxialModel> {
        match (args.model, &slurm_dir) {
            (ModelArg::Dem, Some(dir)) => slurm_model(preset, &cal.slurm, dir.clone()),
            (ModelArg::Dem, None) => dem_model(preset),
            (ModelArg::Surrogate, _) => Box::new(Surrogate),
        }
    };
    if matches!(args.model, ModelArg::Surrogate) {
        eprintln!("warning: --model surrogate is a closed-form test double, not a DEM");
    }
    let lab = lab_targets(&cal)?;
    for why in &lab.skipped {
        eprintln!("warning: skipped {why}");
    }
    let opts = Options {
        out_dir: args.out.clone(),
        resume: args.resume,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.workers)
        .build()
        .context("parameter `--workers`: cannot start the thread pool")?;
    let outcome = calibrate(&cal, &lab, &model_at, &opts, &pool, &Bar::default())
        .with_context(|| format!("calibrating into {}", args.out.display()))?;
    let s = summary(&cal.last_stage(lab.points.len()), &lab, &outcome);
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    for t in &s.targets {
        println!(
            "sigma3 {:>9.3} MPa: lab peak {:>9.3} MPa, DEM {:>9.3} MPa, error {:+.2} %",
            t.confining_pressure_pa / 1e6,
            t.lab_peak_pa / 1e6,
            t.dem_peak_pa / 1e6,
            100.0 * t.relative_error
        );
    }
    print!("{}", table_markdown(&s));
    if s.fidelity_stages.len() > 1 {
        for stage in &s.fidelity_stages {
            println!(
                "stage `{}` ({} packing(s)): {:?} after {} evaluation(s), {} DEM runs, best error {:.2} %",
                stage.fidelity,
                stage.packings,
                stage.status,
                stage.evaluations,
                stage.dem_runs,
                100.0 * stage.score
            );
        }
    }
    if let Some(t) = &s.transfer {
        println!(
            "transfer `{}` -> `{}`: the first stage's answer was {:.2} % off at `{}` ({:.2} % at `{}`)",
            t.from,
            t.to,
            100.0 * t.score_to,
            t.to,
            100.0 * t.score_from,
            t.from
        );
    }
    let replayed = match s.replayed_runs {
        0 => String::new(),
        n if n == s.dem_runs => " (all replayed from the run log)".to_string(),
        n => format!(" ({n} replayed from the run log)"),
    };
    println!(
        "{} DEM runs{replayed} in {:.1} s of wall time ({:.1} s of run time, logged times included); outputs in {}",
        s.dem_runs,
        s.wall_time_s,
        s.run_time_s,
        args.out.display()
    );
    Ok(())
}
