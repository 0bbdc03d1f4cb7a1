//! The fidelity figure: |peak error| against the reference over wall time per run (log10
//! axis), one colour per ladder axis, the Pareto front drawn through its points and labelled.

use super::chart::{Chart, LegendCorner, Mark, Note, Series, series_chart};
use super::palette::{FIT_COLOR, test_color};
use crate::error::{Error, Result};

/// One setting of the ladder as the figure shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct CostPoint {
    /// The ladder axis (`base`, `reference`, `resolution`...): one colour each.
    pub group: String,
    /// The setting's label.
    pub label: String,
    /// Mean wall time per run, s (positive).
    pub wall_time_s: f64,
    /// Mean relative peak error against the reference (fraction, signed).
    pub error: f64,
    /// On the Pareto front.
    pub pareto: bool,
}

/// The chart of `points`.
pub fn fidelity_chart(points: &[CostPoint]) -> Result<Chart> {
    if let Some(p) = points
        .iter()
        .find(|p| !p.wall_time_s.is_finite() || p.wall_time_s <= 0.0)
    {
        return Err(Error::analysis(
            "figure `fidelity`",
            format!(
                "setting `{}` has a wall time of {} s (a log axis needs > 0)",
                p.label, p.wall_time_s
            ),
        ));
    }
    let xy = |p: &CostPoint| (p.wall_time_s.log10(), 100.0 * p.error.abs());
    let mut groups: Vec<&str> = Vec::new();
    for p in points {
        if !groups.contains(&p.group.as_str()) {
            groups.push(&p.group);
        }
    }
    let mut series: Vec<Series> = Vec::new();
    let mut front: Vec<(f64, f64)> = points.iter().filter(|p| p.pareto).map(xy).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    series.push(Series::new("Pareto front", FIT_COLOR, Mark::Dashed, front));
    for (k, g) in groups.iter().enumerate() {
        let pts = points.iter().filter(|p| p.group == *g).map(xy).collect();
        series.push(Series::new(*g, test_color(k), Mark::Markers, pts));
    }
    let notes = points
        .iter()
        .filter(|p| p.pareto)
        .map(|p| Note {
            text: p.label.clone(),
            at: xy(p),
            color: FIT_COLOR,
        })
        .collect();
    Ok(Chart {
        title: "Fidelity: peak error against wall time".into(),
        x_label: "log10 of the wall time per run (s)".into(),
        y_label: "|peak deviator error| against the reference (%)".into(),
        series,
        notes,
        y_range: Some((0.0, 0.0)),
        legend: Some(LegendCorner::UpperRight),
        ..Chart::default()
    })
}

/// `fidelity.svg`.
pub fn fidelity_svg(points: &[CostPoint]) -> Result<String> {
    series_chart(&fidelity_chart(points)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(label: &str, wall: f64, error: f64, pareto: bool) -> CostPoint {
        CostPoint {
            group: "rate".into(),
            label: label.into(),
            wall_time_s: wall,
            error,
            pareto,
        }
    }

    #[test]
    fn the_front_is_drawn_left_to_right_on_a_log_axis() {
        let pts = [
            point("slow", 100.0, 0.0, true),
            point("fast", 1.0, -0.25, true),
            point("bad", 10.0, 0.3, false),
        ];
        let chart = fidelity_chart(&pts).unwrap();
        // log10(1) = 0, log10(100) = 2; errors in % of their magnitude.
        assert_eq!(chart.series[0].points, vec![(0.0, 25.0), (2.0, 0.0)]);
        assert_eq!(chart.series[1].points.len(), 3);
        assert_eq!(chart.notes.len(), 2);
        assert!(fidelity_svg(&pts).unwrap().contains("<svg"));
        let err = fidelity_chart(&[point("zero", 0.0, 0.0, false)]).unwrap_err();
        assert!(err.to_string().contains("zero"), "{err}");
    }
}
