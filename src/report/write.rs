//! `--report DIR`: writes the four figures and `summary.json` into a directory.

use super::{brittleness_svg, envelope_svg, mohr_svg, stress_strain_svg};
use crate::analysis::result::{Analysis, Curve};
use crate::error::{Error, Result};
use crate::units::StressUnits;
use std::path::{Path, PathBuf};

/// File names of the figures, in the order [`write_report`] writes them.
pub const FIGURE_FILES: [&str; 4] = [
    "stress_strain.svg",
    "envelope.svg",
    "mohr.svg",
    "brittleness.svg",
];

/// File name of the JSON summary (the [`Analysis`], pretty-printed, SI units).
pub const SUMMARY_FILE: &str = "summary.json";

/// Creates `dir` (and its parents), writes the four SVG figures and `summary.json`, and
/// returns the paths written. Any figure that cannot be drawn stops the report with its error;
/// nothing is written before all figures have been rendered.
pub fn write_report(
    dir: &Path,
    curves: &[Curve],
    analysis: &Analysis,
    units: StressUnits,
) -> Result<Vec<PathBuf>> {
    let figures = [
        stress_strain_svg(curves, units)?,
        envelope_svg(analysis, units)?,
        mohr_svg(analysis, units)?,
        brittleness_svg(analysis)?,
    ];
    let summary = serde_json::to_string_pretty(analysis)
        .map_err(|e| Error::analysis("summary.json", e.to_string()))?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let contents = figures.into_iter().chain(std::iter::once(summary + "\n"));
    let names = FIGURE_FILES
        .into_iter()
        .chain(std::iter::once(SUMMARY_FILE));
    names
        .zip(contents)
        .map(|(name, text)| {
            let path = dir.join(name);
            crate::atomic::write_atomically(&path, text)?;
            Ok(path)
        })
        .collect()
}
