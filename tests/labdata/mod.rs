//! Integration tests of `triax::labdata`: every format quirk of the issue with a small inline
//! file, bad input with the messages' file/line/column, property tests, and the synthetic
//! record generator.

mod bad_input;
mod formats;
mod properties;
mod synth;

use std::path::Path;
use triax::labdata::{ImportOptions, import_bytes};
use triax::record::{Channel, Record};

/// Imports inline text as file `t.csv` with default options, panicking with the message.
pub fn import(text: &str) -> Record {
    import_with(text.as_bytes(), &ImportOptions::default())
}

/// Imports bytes with options, panicking with the message.
pub fn import_with(bytes: &[u8], opts: &ImportOptions) -> Record {
    import_bytes(Path::new("t.csv"), bytes, opts).unwrap_or_else(|e| panic!("{e}"))
}

/// The error text of a failing import.
pub fn error(text: &[u8], opts: &ImportOptions) -> String {
    match import_bytes(Path::new("t.csv"), text, opts) {
        Ok(r) => panic!("expected an error, got {} rows", r.len()),
        Err(e) => e.to_string(),
    }
}

/// Asserts a channel's values equal `expected` within 1e-12 relative (conversions multiply by
/// one SI factor: a few ulps).
pub fn assert_channel(record: &Record, channel: Channel, expected: &[f64]) {
    let got = record
        .channel(channel)
        .unwrap_or_else(|| panic!("no {channel} in {:?}", record.channels.keys()));
    assert_eq!(got.len(), expected.len(), "{channel}");
    for (g, e) in got.iter().zip(expected) {
        assert!(
            (g - e).abs() <= 1e-12 * e.abs().max(1e-300),
            "{channel}: {g} vs {e}"
        );
    }
}
