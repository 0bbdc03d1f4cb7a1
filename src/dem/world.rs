//! The world as data: particles, materials, walls, contacts and bonds with their history,
//! the crack log and the energy books, with the edits that change them (particles, walls,
//! radii, pair friction) and read accessors. Stepping ([`World::step`]) is the cycle's, in
//! `dem/pipeline/`; bond installation ([`World::install_parallel_bonds`] and the others) is in
//! `dem/bond/install.rs`.

use super::bond::Crack;
use super::bond::contact_bond::ContactBond;
use super::bond::parallel_bond::{BondStiffness, BondStrength, ParallelBond};
use super::contacts::ContactSet;
use super::energy::{Energy, Work};
use super::law::{ContactLaw, ContactState};
use super::material::{Material, Surface};
use super::math::Vec3;
use super::params::Params;
use super::particles::ParticleSet;
use super::pipeline::Pipeline;
use super::walls::{Wall, WallId};
use crate::error::{Error, Result};
use std::marker::PhantomData;

/// A DEM world with contact law `L` (chosen once, monomorphised into the loops).
#[derive(Debug, Clone)]
pub struct World<L: ContactLaw> {
    /// The particles.
    pub particles: ParticleSet,
    /// Materials, indexed by `particles.material`.
    pub materials: Vec<Material>,
    pub(super) walls: Vec<Wall>,
    wall_ids: Vec<WallId>,
    next_wall_id: u32,
    /// Ball-ball contacts (candidates within the skin) with their history.
    pub contacts: ContactSet,
    /// Ball-wall contacts: `i` the particle, `j` the wall.
    pub wall_contacts: ContactSet,
    /// Parallel bonds sorted by (i, j) (broken ones stay, marked); each intact bond is
    /// updated in its pair's contact slot, with the geometry computed once.
    pub bonds: Vec<ParallelBond>,
    /// Stiffnesses of the parallel bonds, one entry per distinct set installed
    /// ([`ParallelBond::stiffness_index`]).
    pub bond_stiffness: Vec<BondStiffness>,
    /// Strengths of the parallel bonds ([`ParallelBond::strength_index`]): bonds installed
    /// without strength scatter share the entry of their strengths, a bond with scatter has
    /// its own.
    pub bond_strengths: Vec<BondStrength>,
    /// Contact bonds, indexed by [`ContactState::bond`](super::law::ContactState::bond) (a
    /// broken one stays, unreferenced).
    pub contact_bonds: Vec<ContactBond>,
    /// Global parameters.
    pub params: Params,
    /// Crack log, in order of occurrence.
    pub cracks: Vec<Crack>,
    /// Simulated time in s.
    pub time: f64,
    /// Steps taken.
    pub step_count: u64,
    /// Friction overrides (material a, material b, coefficient), applied in order.
    pub(super) friction_overrides: Vec<(u32, u32, f64)>,
    pub(super) energy: Energy,
    pub(super) initial_total: Option<f64>,
    pub(super) damping_work: Work,
    pub(super) external_work: Work,
    pub(super) wall_work: Work,
    /// The cycle's derived state (pair tables, neighbour reference, timestep) and threads.
    pub(super) pipeline: Pipeline<L>,
    _law: PhantomData<L>,
}

impl<L: ContactLaw> World<L> {
    /// An empty world with the given materials (validated, also against the law's needs)
    /// and parameters ([`Params::validate`]).
    pub fn new(materials: Vec<Material>, params: Params) -> Result<Self> {
        for m in &materials {
            m.validate()?;
            L::check_material(m)?;
        }
        params.validate()?;
        Ok(World {
            particles: ParticleSet::default(),
            materials,
            walls: Vec::new(),
            wall_ids: Vec::new(),
            next_wall_id: 0,
            contacts: ContactSet::default(),
            wall_contacts: ContactSet::default(),
            bonds: Vec::new(),
            bond_stiffness: Vec::new(),
            bond_strengths: Vec::new(),
            contact_bonds: Vec::new(),
            params,
            cracks: Vec::new(),
            time: 0.0,
            step_count: 0,
            friction_overrides: Vec::new(),
            energy: Energy::default(),
            initial_total: None,
            damping_work: Work::default(),
            external_work: Work::default(),
            wall_work: Work::default(),
            pipeline: Pipeline::default(),
            _law: PhantomData,
        })
    }

    /// Adds a ball at rest; returns its index. Fails on a non-positive radius or unknown material.
    pub fn add_particle(&mut self, pos: Vec3, radius: f64, material: usize) -> Result<usize> {
        let n = self.particles.len();
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(Error::parameter(
                format!("particles[{n}].radius"),
                format!("must be positive, got {radius}"),
            ));
        }
        if !(pos.iter().all(|c| c.is_finite())) {
            return Err(Error::parameter(
                format!("particles[{n}].position"),
                "must be finite",
            ));
        }
        let Some(m) = self.materials.get(material) else {
            return Err(Error::parameter(
                format!("particles[{n}].material"),
                format!("no material {material}"),
            ));
        };
        self.pipeline.invalidate_neighbors();
        Ok(self.particles.add(pos, radius, m.density, material as u32))
    }

    /// Adds a wall; returns its handle, which stays valid when other walls are removed.
    pub fn add_wall(&mut self, wall: Wall) -> WallId {
        let id = WallId(self.next_wall_id);
        self.next_wall_id += 1;
        self.walls.push(wall);
        self.wall_ids.push(id);
        self.pipeline.invalidate_pairs();
        self.pipeline.invalidate_neighbors();
        id
    }

    /// The walls in their current order (the order ball-wall contacts index them by).
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The wall behind `id`.
    ///
    /// # Panics
    /// If the wall was removed or `id` belongs to another world (a programming error).
    pub fn wall(&self, id: WallId) -> &Wall {
        &self.walls[self.wall_position(id)]
    }

    /// The wall behind `id`, to set its velocity.
    ///
    /// # Panics
    /// As [`World::wall`].
    pub fn wall_mut(&mut self, id: WallId) -> &mut Wall {
        let k = self.wall_position(id);
        &mut self.walls[k]
    }

    fn wall_position(&self, id: WallId) -> usize {
        self.wall_ids
            .iter()
            .position(|&w| w == id)
            .unwrap_or_else(|| panic!("{id:?} is not a wall of this world (removed?)"))
    }

    /// Removes wall `id` (e.g. a genesis vessel); the other walls' contacts keep their
    /// history and their handles stay valid.
    ///
    /// # Panics
    /// As [`World::wall`].
    pub fn remove_wall(&mut self, id: WallId) {
        let index = self.wall_position(id);
        self.walls.remove(index);
        self.wall_ids.remove(index);
        let w = index as u32;
        self.wall_contacts.states.retain(|c| c.j != w);
        for c in &mut self.wall_contacts.states {
            if c.j > w {
                c.j -= 1;
            }
        }
        self.wall_contacts.reindex(self.particles.len(), false);
        self.pipeline.invalidate_pairs();
        self.pipeline.invalidate_neighbors();
    }

    /// Multiplies every radius by `factor` (radius-expansion genesis), updating masses and
    /// moments of inertia from the materials' densities.
    pub fn scale_radii(&mut self, factor: f64) -> Result<()> {
        crate::dem::material::positive("radius factor", factor)?;
        for q in 0..self.particles.len() {
            let r = self.particles.radius[q] * factor;
            self.set_radius(q, r)?;
        }
        Ok(())
    }

    /// Sets the radius (m) of particle `q`, updating its mass and moment of inertia.
    pub fn set_radius(&mut self, q: usize, radius: f64) -> Result<()> {
        crate::dem::material::positive(&format!("particles[{q}].radius"), radius)?;
        let density = self.materials[self.particles.material[q] as usize].density;
        self.particles.set_radius(q, radius, density);
        self.pipeline.invalidate_neighbors();
        Ok(())
    }

    /// Re-reads material and wall properties (call after editing `materials` or a wall's
    /// `surface`).
    pub fn properties_changed(&mut self) {
        self.pipeline.invalidate_pairs();
        self.pipeline.invalidate_neighbors();
    }

    /// Overrides the friction coefficient of contacts between materials `a` and `b` (an
    /// interface class).
    pub fn set_pair_friction(&mut self, a: usize, b: usize, friction: f64) {
        self.friction_overrides.push((a as u32, b as u32, friction));
        self.pipeline.invalidate_pairs();
    }

    /// Forces a neighbour-list rebuild before the next step (call after changing radii or
    /// teleporting particles).
    pub fn invalidate_neighbors(&mut self) {
        self.pipeline.invalidate_neighbors();
    }

    /// Current timestep in s (0 before the first step or [`World::prepare`]).
    pub fn timestep(&self) -> f64 {
        self.pipeline.timestep()
    }

    /// Share (0 to 1) of the contacts updated in the last step that went through the SIMD
    /// lanes ([`Params::simd`](super::Params)); 0 where they did not run.
    pub fn lane_share(&self) -> f64 {
        self.pipeline.lane_share()
    }

    /// Energies at the last step.
    pub fn energy(&self) -> Energy {
        self.energy
    }

    /// The balance total ([`Energy::total`]) after the first step, the reference against
    /// which the balance is checked (0 before any step).
    pub fn initial_energy_total(&self) -> f64 {
        self.initial_total.unwrap_or(0.0)
    }

    /// Number of ball-ball contacts carrying force.
    pub fn contact_count(&self) -> usize {
        self.contacts.active_count()
    }

    /// Elastic normal force in N (compression positive) of the ball-ball contact `c`: the
    /// law's force at its stored overlap with the current radii and materials (the force of
    /// its last update unless those changed since; 0 before the first).
    pub fn contact_normal_force(&self, c: &ContactState) -> f64 {
        let p = &self.particles;
        let (i, j) = (c.i as usize, c.j as usize);
        let (ra, rb) = (p.radius[i], p.radius[j]);
        // A pair's friction override does not enter its normal force.
        let pair = L::pair(&self.surface_of(i), &self.surface_of(j));
        c.normal_force::<L>(&pair, ra * rb / (ra + rb))
    }

    /// Elastic normal force in N (compression positive) of the ball-wall contact `c` (`c.j`
    /// the wall), as [`World::contact_normal_force`] with the wall's effective radius.
    pub fn wall_contact_normal_force(&self, c: &ContactState) -> f64 {
        let (i, wall) = (c.i as usize, &self.walls[c.j as usize]);
        let pair = L::pair(&self.surface_of(i), &wall.surface);
        c.normal_force::<L>(&pair, wall.effective_radius(self.particles.radius[i]))
    }

    fn surface_of(&self, ball: usize) -> Surface {
        self.materials[self.particles.material[ball] as usize].surface()
    }

    /// Number of intact parallel bonds plus intact contact bonds.
    pub fn intact_bond_count(&self) -> usize {
        self.bonds.iter().filter(|b| b.intact).count()
            + self
                .contacts
                .states
                .iter()
                .filter(|c| c.bond.is_some())
                .count()
    }

    /// Approximate heap memory in bytes held by particles, contacts and bonds.
    pub fn memory_bytes(&self) -> usize {
        self.particles.memory_bytes()
            + self.contacts.memory_bytes()
            + self.wall_contacts.memory_bytes()
            + self.bonds.len() * std::mem::size_of::<ParallelBond>()
            + self.bond_stiffness.len() * std::mem::size_of::<BondStiffness>()
            + self.bond_strengths.len() * std::mem::size_of::<BondStrength>()
            + self.contact_bonds.len() * std::mem::size_of::<ContactBond>()
            + self.pipeline.memory_bytes()
    }

    /// Gap in m between the surfaces of particles `i` and `j` (negative: overlap).
    pub(super) fn gap(&self, i: u32, j: u32) -> f64 {
        let p = &self.particles;
        (p.pos[j as usize] - p.pos[i as usize]).norm() - p.radius[i as usize] - p.radius[j as usize]
    }

    /// Pairs of particles that overlap by more than `tolerance` (m), for scene validation.
    pub fn overlapping_pairs(&mut self, tolerance: f64) -> Result<Vec<(usize, usize, f64)>> {
        self.prepare()?;
        Ok(self
            .contacts
            .states
            .iter()
            .filter_map(|c| {
                let g = -self.gap(c.i, c.j);
                (g > tolerance).then_some((c.i as usize, c.j as usize, g))
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::{Linear, WallShape};

    fn two_balls() -> World<Linear> {
        let m = Material::linear("m", 1000.0, 1e5, 1e5, 0.5);
        let mut w: World<Linear> = World::new(vec![m], Params::default()).unwrap();
        w.add_particle(Vec3::zeros(), 0.01, 0).unwrap();
        w.add_particle(Vec3::new(0.03, 0.0, 0.0), 0.01, 0).unwrap();
        w
    }

    #[test]
    fn scaling_radii_scales_mass_by_the_cube_and_makes_contacts() {
        let mut w = two_balls();
        let m0 = w.particles.mass[0];
        w.prepare().unwrap();
        assert_eq!(w.contact_count(), 0);
        w.scale_radii(1.6).unwrap();
        assert!((w.particles.mass[0] / m0 - 1.6f64.powi(3)).abs() < 1e-12);
        w.step().unwrap();
        assert_eq!(w.contact_count(), 1, "radii 0.016 m at 0.03 m overlap");
        assert!(w.scale_radii(-1.0).is_err());
    }

    #[test]
    fn removing_a_wall_keeps_the_others_contacts() {
        let mut w = two_balls();
        let s = Material::linear("w", 1.0, 1e5, 1e5, 0.0).surface();
        let floor = |z: f64| WallShape::Plane {
            point: Vec3::new(0.0, 0.0, z),
            normal: Vec3::z(),
        };
        let far = w.add_wall(Wall::new("far", floor(-1.0), s));
        let near = w.add_wall(Wall::new("near", floor(-0.009), s));
        w.step().unwrap();
        assert_eq!(w.wall(near).contact_count, 2);
        w.remove_wall(far);
        w.step().unwrap();
        assert_eq!(
            (
                w.walls().len(),
                w.wall(near).name.as_str(),
                w.wall(near).contact_count
            ),
            (1, "near", 2)
        );
    }
}
