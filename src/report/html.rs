//! One self-contained HTML page a lab can share: figures inline (SVG), tables, notes and
//! provenance, no scripts and no outside files (its content security policy forbids both).

use super::tables::Table;

/// A block of the page, in reading order.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A section heading.
    Heading(String),
    /// A paragraph of text.
    Text(String),
    /// A list of short lines (warnings, envelope lines, inputs).
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// An SVG figure with its caption (the file it was also written to).
    Figure {
        /// The caption.
        caption: String,
        /// The SVG document.
        svg: String,
    },
    /// A folded section (provenance, corrections): its summary line and lines.
    Details {
        /// The line shown folded.
        summary: String,
        /// The lines shown unfolded.
        lines: Vec<String>,
    },
}

/// An HTML page: a title and blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// The page title (also its first heading).
    pub title: String,
    /// The blocks, in order.
    pub blocks: Vec<Block>,
}

const STYLE: &str = "body{font-family:sans-serif;max-width:70rem;margin:2rem auto;padding:0 1rem;color:#222}\
table{border-collapse:collapse;margin:1rem 0}td,th{border:1px solid #ccc;padding:.25rem .5rem}\
td.n{text-align:right;font-variant-numeric:tabular-nums}figure{margin:1.5rem 0}\
figure svg{max-width:100%;height:auto}figcaption{color:#555}li{margin:.15rem 0}\
details{margin:.5rem 0}summary{cursor:pointer}footer{color:#777;margin-top:3rem}";

impl Page {
    /// The page as one HTML document.
    pub fn render(&self) -> String {
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            escape(&self.title),
            escape(&self.title)
        );
        for block in &self.blocks {
            out += &render_block(block);
        }
        out += &format!(
            "<footer>Written by triax {}. Numbers in the units their headers name; the JSON files beside this page hold every value in SI.</footer>\n</body>\n</html>\n",
            env!("CARGO_PKG_VERSION")
        );
        out
    }
}

fn render_block(block: &Block) -> String {
    match block {
        Block::Heading(h) => format!("<h2>{}</h2>\n", escape(h)),
        Block::Text(t) => format!("<p>{}</p>\n", escape(t)),
        Block::List(lines) => list(lines),
        Block::Table(t) => table(t),
        Block::Figure { caption, svg } => format!(
            "<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
            inline_svg(svg),
            escape(caption)
        ),
        Block::Details { summary, lines } => format!(
            "<details><summary>{}</summary>\n{}</details>\n",
            escape(summary),
            list(lines)
        ),
    }
}

fn list(lines: &[String]) -> String {
    let items: String = lines
        .iter()
        .map(|l| format!("<li>{}</li>\n", escape(l)))
        .collect();
    format!("<ul>\n{items}</ul>\n")
}

fn table(t: &Table) -> String {
    let mut out = String::from("<table>\n<tr>");
    for h in &t.header {
        out += &format!("<th>{}</th>", escape(h));
    }
    out += "</tr>\n";
    for row in &t.rows {
        out += "<tr>";
        for cell in row {
            let class = match cell {
                super::tables::Cell::Number(..) => " class=\"n\"",
                super::tables::Cell::Text(_) => "",
            };
            out += &format!("<td{class}>{}</td>", escape(&cell.shown()));
        }
        out += "</tr>\n";
    }
    out + "</table>\n"
}

/// An SVG document as an inline element: without its XML declaration, if any.
fn inline_svg(svg: &str) -> &str {
    let body = svg.trim_start();
    match body.strip_prefix("<?xml") {
        Some(rest) => rest
            .find("?>")
            .map_or(body, |end| rest[end + 2..].trim_start()),
        None => body,
    }
}

/// Text with the HTML specials escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            other => out.push(other),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_svg_is_inlined_without_its_declaration() {
        let page = Page {
            title: "a <b> & c".into(),
            blocks: vec![Block::Figure {
                caption: "sigma1 > sigma3".into(),
                svg: "<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>".into(),
            }],
        };
        let html = page.render();
        assert!(
            html.contains("<title>a &lt;b&gt; &amp; c</title>"),
            "{html}"
        );
        assert!(html.contains("<figure>\n<svg width=\"1\"></svg>"), "{html}");
        assert!(!html.contains("<?xml"), "{html}");
        assert!(html.contains("sigma1 &gt; sigma3"), "{html}");
    }
}
