//! Mohr-circle figure: one circle per test (sigma3 and peak sigma1), in the test's colour,
//! with the primary Mohr-Coulomb envelope `tau = c + sigma tan(phi)`, on equal axes.

use super::chart::{Chart, LegendCorner, Mark, Series, series_chart};
use super::palette::{FIT_COLOR, test_color};
use crate::analysis::result::{Analysis, MohrCoulomb};
use crate::error::{Error, Result};
use crate::units::StressUnits;

/// Figure title, also used in error contexts.
const TITLE: &str = "Mohr circles at peak, envelope τ = c + σ tan φ";

/// Points per half circle.
const CIRCLE_SAMPLES: usize = 121;

/// Headroom above the largest circle: the envelope is drawn up to this multiple of the
/// largest radius (or of the cohesion, if larger).
const HEADROOM: f64 = 1.1;

/// The upper half of the Mohr circle through sigma3 and sigma1, as (sigma, tau) points from
/// sigma1 to sigma3 (any consistent unit).
pub fn mohr_half_circle(sigma3: f64, sigma1: f64, samples: usize) -> Vec<(f64, f64)> {
    let centre = 0.5 * (sigma1 + sigma3);
    let radius = 0.5 * (sigma1 - sigma3);
    let last = samples.max(2) - 1;
    (0..=last)
        .map(|i| {
            let angle = std::f64::consts::PI * i as f64 / last as f64;
            (centre + radius * angle.cos(), radius.abs() * angle.sin())
        })
        .collect()
}

/// Renders the Mohr circles and the Mohr-Coulomb envelope as SVG, stresses in `units`.
pub fn mohr_svg(analysis: &Analysis, units: StressUnits) -> Result<String> {
    series_chart(&mohr_chart(analysis, units)?)
}

/// The chart behind [`mohr_svg`]: one circle series per test (named after it) and, when the
/// analysis has one, the envelope line (labelled with c and phi).
pub fn mohr_chart(analysis: &Analysis, units: StressUnits) -> Result<Chart> {
    if analysis.tests.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no tests to plot",
        ));
    }
    let unit = units.unit();
    let mut series: Vec<Series> = analysis
        .tests
        .iter()
        .enumerate()
        .map(|(index, test)| {
            let sigma3 = unit.from_si(test.confining_pressure_pa);
            let sigma1 = unit.from_si(test.peak.sigma1_pa);
            let circle = mohr_half_circle(sigma3, sigma1, CIRCLE_SAMPLES);
            Series::new(test.source.as_str(), test_color(index), Mark::Line, circle)
        })
        .collect();
    let sigma_max = series
        .iter()
        .flat_map(|s| &s.points)
        .fold(0.0f64, |m, p| m.max(p.0));
    let tau_max = series
        .iter()
        .flat_map(|s| &s.points)
        .fold(0.0f64, |m, p| m.max(p.1));
    if let Some(mc) = &analysis.envelope.mohr_coulomb {
        let cohesion = unit.from_si(mc.cohesion_pa);
        let tan_phi = mc.friction_angle_deg.to_radians().tan();
        let tau_cap = HEADROOM * tau_max.max(cohesion);
        let sigma_end = if tan_phi > 0.0 {
            sigma_max.min((tau_cap - cohesion) / tan_phi).max(0.0)
        } else {
            sigma_max
        };
        let line = vec![(0.0, cohesion), (sigma_end, cohesion + tan_phi * sigma_end)];
        series.push(Series::new(
            envelope_label(mc, units),
            FIT_COLOR,
            Mark::Line,
            line,
        ));
    }
    Ok(Chart {
        title: TITLE.to_string(),
        x_label: format!("Normal stress σ ({})", unit.symbol),
        y_label: format!("Shear stress τ ({})", unit.symbol),
        series,
        x_range: Some((0.0, 0.0)),
        y_range: Some((0.0, 0.0)),
        equal_aspect: true,
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}

/// "Mohr-Coulomb envelope: c = .. unit, φ = ..°", the parameters of τ = c + σ tan φ.
pub fn envelope_label(mc: &MohrCoulomb, units: StressUnits) -> String {
    let unit = units.unit();
    format!(
        "Mohr-Coulomb envelope: c = {} {}, φ = {:.1}°",
        crate::units::sig4(unit.from_si(mc.cohesion_pa)),
        unit.symbol,
        mc.friction_angle_deg
    )
}

#[cfg(test)]
mod tests {
    use super::super::chart::testkit::{hydrostone, polylines};
    use super::*;

    #[test]
    fn circles_are_drawn_round_at_sub_pixel_precision() {
        let (_, analysis) = hydrostone("h", &[300.0, 1000.0]);
        let svg = mohr_svg(&analysis, StressUnits::Psi).unwrap();
        let plotters::style::RGBColor(r, g, b) = test_color(1);
        let colour = format!("#{r:02X}{g:02X}{b:02X}");
        let (_, points) = polylines(&svg)
            .into_iter()
            .find(|(c, _)| *c == colour)
            .unwrap();
        assert_eq!(points.len(), CIRCLE_SAMPLES);
        // Equal axes: in pixels too, a circle through its two ends on the sigma axis. Points
        // are written to 0.01 px; whole pixels would be up to 0.7 px off.
        let (first, last) = (points[0], points[CIRCLE_SAMPLES - 1]);
        let centre = ((first.0 + last.0) / 2.0, first.1);
        let radius = (first.0 - last.0).abs() / 2.0;
        assert!(radius > 100.0, "{radius} px");
        for p in &points {
            let off = (p.0 - centre.0).hypot(p.1 - centre.1) - radius;
            assert!(off.abs() < 0.02, "{p:?} is {off} px off the circle");
        }
    }
}
