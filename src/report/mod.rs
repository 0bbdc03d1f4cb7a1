//! Reports: SVG figures (plotters) and the summary outputs. The only module that uses
//! plotters. Every figure is a [`chart::Chart`] (or a grid of them) drawn by the one generic
//! chart helper; test `i` has colour [`palette::test_color`]`(i)` in every figure.

pub mod brittleness;
pub mod calibration;
pub mod chart;
pub mod envelope;
pub mod fidelity;
pub mod html;
pub mod mohr;
pub mod palette;
pub mod stress_strain;
pub mod study;
pub mod tables;
mod write;

pub use brittleness::brittleness_svg;
pub use chart::{Band, Chart, LegendCorner, Mark, Note, Series, series_chart};
pub use envelope::envelope_svg;
pub use mohr::mohr_svg;
pub use stress_strain::stress_strain_svg;
pub use write::{FIGURE_FILES, HTML_FILE, SUMMARY_FILE, TABLE_FILE, write_report};

/// A number to four significant digits, without float noise (`12.35`, `0.0001235`, `1235`).
fn significant(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let decimals = (3 - value.abs().log10().floor() as i32).max(0) as usize;
    format!("{value:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::significant;

    #[test]
    fn four_significant_digits() {
        assert_eq!(significant(12.3456), "12.35");
        assert_eq!(significant(0.000123456), "0.0001235");
        assert_eq!(significant(123456.0), "123456");
        assert_eq!(significant(-4.0), "-4.000");
        assert_eq!(significant(0.0), "0");
    }
}
