//! Synthetic load-frame records.
