//! Import options: column mapping and unit overrides (`--map`, `--unit`), specimen metadata.

use crate::error::{Error, Result};
use crate::record::Channel;
use crate::units::Unit;

/// A reference to a source column: its header text or its 0-based index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ColumnRef {
    /// The column's header, matched case-insensitively against the full header or its name
    /// without the unit (`Load (lbf)` matches `Load (lbf)` and `load`).
    Name(String),
    /// The 0-based column index (for files with no header).
    Index(usize),
}

impl ColumnRef {
    /// Reads `3` as an index and anything else as a name.
    pub fn parse(text: &str) -> ColumnRef {
        let t = text.trim();
        t.parse::<usize>()
            .map_or_else(|_| ColumnRef::Name(t.to_string()), ColumnRef::Index)
    }
}

impl std::fmt::Display for ColumnRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ColumnRef::Name(n) => write!(f, "`{n}`"),
            ColumnRef::Index(i) => write!(f, "#{i}"),
        }
    }
}

/// What the caller knows that the file may lack. Command-line values win over a sidecar
/// `<file>.toml`, which wins over the file's own metadata block.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportOptions {
    /// Explicit column-to-channel assignments (`--map`).
    pub map: Vec<(ColumnRef, Channel)>,
    /// Explicit units of source columns (`--unit`).
    pub units: Vec<(ColumnRef, Unit)>,
    /// Specimen diameter, m (`--diameter`).
    pub diameter_m: Option<f64>,
    /// Specimen height, m (`--height`).
    pub height_m: Option<f64>,
    /// Nominal confining pressure, Pa (`--confining`).
    pub confining_pa: Option<f64>,
}

impl ImportOptions {
    /// Parses `--map` text: `SOURCE=channel,SOURCE=channel`, e.g. `0=time,Kraft=axial_force`.
    pub fn parse_map(text: &str) -> Result<Vec<(ColumnRef, Channel)>> {
        pairs("--map", text)?
            .into_iter()
            .map(|(source, value)| {
                let channel = value
                    .parse::<Channel>()
                    .map_err(|e| Error::parameter("--map", e.to_string()))?;
                Ok((ColumnRef::parse(source), channel))
            })
            .collect()
    }

    /// Parses `--unit` text: `SOURCE=unit,SOURCE=unit`, e.g. `1=lbf,Disp=in`.
    pub fn parse_units(text: &str) -> Result<Vec<(ColumnRef, Unit)>> {
        if !text.contains('=') && Unit::parse(text).is_ok() {
            return Err(Error::parameter(
                "--unit",
                format!(
                    "`{text}` is a unit without a column: `--unit` takes `SOURCE=unit,...` (e.g. `Load={text}`); the table's stress unit is `--units psi|mpa`"
                ),
            ));
        }
        pairs("--unit", text)?
            .into_iter()
            .map(|(source, value)| {
                let unit =
                    Unit::parse(value).map_err(|e| Error::parameter("--unit", e.to_string()))?;
                Ok((ColumnRef::parse(source), unit))
            })
            .collect()
    }
}

/// Splits `a=b,c=d` into pairs, naming the parameter on malformed items.
fn pairs<'a>(name: &str, text: &'a str) -> Result<Vec<(&'a str, &'a str)>> {
    text.split(',')
        .filter(|item| !item.trim().is_empty())
        .map(|item| {
            item.rsplit_once('=')
                .filter(|(s, v)| !s.trim().is_empty() && !v.trim().is_empty())
                .map(|(s, v)| (s.trim(), v.trim()))
                .ok_or_else(|| {
                    Error::parameter(name, format!("`{item}` is not of the form SOURCE=VALUE"))
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_syntax_reads_names_and_indices() {
        let map = ImportOptions::parse_map("0=time, Kraft (N)=axial_force").unwrap();
        assert_eq!(map[0], (ColumnRef::Index(0), Channel::Time));
        assert_eq!(
            map[1],
            (ColumnRef::Name("Kraft (N)".into()), Channel::AxialForce)
        );
        let err = ImportOptions::parse_map("0=load").unwrap_err().to_string();
        assert!(err.contains("--map") && err.contains("load"), "{err}");
        let err = ImportOptions::parse_map("time").unwrap_err().to_string();
        assert!(err.contains("SOURCE=VALUE"), "{err}");
    }

    #[test]
    fn unit_syntax_parses_units() {
        let units = ImportOptions::parse_units("1=lbf,Disp=in").unwrap();
        assert_eq!(units[0].1.symbol, "lbf");
        assert_eq!(units[1].0, ColumnRef::Name("Disp".into()));
        let err = ImportOptions::parse_units("1=furlong")
            .unwrap_err()
            .to_string();
        assert!(err.contains("--unit") && err.contains("furlong"), "{err}");
        let err = ImportOptions::parse_units("psi").unwrap_err().to_string();
        assert!(err.contains("--units psi|mpa"), "{err}");
    }
}
