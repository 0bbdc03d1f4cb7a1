//! Where a chart's parts go before anything is drawn: the plotting area of a layout (and the
//! unrounded pixel position of any data point in it), equal axis scales, and the legend box:
//! its size as plotters draws it, and the first corner where it covers nothing drawn.

use super::{
    BAR_HALF_WIDTH, Chart, Coords, LINE_WIDTH, LegendCorner, MARKER_RADIUS, Mark, NOTE_FONT_SIZE,
    builder, plot_error,
};
use crate::error::Result;
use plotters::prelude::*;

/// Legend text size, key column width and inner margin, pixels.
pub(super) const LEGEND_FONT_SIZE: u32 = 15;
pub(super) const LEGEND_KEY_WIDTH: u32 = 30;
pub(super) const LEGEND_MARGIN: u32 = 10;

/// Distance plotters keeps between a corner legend and the plotting area's edges, pixels.
const CORNER_OFFSET: i32 = 5;

/// Gap between the plotting area and a legend outside it, pixels.
const OUTSIDE_GAP: i32 = 12;

/// Width of a note's character, as a fraction of its font size (generous: notes must not be
/// hidden even in a wide font).
const NOTE_CHAR_WIDTH: f64 = 0.6;

/// The plotting area of a laid-out chart, and the data ranges its corners stand for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frame {
    /// Pixel position of the plotting area's upper-left corner.
    origin: (i32, i32),
    /// Width and height of the plotting area, pixels.
    pub size: (u32, u32),
    /// The data ranges on x and y.
    x: (f64, f64),
    y: (f64, f64),
    /// Pixel positions of the data points (x.0, y.0) and (x.1, y.1).
    low: (f64, f64),
    high: (f64, f64),
}

impl Frame {
    /// The frame of a built chart whose axes span `x` and `y`.
    pub fn of<DB: DrawingBackend>(
        ctx: &ChartContext<'_, DB, Coords>,
        x: (f64, f64),
        y: (f64, f64),
    ) -> Frame {
        let area = ctx.plotting_area();
        let (xs, ys) = area.get_pixel_range();
        let pixel = |p: (i32, i32)| (f64::from(p.0), f64::from(p.1));
        Frame {
            origin: (xs.start, ys.start),
            size: area.dim_in_pixel(),
            x,
            y,
            low: pixel(ctx.backend_coord(&(x.0, y.0))),
            high: pixel(ctx.backend_coord(&(x.1, y.1))),
        }
    }

    /// The pixel position of a data point before plotters rounds it down to whole pixels.
    pub fn pixel(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let along = |v: f64, (a, b): (f64, f64), low: f64, high: f64| {
            low + (v - a) / (b - a) * (high - low)
        };
        (
            along(x, self.x, self.low.0, self.high.0),
            along(y, self.y, self.low.1, self.high.1),
        )
    }

    /// Pixels spanned by the x and by the y range.
    pub fn spans(&self) -> (f64, f64) {
        (
            (self.high.0 - self.low.0).abs(),
            (self.high.1 - self.low.1).abs(),
        )
    }

    /// The same, relative to the plotting area's upper-left corner.
    fn local(&self, point: (f64, f64)) -> (f64, f64) {
        let (x, y) = self.pixel(point);
        (x - f64::from(self.origin.0), y - f64::from(self.origin.1))
    }
}

/// Lays a chart out on a scratch SVG of `size` pixels as [`super::draw_chart`] does and
/// returns its plotting area.
pub(super) fn measure(
    size: (u32, u32),
    title: &str,
    right_margin: u32,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<Frame> {
    let mut scratch = String::new();
    let root = SVGBackend::with_string(&mut scratch, size).into_drawing_area();
    let ctx = builder(&root, title, right_margin)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(|e| plot_error(title, e))?;
    Ok(Frame::of(&ctx, x, y))
}

/// Raises the upper end of one range so that a unit spans the same pixels on both axes.
pub(super) fn equalise_scales(
    size: (u32, u32),
    chart: &Chart,
    right_margin: u32,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<((f64, f64), (f64, f64))> {
    let (width, height) = measure(size, &chart.title, right_margin, x, y)?.spans();
    let (width, height) = (width.max(1.0), height.max(1.0));
    let x_per_pixel = (x.1 - x.0) / width;
    let y_per_pixel = (y.1 - y.0) / height;
    Ok(if x_per_pixel > y_per_pixel {
        (x, (y.0, y.0 + x_per_pixel * height))
    } else {
        ((x.0, x.0 + y_per_pixel * width), y)
    })
}

/// The axis ranges to draw, the pixels kept right of the plotting area for the legend, and
/// where the legend goes (`None`: no legend).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Plan {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub right_margin: u32,
    pub legend: Option<Place>,
}

/// A legend position: a plotters position inside the plotting area, or right of it.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Place {
    Inside(SeriesLabelPosition),
    Outside,
}

impl Place {
    /// The plotters position on a plotting area of `size` pixels.
    pub fn resolve(self, size: (u32, u32)) -> SeriesLabelPosition {
        match self {
            Place::Inside(position) => position,
            Place::Outside => SeriesLabelPosition::Coordinate(size.0 as i32 + OUTSIDE_GAP, 0),
        }
    }
}

/// Lays out a chart on `size` pixels with data ranges `x` and `y`.
pub(super) fn plan(size: (u32, u32), chart: &Chart, x: (f64, f64), y: (f64, f64)) -> Result<Plan> {
    let ranges = |right: u32| {
        if chart.equal_aspect {
            equalise_scales(size, chart, right, x, y)
        } else {
            Ok((x, y))
        }
    };
    let (x_in, y_in) = ranges(0)?;
    let inside = |legend| Plan {
        x: x_in,
        y: y_in,
        right_margin: 0,
        legend,
    };
    let labels = legend_labels(chart);
    let Some(corner) = chart.legend.filter(|_| !labels.is_empty()) else {
        return Ok(inside(None));
    };
    let box_size = legend_box(&labels);
    let position = match fixed_position(corner) {
        Some(position) => Some(position),
        None => free_corner(
            chart,
            &measure(size, &chart.title, 0, x_in, y_in)?,
            box_size,
        ),
    };
    if let Some(position) = position {
        return Ok(inside(Some(Place::Inside(position))));
    }
    let right_margin = (box_size.0 + 2 * OUTSIDE_GAP).max(0) as u32;
    let (x, y) = ranges(right_margin)?;
    Ok(Plan {
        x,
        y,
        right_margin,
        legend: Some(Place::Outside),
    })
}

/// The plotters position of a fixed corner; `None` for [`LegendCorner::Free`].
fn fixed_position(corner: LegendCorner) -> Option<SeriesLabelPosition> {
    match corner {
        LegendCorner::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
        LegendCorner::UpperRight => Some(SeriesLabelPosition::UpperRight),
        LegendCorner::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
        LegendCorner::LowerRight => Some(SeriesLabelPosition::LowerRight),
        LegendCorner::Free => None,
    }
}

/// The legend entries in the order plotters lists them: the band, then the listed series.
fn legend_labels(chart: &Chart) -> Vec<&str> {
    let band = chart.band.iter().map(|b| b.name.as_str());
    let listed = chart.series.iter().filter(|s| s.in_legend);
    band.chain(listed.map(|s| s.name.as_str())).collect()
}

/// Width and height of the legend box plotters draws for `labels`, pixels (plotters
/// estimates text widths from the font size alone, and so does this).
pub(super) fn legend_box(labels: &[&str]) -> (i32, i32) {
    let style: TextStyle = ("sans-serif", LEGEND_FONT_SIZE).into_font().into();
    let mut text = MultiLineText::<_, &str>::new((0, 0), &style);
    for label in labels {
        text.push_line(*label);
    }
    let (width, height) = text.estimate_dimension().unwrap_or((0, 0));
    let margin = LEGEND_MARGIN as i32;
    (
        width + LEGEND_KEY_WIDTH as i32 + 2 * margin,
        height + 2 * margin,
    )
}

/// An axis-aligned pixel rectangle, x0 <= x1, y0 <= y1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    fn spanning(a: (f64, f64), b: (f64, f64)) -> Rect {
        Rect {
            x0: a.0.min(b.0),
            y0: a.1.min(b.1),
            x1: a.0.max(b.0),
            y1: a.1.max(b.1),
        }
    }

    fn grown(self, by: f64) -> Rect {
        Rect {
            x0: self.x0 - by,
            y0: self.y0 - by,
            x1: self.x1 + by,
            y1: self.y1 + by,
        }
    }

    fn overlaps(&self, other: &Rect) -> bool {
        self.x0 <= other.x1 && other.x0 <= self.x1 && self.y0 <= other.y1 && other.y0 <= self.y1
    }

    /// Whether the segment from `a` to `b` passes through the rectangle (Liang-Barsky).
    fn crossed_by(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut enter, mut leave) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - self.x0),
            (dx, self.x1 - a.0),
            (-dy, a.1 - self.y0),
            (dy, self.y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else if p < 0.0 {
                enter = enter.max(q / p);
            } else {
                leave = leave.min(q / p);
            }
        }
        enter <= leave
    }
}

/// What a chart draws, in pixels relative to the plotting area: line segments (with their
/// half width) and filled rectangles (markers, bars, notes).
enum Shape {
    Segment((f64, f64), (f64, f64)),
    Patch(Rect),
}

fn shapes(chart: &Chart, frame: &Frame) -> Vec<Shape> {
    let mut out = Vec::new();
    let mut polyline = |points: &mut dyn Iterator<Item = (f64, f64)>| {
        let pixels: Vec<(f64, f64)> = points.map(|p| frame.local(p)).collect();
        out.extend(pixels.windows(2).map(|w| Shape::Segment(w[0], w[1])));
        if let [p] = pixels[..] {
            out.push(Shape::Patch(Rect::spanning(p, p)));
        }
    };
    if let Some(band) = &chart.band {
        polyline(&mut band.points.iter().map(|&(x, _, high)| (x, high)));
        polyline(&mut band.points.iter().map(|&(x, low, _)| (x, low)));
    }
    for series in &chart.series {
        if matches!(series.mark, Mark::Line | Mark::Dashed | Mark::Dotted) {
            polyline(&mut series.points.iter().copied());
        }
    }
    for series in &chart.series {
        for &(x, y) in &series.points {
            let patch = match series.mark {
                Mark::Markers => {
                    let p = frame.local((x, y));
                    Rect::spanning(p, p).grown(f64::from(MARKER_RADIUS))
                }
                Mark::Bars => Rect::spanning(
                    frame.local((x - BAR_HALF_WIDTH, 0.0)),
                    frame.local((x + BAR_HALF_WIDTH, y)),
                ),
                _ => continue,
            };
            out.push(Shape::Patch(patch));
        }
    }
    for note in &chart.notes {
        let (x, y) = frame.local(note.at);
        let size = f64::from(NOTE_FONT_SIZE);
        let width = NOTE_CHAR_WIDTH * size * note.text.chars().count() as f64;
        out.push(Shape::Patch(Rect::spanning((x, y), (x + width, y + size))));
    }
    out
}

/// The first corner, in the order upper right, upper left, lower right, lower left, where a
/// legend box of `size` pixels covers nothing drawn; `None` when every corner would.
fn free_corner(chart: &Chart, frame: &Frame, size: (i32, i32)) -> Option<SeriesLabelPosition> {
    let drawn = shapes(chart, frame);
    let half_line = f64::from(LINE_WIDTH) / 2.0;
    let (width, height) = (frame.size.0 as i32, frame.size.1 as i32);
    let left = CORNER_OFFSET;
    let right = width - size.0 - CORNER_OFFSET;
    let top = CORNER_OFFSET;
    let bottom = height - size.1 - CORNER_OFFSET;
    [
        (SeriesLabelPosition::UpperRight, right, top),
        (SeriesLabelPosition::UpperLeft, left, top),
        (SeriesLabelPosition::LowerRight, right, bottom),
        (SeriesLabelPosition::LowerLeft, left, bottom),
    ]
    .into_iter()
    .find(|&(_, x, y)| {
        let fits = x >= 0 && y >= 0;
        let area = Rect::spanning(
            (f64::from(x), f64::from(y)),
            (f64::from(x + size.0), f64::from(y + size.1)),
        )
        .grown(half_line);
        fits && !drawn.iter().any(|shape| match shape {
            Shape::Segment(a, b) => area.crossed_by(*a, *b),
            Shape::Patch(patch) => area.overlaps(patch),
        })
    })
    .map(|(position, ..)| position)
}

#[cfg(test)]
mod tests {
    use super::super::{FIGURE_SIZE, Series, series_chart, testkit};
    use super::*;

    #[test]
    fn a_legend_that_fits_no_corner_goes_right_of_the_plotting_area() {
        // Lines along the four edges of the data leave no corner free.
        let square = vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)];
        let chart = Chart {
            title: "probe".into(),
            series: vec![Series::new("edges", BLACK, Mark::Line, square)],
            legend: Some(LegendCorner::Free),
            ..Chart::default()
        };
        let svg = series_chart(&chart).unwrap();
        let (x0, _, x1, _) = testkit::legend_box(&svg).unwrap();
        let points = testkit::points_before_legend(&svg);
        let right = points.iter().map(|p| p.0).fold(f64::MIN, f64::max);
        assert!(x0 > right, "legend from {x0} px, data to {right} px");
        assert!(x1 <= f64::from(FIGURE_SIZE.0), "legend to {x1} px");
    }

    #[test]
    fn a_free_legend_takes_the_first_corner_that_covers_nothing() {
        // A line along the top edge: the upper corners are taken, the lower right is free.
        let top = vec![(0.0, 1.0), (1.0, 1.0), (1.0, 0.9)];
        let chart = Chart {
            title: "probe".into(),
            series: vec![Series::new("top", BLACK, Mark::Line, top)],
            legend: Some(LegendCorner::Free),
            ..Chart::default()
        };
        let plan = plan(FIGURE_SIZE, &chart, (-0.05, 1.05), (0.0, 1.05)).unwrap();
        let expected = Place::Inside(SeriesLabelPosition::LowerRight);
        assert_eq!((plan.legend, plan.right_margin), (Some(expected), 0));
    }

    #[test]
    fn segments_cross_a_rectangle_only_when_they_pass_through_it() {
        let r = Rect::spanning((0.0, 0.0), (10.0, 10.0));
        assert!(r.crossed_by((-5.0, 5.0), (15.0, 5.0)));
        assert!(r.crossed_by((5.0, 5.0), (6.0, 6.0)));
        assert!(r.crossed_by((-1.0, 11.0), (11.0, -1.0)));
        assert!(!r.crossed_by((-5.0, 12.0), (15.0, 12.0)));
        assert!(!r.crossed_by((11.0, -5.0), (30.0, 5.0)));
        assert!(!r.crossed_by((-1.0, 12.0), (12.0, 25.0)));
    }
}
