//! Lab targets and DEM responses, both read by the same analysis code and the calibration's
//! one analysis profile ([`crate::analysis::analyze`] for lab records, the scene's own
//! reduction for simulated ones): peak sigma1 per confining pressure, Young's modulus,
//! Poisson's ratio; and the weights of the property targets.

use super::config::Calibration;
use crate::analysis::properties::PropertyOptions;
use crate::analysis::result::{Analysis, Curve, TestResult};
use crate::analysis::select::{poisson_ratio, youngs_modulus};
use crate::analysis::{analyze, analyze_curves};
use crate::error::{Error, Result};
use crate::labdata::import_path;
use crate::units::{Dimension, show};
use serde::{Deserialize, Serialize};

/// Two confining pressures closer than this fraction of the larger (or than
/// [`SAME_PRESSURE_PA`]) are the same target.
const SAME_PRESSURE_FRACTION: f64 = 0.02;
/// Absolute closeness of confining pressures, Pa (for UCS tests at sigma3 = 0).
const SAME_PRESSURE_PA: f64 = 1e4;

/// The weights of the property targets, in their residual order after the peaks (0: not a
/// target); the peaks are always targets.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TargetWeights {
    /// Weight of Young's modulus.
    pub youngs_modulus: f64,
    /// Weight of Poisson's ratio.
    pub poisson_ratio: f64,
    /// Weight of the envelope's UCS.
    #[serde(default)]
    pub ucs: f64,
    /// Weight of the envelope's friction coefficient.
    #[serde(default)]
    pub friction_coefficient: f64,
}

/// A property target, beside the peaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Property {
    /// Young's modulus.
    YoungsModulus,
    /// Poisson's ratio.
    PoissonRatio,
    /// The Mohr-Coulomb envelope's UCS.
    Ucs,
    /// The Mohr-Coulomb envelope's friction coefficient.
    FrictionCoefficient,
}

impl Property {
    /// Every property target, in residual order after the peaks.
    pub const ALL: [Property; 4] = [
        Property::YoungsModulus,
        Property::PoissonRatio,
        Property::Ucs,
        Property::FrictionCoefficient,
    ];
}

impl TargetWeights {
    /// The weight of `p` (0: not a target).
    pub fn weight(&self, p: Property) -> f64 {
        match p {
            Property::YoungsModulus => self.youngs_modulus,
            Property::PoissonRatio => self.poisson_ratio,
            Property::Ucs => self.ucs,
            Property::FrictionCoefficient => self.friction_coefficient,
        }
    }

    /// The residual row of `p` after `peaks` peak rows, with its weight, when it is a target.
    pub fn row(&self, peaks: usize, p: Property) -> Option<(usize, f64)> {
        let before = Property::ALL
            .iter()
            .take_while(|q| **q != p)
            .filter(|q| self.weight(**q) > 0.0)
            .count();
        let w = self.weight(p);
        (w > 0.0).then_some((peaks + before, w))
    }
}

/// One peak target: the lab tests at one confining pressure.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetPoint {
    /// Confining pressure sigma3 (mean over the lab tests), Pa.
    pub confining_pa: f64,
    /// Lab peak axial stress sigma1 (mean over the lab tests), Pa.
    pub peak_sigma1_pa: f64,
}

/// The properties of a set of tests at the target pressures.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Mean peak sigma1 at each target pressure, Pa (target order).
    pub peaks_pa: Vec<f64>,
    /// Every test's peak sigma1 at each target pressure, Pa (target order, then test order:
    /// for a DEM response, one per packing).
    pub peak_values_pa: Vec<Vec<f64>>,
    /// Mean Young's modulus, Pa, when every test has one.
    pub youngs_modulus_pa: Option<f64>,
    /// Mean Poisson's ratio, when every test has one.
    pub poisson_ratio: Option<f64>,
    /// Every test's Young's modulus, Pa, in test order (empty when a test has none).
    pub youngs_modulus_values_pa: Vec<f64>,
    /// Every test's Poisson's ratio, in test order (empty when a test has none).
    pub poisson_ratio_values: Vec<f64>,
}

impl Response {
    /// Relative sample standard deviation of the peaks at each pressure (0 with one test).
    pub fn peak_spread(&self) -> Vec<f64> {
        self.peak_values_pa.iter().map(|p| relative_sd(p)).collect()
    }
}

/// The lab side of the calibration.
#[derive(Debug, Clone)]
pub struct LabTargets {
    /// The reduced lab curves.
    pub curves: Vec<Curve>,
    /// Their analysis.
    pub analysis: Analysis,
    /// One target per distinct confining pressure, increasing.
    pub points: Vec<TargetPoint>,
    /// The lab response (means per pressure, E, nu).
    pub response: Response,
    /// The lab tests at the pressure left out of the fit (`targets.leave_out`), as one
    /// point; they are in none of the fields above.
    pub held_out: Option<TargetPoint>,
    /// Files of the lab folders skipped as holding no table, with why.
    pub skipped: Vec<String>,
}

/// Imports the lab records named by the config and analyses them by its profile.
pub fn lab_targets(cal: &Calibration) -> Result<LabTargets> {
    let mut records = Vec::new();
    let mut skipped = Vec::new();
    for path in &cal.lab_paths {
        let imported = import_path(path, &cal.import)?;
        records.extend(imported.records);
        skipped.extend(imported.skipped);
    }
    let (curves, analysis) = analyze(&records, &cal.analysis)?;
    let (curves, analysis, held_out) = match cal.leave_out_pa {
        Some(pa) => hold_out(curves, &analysis, pa, &cal.analysis.properties)?,
        None => (curves, analysis, None),
    };
    let mut targets = targets_from(curves, analysis)?;
    targets.skipped = skipped;
    targets.held_out = held_out;
    Ok(targets)
}

/// Splits off the tests at confining pressure `pa` (Pa): the other curves with their
/// analysis redone without them, and the held-out tests as one point.
fn hold_out(
    curves: Vec<Curve>,
    analysis: &Analysis,
    pa: f64,
    props: &PropertyOptions,
) -> Result<(Vec<Curve>, Analysis, Option<TargetPoint>)> {
    let field = "targets.leave_out";
    let mut held = Vec::new();
    let mut kept = Vec::new();
    for (curve, test) in curves.into_iter().zip(&analysis.tests) {
        if same_pressure(test.confining_pressure_pa, pa) {
            held.push(test);
        } else {
            kept.push(curve);
        }
    }
    if held.is_empty() {
        let mut pressures: Vec<f64> = analysis
            .tests
            .iter()
            .map(|t| t.confining_pressure_pa)
            .collect();
        pressures.sort_by(f64::total_cmp);
        let mut at: Vec<String> = pressures
            .iter()
            .map(|&p| show(p, Dimension::Pressure))
            .collect();
        at.dedup();
        return Err(Error::parameter(
            field,
            format!(
                "no lab test at {}; the tests are at {}",
                show(pa, Dimension::Pressure),
                at.join(", ")
            ),
        ));
    }
    if kept.is_empty() {
        return Err(Error::parameter(
            field,
            "leaves no lab test to fit: every test is at that pressure",
        ));
    }
    let point = TargetPoint {
        confining_pa: mean(held.iter().map(|t| t.confining_pressure_pa)),
        peak_sigma1_pa: mean(held.iter().map(|t| t.peak.sigma1_pa)),
    };
    let analysis = analyze_curves(&kept, props)?;
    Ok((kept, analysis, Some(point)))
}

/// Groups analysed lab tests by confining pressure into targets.
pub fn targets_from(curves: Vec<Curve>, analysis: Analysis) -> Result<LabTargets> {
    let mut groups: Vec<Vec<&TestResult>> = Vec::new();
    let mut sorted: Vec<&TestResult> = analysis.tests.iter().collect();
    sorted.sort_by(|a, b| a.confining_pressure_pa.total_cmp(&b.confining_pressure_pa));
    for t in sorted {
        match groups.last_mut() {
            Some(g) if same_pressure(g[0].confining_pressure_pa, t.confining_pressure_pa) => {
                g.push(t)
            }
            _ => groups.push(vec![t]),
        }
    }
    if groups.is_empty() {
        return Err(Error::analysis("calibration targets", "no lab tests"));
    }
    let points = groups
        .iter()
        .map(|g| TargetPoint {
            confining_pa: mean(g.iter().map(|t| t.confining_pressure_pa)),
            peak_sigma1_pa: mean(g.iter().map(|t| t.peak.sigma1_pa)),
        })
        .collect::<Vec<_>>();
    let response = response_at(&analysis, &points);
    Ok(LabTargets {
        curves,
        analysis,
        points,
        response,
        skipped: Vec::new(),
        held_out: None,
    })
}

/// The response of analysed tests at the target pressures (each test joins the nearest).
pub fn response_at(analysis: &Analysis, points: &[TargetPoint]) -> Response {
    let mut peaks: Vec<Vec<f64>> = vec![Vec::new(); points.len()];
    for t in &analysis.tests {
        peaks[nearest_point(points, t.confining_pressure_pa)].push(t.peak.sigma1_pa);
    }
    let all = |f: fn(&TestResult) -> Option<f64>| -> Vec<f64> {
        let v: Option<Vec<f64>> = analysis.tests.iter().map(f).collect();
        v.unwrap_or_default()
    };
    let mean_of = |v: &[f64]| (!v.is_empty()).then(|| mean(v.iter().copied()));
    let (moduli, ratios) = (all(youngs_modulus), all(poisson_ratio));
    Response {
        peaks_pa: peaks.iter().map(|p| mean(p.iter().copied())).collect(),
        youngs_modulus_pa: mean_of(&moduli),
        poisson_ratio: mean_of(&ratios),
        peak_values_pa: peaks,
        youngs_modulus_values_pa: moduli,
        poisson_ratio_values: ratios,
    }
}

/// The index of the point nearest to confining pressure `pa` (Pa; 0 without points).
pub fn nearest_point(points: &[TargetPoint], pa: f64) -> usize {
    (0..points.len())
        .min_by(|&a, &b| {
            let d = |i: usize| (points[i].confining_pa - pa).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0)
}

fn same_pressure(a: f64, b: f64) -> bool {
    (a - b).abs() <= (SAME_PRESSURE_FRACTION * a.abs().max(b.abs())).max(SAME_PRESSURE_PA)
}

/// Arithmetic mean (0 for no values).
pub fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// Sample standard deviation over the mean (0 with fewer than two values).
pub fn relative_sd(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let m = mean(values.iter().copied());
    let var = values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
    if m != 0.0 { var.sqrt() / m.abs() } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ucs_row_follows_the_peaks_and_the_targeted_properties() {
        let w = |youngs_modulus, poisson_ratio, ucs| TargetWeights {
            youngs_modulus,
            poisson_ratio,
            ucs,
            friction_coefficient: 0.4,
        };
        let ucs_row = |w: TargetWeights, peaks| w.row(peaks, Property::Ucs).map(|(row, _)| row);
        assert_eq!(ucs_row(w(0.4, 0.4, 0.4), 4), Some(6));
        assert_eq!(ucs_row(w(0.0, 0.4, 0.4), 4), Some(5));
        assert_eq!(ucs_row(w(0.4, 0.0, 0.4), 3), Some(4));
        assert_eq!(ucs_row(w(0.0, 0.0, 0.4), 4), Some(4));
        assert_eq!(ucs_row(w(0.4, 0.4, 0.0), 4), None);
        let f = w(0.4, 0.0, 0.4).row(4, Property::FrictionCoefficient);
        assert_eq!(f, Some((6, 0.4)));
    }
}
