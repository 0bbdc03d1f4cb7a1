//! The stages of a calibration in `summary.json`: what each fidelity preset's stage used,
//! and, for a multi-fidelity calibration, how far the first stage's answer carried to the
//! costlier preset (the transfer error).

use super::{Outcome, Stage, Stop};
use crate::analysis::result::MohrCoulomb;
use crate::calibrate::evaluate::Evaluation;
use serde::{Deserialize, Serialize};

/// One stage in `summary.json` (`fidelity_stages`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageRow {
    /// The fidelity preset of its runs.
    pub fidelity: String,
    /// Packings per evaluation.
    pub packings: usize,
    /// How the stage ended.
    pub status: Stop,
    /// Its evaluations.
    pub evaluations: usize,
    /// Its distinct DEM runs (replayed ones included).
    pub dem_runs: usize,
    /// How many of them were replayed from the run log.
    pub replayed_runs: usize,
    /// Summed wall time of its runs, s.
    pub run_time_s: f64,
    /// Wall-clock time of its loop and checks in the call that wrote the summary, s.
    pub wall_time_s: f64,
    /// Its best largest weighted relative error.
    pub score: f64,
}

impl StageRow {
    fn of(stage: &Stage) -> StageRow {
        StageRow {
            fidelity: stage.fidelity.name().into(),
            packings: stage.packings,
            status: stage.stop,
            evaluations: stage.history.len(),
            dem_runs: stage.usage.runs,
            replayed_runs: stage.usage.replayed,
            run_time_s: stage.usage.run_time_s,
            wall_time_s: stage.wall_time_s,
            score: stage.best.score,
        }
    }
}

/// How far the first stage's answer was at the second stage's preset: its first
/// evaluation there, against the lab and against the first stage's own runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transfer {
    /// The preset the answer was calibrated at.
    pub from: String,
    /// The preset it was carried to.
    pub to: String,
    /// Its largest weighted relative error against the lab at `from` (the first stage's
    /// score).
    pub score_from: f64,
    /// The same at `to`: the transfer error.
    pub score_to: f64,
    /// (DEM at `to` - lab) / lab of each peak target.
    pub peak_relative_errors: Vec<f64>,
    /// DEM peak at `to` over DEM peak at `from`, per target pressure (null where the
    /// ratio is not finite).
    pub peak_ratios: Vec<Option<f64>>,
    /// Mean Young's modulus at `to` over that at `from`.
    pub youngs_modulus_ratio: Option<f64>,
    /// Mean Poisson's ratio at `to` over that at `from`.
    pub poisson_ratio_ratio: Option<f64>,
    /// The simulated Mohr-Coulomb envelope's UCS at `to` over that at `from`.
    #[serde(default)]
    pub ucs_ratio: Option<f64>,
    /// Its friction coefficient at `to` over that at `from`.
    #[serde(default)]
    pub friction_coefficient_ratio: Option<f64>,
}

/// One row per stage.
pub fn stage_rows(outcome: &Outcome) -> Vec<StageRow> {
    outcome.stages.iter().map(StageRow::of).collect()
}

/// The transfer from the first stage to the second (`None` with one stage).
pub fn transfer(outcome: &Outcome) -> Option<Transfer> {
    let [first, second, ..] = outcome.stages.as_slice() else {
        return None;
    };
    let (from, to): (&Evaluation, &Evaluation) = (&first.best, second.history.first()?);
    let ratio = |a: Option<f64>, b: Option<f64>| Some(a? / b?).filter(|r: &f64| r.is_finite());
    let envelope = |e: &Evaluation, of: fn(&MohrCoulomb) -> f64| {
        e.analysis.envelope.mohr_coulomb.as_ref().map(of)
    };
    Some(Transfer {
        from: first.fidelity.name().into(),
        to: second.fidelity.name().into(),
        score_from: from.score,
        score_to: to.score,
        peak_relative_errors: to.residuals[..to.response.peaks_pa.len()].to_vec(),
        peak_ratios: to
            .response
            .peaks_pa
            .iter()
            .zip(&from.response.peaks_pa)
            .map(|(&t, &f)| ratio(Some(t), Some(f)))
            .collect(),
        youngs_modulus_ratio: ratio(
            to.response.youngs_modulus_pa,
            from.response.youngs_modulus_pa,
        ),
        poisson_ratio_ratio: ratio(to.response.poisson_ratio, from.response.poisson_ratio),
        ucs_ratio: ratio(envelope(to, |mc| mc.ucs_pa), envelope(from, |mc| mc.ucs_pa)),
        friction_coefficient_ratio: ratio(
            envelope(to, |mc| mc.friction_coefficient),
            envelope(from, |mc| mc.friction_coefficient),
        ),
    })
}
