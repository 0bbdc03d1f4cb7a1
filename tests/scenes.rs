//! Scene texts that several modules build from the fixtures.

/// The 250-ball brittle scene (`fixtures/study_tiny_scene.toml` with weak bonds, at 50 psi
/// and a 5 % strain limit, so that its post-peak drop ends it) on the packing of `seed`
/// (the fixture's own is 3).
pub fn brittle(seed: u32) -> String {
    let text = include_str!("fixtures/study_tiny_scene.toml");
    let text = replace_once(text, "confining = \"300 psi\"", "confining = \"50 psi\"");
    let text = replace_once(
        &text,
        "axial_strain_limit = 0.02",
        "axial_strain_limit = 0.05",
    );
    replace_once(&text, "seed = 3\n", &format!("seed = {seed}\n"))
}

/// `text` with its one occurrence of `from` replaced by `to`.
fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` in the fixture");
    text.replace(from, to)
}
