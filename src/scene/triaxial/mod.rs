//! The `triaxial` scene kind: specimen genesis, platens, servo wall or membrane, layered samples,
//! and the measurements that make a simulated test a [`crate::record::Record`].

pub mod boundary;
pub mod spec;

#[cfg(test)]
mod tests;
