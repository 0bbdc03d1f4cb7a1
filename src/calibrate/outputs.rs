//! The outputs of a calibration in its folder: `calibrated.toml` (the full triaxial scene,
//! the template with the calibrated values), `summary.json`, the comparison table
//! (`table.md`, `table.csv`: [`super::table`]) and the SVG figures.

use super::config::Calibration;
use super::evaluate::Evaluation;
use super::params::WALLS;
use super::table::{table_csv, table_markdown};
use super::targets::{LabTargets, Response, TargetPoint, TargetWeights, nearest_point};
use super::transfer::{StageRow, Transfer, stage_rows, transfer};
use super::{Outcome, Stop};
use crate::analysis::AnalysisProfile;
use crate::analysis::result::Analysis;
use crate::analysis::stats::Stat;
use crate::error::{Error, Result};
use crate::report::calibration::calibration_figures;
use crate::units::StressUnits;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// One peak target in `summary.json` (or the peak predicted at the pressure left out).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetRow {
    /// Confining pressure sigma3, Pa.
    pub confining_pressure_pa: f64,
    /// Lab peak axial stress sigma1, Pa.
    pub lab_peak_pa: f64,
    /// DEM peak axial stress sigma1 (mean over packings), Pa.
    pub dem_peak_pa: f64,
    /// Standard error of that mean over the packings, Pa (0 with one packing).
    pub dem_peak_standard_error_pa: f64,
    /// The DEM peak of each packing (seeds in order), Pa.
    pub dem_peaks_pa: Vec<f64>,
    /// (DEM - lab) / lab.
    pub relative_error: f64,
}

impl TargetRow {
    /// The row of lab point `lab` against the DEM peaks of its packings `values` (Pa) with
    /// their mean `dem_peak_pa`.
    fn new(lab: &TargetPoint, dem_peak_pa: f64, values: &[f64]) -> Self {
        TargetRow {
            confining_pressure_pa: lab.confining_pa,
            lab_peak_pa: lab.peak_sigma1_pa,
            dem_peak_pa,
            dem_peak_standard_error_pa: Stat::of(values).and_then(|s| s.se()).unwrap_or(0.0),
            dem_peaks_pa: values.to_vec(),
            relative_error: dem_peak_pa / lab.peak_sigma1_pa - 1.0,
        }
    }
}

/// A DEM property over the calibration's runs: its mean, the mean's standard error and every
/// run's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ensemble {
    /// Mean.
    pub mean: f64,
    /// Standard error of the mean (0 with one value).
    pub standard_error: f64,
    /// Every run's value (pressure-major, then packing).
    pub values: Vec<f64>,
}

impl Ensemble {
    fn of(values: &[f64]) -> Option<Ensemble> {
        Stat::of(values).map(|stat| Ensemble {
            mean: stat.mean,
            standard_error: stat.se().unwrap_or(0.0),
            values: values.to_vec(),
        })
    }
}

/// E and nu of the DEM runs at the calibrated values, over packings and pressures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PropertyEnsembles {
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: Option<Ensemble>,
    /// Poisson's ratio.
    pub poisson_ratio: Option<Ensemble>,
}

/// Macroscopic properties compared in the table (absent when they cannot be computed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Properties {
    /// UCS from the least-squares Mohr-Coulomb envelope, Pa.
    pub ucs_pa: Option<f64>,
    /// Friction coefficient of that envelope.
    pub friction_coefficient: Option<f64>,
    /// Mean Young's modulus, Pa.
    pub youngs_modulus_pa: Option<f64>,
    /// Mean Poisson's ratio.
    pub poisson_ratio: Option<f64>,
}

/// Packing scatter of the DEM peaks at the calibrated values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scatter {
    /// Packings (seeds) per confining pressure.
    pub packings: usize,
    /// DEM runs of the scatter check beyond the calibration's own (outside `dem_runs`).
    pub extra_runs: usize,
    /// Relative sample standard deviation of the peak at each target pressure (0 with one packing).
    pub peak_relative_sd: Vec<f64>,
    /// The largest of them.
    pub max_peak_relative_sd: f64,
}

/// One evaluation in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// The fidelity preset of its runs.
    #[serde(default)]
    pub fidelity: String,
    /// DEM runs used over every stage when it finished.
    pub dem_runs: usize,
    /// Its largest weighted relative error.
    pub max_relative_error: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How the calibration ended.
    pub status: Stop,
    /// In words: what the status means for these values.
    pub status_note: String,
    /// The optimiser.
    pub method: super::Method,
    /// Peak targets.
    pub targets: Vec<TargetRow>,
    /// The peak at the confining pressure left out of the fit (`targets.leave_out`),
    /// predicted by the calibrated values over the calibration's packings; null without one.
    #[serde(default)]
    pub out_of_sample: Option<TargetRow>,
    /// Which properties beyond the peaks were targets.
    #[serde(default)]
    pub target_weights: TargetWeights,
    /// Largest |relative error| over the peak targets.
    pub max_relative_error: f64,
    /// Largest weighted error over all targets (peaks, E, nu): what the tolerance applies to.
    pub score: f64,
    /// The tolerance.
    pub tolerance: f64,
    /// Distinct DEM runs used (replayed ones included).
    pub dem_runs: usize,
    /// How many of them were replayed from the run log (`--resume`), not simulated.
    #[serde(default)]
    pub replayed_runs: usize,
    /// Wall-clock time of the calibrate call that wrote this summary, s (a resumed call counts
    /// only its own time).
    pub wall_time_s: f64,
    /// Summed wall time of the DEM runs (logged times for replayed ones), s.
    pub run_time_s: f64,
    /// Lab properties.
    pub lab: Properties,
    /// DEM properties at the calibrated values.
    pub dem: Properties,
    /// E and nu of the calibrated values' runs: mean, standard error, every run's value.
    pub dem_ensembles: PropertyEnsembles,
    /// Packing scatter.
    pub scatter: Scatter,
    /// The calibrated free parameters, SI, by name.
    pub parameters: BTreeMap<String, f64>,
    /// Every evaluation, over the stages.
    pub history: Vec<HistoryRow>,
    /// The stages: the config's preset, then `[refine]`'s when there is one.
    #[serde(default)]
    pub fidelity_stages: Vec<StageRow>,
    /// How far the first stage's answer was at the refinement's preset (multi-fidelity
    /// calibrations only).
    #[serde(default)]
    pub transfer: Option<Transfer>,
    /// Warnings.
    pub warnings: Vec<String>,
}

fn properties(analysis: &Analysis, response: &Response) -> Properties {
    let mc = analysis.envelope.mohr_coulomb.as_ref();
    Properties {
        ucs_pa: mc.map(|m| m.ucs_pa),
        friction_coefficient: mc.map(|m| m.friction_coefficient),
        youngs_modulus_pa: response.youngs_modulus_pa,
        poisson_ratio: response.poisson_ratio,
    }
}

fn status_note(stop: Stop) -> &'static str {
    match stop {
        Stop::Converged => "every target is within the tolerance",
        Stop::BudgetExhausted => {
            "NOT converged: the budget ran out; the values are the best compromise found"
        }
        Stop::UnreachableWithinBounds => {
            "NOT converged: the targets need a parameter beyond its bounds; the values are the best compromise within them"
        }
        Stop::Stalled => {
            "NOT converged: no further progress inside the bounds; this contact model may not fit all targets at once; best compromise"
        }
    }
}

/// Builds the summary of an outcome.
pub fn summary(cal: &Calibration, lab: &LabTargets, outcome: &Outcome) -> Summary {
    let best: &Evaluation = outcome.best();
    let targets: Vec<TargetRow> = lab
        .points
        .iter()
        .zip(
            best.response
                .peaks_pa
                .iter()
                .zip(&best.response.peak_values_pa),
        )
        .map(|(p, (&d, values))| TargetRow::new(p, d, values))
        .collect();
    let out_of_sample = lab
        .held_out
        .as_ref()
        .zip(outcome.held_out_peaks_pa.as_ref())
        .and_then(|(p, values)| Some(TargetRow::new(p, Stat::of(values)?.mean, values)));
    let (spread, packings) = match &outcome.scatter {
        Some(s) => (s.response.peak_spread(), cal.scatter_seeds.len()),
        None => (best.response.peak_spread(), cal.seeds.len()),
    };
    let lab_props = properties(&lab.analysis, &lab.response);
    let dem_props = properties(&best.analysis, &best.response);
    let max_sd = spread.iter().fold(0.0f64, |m, &s| m.max(s));
    let warnings = warnings(
        cal,
        outcome,
        &lab.points,
        (&lab_props, &dem_props),
        packings,
        max_sd,
    );
    Summary {
        status: outcome.stop(),
        status_note: status_note(outcome.stop()).into(),
        method: cal.method,
        max_relative_error: targets
            .iter()
            .fold(0.0, |m, t| f64::max(m, t.relative_error.abs())),
        targets,
        out_of_sample,
        target_weights: cal.weights,
        score: best.score,
        tolerance: cal.tolerance,
        dem_runs: outcome.dem_runs,
        replayed_runs: outcome.replayed_runs,
        wall_time_s: outcome.wall_time_s,
        run_time_s: outcome.run_time_s,
        lab: lab_props,
        dem: dem_props,
        dem_ensembles: PropertyEnsembles {
            youngs_modulus_pa: Ensemble::of(&best.response.youngs_modulus_values_pa),
            poisson_ratio: Ensemble::of(&best.response.poisson_ratio_values),
        },
        scatter: Scatter {
            packings,
            extra_runs: (packings - cal.seeds.len()) * lab.points.len(),
            peak_relative_sd: spread,
            max_peak_relative_sd: max_sd,
        },
        parameters: cal
            .space
            .names()
            .into_iter()
            .zip(best.values.clone())
            .collect(),
        history: outcome
            .evaluations()
            .into_iter()
            .map(|(preset, dem_runs, e)| HistoryRow {
                fidelity: preset.name().into(),
                dem_runs,
                max_relative_error: e.score,
            })
            .collect(),
        fidelity_stages: stage_rows(outcome),
        transfer: transfer(outcome),
        warnings,
    }
}

/// The warning for a packing scatter `max_sd` (largest relative sd of a peak over
/// `packings`) whose standard error on the targets' means over `averaged` packings exceeds
/// half the tolerance.
fn scatter_warning(
    max_sd: f64,
    packings: usize,
    averaged: usize,
    tolerance: f64,
) -> Option<String> {
    let standard_error = max_sd / (averaged as f64).sqrt();
    if packings < 2 || standard_error <= 0.5 * tolerance {
        return None;
    }
    let needed = (2.0 * max_sd / tolerance).powi(2).ceil();
    Some(format!(
        "the peaks scatter by up to {:.1} % (relative sd over {packings} packings): the mean of the calibration's {averaged} packing(s) has a standard error of {:.1} %, more than half the {:.1} % tolerance, so the match holds for those packings, not for the material (packings = {needed} would bring it to half)",
        100.0 * max_sd,
        100.0 * standard_error,
        100.0 * tolerance
    ))
}

/// The summary's warnings: the outcome's own, envelope properties off that are not targets,
/// a calibrated wall property (it travels with the scene, not with the materials),
/// an unbonded scene against a cohesive lab envelope, a packing scatter the targets' means
/// do not average below half the tolerance (`max_sd` over `packings`), and simulated tests
/// that ended before failure.
fn warnings(
    cal: &Calibration,
    outcome: &Outcome,
    points: &[TargetPoint],
    (lab_props, dem_props): (&Properties, &Properties),
    packings: usize,
    max_sd: f64,
) -> Vec<String> {
    let mut warnings = outcome.warnings.clone();
    let w = &cal.weights;
    for (name, weight, l, d) in [
        ("UCS", w.ucs, lab_props.ucs_pa, dem_props.ucs_pa),
        (
            "friction coefficient",
            w.friction_coefficient,
            lab_props.friction_coefficient,
            dem_props.friction_coefficient,
        ),
    ] {
        if let (0.0, Some(l), Some(d)) = (weight, l, d) {
            let error = d / l - 1.0;
            if error.abs() > cal.tolerance {
                warnings.push(format!(
                    "the envelope {name} is not a target and differs from the lab's by {:+.1} % (peaks over a narrow sigma3 range do not pin it)",
                    100.0 * error
                ));
            }
        }
    }
    let unbonded = cal
        .space
        .template
        .materials
        .values()
        .all(|m| m.parallel_bond.is_none());
    if let (true, Some(ucs)) = (unbonded, lab_props.ucs_pa.filter(|u| *u > 0.0)) {
        warnings.push(format!(
            "the lab envelope has an intercept (UCS {:.3} MPa) but the scene has no bonds: an unbonded packing is cohesionless, its envelope passes through the origin, so peaks over a range of sigma3 cannot all match (this contact model's limit)",
            ucs / 1e6
        ));
    }
    warnings.extend(cal.space.free.iter().filter(|p| p.path.material == WALLS).map(|p| {
        format!(
            "{} is calibrated: it belongs with the materials at this fidelity preset; a scene that takes only the materials (materials_from) keeps its own [walls] and so other peaks",
            p.path.name
        )
    }));
    warnings.extend(scatter_warning(
        max_sd,
        packings,
        cal.seeds.len(),
        cal.tolerance,
    ));
    warnings.extend(unfailed_warnings(&outcome.best().analysis, points));
    warnings
}

/// One warning per target pressure (`points`) where DEM tests ended before failure, with how
/// many of its packings did.
fn unfailed_warnings(analysis: &Analysis, points: &[TargetPoint]) -> Vec<String> {
    let mut counts = vec![(0usize, 0usize); points.len()];
    for t in &analysis.tests {
        let c = &mut counts[nearest_point(points, t.confining_pressure_pa)];
        c.0 += 1;
        c.1 += usize::from(t.peak.at_record_end);
    }
    points
        .iter()
        .zip(counts)
        .filter(|(_, (_, unfailed))| *unfailed > 0)
        .map(|(p, (runs, unfailed))| format!(
            "the DEM test at sigma3 = {:.3} MPa ended before failure in {unfailed} of its {runs} packings (its peak is the last sample, a lower bound): raise loading.axial_strain_limit in the scene template",
            p.confining_pa / 1e6
        ))
        .collect()
}

fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    crate::atomic::write_atomically(&dir.join(name), text)
}

/// Writes every output of a calibration into `dir`.
pub fn write_outputs(
    dir: &Path,
    cal: &Calibration,
    lab: &LabTargets,
    outcome: &Outcome,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let s = summary(cal, lab, outcome);
    let mut scene = cal.space.scene(&outcome.best().values)?;
    // The calibrated scene reduces its runs as the calibration did (the default profile
    // needs no table).
    if cal.analysis != AnalysisProfile::default() {
        scene.analysis = cal.analysis.into();
    }
    let scene_text =
        toml::to_string(&scene).map_err(|e| Error::analysis("calibrated.toml", e.to_string()))?;
    let header = format!(
        "# Calibrated by `triax calibrate` from {} (status: {:?}: {}).\n# Its runs were at the `{}` fidelity preset: `triax simulate calibrated.toml --fidelity {}` runs one of them (the scene's confining pressure and seed).\n",
        cal.config_path.display(),
        s.status,
        s.status_note,
        cal.fidelity.name(),
        cal.fidelity.name()
    );
    write(dir, "calibrated.toml", &(header + &scene_text))?;
    let json = serde_json::to_string_pretty(&s)
        .map_err(|e| Error::analysis("summary.json", e.to_string()))?;
    write(dir, "summary.json", &json)?;
    write(dir, "table.md", &table_markdown(&s))?;
    write(dir, "table.csv", &table_csv(&s))?;
    let pressures: Vec<f64> = lab.points.iter().map(|p| p.confining_pa).collect();
    let history: Vec<_> = outcome
        .evaluations()
        .into_iter()
        .map(|(preset, runs, e)| (preset.name(), runs, e.score))
        .collect();
    let figures = calibration_figures(
        (&lab.curves, &lab.analysis),
        (&outcome.best().curves, &outcome.best().analysis),
        &pressures,
        &history,
        cal.tolerance,
        StressUnits::Mpa,
    )?;
    for (name, svg) in &figures {
        write(dir, name, svg)?;
    }
    let page = super::page::calibration_page(cal, lab, &s, &figures);
    write(dir, crate::report::HTML_FILE, &page.render())
}

#[cfg(test)]
mod tests {
    use super::scatter_warning;

    #[test]
    fn packing_scatter_warns_only_when_the_means_standard_error_exceeds_half_the_tolerance() {
        // 3.5 % over single packings: 13 packings average it to 0.97 %, under 1 %.
        assert_eq!(scatter_warning(0.035, 13, 13, 0.02), None);
        let one = scatter_warning(0.035, 8, 1, 0.02).unwrap();
        assert!(one.contains("standard error of 3.5 %"), "{one}");
        assert!(one.contains("packings = 13 "), "{one}");
        let twelve = scatter_warning(0.035, 12, 12, 0.02).unwrap();
        assert!(twelve.contains("12 packing(s)"), "{twelve}");
        // One packing measures no scatter.
        assert_eq!(scatter_warning(0.0, 1, 1, 0.02), None);
    }
}
