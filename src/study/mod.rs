//! Studies: many triaxial scenes run for one purpose. A parameter study ([`run_study`],
//! `triax study`) sweeps scene fields over packings and writes tables, figures and trends; a
//! calibration ([`crate::calibrate`]) and the fidelity ladder ([`crate::fidelity`]) are its
//! siblings over the same service, [`runner`]: a queue of jobs run on a thread pool the
//! caller owns, longest first, results in job order, progress reported to the caller's
//! [`crate::progress::Observer`].
//!
//! A parameter study goes file -> [`plan`] (points and runs, `plan.json`) -> [`execute`] on
//! this machine or [`slurm`] (one [`result`] file per run) -> [`trend`] (point statistics and
//! axis trends) -> [`tables`] (polars CSV and Parquet), figures and `summary.json`.

pub mod execute;
pub mod file;
pub mod plan;
pub mod result;
pub mod runner;
pub mod slurm;
pub mod tables;
pub mod trend;

use crate::atomic::write_atomically;
use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::report::study::{curves_svg, peak_svg};
use crate::units::StressUnits;
use plan::Plan;
use result::RunOutcome;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;
use trend::{PointStats, Trend};

/// Where a study's runs are executed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// On this machine, one run per worker of the caller's pool.
    Local,
    /// Through Slurm (`sbatch` job arrays), on the machines of a cluster.
    Slurm,
}

impl std::str::FromStr for Backend {
    type Err = Error;

    fn from_str(s: &str) -> Result<Backend> {
        match s {
            "local" => Ok(Backend::Local),
            "slurm" => Ok(Backend::Slurm),
            _ => Err(Error::parameter(
                "--backend",
                format!("unknown backend `{s}` (valid: local, slurm)"),
            )),
        }
    }
}

/// How [`run_study`] runs.
pub struct StudyOptions<'a> {
    /// Where the runs are executed.
    pub backend: Backend,
    /// Continue the study in the output folder (reruns only missing runs).
    pub resume: bool,
    /// Hears the progress over runs.
    pub observer: &'a dyn Observer,
}

/// Per-point values of `summary.json` (SI).
#[derive(Debug, Clone, Serialize)]
pub struct PointSummary {
    /// The point's levels, `axis=label, ...`.
    pub point: String,
    /// Measured runs.
    pub runs_ok: usize,
    /// Failed runs.
    pub runs_failed: usize,
    /// Mean peak deviator, Pa.
    pub peak_deviator_pa_mean: Option<f64>,
    /// Its standard error over the packings, Pa.
    pub peak_deviator_pa_se: Option<f64>,
    /// Relative standard deviation of the peak over the packings.
    pub peak_relative_sd: Option<f64>,
    /// Mean Young's modulus, Pa.
    pub youngs_modulus_pa_mean: Option<f64>,
    /// Mean Poisson's ratio.
    pub poisson_ratio_mean: Option<f64>,
    /// Mean wall time of a run, s.
    pub wall_time_s_mean: Option<f64>,
}

/// `summary.json` of a study.
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    /// The study's name.
    pub study: String,
    /// What it reproduces.
    pub title: String,
    /// The fidelity preset.
    pub preset: Option<String>,
    /// Where the runs were executed in this invocation.
    pub backend: String,
    /// Runs of the plan.
    pub runs: usize,
    /// Runs with no result (the study is incomplete when not empty).
    pub missing: Vec<usize>,
    /// Runs that got their result during this invocation (0: everything came from earlier
    /// result files).
    pub ran: usize,
    /// Wall time of this invocation, s.
    pub wall_time_s: f64,
    /// Sum of the runs' own wall times, s (the study's cost on one core).
    pub run_time_s_total: f64,
    /// The points.
    pub points: Vec<PointSummary>,
    /// Each axis's trend of the peak deviator.
    pub trends: Vec<Trend>,
}

/// Runs the study file at `path` into `out` with `options`; the local backend uses `pool`.
/// Writes `plan.json`, `runs/`, the tables, the figures and `summary.json`.
pub fn run_study(
    path: &Path,
    out: &Path,
    options: &StudyOptions,
    pool: &rayon::ThreadPool,
) -> Result<StudySummary> {
    let start = Instant::now();
    let (file, plan) = plan::load(path)?;
    execute::prepare(out, &plan, options.resume)?;
    let (ran, backend) = match options.backend {
        Backend::Local => (
            execute::run_local(&plan, out, pool, options.observer)?,
            "local",
        ),
        Backend::Slurm => {
            let before = result::missing(out, &plan).len();
            let after = slurm::run_slurm(&plan, &file.slurm, out, options.observer)?.len();
            (before.saturating_sub(after), "slurm")
        }
    };
    finish(out, &plan, backend, ran, start.elapsed().as_secs_f64())
}

/// Collects the results in `out` and writes the tables, figures and `summary.json`.
pub fn finish(
    out: &Path,
    plan: &Plan,
    backend: &str,
    ran: usize,
    wall_time_s: f64,
) -> Result<StudySummary> {
    let results = result::collect(out, plan);
    let stats = trend::point_stats(plan, &results);
    let trends = trend::trends(plan, &stats, &results);
    tables::write_tables(out, plan, &results, &stats)?;
    for a in 0..plan.axes.len() {
        let name = format!("peak_{}.svg", file_stem(&plan.axes[a].name));
        let svg = peak_svg(plan, a, &stats, &results, StressUnits::Psi)?;
        write_atomically(&out.join(name), svg)?;
    }
    if results
        .iter()
        .any(|r| matches!(r.outcome, RunOutcome::Ok(_)))
    {
        write_atomically(
            &out.join("curves.svg"),
            curves_svg(plan, &results, StressUnits::Psi)?,
        )?;
    }
    let summary = StudySummary {
        study: plan.name.clone(),
        title: plan.title.clone(),
        preset: plan.preset.clone(),
        backend: backend.to_string(),
        runs: plan.runs.len(),
        missing: plan
            .runs
            .iter()
            .map(|r| r.index)
            .filter(|i| !results.iter().any(|r| r.run == *i))
            .collect(),
        ran,
        wall_time_s,
        run_time_s_total: results
            .iter()
            .filter_map(|r| match &r.outcome {
                RunOutcome::Ok(m) => Some(m.wall_time_s + m.genesis_wall_time_s),
                RunOutcome::Failed { .. } => None,
            })
            .sum(),
        points: stats.iter().map(|s| point_summary(plan, s)).collect(),
        trends,
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::parameter("summary", e.to_string()))?;
    write_atomically(&out.join("summary.json"), json)?;
    Ok(summary)
}

fn point_summary(plan: &Plan, s: &PointStats) -> PointSummary {
    let peak = s.peak_deviator_pa;
    PointSummary {
        point: plan.point_label(s.point),
        runs_ok: s.ok,
        runs_failed: s.failed,
        peak_deviator_pa_mean: peak.map(|p| p.mean),
        peak_deviator_pa_se: peak.and_then(|p| p.se()),
        peak_relative_sd: peak.and_then(|p| Some(p.sd? / p.mean)),
        youngs_modulus_pa_mean: s.youngs_modulus_pa.map(|p| p.mean),
        poisson_ratio_mean: s.poisson_ratio.map(|p| p.mean),
        wall_time_s_mean: s.wall_time_s.map(|p| p.mean),
    }
}

/// An axis name as a file-name part: letters, digits and `_`.
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}
