//! Analysis: reduction of records to stress-strain curves, per-test properties (peak,
//! residual, moduli, Poisson's ratio, brittleness) and failure envelopes over several tests.
//! Pure functions over [`crate::record::Record`]: lab and simulated curves share this code.

pub mod regression;
pub mod result;
