//! The results of an analysis as a table and as lines of text, in the user's stress unit:
//! one definition for the terminal table, `tests.csv` and the HTML report.

use crate::analysis::result::{Analysis, Envelope, ModulusMethod, TestResult};
use crate::units::{StressUnits, Unit, restate_pressures};

/// One cell: text, or a number printed with a fixed number of decimals in text and in full
/// in CSV.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Text (a name, or `-` for a missing value).
    Text(String),
    /// A number and the decimals it is shown with.
    Number(f64, usize),
}

impl Cell {
    /// The cell as shown to people.
    pub fn shown(&self) -> String {
        match self {
            Cell::Text(t) => t.clone(),
            Cell::Number(v, decimals) => format!("{v:.decimals$}"),
        }
    }

    /// The cell in CSV: numbers in full, text quoted where it holds a comma or a quote.
    fn csv(&self) -> String {
        match self {
            Cell::Number(v, _) => format!("{v}"),
            Cell::Text(t) if t.contains([',', '"', '\n']) => {
                format!("\"{}\"", t.replace('"', "\"\""))
            }
            Cell::Text(t) => t.clone(),
        }
    }
}

/// A table with its header (units named in each column's title).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column titles.
    pub header: Vec<String>,
    /// Rows of cells, as many as the header.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// The table as aligned text: the first column left-aligned, the others right-aligned.
    pub fn text(&self) -> String {
        let widths: Vec<usize> = (0..self.header.len())
            .map(|c| {
                self.rows
                    .iter()
                    .map(|r| r[c].shown().chars().count())
                    .chain([self.header[c].chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |cells: Vec<String>| {
            let padded: Vec<String> = cells
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(c, (text, &w))| match c {
                    0 => format!("{text:<w$}"),
                    _ => format!("{text:>w$}"),
                })
                .collect();
            padded.join("  ").trim_end().to_string() + "\n"
        };
        let mut out = line(self.header.clone());
        for row in &self.rows {
            out += &line(row.iter().map(Cell::shown).collect());
        }
        out
    }

    /// The table as CSV (numbers in full precision).
    pub fn csv(&self) -> String {
        let mut out = self.header.join(",") + "\n";
        for row in &self.rows {
            out += &(row.iter().map(Cell::csv).collect::<Vec<_>>().join(",") + "\n");
        }
        out
    }
}

/// The per-test table: name, sigma3, peak deviator, sigma1, strain at the peak, E and nu by
/// the `linear_auto` method, residual; stresses in `units`, E in GPa or ksi.
pub fn test_table(analysis: &Analysis, units: StressUnits) -> Table {
    let u = units.unit();
    let e_unit = modulus_unit(units);
    let stress = |pa: f64| Cell::Number(u.from_si(pa), 1);
    let names = short_names(analysis.tests.iter().map(|t| t.source.as_str()));
    let rows = analysis
        .tests
        .iter()
        .zip(names)
        .map(|(t, name)| {
            vec![
                Cell::Text(name),
                stress(t.confining_pressure_pa),
                stress(t.peak.deviator_stress_pa),
                stress(t.peak.sigma1_pa),
                Cell::Number(100.0 * t.peak.axial_strain, 3),
                modulus_cell(t, e_unit),
                poisson_cell(t),
                t.residual
                    .deviator_stress_pa
                    .map_or(Cell::Text("-".into()), stress),
            ]
        })
        .collect();
    Table {
        header: vec![
            "test".into(),
            format!("sigma3 ({u})"),
            format!("q peak ({u})"),
            format!("sigma1 peak ({u})"),
            "axial strain at peak (%)".into(),
            format!("E ({e_unit})"),
            "nu".into(),
            format!("q residual ({u})"),
        ],
        rows,
    }
}

/// What the E and nu columns of [`test_table`] are.
pub const MODULUS_NOTE: &str = "E, nu: linear_auto (least squares over the most linear part of the loading curve, ASTM D7012); the JSON lists every method with its window";

/// GPa for MPa tables, ksi for psi tables.
fn modulus_unit(units: StressUnits) -> Unit {
    let symbol = match units {
        StressUnits::Psi => "ksi",
        StressUnits::Mpa => "GPa",
    };
    Unit::parse(symbol).expect("ksi and GPa are in the unit table")
}

fn modulus_cell(t: &TestResult, unit: Unit) -> Cell {
    t.youngs_modulus
        .iter()
        .find(|m| m.method == ModulusMethod::LinearAuto)
        .map_or(Cell::Text("-".into()), |m| {
            let e = unit.from_si(m.value_pa);
            Cell::Number(e, if e < 100.0 { 2 } else { 0 })
        })
}

fn poisson_cell(t: &TestResult) -> Cell {
    t.poisson_ratio
        .iter()
        .find(|p| p.method == ModulusMethod::LinearAuto)
        .map_or(Cell::Text("-".into()), |p| Cell::Number(p.value, 3))
}

/// Test names for tables: each source's file name, or the whole source where two file names
/// are the same.
pub fn short_names<'a>(sources: impl Iterator<Item = &'a str> + Clone) -> Vec<String> {
    let file_name = |s: &'a str| {
        std::path::Path::new(s)
            .file_name()
            .map_or(s.to_string(), |n| n.to_string_lossy().into_owned())
    };
    let names: Vec<String> = sources.clone().map(file_name).collect();
    sources
        .zip(&names)
        .map(|(source, name)| {
            if names.iter().filter(|n| *n == name).count() > 1 {
                source.to_string()
            } else {
                name.clone()
            }
        })
        .collect()
}

/// The envelopes in words: Mohr-Coulomb with its intervals and alternatives, Hoek-Brown,
/// then the fit warnings (each `warning: ...`).
pub fn envelope_lines(env: &Envelope, units: StressUnits) -> Vec<String> {
    let u = units.unit();
    let s = |pa: f64| format!("{:.1}", u.from_si(pa));
    let mut out = Vec::new();
    if let Some(mc) = &env.mohr_coulomb {
        out.push(format!(
            "Mohr-Coulomb ({}): UCS {} {u}, n {:.3}, f {:.3}, phi {:.1} deg, c {} {u}, r2 {:.4}",
            mc.method,
            s(mc.ucs_pa),
            mc.n,
            mc.friction_coefficient,
            mc.friction_angle_deg,
            s(mc.cohesion_pa),
            mc.r2
        ));
        if let (Some(ucs), Some(n)) = (mc.ucs_ci95_pa, mc.n_ci95) {
            out.push(format!(
                "  95 % intervals: UCS [{}, {}] {u}, n [{:.3}, {:.3}]",
                s(ucs[0]),
                s(ucs[1]),
                n[0],
                n[1]
            ));
        }
    }
    for mc in &env.mohr_coulomb_alternatives {
        let assumption = if mc.method == "through_origin" {
            ", cohesionless by assumption"
        } else {
            ""
        };
        out.push(format!(
            "Mohr-Coulomb ({}{assumption}): UCS {} {u}, f {:.3}, phi {:.1} deg",
            mc.method,
            s(mc.ucs_pa),
            mc.friction_coefficient,
            mc.friction_angle_deg
        ));
    }
    for hb in env.hoek_brown.iter().chain(&env.hoek_brown_alternatives) {
        out.push(match (hb.sigma_ci_pa, hb.mi) {
            (Some(sci), Some(mi)) => format!(
                "Hoek-Brown ({}): sigma_ci {} {u}, mi {:.2}",
                hb.method,
                s(sci),
                mi
            ),
            _ => format!("Hoek-Brown ({}): no values", hb.method),
        });
        out.extend(
            hb.warnings
                .iter()
                .map(|w| format!("  warning: {}", restate_pressures(w, u))),
        );
    }
    out.extend(
        env.warnings
            .iter()
            .map(|w| format!("warning: {}", restate_pressures(w, u))),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_file_names_unless_two_are_the_same() {
        let names =
            short_names(["a/x/h_300psi.txt", "a/y/h_300psi.txt", "b/h_1000psi.txt"].into_iter());
        assert_eq!(
            names,
            ["a/x/h_300psi.txt", "a/y/h_300psi.txt", "h_1000psi.txt"]
        );
    }

    #[test]
    fn text_aligns_and_csv_keeps_full_numbers() {
        let table = Table {
            header: vec!["test".into(), "q (MPa)".into()],
            rows: vec![
                vec![Cell::Text("a, b".into()), Cell::Number(12.3456, 1)],
                vec![Cell::Text("c".into()), Cell::Text("-".into())],
            ],
        };
        assert_eq!(
            table.text(),
            "test  q (MPa)\na, b     12.3\nc           -\n"
        );
        assert_eq!(table.csv(), "test,q (MPa)\n\"a, b\",12.3456\nc,-\n");
    }
}
