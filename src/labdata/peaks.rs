//! Peak tables for `triax fit`: one failure point per row, columns (sigma3, sigma1) or
//! (confining, peak deviator), units in the header, optional pore pressure.

use super::columns::{normalise_name, split_name_unit};
use super::header::{Layout, layout, unit_text};
use super::sniff::{classify, split_fields};
use super::{decode, table};
use crate::analysis::result::FailurePoint;
use crate::error::{Error, Result};
use crate::units::{Dimension, Unit};
use std::path::Path;

const SIGMA3: &[&str] = &[
    "sigma3",
    "s3",
    "sig3",
    "confining",
    "confiningpressure",
    "pc",
    "cellpressure",
    "confiningstress",
];
const SIGMA1: &[&str] = &[
    "sigma1",
    "s1",
    "sig1",
    "peakaxialstress",
    "axialstress",
    "sigma1peak",
    "s1peak",
];
const DEVIATOR: &[&str] = &[
    "qpeak",
    "peakq",
    "peakdeviator",
    "peakdeviatorstress",
    "q",
    "deviator",
    "deviatorstress",
    "sigd",
    "qmax",
];
const PORE: &[&str] = &["u", "porepressure", "pp", "pwp", "porewaterpressure"];

/// Reads a peak table. With a pore-pressure column the points are effective stresses
/// (sigma' = sigma - u), which each point's `source` states.
pub fn read_failure_table(path: &Path) -> Result<Vec<FailurePoint>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let decoded = decode::decode(&bytes);
    let lines = decode::lines(&decoded.text);
    let layout = layout(path, &lines)?;
    let Some((header_line, labels)) = layout.header.clone() else {
        return Err(Error::parse(
            path,
            Some(1),
            None,
            "a peak table needs a header naming sigma3 and sigma1 (or confining and peak deviator) with units",
        ));
    };
    let table = PeakTable {
        path,
        lines: &lines,
        layout: &layout,
        header_line,
        labels: &labels,
    };
    let sigma3 = table.column(SIGMA3)?;
    let sigma1 = table.column(SIGMA1)?;
    let deviator = if sigma1.is_none() {
        table.column(DEVIATOR)?
    } else {
        None
    };
    let pore = table.column(PORE)?;
    let (Some(s3), Some((major, is_deviator))) = (
        sigma3,
        sigma1.map(|c| (c, false)).or(deviator.map(|c| (c, true))),
    ) else {
        return Err(Error::parse(
            path,
            Some(header_line),
            None,
            format!(
                "a peak table needs a sigma3 (or confining) column and a sigma1 (or peak deviator) column; columns found: {}",
                labels.join(", ")
            ),
        ));
    };
    let data = table::read_table(path, &lines, &layout)?;
    let note = if pore.is_some() {
        " (effective stresses: sigma' = sigma - u)"
    } else {
        ""
    };
    (0..data.lines.len())
        .map(|row| {
            let sigma3 = table.value(&data, s3, row)?;
            let major = table.value(&data, major, row)?;
            let u = pore.map_or(Ok(0.0), |p| table.value(&data, p, row))?;
            let sigma1 = if is_deviator { sigma3 + major } else { major };
            Ok(FailurePoint {
                source: format!("{}:{}{note}", path.display(), data.lines[row]),
                sigma3_pa: sigma3 - u,
                sigma1_pa: sigma1 - u,
            })
        })
        .collect()
}

/// A peak table's file, layout and header, for finding columns and reading cells.
struct PeakTable<'a> {
    path: &'a Path,
    lines: &'a [&'a str],
    layout: &'a Layout,
    header_line: usize,
    labels: &'a [String],
}

impl PeakTable<'_> {
    /// The first column named by one of `names`, with its pressure unit (from the units row
    /// or the header cell); an error if it has none or a unit that is not a pressure.
    fn column(&self, names: &[&str]) -> Result<Option<(usize, Unit)>> {
        let labels = self.labels;
        let Some(i) = labels
            .iter()
            .position(|l| names.contains(&normalise_name(&split_name_unit(l).0).as_str()))
        else {
            return Ok(None);
        };
        let unit_cell = self
            .layout
            .units_row
            .as_ref()
            .and_then(|(_, cells)| cells.get(i).and_then(|c| unit_text(c)));
        let text = unit_cell
            .or_else(|| split_name_unit(&labels[i]).1)
            .ok_or_else(|| {
                Error::parse(
                    self.path,
                    Some(self.header_line),
                    Some(i + 1),
                    format!(
                        "column `{}` has no unit, e.g. `{} (MPa)`",
                        labels[i], labels[i]
                    ),
                )
            })?;
        let unit = Unit::parse_as(&text, Dimension::Pressure).map_err(|e| {
            Error::parse(
                self.path,
                Some(self.header_line),
                Some(i + 1),
                format!("column `{}`: {e}", labels[i]),
            )
        })?;
        Ok(Some((i, unit)))
    }

    /// The value of column `i` at data row `row` in SI; an error naming line and column
    /// where the cell is not a number.
    fn value(&self, data: &table::Table, (i, unit): (usize, Unit), row: usize) -> Result<f64> {
        let v = data.columns[i][row];
        if v.is_finite() {
            return Ok(unit.to_si(v));
        }
        let line = data.lines[row];
        let fields = split_fields(self.lines[line - 1], self.layout.sniffed.separator);
        let cell = fields.get(i).map_or("", String::as_str);
        match classify(cell, self.layout.sniffed.decimal_comma) {
            super::sniff::Cell::Number(v) => Ok(unit.to_si(v)),
            _ => Err(Error::parse(
                self.path,
                Some(line),
                Some(i + 1),
                format!("column `{}`: `{cell}` is not a number", self.labels[i]),
            )),
        }
    }
}
