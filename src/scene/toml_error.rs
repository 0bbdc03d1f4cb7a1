//! Turns a toml error into an [`Error::Parse`] with the file, line and column.

use crate::error::Error;
use std::path::Path;

/// The error at its 1-based line and column in `text` (read from `path`).
pub fn convert(path: &Path, text: &str, e: &toml::de::Error) -> Error {
    let (line, column) = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (Some(line), Some(column))
        }
        None => (None, None),
    };
    Error::parse(path, line, column, e.message().trim().to_string())
}
