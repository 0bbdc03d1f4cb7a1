//! A study's figures: the peak deviator against each axis (every packing as a dot, the mean
//! with +- one standard error bars, one colour per combination of the other axes), and the
//! stress-strain curves of every run (one colour per point).

use super::chart::{Chart, LegendCorner, Mark, Series, series_chart};
use super::palette::{NEUTRAL_COLOR, test_color};
use crate::error::Result;
use crate::study::plan::Plan;
use crate::study::result::{RunOutcome, RunResult};
use crate::study::trend::PointStats;
use crate::units::StressUnits;

/// Half the width of an error bar's end caps, as a fraction of the axis span.
const CAP: f64 = 0.01;

/// The figure of the peak against axis `a`, stresses in `units`.
pub fn peak_svg(
    plan: &Plan,
    a: usize,
    stats: &[PointStats],
    results: &[RunResult],
    units: StressUnits,
) -> Result<String> {
    series_chart(&peak_chart(plan, a, stats, results, units))
}

/// The chart behind [`peak_svg`].
pub fn peak_chart(
    plan: &Plan,
    a: usize,
    stats: &[PointStats],
    results: &[RunResult],
    units: StressUnits,
) -> Chart {
    let axis = &plan.axes[a];
    let unit = units.unit();
    let x_of = |p: usize| axis.x[plan.points[p].levels[a]];
    let span = axis.x.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - axis.x.iter().copied().fold(f64::INFINITY, f64::min);
    let cap = CAP * if span > 0.0 { span } else { 1.0 };
    let mut series = Vec::new();
    for (k, points) in plan.slices(a).iter().enumerate() {
        let color = test_color(k);
        let name = match plan.slice_label(points[0], a) {
            other if other.is_empty() => plan.name.clone(),
            other => other,
        };
        let dots: Vec<(f64, f64)> = results
            .iter()
            .filter(|r| points.contains(&r.point))
            .filter_map(|r| match &r.outcome {
                RunOutcome::Ok(m) => Some((x_of(r.point), unit.from_si(m.peak_deviator_pa))),
                RunOutcome::Failed { .. } => None,
            })
            .collect();
        series.push(
            Series::new(
                format!("{name} packings"),
                NEUTRAL_COLOR,
                Mark::Markers,
                dots,
            )
            .unlisted(),
        );
        let mut means = Vec::new();
        for &p in points {
            let Some(s) = stats[p].peak_deviator_pa else {
                continue;
            };
            let (x, y) = (x_of(p), unit.from_si(s.mean));
            means.push((x, y));
            if let Some(se) = s.se().map(|se| unit.from_si(se)) {
                for bar in [
                    vec![(x, y - se), (x, y + se)],
                    vec![(x - cap, y - se), (x + cap, y - se)],
                    vec![(x - cap, y + se), (x + cap, y + se)],
                ] {
                    series.push(Series::new("error bar", color, Mark::Line, bar).unlisted());
                }
            }
        }
        series.push(Series::new(
            format!("{name} mean"),
            color,
            Mark::Line,
            means.clone(),
        ));
        series.push(Series::new(format!("{name} mean"), color, Mark::Markers, means).unlisted());
    }
    let x_label = match (axis.numeric, axis.unit.as_str()) {
        (true, "") | (false, _) => axis.name.clone(),
        (true, u) => format!("{} ({u})", axis.name),
    };
    Chart {
        title: format!(
            "{}: peak deviator against {} (mean +- 1 standard error; dots: packings)",
            plan.name, axis.name
        ),
        x_label,
        y_label: format!("Peak deviator stress q ({})", unit.symbol),
        series,
        y_range: Some((0.0, 0.0)),
        x_categories: if axis.numeric {
            Vec::new()
        } else {
            axis.labels.clone()
        },
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    }
}

/// The stress-strain curves of every measured run, one colour per point (the first packing
/// of each point in the legend), stresses in `units`.
pub fn curves_svg(plan: &Plan, results: &[RunResult], units: StressUnits) -> Result<String> {
    let unit = units.unit();
    let mut series = Vec::new();
    let mut listed = vec![false; plan.points.len()];
    for r in results {
        let RunOutcome::Ok(m) = &r.outcome else {
            continue;
        };
        let points = m
            .curve
            .axial_strain
            .iter()
            .zip(&m.curve.deviator_stress_pa)
            .map(|(&e, &q)| (100.0 * e, unit.from_si(q)))
            .collect();
        let line = Series::new(
            plan.point_label(r.point),
            test_color(r.point),
            Mark::Line,
            points,
        );
        series.push(if listed[r.point] {
            line.unlisted()
        } else {
            line
        });
        listed[r.point] = true;
    }
    series_chart(&Chart {
        title: format!(
            "{}: stress-strain curves (one colour per point, every packing)",
            plan.name
        ),
        x_label: "Axial strain (%)".into(),
        y_label: format!("Deviator stress q ({})", unit.symbol),
        series,
        y_range: Some((0.0, 0.0)),
        legend: Some(LegendCorner::Free),
        ..Chart::default()
    })
}
