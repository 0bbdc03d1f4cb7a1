//! Fuzz target: `checks::scene` on arbitrary bytes (`cargo fuzz run scene`, docs/fuzzing.md).
#![no_main]

#[allow(dead_code)]
#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::scene(data));
