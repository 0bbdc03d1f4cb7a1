//! Solid lines at sub-pixel precision. plotters hands every coordinate to the backend in
//! whole pixels, so a smooth curve (a Mohr circle) comes out as a staircase. A solid line is
//! therefore drawn as a placeholder text element, in its place in the drawing order and in
//! its colour, whose text carries the line's pixel coordinates to two decimals; [`expand`]
//! turns every placeholder of the finished SVG into a polyline.

/// First character of a placeholder's text: a private-use code point, never in real text.
const MARK: char = '\u{E000}';

/// The placeholder text of a line `width` pixels wide through `pixels` (figure pixels).
pub(super) fn placeholder(pixels: impl Iterator<Item = (f64, f64)>, width: u32) -> String {
    let mut text = format!("{MARK}{width}");
    for (x, y) in pixels {
        text.push_str(&format!(" {x:.2},{y:.2}"));
    }
    text
}

/// The SVG with every placeholder `<text>` element replaced by a polyline in its colour and
/// opacity.
pub(super) fn expand(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(element) = next_placeholder(rest) {
        out.push_str(&rest[..element.start]);
        out.push_str(&element.polyline);
        rest = &rest[element.end..];
    }
    out.push_str(rest);
    out
}

/// A placeholder found in an SVG: its byte range and the polyline that replaces it.
struct Placeholder {
    start: usize,
    end: usize,
    polyline: String,
}

fn next_placeholder(svg: &str) -> Option<Placeholder> {
    let mark = svg.find(MARK)?;
    let start = svg[..mark].rfind("<text")?;
    let end = mark + svg[mark..].find("</text>")? + "</text>".len();
    let tag = &svg[start..mark];
    let attribute = |name: &str| {
        let from = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        tag[from..].split('"').next()
    };
    let text = svg[mark + MARK.len_utf8()..end - "</text>".len()].trim();
    let (width, points) = text.split_once(' ').unwrap_or((text, ""));
    Some(Placeholder {
        start,
        end,
        polyline: format!(
            "<polyline fill=\"none\" opacity=\"{}\" stroke=\"{}\" stroke-width=\"{width}\" \
             stroke-linejoin=\"round\" points=\"{points}\"/>",
            attribute("opacity").unwrap_or("1"),
            attribute("fill").unwrap_or("#000000"),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_placeholder_becomes_a_polyline_with_its_colour_and_fractional_points() {
        let text = placeholder([(1.0, 2.5), (3.25, 4.126)].into_iter(), 2);
        let svg = format!(
            "<svg>\n<rect x=\"0\"/>\n<text x=\"1\" y=\"2\" font-size=\"0.8\" opacity=\"1\" \
             fill=\"#1F77B4\">\n{text}\n</text>\n<circle r=\"1\"/>\n</svg>\n"
        );
        assert_eq!(
            expand(&svg),
            "<svg>\n<rect x=\"0\"/>\n<polyline fill=\"none\" opacity=\"1\" stroke=\"#1F77B4\" \
             stroke-width=\"2\" stroke-linejoin=\"round\" points=\"1.00,2.50 3.25,4.13\"/>\n\
             <circle r=\"1\"/>\n</svg>\n"
        );
        // Text without a placeholder is left alone.
        let plain = "<svg>\n<text x=\"1\">\nq (MPa)\n</text>\n</svg>\n";
        assert_eq!(expand(plain), plain);
    }
}
