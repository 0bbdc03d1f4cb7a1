//! Fuzz target: `checks::import_record` on arbitrary bytes (`cargo fuzz run import_record`, docs/fuzzing.md).
#![no_main]

#[allow(dead_code)]
#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::import_record(data));
