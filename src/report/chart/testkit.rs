//! Test support for the figure modules: generated hydrostone tests, and the parts of a
//! rendered SVG the tests look at (text, legend box, data points, polylines).

use crate::analysis::result::{Analysis, Curve};
use crate::analysis::{AnalysisProfile, analyze};
use crate::labdata::synth::{SynthSpec, synth_record};
use crate::units::PSI;

/// Generated hydrostone tests at the given confining pressures (psi), each named `prefix`
/// followed by its pressure, reduced and analysed with the default profile (no tensile
/// strength).
pub(crate) fn hydrostone(prefix: &str, pressures_psi: &[f64]) -> (Vec<Curve>, Analysis) {
    let records: Vec<_> = pressures_psi
        .iter()
        .map(|&p| {
            let spec = SynthSpec {
                confining_pa: p * PSI,
                ..SynthSpec::default()
            };
            let mut record = synth_record(&spec);
            record.source = format!("{prefix}{p}");
            record
        })
        .collect();
    analyze(&records, &AnalysisProfile::default()).unwrap()
}

/// The value of attribute `name` in the tag text `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let from = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[from..].split('"').next()
}

fn number(tag: &str, name: &str) -> Option<f64> {
    attribute(tag, name)?.parse().ok()
}

/// The x position and the text of every `<text>` element.
pub(crate) fn texts(svg: &str) -> Vec<(f64, String)> {
    svg.split("<text")
        .skip(1)
        .filter_map(|chunk| {
            let (tag, rest) = chunk.split_once('>')?;
            let body = rest.split("</text>").next()?;
            Some((number(tag, "x")?, body.trim().to_string()))
        })
        .collect()
}

/// The legend box, (x0, y0, x1, y1) in pixels: the translucent white rectangle plotters
/// draws under the legend entries.
pub(crate) fn legend_box(svg: &str) -> Option<(f64, f64, f64, f64)> {
    let start = svg.find("opacity=\"0.85\" fill=\"#FFFFFF\"")?;
    let tag = &svg[svg[..start].rfind("<rect")?..start];
    let (x, y) = (number(tag, "x")?, number(tag, "y")?);
    Some((x, y, x + number(tag, "width")?, y + number(tag, "height")?))
}

/// Every 2-pixel polyline (data lines; axes and grid lines are thinner) as its stroke
/// colour and points, in drawing order.
pub(crate) fn polylines(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|chunk| {
            let tag = chunk.split("/>").next()?;
            if attribute(tag, "stroke-width")? != "2" {
                return None;
            }
            let points = attribute(tag, "points")?
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            Some((attribute(tag, "stroke")?.to_string(), points))
        })
        .collect()
}

/// The data drawn before the legend box: the vertices of the 2-pixel polylines and the
/// centres of the circles (markers, dots of dotted lines).
pub(crate) fn points_before_legend(svg: &str) -> Vec<(f64, f64)> {
    let end = svg
        .find("opacity=\"0.85\" fill=\"#FFFFFF\"")
        .unwrap_or(svg.len());
    let drawn = &svg[..end];
    let circles = drawn.split("<circle").skip(1).filter_map(|chunk| {
        let tag = chunk.split("/>").next()?;
        Some((number(tag, "cx")?, number(tag, "cy")?))
    });
    let vertices = polylines(drawn).into_iter().flat_map(|(_, points)| points);
    circles.chain(vertices).collect()
}
