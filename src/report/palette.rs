//! Colours: test `i` of the test list gets palette entry `i` in every figure, so one test
//! keeps its colour across the stress-strain, envelope, Mohr and brittleness figures.

use plotters::style::RGBColor;

/// The test colours (Tableau 10 without its grey, which is kept for fits and keys).
const TEST_COLORS: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of fits, envelopes and style keys (near black).
pub const FIT_COLOR: RGBColor = RGBColor(30, 30, 30);

/// Colour of confidence bands and of points that belong to no listed test (grey).
pub const NEUTRAL_COLOR: RGBColor = RGBColor(127, 127, 127);

/// Colour of the test at `index` in the test list. With more than nine tests the palette
/// repeats; the legend still names every test.
pub fn test_color(index: usize) -> RGBColor {
    TEST_COLORS[index % TEST_COLORS.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbouring_tests_differ_and_the_palette_wraps() {
        for i in 0..TEST_COLORS.len() {
            assert_ne!(test_color(i), test_color(i + 1));
            assert_ne!(test_color(i), NEUTRAL_COLOR);
        }
        assert_eq!(test_color(2), test_color(2 + TEST_COLORS.len()));
    }
}
