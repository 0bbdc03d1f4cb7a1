//! Numbers for people: four significant figures with the unit, and pressures in messages
//! restated in the unit a user chose.

use super::{Dimension, Unit};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::PSI;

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
}
