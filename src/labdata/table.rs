//! The numeric table: the data block is normalised on the text (blank lines, stage marker
//! lines, runs of blanks) and then parsed by polars. This is the only polars code in triax.

use super::header::Layout;
use super::sniff::{Separator, Sniffed, split_fields};
use crate::error::{Error, Result};
use polars::prelude::{
    CsvParseOptions, CsvReadOptions, DataType, Field, PlSmallStr, Schema, SerReader,
};
use std::io::Cursor;
use std::path::Path;
use std::sync::Arc;

/// The parsed data block.
#[derive(Debug, Clone)]
pub(crate) struct Table {
    /// One vector per source column; NaN where a cell was blank, a missing marker or unparsable.
    pub columns: Vec<Vec<f64>>,
    /// The 1-based file line of each row.
    pub lines: Vec<usize>,
    /// Stage numbers from marker lines (a repeated header or a one-field text line such as
    /// `--- Stage 2 ---` between blocks), when the data block has any.
    pub marker_stages: Option<Vec<f64>>,
}

/// Data rows handed to the parser at a time, so the normalised text held at once stays a few
/// megabytes whatever the file's size.
const CHUNK_ROWS: usize = 1 << 16;

/// Parses the data block of `lines` described by `layout`.
pub(crate) fn read_table(path: &Path, lines: &[&str], layout: &Layout) -> Result<Table> {
    let s = layout.sniffed;
    let header_text = layout.header.as_ref().map(|(l, _)| lines[l - 1].trim());
    let units_text = layout.units_row.as_ref().map(|(l, _)| lines[l - 1].trim());
    let mut rows = Vec::new();
    let mut stages = Vec::new();
    let (mut stage, mut markers) = (1.0, 0usize);
    for (i, line) in lines.iter().enumerate().skip(layout.data_start) {
        let t = line.trim();
        if t.is_empty() || Some(t) == units_text {
            continue;
        }
        if Some(t) == header_text || is_marker(t, s.separator, s.columns) {
            stage += 1.0;
            markers += 1;
            continue;
        }
        rows.push(i + 1);
        stages.push(stage);
    }
    let mut columns = vec![Vec::with_capacity(rows.len()); s.columns];
    for chunk in rows.chunks(CHUNK_ROWS) {
        let parsed = parse_rows(lines, chunk, s)
            .map_err(|message| locate_error(path, lines, chunk, layout, message))?;
        if parsed.iter().any(|c| c.len() != chunk.len()) {
            return Err(rows_lost(path, lines, chunk, s, &parsed));
        }
        for (column, values) in columns.iter_mut().zip(parsed) {
            column.extend(values);
        }
    }
    Ok(Table {
        columns,
        lines: rows,
        marker_stages: (markers > 0).then_some(stages),
    })
}

/// Parses the data rows at the 1-based line numbers `rows`: their text is normalised into one
/// block the parser reads (whitespace runs to tabs; with a decimal comma, comma-separated
/// fields to semicolons).
fn parse_rows(
    lines: &[&str],
    rows: &[usize],
    s: Sniffed,
) -> std::result::Result<Vec<Vec<f64>>, String> {
    let rewrite_comma = s.separator == Separator::Char(b',') && s.decimal_comma;
    let separator = match s.separator {
        Separator::Whitespace => b'\t',
        Separator::Char(_) if rewrite_comma => b';',
        Separator::Char(c) => c,
    };
    let mut block = String::with_capacity(rows.iter().map(|&l| lines[l - 1].len() + 1).sum());
    for &row in rows {
        let line = lines[row - 1];
        match s.separator {
            Separator::Whitespace => {
                for (k, token) in line.split_whitespace().enumerate() {
                    if k > 0 {
                        block.push('\t');
                    }
                    block.push_str(token);
                }
            }
            _ if rewrite_comma => block.push_str(&split_fields(line.trim(), s.separator).join(";")),
            _ => block.push_str(line),
        }
        block.push('\n');
    }
    parse_block(
        block.into_bytes(),
        separator,
        s.decimal_comma && !rewrite_comma,
        s.columns,
    )
}

/// A stage marker: a line that starts with text (not a number or a blank cell) and does not
/// have the table's number of fields, e.g. `--- Stage 2 ---` or `[Shear]`.
fn is_marker(line: &str, sep: Separator, columns: usize) -> bool {
    let body = line.trim_start_matches('"');
    let mut chars = body.chars();
    let starts_with_text = match (chars.next(), chars.next()) {
        (Some(c), _) if c.is_alphabetic() => true,
        (Some('-' | '+' | '.'), Some(d)) => !(d.is_ascii_digit() || d == '.'),
        (Some(c), _) => "=[*#<".contains(c),
        (None, _) => false,
    };
    columns > 1 && starts_with_text && split_fields(line, sep).len() != columns
}

/// Runs polars over the normalised block: every column Float64, unparsable cells null.
fn parse_block(
    block: Vec<u8>,
    separator: u8,
    decimal_comma: bool,
    n: usize,
) -> std::result::Result<Vec<Vec<f64>>, String> {
    if block.is_empty() {
        return Ok(vec![Vec::new(); n]);
    }
    let schema: Schema = (0..n)
        .map(|i| Field::new(PlSmallStr::from(format!("c{i}")), DataType::Float64))
        .collect();
    let parse = CsvParseOptions::default()
        .with_separator(separator)
        .with_quote_char(Some(b'"'))
        .with_decimal_comma(decimal_comma)
        .with_missing_is_null(true);
    let read = CsvReadOptions::default()
        .with_has_header(false)
        .with_schema(Some(Arc::new(schema)))
        .with_ignore_errors(true)
        .with_parse_options(parse)
        .into_reader_with_file_handle(Cursor::new(block));
    let frame = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| read.finish()))
        .map_err(|_| "the table parser failed on this file".to_string())?
        .map_err(|e| e.to_string())?;
    frame
        .columns()
        .iter()
        .map(|c| {
            let values = c.f64().map_err(|e| e.to_string())?;
            Ok(values.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
        })
        .collect()
}

/// The error when the parser returned another number of rows than it was given: a quote that
/// does not close on its line opens a cell running into the next lines, so it is named at the
/// first row with an odd number of quotes (line, field), else at the chunk's first row.
fn rows_lost(
    path: &Path,
    lines: &[&str],
    rows: &[usize],
    s: Sniffed,
    parsed: &[Vec<f64>],
) -> Error {
    let open_quote = rows.iter().find_map(|&line| {
        let text = lines[line - 1];
        let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
        (quotes.len() % 2 == 1).then(|| (line, text, quotes[quotes.len() - 1]))
    });
    match open_quote {
        Some((line, text, at)) => {
            let field = match s.separator {
                Separator::Char(c) => Some(1 + text[..at].matches(c as char).count()),
                Separator::Whitespace => Some(text[..at].split_whitespace().count().max(1)),
            };
            Error::parse(
                path,
                Some(line),
                field,
                format!(
                    "a quote opens a cell that does not close on its line (`{}`): a quoted cell cannot span lines",
                    text.trim()
                ),
            )
        }
        None => Error::parse(
            path,
            rows.first().copied(),
            None,
            format!(
                "the table parser read {} rows of the {} from here on",
                parsed.first().map_or(0, Vec::len),
                rows.len()
            ),
        ),
    }
}

/// Turns a parser failure into an error at a line: the first row with too many fields, or
/// the first data row.
fn locate_error(
    path: &Path,
    lines: &[&str],
    rows: &[usize],
    layout: &Layout,
    message: String,
) -> Error {
    let s = layout.sniffed;
    for &line in rows {
        let count = split_fields(lines[line - 1], s.separator).len();
        if count > s.columns {
            return Error::parse(
                path,
                Some(line),
                Some(s.columns + 1),
                format!("row has {count} fields but the table has {}", s.columns),
            );
        }
    }
    Error::parse(
        path,
        Some(rows.first().copied().unwrap_or(layout.data_start + 1)),
        None,
        message,
    )
}
