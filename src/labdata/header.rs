//! The layout of a load-frame file: metadata block, header row, optional units row, data.

use super::columns::split_name_unit;
use super::sniff::{Cell, Separator, Sniffed, classify, is_numeric_row, sniff, split_fields};
use crate::error::{Error, Result};
use crate::units::Unit;
use std::path::Path;

/// A `key: value` line from the block above the table.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MetaLine {
    /// 1-based line number.
    pub line: usize,
    /// The key, verbatim (trimmed, trailing `:` removed).
    pub key: String,
    /// The value, verbatim (trimmed, unquoted).
    pub value: String,
}

/// Where things are in a file.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Separator, decimal mark and number of data columns.
    pub sniffed: Sniffed,
    /// Key/value lines above the table.
    pub metadata: Vec<MetaLine>,
    /// The header row (1-based line, cells), if any.
    pub header: Option<(usize, Vec<String>)>,
    /// The units row (1-based line, cells), if any.
    pub units_row: Option<(usize, Vec<String>)>,
    /// 0-based index of the first data line.
    pub data_start: usize,
}

/// Number of lines from the end of the file used for sniffing.
const SAMPLE: usize = 64;

/// Finds the layout of the file's `lines`; `path` is for messages.
pub(crate) fn layout(path: &Path, lines: &[&str]) -> Result<Layout> {
    let non_blank: Vec<usize> = (0..lines.len())
        .filter(|&i| !lines[i].trim().is_empty())
        .collect();
    let Some(&first) = non_blank.first() else {
        return Err(Error::not_a_table(path, Some(1), None, "the file is empty"));
    };
    let sample: Vec<&str> = non_blank[non_blank.len().saturating_sub(SAMPLE)..]
        .iter()
        .map(|&i| lines[i])
        .collect();
    let sniffed = sniff(&sample).ok_or_else(|| {
        Error::not_a_table(
            path,
            Some(first + 1),
            None,
            "no table of numbers found (expected rows of numbers separated by commas, semicolons, tabs or blanks)",
        )
    })?;
    let start_pos = table_start(path, lines, &non_blank, sniffed)?;
    let (header, units_row, table_top) = header_above(lines, &non_blank, sniffed, start_pos);
    let metadata = non_blank[..table_top]
        .iter()
        .map(|&i| meta_line(i + 1, lines[i], sniffed.separator))
        .collect();
    Ok(Layout {
        sniffed,
        metadata,
        header,
        units_row,
        data_start: non_blank[start_pos],
    })
}

/// Position in `non_blank` of the first data row that at least two thirds of the next three
/// continue; else an error naming the first line that breaks the table.
fn table_start(
    path: &Path,
    lines: &[&str],
    non_blank: &[usize],
    sniffed: Sniffed,
) -> Result<usize> {
    let is_data = |i: usize| is_data_row(lines[i], sniffed);
    (0..non_blank.len())
        .find(|&k| {
            let next = &non_blank[k + 1..(k + 4).min(non_blank.len())];
            is_data(non_blank[k])
                && next.iter().filter(|&&j| is_data(j)).count() * 3 >= next.len() * 2
        })
        .ok_or_else(|| match non_blank.iter().position(|&i| is_data(i)) {
            // A numeric row whose neighbours are not: name the first line that breaks the table.
            Some(k) => {
                let row = non_blank[k];
                let breaker = non_blank[k + 1..].iter().find(|&&j| !is_data(j)).unwrap_or(&row);
                Error::parse(
                    path,
                    Some(breaker + 1),
                    None,
                    format!(
                        "line {} is a row of numbers, but the rows after it do not continue a table of {} columns",
                        row + 1,
                        sniffed.columns
                    ),
                )
            }
            None => Error::parse(path, Some(non_blank[0] + 1), None, "no rows of numbers found"),
        })
}

/// A header line of names.
type HeaderRow = Option<(usize, Vec<String>)>;

/// The header (names), units row and the position in `non_blank` where the table (header
/// included) starts, above the data row at `start_pos`.
fn header_above(
    lines: &[&str],
    non_blank: &[usize],
    sniffed: Sniffed,
    start_pos: usize,
) -> (HeaderRow, HeaderRow, usize) {
    let trailing_empty = split_fields(lines[non_blank[start_pos]], sniffed.separator)
        .last()
        .is_some_and(String::is_empty);
    let cells_of = |pos: usize| -> HeaderRow {
        let i = *non_blank.get(pos)?;
        let mut cells = header_cells(lines[i], sniffed);
        // Exports often end data rows (or the header) with a stray separator.
        while cells.len() > sniffed.columns && cells.last().is_some_and(String::is_empty) {
            cells.pop();
        }
        if cells.len() + 1 == sniffed.columns && trailing_empty {
            cells.push(String::new());
        }
        (cells.len() == sniffed.columns
            && cells
                .iter()
                .any(|c| matches!(classify(c, sniffed.decimal_comma), Cell::Text)))
        .then_some((i + 1, cells))
    };
    // Stage marker lines (one text field) may sit between the header and the first block.
    let mut header_pos = start_pos.checked_sub(1);
    while let Some(p) = header_pos
        && sniffed.columns > 1
        && p > 0
        && split_fields(lines[non_blank[p]], sniffed.separator).len() == 1
    {
        header_pos = Some(p - 1);
    }
    match header_pos.and_then(cells_of) {
        Some(units)
            if is_units_row(&units.1) && start_pos >= 2 && cells_of(start_pos - 2).is_some() =>
        {
            (cells_of(start_pos - 2), Some(units), start_pos - 2)
        }
        Some(names) => (Some(names), None, start_pos - 1),
        None => (None, None, start_pos),
    }
}

/// A row of the data shape: the right number of fields, mostly numbers.
pub(crate) fn is_data_row(line: &str, s: Sniffed) -> bool {
    let cells = split_fields(line, s.separator);
    cells.len() == s.columns && is_numeric_row(&cells, s.decimal_comma)
}

/// Header cells. For blank-separated files whose plain split gives too many fields, names
/// are kept whole by splitting on tabs or runs of two or more blanks, or else by gluing a
/// `(unit)`/`[unit]` token to the name before it (`Time (s) Load (lbf)`).
fn header_cells(line: &str, s: Sniffed) -> Vec<String> {
    let cells = split_fields(line, s.separator);
    if s.separator != Separator::Whitespace || cells.len() == s.columns {
        return cells;
    }
    let wide: Vec<String> = line
        .replace('\t', "  ")
        .split("  ")
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(|c| c.trim_matches('"').to_string())
        .collect();
    if wide.len() == s.columns {
        return wide;
    }
    let mut glued: Vec<String> = Vec::new();
    for token in cells {
        match glued.last_mut() {
            Some(last) if token.starts_with(['(', '[']) => {
                last.push(' ');
                last.push_str(&token);
            }
            _ => glued.push(token),
        }
    }
    glued
}

/// A units row: every non-empty cell is a unit, bare or in parentheses/brackets.
fn is_units_row(cells: &[String]) -> bool {
    cells.iter().any(|c| !c.is_empty())
        && cells.iter().all(|c| {
            let t = c
                .trim()
                .trim_start_matches(['(', '['])
                .trim_end_matches([')', ']']);
            t.is_empty() || Unit::parse(t).is_ok()
        })
}

/// Reads one metadata line: a two-field row, `key: value`, `key = value`, optionally behind `#`.
fn meta_line(line: usize, text: &str, sep: Separator) -> MetaLine {
    let t = text.trim().trim_start_matches('#').trim();
    let fields: Vec<String> = split_fields(t, sep)
        .into_iter()
        .filter(|f| !f.is_empty())
        .collect();
    let clean = |s: &str| {
        s.trim()
            .trim_matches('"')
            .trim()
            .trim_end_matches(':')
            .trim()
            .to_string()
    };
    if fields.len() == 2 && sep != Separator::Whitespace {
        return MetaLine {
            line,
            key: clean(&fields[0]),
            value: clean(&fields[1]),
        };
    }
    let cut = [t.find('='), t.find(':')].into_iter().flatten().min();
    match cut {
        Some(at) if at > 0 => MetaLine {
            line,
            key: clean(&t[..at]),
            value: clean(&t[at + 1..]),
        },
        _ => MetaLine {
            line,
            key: format!("line {line}"),
            value: t.to_string(),
        },
    }
}

/// The unit text of a header cell or units-row cell (parentheses and brackets removed).
pub(crate) fn unit_text(cell: &str) -> Option<String> {
    let t = cell.trim();
    if t.starts_with('(') || t.starts_with('[') {
        let inner = t
            .trim_start_matches(['(', '['])
            .trim_end_matches([')', ']'])
            .trim();
        return (!inner.is_empty()).then(|| inner.to_string());
    }
    if t.is_empty() {
        return None;
    }
    Some(split_name_unit(t).1.unwrap_or_else(|| t.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lay(text: &str) -> Layout {
        let lines: Vec<&str> = text.lines().collect();
        layout(Path::new("f.csv"), &lines).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn bluehill_names_then_units_row() {
        let l = lay(
            "Results Table 1\n\"Time\",\"Extension\",\"Load\"\n\"(s)\",\"(mm)\",\"(kN)\"\n\"0\",\"0.1\",\"1\"\n\"1\",\"0.2\",\"2\"\n",
        );
        assert_eq!(
            l.header.unwrap(),
            (2, vec!["Time".into(), "Extension".into(), "Load".into()])
        );
        assert_eq!(l.units_row.unwrap().0, 3);
        assert_eq!(l.data_start, 3);
        assert_eq!(l.metadata[0].key, "line 1");
    }

    #[test]
    fn gds_two_field_block_and_key_value_lines() {
        let l = lay(
            "\"Initial Height (mm)\",\"76\"\nSpecimen: A1\n# rate = 0.1 mm/min\n\"Stage Number\",\"Time (s)\",\"Axial Force (kN)\"\n1,0,0\n1,1,0.5\n",
        );
        let keys: Vec<_> = l
            .metadata
            .iter()
            .map(|m| (m.key.as_str(), m.value.as_str()))
            .collect();
        assert_eq!(
            keys,
            vec![
                ("Initial Height (mm)", "76"),
                ("Specimen", "A1"),
                ("rate", "0.1 mm/min")
            ]
        );
        assert_eq!(l.header.unwrap().0, 4);
    }

    #[test]
    fn a_stray_trailing_separator_keeps_the_header() {
        let l = lay("a,b,c\n1,2,3,\n4,5,6,\n");
        assert_eq!(l.header.unwrap().1, vec!["a", "b", "c", ""]);
        let l = lay("a,b,c,\n1,2,3\n4,5,6\n");
        assert_eq!(l.header.unwrap().1, vec!["a", "b", "c"]);
    }

    #[test]
    fn blank_separated_header_with_units_in_parentheses() {
        let l = lay("Time (s) Load (lbf) Disp (in)\n0 0 0\n1 2 3\n");
        assert_eq!(
            l.header.unwrap().1,
            vec!["Time (s)", "Load (lbf)", "Disp (in)"]
        );
    }

    #[test]
    fn no_header_starts_at_first_line() {
        let l = lay("1 2 3\n4 5 6\n");
        assert!(l.header.is_none());
        assert_eq!(l.data_start, 0);
    }

    #[test]
    fn a_garbage_cell_does_not_move_the_table_start() {
        let l = lay("a,b\n1,2\nx,3\n4,5\n6,7\n");
        assert_eq!(l.data_start, 1);
    }
}
