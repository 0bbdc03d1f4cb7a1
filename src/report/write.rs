//! `--report DIR`: writes the figures, `summary.json`, the per-test table `tests.csv` and the
//! self-contained `report.html` into a directory.

use super::html::{Block, Page};
use super::tables::{MODULUS_NOTE, envelope_lines, test_table};
use super::{brittleness_svg, envelope_svg, mohr_svg, stress_strain_svg};
use crate::analysis::result::{Analysis, Curve};
use crate::error::{Error, Result};
use crate::units::{StressUnits, restate_pressures};
use std::path::{Path, PathBuf};

/// File names of the figures, in the order [`write_report`] writes them (all but the
/// envelope only when there are tests).
pub const FIGURE_FILES: [&str; 4] = [
    "stress_strain.svg",
    "envelope.svg",
    "mohr.svg",
    "brittleness.svg",
];

/// File name of the JSON summary (the [`Analysis`], pretty-printed, SI units).
pub const SUMMARY_FILE: &str = "summary.json";
/// File name of the per-test table (CSV, stresses in the report's unit).
pub const TABLE_FILE: &str = "tests.csv";
/// File name of the self-contained HTML report.
pub const HTML_FILE: &str = "report.html";

/// Creates `dir` (and its parents), writes the SVG figures, `summary.json`, `tests.csv` and
/// `report.html`, and returns the paths written. Any figure that cannot be drawn stops the
/// report with its error; nothing is written before all figures have been rendered. A
/// failure table without curves (`triax fit`) gets the envelope figure only.
pub fn write_report(
    dir: &Path,
    curves: &[Curve],
    analysis: &Analysis,
    units: StressUnits,
) -> Result<Vec<PathBuf>> {
    let mut figures = Vec::new();
    if !curves.is_empty() {
        figures.push((FIGURE_FILES[0], stress_strain_svg(curves, units)?));
    }
    figures.push((FIGURE_FILES[1], envelope_svg(analysis, units)?));
    if !analysis.tests.is_empty() {
        figures.push((FIGURE_FILES[2], mohr_svg(analysis, units)?));
        figures.push((FIGURE_FILES[3], brittleness_svg(analysis)?));
    }
    let summary = serde_json::to_string_pretty(analysis)
        .map_err(|e| Error::analysis("summary.json", e.to_string()))?;
    let page = analysis_page(analysis, units, &figures).render();
    let table = test_table(analysis, units).csv();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    figures
        .iter()
        .map(|(name, svg)| (*name, svg.clone()))
        .chain([
            (SUMMARY_FILE, summary + "\n"),
            (TABLE_FILE, table),
            (HTML_FILE, page),
        ])
        .map(|(name, text)| {
            let path = dir.join(name);
            crate::atomic::write_atomically(&path, text)?;
            Ok(path)
        })
        .collect()
}

/// The HTML page of an analysis: inputs, the results table, envelopes, warnings, figures
/// and each test's provenance.
fn analysis_page(analysis: &Analysis, units: StressUnits, figures: &[(&str, String)]) -> Page {
    let mut blocks = Vec::new();
    if !analysis.tests.is_empty() {
        blocks.push(Block::Heading("Results".into()));
        blocks.push(Block::Table(test_table(analysis, units)));
        blocks.push(Block::Text(MODULUS_NOTE.into()));
    }
    blocks.push(Block::Heading("Failure envelopes".into()));
    blocks.push(Block::List(envelope_lines(&analysis.envelope, units)));
    let warnings: Vec<String> = analysis
        .tests
        .iter()
        .flat_map(|t| {
            t.warnings
                .iter()
                .map(move |w| format!("{}: {}", t.source, restate_pressures(w, units.unit())))
        })
        .collect();
    if !warnings.is_empty() {
        blocks.push(Block::Heading("Warnings".into()));
        blocks.push(Block::List(warnings));
    }
    blocks.push(Block::Heading("Figures".into()));
    blocks.extend(figures.iter().map(|(name, svg)| Block::Figure {
        caption: (*name).into(),
        svg: svg.clone(),
    }));
    blocks.push(Block::Heading("Inputs and provenance".into()));
    if analysis.tests.is_empty() {
        let points = analysis.envelope.points.iter().map(|p| p.source.clone());
        blocks.push(Block::List(points.collect()));
    }
    blocks.extend(analysis.tests.iter().map(|t| {
        Block::Details {
            summary: t.source.clone(),
            lines: t
                .channels
                .iter()
                .map(|c| {
                    format!(
                        "column `{}` -> {} [{}] ({})",
                        c.column, c.channel, c.unit, c.reason
                    )
                })
                .chain(t.corrections.iter().cloned())
                .collect(),
        }
    }));
    let title = match analysis.tests.len() {
        0 => format!(
            "Failure envelope of {} points",
            analysis.envelope.points.len()
        ),
        n => format!("Triaxial analysis of {n} tests"),
    };
    Page { title, blocks }
}
