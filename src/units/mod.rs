//! Units and quantities: SI inside, units named at every edge.
//!
//! This is the only module that knows unit strings. [`Unit::parse`] reads the unit names
//! found in load-frame headers and on the command line (`psi`, `kN`, `in`, `%`, ...), and
//! [`parse_quantity`] reads a number with its unit (`"1in"`, `"25.4 mm"`, `"300 psi"`).
//! Conversions multiply or divide by one exact SI factor, so a round trip is exact to
//! about one ulp (far inside the 1e-12 relative promise).

mod format;
mod quantity;

pub use format::{restate_pressures, show, sig4};
pub use quantity::*;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Physical dimension of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dimension {
    /// Stress or pressure; SI unit Pa.
    Pressure,
    /// Force; SI unit N.
    Force,
    /// Length; SI unit m.
    Length,
    /// Volume; SI unit m^3.
    Volume,
    /// Time; SI unit s.
    Time,
    /// Dimensionless strain; SI "unit" is the plain fraction.
    Strain,
}

impl Dimension {
    /// The SI unit symbol used for this dimension in outputs.
    pub fn si_symbol(self) -> &'static str {
        match self {
            Dimension::Pressure => "Pa",
            Dimension::Force => "N",
            Dimension::Length => "m",
            Dimension::Volume => "m3",
            Dimension::Time => "s",
            Dimension::Strain => "fraction",
        }
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Dimension::Pressure => "pressure",
            Dimension::Force => "force",
            Dimension::Length => "length",
            Dimension::Volume => "volume",
            Dimension::Time => "time",
            Dimension::Strain => "strain",
        };
        f.write_str(name)
    }
}

/// Pascals in one psi (lbf per square inch, exact from the international pound and inch).
pub const PSI: f64 = 6_894.757_293_168_361;
/// Newtons in one pound-force (exact: 0.45359237 kg x 9.80665 m/s^2).
pub const LBF: f64 = 4.448_221_615_260_5;
/// Metres in one inch (exact).
pub const INCH: f64 = 0.0254;

/// A unit: its canonical symbol, dimension and the factor that converts it to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Canonical symbol, as triax prints it (`psi`, `MPa`, `mm`, `%`...).
    pub symbol: &'static str,
    /// What the unit measures.
    pub dimension: Dimension,
    /// Multiply a value in this unit by `factor` to get SI.
    pub factor: f64,
}

/// (accepted spellings, canonical symbol, dimension, factor to SI). Matching ignores case,
/// spaces, `^`, and maps superscripts and `µ` to ASCII.
const TABLE: &[(&[&str], &str, Dimension, f64)] = &[
    (&["pa"], "Pa", Dimension::Pressure, 1.0),
    (&["kpa"], "kPa", Dimension::Pressure, 1e3),
    (&["mpa", "n/mm2"], "MPa", Dimension::Pressure, 1e6),
    (&["gpa", "kn/mm2"], "GPa", Dimension::Pressure, 1e9),
    (
        &["psi", "lbf/in2", "lb/in2", "psig"],
        "psi",
        Dimension::Pressure,
        PSI,
    ),
    (&["ksi"], "ksi", Dimension::Pressure, 1e3 * PSI),
    (&["mpsi"], "Mpsi", Dimension::Pressure, 1e6 * PSI),
    (&["bar"], "bar", Dimension::Pressure, 1e5),
    (&["n"], "N", Dimension::Force, 1.0),
    (&["kn"], "kN", Dimension::Force, 1e3),
    (&["lbf", "lb", "lbs"], "lbf", Dimension::Force, LBF),
    (&["kip", "kips"], "kip", Dimension::Force, 1e3 * LBF),
    (&["m"], "m", Dimension::Length, 1.0),
    (&["cm"], "cm", Dimension::Length, 1e-2),
    (&["mm"], "mm", Dimension::Length, 1e-3),
    (&["um", "micron", "microns"], "um", Dimension::Length, 1e-6),
    (
        &["in", "inch", "inches", "\""],
        "in",
        Dimension::Length,
        INCH,
    ),
    (&["m3"], "m3", Dimension::Volume, 1.0),
    (&["cm3", "cc", "ml"], "cm3", Dimension::Volume, 1e-6),
    (&["mm3"], "mm3", Dimension::Volume, 1e-9),
    (&["in3"], "in3", Dimension::Volume, INCH * INCH * INCH),
    (
        &["s", "sec", "secs", "second", "seconds"],
        "s",
        Dimension::Time,
        1.0,
    ),
    (&["ms"], "ms", Dimension::Time, 1e-3),
    (
        &["min", "mins", "minute", "minutes"],
        "min",
        Dimension::Time,
        60.0,
    ),
    (&["h", "hr", "hour", "hours"], "h", Dimension::Time, 3600.0),
    (&["%", "percent", "pct"], "%", Dimension::Strain, 1e-2),
    (
        &["fraction", "-", "e", "strain", "mm/mm", "in/in", "m/m", "1"],
        "fraction",
        Dimension::Strain,
        1.0,
    ),
    (
        &["ue", "microstrain", "ustrain"],
        "microstrain",
        Dimension::Strain,
        1e-6,
    ),
];

/// Normalises a unit spelling for table lookup.
fn normalise(text: &str) -> String {
    text.trim()
        .chars()
        .filter(|c| !c.is_whitespace() && *c != '^')
        .map(|c| match c {
            '²' => '2',
            '³' => '3',
            'µ' | 'μ' => 'u',
            other => other,
        })
        .collect::<String>()
        .to_lowercase()
}

impl Unit {
    /// Parses a unit name such as `psi`, `MPa`, `lbf`, `mm`, `cm³`, `%` or `fraction`.
    pub fn parse(text: &str) -> Result<Unit> {
        let key = normalise(text);
        TABLE
            .iter()
            .find(|(names, ..)| names.contains(&key.as_str()))
            .map(|&(_, symbol, dimension, factor)| Unit {
                symbol,
                dimension,
                factor,
            })
            .ok_or_else(|| Error::Unit {
                message: format!(
                    "unknown unit `{}`; known units: {}",
                    text.trim(),
                    known_units()
                ),
            })
    }

    /// Parses a unit and checks that it measures `expected`.
    pub fn parse_as(text: &str, expected: Dimension) -> Result<Unit> {
        let unit = Unit::parse(text)?;
        if unit.dimension != expected {
            return Err(Error::Unit {
                message: format!(
                    "`{}` is a unit of {}, but a {} was expected",
                    text.trim(),
                    unit.dimension,
                    expected
                ),
            });
        }
        Ok(unit)
    }

    /// The SI unit of a dimension.
    pub fn si(dimension: Dimension) -> Unit {
        TABLE
            .iter()
            .find(|&&(_, _, d, factor)| d == dimension && factor == 1.0)
            .map(|&(_, symbol, dimension, factor)| Unit {
                symbol,
                dimension,
                factor,
            })
            .expect("every dimension has an SI entry in the table")
    }

    /// Converts a value in this unit to SI.
    pub fn to_si(&self, value: f64) -> f64 {
        value * self.factor
    }

    /// Converts an SI value to this unit.
    pub fn from_si(&self, value: f64) -> f64 {
        value / self.factor
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol)
    }
}

/// The canonical symbols of all known units, for error messages.
pub fn known_units() -> String {
    TABLE
        .iter()
        .map(|(_, symbol, ..)| *symbol)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The stress units a user can choose for printed tables (`--units psi|mpa`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StressUnits {
    /// Pounds per square inch.
    Psi,
    /// Megapascals.
    #[default]
    Mpa,
}

impl StressUnits {
    /// The unit behind the choice.
    pub fn unit(self) -> Unit {
        match self {
            StressUnits::Psi => Unit::parse("psi"),
            StressUnits::Mpa => Unit::parse("MPa"),
        }
        .expect("psi and MPa are in the unit table")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psi_matches_its_definition() {
        // 1 psi = 1 lbf / 1 in^2, from the exact pound and inch.
        let from_definition = 0.45359237 * 9.80665 / (0.0254 * 0.0254);
        assert!((PSI - from_definition).abs() / PSI < 1e-15);
        assert!((LBF - 0.45359237 * 9.80665).abs() < 1e-15);
    }

    #[test]
    fn every_unit_in_the_issue_parses_with_its_dimension() {
        let expected = [
            ("psi", Dimension::Pressure, PSI),
            ("ksi", Dimension::Pressure, 1e3 * PSI),
            ("Mpsi", Dimension::Pressure, 1e6 * PSI),
            ("kPa", Dimension::Pressure, 1e3),
            ("MPa", Dimension::Pressure, 1e6),
            ("GPa", Dimension::Pressure, 1e9),
            ("Pa", Dimension::Pressure, 1.0),
            ("lbf", Dimension::Force, LBF),
            ("lb", Dimension::Force, LBF),
            ("kN", Dimension::Force, 1e3),
            ("N", Dimension::Force, 1.0),
            ("in", Dimension::Length, 0.0254),
            ("mm", Dimension::Length, 1e-3),
            ("cm", Dimension::Length, 1e-2),
            ("m", Dimension::Length, 1.0),
            ("cm3", Dimension::Volume, 1e-6),
            ("mm³", Dimension::Volume, 1e-9),
            ("ml", Dimension::Volume, 1e-6),
            ("s", Dimension::Time, 1.0),
            ("min", Dimension::Time, 60.0),
            ("%", Dimension::Strain, 0.01),
            ("fraction", Dimension::Strain, 1.0),
        ];
        for (text, dimension, factor) in expected {
            let unit = Unit::parse(text).unwrap();
            assert_eq!(unit.dimension, dimension, "{text}");
            assert!((unit.factor - factor).abs() <= 1e-15 * factor, "{text}");
        }
    }

    #[test]
    fn round_trips_are_exact_to_1e_12() {
        for (_, symbol, ..) in TABLE {
            let unit = Unit::parse(symbol).unwrap();
            for value in [1e-9, 0.3, 1.0, 5846.0, 123456.789, 9.9e12] {
                let back = unit.from_si(unit.to_si(value));
                assert!((back - value).abs() <= 1e-12 * value, "{symbol} {value}");
            }
        }
    }
}
