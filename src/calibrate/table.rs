//! The comparison table of a calibration (like the source study's Table 4.4): each peak
//! target, the peak predicted at a pressure left out of the fit, then UCS, friction
//! coefficient, E and nu, each with its role in the calibration; as Markdown (`table.md`),
//! CSV (`table.csv`) and for the HTML report.

use super::outputs::{Summary, TargetRow};
use crate::report::tables::{Cell, Table};
use crate::units::{Dimension, show};

/// One row of the comparison table: property, unit, lab, DEM (in the unit shown) and its
/// role in the calibration.
struct Row {
    name: &'static str,
    unit: &'static str,
    /// What follows the unit in the label (` at sigma3 = 2.068 MPa`).
    qualifier: String,
    lab: Option<f64>,
    dem: Option<f64>,
    role: String,
}

/// The comparison table: each peak target, the out-of-sample peak, then UCS, friction coefficient, E and nu with
/// whether the calibration aimed at them.
fn table_rows(s: &Summary) -> Vec<Row> {
    let mpa = |v: Option<f64>| v.map(|x| x / 1e6);
    let gpa = |v: Option<f64>| v.map(|x| x / 1e9);
    let tolerance = format!("target (tolerance {:.1} %)", 100.0 * s.tolerance);
    let weighted = |w: f64| match w {
        0.0 => "not a target".to_string(),
        w => format!("target (weight {w})"),
    };
    let envelope = |w: f64| match w {
        0.0 => "not a target: follows from the peaks' envelope".to_string(),
        w => weighted(w),
    };
    let peak = |t: &TargetRow, role: &str| Row {
        name: "Peak sigma1",
        unit: "MPa",
        qualifier: format!(
            " at sigma3 = {}",
            show(t.confining_pressure_pa, Dimension::Pressure)
        ),
        lab: Some(t.lab_peak_pa / 1e6),
        dem: Some(t.dem_peak_pa / 1e6),
        role: role.to_string(),
    };
    let mut rows: Vec<Row> = s.targets.iter().map(|t| peak(t, &tolerance)).collect();
    rows.extend(
        s.out_of_sample
            .iter()
            .map(|t| peak(t, "out of sample: left out of the fit, predicted")),
    );
    let w = s.target_weights;
    rows.extend([
        Row {
            name: "UCS",
            qualifier: String::new(),
            unit: "MPa",
            lab: mpa(s.lab.ucs_pa),
            dem: mpa(s.dem.ucs_pa),
            role: envelope(w.ucs),
        },
        Row {
            name: "Friction coefficient",
            qualifier: String::new(),
            unit: "",
            lab: s.lab.friction_coefficient,
            dem: s.dem.friction_coefficient,
            role: envelope(w.friction_coefficient),
        },
        Row {
            name: "Young's modulus",
            qualifier: String::new(),
            unit: "GPa",
            lab: gpa(s.lab.youngs_modulus_pa),
            dem: gpa(s.dem.youngs_modulus_pa),
            role: weighted(w.youngs_modulus),
        },
        Row {
            name: "Poisson's ratio",
            qualifier: String::new(),
            unit: "",
            lab: s.lab.poisson_ratio,
            dem: s.dem.poisson_ratio,
            role: weighted(w.poisson_ratio),
        },
    ]);
    rows
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "n/a".into(), |x| format!("{x:.4}"))
}

fn error_cell(lab: Option<f64>, dem: Option<f64>) -> String {
    match (lab, dem) {
        (Some(l), Some(d)) if l != 0.0 => format!("{:.2}", 100.0 * (d / l - 1.0)),
        _ => "n/a".into(),
    }
}

impl Row {
    fn label(&self) -> String {
        if self.unit.is_empty() {
            format!("{}{}", self.name, self.qualifier)
        } else {
            format!("{} ({}){}", self.name, self.unit, self.qualifier)
        }
    }
}

/// The comparison table for the HTML report.
pub(crate) fn comparison_table(s: &Summary) -> Table {
    Table {
        header: ["Property", "Lab", "DEM", "Error (%)", "Role"]
            .map(String::from)
            .to_vec(),
        rows: table_rows(s)
            .into_iter()
            .map(|row| {
                vec![
                    Cell::Text(row.label()),
                    Cell::Text(cell(row.lab)),
                    Cell::Text(cell(row.dem)),
                    Cell::Text(error_cell(row.lab, row.dem)),
                    Cell::Text(row.role),
                ]
            })
            .collect(),
    }
}

/// `table.md`: the Table 4.4-style comparison, with each row's role in the calibration.
pub fn table_markdown(s: &Summary) -> String {
    let mut out =
        String::from("| Property | Lab | DEM | Error (%) | Role |\n|---|---|---|---|---|\n");
    for row in table_rows(s) {
        out += &format!(
            "| {} | {} | {} | {} | {} |\n",
            row.label(),
            cell(row.lab),
            cell(row.dem),
            error_cell(row.lab, row.dem),
            row.role
        );
    }
    out += &format!("\nStatus: `{:?}`: {}.\n", s.status, s.status_note);
    out
}

/// `table.csv`: the same table, one row per property.
pub fn table_csv(s: &Summary) -> String {
    let mut out = String::from("property,unit,lab,dem,error_percent,role\n");
    for row in table_rows(s) {
        out += &format!(
            "\"{}{}\",{},{},{},{},\"{}\"\n",
            row.name,
            row.qualifier,
            row.unit,
            cell(row.lab),
            cell(row.dem),
            error_cell(row.lab, row.dem),
            row.role
        );
    }
    out
}
