//! Calibration of DEM micro-properties against lab peaks.
//!
//! [`config`] reads the problem (lab data, scene template, free and fixed micro-properties,
//! targets, budget); [`targets`] turns lab records and simulated curves into the same
//! properties; [`evaluate`] runs every confining pressure and packing of one parameter set in
//! parallel through the [`runlog`] (so `--resume` replays finished runs); [`physics`] is the
//! physics-informed loop and [`plain`] the plain Nelder-Mead baseline; [`outputs`] writes the
//! calibrated scene, `summary.json`, the comparison table ([`table`]) and the figures, with
//! the stages and the transfer error of a multi-fidelity calibration ([`transfer`]).
//! A calibration runs in one stage at its fidelity preset, or (with `[refine]`) in two: the
//! second carries the first's answer and Jacobian to a costlier preset.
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
pub mod transfer;

pub use config::{Calibration, Method};
pub use model::{ModelRun, TriaxialModel};
pub use targets::LabTargets;

use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::scene::triaxial::fidelity::Preset;
use evaluate::{Evaluation, Evaluator, Refusal, Usage};
use nalgebra::DMatrix;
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

/// One stage of a calibration: the runs at one fidelity preset.
#[derive(Debug, Clone)]
pub struct Stage {
    /// The preset of its runs.
    pub fidelity: Preset,
    /// Packings per evaluation.
    pub packings: usize,
    /// How it ended.
    pub stop: Stop,
    /// Its best evaluation (smallest score; the first of equals).
    pub best: Evaluation,
    /// Its evaluations, in order (`runs_after` counts this stage's runs).
    pub history: Vec<Evaluation>,
    /// The DEM runs it used.
    pub usage: Usage,
    /// Wall-clock time of its loop and checks in this call, s.
    pub wall_time_s: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The stages in order (never empty): one, or the config's preset and then `[refine]`'s.
    pub stages: Vec<Stage>,
    /// Distinct DEM runs used over every stage (replayed ones included).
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

impl Outcome {
    fn last(&self) -> &Stage {
        self.stages.last().expect("a calibration has a stage")
    }

    /// How it ended: its last stage's stop.
    pub fn stop(&self) -> Stop {
        self.last().stop
    }

    /// The best evaluation of the last stage.
    pub fn best(&self) -> &Evaluation {
        &self.last().best
    }

    /// Every evaluation over the stages, in order, with its stage's preset and the DEM runs
    /// used over every stage when it finished.
    pub fn evaluations(&self) -> Vec<(Preset, usize, &Evaluation)> {
        let mut before = 0;
        let mut out = Vec::new();
        for stage in &self.stages {
            out.extend(
                stage
                    .history
                    .iter()
                    .map(|e| (stage.fidelity, before + e.runs_after, e)),
            );
            before += stage.usage.runs;
        }
        out
    }
}

/// The DEM triaxial runner at fidelity `preset`.
pub fn dem_model(preset: Preset) -> Box<dyn TriaxialModel> {
    Box::new(model::DemModel {
        fidelity: preset,
        packings: Default::default(),
    })
}

/// The DEM triaxial runner on Slurm at fidelity `preset` with a config's `[slurm]` settings;
/// the runs' folders go under `dir`.
pub fn slurm_model(
    preset: Preset,
    config: &crate::study::slurm::SlurmFile,
    dir: PathBuf,
) -> Box<dyn TriaxialModel> {
    Box::new(model::SlurmModel {
        fidelity: preset,
        config: config.clone(),
        dir,
    })
}

/// Runs a calibration and writes its outputs into `opts.out_dir`: the config's stage with
/// the simulator `model_at(cal.fidelity)` from the template's values, then, with `[refine]`,
/// the refinement's stage with `model_at(refine.fidelity)` from the first stage's answer and
/// Jacobian. The runs of one evaluation share `pool`; `observer` hears the DEM runs used out
/// of each stage's budget and the best error so far.
pub fn calibrate(
    cal: &Calibration,
    lab: &LabTargets,
    model_at: &dyn Fn(Preset) -> Box<dyn TriaxialModel>,
    opts: &Options,
    pool: &rayon::ThreadPool,
    observer: &dyn Observer,
) -> Result<Outcome> {
    cal.check_refine_method()?;
    let start = std::time::Instant::now();
    let (log, warnings) = RunLog::open(&opts.out_dir, opts.resume)?;
    let refinement = cal.refinement_stage(lab.points.len());
    let context = StageContext {
        lab,
        pool,
        observer,
        multi_stage: refinement.is_some(),
    };
    let model = model_at(cal.fidelity);
    let single = refinement.is_none();
    let mut run = context.run(cal, &*model, log, Start::Template, single)?;
    let mut stages = Vec::new();
    if let Some(refined) = &refinement {
        let model = model_at(refined.fidelity);
        let start = Start::Answer(run.stage.best.values.clone(), run.jacobian);
        let next = context.run(refined, &*model, run.log, start, true)?;
        stages.push(run.stage);
        run = next;
    }
    let last = refinement.as_ref().unwrap_or(cal);
    stages.push(run.stage);
    let usage = stages
        .iter()
        .map(|s| s.usage)
        .fold(Usage::default(), |a, u| a + u);
    let outcome = Outcome {
        stages,
        dem_runs: usage.runs,
        replayed_runs: usage.replayed,
        run_time_s: usage.run_time_s,
        wall_time_s: start.elapsed().as_secs_f64(),
        warnings,
        scatter: run.scatter,
        held_out_peaks_pa: run.held_out_peaks_pa,
    };
    outputs::write_outputs(&opts.out_dir, last, lab, &outcome)?;
    Ok(outcome)
}

/// What every stage of one calibration shares.
struct StageContext<'a> {
    lab: &'a LabTargets,
    pool: &'a rayon::ThreadPool,
    observer: &'a dyn Observer,
    /// Whether there is more than one stage (the progress then names each one's preset).
    multi_stage: bool,
}

/// Where a stage's loop starts.
enum Start {
    /// The template's values.
    Template,
    /// An earlier stage's answer (values, config order) and the Jacobian its loop ended with.
    Answer(Vec<f64>, Option<DMatrix<f64>>),
}

/// One stage's run: its record, the Jacobian it ended with, the run log handed on, and (for
/// the last stage) the scatter check and the held-out prediction.
struct StageRun {
    stage: Stage,
    jacobian: Option<DMatrix<f64>>,
    log: RunLog,
    scatter: Option<Evaluation>,
    held_out_peaks_pa: Option<Vec<f64>>,
}

impl StageContext<'_> {
    /// Runs the stage `cal` with `model` from `start`, then, with `checks` (the last
    /// stage), the scatter check and the held-out prediction of its best point.
    fn run(
        &self,
        cal: &Calibration,
        model: &dyn TriaxialModel,
        log: RunLog,
        start: Start,
        checks: bool,
    ) -> Result<StageRun> {
        let started = std::time::Instant::now();
        let (lab, observer) = (self.lab, self.observer);
        let unit = match self.multi_stage {
            true => format!("DEM runs ({})", cal.fidelity.name()),
            false => "DEM runs".to_string(),
        };
        observer.start(cal.max_runs as u64, &unit);
        let ev = Evaluator::new(cal, lab, model, log, self.pool, observer);
        let (weights, tol) = (&cal.weights, cal.tolerance);
        let end = match (cal.method, start) {
            (Method::Physics, Start::Template) => physics::run(&ev, &cal.space, lab, weights, tol)?,
            (Method::Physics, Start::Answer(values, jacobian)) => {
                physics::refine(&ev, &cal.space, lab, weights, tol, (&values, jacobian))?
            }
            (Method::NelderMead, _) => physics::LoopEnd {
                stop: plain::run(&ev, &cal.space, tol)?,
                jacobian: None,
            },
        };
        let history = ev.history();
        let best = history
            .iter()
            .min_by(|a, b| a.score.total_cmp(&b.score))
            .cloned()
            .ok_or_else(budget_too_small)?;
        let (mut scatter, mut held_out_peaks_pa) = (None, None);
        if checks {
            if cal.scatter_seeds.len() > cal.seeds.len() {
                scatter = Some(ev.over_packings(&best.values, &cal.scatter_seeds)?);
            }
            held_out_peaks_pa = lab
                .held_out
                .as_ref()
                .map(|p| ev.predict(&best.values, p.confining_pa, &cal.seeds))
                .transpose()?;
        }
        let stage = Stage {
            fidelity: cal.fidelity,
            packings: cal.seeds.len(),
            stop: end.stop,
            best,
            history,
            usage: ev.usage(),
            wall_time_s: started.elapsed().as_secs_f64(),
        };
        observer.finish(&format!("{:?}", stage.stop));
        Ok(StageRun {
            stage,
            jacobian: end.jacobian,
            log: ev.into_log(),
            scatter,
            held_out_peaks_pa,
        })
    }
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
