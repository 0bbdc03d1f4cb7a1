//! The DEM engine: PFC3D 4.0's bonded-particle model on spheres.
//!
//! # Layout
//! - [`World`] (`world`): the data (particles, materials, walls, contacts and bonds with
//!   their history, crack log, energy books) and its edits and read accessors; [`Params`]
//!   (`params`) its global parameters and their validation.
//! - The cycle (`pipeline`, private): [`World::step`], [`World::run`] and [`World::prepare`],
//!   the state it derives and keeps between steps and the world's thread [`team`]; one file
//!   per pass: neighbour rebuild and pair tables, contact pass, wall pass, motion pass,
//!   spatial reordering ([`World::sort_spatially`]) and timestep control
//!   ([`World::critical_timestep`]).
//! - The physics the passes call: [`law`] (force-displacement laws, chosen by type),
//!   [`bond`] (contact and parallel bonds, the crack log, and their installation on a
//!   world), [`walls`], [`damping`], [`timestep`], [`energy`].
//! - Storage and geometry: [`particles`] (struct of arrays), [`contacts`] (flat contact
//!   storage with fixed gathering orders), [`neighbors`] (cell grid), [`material`], [`math`].
//!
//! # The cycle
//! [`World::step`] runs one PFC 4.0 cycle: contacts (cell grid + Verlet skin, persistent
//! history) -> force-displacement law at every contact and bond from positions at time t ->
//! per-ball sums gathered in a fixed order, local damping, central-difference (leapfrog)
//! update of velocities (half steps) and positions -> kinematic walls move -> energies are
//! booked. Results are bitwise identical for any thread count.
//!
//! # Conventions
//! - SI units throughout.
//! - Normal forces are **positive in compression** (PFC); the unit normal points from A to B,
//!   the contact force stored for a contact acts on B, A receives the opposite.
//! - Ball stiffnesses `kn`, `ks` (N/m) combine in series; parallel-bond stiffnesses are per
//!   unit area (N/m^3) and strengths are stresses (Pa); contact-bond strengths are forces (N).
//! - The contact law is a type parameter ([`Linear`] or [`HertzMindlin`]).
//!
//! # Building and stepping a world
//! ```
//! use triax::dem::{Linear, Material, Params, Vec3, World};
//! let mat = Material::linear("glass", 2500.0, 1e6, 1e6, 0.5);
//! let mut world: World<Linear> = World::new(vec![mat], Params::default()).unwrap();
//! let a = world.add_particle(Vec3::new(0.0, 0.0, 0.0), 0.01, 0).unwrap();
//! let b = world.add_particle(Vec3::new(0.019, 0.0, 0.0), 0.01, 0).unwrap();
//! world.run(10).unwrap();
//! assert!(world.particles.pos[b].x > world.particles.pos[a].x);
//! ```

pub mod bond;
pub mod contacts;
pub mod damping;
pub mod energy;
pub mod law;
pub mod material;
pub mod math;
pub mod neighbors;
pub mod params;
pub mod particles;
mod pipeline;
pub mod team;
pub mod timestep;
pub mod walls;
pub mod world;

pub use bond::contact_bond::ContactBond;
pub use bond::parallel_bond::{BondStiffness, BondStrength, ParallelBond, ParallelBondParams};
pub use bond::{BondType, Crack, CrackKind};
pub use energy::Energy;
pub use law::{ContactLaw, HertzMindlin, Linear};
pub use material::{Material, Surface};
pub use math::Vec3;
pub use params::Params;
pub use particles::{ParticleSet, fix};
pub use timestep::TimestepMode;
pub use walls::{Wall, WallId, WallShape};
pub use world::World;
