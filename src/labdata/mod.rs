//! Import of load-frame exports (CSV/TSV/whitespace text) into canonical [`crate::record::Record`]s.
