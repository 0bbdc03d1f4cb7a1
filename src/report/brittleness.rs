//! Brittleness figure: one panel per index (each on its own scale), one bar per test in the
//! test's colour. A missing index is written "n/a" at the baseline, never drawn as a zero bar.
//! Bars are numbered #1, #2... in test order; a strip under the panels names the tests.

use super::chart::{Chart, Mark, Note, Series, draw_chart, plot_error, render_svg};
use super::palette::test_color;
use crate::analysis::result::Analysis;
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Figure title, also used in error contexts.
const TITLE: &str = "Brittleness indices per test";

/// Figure width, panel height and legend line height, pixels.
const WIDTH: u32 = 960;
const PANEL_HEIGHT: u32 = 340;
const LEGEND_LINE: u32 = 24;
const TITLE_HEIGHT: u32 = 40;

/// Panels per row and legend entries per line.
const PANEL_COLUMNS: usize = 2;
const LEGEND_COLUMNS: usize = 3;

/// Height of the "n/a" note as a fraction of the panel's largest value.
const NOTE_LIFT: f64 = 0.08;

/// The text written where an index is missing.
pub const MISSING: &str = "n/a";

/// One chart per brittleness index, in order of first appearance over the tests: a bar
/// series per test (empty where the value is missing) and an "n/a" note for each missing one.
pub fn brittleness_panels(analysis: &Analysis) -> Result<Vec<Chart>> {
    if analysis.tests.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no tests to plot",
        ));
    }
    let mut names: Vec<&str> = Vec::new();
    for index in analysis.tests.iter().flat_map(|t| &t.brittleness) {
        if !names.contains(&index.name.as_str()) {
            names.push(&index.name);
        }
    }
    if names.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no test has a brittleness index",
        ));
    }
    let categories: Vec<String> = (1..=analysis.tests.len())
        .map(|k| format!("#{k}"))
        .collect();
    Ok(names
        .iter()
        .map(|&name| {
            let values: Vec<Option<f64>> = analysis
                .tests
                .iter()
                .map(|test| {
                    let found = test.brittleness.iter().find(|b| b.name == name);
                    found.and_then(|b| b.value)
                })
                .collect();
            // "n/a" sits a little above the baseline, clear of the axis.
            let note_height = NOTE_LIFT
                * values
                    .iter()
                    .flatten()
                    .fold(0.0f64, |m, v| m.max(v.abs()))
                    .max(f64::MIN_POSITIVE);
            let mut series = Vec::new();
            let mut notes = Vec::new();
            for (k, (test, &value)) in analysis.tests.iter().zip(&values).enumerate() {
                let x = k as f64;
                let points = value.map(|v| vec![(x, v)]).unwrap_or_default();
                if value.is_none() {
                    notes.push(Note {
                        text: MISSING.to_string(),
                        at: (x - 0.12, note_height),
                        color: test_color(k),
                    });
                }
                series.push(
                    Series::new(test.source.as_str(), test_color(k), Mark::Bars, points).unlisted(),
                );
            }
            Chart {
                title: name.to_string(),
                x_label: "Test".to_string(),
                y_label: "Index value (-)".to_string(),
                series,
                notes,
                y_range: Some((0.0, 0.0)),
                x_categories: categories.clone(),
                ..Chart::default()
            }
        })
        .collect())
}

/// Renders the brittleness indices of all tests as SVG.
pub fn brittleness_svg(analysis: &Analysis) -> Result<String> {
    let panels = brittleness_panels(analysis)?;
    let rows = panels.len().div_ceil(PANEL_COLUMNS);
    let legend_lines = analysis.tests.len().div_ceil(LEGEND_COLUMNS);
    let legend_height = LEGEND_LINE * legend_lines as u32 + 16;
    let height = TITLE_HEIGHT + PANEL_HEIGHT * rows as u32 + legend_height;
    render_svg((WIDTH, height), |root| {
        let fail = |e| plot_error(TITLE, e);
        let body = root.titled(TITLE, ("sans-serif", 24)).map_err(fail)?;
        let (grid, legend) = body.split_vertically(PANEL_HEIGHT * rows as u32);
        let cells = grid.split_evenly((rows, PANEL_COLUMNS));
        for (panel, cell) in panels.iter().zip(&cells) {
            draw_chart(cell, panel)?;
        }
        draw_test_legend(&legend, analysis).map_err(fail)
    })
}

/// The strip that names the tests: a colour swatch and "#k source" per test.
fn draw_test_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &Analysis,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let column_width = (WIDTH as usize / LEGEND_COLUMNS) as i32;
    for (k, test) in analysis.tests.iter().enumerate() {
        let x = 20 + column_width * (k % LEGEND_COLUMNS) as i32;
        let y = 8 + LEGEND_LINE as i32 * (k / LEGEND_COLUMNS) as i32;
        area.draw(&Rectangle::new(
            [(x, y), (x + 14, y + 14)],
            test_color(k).filled(),
        ))?;
        let label = format!("#{} {}", k + 1, test.source);
        area.draw(&Text::new(label, (x + 20, y), ("sans-serif", 15)))?;
    }
    Ok(())
}
