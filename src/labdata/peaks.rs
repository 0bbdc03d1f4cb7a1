//! Peak tables for `triax fit`: one failure point per row, columns (sigma3, sigma1) or
//! (confining, peak deviator), total or effective, units in the header, optional pore
//! pressure. Column names are the record importer's vocabulary (`labdata::columns`).

use super::columns::{channel_for, normalise_name, split_name_unit};
use super::header::{Layout, layout, unit_text};
use super::sniff::{classify, split_fields};
use super::{decode, table};
use crate::analysis::result::FailurePoint;
use crate::error::{Error, Result};
use crate::record::Channel;
use crate::units::{Dimension, Unit};
use std::path::Path;

/// What a peak-table column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Sigma3,
    Sigma1,
    Deviator,
    Pore,
}

/// Markers of an effective stress around a column name (`sigma3_eff`, `effective sigma1`).
const EFFECTIVE: &[&str] = &["effective", "eff"];
/// Qualifiers of the failure point around a column name (`peak_deviatoric_stress`, `qmax`).
const AT_PEAK: &[&str] = &["atpeak", "atfailure", "peak", "max", "failure"];

/// A column's role and whether it names an effective stress, in the record importer's
/// vocabulary ([`channel_for`]: `sigma3`, `confining pressure`, `deviatoric stress`, `u`...)
/// with the peak qualifiers and effective markers of [`AT_PEAK`] and [`EFFECTIVE`] around it.
fn role(name: &str) -> Option<(Role, bool)> {
    let key = normalise_name(name);
    let (key, effective) = strip_affix(&key, EFFECTIVE).map_or((key.clone(), false), |k| (k, true));
    let bare = strip_affix(&key, AT_PEAK);
    let role = [Some(key), bare]
        .into_iter()
        .flatten()
        .find_map(|k| match channel_for(&k)?.0 {
            Channel::ConfiningPressure => Some(Role::Sigma3),
            Channel::AxialStress => Some(Role::Sigma1),
            Channel::DeviatorStress => Some(Role::Deviator),
            Channel::PorePressure => Some(Role::Pore),
            _ => None,
        })?;
    Some((role, effective))
}

/// `key` without the first of `affixes` it starts or ends with (if anything is left).
fn strip_affix(key: &str, affixes: &[&str]) -> Option<String> {
    affixes.iter().find_map(|a| {
        key.strip_prefix(a)
            .or_else(|| key.strip_suffix(a))
            .filter(|rest| !rest.is_empty())
            .map(str::to_string)
    })
}

/// Column names (normalised) that hold a sample's name, put into its point's `source`.
const SAMPLE_ID: &[&str] = &[
    "id",
    "sample",
    "sampleid",
    "specimen",
    "specimenid",
    "test",
    "testid",
    "name",
];

/// Reads a peak table. With a pore-pressure column the points are effective stresses
/// (sigma' = sigma - u), which each point's `source` states; a sample-id column (`id`,
/// `sample`, `specimen`, `test`, `name`) names each point. `default_unit` is the pressure
/// unit of stress columns whose header gives none (`triax fit --unit`).
pub fn read_failure_table(path: &Path, default_unit: Option<Unit>) -> Result<Vec<FailurePoint>> {
    let bytes = decode::read_text_file(path)?;
    parse_failure_table(path, &bytes, default_unit)
}

/// Reads a peak table from a file's bytes (see [`read_failure_table`]); `path` names the file
/// in messages and in each point's source.
pub fn parse_failure_table(
    path: &Path,
    bytes: &[u8],
    default_unit: Option<Unit>,
) -> Result<Vec<FailurePoint>> {
    let decoded = decode::decode(path, bytes)?;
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
        default_unit,
    };
    let id_column = labels
        .iter()
        .position(|l| SAMPLE_ID.contains(&normalise_name(&split_name_unit(l).0).as_str()));
    let plan = table.plan()?;
    let data = table::read_table(path, &lines, &layout)?;
    (0..data.lines.len())
        .map(|row| {
            let sigma3 = table.value(&data, plan.sigma3, row)?;
            let major = table.value(&data, plan.major, row)?;
            let u = plan.pore.map_or(Ok(0.0), |p| table.value(&data, p, row))?;
            let sigma1 = if plan.major_is_deviator {
                sigma3 + major
            } else {
                major
            };
            let line = data.lines[row];
            let id = id_column.map_or(String::new(), |i| {
                let fields = split_fields(lines[line - 1], layout.sniffed.separator);
                fields
                    .get(i)
                    .map_or(String::new(), |f| format!(" {}", f.trim()))
            });
            Ok(FailurePoint {
                source: format!("{}:{line}{id}{}", path.display(), plan.note),
                sigma3_pa: sigma3 - u,
                sigma1_pa: sigma1 - u,
            })
        })
        .collect()
}

/// The columns a peak table is read from, each with its unit, and how they give the
/// effective stresses.
struct Plan {
    sigma3: (usize, Unit),
    major: (usize, Unit),
    /// The major column is the peak deviator: sigma1 = sigma3 + q.
    major_is_deviator: bool,
    /// Pore pressure subtracted from both total stresses.
    pore: Option<(usize, Unit)>,
    /// What the stresses are, appended to each point's `source`.
    note: String,
}

/// A peak table's file, layout and header, for finding columns and reading cells.
struct PeakTable<'a> {
    path: &'a Path,
    lines: &'a [&'a str],
    layout: &'a Layout,
    header_line: usize,
    labels: &'a [String],
    default_unit: Option<Unit>,
}

impl PeakTable<'_> {
    /// Chooses the columns: effective sigma3 and sigma1 (or the peak deviator) where the
    /// table names effective stresses, else total ones, less the pore pressure where a
    /// column gives it; an error listing the columns when neither pair is there.
    fn plan(&self) -> Result<Plan> {
        let labels = self.labels;
        let find = |wanted: Role, effective: bool| {
            labels
                .iter()
                .position(|l| role(&split_name_unit(l).0) == Some((wanted, effective)))
        };
        let major = |effective: bool| {
            let deviator = find(Role::Deviator, effective).or(find(Role::Deviator, !effective));
            find(Role::Sigma1, effective)
                .map(|i| (i, false))
                .or(deviator.map(|i| (i, true)))
        };
        if let (Some(s3), Some((m, is_deviator))) = (find(Role::Sigma3, true), major(true)) {
            return Ok(Plan {
                sigma3: self.unit(s3)?,
                major: self.unit(m)?,
                major_is_deviator: is_deviator,
                pore: None,
                note: format!(
                    " (effective stresses, from the columns `{}` and `{}`)",
                    labels[s3], labels[m]
                ),
            });
        }
        let (Some(s3), Some((m, is_deviator))) = (find(Role::Sigma3, false), major(false)) else {
            return Err(Error::parse(
                self.path,
                Some(self.header_line),
                None,
                format!(
                    "a peak table needs a sigma3 (or confining) column and a sigma1 (or peak deviator) column, total or effective; columns found: {}",
                    labels.join(", ")
                ),
            ));
        };
        let pore = find(Role::Pore, false);
        Ok(Plan {
            sigma3: self.unit(s3)?,
            major: self.unit(m)?,
            major_is_deviator: is_deviator,
            pore: pore.map(|u| self.unit(u)).transpose()?,
            note: pore.map_or(String::new(), |u| {
                format!(
                    " (effective stresses: sigma' = sigma - u, u from the column `{}`)",
                    labels[u]
                )
            }),
        })
    }

    /// Column `i` with its pressure unit (from the units row or the header cell); an error
    /// if it has none or a unit that is not a pressure.
    fn unit(&self, i: usize) -> Result<(usize, Unit)> {
        let labels = self.labels;
        let unit_cell = self
            .layout
            .units_row
            .as_ref()
            .and_then(|(_, cells)| cells.get(i).and_then(|c| unit_text(c)));
        let Some(text) = unit_cell.or_else(|| split_name_unit(&labels[i]).1) else {
            return self.default_unit.map(|u| (i, u)).ok_or_else(|| {
                Error::parse(
                    self.path,
                    Some(self.header_line),
                    Some(i + 1),
                    format!(
                        "column `{}` has no unit: write it in the header, e.g. `{} (MPa)`, or pass `--unit MPa`",
                        labels[i], labels[i]
                    ),
                )
            });
        };
        let unit = Unit::parse_as(&text, Dimension::Pressure).map_err(|e| {
            Error::parse(
                self.path,
                Some(self.header_line),
                Some(i + 1),
                format!("column `{}`: {e}", labels[i]),
            )
        })?;
        Ok((i, unit))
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
