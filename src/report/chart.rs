//! The generic x-y chart every figure is drawn with: title, axis labels (with their units),
//! named series with colours, an optional confidence band, text notes and a legend.
//! Later figures (lab and DEM curves overlaid, calibration error, Pareto fronts) describe
//! themselves as a [`Chart`] instead of repeating plotters boilerplate.

mod fine;
mod layout;
#[cfg(test)]
pub(super) mod testkit;

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::fmt::Display;

/// Pixel size (width, height) of a single-chart figure.
pub const FIGURE_SIZE: (u32, u32) = (960, 640);

/// Relative padding added on each side of the data range.
const PADDING: f64 = 0.05;

/// Half the width of a bar, in x-axis units (bars sit on categories 0, 1, 2...).
const BAR_HALF_WIDTH: f64 = 0.35;

/// Most tick labels per axis (plotters picks 1, 2 or 5 times a power of ten as the step).
const TICKS: usize = 11;

/// Line width of line-like marks and radius of markers, pixels.
const LINE_WIDTH: u32 = 2;
const MARKER_RADIUS: u32 = 5;

/// Font size of notes, pixels.
const NOTE_FONT_SIZE: u32 = 14;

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

/// Where the legend box goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendCorner {
    /// The first corner of the plotting area, in the order upper right, upper left, lower
    /// right, lower left, where the box covers no line, marker, bar, band edge or note; right
    /// of the plotting area (which narrows to make room) when every corner would.
    Free,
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
    /// The x axis counts something (runs, tests): ticks are labelled at whole numbers only.
    pub integer_x: bool,
    /// Legend position; `None` draws no legend.
    pub legend: Option<LegendCorner>,
}

/// Renders a drawing function onto an SVG of `size` pixels and returns the SVG text, its
/// solid lines at sub-pixel precision (see `fine`).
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
    Ok(fine::expand(&svg))
}

/// Renders one chart as an SVG figure of [`FIGURE_SIZE`].
pub fn series_chart(chart: &Chart) -> Result<String> {
    render_svg(FIGURE_SIZE, |root| draw_chart(root, chart))
}

/// Draws a chart onto a drawing area (a whole figure or one panel of it).
pub fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &Chart) -> Result<()> {
    check_finite(chart)?;
    let (x, y) = data_ranges(chart)?;
    let plan = layout::plan(area.dim_in_pixel(), chart, x, y)?;
    let (x, y) = (plan.x, plan.y);
    let fail = |e| plot_error(&chart.title, e);
    let mut ctx = builder(area, &chart.title, plan.right_margin)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(fail)?;
    draw_mesh(&mut ctx, chart, x, y).map_err(fail)?;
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
    let frame = layout::Frame::of(&ctx, x, y);
    for series in &chart.series {
        draw_series(&mut ctx, series, &frame).map_err(fail)?;
    }
    for note in &chart.notes {
        let style = ("sans-serif", NOTE_FONT_SIZE)
            .into_font()
            .color(&note.color);
        ctx.draw_series(std::iter::once(Text::new(
            note.text.clone(),
            note.at,
            style,
        )))
        .map_err(fail)?;
    }
    if let Some(position) = plan.legend {
        let position = position.resolve(ctx.plotting_area().dim_in_pixel());
        ctx.configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", layout::LEGEND_FONT_SIZE))
            .legend_area_size(layout::LEGEND_KEY_WIDTH)
            .margin(layout::LEGEND_MARGIN)
            .draw()
            .map_err(fail)?;
    }
    Ok(())
}

/// Maps a plotters error to a triax error naming the figure.
pub fn plot_error(figure: &str, error: impl Display) -> Error {
    Error::analysis(format!("figure `{figure}`"), error.to_string())
}

/// The chart builder with the house layout: title, margins, label areas, and `right_margin`
/// extra pixels right of the plotting area (room for a legend outside it).
fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    right_margin: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .margin_right(16 + right_margin)
        .x_label_area_size(56)
        .y_label_area_size(84);
    builder
}

/// The coordinate system of every chart: f64 on both axes.
type Coords = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// Axis descriptions, grid and tick labels: at most [`TICKS`] per axis, each axis printed
/// with the decimals its ticks need and never as "-0"; category names, or whole numbers
/// only, on the x axis where the chart asks for them.
fn draw_mesh<DB: DrawingBackend>(
    ctx: &mut ChartContext<'_, DB, Coords>,
    chart: &Chart,
    x: (f64, f64),
    y: (f64, f64),
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x_decimals, y_decimals) = (tick_decimals(x), tick_decimals(y));
    let x_text = |v: &f64| {
        if !chart.x_categories.is_empty() {
            category_name(&chart.x_categories, *v)
        } else if chart.integer_x {
            whole_number(*v)
        } else {
            tick_label(*v, x_decimals)
        }
    };
    let y_text = |v: &f64| tick_label(*v, y_decimals);
    let mut mesh = ctx.configure_mesh();
    mesh.x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(238, 238, 238))
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_label_formatter(&x_text)
        .y_label_formatter(&y_text);
    if !chart.x_categories.is_empty() {
        mesh.x_labels(chart.x_categories.len()).disable_x_mesh();
    }
    mesh.draw()
}

/// The decimals that print every tick plotters puts on `range` exactly (0 for a step of 1, 2
/// or 5 times a power of ten of at least 1; 1 for 0.1, 0.2, 0.5; ...).
fn tick_decimals((low, high): (f64, f64)) -> usize {
    let ticks = RangedCoordf64::from(low..high).key_points(TICKS);
    (0..MAX_DECIMALS)
        .find(|&d| {
            let scale = 10f64.powi(d as i32);
            ticks
                .iter()
                .all(|t| ((t * scale).round() - t * scale).abs() < 1e-6)
        })
        .unwrap_or(MAX_DECIMALS)
}

/// Most decimals a tick label gets.
const MAX_DECIMALS: usize = 9;

/// A tick value with `decimals` decimals; one that rounds to zero prints as zero, unsigned.
fn tick_label(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        format!("{:.decimals$}", 0.0)
    } else {
        text
    }
}

/// A whole-number tick as an integer; nothing between whole numbers.
fn whole_number(value: f64) -> String {
    if (value - value.round()).abs() < 1e-9 {
        tick_label(value, 0)
    } else {
        String::new()
    }
}

fn draw_series<'a, DB: DrawingBackend + 'a>(
    ctx: &mut ChartContext<'a, DB, Coords>,
    series: &Series,
    frame: &layout::Frame,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let color = series.color;
    let line = color.stroke_width(LINE_WIDTH);
    let points = series.points.iter().copied();
    let annotation = match series.mark {
        Mark::Line => {
            let placeholder = (series.points.len() > 1).then(|| {
                let pixels = series.points.iter().map(|&p| frame.pixel(p));
                let text = fine::placeholder(pixels, LINE_WIDTH);
                Text::new(
                    text,
                    series.points[0],
                    ("sans-serif", 1).into_font().color(&color),
                )
            });
            ctx.draw_series(placeholder)?
        }
        Mark::Dashed => ctx.draw_series(DashedLineSeries::new(points, 8, 5, line))?,
        Mark::Dotted => ctx.draw_series(DottedLineSeries::new(points, 0, 5, move |c| {
            Circle::new(c, 1, color.filled())
        }))?,
        Mark::Markers => {
            ctx.draw_series(points.map(|p| Circle::new(p, MARKER_RADIUS, color.filled())))?
        }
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
            annotation.legend(move |(x, y)| Circle::new((x + 10, y), MARKER_RADIUS, color.filled()))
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

/// The category name at an integer x, or nothing between categories.
fn category_name(categories: &[String], x: f64) -> String {
    let k = x.round();
    if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < categories.len() {
        categories[k as usize].clone()
    } else {
        String::new()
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
        let (x2, y2) = layout::equalise_scales(FIGURE_SIZE, &chart, 0, x, y).unwrap();
        // x spans more data per pixel here, so only the top of y is raised.
        assert_eq!((x2, y2.0), (x, y.0));
        let (w, h) = layout::measure(FIGURE_SIZE, &chart.title, 0, x2, y2)
            .unwrap()
            .spans();
        let ratio = ((x2.1 - x2.0) / w) / ((y2.1 - y2.0) / h);
        assert!((ratio - 1.0).abs() < 1e-12, "{ratio}");
    }

    #[test]
    fn ticks_get_the_decimals_their_step_needs_and_never_a_minus_zero() {
        // Steps of 1000, 0.1 and 0.02 (plotters' choice for at most 11 ticks).
        assert_eq!(tick_decimals((-300.0, 8300.0)), 0);
        assert_eq!(tick_decimals((-1.05, 0.05)), 1);
        assert_eq!(tick_decimals((0.0, 0.2)), 2);
        assert_eq!(tick_label(-1e-17, 1), "0.0");
        assert_eq!(tick_label(-0.04, 1), "0.0");
        assert_eq!(tick_label(-0.06, 1), "-0.1");
        assert_eq!(tick_label(2000.0, 0), "2000");
        assert_eq!(whole_number(4.0), "4");
        assert_eq!(whole_number(-1e-12), "0");
        assert_eq!(whole_number(4.5), "");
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
