//! The generic x-y chart every figure is drawn with: title, axis labels (with their units),
//! named series with colours, an optional confidence band, text notes and a legend.
//! Later figures (lab and DEM curves overlaid, calibration error, Pareto fronts) describe
//! themselves as a [`Chart`] instead of repeating plotters boilerplate.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::fmt::Display;

/// Pixel size (width, height) of a single-chart figure.
pub const FIGURE_SIZE: (u32, u32) = (960, 640);

/// Relative padding added on each side of the data range.
const PADDING: f64 = 0.05;

/// Half the width of a bar, in x-axis units (bars sit on categories 0, 1, 2...).
const BAR_HALF_WIDTH: f64 = 0.35;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Solid line through the points.
    Line,
    /// Dashed line through the points.
    Dashed,
    /// Dotted line through the points.
    Dotted,
    /// A filled circle at each point.
    Markers,
    /// A bar from y = 0 to each point, centred on its x (for category axes).
    Bars,
}

/// One named data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Name shown in the legend and used in error messages.
    pub name: String,
    /// Whether the series gets a legend entry.
    pub in_legend: bool,
    /// Colour.
    pub color: RGBColor,
    /// How it is drawn.
    pub mark: Mark,
    /// The points (x, y), in the units of the axis labels.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series with a legend entry.
    pub fn new(
        name: impl Into<String>,
        color: RGBColor,
        mark: Mark,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Series {
            name: name.into(),
            in_legend: true,
            color,
            mark,
            points,
        }
    }

    /// The same series without a legend entry.
    pub fn unlisted(self) -> Self {
        Series {
            in_legend: false,
            ..self
        }
    }
}

/// A shaded band between a lower and an upper curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Name shown in the legend.
    pub name: String,
    /// Colour (drawn translucent).
    pub color: RGBColor,
    /// The band as (x, low, high) triples in increasing x, in the units of the axis labels.
    pub points: Vec<(f64, f64, f64)>,
}

/// A text written at a data position (e.g. "n/a" where a value is missing).
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// The text.
    pub text: String,
    /// Where its upper-left corner goes, in data units.
    pub at: (f64, f64),
    /// Text colour.
    pub color: RGBColor,
}

/// Where the legend box goes inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendCorner {
    /// Upper left corner.
    UpperLeft,
    /// Upper right corner.
    UpperRight,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
}

/// Everything one x-y chart shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Chart {
    /// Title above the chart.
    pub title: String,
    /// X-axis label, with its unit, e.g. "Axial strain (%)".
    pub x_label: String,
    /// Y-axis label, with its unit, e.g. "Deviator stress q (MPa)".
    pub y_label: String,
    /// Data series, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Optional band, drawn under the series.
    pub band: Option<Band>,
    /// Text notes.
    pub notes: Vec<Note>,
    /// X range (low, high) to show at least; the data are always shown in full.
    pub x_range: Option<(f64, f64)>,
    /// Y range (low, high) to show at least; the data are always shown in full.
    pub y_range: Option<(f64, f64)>,
    /// Same scale on both axes (circles stay round): the upper end of one range is raised.
    pub equal_aspect: bool,
    /// Category names: when set, x = 0, 1, 2... are labelled with these names.
    pub x_categories: Vec<String>,
    /// Legend position; `None` draws no legend.
    pub legend: Option<LegendCorner>,
}

/// Renders a drawing function onto an SVG of `size` pixels and returns the SVG text.
pub fn render_svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error("svg", e))?;
        draw(&root)?;
        root.present().map_err(|e| plot_error("svg", e))?;
    }
    Ok(svg)
}

/// Renders one chart as an SVG figure of [`FIGURE_SIZE`].
pub fn series_chart(chart: &Chart) -> Result<String> {
    render_svg(FIGURE_SIZE, |root| draw_chart(root, chart))
}

/// Draws a chart onto a drawing area (a whole figure or one panel of it).
pub fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &Chart) -> Result<()> {
    check_finite(chart)?;
    let (mut x, mut y) = data_ranges(chart)?;
    if chart.equal_aspect {
        (x, y) = equalise_scales(area.dim_in_pixel(), chart, x, y)?;
    }
    let fail = |e| plot_error(&chart.title, e);
    let mut ctx = builder(area, &chart.title)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(fail)?;

    let category_label = |v: &f64| category_name(&chart.x_categories, *v);
    let mut mesh = ctx.configure_mesh();
    mesh.x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(238, 238, 238));
    if !chart.x_categories.is_empty() {
        mesh.x_labels(chart.x_categories.len())
            .x_label_formatter(&category_label)
            .disable_x_mesh();
    }
    mesh.draw().map_err(fail)?;

    if let Some(band) = &chart.band {
        let outline: Vec<(f64, f64)> = band
            .points
            .iter()
            .map(|&(x, _, high)| (x, high))
            .chain(band.points.iter().rev().map(|&(x, low, _)| (x, low)))
            .collect();
        let fill = band.color.mix(0.25).filled();
        ctx.draw_series(std::iter::once(Polygon::new(outline, fill)))
            .map_err(fail)?
            .label(band.name.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill));
    }
    for series in &chart.series {
        draw_series(&mut ctx, series).map_err(fail)?;
    }
    for note in &chart.notes {
        let style = ("sans-serif", 14).into_font().color(&note.color);
        ctx.draw_series(std::iter::once(Text::new(
            note.text.clone(),
            note.at,
            style,
        )))
        .map_err(fail)?;
    }
    let listed = chart.band.is_some() || chart.series.iter().any(|s| s.in_legend);
    if let (Some(corner), true) = (chart.legend, listed) {
        ctx.configure_series_labels()
            .position(legend_position(corner))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(fail)?;
    }
    Ok(())
}

/// Maps a plotters error to a triax error naming the figure.
pub fn plot_error(figure: &str, error: impl Display) -> Error {
    Error::analysis(format!("figure `{figure}`"), error.to_string())
}

/// The chart builder with the house layout: title, margins, label areas.
fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(84);
    builder
}

/// The coordinate system of every chart: f64 on both axes.
type Coords = Cartesian2d<RangedCoordf64, RangedCoordf64>;

fn draw_series<'a, DB: DrawingBackend + 'a>(
    ctx: &mut ChartContext<'a, DB, Coords>,
    series: &Series,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let color = series.color;
    let line = color.stroke_width(2);
    let points = series.points.iter().copied();
    let annotation = match series.mark {
        Mark::Line => ctx.draw_series(LineSeries::new(points, line))?,
        Mark::Dashed => ctx.draw_series(DashedLineSeries::new(points, 8, 5, line))?,
        Mark::Dotted => ctx.draw_series(DottedLineSeries::new(points, 0, 5, move |c| {
            Circle::new(c, 1, color.filled())
        }))?,
        Mark::Markers => ctx.draw_series(points.map(|p| Circle::new(p, 5, color.filled())))?,
        Mark::Bars => ctx.draw_series(points.map(|(x, y)| {
            Rectangle::new(
                [(x - BAR_HALF_WIDTH, 0.0), (x + BAR_HALF_WIDTH, y)],
                color.filled(),
            )
        }))?,
    };
    if !series.in_legend {
        return Ok(());
    }
    annotation.label(series.name.as_str());
    match series.mark {
        Mark::Line => {
            annotation.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line))
        }
        Mark::Dashed => annotation.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (8, 0)], line)
                + PathElement::new(vec![(13, 0), (20, 0)], line)
        }),
        Mark::Dotted => annotation.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + Circle::new((0, 0), 1, color.filled())
                + Circle::new((6, 0), 1, color.filled())
                + Circle::new((12, 0), 1, color.filled())
                + Circle::new((18, 0), 1, color.filled())
        }),
        Mark::Markers => {
            annotation.legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()))
        }
        Mark::Bars => annotation
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], color.filled())),
    };
    Ok(())
}

/// Rejects NaN and infinite values, naming the series and the point.
fn check_finite(chart: &Chart) -> Result<()> {
    let bad = |what: &str, index: usize| {
        Error::analysis(
            format!("figure `{}`", chart.title),
            format!("{what} has a non-finite value at point {index}"),
        )
    };
    for series in &chart.series {
        if let Some(i) = series
            .points
            .iter()
            .position(|&(x, y)| !(x.is_finite() && y.is_finite()))
        {
            return Err(bad(&format!("series `{}`", series.name), i));
        }
    }
    if let Some(band) = &chart.band {
        let finite = |&(x, low, high): &(f64, f64, f64)| {
            x.is_finite() && low.is_finite() && high.is_finite()
        };
        if let Some(i) = band.points.iter().position(|p| !finite(p)) {
            return Err(bad(&format!("band `{}`", band.name), i));
        }
    }
    if let Some(i) = chart
        .notes
        .iter()
        .position(|n| !(n.at.0.is_finite() && n.at.1.is_finite()))
    {
        return Err(bad("a note", i));
    }
    Ok(())
}

/// The x and y ranges: everything drawn plus the requested ranges, padded.
fn data_ranges(chart: &Chart) -> Result<((f64, f64), (f64, f64))> {
    let mut xs = Extent::default();
    let mut ys = Extent::default();
    for series in &chart.series {
        for &(x, y) in &series.points {
            xs.add(x);
            ys.add(y);
            if series.mark == Mark::Bars {
                ys.add(0.0);
            }
        }
    }
    for &(x, low, high) in chart.band.iter().flat_map(|b| &b.points) {
        xs.add(x);
        ys.add(low);
        ys.add(high);
    }
    for note in &chart.notes {
        xs.add(note.at.0);
        ys.add(note.at.1);
    }
    let (Some(x), Some(y)) = (xs.range(), ys.range()) else {
        return Err(Error::analysis(
            format!("figure `{}`", chart.title),
            "nothing to plot",
        ));
    };
    let y = padded(y, chart.y_range);
    let x = if chart.x_categories.is_empty() {
        padded(x, chart.x_range)
    } else {
        (-0.5, chart.x_categories.len() as f64 - 0.5)
    };
    Ok((x, y))
}

/// Running minimum and maximum.
#[derive(Default)]
struct Extent(Option<(f64, f64)>);

impl Extent {
    fn add(&mut self, v: f64) {
        self.0 = Some(match self.0 {
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
            None => (v, v),
        });
    }

    fn range(&self) -> Option<(f64, f64)> {
        self.0
    }
}

/// Merges the data range with a requested one and pads it; a zero-width range is widened.
fn padded((lo, hi): (f64, f64), wanted: Option<(f64, f64)>) -> (f64, f64) {
    let (lo, hi) = match wanted {
        Some((a, b)) => (lo.min(a), hi.max(b)),
        None => (lo, hi),
    };
    let span = hi - lo;
    let pad = if span > 0.0 {
        PADDING * span
    } else {
        PADDING * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// Raises the upper end of one range so that a unit spans the same pixels on both axes.
/// The plotting-area size is measured by laying the chart out once on a scratch SVG.
fn equalise_scales(
    size: (u32, u32),
    chart: &Chart,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<((f64, f64), (f64, f64))> {
    let mut scratch = String::new();
    let (width, height) = {
        let root = SVGBackend::with_string(&mut scratch, size).into_drawing_area();
        let ctx = builder(&root, &chart.title)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(|e| plot_error(&chart.title, e))?;
        ctx.plotting_area().dim_in_pixel()
    };
    let (width, height) = (f64::from(width.max(1)), f64::from(height.max(1)));
    let x_per_pixel = (x.1 - x.0) / width;
    let y_per_pixel = (y.1 - y.0) / height;
    Ok(if x_per_pixel > y_per_pixel {
        (x, (y.0, y.0 + x_per_pixel * height))
    } else {
        ((x.0, x.0 + y_per_pixel * width), y)
    })
}

/// The category name at an integer x, or nothing between categories.
fn category_name(categories: &[String], x: f64) -> String {
    let k = x.round();
    if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < categories.len() {
        categories[k as usize].clone()
    } else {
        String::new()
    }
}

fn legend_position(corner: LegendCorner) -> SeriesLabelPosition {
    match corner {
        LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
        LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
        LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle_chart() -> Chart {
        Chart {
            title: "probe".to_string(),
            series: vec![Series::new(
                "s",
                BLACK,
                Mark::Line,
                vec![(0.0, 0.0), (100.0, 10.0)],
            )],
            equal_aspect: true,
            ..Chart::default()
        }
    }

    #[test]
    fn ranges_cover_the_data_with_padding_and_widen_a_flat_range() {
        // Tolerance: a few ulps of the bounds (one multiply and one add each).
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
        assert!(close(padded((0.0, 10.0), None), (-0.5, 10.5)));
        // The requested range (0, 0) pulls the low end down to zero first.
        assert!(close(padded((2.0, 3.0), Some((0.0, 0.0))), (-0.15, 3.15)));
        // A single value is widened by 5 % of its magnitude, or of 1 near zero.
        assert!(close(padded((20.0, 20.0), None), (19.0, 21.0)));
        assert!(close(padded((0.0, 0.0), None), (-0.05, 0.05)));
    }

    #[test]
    fn equal_aspect_gives_the_same_units_per_pixel_on_both_axes() {
        let chart = circle_chart();
        let (x, y) = data_ranges(&chart).unwrap();
        let (x2, y2) = equalise_scales(FIGURE_SIZE, &chart, x, y).unwrap();
        // x spans more data per pixel here, so only the top of y is raised.
        assert_eq!((x2, y2.0), (x, y.0));
        let mut scratch = String::new();
        let root = SVGBackend::with_string(&mut scratch, FIGURE_SIZE).into_drawing_area();
        let ctx = builder(&root, &chart.title)
            .build_cartesian_2d(x2.0..x2.1, y2.0..y2.1)
            .unwrap();
        let (w, h) = ctx.plotting_area().dim_in_pixel();
        let ratio = ((x2.1 - x2.0) / f64::from(w)) / ((y2.1 - y2.0) / f64::from(h));
        assert!((ratio - 1.0).abs() < 1e-12, "{ratio}");
    }

    #[test]
    fn categories_label_only_integer_positions() {
        let names = vec!["#1".to_string(), "#2".to_string()];
        assert_eq!(category_name(&names, 1.0), "#2");
        assert_eq!(category_name(&names, 0.5), "");
        assert_eq!(category_name(&names, 2.0), "");
        assert_eq!(category_name(&names, -1.0), "");
    }

    #[test]
    fn a_legend_only_series_does_not_count_as_data() {
        let chart = Chart {
            series: vec![Series::new("key", BLACK, Mark::Dashed, vec![])],
            ..Chart::default()
        };
        let err = series_chart(&chart).unwrap_err();
        assert!(err.to_string().contains("nothing to plot"), "{err}");
    }
}
