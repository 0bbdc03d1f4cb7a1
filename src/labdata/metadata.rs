//! Interpreting the metadata block: specimen geometry, confining pressure, membrane.

use super::columns::{normalise_name, split_name_unit};
use super::header::MetaLine;
use super::sniff::{Cell, classify};
use crate::error::{Error, Result};
use crate::units::{Dimension, Quantity, Unit};
use std::path::Path;

/// Values recognised in a metadata block, SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct FileMeta {
    /// Specimen diameter, m.
    pub diameter_m: Option<f64>,
    /// Specimen height, m.
    pub height_m: Option<f64>,
    /// Confining pressure, Pa.
    pub confining_pa: Option<f64>,
    /// Membrane thickness, m.
    pub membrane_m: Option<f64>,
}

/// Which recognised quantity a (normalised) key names, if any.
fn kind(key: &str) -> Option<(usize, Dimension)> {
    let has = |s: &str| key.contains(s);
    if has("membrane") && has("thick") {
        Some((3, Dimension::Length))
    } else if has("diameter") && !has("ram") && !has("change") && !has("piston") {
        Some((0, Dimension::Length))
    } else if has("height") || key == "length" || has("specimenlength") || has("initiallength") {
        Some((1, Dimension::Length))
    } else if has("confining") || has("cellpressure") || has("radialpressure") {
        Some((2, Dimension::Pressure))
    } else {
        None
    }
}

/// Reads the recognised keys; a recognised key with an unreadable value is an error naming
/// the file and line.
pub(crate) fn interpret(path: &Path, lines: &[MetaLine], decimal_comma: bool) -> Result<FileMeta> {
    let mut slots: [Option<f64>; 4] = [None; 4];
    for m in lines {
        let (name, key_unit) = split_name_unit(&m.key);
        let Some((slot, dim)) = kind(&normalise_name(&name)) else {
            continue;
        };
        if slots[slot].is_some() {
            continue;
        }
        let fail = |why: String| {
            Error::parse(
                path,
                Some(m.line),
                None,
                format!("metadata `{}`: {why}", m.key),
            )
        };
        let value = match (key_unit, classify(&m.value, decimal_comma)) {
            (Some(u), Cell::Number(v)) => {
                let unit = Unit::parse_as(&u, dim).map_err(|e| fail(e.to_string()))?;
                unit.to_si(v)
            }
            _ => {
                let text = if decimal_comma {
                    m.value.replace(',', ".")
                } else {
                    m.value.clone()
                };
                let q = Quantity::parse(&text).map_err(|e| fail(e.to_string()))?;
                if q.dimension != dim {
                    return Err(fail(format!(
                        "`{}` is a {}, expected a {dim}",
                        m.value, q.dimension
                    )));
                }
                q.si
            }
        };
        if !value.is_finite() || value < 0.0 || (value == 0.0 && slot != 2) {
            let bound = if slot == 2 {
                "must not be negative"
            } else {
                "must be positive"
            };
            return Err(fail(format!("`{}` {bound}", m.value)));
        }
        slots[slot] = Some(value);
    }
    Ok(FileMeta {
        diameter_m: slots[0],
        height_m: slots[1],
        confining_pa: slots[2],
        membrane_m: slots[3],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(key: &str, value: &str) -> MetaLine {
        MetaLine {
            line: 4,
            key: key.into(),
            value: value.into(),
        }
    }

    #[test]
    fn units_in_key_or_value() {
        let m = interpret(
            Path::new("f"),
            &[
                meta("Initial Diameter (mm)", "38,1"),
                meta("Height", "3 in"),
                meta("Confining pressure", "300 psi"),
                meta("Ram Diameter", "20"),
                meta("Membrane Thickness (mm)", "0,3"),
            ],
            true,
        )
        .unwrap();
        assert!((m.diameter_m.unwrap() - 0.0381).abs() < 1e-15);
        assert!((m.height_m.unwrap() - 0.0762).abs() < 1e-15);
        assert!((m.confining_pa.unwrap() - 300.0 * crate::units::PSI).abs() < 1e-9);
        assert!((m.membrane_m.unwrap() - 3e-4).abs() < 1e-15);
    }

    #[test]
    fn unreadable_value_names_line_and_key() {
        let err = interpret(Path::new("f.csv"), &[meta("Diameter", "wide")], false).unwrap_err();
        let text = err.to_string();
        assert!(
            text.starts_with("f.csv:4") && text.contains("Diameter"),
            "{text}"
        );
    }
}
