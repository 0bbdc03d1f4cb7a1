//! Calibration figures: lab and DEM stress-strain curves overlaid (one colour per confining
//! pressure, lab solid, DEM dashed), both failure envelopes, and the error per evaluation.

use super::chart::{Chart, LegendCorner, Mark, Series, series_chart};
use super::envelope::envelope_fit;
use super::palette::{FIT_COLOR, NEUTRAL_COLOR, test_color};
use crate::analysis::result::{Analysis, Curve};
use crate::error::{Error, Result};
use crate::units::{StressUnits, sig4};

/// Index of the target pressure nearest to `sigma3_pa`.
fn nearest(pressures_pa: &[f64], sigma3_pa: f64) -> usize {
    (0..pressures_pa.len())
        .min_by(|&a, &b| {
            (pressures_pa[a] - sigma3_pa)
                .abs()
                .total_cmp(&(pressures_pa[b] - sigma3_pa).abs())
        })
        .unwrap_or(0)
}

/// Lab (solid) and DEM (dashed) deviator-strain curves, coloured by target pressure.
pub fn overlay_chart(
    lab: &[Curve],
    dem: &[Curve],
    pressures_pa: &[f64],
    units: StressUnits,
) -> Result<Chart> {
    if lab.is_empty() || dem.is_empty() {
        return Err(Error::analysis(
            "figure `lab and DEM curves`",
            "no curves to plot",
        ));
    }
    let unit = units.unit();
    let points = |c: &Curve| -> Vec<(f64, f64)> {
        c.axial_strain
            .iter()
            .zip(&c.deviator_stress_pa)
            .map(|(&e, &q)| (100.0 * e, unit.from_si(q)))
            .collect()
    };
    let mut series = Vec::new();
    for (kind, curves, mark) in [("lab", lab, Mark::Line), ("DEM", dem, Mark::Dashed)] {
        let mut named = vec![false; pressures_pa.len()];
        for c in curves {
            let i = nearest(pressures_pa, c.confining_pressure_pa);
            let name = format!("{kind}, σ3 = {}", unit.show(pressures_pa[i]));
            let s = Series::new(name, test_color(i), mark, points(c));
            series.push(if named[i] { s.unlisted() } else { s });
            named[i] = true;
        }
    }
    Ok(Chart {
        title: "Lab (solid) and calibrated DEM (dashed) stress-strain curves".into(),
        x_label: "Axial strain (%)".into(),
        y_label: format!("Deviator stress q ({})", unit.symbol),
        series,
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}

/// Lab and DEM failure points with their least-squares Mohr-Coulomb lines.
pub fn envelopes_chart(lab: &Analysis, dem: &Analysis, units: StressUnits) -> Result<Chart> {
    let unit = units.unit();
    let mut series = Vec::new();
    for (kind, analysis, color, line) in [
        ("lab", lab, FIT_COLOR, Mark::Line),
        ("DEM", dem, NEUTRAL_COLOR, Mark::Dashed),
    ] {
        let points = &analysis.envelope.points;
        if points.is_empty() {
            return Err(Error::analysis(
                "figure `envelopes`",
                format!("no {kind} failure points"),
            ));
        }
        let markers = points
            .iter()
            .map(|p| (unit.from_si(p.sigma3_pa), unit.from_si(p.sigma1_pa)))
            .collect();
        series.push(Series::new(
            format!("{kind} peaks"),
            color,
            Mark::Markers,
            markers,
        ));
        if let Some(fit) = envelope_fit(points) {
            let high = points.iter().map(|p| p.sigma3_pa).fold(0.0f64, f64::max);
            let ends = [0.0, high].map(|s| (unit.from_si(s), unit.from_si(fit.predict(s))));
            series.push(Series::new(
                format!(
                    "{kind} envelope σ1 = {} σ3 + {}",
                    sig4(fit.slope),
                    unit.show(fit.intercept)
                ),
                color,
                line,
                ends.to_vec(),
            ));
        }
    }
    Ok(Chart {
        title: "Failure envelopes: lab and calibrated DEM".into(),
        x_label: format!("Confining stress σ3 ({})", unit.symbol),
        y_label: format!("Peak axial stress σ1 ({})", unit.symbol),
        series,
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}

/// One evaluation of a calibration for the error figure: its stage (the fidelity preset's
/// name), the DEM runs used when it finished (all stages), and its score (the largest
/// weighted relative error, a fraction).
pub type HistoryPoint<'a> = (&'a str, usize, f64);

/// The score (largest weighted relative error, %) after each evaluation against the DEM runs
/// used so far, with the tolerance as a line. A calibration of several stages draws each
/// stage as its own series (its preset named), since their scores are measured on different
/// specimens.
pub fn error_chart(history: &[HistoryPoint], tolerance: f64) -> Result<Chart> {
    let Some(&(_, last, _)) = history.last() else {
        return Err(Error::analysis("figure `error per run`", "no evaluations"));
    };
    let mut stages: Vec<(&str, Vec<(f64, f64)>)> = Vec::new();
    for &(stage, runs, score) in history {
        let point = (runs as f64, 100.0 * score);
        match stages.last_mut() {
            Some((name, points)) if *name == stage => points.push(point),
            _ => stages.push((stage, vec![point])),
        }
    }
    let several = stages.len() > 1;
    let mut series = Vec::new();
    for (k, (stage, points)) in stages.into_iter().enumerate() {
        let label = if several {
            format!("evaluation at {stage}")
        } else {
            "evaluation".to_string()
        };
        series.push(Series::new(
            label,
            test_color(k),
            Mark::Markers,
            points.clone(),
        ));
        series.push(Series::new("path", test_color(k), Mark::Line, points).unlisted());
    }
    series.push(Series::new(
        format!("tolerance {} %", sig4(100.0 * tolerance)),
        FIT_COLOR,
        Mark::Dashed,
        vec![(0.0, 100.0 * tolerance), (last as f64, 100.0 * tolerance)],
    ));
    Ok(Chart {
        title: "Calibration error per evaluation".into(),
        x_label: "DEM runs used".into(),
        y_label: "Largest relative error (%)".into(),
        series,
        y_range: Some((0.0, 100.0 * tolerance)),
        integer_x: true,
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}

/// The three calibration figures as (file name, SVG).
pub fn calibration_figures(
    lab: (&[Curve], &Analysis),
    dem: (&[Curve], &Analysis),
    pressures_pa: &[f64],
    history: &[HistoryPoint],
    tolerance: f64,
    units: StressUnits,
) -> Result<Vec<(&'static str, String)>> {
    Ok(vec![
        (
            "curves.svg",
            series_chart(&overlay_chart(lab.0, dem.0, pressures_pa, units)?)?,
        ),
        (
            "envelopes.svg",
            series_chart(&envelopes_chart(lab.1, dem.1, units)?)?,
        ),
        (
            "error.svg",
            series_chart(&error_chart(history, tolerance)?)?,
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::super::chart::testkit::texts;
    use super::*;

    fn curve(sigma3: f64, peak: f64, seed: u64) -> Curve {
        Curve {
            source: format!("c{seed}"),
            confining_pressure_pa: sigma3,
            axial_strain: vec![0.0, 0.005, 0.01],
            deviator_stress_pa: vec![0.0, peak, 0.5 * peak],
            radial_strain: None,
            volumetric_strain: None,
            ..Curve::default()
        }
    }

    #[test]
    fn overlay_lists_each_kind_and_pressure_once_with_the_pressure_colour() {
        let pressures = [2e6, 5e6];
        let lab = [curve(2e6, 4e7, 1), curve(5e6, 5e7, 2)];
        // Two DEM packings at 5 MPa: one legend entry, same colour as the lab test there.
        let dem = [
            curve(2e6, 4e7, 3),
            curve(5.0e6, 5e7, 4),
            curve(5.0e6, 5.1e7, 5),
        ];
        let chart = overlay_chart(&lab, &dem, &pressures, StressUnits::Mpa).unwrap();
        assert_eq!(chart.series.len(), 5);
        assert_eq!(chart.series.iter().filter(|s| s.in_legend).count(), 4);
        assert_eq!(chart.series[1].color, chart.series[3].color);
        assert_eq!(chart.series[3].color, chart.series[4].color);
        assert_eq!(chart.series[1].mark, Mark::Line);
        assert_eq!(chart.series[4].mark, Mark::Dashed);
        // Strain in %, stress in MPa.
        assert_eq!(chart.series[0].points[1], (0.5, 40.0));
    }

    #[test]
    fn error_chart_plots_percent_and_rejects_no_history() {
        let chart = error_chart(&[("fast", 4, 0.05), ("fast", 8, 0.01)], 0.02).unwrap();
        assert_eq!(chart.series[0].points, vec![(4.0, 5.0), (8.0, 1.0)]);
        assert_eq!(chart.series[0].name, "evaluation");
        assert_eq!(chart.series[2].points, vec![(0.0, 2.0), (8.0, 2.0)]);
        assert!(error_chart(&[], 0.02).is_err());
        assert!(series_chart(&chart).unwrap().starts_with("<svg"));
    }

    #[test]
    fn error_chart_draws_each_stage_apart_with_its_preset_named() {
        let history = [
            ("balanced", 8, 0.3),
            ("balanced", 16, 0.01),
            ("accurate", 28, 0.15),
            ("accurate", 40, 0.015),
        ];
        let chart = error_chart(&history, 0.02).unwrap();
        let listed: Vec<&str> = chart
            .series
            .iter()
            .filter(|s| s.in_legend)
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(
            listed,
            [
                "evaluation at balanced",
                "evaluation at accurate",
                "tolerance 2 %"
            ]
        );
        assert_eq!(chart.series[2].points, vec![(28.0, 15.0), (40.0, 1.5)]);
        assert_ne!(chart.series[0].color, chart.series[2].color);
        assert_eq!(chart.series[4].points, vec![(0.0, 2.0), (40.0, 2.0)]);
    }

    #[test]
    fn run_counts_are_labelled_as_whole_numbers() {
        let history = [("fast", 1, 0.3), ("fast", 2, 0.01)];
        let svg = series_chart(&error_chart(&history, 0.02).unwrap()).unwrap();
        let numbers: Vec<String> = texts(&svg)
            .into_iter()
            .map(|t| t.1)
            .filter(|t| t.parse::<f64>().is_ok())
            .collect();
        assert!(numbers.iter().any(|t| t == "1") && numbers.iter().any(|t| t == "2"));
        assert!(numbers.iter().all(|t| !t.contains('.')), "{numbers:?}");
    }
}
