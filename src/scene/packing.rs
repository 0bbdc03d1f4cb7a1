//! Packings: sphere centres and radii, written and read as `x y z r` text (m; the format
//! YADE's `ymport.text` reads), one sphere a line, `#` comments and blank lines skipped,
//! values separated by whitespace or commas.

use crate::dem::Vec3;
use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// A packing: sphere centres (m, axis along z through the origin, bottom at z = 0) and radii (m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Packing {
    /// Centres, m.
    pub centres: Vec<Vec3>,
    /// Radii, m.
    pub radii: Vec<f64>,
}

/// The packing as `x y z r` lines (m), with a comment header.
pub fn text(packing: &Packing) -> String {
    let mut out = String::from("# x_m y_m z_m r_m (triax packing; axis z, bottom at z = 0)\n");
    for (x, r) in packing.centres.iter().zip(&packing.radii) {
        let _ = writeln!(out, "{:e} {:e} {:e} {:e}", x.x, x.y, x.z, r);
    }
    out
}

/// Reads the packing file at `path`; errors name the file, line and column.
pub fn read(path: &Path) -> Result<Packing> {
    parse(path, &read_text(path)?)
}

/// The packing in `text`, the contents of `file` (which errors name with line and column).
pub fn parse(file: &Path, text: &str) -> Result<Packing> {
    let mut packing = Packing::default();
    for (_, (x, r)) in parse_lines(file, text)? {
        packing.centres.push(x);
        packing.radii.push(r);
    }
    Ok(packing)
}

/// Reads the packing file at `file` as (1-based line number, (centre, radius)) per sphere.
pub fn read_lines(file: &Path) -> Result<Vec<(usize, (Vec3, f64))>> {
    parse_lines(file, &read_text(file)?)
}

/// The text of `file`.
fn read_text(file: &Path) -> Result<String> {
    std::fs::read_to_string(file).map_err(|e| Error::io(file, e))
}

/// The spheres in `text` (the contents of `file`) with their 1-based line numbers.
fn parse_lines(file: &Path, text: &str) -> Result<Vec<(usize, (Vec3, f64))>> {
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("");
        if line.trim().is_empty() {
            continue;
        }
        let mut values = [0.0; 4];
        let mut count = 0;
        let mut column = 1;
        for (start, word) in words(line) {
            if count == 4 {
                return Err(Error::parse(
                    file,
                    Some(k + 1),
                    Some(start + 1),
                    "more than 4 values (expected x y z r)",
                ));
            }
            values[count] = word.parse::<f64>().map_err(|_| {
                Error::parse(
                    file,
                    Some(k + 1),
                    Some(start + 1),
                    format!("`{word}` is not a number"),
                )
            })?;
            column = start + 1;
            count += 1;
        }
        if count < 4 {
            return Err(Error::parse(
                file,
                Some(k + 1),
                Some(column),
                format!("{count} values, expected x y z r"),
            ));
        }
        out.push((
            k + 1,
            (Vec3::new(values[0], values[1], values[2]), values[3]),
        ));
    }
    Ok(out)
}

/// Whitespace- or comma-separated words with their byte offsets.
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split(|c: char| c.is_whitespace() || c == ',')
        .scan(0usize, |pos, w| {
            let start = *pos;
            *pos += w.len() + 1;
            Some((start, w))
        })
        .filter(|(_, w)| !w.is_empty())
}
