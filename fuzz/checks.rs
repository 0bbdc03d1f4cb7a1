//! What each fuzz target asserts of one input: an error or a result, never a panic, and a
//! result holding only finite values. Shared by the fuzz targets (`fuzz/fuzz_targets/`) and the
//! test that replays their committed corpus on every `cargo test` (`tests/fuzz_corpus.rs`).

use std::path::Path;
use std::sync::LazyLock;
use triax::calibrate::config::{CalibrationFile, parse_toml, validate};
use triax::dem::Linear;
use triax::labdata::{ImportOptions, import_bytes, parse_failure_table};
use triax::scene::free::{FreeScene, build};
use triax::scene::triaxial::read_scene;
use triax::scene::triaxial::spec::TriaxialFile;

/// The record importer on a file's bytes: a record has one finite value per row in every
/// channel (a NaN or an infinity would be silently dropped data).
pub fn import_record(data: &[u8]) {
    if let Ok(record) = import_bytes(Path::new("fuzz.csv"), data, &ImportOptions::default()) {
        assert!(!record.is_empty());
        for (channel, values) in &record.channels {
            assert!(values.iter().all(|v| v.is_finite()), "{channel}");
            assert_eq!(values.len(), record.len(), "{channel}");
        }
    }
}

/// The peak-table reader on a file's bytes: every point's stresses finite.
pub fn peak_table(data: &[u8]) {
    if let Ok(points) = parse_failure_table(Path::new("fuzz_peaks.csv"), data, None) {
        for p in points {
            assert!(p.sigma3_pa.is_finite() && p.sigma1_pa.is_finite(), "{p:?}");
        }
    }
}

/// The scene parser on a file's text: a triaxial scene parsed and resolved (every field
/// validated) has a positive size; a free scene is parsed and its world built.
pub fn scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz_scene.toml");
    if let Ok(spec) = read_scene(path, text) {
        assert!(spec.diameter_m > 0.0 && spec.height_m > 0.0, "{spec:?}");
    }
    if let Ok(scene) = toml::from_str::<FreeScene>(text) {
        let _ = build::<Linear>(&scene, path);
    }
}

/// The shipped hydrostone scene, the template a fuzzed calibration config is validated against.
static TEMPLATE: LazyLock<TriaxialFile> = LazyLock::new(|| {
    let text = include_str!("../calibrations/hydrostone_scene.toml");
    parse_toml(Path::new("calibrations/hydrostone_scene.toml"), text).expect("the shipped scene")
});

/// The calibration config on a file's text, parsed and validated against [`TEMPLATE`].
pub fn calibration_config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(file) = parse_toml::<CalibrationFile>(Path::new("fuzz_calibration.toml"), text) {
        let _ = validate(&file, TEMPLATE.clone());
    }
}
