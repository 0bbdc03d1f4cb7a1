//! Reports: SVG figures (plotters) and tables. The only module that uses plotters.

pub mod chart;
pub mod palette;

pub use chart::{Band, Chart, LegendCorner, Mark, Note, Series, series_chart};
