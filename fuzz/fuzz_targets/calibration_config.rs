//! Fuzz target: `checks::calibration_config` on arbitrary bytes (`cargo fuzz run calibration_config`, docs/fuzzing.md).
#![no_main]

#[allow(dead_code)]
#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::calibration_config(data));
