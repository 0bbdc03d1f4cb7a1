//! Units and quantities: SI inside, units named at every edge.
//!
//! This is the only module that knows unit strings. [`Unit::parse`] reads the unit names
//! found in load-frame headers and on the command line (`psi`, `kN`, `in`, `%`, ...), and
//! [`parse_quantity`] reads a number with its unit (`"1in"`, `"25.4 mm"`, `"300 psi"`).
//! Conversions multiply or divide by one exact SI factor, so a round trip is exact to
//! about one ulp (far inside the 1e-12 relative promise).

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

impl Unit {
    /// An SI value in this unit to four significant figures, with the symbol: `2.068 MPa`.
    pub fn show(&self, si: f64) -> String {
        format!("{} {}", sig4(self.from_si(si)), self.symbol)
    }
}

/// A number for people, to four significant figures (whole numbers below 1e6 keep all their
/// digits): plain notation between 1e-3 and 1e6, trailing zeros dropped; exponent outside.
pub fn sig4(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor();
    if !(-3.0..6.0).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    let decimals = (3.0 - magnitude).max(0.0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// A message with every pressure written by [`show`] (`<number> MPa`) restated in `unit`,
/// four significant figures: the edge where a user who chose psi reads psi.
pub fn restate_pressures(text: &str, unit: Unit) -> String {
    if unit.symbol == "MPa" {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(" MPa") {
        let head = &rest[..at];
        let start = head
            .rfind(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | 'e' | '+')))
            .map_or(0, |i| i + 1);
        let after = &rest[at + " MPa".len()..];
        let whole_word = !after.starts_with(|c: char| c.is_alphanumeric());
        match head[start..].parse::<f64>() {
            Ok(v) if start < head.len() && whole_word => {
                out.push_str(&head[..start]);
                out.push_str(&unit.show(v * 1e6));
            }
            _ => {
                out.push_str(head);
                out.push_str(" MPa");
            }
        }
        rest = &rest[at + " MPa".len()..];
    }
    out + rest
}

/// An SI value to four significant figures in its dimension's everyday unit (MPa, kN, mm,
/// cm3, s, %): for messages where the user chose no unit.
pub fn show(si: f64, dimension: Dimension) -> String {
    let symbol = match dimension {
        Dimension::Pressure => "MPa",
        Dimension::Force => "kN",
        Dimension::Length => "mm",
        Dimension::Volume => "cm3",
        Dimension::Time => "s",
        Dimension::Strain => "%",
    };
    Unit::parse(symbol)
        .expect("everyday units are in the table")
        .show(si)
}

/// The canonical symbols of all known units, for error messages.
pub fn known_units() -> String {
    TABLE
        .iter()
        .map(|(_, symbol, ..)| *symbol)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A value with its dimension, stored in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    /// The value in SI units.
    pub si: f64,
    /// What it measures.
    pub dimension: Dimension,
}

impl Quantity {
    /// Parses `"<number><unit>"` or `"<number> <unit>"`, e.g. `"1in"`, `"25.4 mm"`, `"300 psi"`.
    /// A decimal comma is read as a point (`"25,4 mm"`); a comma before exactly three digits
    /// (`"1,000 psi"`) is refused as ambiguous.
    pub fn parse(text: &str) -> Result<Quantity> {
        let trimmed = text.trim();
        let (number, unit) = split_number(trimmed);
        let value: f64 = decimal_point(number)
            .and_then(|n| n.parse().ok())
            .ok_or_else(|| Error::Unit {
                message: format!("`{trimmed}` does not start with a number"),
            })?;
        if !value.is_finite() {
            return Err(Error::Unit {
                message: format!("`{trimmed}` is not a finite number"),
            });
        }
        if unit.trim().is_empty() {
            return Err(Error::Unit {
                message: format!(
                    "`{trimmed}` has no unit; write it with one (`{trimmed} psi`, `{trimmed} mm`...)"
                ),
            });
        }
        let unit = Unit::parse(unit)?;
        Ok(Quantity {
            si: unit.to_si(value),
            dimension: unit.dimension,
        })
    }
}

/// Splits `"25.4 mm"` into its leading number text (`"25.4"`) and the rest (`" mm"`).
pub fn split_number(text: &str) -> (&str, &str) {
    let split = text
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == ','
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E')
                    && text[i + 1..]
                        .chars()
                        .next()
                        .is_some_and(|n| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map(|(i, _)| i)
        .unwrap_or(text.len());
    text.split_at(split)
}

/// The number text with a decimal comma made a point; `None` when a comma is ambiguous (a
/// thousands separator before exactly three digits, or several commas).
fn decimal_point(number: &str) -> Option<std::borrow::Cow<'_, str>> {
    match number.split_once(',') {
        None => Some(number.into()),
        Some((_, after)) if after.contains(',') || number.contains('.') => None,
        Some((_, after)) if after.chars().take_while(char::is_ascii_digit).count() == 3 => None,
        Some(_) => Some(number.replace(',', ".").into()),
    }
}

/// An everyday unit of a dimension, for examples in messages.
fn example_unit(dimension: Dimension) -> &'static str {
    match dimension {
        Dimension::Pressure => "psi",
        Dimension::Force => "kN",
        Dimension::Length => "mm",
        Dimension::Volume => "cm3",
        Dimension::Time => "s",
        Dimension::Strain => "%",
    }
}

/// Parses a quantity that must have the `expected` dimension and returns its SI value.
/// `name` is the parameter being read (e.g. `--diameter`), used in the error.
pub fn parse_quantity(name: &str, text: &str, expected: Dimension) -> Result<f64> {
    let trimmed = text.trim();
    if !trimmed.is_empty() && split_number(trimmed).1.trim().is_empty() {
        return Err(Error::parameter(
            name,
            format!(
                "`{trimmed}` has no unit; write the {expected} with its unit, e.g. `{trimmed} {}`",
                example_unit(expected)
            ),
        ));
    }
    let quantity = Quantity::parse(text).map_err(|e| Error::parameter(name, e.to_string()))?;
    if quantity.dimension != expected {
        return Err(Error::parameter(
            name,
            format!(
                "`{}` is a {}, but a {} was expected",
                text.trim(),
                quantity.dimension,
                expected
            ),
        ));
    }
    Ok(quantity.si)
}

/// Parses a quantity of the `expected` dimension that must be positive (a length...);
/// errors quote the text as written.
pub fn parse_positive(name: &str, text: &str, expected: Dimension) -> Result<f64> {
    let v = parse_quantity(name, text, expected)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(Error::parameter(
            name,
            format!("`{}` must be positive", text.trim()),
        ))
    }
}

/// Parses a quantity of the `expected` dimension that must not be negative (a confining
/// pressure...); errors quote the text as written.
pub fn parse_non_negative(name: &str, text: &str, expected: Dimension) -> Result<f64> {
    let v = parse_quantity(name, text, expected)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::parameter(
            name,
            format!("`{}` must not be negative", text.trim()),
        ))
    }
}

/// A quantity as written in a TOML file: a bare number (taken as SI) or a string with its unit
/// (`"300 psi"`, `"1 in"`). Resolve it with [`QuantityValue::si`], which names the field on error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum QuantityValue {
    /// A number in SI units.
    Si(f64),
    /// A number with a unit, e.g. `"25.4 mm"`.
    Text(String),
}

impl QuantityValue {
    /// The SI value, checking the dimension; `name` is the field path used in errors.
    pub fn si(&self, name: &str, expected: Dimension) -> Result<f64> {
        match self {
            QuantityValue::Si(v) if v.is_finite() => bare_si(name, *v, expected),
            QuantityValue::Si(v) => Err(Error::parameter(
                name,
                format!("{v} is not a finite number"),
            )),
            QuantityValue::Text(text) => parse_quantity(name, text, expected),
        }
    }
}

/// A bare number is SI; refused where SI makes no sense for a lab value, naming what it would
/// have been: a pressure between 0 and 1 kPa (300 meant as psi), a length of 1 m or more
/// (25.4 meant as mm).
fn bare_si(name: &str, v: f64, expected: Dimension) -> Result<f64> {
    let implausible = match expected {
        Dimension::Pressure => v != 0.0 && v.abs() < 1e3,
        Dimension::Length => v.abs() >= 1.0,
        _ => false,
    };
    if implausible {
        return Err(Error::parameter(
            name,
            format!(
                "the bare number {v} would be {v} {} (bare numbers are SI), which no lab specimen has; write the unit, e.g. \"{v} {}\"",
                expected.si_symbol(),
                example_unit(expected)
            ),
        ));
    }
    Ok(v)
}

impl QuantityValue {
    /// An SI value written with `unit` (`"61.755443636642374 MPa"`), exactly: when the number
    /// in `unit` does not convert back to the same SI value, it is written in the SI unit.
    pub fn exact_in(si: f64, unit: Unit) -> QuantityValue {
        let v = unit.from_si(si);
        if unit.to_si(v) == si {
            QuantityValue::Text(format!("{v} {}", unit.symbol))
        } else {
            QuantityValue::Text(format!("{si} {}", unit.dimension.si_symbol()))
        }
    }
}

impl From<f64> for QuantityValue {
    fn from(v: f64) -> Self {
        QuantityValue::Si(v)
    }
}

/// Checks that a parameter's SI value is finite and positive (a length, a modulus...).
pub fn require_positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::parameter(
            name,
            format!("{value} must be a positive finite number"),
        ))
    }
}

/// Checks that a parameter's SI value is finite and not negative (a confining pressure...).
pub fn require_non_negative(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::parameter(
            name,
            format!("{value} must be a finite number >= 0"),
        ))
    }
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
    fn numbers_for_people_have_four_significant_figures() {
        assert_eq!(sig4(2.068_427_187_950_508_2e6), "2.068e6");
        assert_eq!(sig4(206_842.718_795), "206843");
        assert_eq!(sig4(2.068_427_187_950_508_2), "2.068");
        assert_eq!(sig4(-0.001_234_6), "-0.001235");
        assert_eq!(sig4(300.0), "300");
        assert_eq!(sig4(1.234_6e7), "1.235e7");
        assert_eq!(sig4(0.0), "0");
        assert_eq!(
            show(2.068_427_187_950_508_2e6, Dimension::Pressure),
            "2.068 MPa"
        );
        assert_eq!(show(0.0254, Dimension::Length), "25.4 mm");
        assert_eq!(Unit::parse("psi").unwrap().show(300.0 * PSI), "300 psi");
    }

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

    #[test]
    fn quantities_parse_with_and_without_space() {
        assert!(
            (parse_quantity("--diameter", "1in", Dimension::Length).unwrap() - 0.0254).abs()
                < 1e-18
        );
        assert!(
            (parse_quantity("--diameter", "25.4 mm", Dimension::Length).unwrap() - 0.0254).abs()
                < 1e-15
        );
        assert!(
            (parse_quantity("--confining", "300psi", Dimension::Pressure).unwrap() - 300.0 * PSI)
                .abs()
                < 1e-9
        );
        assert!(
            (parse_quantity("x", "1.5e-3 m", Dimension::Length).unwrap() - 1.5e-3).abs() < 1e-18
        );
        assert!((parse_quantity("x", "2e3Pa", Dimension::Pressure).unwrap() - 2e3).abs() < 1e-12);
    }

    #[test]
    fn range_checks_name_the_parameter() {
        assert_eq!(require_positive("--diameter", 0.0254).unwrap(), 0.0254);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                require_positive("--diameter", bad)
                    .unwrap_err()
                    .to_string()
                    .contains("--diameter")
            );
        }
        assert_eq!(require_non_negative("--confining", 0.0).unwrap(), 0.0);
        let err = parse_non_negative("--confining", "-300psi", Dimension::Pressure).unwrap_err();
        assert_eq!(
            err.to_string(),
            "parameter `--confining`: `-300psi` must not be negative"
        );
        let err = parse_positive("--diameter", "0 mm", Dimension::Length).unwrap_err();
        assert!(err.to_string().contains("`0 mm` must be positive"), "{err}");
        assert!(require_non_negative("--confining", -1.0).is_err());
    }

    #[test]
    fn toml_quantities_accept_numbers_and_unit_strings() {
        #[derive(Deserialize)]
        struct Doc {
            a: QuantityValue,
            b: QuantityValue,
        }
        let doc: Doc = toml::from_str("a = 2.5e6\nb = \"300 psi\"").unwrap();
        assert_eq!(doc.a.si("a", Dimension::Pressure).unwrap(), 2.5e6);
        assert!((doc.b.si("b", Dimension::Pressure).unwrap() - 300.0 * PSI).abs() < 1e-9);
        let err = doc
            .b
            .si("loading.confining", Dimension::Length)
            .unwrap_err();
        assert!(err.to_string().contains("loading.confining"), "{err}");
    }

    #[test]
    fn pressures_in_messages_are_restated_in_the_chosen_unit() {
        let psi = Unit::parse("psi").unwrap();
        let text = "sigma3 2.068 MPa to 2.095 MPa (-1.5e3 MPa); 3 MPas are not a unit";
        assert_eq!(
            restate_pressures(text, psi),
            "sigma3 299.9 psi to 303.9 psi (-217557 psi); 3 MPas are not a unit"
        );
        let mpa = Unit::parse("MPa").unwrap();
        assert_eq!(restate_pressures(text, mpa), text);
    }

    #[test]
    fn decimal_commas_are_read_and_thousands_separators_refused() {
        let d = parse_quantity("--diameter", "25,4mm", Dimension::Length).unwrap();
        assert!((d - 0.0254).abs() < 1e-15);
        assert_eq!(
            parse_quantity("--confining", "2,5 MPa", Dimension::Pressure).unwrap(),
            2.5e6
        );
        for ambiguous in ["1,000 psi", "1,2,3 psi", "1.2,5 psi"] {
            let err = parse_quantity("--confining", ambiguous, Dimension::Pressure).unwrap_err();
            assert!(err.to_string().contains("number"), "{ambiguous}: {err}");
        }
    }

    #[test]
    fn exact_quantities_read_back_to_the_same_si_value() {
        let mpa = Unit::parse("MPa").unwrap();
        for si in [61_755_443.636_642_374, 4e7, 1.0 / 3.0 * 1e7, 6.894_757e6] {
            let q = QuantityValue::exact_in(si, mpa);
            assert_eq!(q.si("x", Dimension::Pressure).unwrap(), si, "{q:?}");
        }
        assert_eq!(
            QuantityValue::exact_in(4e7, mpa),
            QuantityValue::Text("40 MPa".into())
        );
    }

    #[test]
    fn bare_numbers_where_si_makes_no_sense_are_refused() {
        let bare = |v: f64, d| QuantityValue::Si(v).si("loading.confining", d);
        let err = bare(300.0, Dimension::Pressure).unwrap_err().to_string();
        assert!(
            err.contains("loading.confining")
                && err.contains("300 Pa")
                && err.contains("\"300 psi\""),
            "{err}"
        );
        assert!(
            bare(25.4, Dimension::Length)
                .unwrap_err()
                .to_string()
                .contains("25.4 m ")
        );
        assert_eq!(bare(0.0, Dimension::Pressure).unwrap(), 0.0);
        assert_eq!(bare(2.0e6, Dimension::Pressure).unwrap(), 2.0e6);
        assert_eq!(bare(0.0254, Dimension::Length).unwrap(), 0.0254);
        assert_eq!(bare(600.0, Dimension::Time).unwrap(), 600.0);
    }

    #[test]
    fn bad_quantities_name_the_parameter() {
        let err = parse_quantity("--diameter", "1 psi", Dimension::Length).unwrap_err();
        assert!(err.to_string().contains("--diameter"), "{err}");
        let err = parse_quantity("--height", "2", Dimension::Length).unwrap_err();
        assert!(
            err.to_string().contains("no unit") && err.to_string().contains("`2 mm`"),
            "{err}"
        );
        let err = parse_quantity("--confining", "300", Dimension::Pressure).unwrap_err();
        assert!(err.to_string().contains("`300 psi`"), "{err}");
        let err = parse_quantity("--height", "two inches", Dimension::Length).unwrap_err();
        assert!(err.to_string().contains("number"), "{err}");
        let err = Unit::parse("furlong").unwrap_err();
        assert!(err.to_string().contains("furlong"), "{err}");
    }
}
