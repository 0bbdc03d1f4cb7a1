//! Brittleness figure: one panel per index that at least one test has, each with its own
//! title, scale and unit, one bar per test in the test's colour. A test without the value
//! gets "n/a" at the baseline, never a zero bar; an index no test has gets no panel but a line
//! under the panels saying why. Bars are numbered #1, #2... in test order; a strip under the
//! panels names the tests.

use super::chart::{Chart, Mark, Note, Series, draw_chart, plot_error, render_svg};
use super::palette::test_color;
use crate::analysis::result::Analysis;
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Figure title, also used in error contexts.
const TITLE: &str = "Brittleness indices per test";

/// Figure width, panel height, text line height, title height and side padding, pixels.
const WIDTH: u32 = 960;
const PANEL_HEIGHT: u32 = 340;
const LINE: u32 = 24;
const TITLE_HEIGHT: u32 = 40;
const PADDING: i32 = 20;

/// Panels per row and most key entries per line.
const PANEL_COLUMNS: usize = 2;
const KEY_COLUMNS: usize = 3;

/// Size of the text under the panels, pixels, and the width of one of its characters as a
/// fraction of that size (generous, so lines laid out with it fit in wide fonts too).
const TEXT_SIZE: u32 = 15;
const CHAR_WIDTH: f64 = 0.6;

/// Width of a key entry's colour swatch with its gap, pixels.
const SWATCH: i32 = 20;

/// Height of the "n/a" note as a fraction of the panel's largest value.
const NOTE_LIFT: f64 = 0.08;

/// The text written where an index is missing.
pub const MISSING: &str = "n/a";

/// How an index is shown: its panel title (name and formula), its name for the line that
/// says why it is missing, the y-axis label (with the unit) and the factor from the index
/// value to the plotted number.
#[derive(Debug, Clone, Copy)]
struct Style {
    index: &'static str,
    title: &'static str,
    label: &'static str,
    axis: &'static str,
    scale: f64,
}

/// The indices of `analysis::brittleness` (formulas in `docs/brittleness.md`).
const STYLES: [Style; 11] = [
    style(
        "stress_drop_bishop",
        "Bishop stress drop (qp − qr)/qp",
        "Bishop stress drop",
        "Stress drop (-)",
    ),
    style("meng_bd", "Meng Bd = Bd1·Bd2", "Meng Bd", "Bd (-)"),
    style(
        "hucka_das_strain_ratio",
        "Hucka-Das strain ratio (qp/E)/εp",
        "Hucka-Das strain ratio",
        "Strain ratio (-)",
    ),
    style(
        "hucka_das_energy_ratio",
        "Hucka-Das energy ratio (qp²/2E)/W",
        "Hucka-Das energy ratio",
        "Energy ratio (-)",
    ),
    style(
        "tarasov_potvin_k",
        "Tarasov-Potvin K = (M − E)/M",
        "Tarasov-Potvin K",
        "K (-)",
    ),
    style(
        "tarasov_potvin_a",
        "Tarasov-Potvin A = E/M",
        "Tarasov-Potvin A",
        "A (-)",
    ),
    style(
        "hucka_das_b1",
        "Hucka-Das B1 = σc/σt",
        "Hucka-Das B1",
        "B1 (-)",
    ),
    style(
        "hucka_das_b2",
        "Hucka-Das B2 = (σc − σt)/(σc + σt)",
        "Hucka-Das B2",
        "B2 (-)",
    ),
    style(
        "rickman",
        "Rickman index (from E and ν)",
        "Rickman index",
        "Rickman index (%)",
    ),
    Style {
        scale: 100.0,
        ..style(
            "strain_at_peak",
            "Axial strain at peak εp",
            "Axial strain at peak",
            "Strain (%)",
        )
    },
    style(
        "sin_phi",
        "sin φ of the Mohr-Coulomb envelope",
        "sin φ",
        "sin φ (-)",
    ),
];

const fn style(
    index: &'static str,
    title: &'static str,
    label: &'static str,
    axis: &'static str,
) -> Style {
    Style {
        index,
        title,
        label,
        axis,
        scale: 1.0,
    }
}

/// The style of an index; an index without one is shown under its own name.
fn style_of(index: &str) -> Style {
    let unknown = Style {
        index: "",
        title: "",
        label: "",
        axis: "Index value (-)",
        scale: 1.0,
    };
    STYLES
        .iter()
        .find(|s| s.index == index)
        .copied()
        .unwrap_or(unknown)
}

impl Style {
    /// The panel title, or the raw name of an index without a style.
    fn title(&self, index: &str) -> String {
        self.name(self.title, index)
    }

    /// The name in the missing-index line, or the raw name of an index without a style.
    fn label(&self, index: &str) -> String {
        self.name(self.label, index)
    }

    fn name(&self, text: &str, index: &str) -> String {
        if self.index.is_empty() { index } else { text }.to_string()
    }
}

/// An index name with its value per test (in test order; `None` where missing).
type IndexValues<'a> = (&'a str, Vec<Option<f64>>);

/// The index names in order of first appearance over the tests, with their values.
fn index_values(analysis: &Analysis) -> Result<Vec<IndexValues<'_>>> {
    if analysis.tests.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no tests to plot",
        ));
    }
    let mut names: Vec<&str> = Vec::new();
    for index in analysis.tests.iter().flat_map(|t| &t.brittleness) {
        if !names.contains(&index.name.as_str()) {
            names.push(&index.name);
        }
    }
    if names.is_empty() {
        return Err(Error::analysis(
            format!("figure `{TITLE}`"),
            "no test has a brittleness index",
        ));
    }
    Ok(names
        .into_iter()
        .map(|name| {
            let values = analysis.tests.iter().map(|test| {
                let found = test.brittleness.iter().find(|b| b.name == name);
                found.and_then(|b| b.value)
            });
            (name, values.collect())
        })
        .collect())
}

/// One chart per index that at least one test has, in order of first appearance over the
/// tests: a bar series per test (empty where the value is missing) and an "n/a" note for each
/// missing one.
pub fn brittleness_panels(analysis: &Analysis) -> Result<Vec<Chart>> {
    let categories: Vec<String> = (1..=analysis.tests.len())
        .map(|k| format!("#{k}"))
        .collect();
    let indices = index_values(analysis)?;
    let shown = indices
        .iter()
        .filter(|(_, v)| v.iter().any(Option::is_some));
    Ok(shown
        .map(|(name, values)| panel(analysis, name, values, &categories))
        .collect())
}

fn panel(analysis: &Analysis, name: &str, values: &[Option<f64>], categories: &[String]) -> Chart {
    let style = style_of(name);
    let values: Vec<Option<f64>> = values.iter().map(|v| v.map(|v| v * style.scale)).collect();
    // "n/a" sits a little above the baseline, clear of the axis.
    let largest = values.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let note_height = NOTE_LIFT * largest.max(f64::MIN_POSITIVE);
    let mut series = Vec::new();
    let mut notes = Vec::new();
    for (k, (test, &value)) in analysis.tests.iter().zip(&values).enumerate() {
        let x = k as f64;
        if value.is_none() {
            notes.push(Note {
                text: MISSING.to_string(),
                at: (x - 0.12, note_height),
                color: test_color(k),
            });
        }
        let points = value.map(|v| vec![(x, v)]).unwrap_or_default();
        series
            .push(Series::new(test.source.as_str(), test_color(k), Mark::Bars, points).unlisted());
    }
    Chart {
        title: style.title(name),
        x_label: "Test".to_string(),
        y_label: style.axis.to_string(),
        series,
        notes,
        y_range: Some((0.0, 0.0)),
        x_categories: categories.to_vec(),
        ..Chart::default()
    }
}

/// One sentence per reason for the indices that no test has: which indices, and why
/// (the tests' reasons, e.g. the flag that supplies a missing input).
pub fn unavailable_indices(analysis: &Analysis) -> Result<Vec<String>> {
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for (name, values) in index_values(analysis)? {
        if values.iter().any(Option::is_some) {
            continue;
        }
        let mut reasons: Vec<&str> = Vec::new();
        let all = analysis.tests.iter().flat_map(|t| &t.brittleness);
        for reason in all
            .filter(|b| b.name == name)
            .filter_map(|b| b.reason.as_deref())
        {
            if !reasons.contains(&reason) {
                reasons.push(reason);
            }
        }
        let why = if reasons.is_empty() {
            "no reason given".to_string()
        } else {
            reasons.join("; ")
        };
        let label = style_of(name).label(name);
        match groups.iter_mut().find(|g| g.0 == why) {
            Some(group) => group.1.push(label),
            None => groups.push((why, vec![label])),
        }
    }
    Ok(groups
        .into_iter()
        .map(|(why, labels)| format!("{} not computed for any test: {why}", labels.join(", ")))
        .collect())
}

/// Renders the brittleness indices of all tests as SVG.
pub fn brittleness_svg(analysis: &Analysis) -> Result<String> {
    let panels = brittleness_panels(analysis)?;
    let notes: Vec<String> = unavailable_indices(analysis)?
        .iter()
        .flat_map(|line| wrap(line, text_columns(WIDTH as i32 - 2 * PADDING)))
        .collect();
    let keys = key_layout(analysis);
    let rows = panels.len().div_ceil(PANEL_COLUMNS) as u32;
    let text_lines = (notes.len() + keys.lines) as u32;
    let height = TITLE_HEIGHT + PANEL_HEIGHT * rows + LINE * text_lines + LINE;
    render_svg((WIDTH, height), |root| {
        let fail = |e| plot_error(TITLE, e);
        let body = root.titled(TITLE, ("sans-serif", 24)).map_err(fail)?;
        let (grid, text) = body.split_vertically(PANEL_HEIGHT * rows);
        let cells = grid.split_evenly((rows as usize, PANEL_COLUMNS));
        for (panel, cell) in panels.iter().zip(&cells) {
            draw_chart(cell, panel)?;
        }
        draw_text_lines(&text, &notes, &keys, analysis).map_err(fail)
    })
}

/// How the key strip is laid out: entries per line, lines, column width and the longest
/// label that fits a column (characters).
struct KeyLayout {
    columns: usize,
    lines: usize,
    column_width: i32,
    label_chars: usize,
}

/// As many key columns (at most [`KEY_COLUMNS`]) as the longest "#k source" label allows; a
/// label longer than a full-width line is shortened from the front.
fn key_layout(analysis: &Analysis) -> KeyLayout {
    let labels = analysis
        .tests
        .iter()
        .enumerate()
        .map(|(k, t)| key_label(k, &t.source));
    let longest = labels.map(|l| l.chars().count()).max().unwrap_or(0);
    let usable = WIDTH as i32 - 2 * PADDING;
    let needed = SWATCH + (CHAR_WIDTH * f64::from(TEXT_SIZE) * longest as f64).ceil() as i32;
    let columns = ((usable / needed.max(1)) as usize).clamp(1, KEY_COLUMNS);
    let column_width = usable / columns as i32;
    KeyLayout {
        columns,
        lines: analysis.tests.len().div_ceil(columns),
        column_width,
        label_chars: text_columns(column_width - SWATCH),
    }
}

fn key_label(k: usize, source: &str) -> String {
    format!("#{} {source}", k + 1)
}

/// How many characters of the text under the panels fit in `pixels`.
fn text_columns(pixels: i32) -> usize {
    (f64::from(pixels.max(0)) / (CHAR_WIDTH * f64::from(TEXT_SIZE))).floor() as usize
}

/// `text` cut to at most `chars` characters, losing its front ("…" marks the cut).
fn shortened(text: &str, chars: usize) -> String {
    let count = text.chars().count();
    if count <= chars {
        return text.to_string();
    }
    let tail: String = text.chars().skip(count + 1 - chars.max(1)).collect();
    format!("…{tail}")
}

/// `text` broken at spaces into lines of at most `chars` characters (a longer word gets a
/// line of its own).
fn wrap(text: &str, chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= chars => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// The lines under the panels: the unavailable indices, then the key strip (a colour swatch
/// and "#k source" per test).
fn draw_text_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    notes: &[String],
    keys: &KeyLayout,
    analysis: &Analysis,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", TEXT_SIZE);
    let line = LINE as i32;
    for (i, note) in notes.iter().enumerate() {
        area.draw(&Text::new(
            note.as_str(),
            (PADDING, 8 + line * i as i32),
            font,
        ))?;
    }
    let top = 8 + line * notes.len() as i32;
    for (k, test) in analysis.tests.iter().enumerate() {
        let x = PADDING + keys.column_width * (k % keys.columns) as i32;
        let y = top + line * (k / keys.columns) as i32;
        area.draw(&Rectangle::new(
            [(x, y), (x + 14, y + 14)],
            test_color(k).filled(),
        ))?;
        let label = shortened(&key_label(k, &test.source), keys.label_chars);
        area.draw(&Text::new(label, (x + SWATCH, y), font))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::chart::testkit::{self, texts};
    use super::*;
    use crate::analysis::brittleness::{BrittlenessInputs, per_test, sin_phi};
    use crate::analysis::result::ModulusMethod;

    fn hydrostone(prefix: &str, pressures_psi: &[f64]) -> Analysis {
        testkit::hydrostone(prefix, pressures_psi).1
    }

    #[test]
    fn every_index_the_analysis_computes_has_a_style() {
        let inputs = BrittlenessInputs {
            peak_deviator_pa: 1e8,
            strain_at_peak: 0.004,
            confining_pressure_pa: 0.0,
            modulus: Some((3e10, ModulusMethod::LinearAuto)),
            unloading_modulus_pa: None,
            poisson: Some(0.25),
            residual: Some((6e7, 0.005)),
            energy_to_peak_j_per_m3: 2e5,
            tensile_strength_pa: Some(1e7),
        };
        let mut computed: Vec<String> = per_test(&inputs).into_iter().map(|b| b.name).collect();
        computed.push(sin_phi(None).name);
        computed.sort();
        let mut styled: Vec<&str> = STYLES.iter().map(|s| s.index).collect();
        styled.sort();
        assert_eq!(computed, styled);
    }

    #[test]
    fn panels_have_titles_and_units_for_people_and_a_missing_index_says_why() {
        let analysis = hydrostone("h", &[300.0, 1000.0]);
        let svg = brittleness_svg(&analysis).unwrap();
        for style in &STYLES {
            assert!(!svg.contains(style.index), "raw name {}", style.index);
        }
        let texts: Vec<String> = texts(&svg).into_iter().map(|t| t.1).collect();
        for expected in [
            "Rickman index (from E and ν)",
            "Rickman index (%)",
            "Axial strain at peak εp",
            "Strain (%)",
            "Tarasov-Potvin A = E/M",
            "A (-)",
        ] {
            assert!(texts.iter().any(|t| t == expected), "no `{expected}`");
        }
        // Hucka-Das B1 and B2 need a tensile strength: no panel, one line naming the flag.
        let panels = brittleness_panels(&analysis).unwrap();
        assert!(panels.iter().all(|p| !p.title.starts_with("Hucka-Das B")));
        let lines = unavailable_indices(&analysis).unwrap();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].starts_with("Hucka-Das B1, Hucka-Das B2 not computed for any test: ")
                && lines[0].contains("--tensile-strength"),
            "{}",
            lines[0]
        );
        assert!(texts.iter().any(|t| t.contains("--tensile-strength")));
        // Strain at peak is drawn in percent.
        let value = |k: usize| {
            let found = analysis.tests[k]
                .brittleness
                .iter()
                .find(|b| b.name == "strain_at_peak");
            found.and_then(|b| b.value).unwrap()
        };
        let strain = panels.iter().find(|p| p.y_label == "Strain (%)").unwrap();
        assert_eq!(strain.series[1].points, vec![(1.0, 100.0 * value(1))]);
        // Tarasov-Potvin A is negative, so its axis ends at zero: no tick reads "-0".
        let minus_zero = |t: &String| t.starts_with('-') && t.parse::<f64>() == Ok(0.0);
        assert!(!texts.iter().any(minus_zero), "{texts:?}");
    }

    #[test]
    fn every_key_label_fits_inside_the_figure() {
        let long = "lab_data/hydrostone/hydrostone_confined_at_";
        let analysis = hydrostone(long, &[300.0, 500.0, 700.0, 1000.0]);
        let svg = brittleness_svg(&analysis).unwrap();
        let keys: Vec<(f64, String)> = texts(&svg)
            .into_iter()
            .filter(|t| t.1.contains(long))
            .collect();
        assert_eq!(keys.len(), 4, "{keys:?}");
        for (k, (x, text)) in keys.into_iter().enumerate() {
            // Whole: two columns leave room for these labels.
            assert_eq!(text, key_label(k, &analysis.tests[k].source));
            let width = CHAR_WIDTH * f64::from(TEXT_SIZE) * text.chars().count() as f64;
            assert!(x + width <= f64::from(WIDTH), "`{text}` at {x} px");
        }
        // A label longer than the whole figure is shortened from the front.
        assert_eq!(shortened("abcdef", 4), "…def");
        assert_eq!(wrap("one two three", 7), ["one two", "three"]);
    }
}
