//! Stress-strain figure: deviator stress against axial strain (right, solid), radial strain
//! (left, negative, dashed) and volumetric strain (dotted) where present, one colour per test.

use super::chart::{Chart, LegendCorner, Mark, Series, series_chart};
use super::palette::{FIT_COLOR, test_color};
use crate::analysis::result::Curve;
use crate::error::{Error, Result};
use crate::units::StressUnits;

/// Figure title, also used in error contexts.
const TITLE: &str = "Stress-strain curves";

/// Renders the stress-strain curves of all tests as SVG, stresses in `units`.
pub fn stress_strain_svg(curves: &[Curve], units: StressUnits) -> Result<String> {
    series_chart(&stress_strain_chart(curves, units)?)
}

/// The chart behind [`stress_strain_svg`]: one axial series per test (named after the test,
/// in the legend), its radial and volumetric series unlisted, plus line-style keys.
pub fn stress_strain_chart(curves: &[Curve], units: StressUnits) -> Result<Chart> {
    if curves.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no curves to plot",
        ));
    }
    let unit = units.unit();
    let mut series = Vec::new();
    let (mut any_radial, mut any_volumetric) = (false, false);
    for (index, curve) in curves.iter().enumerate() {
        let color = test_color(index);
        let q: Vec<f64> = curve
            .deviator_stress_pa
            .iter()
            .map(|&v| unit.from_si(v))
            .collect();
        let against = |strain: &[f64], what: &str| -> Result<Vec<(f64, f64)>> {
            if strain.len() != q.len() {
                return Err(Error::analysis(
                    format!("figure `{TITLE}`, test `{}`", curve.source),
                    format!(
                        "{} {what} samples but {} deviator-stress samples",
                        strain.len(),
                        q.len()
                    ),
                ));
            }
            Ok(strain
                .iter()
                .map(|&e| 100.0 * e)
                .zip(q.iter().copied())
                .collect())
        };
        let axial = against(&curve.axial_strain, "axial-strain")?;
        series.push(Series::new(curve.source.as_str(), color, Mark::Line, axial));
        if let Some(radial) = &curve.radial_strain {
            let points = against(radial, "radial-strain")?;
            let name = format!("{} radial strain", curve.source);
            series.push(Series::new(name, color, Mark::Dashed, points).unlisted());
            any_radial = true;
        }
        if let Some(volumetric) = &curve.volumetric_strain {
            let points = against(volumetric, "volumetric-strain")?;
            let name = format!("{} volumetric strain", curve.source);
            series.push(Series::new(name, color, Mark::Dotted, points).unlisted());
            any_volumetric = true;
        }
    }
    series.extend(line_style_keys(any_radial, any_volumetric));
    let x_label = match (any_radial, any_volumetric) {
        (false, false) => "Axial strain (%)",
        (true, false) => "Strain (%): axial > 0, radial < 0",
        _ => "Strain (%): axial > 0, radial < 0, volumetric (compaction > 0)",
    };
    Ok(Chart {
        title: TITLE.to_string(),
        x_label: x_label.to_string(),
        y_label: format!("Deviator stress q ({})", unit.symbol),
        series,
        y_range: Some((0.0, 0.0)),
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}

/// Legend keys of the line styles (empty series): solid axial, dashed radial, dotted
/// volumetric, shown only where a test has the radial or volumetric series.
fn line_style_keys(any_radial: bool, any_volumetric: bool) -> Vec<Series> {
    let keys = [
        (
            any_radial || any_volumetric,
            "axial strain (solid)",
            Mark::Line,
        ),
        (any_radial, "radial strain (dashed)", Mark::Dashed),
        (any_volumetric, "volumetric strain (dotted)", Mark::Dotted),
    ];
    keys.into_iter()
        .filter(|k| k.0)
        .map(|(_, name, mark)| Series::new(name, FIT_COLOR, mark, vec![]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::chart::testkit::{legend_box, points_before_legend};
    use super::*;

    /// A curve rising to `peak_pa` at 1 % axial strain, softening to a tenth of it by 2 % and
    /// held to 3 %, radial strain -0.3 times axial: its tail runs along the bottom right.
    fn softening(source: &str, peak_pa: f64) -> Curve {
        let axial: Vec<f64> = (0..=150).map(|i| 2e-4 * f64::from(i)).collect();
        let q = axial
            .iter()
            .map(|&e| match e {
                e if e <= 0.01 => peak_pa * (1.0 - (1.0 - e / 0.01).powi(2)),
                e if e <= 0.02 => peak_pa * (1.0 - 90.0 * (e - 0.01)),
                _ => 0.1 * peak_pa,
            })
            .collect();
        let radial = axial.iter().map(|e| -0.3 * e).collect();
        Curve {
            source: source.to_string(),
            axial_strain: axial,
            deviator_stress_pa: q,
            radial_strain: Some(radial),
            ..Curve::default()
        }
    }

    #[test]
    fn the_legend_box_covers_no_data_point() {
        let curves: Vec<Curve> = [40e6, 45e6, 50e6]
            .iter()
            .enumerate()
            .map(|(k, &peak)| softening(&format!("test {k}"), peak))
            .collect();
        let svg = stress_strain_svg(&curves, StressUnits::Mpa).unwrap();
        let (x0, y0, x1, y1) = legend_box(&svg).unwrap();
        let points = points_before_legend(&svg);
        assert!(points.len() > 3 * 150, "{} points", points.len());
        let hidden: Vec<&(f64, f64)> = points
            .iter()
            .filter(|&&(x, y)| (x0..=x1).contains(&x) && (y0..=y1).contains(&y))
            .collect();
        assert!(
            hidden.is_empty(),
            "{} points under the legend",
            hidden.len()
        );
    }
}
