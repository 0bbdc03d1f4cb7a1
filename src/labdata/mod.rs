//! Import of load-frame exports (CSV/TSV/whitespace text) into canonical [`crate::record::Record`]s.
//!
//! The text is decoded ([`decode`]: BOM, Latin-1 fallback), sniffed (separator, decimal
//! comma), laid out (metadata block, header, units row, data) and the data block handed to
//! polars. Columns are matched to channels by alias or `--map`, converted to SI, checked
//! (missing cells, garbage, constant columns, duplicates), sign-normalised and completed with
//! derived deviator stress and axial strain. See `docs/import.md`.

mod assign;
mod columns;
mod decode;
mod derive;
mod header;
mod metadata;
mod options;
mod peaks;
mod sidecar;
mod signs;
mod sniff;
pub mod synth;
mod table;

pub use options::{ColumnRef, ImportOptions};
pub use peaks::{parse_failure_table, read_failure_table};

use crate::error::{Error, Result};
use crate::record::{Channel, ChannelSource, Record};
use crate::units::{Dimension, show};
use assign::Assigned;
use sniff::{Cell, classify, split_fields};
use std::path::Path;

/// File extensions imported from a directory.
const DATA_EXTENSIONS: [&str; 4] = ["csv", "tsv", "txt", "dat"];

/// The records of a file or folder, and the folder's files that hold no table.
#[derive(Debug, Clone, Default)]
pub struct Imported {
    /// One record per imported file, in natural name order.
    pub records: Vec<Record>,
    /// Why each skipped file is not a table (`path:line: message`).
    pub skipped: Vec<String>,
}

/// Imports a file, or every `.csv/.tsv/.txt/.dat` file of a directory in natural name order
/// (`300psi` before `1000psi`; READMEs skipped), one record per file. In a directory a file
/// that holds no table (empty, binary, prose) is skipped and listed; any other error in any
/// file is an error.
pub fn import_path(path: &Path, opts: &ImportOptions) -> Result<Imported> {
    if !path.is_dir() {
        return Ok(Imported {
            records: vec![import_file(path, opts)?],
            skipped: Vec::new(),
        });
    }
    let mut files: Vec<_> = std::fs::read_dir(path)
        .map_err(|e| Error::io(path, e))?
        .map(|entry| entry.map(|e| e.path()).map_err(|e| Error::io(path, e)))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .filter(|p| p.is_file() && is_data_file(p))
        .collect();
    files.sort_by_cached_key(|p| natural_key(&p.to_string_lossy()));
    let mut imported = Imported::default();
    for file in &files {
        match import_file(file, opts) {
            Ok(record) => imported.records.push(record),
            Err(e @ Error::NotATable { .. }) => imported.skipped.push(e.to_string()),
            Err(e) => return Err(e),
        }
    }
    if imported.records.is_empty() {
        let why = if files.is_empty() {
            "directory holds no .csv/.tsv/.txt/.dat files".to_string()
        } else {
            format!(
                "no file in the directory holds a table: {}",
                imported.skipped.join("; ")
            )
        };
        return Err(Error::parse(path, Some(1), None, why));
    }
    Ok(imported)
}

/// A sort key that orders runs of digits by their value: `a2` < `a10`.
fn natural_key(name: &str) -> Vec<(String, u128)> {
    let mut key = Vec::new();
    let mut chars = name.chars().peekable();
    while chars.peek().is_some() {
        let text: String = std::iter::from_fn(|| chars.next_if(|c| !c.is_ascii_digit())).collect();
        let digits: String = std::iter::from_fn(|| chars.next_if(char::is_ascii_digit)).collect();
        let value = if digits.is_empty() {
            0
        } else {
            digits.parse().unwrap_or(u128::MAX)
        };
        key.push((text, value));
    }
    key
}

fn is_data_file(path: &Path) -> bool {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let ext_ok = path
        .extension()
        .is_some_and(|e| DATA_EXTENSIONS.contains(&e.to_string_lossy().to_lowercase().as_str()));
    ext_ok && !name.starts_with("readme")
}

/// Imports one file, reading its sidecar `<file>.toml` if present (`opts` win over it).
pub fn import_file(path: &Path, opts: &ImportOptions) -> Result<Record> {
    let bytes = decode::read_text_file(path)?;
    let merged = match sidecar::read_sidecar(path)? {
        Some(side) => ImportOptions {
            map: opts.map.iter().cloned().chain(side.map).collect(),
            units: opts.units.iter().cloned().chain(side.units).collect(),
            diameter_m: opts.diameter_m.or(side.diameter_m),
            height_m: opts.height_m.or(side.height_m),
            confining_pa: opts.confining_pa.or(side.confining_pa),
        },
        None => opts.clone(),
    };
    import_bytes(path, &bytes, &merged)
}

/// Imports a file's bytes; `path` names the file in messages and in `Record.source`.
pub fn import_bytes(path: &Path, bytes: &[u8], opts: &ImportOptions) -> Result<Record> {
    let decoded = decode::decode(path, bytes)?;
    let lines = decode::lines(&decoded.text);
    let layout = header::layout(path, &lines)?;
    let mut record = record_header(path, &layout, opts)?;
    record.warnings.extend(decoded.note);
    let assigned = assign::assign(path, &layout, opts, &mut record.warnings)?;
    let table = table::read_table(path, &lines, &layout)?;
    let mut columns = table.columns;
    let keep = complete_rows(
        path,
        &lines,
        &layout,
        &assigned,
        &table.lines,
        &mut columns,
        &mut record.warnings,
    )?;
    fill_channels(&mut record, &assigned, columns, table.marker_stages, &keep);
    record.confining_pressure_given = opts.confining_pa.is_some();
    given_confinement_warning(&mut record);
    if record.is_empty() {
        return Err(Error::parse(
            path,
            Some(layout.data_start + 1),
            None,
            "no complete data rows",
        ));
    }
    let kept_lines: Vec<usize> = table
        .lines
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(l, _)| *l)
        .collect();
    quality_warnings(&mut record, &assigned, &kept_lines);
    signs::normalise(&mut record);
    let header_line = layout
        .header
        .as_ref()
        .map_or(layout.data_start + 1, |h| h.0);
    let labels = assign::labels(&layout).join(", ");
    derive::derive(&mut record, path, header_line, &labels)?;
    Ok(record)
}

/// A record with the file's source, table convention, specimen, confinement and metadata
/// (flags win over the file's metadata block), and no channels yet.
fn record_header(path: &Path, layout: &header::Layout, opts: &ImportOptions) -> Result<Record> {
    let meta = metadata::interpret(path, &layout.metadata, layout.sniffed.decimal_comma)?;
    let mut record = Record {
        source: path.display().to_string(),
        ..Record::default()
    };
    record.conventions.push(format!(
        "table read as {}-separated with a decimal {}",
        layout.sniffed.separator.describe(),
        if layout.sniffed.decimal_comma {
            "comma"
        } else {
            "point"
        }
    ));
    record.specimen.diameter_m = opts.diameter_m.or(meta.diameter_m);
    record.specimen.height_m = opts.height_m.or(meta.height_m);
    record.specimen.membrane_thickness_m = meta.membrane_m;
    record.confining_pressure_pa = opts.confining_pa.or(meta.confining_pa);
    record.metadata = layout
        .metadata
        .iter()
        .map(|m| (m.key.clone(), m.value.clone()))
        .collect();
    Ok(record)
}

/// Moves the kept rows of each assigned column into `record` in SI, with its provenance, and
/// the stage numbers from marker lines unless a column already gave the stage. Each column is
/// converted in place and freed as it goes, so the table and the record are not both held.
fn fill_channels(
    record: &mut Record,
    assigned: &[Assigned],
    mut columns: Vec<Vec<f64>>,
    marker_stages: Option<Vec<f64>>,
    keep: &[bool],
) {
    for a in assigned {
        let factor = a.unit.map_or(1.0, |u| u.factor);
        let mut values = std::mem::take(&mut columns[a.index]);
        let mut row = 0;
        values.retain(|_| {
            row += 1;
            keep[row - 1]
        });
        values.iter_mut().for_each(|v| *v *= factor);
        values.shrink_to_fit();
        record.channels.insert(a.channel, values);
        record.provenance.push(ChannelSource {
            channel: a.channel,
            column: a.label.clone(),
            unit: a.unit.map_or(String::new(), |u| u.symbol.to_string()),
            reason: a.reason.clone(),
        });
    }
    if let Some(stages) = marker_stages
        && !record.channels.contains_key(&Channel::Stage)
    {
        let stages = stages
            .into_iter()
            .zip(keep)
            .filter(|(_, k)| **k)
            .map(|(s, _)| s)
            .collect();
        record.channels.insert(Channel::Stage, stages);
        record.provenance.push(ChannelSource {
            channel: Channel::Stage,
            column: "stage markers".into(),
            unit: String::new(),
            reason: "marker lines (a repeated header or a text line) separate the blocks; numbered from 1".into(),
        });
    }
}

/// Marks rows whose mapped cells are all numbers. A blank or NaN cell drops the row (with a
/// warning listing the lines); any other text is an error naming line and column.
fn complete_rows(
    path: &Path,
    lines: &[&str],
    layout: &header::Layout,
    assigned: &[Assigned],
    row_lines: &[usize],
    columns: &mut [Vec<f64>],
    warnings: &mut Vec<String>,
) -> Result<Vec<bool>> {
    let mut keep = vec![true; row_lines.len()];
    let s = layout.sniffed;
    for a in assigned {
        for (row, &line) in row_lines.iter().enumerate() {
            if columns[a.index][row].is_finite() {
                continue;
            }
            let fields = split_fields(lines[line - 1], s.separator);
            let cell = fields.get(a.index).map_or("", String::as_str);
            match classify(cell, s.decimal_comma) {
                Cell::Missing => keep[row] = false,
                Cell::Number(v) => columns[a.index][row] = v,
                Cell::Text => {
                    return Err(Error::parse(
                        path,
                        Some(line),
                        Some(a.index + 1),
                        format!("column `{}`: `{cell}` is not a number", a.label),
                    ));
                }
            }
        }
    }
    let dropped: Vec<String> = row_lines
        .iter()
        .zip(&keep)
        .filter(|(_, k)| !**k)
        .map(|(l, _)| l.to_string())
        .collect();
    if !dropped.is_empty() {
        let shown = dropped
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        let more = if dropped.len() > 20 {
            format!(" and {} more", dropped.len() - 20)
        } else {
            String::new()
        };
        warnings.push(format!(
            "dropped {} rows with a blank or NaN cell in an imported column, at lines {shown}{more}",
            dropped.len()
        ));
    }
    Ok(keep)
}

/// Warns when a given confining pressure differs by more than 1 % from the median of the
/// recorded confining-pressure channel, which it replaces as the test's sigma3.
fn given_confinement_warning(record: &mut Record) {
    let (Some(given), Some(channel)) = (
        record
            .confining_pressure_pa
            .filter(|_| record.confining_pressure_given),
        record.channel(Channel::ConfiningPressure),
    ) else {
        return;
    };
    let recorded = crate::analysis::stats::median(channel);
    if (given - recorded).abs() > 0.01 * given.abs().max(recorded.abs()) {
        let column = record
            .provenance
            .iter()
            .find(|s| s.channel == Channel::ConfiningPressure)
            .map_or("confining pressure".to_string(), |s| {
                format!("`{}`", s.column)
            });
        record.warnings.push(format!(
            "the given confining pressure {} is used as sigma3; column {column} records {} (median)",
            show(given, Dimension::Pressure),
            show(recorded, Dimension::Pressure)
        ));
    }
}

/// Warns about constant columns and consecutive duplicated rows (kept).
fn quality_warnings(record: &mut Record, assigned: &[Assigned], lines: &[usize]) {
    const MAY_BE_CONSTANT: [Channel; 3] = [
        Channel::Stage,
        Channel::ConfiningPressure,
        Channel::PorePressure,
    ];
    for a in assigned {
        let v = &record.channels[&a.channel];
        if v.len() > 1 && !MAY_BE_CONSTANT.contains(&a.channel) && v.iter().all(|x| *x == v[0]) {
            record.warnings.push(format!(
                "column `{}` ({}) is constant ({} {})",
                a.label,
                a.channel,
                v[0],
                a.channel.dimension().map_or("", |d| d.si_symbol())
            ));
        }
    }
    let channels: Vec<&Vec<f64>> = record.channels.values().collect();
    let duplicates: Vec<usize> = (1..record.len())
        .filter(|&r| channels.iter().all(|c| c[r] == c[r - 1]))
        .collect();
    if let Some(&first) = duplicates.first() {
        record.warnings.push(format!(
            "{} duplicated rows (identical to the row before), kept; the first at line {}",
            duplicates.len(),
            lines[first]
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::natural_key;

    #[test]
    fn natural_order_sorts_numbers_by_value() {
        let mut names = [
            "h_1000psi.txt",
            "h_300psi.txt",
            "h_700psi.txt",
            "h_500psi.txt",
            "h.txt",
        ];
        names.sort_by_key(|n| natural_key(n));
        assert_eq!(
            names,
            [
                "h.txt",
                "h_300psi.txt",
                "h_500psi.txt",
                "h_700psi.txt",
                "h_1000psi.txt"
            ]
        );
    }
}
