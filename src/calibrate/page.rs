//! `report.html` of a calibration: status, the comparison table with each row's role, the
//! calibrated values with their units, warnings, figures, and the inputs.

use super::config::Calibration;
use super::outputs::Summary;
use super::table::comparison_table;
use super::targets::LabTargets;
use crate::report::html::{Block, Page};
use crate::units::{Dimension, show, sig4};

/// The calibration's HTML page.
pub fn calibration_page(
    cal: &Calibration,
    lab: &LabTargets,
    s: &Summary,
    figures: &[(&str, String)],
) -> Page {
    let mut blocks = vec![
        Block::Text(format!("Status: {:?}: {}.", s.status, s.status_note)),
        Block::Table(comparison_table(s)),
        Block::Heading("Calibrated values".into()),
        Block::List(
            s.parameters
                .iter()
                .map(|(name, &v)| format!("{name} = {}", with_unit(name, v)))
                .collect(),
        ),
    ];
    if !s.warnings.is_empty() {
        blocks.push(Block::Heading("Warnings".into()));
        blocks.push(Block::List(s.warnings.clone()));
    }
    blocks.push(Block::Heading("Figures".into()));
    blocks.extend(figures.iter().map(|(name, svg)| Block::Figure {
        caption: (*name).into(),
        svg: svg.clone(),
    }));
    blocks.push(Block::Heading("Inputs".into()));
    let replayed = match s.replayed_runs {
        0 => String::new(),
        n => format!(" ({n} replayed from the run log)"),
    };
    blocks.push(Block::List(vec![
        format!("config: {}", cal.config_path.display()),
        format!(
            "method {:?}, fidelity {:?}, {} packing(s) per confining pressure, tolerance {} %",
            s.method,
            cal.fidelity,
            cal.seeds.len(),
            sig4(100.0 * s.tolerance)
        ),
        format!(
            "{} DEM runs{replayed}, {} s of run time",
            s.dem_runs,
            sig4(s.run_time_s)
        ),
    ]));
    blocks.push(Block::Details {
        summary: format!("lab records ({})", lab.curves.len()),
        lines: lab.curves.iter().map(|c| c.source.clone()).collect(),
    });
    Page {
        title: format!("Calibration: {}", cal.config_path.display()),
        blocks,
    }
}

/// A calibrated parameter (SI) with its unit, named by its field.
fn with_unit(name: &str, si: f64) -> String {
    if name.ends_with("_strength") {
        show(si, Dimension::Pressure)
    } else if name.ends_with("parallel_bond.kn") {
        format!("{} N/m^3", sig4(si))
    } else if name.ends_with(".kn") {
        format!("{} N/m", sig4(si))
    } else if name.ends_with(".density") {
        format!("{} kg/m^3", sig4(si))
    } else {
        format!("{} (dimensionless)", sig4(si))
    }
}

#[cfg(test)]
mod tests {
    use super::with_unit;

    #[test]
    fn parameters_carry_the_unit_of_their_field() {
        assert_eq!(
            with_unit("hydrostone.parallel_bond.normal_strength", 6.175e7),
            "61.75 MPa"
        );
        assert_eq!(
            with_unit("hydrostone.parallel_bond.kn", 6.56e12),
            "6.560e12 N/m^3"
        );
        assert_eq!(with_unit("sand.kn", 2e7), "2.000e7 N/m");
        assert_eq!(with_unit("sand.friction", 0.5), "0.5 (dimensionless)");
    }
}
