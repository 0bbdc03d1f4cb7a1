//! Bonds (PFC 4.0): the contact bond (a point glue with force strengths, stored on the
//! contact) and the parallel bond (a cement disk carrying force and moment, Potyondy &
//! Cundall 2004, stored in its own set), plus the crack log written when a bond breaks.
//! Their installation on a world ([`World::install_contact_bonds`],
//! [`World::install_parallel_bonds`] and the single-pair forms) is in `install.rs`.
//!
//! [`World::install_contact_bonds`]: crate::dem::World::install_contact_bonds
//! [`World::install_parallel_bonds`]: crate::dem::World::install_parallel_bonds

pub mod contact_bond;
mod install;
pub mod parallel_bond;

use super::math::Vec3;

/// How a bond failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackKind {
    /// Tensile strength exceeded.
    Tensile,
    /// Shear strength exceeded.
    Shear,
}

/// Which kind of bond broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BondType {
    /// A contact bond.
    Contact,
    /// A parallel bond.
    Parallel,
}

/// One broken bond: an entry of the crack log.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Crack {
    /// Tensile or shear failure.
    pub kind: CrackKind,
    /// Contact or parallel bond.
    pub bond: BondType,
    /// Contact point at failure in m.
    pub position: [f64; 3],
    /// Simulated time of failure in s.
    pub time: f64,
    /// Step number of failure.
    pub step: u64,
    /// Ids ([`ParticleSet::id`](crate::dem::ParticleSet)) of the two particles (the second is
    /// `u32::MAX` for a ball-wall bond).
    pub particles: [u32; 2],
    /// Maximum tensile stress at the bond periphery at failure in Pa (parallel bond), or the
    /// tensile force in N (contact bond).
    pub tensile: f64,
    /// Maximum shear stress at failure in Pa (parallel bond), or the shear force in N (contact bond).
    pub shear: f64,
}

/// Position as a plain array (for serialisation).
pub(crate) fn to_array(v: Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}
