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
