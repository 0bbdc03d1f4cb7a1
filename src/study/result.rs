//! One result file per run (`runs/run_NNNNN.json`), written atomically (a temporary file
//! renamed into place), so a killed run leaves either no file or a whole one. The result
//! files, not a scheduler's job states, say which runs are done.

use super::plan::{Plan, Run};
use crate::analysis::result::{Curve, TestResult};
use crate::analysis::select;
use crate::atomic::write_atomically;
use crate::error::{Error, Result};
use crate::scene::triaxial::TriaxialOutcome;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What one run gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Index in the plan's runs.
    pub run: usize,
    /// Index in the plan's points.
    pub point: usize,
    /// Packing seed.
    pub seed: u64,
    /// The plan's hash of the run: a result with another hash belongs to another study.
    pub hash: String,
    /// Measured values, or why the run failed.
    #[serde(flatten)]
    pub outcome: RunOutcome,
}

/// A finished run: measured, or failed for a reason that a rerun would repeat (a diverging
/// simulation, an invalid parameter set).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunOutcome {
    /// The run finished and was measured.
    Ok(Box<Measured>),
    /// The run failed; `error` says why.
    Failed {
        /// The error message.
        error: String,
    },
}

/// The measured values of a run (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Peak deviator stress q, Pa.
    pub peak_deviator_pa: f64,
    /// sigma1 at the peak, Pa.
    pub peak_sigma1_pa: f64,
    /// Axial strain at the peak, fraction.
    pub axial_strain_at_peak: f64,
    /// The peak is the record's last sample (a lower bound).
    pub peak_at_record_end: bool,
    /// Young's modulus by the preferred method, Pa.
    pub youngs_modulus_pa: Option<f64>,
    /// Poisson's ratio by the preferred method.
    pub poisson_ratio: Option<f64>,
    /// Tensile bond breaks.
    pub cracks_tensile: usize,
    /// Shear bond breaks.
    pub cracks_shear: usize,
    /// Particles.
    pub particles: usize,
    /// Porosity after genesis.
    pub porosity: f64,
    /// Coordination number of the assembled packing.
    pub coordination_number: f64,
    /// Parallel bonds installed per ball.
    pub bonds_per_ball: f64,
    /// DEM steps of consolidation and shearing.
    pub steps: u64,
    /// Wall time of consolidation and shearing, s.
    pub wall_time_s: f64,
    /// Wall time of genesis, s (0 when the packing was reused).
    pub genesis_wall_time_s: f64,
    /// Warnings of the run.
    pub warnings: Vec<String>,
    /// The reduced curve.
    pub curve: Curve,
    /// Its properties (every modulus method and window, brittleness...).
    pub properties: TestResult,
}

impl Measured {
    /// The measured values of a finished run.
    pub fn of(outcome: &TriaxialOutcome) -> Measured {
        let s = &outcome.summary;
        Measured {
            peak_deviator_pa: outcome.properties.peak.deviator_stress_pa,
            peak_sigma1_pa: outcome.properties.peak.sigma1_pa,
            axial_strain_at_peak: outcome.properties.peak.axial_strain,
            peak_at_record_end: outcome.properties.peak.at_record_end,
            youngs_modulus_pa: select::youngs_modulus(&outcome.properties),
            poisson_ratio: select::poisson_ratio(&outcome.properties),
            cracks_tensile: s.cracks.tensile,
            cracks_shear: s.cracks.shear,
            particles: s.particles,
            porosity: s.packing.porosity,
            coordination_number: s.packing.coordination_number,
            bonds_per_ball: s.packing.bonds_per_ball,
            steps: s.steps,
            wall_time_s: s.wall_time_s,
            genesis_wall_time_s: s.genesis.wall_time_s,
            warnings: s.warnings.clone(),
            curve: outcome.curve.clone(),
            properties: outcome.properties.clone(),
        }
    }
}

/// The folder of the result files under a study's output folder.
pub fn runs_dir(out: &Path) -> PathBuf {
    out.join("runs")
}

/// The result file of run `index`.
pub fn result_path(out: &Path, index: usize) -> PathBuf {
    runs_dir(out).join(format!("run_{index:05}.json"))
}

/// Writes `result` atomically: a temporary file in the same folder, then a rename.
pub fn write_result(out: &Path, result: &RunResult) -> Result<()> {
    let path = result_path(out, result.run);
    let json = serde_json::to_string_pretty(result)
        .map_err(|e| Error::parameter("result", e.to_string()))?;
    write_atomically(&path, &json)
}

/// The result of `run` if its file exists, parses and carries the run's hash.
pub fn read_result(out: &Path, run: &Run) -> Option<RunResult> {
    let text = std::fs::read_to_string(result_path(out, run.index)).ok()?;
    let result: RunResult = serde_json::from_str(&text).ok()?;
    (result.hash == run.hash && result.run == run.index).then_some(result)
}

/// The runs of `plan` with no valid result in `out`.
pub fn missing(out: &Path, plan: &Plan) -> Vec<usize> {
    plan.runs
        .iter()
        .filter(|r| read_result(out, r).is_none())
        .map(|r| r.index)
        .collect()
}

/// The results of every run of `plan` that has one, in run order.
pub fn collect(out: &Path, plan: &Plan) -> Vec<RunResult> {
    plan.runs
        .iter()
        .filter_map(|r| read_result(out, r))
        .collect()
}
