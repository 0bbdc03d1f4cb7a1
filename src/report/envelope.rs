//! Envelope figure: the (sigma3, sigma1) failure points, the least-squares Mohr-Coulomb line
//! `sigma1 = n sigma3 + UCS` and its 95 % confidence band of the mean response.

use super::chart::{Band, Chart, LegendCorner, Mark, Series, series_chart};
use super::palette::{FIT_COLOR, NEUTRAL_COLOR, test_color};
use crate::analysis::regression::LinearFit;
use crate::analysis::result::{Analysis, FailurePoint};
use crate::error::{Error, Result};
use crate::units::StressUnits;

/// Figure title, also used in error contexts.
const TITLE: &str = "Failure envelope σ1 = n σ3 + UCS";

/// Number of x positions the fit line and band are sampled at.
const BAND_SAMPLES: usize = 101;

/// A band narrower everywhere than this fraction of the sigma1 axis would hide under the fit
/// line (2 pixels wide on an axis of about 560): it is neither drawn nor listed.
const BAND_MIN_FRACTION: f64 = 0.01;

/// One sample of the fit and its 95 % confidence band, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandSample {
    /// Confining stress σ3, Pa.
    pub sigma3_pa: f64,
    /// Fitted sigma1, Pa.
    pub fit_pa: f64,
    /// Lower limit of the 95 % band of the mean sigma1, Pa.
    pub low_pa: f64,
    /// Upper limit of the 95 % band of the mean sigma1, Pa.
    pub high_pa: f64,
}

/// The least-squares line sigma1 on sigma3 through the envelope points (Pa); `None` with
/// fewer than two points or a single confining stress.
pub fn envelope_fit(points: &[FailurePoint]) -> Option<LinearFit> {
    let sigma3: Vec<f64> = points.iter().map(|p| p.sigma3_pa).collect();
    let sigma1: Vec<f64> = points.iter().map(|p| p.sigma1_pa).collect();
    LinearFit::fit(&sigma3, &sigma1)
}

/// The fit and its 95 % band at `samples` evenly spaced sigma3 in `[from_pa, to_pa]`; empty
/// when the band is undefined (fewer than three points) or `samples < 2`.
pub fn confidence_band(
    fit: &LinearFit,
    from_pa: f64,
    to_pa: f64,
    samples: usize,
) -> Vec<BandSample> {
    if samples < 2 {
        return Vec::new();
    }
    (0..samples)
        .filter_map(|i| {
            let sigma3_pa = from_pa + (to_pa - from_pa) * i as f64 / (samples - 1) as f64;
            let [low_pa, high_pa] = fit.band95(sigma3_pa)?;
            Some(BandSample {
                sigma3_pa,
                fit_pa: fit.predict(sigma3_pa),
                low_pa,
                high_pa,
            })
        })
        .collect()
}

/// Renders the sigma1-sigma3 envelope figure as SVG, stresses in `units`.
pub fn envelope_svg(analysis: &Analysis, units: StressUnits) -> Result<String> {
    series_chart(&envelope_chart(analysis, units)?)
}

/// The chart behind [`envelope_svg`]: one marker series per failure point, coloured like its
/// test, the fit line (labelled with n, UCS, friction angle and R^2) and the band where it
/// shows; where it does not, the title says why.
pub fn envelope_chart(analysis: &Analysis, units: StressUnits) -> Result<Chart> {
    let points = &analysis.envelope.points;
    if points.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no failure points to plot",
        ));
    }
    let unit = units.unit();
    let mut series: Vec<Series> = points
        .iter()
        .map(|p| {
            let color = analysis
                .tests
                .iter()
                .position(|t| t.source == p.source)
                .map_or(NEUTRAL_COLOR, test_color);
            let at = (unit.from_si(p.sigma3_pa), unit.from_si(p.sigma1_pa));
            Series::new(p.source.as_str(), color, Mark::Markers, vec![at])
        })
        .collect();
    let mut band = None;
    let mut title = TITLE.to_string();
    if let Some(fit) = envelope_fit(points) {
        let low = points.iter().map(|p| p.sigma3_pa).fold(0.0f64, f64::min);
        let high = points
            .iter()
            .map(|p| p.sigma3_pa)
            .fold(f64::NEG_INFINITY, f64::max);
        let line = [low, high].map(|s3| (unit.from_si(s3), unit.from_si(fit.predict(s3))));
        series.insert(
            0,
            Series::new(fit_label(&fit, units), FIT_COLOR, Mark::Line, line.to_vec()),
        );
        let samples = confidence_band(&fit, low, high, BAND_SAMPLES);
        match band_shown(&samples, points) {
            Ok(()) => band = Some(band_of(&samples, units)),
            Err(why) => title = format!("{TITLE} ({why})"),
        }
    }
    Ok(Chart {
        title,
        x_label: format!("Confining stress σ3 ({})", unit.symbol),
        y_label: format!("Axial stress at failure σ1 ({})", unit.symbol),
        series,
        band,
        x_range: Some((0.0, 0.0)),
        y_range: Some((0.0, 0.0)),
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}

/// Whether the band is worth drawing; if not, why (for the title): it is undefined with two
/// points, and invisible when narrower than [`BAND_MIN_FRACTION`] of the sigma1 axis (from
/// zero to the highest point or band edge) everywhere, as for an exact fit (R² = 1).
fn band_shown(
    samples: &[BandSample],
    points: &[FailurePoint],
) -> std::result::Result<(), &'static str> {
    if samples.is_empty() {
        return Err("two points: no 95 % band");
    }
    let top = samples
        .iter()
        .map(|s| s.high_pa)
        .chain(points.iter().map(|p| p.sigma1_pa))
        .fold(0.0f64, f64::max);
    let widest = samples
        .iter()
        .map(|s| s.high_pa - s.low_pa)
        .fold(0.0f64, f64::max);
    if widest < BAND_MIN_FRACTION * top {
        Err("95 % band thinner than the line")
    } else {
        Ok(())
    }
}

/// The band samples in the display unit.
fn band_of(samples: &[BandSample], units: StressUnits) -> Band {
    let unit = units.unit();
    Band {
        name: "95 % confidence band of the fit".to_string(),
        color: NEUTRAL_COLOR,
        points: samples
            .iter()
            .map(|s| {
                (
                    unit.from_si(s.sigma3_pa),
                    unit.from_si(s.low_pa),
                    unit.from_si(s.high_pa),
                )
            })
            .collect(),
    }
}

/// "Mohr-Coulomb fit: sigma1 = n sigma3 + UCS (n = .., UCS = .. unit, phi = ..°, R² = ..)".
/// The friction angle follows from n: sin(phi) = (n - 1)/(n + 1).
pub fn fit_label(fit: &LinearFit, units: StressUnits) -> String {
    let unit = units.unit();
    let n = fit.slope;
    let phi = if n > 0.0 {
        format!("{:.1}°", ((n - 1.0) / (n + 1.0)).asin().to_degrees())
    } else {
        "undefined".to_string()
    };
    format!(
        "Mohr-Coulomb fit: n = {}, UCS = {} {}, φ = {phi}, R² = {:.3}",
        crate::units::sig4(n),
        crate::units::sig4(unit.from_si(fit.intercept)),
        unit.symbol,
        fit.r2
    )
}

#[cfg(test)]
mod tests {
    use super::super::chart::testkit::hydrostone;
    use super::*;

    #[test]
    fn a_band_too_thin_to_see_or_undefined_is_neither_drawn_nor_listed() {
        // Generated peaks lie on the Mohr-Coulomb line to within the load noise (R² = 1.000).
        let (_, mut analysis) = hydrostone("h", &[300.0, 500.0, 700.0, 1000.0]);
        let chart = envelope_chart(&analysis, StressUnits::Psi).unwrap();
        assert!(chart.band.is_none());
        assert_eq!(
            chart.title,
            format!("{TITLE} (95 % band thinner than the line)")
        );
        assert!(!series_chart(&chart).unwrap().contains("confidence band"));
        // 3 % off the line: a band wider than the line, drawn and listed.
        analysis.envelope.points[1].sigma1_pa *= 1.03;
        let chart = envelope_chart(&analysis, StressUnits::Psi).unwrap();
        assert!(chart.band.is_some());
        assert_eq!(chart.title, TITLE);
        assert!(
            series_chart(&chart)
                .unwrap()
                .contains("95 % confidence band")
        );
        // Two points: the line without a band.
        analysis.envelope.points.truncate(2);
        let chart = envelope_chart(&analysis, StressUnits::Psi).unwrap();
        assert!(chart.band.is_none() && chart.series[0].mark == Mark::Line);
        assert_eq!(chart.title, format!("{TITLE} (two points: no 95 % band)"));
    }
}
