//! The optional sidecar `<file>.toml` (e.g. `test1.csv.toml`): the same metadata and
//! overrides as the command line, kept next to the data file.
//!
//! ```toml
//! diameter = "1 in"
//! height = "2 in"
//! confining = "300 psi"
//! [map]
//! "Kraft" = "axial_force"
//! [units]
//! "Kraft" = "kN"
//! ```

use super::options::{ColumnRef, ImportOptions};
use crate::error::{Error, Result};
use crate::units::{Dimension, Quantity, Unit};
use std::path::{Path, PathBuf};

/// The sidecar's path for a data file: the file name with `.toml` appended.
pub(crate) fn sidecar_path(data: &Path) -> PathBuf {
    let mut name = data.as_os_str().to_owned();
    name.push(".toml");
    PathBuf::from(name)
}

/// Reads the sidecar of `data` if there is one.
pub(crate) fn read_sidecar(data: &Path) -> Result<Option<ImportOptions>> {
    let path = sidecar_path(data);
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    parse_sidecar(&path, &text).map(Some)
}

/// Parses sidecar text; errors name the sidecar file and the key.
pub(crate) fn parse_sidecar(path: &Path, text: &str) -> Result<ImportOptions> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::toml(path, text, &e))?;
    let bad = |key: &str, msg: String| {
        Error::parse(
            path,
            Some(line_of(text, key)),
            None,
            format!("`{key}`: {msg}"),
        )
    };
    let quantity = |key: &str, dim: Dimension| -> Result<Option<f64>> {
        let Some(value) = table.get(key) else {
            return Ok(None);
        };
        let text = value
            .as_str()
            .ok_or_else(|| bad(key, "expected a string with a unit, e.g. \"1 in\"".into()))?;
        let q = Quantity::parse(text).map_err(|e| bad(key, e.to_string()))?;
        if q.dimension != dim {
            return Err(bad(
                key,
                format!("`{text}` is a {}, expected a {dim}", q.dimension),
            ));
        }
        match dim {
            Dimension::Length if q.si <= 0.0 => Err(bad(key, format!("`{text}` must be positive"))),
            _ if q.si < 0.0 => Err(bad(key, format!("`{text}` must not be negative"))),
            _ => Ok(Some(q.si)),
        }
    };
    let mut opts = ImportOptions {
        diameter_m: quantity("diameter", Dimension::Length)?,
        height_m: quantity("height", Dimension::Length)?,
        confining_pa: quantity("confining", Dimension::Pressure)?,
        ..ImportOptions::default()
    };
    for (section, is_map) in [("map", true), ("units", false)] {
        let Some(entries) = table.get(section) else {
            continue;
        };
        let entries = entries
            .as_table()
            .ok_or_else(|| bad(section, "expected a table of SOURCE = \"value\"".into()))?;
        for (source, value) in entries {
            let value = value
                .as_str()
                .ok_or_else(|| bad(source, "expected a string".into()))?;
            let column = ColumnRef::parse(source);
            if is_map {
                let channel = value
                    .parse()
                    .map_err(|e: Error| bad(source, e.to_string()))?;
                opts.map.push((column, channel));
            } else {
                let unit = Unit::parse(value).map_err(|e| bad(source, e.to_string()))?;
                opts.units.push((column, unit));
            }
        }
    }
    Ok(opts)
}

/// The 1-based line where `key` first appears (line 1 if it cannot be found).
fn line_of(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| l.contains(key))
        .map_or(1, |i| i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Channel;

    #[test]
    fn sidecar_reads_metadata_map_and_units() {
        let text = "diameter = \"1 in\"\nheight = \"50.8 mm\"\nconfining = \"300 psi\"\n[map]\n\"Kraft\" = \"axial_force\"\n2 = \"time\"\n[units]\nKraft = \"kN\"\n";
        let o = parse_sidecar(Path::new("t.csv.toml"), text).unwrap();
        assert!((o.diameter_m.unwrap() - 0.0254).abs() < 1e-15);
        assert!((o.height_m.unwrap() - 0.0508).abs() < 1e-15);
        assert!((o.confining_pa.unwrap() - 300.0 * crate::units::PSI).abs() < 1e-9);
        assert!(
            o.map
                .contains(&(ColumnRef::Name("Kraft".into()), Channel::AxialForce))
        );
        assert!(o.map.contains(&(ColumnRef::Index(2), Channel::Time)));
        assert_eq!(o.units[0].1.symbol, "kN");
    }

    #[test]
    fn bad_sidecar_values_name_file_line_and_key() {
        let err = parse_sidecar(
            Path::new("t.csv.toml"),
            "height = \"2 in\"\ndiameter = \"1 psi\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.starts_with("t.csv.toml:2") && err.contains("diameter"),
            "{err}"
        );
    }
}
