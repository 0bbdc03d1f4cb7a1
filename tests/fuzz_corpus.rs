//! The committed fuzz corpus (`fuzz/corpus/TARGET/`: the seeds, what the fuzzers kept for new
//! coverage, and every input that once crashed) replayed through the fuzz targets' own checks,
//! so each `cargo test` holds the readers to what the fuzzers found (docs/fuzzing.md).

#[allow(dead_code)]
#[path = "../fuzz/checks.rs"]
mod checks;

use std::path::Path;

/// A fuzz target's check of one input.
type Check = fn(&[u8]);

#[test]
fn every_committed_fuzz_input_gives_an_error_or_a_finite_result() {
    let targets: [(&str, Check); 4] = [
        ("import_record", checks::import_record),
        ("peak_table", checks::peak_table),
        ("scene", checks::scene),
        ("calibration_config", checks::calibration_config),
    ];
    for (target, check) in targets {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fuzz/corpus")
            .join(target);
        let mut inputs: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|entry| entry.unwrap().path())
            .collect();
        inputs.sort();
        // The seeds alone are more than this: an emptied corpus fails rather than passes.
        assert!(inputs.len() >= 3, "{target}: {} inputs", inputs.len());
        for input in inputs {
            let bytes = std::fs::read(&input).unwrap();
            let outcome = std::panic::catch_unwind(|| check(&bytes));
            assert!(outcome.is_ok(), "{target}: {} panicked", input.display());
        }
    }
}
