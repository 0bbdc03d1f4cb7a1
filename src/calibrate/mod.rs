//! Calibration of DEM micro-properties against lab peaks.
//!
//! [`config`] reads the problem (lab data, scene template, free and fixed micro-properties,
//! targets, budget); [`targets`] turns lab records and simulated curves into the same
//! properties; [`evaluate`] runs every confining pressure and packing of one parameter set in
//! parallel through the [`runlog`] (so `--resume` replays finished runs); [`physics`] is the
//! physics-informed loop and [`plain`] the plain Nelder-Mead baseline; [`outputs`] writes the
//! calibrated scene, `summary.json`, the comparison table ([`table`]) and the figures.
//! The simulator is any [`TriaxialModel`]; [`surrogate`] is a closed-form test double.

pub mod config;
pub mod evaluate;
pub mod model;
pub mod outputs;
pub mod page;
pub mod params;
pub mod physics;
pub mod plain;
pub mod runlog;
pub mod surrogate;
pub mod table;
pub mod targets;

pub use config::{Calibration, Method};
pub use model::{ModelRun, TriaxialModel};
pub use targets::LabTargets;

use crate::error::{Error, Result};
use crate::progress::Observer;
use evaluate::{Evaluation, Evaluator, Refusal};
use runlog::RunLog;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// How a calibration ended: the `status` of `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// Every target within the tolerance.
    Converged,
    /// The run (or wall-time) budget ran out first; the best compromise is reported.
    BudgetExhausted,
    /// The best point presses against a bound the targets want crossed: widen the bounds.
    UnreachableWithinBounds,
    /// No further progress inside the bounds: this contact model cannot fit all targets at
    /// once from here (e.g. the parallel bond's UCS/tension/friction limits); best compromise.
    Stalled,
}

/// Options of one calibration (from the command line).
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder (run log, calibrated scene, summary, table, figures).
    pub out_dir: PathBuf,
    /// Replay the run log in `out_dir` instead of starting afresh.
    pub resume: bool,
}

/// The result of a calibration.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How it ended.
    pub stop: Stop,
    /// The best evaluation (smallest score; the first of equals).
    pub best: Evaluation,
    /// Every evaluation, in order.
    pub history: Vec<Evaluation>,
    /// Distinct DEM runs used (replayed ones included).
    pub dem_runs: usize,
    /// How many of them were replayed from the run log (`--resume`), not simulated.
    pub replayed_runs: usize,
    /// Summed wall time of those runs (logged times for replayed ones), s.
    pub run_time_s: f64,
    /// Wall-clock time of this call (a resumed calibration counts only its own), s.
    pub wall_time_s: f64,
    /// Warnings (e.g. a dropped half-written run-log line).
    pub warnings: Vec<String>,
    /// The best point rerun over `scatter_packings` packings (when more than `packings`).
    pub scatter: Option<Evaluation>,
    /// The best point's peak sigma1 of each packing at the pressure left out of the fit, Pa
    /// (with `targets.leave_out`).
    pub held_out_peaks_pa: Option<Vec<f64>>,
}

/// The simulator the CLI uses: the DEM triaxial runner at the config's fidelity preset.
pub fn default_model(config: &Calibration) -> Result<Box<dyn TriaxialModel>> {
    Ok(Box::new(model::DemModel {
        fidelity: config.fidelity,
        packings: Default::default(),
    }))
}

/// The DEM triaxial runner on Slurm at the config's preset, with the config's `[slurm]`
/// settings; the runs' folders go under `dir`.
pub fn slurm_model(config: &Calibration, dir: std::path::PathBuf) -> Box<dyn TriaxialModel> {
    Box::new(model::SlurmModel {
        fidelity: config.fidelity,
        config: config.slurm.clone(),
        dir,
    })
}

/// Runs a calibration with `model` and writes its outputs into `opts.out_dir`. The runs of
/// one evaluation share `pool`; `observer` hears the DEM runs used out of the budget and the
/// best error so far.
pub fn calibrate(
    cal: &Calibration,
    lab: &LabTargets,
    model: &dyn TriaxialModel,
    opts: &Options,
    pool: &rayon::ThreadPool,
    observer: &dyn Observer,
) -> Result<Outcome> {
    let start = std::time::Instant::now();
    let (log, warnings) = RunLog::open(&opts.out_dir, opts.resume)?;
    observer.start(cal.max_runs as u64, "DEM runs");
    let ev = Evaluator::new(cal, lab, model, log, pool, observer);
    let stop = match cal.method {
        Method::Physics => physics::run(
            &ev,
            &cal.space,
            lab,
            cal.youngs_modulus_weight,
            cal.tolerance,
        )?,
        Method::NelderMead => plain::run(&ev, &cal.space, cal.tolerance)?,
    };
    let history = ev.history();
    let best = history
        .iter()
        .min_by(|a, b| a.score.total_cmp(&b.score))
        .cloned()
        .ok_or_else(budget_too_small)?;
    let usage = ev.usage();
    let scatter = if cal.scatter_seeds.len() > cal.seeds.len() {
        Some(ev.over_packings(&best.values, &cal.scatter_seeds)?)
    } else {
        None
    };
    let held_out_peaks_pa = lab
        .held_out
        .as_ref()
        .map(|p| ev.predict(&best.values, p.confining_pa, &cal.seeds))
        .transpose()?;
    observer.finish(&format!("{stop:?}"));
    let outcome = Outcome {
        stop,
        best,
        history,
        dem_runs: usage.runs,
        replayed_runs: usage.replayed,
        run_time_s: usage.run_time_s,
        wall_time_s: start.elapsed().as_secs_f64(),
        warnings,
        scatter,
        held_out_peaks_pa,
    };
    outputs::write_outputs(&opts.out_dir, cal, lab, &outcome)?;
    Ok(outcome)
}

/// The error when not even the first evaluation fits the budget.
fn budget_too_small() -> Error {
    Error::parameter(
        "budget.dem_runs",
        "too small for one evaluation (confining pressures x packings runs)",
    )
}

/// The loop's answer when its first evaluation is refused.
fn first_evaluation_refused(refusal: Refusal) -> Result<Stop> {
    match refusal {
        Refusal::Budget => Err(budget_too_small()),
        Refusal::Failed(e) => Err(e),
    }
}
