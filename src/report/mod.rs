//! Reports: SVG figures (plotters) and tables. The only module that uses plotters.
