//! Quantities: a number with its unit (`"25.4 mm"`, `"300 psi"`), as typed on the command line
//! or written in a TOML file, checked for its dimension and its range.

use super::{Dimension, Unit};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::PSI;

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
