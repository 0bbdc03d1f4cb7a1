//! Fuzz target: `checks::peak_table` on arbitrary bytes (`cargo fuzz run peak_table`, docs/fuzzing.md).
#![no_main]

#[allow(dead_code)]
#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::peak_table(data));
