//! Delimiter and decimal-mark sniffing, field splitting and number recognition on text lines.

/// How the fields of a row are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Separator {
    /// One byte: `,`, `;` or tab.
    Char(u8),
    /// Runs of spaces and tabs.
    Whitespace,
}

impl Separator {
    /// A human name for messages and provenance.
    pub fn describe(self) -> &'static str {
        match self {
            Separator::Char(b',') => "comma",
            Separator::Char(b';') => "semicolon",
            Separator::Char(b'\t') => "tab",
            Separator::Char(_) => "other",
            Separator::Whitespace => "whitespace",
        }
    }
}

/// What a cell holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Cell {
    /// A finite number.
    Number(f64),
    /// Blank, or a missing-value marker (`NaN`, `NA`, `null`, `-`).
    Missing,
    /// Anything else.
    Text,
}

/// Splits a line into fields. For a one-byte separator double quotes group a field (a doubled
/// quote inside is a literal quote); quotes are removed and fields trimmed.
pub(crate) fn split_fields(line: &str, sep: Separator) -> Vec<String> {
    match sep {
        Separator::Whitespace => line.split_whitespace().map(unquote).collect(),
        Separator::Char(c) => {
            let sep = c as char;
            let mut fields = Vec::new();
            let mut current = String::new();
            let mut in_quotes = false;
            let mut chars = line.chars().peekable();
            while let Some(ch) = chars.next() {
                if ch == '"' {
                    if in_quotes && chars.peek() == Some(&'"') {
                        current.push('"');
                        chars.next();
                    } else {
                        in_quotes = !in_quotes;
                    }
                } else if ch == sep && !in_quotes {
                    fields.push(current.trim().to_string());
                    current.clear();
                } else {
                    current.push(ch);
                }
            }
            fields.push(current.trim().to_string());
            fields
        }
    }
}

fn unquote(field: &str) -> String {
    let t = field.trim();
    t.strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(t)
        .to_string()
}

/// Classifies an (unquoted, trimmed) cell, reading a decimal comma when `decimal_comma`.
pub(crate) fn classify(cell: &str, decimal_comma: bool) -> Cell {
    let t = cell.trim();
    if t.is_empty() || is_missing_marker(t) {
        return Cell::Missing;
    }
    let parsed = if decimal_comma && t.contains(',') {
        t.replace(',', ".").parse::<f64>()
    } else {
        t.parse::<f64>()
    };
    match parsed {
        Ok(v) if v.is_finite() => Cell::Number(v),
        Ok(_) => Cell::Missing,
        Err(_) => Cell::Text,
    }
}

/// Whether a cell's text is a missing-value marker rather than a number or garbage.
pub(crate) fn is_missing_marker(text: &str) -> bool {
    let t = text.trim();
    t.is_empty()
        || [
            "nan", "na", "n/a", "null", "-", "--", "inf", "-inf", "+inf", "infinity",
        ]
        .contains(&t.to_ascii_lowercase().as_str())
}

/// A row of numbers: at least one number, and more number or blank/NaN cells than text cells
/// (a text column such as a note or a date may sit beside the numbers).
pub(crate) fn is_numeric_row(cells: &[String], decimal_comma: bool) -> bool {
    let (mut numbers, mut missing, mut texts) = (0, 0, 0);
    for c in cells {
        match classify(c, decimal_comma) {
            Cell::Number(_) => numbers += 1,
            Cell::Missing => missing += 1,
            Cell::Text => texts += 1,
        }
    }
    numbers > 0 && numbers + missing > texts
}

/// The table shape found by sniffing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sniffed {
    /// The field separator.
    pub separator: Separator,
    /// Whether numbers use a decimal comma.
    pub decimal_comma: bool,
    /// Number of fields of a data row.
    pub columns: usize,
}

/// Sniffs separator, decimal mark and column count from a sample of (non-blank) lines taken
/// from the data part of the file. `None` when no candidate gives rows of numbers.
pub(crate) fn sniff(sample: &[&str]) -> Option<Sniffed> {
    if sample.is_empty() {
        return None;
    }
    let candidates = [
        Separator::Char(b'\t'),
        Separator::Char(b';'),
        Separator::Char(b','),
        Separator::Whitespace,
    ];
    let mut best: Option<((usize, std::cmp::Reverse<usize>), Sniffed)> = None;
    for separator in candidates {
        let rows: Vec<Vec<String>> = sample.iter().map(|l| split_fields(l, separator)).collect();
        let decimal_comma = rows
            .iter()
            .flatten()
            .any(|c| c.contains(',') && matches!(classify(c, true), Cell::Number(_)));
        let numeric: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| r.len() >= 2 && is_numeric_row(r, decimal_comma))
            .collect();
        let columns = mode(numeric.iter().map(|r| r.len()));
        let shaped = numeric.iter().filter(|r| r.len() == columns);
        let texts = shaped
            .clone()
            .flat_map(|r| r.iter())
            .filter(|c| classify(c, decimal_comma) == Cell::Text)
            .count();
        // More rows of numbers win; on a tie, fewer text cells.
        let score = (shaped.count(), std::cmp::Reverse(texts));
        if score.0 > 0 && best.is_none_or(|(s, _)| score > s) {
            let sniffed = Sniffed {
                separator,
                decimal_comma,
                columns,
            };
            best = Some((score, sniffed));
        }
    }
    if let Some((_, sniffed)) = best {
        return Some(sniffed);
    }
    let single = sample
        .iter()
        .all(|l| !matches!(classify(l, false), Cell::Text));
    single.then_some(Sniffed {
        separator: Separator::Char(b','),
        decimal_comma: false,
        columns: 1,
    })
}

/// The most frequent value (the largest on ties); 0 for an empty input.
fn mode(values: impl Iterator<Item = usize>) -> usize {
    let mut counts = std::collections::BTreeMap::new();
    for v in values {
        *counts.entry(v).or_insert(0usize) += 1;
    }
    counts
        .into_iter()
        .max_by_key(|&(v, n)| (n, v))
        .map_or(0, |(v, _)| v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_keep_commas_and_lose_quotes() {
        let f = split_fields(r#""1,5","a ""b""", 3 "#, Separator::Char(b','));
        assert_eq!(f, vec!["1,5", "a \"b\"", "3"]);
    }

    #[test]
    fn each_separator_is_found() {
        let cases: [(&[&str], Separator, bool); 5] = [
            (&["1,2,3", "4,5,6"], Separator::Char(b','), false),
            (&["1;2,5", "4;5,5"], Separator::Char(b';'), true),
            (&["1\t2", "4\t5"], Separator::Char(b'\t'), false),
            (&["1   2 3", " 4 5  6"], Separator::Whitespace, false),
            (&["1,5  2,5", "4,0 5,0"], Separator::Whitespace, true),
        ];
        for (lines, sep, dc) in cases {
            let s = sniff(lines).unwrap();
            assert_eq!((s.separator, s.decimal_comma), (sep, dc), "{lines:?}");
        }
    }

    #[test]
    fn text_is_not_a_table() {
        assert!(sniff(&["hello world", "foo bar"]).is_none());
    }
}
