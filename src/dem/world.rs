//! The world: particles, contacts, bonds and walls, and one calculation cycle per
//! [`World::step`]: (1) rebuild the neighbour list if needed, (2) contact and bond forces in
//! parallel over chunks of whole particles, A's share summed as the pass goes, B's left in a
//! flat per-contact record, then the ball-wall forces, (3) each particle gathers the rest in
//! a fixed order, adds damping and moves (leapfrog), (4) walls move, (5) energies are
//! booked. Steps (1) to (3) run on the world's [`Team`] chunk by chunk (as many threads as
//! the rayon pool it is stepped in; the calling thread alone up to 512 particles); results
//! are bitwise identical for any thread count.

use super::bond::contact_bond::ContactBond;
use super::bond::parallel_bond::{BondStiffness, ParallelBond, ParallelBondParams};
use super::bond::{BondType, Crack, to_array};
use super::contacts::{ContactSet, PairForce};
use super::damping::{DEFAULT_LOCAL_DAMPING, local_damping};
use super::energy::{Energy, Work};
use super::law::{ContactLaw, ContactState, Kinematics, update_contact, update_contact_in_frame};
use super::material::Material;
use super::math::FrameRotation;
use super::math::Vec3;
use super::neighbors::{candidate_pairs, cell_order};
use super::particles::ParticleSet;
use super::team::{Team, TeamSlot};
use super::timestep::{DEFAULT_SAFETY, TimestepMode, critical_step, scaled_inertia};
use super::walls::{Wall, WallId};
use crate::error::{Error, Result};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::marker::PhantomData;
use std::sync::Arc;

/// Interactions (or particles) per parallel work item; fixed so that partial sums, and
/// therefore results, do not depend on the number of threads.
const CHUNK: usize = 512;

/// How many offending particles an unstable-motion error names.
const BAD_SHOWN: usize = 8;

/// Global parameters of a world (PFC 4.0 defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Gravitational acceleration in m/s^2.
    pub gravity: Vec3,
    /// Local damping coefficient alpha (PFC default 0.7; 0 = off).
    pub local_damping: f64,
    /// Timestep choice.
    pub timestep: TimestepMode,
    /// Verlet skin in m; `None`: 0.2 times the smallest radius.
    pub skin: Option<f64>,
    /// Integrate rotations (false: spins stay as given and moments are ignored).
    pub rotation: bool,
    /// Keep the energy books (contact strain, slip, works); off saves some time per step.
    pub track_energy: bool,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gravity: Vec3::zeros(),
            local_damping: DEFAULT_LOCAL_DAMPING,
            timestep: TimestepMode::Auto {
                safety: DEFAULT_SAFETY,
            },
            skin: None,
            rotation: true,
            track_energy: true,
        }
    }
}

/// A DEM world with contact law `L` (chosen once, monomorphised into the loops).
#[derive(Debug, Clone)]
pub struct World<L: ContactLaw> {
    /// The particles.
    pub particles: ParticleSet,
    /// Materials, indexed by `particles.material`.
    pub materials: Vec<Material>,
    walls: Vec<Wall>,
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
    /// Contact bonds, indexed by [`ContactState::bond`] (a broken one stays, unreferenced).
    pub contact_bonds: Vec<ContactBond>,
    /// Global parameters.
    pub params: Params,
    /// Crack log, in order of occurrence.
    pub cracks: Vec<Crack>,
    /// Simulated time in s.
    pub time: f64,
    /// Steps taken.
    pub step_count: u64,
    dt: f64,
    pairs: Vec<L::Pair>,
    wall_pairs: Vec<L::Pair>,
    friction_overrides: Vec<(u32, u32, f64)>,
    stale_pairs: bool,
    rebuild_due: bool,
    ref_pos: Vec<Vec3>,
    wall_travel: f64,
    energy: Energy,
    initial_total: Option<f64>,
    damping_work: Work,
    external_work: Work,
    wall_work: Work,
    team: TeamSlot,
    _law: PhantomData<L>,
}

/// Per-chunk partial sums of a force pass.
#[derive(Debug, Default)]
struct PassSums {
    strain: f64,
    slip: f64,
    residual: f64,
    viscous: f64,
    released: f64,
    cracks: Vec<Crack>,
}

impl PassSums {
    /// Adds one contact update's energy terms (its crack, if any, is recorded by the caller).
    fn add_contact(&mut self, o: &super::law::Outcome) {
        self.strain += o.strain;
        self.slip += o.slip;
        self.residual += o.residual;
        self.viscous += o.viscous;
    }

    fn merge(parts: Vec<PassSums>) -> PassSums {
        let mut total = PassSums::default();
        for p in parts {
            total.strain += p.strain;
            total.slip += p.slip;
            total.residual += p.residual;
            total.viscous += p.viscous;
            total.released += p.released;
            total.cracks.extend(p.cracks);
        }
        total
    }
}

/// Slots per batch of the contact pass: phase 1 prepares their geometry, phase 2 updates.
const BATCH: usize = 8;

/// What phase 1 of the contact pass leaves for phase 2 about one slot that carries force.
#[derive(Clone, Copy)]
struct Prepared {
    g: PairGeometry,
    frame: FrameRotation,
    /// Index of the slot's first bond in the chunk's bonds.
    first_bond: usize,
    bonded: bool,
    touching: bool,
}

/// Per-chunk partial sums of the particle pass.
#[derive(Debug, Default, Clone)]
struct MotionSums {
    kinetic: f64,
    damping_mid: f64,
    damping_pending: f64,
    external_mid: f64,
    external_pending: f64,
    max_disp2: f64,
    /// First few particles (indices) whose motion is unstable (see [`runaway`]).
    bad: Vec<usize>,
}

/// Geometry of a ball-ball pair at the current positions.
#[derive(Clone, Copy)]
struct PairGeometry {
    kin: Kinematics,
    /// Contact point minus centre of A, and minus centre of B (m).
    arm_a: Vec3,
    arm_b: Vec3,
    rel_spin: Vec3,
}

/// Relative velocity of B to A at the contact point of the previous step (normal `n_old`,
/// overlap `u_old`), with the current velocities.
#[inline]
fn old_rel_vel(p: &ParticleSet, i: usize, j: usize, n_old: Vec3, u_old: f64) -> Vec3 {
    if !u_old.is_finite() {
        return Vec3::zeros();
    }
    let arm_a = n_old * (p.radius[i] - 0.5 * u_old);
    let arm_b = -n_old * (p.radius[j] - 0.5 * u_old);
    (p.vel[j] + p.spin[j].cross(&arm_b)) - (p.vel[i] + p.spin[i].cross(&arm_a))
}

#[inline(always)]
/// `need_radius`, `need_mass`: whether the effective radius and mass are wanted (each costs a
/// division; the linear law without a dashpot needs neither).
fn pair_geometry(
    p: &ParticleSet,
    i: usize,
    j: usize,
    need_radius: bool,
    need_mass: bool,
) -> PairGeometry {
    let d = p.pos[j] - p.pos[i];
    let dist = d.norm();
    let n = if dist > 0.0 { d / dist } else { Vec3::z() };
    let (ra, rb) = (p.radius[i], p.radius[j]);
    let overlap = ra + rb - dist;
    let arm_a = n * (ra - 0.5 * overlap);
    let arm_b = arm_a - d;
    let rel_vel = (p.vel[j] + p.spin[j].cross(&arm_b)) - (p.vel[i] + p.spin[i].cross(&arm_a));
    let (ma, mb) = (p.inertial_mass[i], p.inertial_mass[j]);
    PairGeometry {
        kin: Kinematics {
            normal: n,
            overlap,
            rel_vel,
            rel_vel_old: Vec3::zeros(),
            twist_rate: 0.5 * (p.spin[i] + p.spin[j]).dot(&n),
            r_eff: if need_radius {
                ra * rb / (ra + rb)
            } else {
                0.0
            },
            m_eff: if need_mass { ma * mb / (ma + mb) } else { 0.0 },
        },
        arm_a,
        arm_b,
        rel_spin: p.spin[j] - p.spin[i],
    }
}

impl<L: ContactLaw> World<L> {
    /// An empty world with the given materials (validated) and parameters.
    pub fn new(materials: Vec<Material>, params: Params) -> Result<Self> {
        for m in &materials {
            m.validate()?;
            if L::NAME == "hertz" && (m.shear_modulus.is_none() || m.poisson.is_none()) {
                return Err(Error::parameter(
                    format!("materials.{}", m.name),
                    "the hertz law needs shear_modulus and poisson",
                ));
            }
        }
        match params.timestep {
            TimestepMode::Auto { safety } | TimestepMode::Scaled { safety, .. }
                if !(safety > 0.0 && safety <= 1.0) =>
            {
                return Err(Error::parameter(
                    "safety",
                    format!("{safety} is outside (0, 1]"),
                ));
            }
            _ => {}
        }
        if let TimestepMode::Fixed { dt }
        | TimestepMode::Unchecked { dt }
        | TimestepMode::Scaled { dt, .. } = params.timestep
            && !(dt > 0.0 && dt.is_finite())
        {
            return Err(Error::parameter(
                "timestep",
                format!("must be positive, got {dt}"),
            ));
        }
        if !(0.0..1.0).contains(&params.local_damping) {
            return Err(Error::parameter("local_damping", "must be in [0, 1)"));
        }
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
            contact_bonds: Vec::new(),
            params,
            cracks: Vec::new(),
            time: 0.0,
            step_count: 0,
            dt: 0.0,
            pairs: Vec::new(),
            wall_pairs: Vec::new(),
            friction_overrides: Vec::new(),
            stale_pairs: true,
            rebuild_due: true,
            ref_pos: Vec::new(),
            wall_travel: 0.0,
            energy: Energy::default(),
            initial_total: None,
            damping_work: Work::default(),
            external_work: Work::default(),
            wall_work: Work::default(),
            team: TeamSlot::default(),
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
        self.rebuild_due = true;
        Ok(self.particles.add(pos, radius, m.density, material as u32))
    }

    /// Adds a wall; returns its handle, which stays valid when other walls are removed.
    pub fn add_wall(&mut self, wall: Wall) -> WallId {
        let id = WallId(self.next_wall_id);
        self.next_wall_id += 1;
        self.walls.push(wall);
        self.wall_ids.push(id);
        self.stale_pairs = true;
        self.rebuild_due = true;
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
        let keys: Vec<_> = self
            .wall_contacts
            .states
            .iter()
            .map(|c| (c.i, c.j))
            .collect();
        self.wall_contacts
            .rebuild(&keys, self.particles.len(), false);
        self.stale_pairs = true;
        self.rebuild_due = true;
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
        let p = &mut self.particles;
        let density = self.materials[p.material[q] as usize].density;
        let mass = super::math::sphere_mass(density, radius);
        let inertia = 0.4 * mass * radius * radius;
        p.radius[q] = radius;
        p.mass[q] = mass;
        p.inertia[q] = inertia;
        p.inertial_mass[q] = mass;
        p.inertial_inertia[q] = inertia;
        self.rebuild_due = true;
        Ok(())
    }

    /// Re-reads material and wall properties (call after editing `materials` or a wall's
    /// `surface`).
    pub fn properties_changed(&mut self) {
        self.stale_pairs = true;
        self.rebuild_due = true;
    }

    /// Overrides the friction coefficient of contacts between materials `a` and `b` (an
    /// interface class).
    pub fn set_pair_friction(&mut self, a: usize, b: usize, friction: f64) {
        self.friction_overrides.push((a as u32, b as u32, friction));
        self.stale_pairs = true;
    }

    /// Forces a neighbour-list rebuild before the next step (call after changing radii or
    /// teleporting particles).
    pub fn invalidate_neighbors(&mut self) {
        self.rebuild_due = true;
    }

    /// Current timestep in s (0 before the first step or [`World::prepare`]).
    pub fn timestep(&self) -> f64 {
        self.dt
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
            + self.contact_bonds.len() * std::mem::size_of::<ContactBond>()
            + self.ref_pos.len() * std::mem::size_of::<Vec3>()
    }

    fn refresh_pairs(&mut self) {
        let nm = self.materials.len();
        self.pairs.clear();
        for a in 0..nm {
            for b in 0..nm {
                let mut sa = self.materials[a].surface();
                let mut sb = self.materials[b].surface();
                for &(x, y, mu) in &self.friction_overrides {
                    if (x as usize, y as usize) == (a, b) || (x as usize, y as usize) == (b, a) {
                        sa.friction = mu;
                        sb.friction = mu;
                    }
                }
                self.pairs.push(L::pair(&sa, &sb));
            }
        }
        self.wall_pairs.clear();
        for w in &self.walls {
            for m in &self.materials {
                self.wall_pairs.push(L::pair(&m.surface(), &w.surface));
            }
        }
        self.stale_pairs = false;
    }

    /// Builds pair tables and neighbour lists and sets the timestep (done by the first step;
    /// call it explicitly to inspect contacts or install bonds before stepping).
    pub fn prepare(&mut self) -> Result<()> {
        if self.stale_pairs {
            self.refresh_pairs();
        }
        if self.rebuild_due {
            self.rebuild()?;
        }
        Ok(())
    }

    fn skin(&self) -> f64 {
        self.params
            .skin
            .unwrap_or_else(|| 0.2 * self.particles.min_radius())
    }

    fn rebuild(&mut self) -> Result<()> {
        let skin = self.skin();
        let team = self.team();
        let p = &self.particles;
        let mut keys = candidate_pairs(&team, &p.pos, &p.radius, skin);
        if !self.bonds.is_empty() {
            // Every intact bond keeps a contact slot, wherever its balls have gone.
            keys.extend(self.bonds.iter().filter(|b| b.intact).map(|b| (b.i, b.j)));
            keys.sort_unstable();
            keys.dedup();
        }
        self.contacts.rebuild(&keys, p.len(), true);
        let walls = &self.walls;
        // Ball-wall candidates, in fixed chunks so the order never depends on threads.
        let chunks: Vec<_> = p.pos.chunks(CHUNK).zip(p.radius.chunks(CHUNK)).collect();
        let wall_keys: Vec<(u32, u32)> = team
            .map(chunks, |c, (pos, rad)| {
                let mut keys = Vec::new();
                for (k, (&x, &r)) in pos.iter().zip(rad).enumerate() {
                    for (w, wall) in walls.iter().enumerate() {
                        if wall.geometry(x).1 - r < skin {
                            keys.push(((c * CHUNK + k) as u32, w as u32));
                        }
                    }
                }
                keys
            })
            .concat();
        self.wall_contacts.rebuild(&wall_keys, p.len(), false);
        self.ref_pos.clone_from(&self.particles.pos);
        self.wall_travel = 0.0;
        self.rebuild_due = false;
        self.update_timestep()
    }

    /// Per-ball translational and rotational stiffness sums of the current contacts and bonds
    /// (a ball without any gets its own material's stiffness, as if touching its twin).
    pub fn stiffness_sums(&self) -> Vec<(f64, f64)> {
        let p = &self.particles;
        let nm = self.materials.len();
        let mut k = vec![(0.0, 0.0); p.len()];
        for c in &self.contacts.states {
            let (i, j) = (c.i as usize, c.j as usize);
            let g = pair_geometry(p, i, j, L::NEEDS_RADIUS, false);
            if g.kin.overlap <= 0.0 && c.bond.is_none() {
                continue;
            }
            let pair = &self.pairs[p.material[i] as usize * nm + p.material[j] as usize];
            let kn = L::normal(pair, g.kin.overlap, g.kin.r_eff).1;
            let ks = L::shear_stiffness(pair, g.kin.overlap, g.kin.r_eff);
            let kt = kn.max(ks);
            k[i].0 += kt;
            k[j].0 += kt;
            k[i].1 += ks * g.arm_a.norm_squared();
            k[j].1 += ks * g.arm_b.norm_squared();
        }
        for c in &self.wall_contacts.states {
            let (i, w) = (c.i as usize, c.j as usize);
            let wall = &self.walls[w];
            let (_, dist) = wall.geometry(p.pos[i]);
            let u = p.radius[i] - dist;
            if u <= 0.0 {
                continue;
            }
            let r_eff = wall.effective_radius(p.radius[i]);
            let pair = &self.wall_pairs[w * nm + p.material[i] as usize];
            let kn = L::normal(pair, u, r_eff).1;
            let ks = L::shear_stiffness(pair, u, r_eff);
            k[i].0 += kn.max(ks);
            k[i].1 += ks * (p.radius[i] - 0.5 * u).powi(2);
        }
        for b in self.bonds.iter().filter(|b| b.intact) {
            let (t, r) = b.stiffness(&self.bond_stiffness[b.stiffness_index as usize]);
            for q in [b.i as usize, b.j as usize] {
                k[q].0 += t;
                k[q].1 += r;
            }
        }
        for (q, kq) in k.iter_mut().enumerate() {
            if kq.0 == 0.0 {
                let m = p.material[q] as usize;
                let pair = &self.pairs[m * nm + m];
                let r = p.radius[q];
                let u = 0.01 * r;
                *kq = (
                    2.0 * L::normal(pair, u, 0.5 * r).1,
                    2.0 * L::shear_stiffness(pair, u, 0.5 * r) * r * r,
                );
            }
        }
        k
    }

    /// The critical timestep in s (smallest per-ball estimate, safety factor not applied),
    /// with the index of the ball that sets it.
    pub fn critical_timestep(&self) -> (f64, usize) {
        let p = &self.particles;
        let mut best = (f64::INFINITY, 0);
        for (q, &(kt, kr)) in self.stiffness_sums().iter().enumerate() {
            let ii = if self.params.rotation {
                p.inertial_inertia[q]
            } else {
                f64::INFINITY
            };
            let t = critical_step(p.inertial_mass[q], ii, kt, kr);
            if t < best.0 {
                best = (t, q);
            }
        }
        best
    }

    fn update_timestep(&mut self) -> Result<()> {
        if self.particles.is_empty() {
            self.dt = match self.params.timestep {
                TimestepMode::Fixed { dt }
                | TimestepMode::Unchecked { dt }
                | TimestepMode::Scaled { dt, .. } => dt,
                TimestepMode::Auto { .. } => 0.0,
            };
            return Ok(());
        }
        match self.params.timestep {
            TimestepMode::Auto { safety } => {
                let (t, _) = self.critical_timestep();
                if !t.is_finite() {
                    return Err(Error::Numerical {
                        message: "no stiffness anywhere: cannot choose an automatic timestep"
                            .into(),
                    });
                }
                self.dt = safety * t;
            }
            TimestepMode::Fixed { dt } => {
                let (t, q) = self.critical_timestep();
                if dt > t {
                    return Err(Error::parameter(
                        "timestep",
                        format!(
                            "{dt:e} s exceeds the critical timestep {t:e} s (set by particle {}) at step {}",
                            self.particles.id[q], self.step_count
                        ),
                    ));
                }
                self.dt = dt;
            }
            TimestepMode::Unchecked { dt } => self.dt = dt,
            TimestepMode::Scaled { dt, safety } => {
                let sums = self.stiffness_sums();
                let p = &mut self.particles;
                for (q, &(kt, kr)) in sums.iter().enumerate() {
                    let (m, i) = scaled_inertia(p.mass[q], p.inertia[q], kt, kr, dt, safety);
                    p.inertial_mass[q] = m;
                    p.inertial_inertia[q] = i;
                }
                self.dt = dt;
            }
        }
        Ok(())
    }

    /// Renumbers the particles in the cell order of the neighbour grid, so that neighbours
    /// sit close in memory; contact and bond histories follow them. `particles.id` keeps each
    /// particle's original index (outputs and crack logs use it). Call it once after building
    /// a packing, before referring to particles by index.
    pub fn sort_spatially(&mut self) {
        let n = self.particles.len();
        if n == 0 {
            return;
        }
        let order = cell_order(&self.particles.pos, &self.particles.radius, self.skin());
        let mut new_of_old = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        self.particles.permute(&order);
        for c in &mut self.contacts.states {
            let (a, b) = (new_of_old[c.i as usize], new_of_old[c.j as usize]);
            (c.i, c.j) = (a.min(b), a.max(b));
            if a > b {
                // A and B swap: the normal and the force on B change sign.
                c.normal = -c.normal;
                c.shear = -c.shear;
            }
        }
        self.contacts.states.sort_by_key(|c| (c.i, c.j));
        let keys: Vec<_> = self.contacts.states.iter().map(|c| (c.i, c.j)).collect();
        self.contacts.rebuild(&keys, n, true);
        for c in &mut self.wall_contacts.states {
            c.i = new_of_old[c.i as usize];
        }
        self.wall_contacts.states.sort_by_key(|c| (c.i, c.j));
        let keys: Vec<_> = self
            .wall_contacts
            .states
            .iter()
            .map(|c| (c.i, c.j))
            .collect();
        self.wall_contacts.rebuild(&keys, n, false);
        for b in &mut self.bonds {
            let (x, y) = (new_of_old[b.i as usize], new_of_old[b.j as usize]);
            (b.i, b.j) = (x.min(y), x.max(y));
            if x > y {
                b.shear_force = -b.shear_force;
                b.bending_moment = -b.bending_moment;
            }
        }
        self.bonds_changed();
    }

    /// Installs contact bonds at every contact (gap <= `gap` m) between a ball of material
    /// `a` and one of material `b`. Returns how many were installed.
    pub fn install_contact_bonds(
        &mut self,
        a: usize,
        b: usize,
        bond: ContactBond,
        gap: f64,
    ) -> Result<usize> {
        if !L::TENSION {
            return Err(Error::parameter(
                "bonds",
                format!(
                    "contact bonds need a law with tension; `{}` has none",
                    L::NAME
                ),
            ));
        }
        self.prepare()?;
        let mut count = 0;
        for idx in 0..self.contacts.states.len() {
            let c = self.contacts.states[idx];
            if self.pair_matches(c.i, c.j, a, b) && self.gap(c.i, c.j) <= gap {
                self.contacts.states[idx].bond = Some(self.contact_bonds.len() as u32);
                self.contact_bonds.push(bond);
                count += 1;
            }
        }
        Ok(count)
    }

    /// Installs a contact bond between particles `i` and `j` (which need not touch).
    pub fn add_contact_bond(&mut self, i: usize, j: usize, bond: ContactBond) -> Result<()> {
        if !L::TENSION {
            return Err(Error::parameter(
                "bonds",
                format!(
                    "contact bonds need a law with tension; `{}` has none",
                    L::NAME
                ),
            ));
        }
        self.check_pair(i, j)?;
        self.prepare()?;
        let key = (i.min(j) as u32, i.max(j) as u32);
        let index = Some(self.contact_bonds.len() as u32);
        self.contact_bonds.push(bond);
        match self
            .contacts
            .states
            .binary_search_by(|c| (c.i, c.j).cmp(&key))
        {
            Ok(idx) => self.contacts.states[idx].bond = index,
            Err(idx) => {
                let mut c = ContactState::new(key.0, key.1);
                c.bond = index;
                self.contacts.states.insert(idx, c);
                let keys: Vec<_> = self.contacts.states.iter().map(|c| (c.i, c.j)).collect();
                self.contacts.rebuild(&keys, self.particles.len(), true);
            }
        }
        Ok(())
    }

    /// Installs parallel bonds at every contact (gap <= `gap` m) between materials `a` and
    /// `b`, strengths drawn from normal distributions (truncated to positive values) with
    /// `seed`. Returns how many were installed.
    pub fn install_parallel_bonds(
        &mut self,
        a: usize,
        b: usize,
        params: &ParallelBondParams,
        gap: f64,
        seed: u64,
    ) -> Result<usize> {
        validate_bond_params(params)?;
        self.prepare()?;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let stiffness = self.stiffness_index(params);
        let pairs: Vec<(u32, u32)> = self
            .contacts
            .states
            .iter()
            .filter(|c| self.pair_matches(c.i, c.j, a, b) && self.gap(c.i, c.j) <= gap)
            .map(|c| (c.i, c.j))
            .collect();
        for &(i, j) in &pairs {
            let tensile = draw(&mut rng, params.tensile_strength, params.tensile_std);
            let shear = draw(&mut rng, params.shear_strength, params.shear_std);
            let p = &self.particles;
            self.bonds.push(ParallelBond::new(
                i,
                j,
                p.radius[i as usize],
                p.radius[j as usize],
                params,
                stiffness,
                tensile,
                shear,
            ));
        }
        self.bonds_changed();
        Ok(pairs.len())
    }

    /// Installs one parallel bond between `i` and `j` with the mean strengths. Returns its
    /// index in `bonds` (kept sorted by pair, so valid until the next bond is added).
    pub fn add_parallel_bond(
        &mut self,
        i: usize,
        j: usize,
        params: &ParallelBondParams,
    ) -> Result<usize> {
        validate_bond_params(params)?;
        self.check_pair(i, j)?;
        let stiffness = self.stiffness_index(params);
        let p = &self.particles;
        let (a, b) = (i.min(j), i.max(j));
        let key = (a as u32, b as u32);
        // After the bonds of the same or smaller keys: `bonds` stays sorted.
        let at = self.bonds.partition_point(|b| (b.i, b.j) <= key);
        self.bonds.insert(
            at,
            ParallelBond::new(
                key.0,
                key.1,
                p.radius[a],
                p.radius[b],
                params,
                stiffness,
                params.tensile_strength,
                params.shear_strength,
            ),
        );
        self.rebuild_due = true;
        Ok(at)
    }

    /// Index of `params`' stiffnesses in [`World::bond_stiffness`], added if new.
    fn stiffness_index(&mut self, params: &ParallelBondParams) -> u32 {
        let k = BondStiffness {
            kn: params.kn,
            ks: params.ks,
        };
        match self.bond_stiffness.iter().position(|s| *s == k) {
            Some(at) => at as u32,
            None => {
                self.bond_stiffness.push(k);
                self.bond_stiffness.len() as u32 - 1
            }
        }
    }

    /// Restores the order of `bonds` (stable, by key) and asks for a rebuild, which gives
    /// every intact bond a contact slot.
    fn bonds_changed(&mut self) {
        self.bonds.sort_by_key(|b| (b.i, b.j));
        self.rebuild_due = true;
    }

    fn check_pair(&self, i: usize, j: usize) -> Result<()> {
        let n = self.particles.len();
        if i >= n || j >= n || i == j {
            return Err(Error::parameter(
                "bonds",
                format!("bad particle pair ({i}, {j}) for {n} particles"),
            ));
        }
        // A bond spans touching particles: a gap above 1 % of the smaller radius is a mistake.
        let gap = self.gap(i as u32, j as u32);
        let r_min = self.particles.radius[i].min(self.particles.radius[j]);
        if gap > 0.01 * r_min {
            return Err(Error::parameter(
                "bonds",
                format!(
                    "particles {i} and {j} are {gap:e} m apart: a bond needs touching particles"
                ),
            ));
        }
        Ok(())
    }

    fn pair_matches(&self, i: u32, j: u32, a: usize, b: usize) -> bool {
        let (mi, mj) = (
            self.particles.material[i as usize] as usize,
            self.particles.material[j as usize] as usize,
        );
        (mi, mj) == (a, b) || (mi, mj) == (b, a)
    }

    fn gap(&self, i: u32, j: u32) -> f64 {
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

    /// Runs `n` steps.
    pub fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// The team that runs the passes of a step: as many threads as the rayon pool the world
    /// is stepped in, one (no helper thread) while a single chunk holds every particle.
    fn team(&mut self) -> Arc<Team> {
        let threads = if self.particles.len() > CHUNK {
            rayon::current_num_threads()
        } else {
            1
        };
        self.team.get(threads)
    }

    /// One calculation cycle. Fails with [`Error::Numerical`] on a non-finite state or a
    /// particle that moved more than its radius in the step (an unstable timestep).
    pub fn step(&mut self) -> Result<()> {
        self.prepare()?;
        let dt = self.dt;
        let energy = self.params.track_energy;
        let team = self.team();
        let (contact, bond) = if energy {
            self.contact_pass::<true>(&team, dt)
        } else {
            self.contact_pass::<false>(&team, dt)
        };
        let wall = match (self.walls.is_empty(), energy) {
            (true, _) => PassSums::default(),
            (false, true) => self.wall_pass::<true>(&team, dt),
            (false, false) => self.wall_pass::<false>(&team, dt),
        };
        let motion = if energy {
            self.motion_pass::<true>(&team, dt)
        } else {
            self.motion_pass::<false>(&team, dt)
        };
        if !motion.bad.is_empty() {
            let ids: Vec<u32> = motion.bad.iter().map(|&q| self.particles.id[q]).collect();
            return Err(Error::Numerical {
                message: format!(
                    "unstable motion (non-finite state, or a move longer than the radius in one step) at step {} (t = {:e} s, timestep {:e} s) of particles {ids:?} (ids; first {} shown)",
                    self.step_count,
                    self.time,
                    dt,
                    ids.len()
                ),
            });
        }
        let mut travel = 0.0_f64;
        let (mut mid, mut pending) = (0.0, 0.0);
        for w in &mut self.walls {
            let (m, p) = w.work_terms(dt);
            mid += m;
            pending += p;
            travel = travel.max(w.advance(dt));
        }
        self.wall_work.add(mid, pending);
        self.damping_work
            .add(motion.damping_mid, motion.damping_pending);
        self.external_work
            .add(motion.external_mid, motion.external_pending);
        let e = &mut self.energy;
        e.kinetic = motion.kinetic;
        e.contact_strain = contact.strain + wall.strain;
        e.bond_strain = bond.strain;
        e.slip += contact.slip + wall.slip;
        e.contact_residual += contact.residual + wall.residual;
        e.viscous += contact.viscous + wall.viscous;
        e.bond_break += bond.released;
        e.damping = -self.damping_work.value();
        e.external_work = self.external_work.value();
        e.boundary_work = self.wall_work.value();
        self.initial_total.get_or_insert(e.total());
        let mut cracks = contact.cracks;
        cracks.extend(bond.cracks);
        cracks.extend(wall.cracks);
        self.cracks.extend(cracks);
        self.time += dt;
        self.step_count += 1;
        self.wall_travel += travel;
        let skin = self.skin();
        let d = motion.max_disp2.sqrt();
        if 2.0 * d >= skin || d + self.wall_travel >= skin {
            self.rebuild_due = true;
        }
        Ok(())
    }

    /// Contacts and the parallel bonds of their pairs, in one pass over the contact slots
    /// in chunks of whole particles (as A): the pair geometry is computed once and the
    /// slot's force record holds both; A's share is summed into `particles.force` and
    /// `torque` as the pass goes (slot order), B's is left in the record. Returns the contact
    /// and the bond sums apart.
    fn contact_pass<const ENERGY: bool>(&mut self, team: &Team, dt: f64) -> (PassSums, PassSums) {
        let n = self.particles.len();
        let mut acc_f = std::mem::take(&mut self.particles.force);
        let mut acc_t = std::mem::take(&mut self.particles.torque);
        let p = &self.particles;
        let pairs = &self.pairs;
        let nm = self.materials.len();
        let (time, step) = (self.time, self.step_count);
        let bond_stiffness = &self.bond_stiffness;
        let contact_bonds = &self.contact_bonds;
        let starts = &self.contacts.starts;
        let n_chunks = n.div_ceil(CHUNK);
        // Slot (and bond) ranges of the particle chunks: contiguous and disjoint.
        let slot_end = |c: usize| starts[((c + 1) * CHUNK).min(n)] as usize;
        let slot_ends = (0..n_chunks).map(slot_end);
        let states = split_at_ends(&mut self.contacts.states, slot_ends.clone());
        let forces = split_at_ends(&mut self.contacts.forces, slot_ends.clone());
        // The bonds of a chunk: those whose A is in it (both lists are sorted by key).
        let bond_ends: Vec<usize> = (0..n_chunks)
            .map(|c| {
                let p_end = ((c + 1) * CHUNK).min(n);
                self.bonds.partition_point(|b| (b.i as usize) < p_end)
            })
            .collect();
        let bonds = split_at_ends(&mut self.bonds, bond_ends.into_iter());
        let chunks: Vec<_> = states
            .into_iter()
            .zip(forces)
            .zip(bonds)
            .zip(acc_f.chunks_mut(CHUNK))
            .zip(acc_t.chunks_mut(CHUNK))
            .collect();
        let parts: Vec<(PassSums, PassSums)> =
            team.map(chunks, |c, ((((states, forces), bonds), fa), ta)| {
                let mut sums = PassSums::default();
                let mut bond_sums = PassSums::default();
                let p0 = c * CHUNK;
                // The chunk's first bond whose key is not below the slot's.
                let mut next_bond = 0;
                fa.fill(Vec3::zeros());
                ta.fill(Vec3::zeros());
                for base in (0..states.len()).step_by(BATCH) {
                    let end = (base + BATCH).min(states.len());
                    // Phase 1: geometry and frame rotation of a few slots at once; they do
                    // not depend on each other, so their square roots and divisions overlap.
                    let mut prepared = [None; BATCH];
                    for (st, prep) in states[base..end].iter().zip(&mut prepared) {
                        let (i, j) = (st.i as usize, st.j as usize);
                        while bonds
                            .get(next_bond)
                            .is_some_and(|b| (b.i, b.j) < (st.i, st.j))
                        {
                            next_bond += 1;
                        }
                        let first_bond = next_bond;
                        let bonded = bonds
                            .get(first_bond)
                            .is_some_and(|b| (b.i, b.j) == (st.i, st.j));
                        let reach = p.radius[i] + p.radius[j];
                        let touching = st.bond.is_some()
                            || st.overlap > 0.0
                            || (p.pos[j] - p.pos[i]).norm_squared() < reach * reach;
                        if !touching && !bonded {
                            // Apart now and at the last update: the record is already zero
                            // (written so by that update, or by the rebuild).
                            continue;
                        }
                        let pair = &pairs[p.material[i] as usize * nm + p.material[j] as usize];
                        let dashpot = L::damping_ratio(pair) > 0.0;
                        let g = pair_geometry(p, i, j, L::NEEDS_RADIUS, dashpot);
                        // The frame rotation from the contact's last normal, shared with the
                        // bonds whose last normal is the same (the usual case).
                        let frame =
                            FrameRotation::new(st.normal, g.kin.normal, g.kin.twist_rate * dt);
                        *prep = Some(Prepared {
                            g,
                            frame,
                            first_bond,
                            bonded,
                            touching,
                        });
                    }
                    // Phase 2: the force updates.
                    for (k, prep) in prepared[..end - base].iter().enumerate() {
                        let Some(Prepared {
                            mut g,
                            frame,
                            first_bond,
                            bonded,
                            touching,
                        }) = *prep
                        else {
                            continue;
                        };
                        let (st, out) = (&mut states[base + k], &mut forces[base + k]);
                        let (i, j) = (st.i as usize, st.j as usize);
                        let pair = &pairs[p.material[i] as usize * nm + p.material[j] as usize];
                        let (mut force, mut moment) = (Vec3::zeros(), Vec3::zeros());
                        if touching && ENERGY {
                            g.kin.rel_vel_old = old_rel_vel(p, i, j, st.normal, st.overlap);
                        }
                        // A crack log entry at this pair's contact point.
                        let crack = |kind, bond, tensile, shear| Crack {
                            kind,
                            bond,
                            position: to_array(p.pos[i] + g.arm_a),
                            time,
                            step,
                            particles: [p.id[i], p.id[j]],
                            tensile,
                            shear,
                        };
                        if touching {
                            let o = update_contact_in_frame::<L, ENERGY>(
                                pair,
                                &g.kin,
                                st,
                                contact_bonds,
                                dt,
                                Some(&frame),
                            );
                            force = o.force;
                            sums.add_contact(&o);
                            if let Some((kind, tensile, shear)) = o.crack {
                                sums.cracks
                                    .push(crack(kind, BondType::Contact, tensile, shear));
                            }
                        }
                        if bonded {
                            // The bond's frame is the slot's: keep its normal current.
                            st.normal = g.kin.normal;
                            for b in bonds[first_bond..]
                                .iter_mut()
                                .take_while(|b| (b.i, b.j) == (st.i, st.j))
                                .filter(|b| b.intact)
                            {
                                let o = b.update_in_frame(
                                    &bond_stiffness[b.stiffness_index as usize],
                                    &frame,
                                    g.kin.normal,
                                    g.kin.rel_vel,
                                    g.rel_spin,
                                    dt,
                                    ENERGY,
                                );
                                force += o.force;
                                moment += o.moment;
                                bond_sums.strain += o.strain;
                                bond_sums.released += o.released;
                                if let Some((kind, sigma, tau)) = o.crack {
                                    bond_sums.cracks.push(crack(
                                        kind,
                                        BondType::Parallel,
                                        sigma,
                                        tau,
                                    ));
                                }
                            }
                        }
                        fa[i - p0] -= force;
                        ta[i - p0] += g.arm_a.cross(&(-force)) - moment;
                        *out = PairForce {
                            force,
                            torque: g.arm_b.cross(&force) + moment,
                        };
                    }
                }
                (sums, bond_sums)
            });
        self.particles.force = acc_f;
        self.particles.torque = acc_t;
        let (contact, bond): (Vec<_>, Vec<_>) = parts.into_iter().unzip();
        (PassSums::merge(contact), PassSums::merge(bond))
    }

    fn wall_pass<const ENERGY: bool>(&mut self, team: &Team, dt: f64) -> PassSums {
        let p = &self.particles;
        let walls = &self.walls;
        let wall_pairs = &self.wall_pairs;
        let contact_bonds = &self.contact_bonds;
        let nm = self.materials.len();
        let (time, step) = (self.time, self.step_count);
        let chunks: Vec<_> = self
            .wall_contacts
            .states
            .chunks_mut(CHUNK)
            .zip(self.wall_contacts.forces.chunks_mut(CHUNK))
            .collect();
        let parts: Vec<PassSums> = team.map(chunks, |_, (states, forces)| {
            let mut sums = PassSums::default();
            for (st, out) in states.iter_mut().zip(forces.iter_mut()) {
                let (i, w) = (st.i as usize, st.j as usize);
                let wall = &walls[w];
                let (n, dist) = wall.geometry(p.pos[i]);
                let r = p.radius[i];
                let overlap = r - dist;
                if overlap <= 0.0 && st.bond.is_none() && st.overlap <= 0.0 {
                    // Apart now and at the last update: the record is already zero.
                    continue;
                }
                let arm = n * (r - 0.5 * overlap);
                let arm_old = st.normal * (r - 0.5 * st.overlap);
                let kin = Kinematics {
                    normal: n,
                    overlap,
                    rel_vel: wall.surface_velocity(n) - (p.vel[i] + p.spin[i].cross(&arm)),
                    rel_vel_old: if ENERGY && st.overlap.is_finite() {
                        wall.surface_velocity(st.normal) - (p.vel[i] + p.spin[i].cross(&arm_old))
                    } else {
                        Vec3::zeros()
                    },
                    twist_rate: 0.5 * p.spin[i].dot(&n),
                    r_eff: wall.effective_radius(r),
                    m_eff: p.inertial_mass[i],
                };
                let pair = &wall_pairs[w * nm + p.material[i] as usize];
                let o = update_contact::<L, ENERGY>(pair, &kin, st, contact_bonds, dt);
                *out = PairForce {
                    force: o.force,
                    torque: arm.cross(&(-o.force)),
                };
                sums.add_contact(&o);
                if let Some((kind, tensile, shear)) = o.crack {
                    sums.cracks.push(Crack {
                        kind,
                        bond: BondType::Contact,
                        position: to_array(p.pos[i] + arm),
                        time,
                        step,
                        particles: [p.id[i], u32::MAX],
                        tensile,
                        shear,
                    });
                }
            }
            sums
        });
        // Per-wall measurements, summed serially in contact order (deterministic).
        for w in &mut self.walls {
            w.force = Vec3::zeros();
            w.radial_force = 0.0;
            w.contact_count = 0;
            w.stiffness_sum = 0.0;
        }
        for (st, f) in self
            .wall_contacts
            .states
            .iter()
            .zip(&self.wall_contacts.forces)
        {
            if !st.is_active() {
                continue;
            }
            let w = &mut self.walls[st.j as usize];
            w.force += f.force;
            if matches!(w.shape, super::walls::WallShape::Cylinder { .. }) {
                w.radial_force += f.force.dot(&st.normal);
            }
            if st.overlap > 0.0 {
                w.contact_count += 1;
                let i = st.i as usize;
                let r_eff = w.effective_radius(p.radius[i]);
                w.stiffness_sum += L::normal(
                    &self.wall_pairs[st.j as usize * nm + p.material[i] as usize],
                    st.overlap,
                    r_eff,
                )
                .1;
            }
        }
        PassSums::merge(parts)
    }

    fn motion_pass<const ENERGY: bool>(&mut self, team: &Team, dt: f64) -> MotionSums {
        let params = self.params;
        let contacts = &self.contacts;
        let walls = &self.wall_contacts;
        let ref_pos = &self.ref_pos;
        let p = &mut self.particles;
        let (mass, radius, im, ii, fixity, ext_f, ext_t) = (
            &p.mass,
            &p.radius,
            &p.inertial_mass,
            &p.inertial_inertia,
            &p.fixity,
            &p.ext_force,
            &p.ext_torque,
        );
        let chunks: Vec<_> = p
            .pos
            .chunks_mut(CHUNK)
            .zip(p.vel.chunks_mut(CHUNK))
            .zip(p.spin.chunks_mut(CHUNK))
            .zip(p.force.chunks_mut(CHUNK))
            .zip(p.torque.chunks_mut(CHUNK))
            .collect();
        let parts: Vec<MotionSums> =
            team.map(chunks, |c, ((((pos, vel), spin), force), torque)| {
                let mut s = MotionSums::default();
                for k in 0..pos.len() {
                    let q = c * CHUNK + k;
                    let f_ext = ext_f[q] + params.gravity * mass[q];
                    // A's share of the ball-ball contacts was summed by the contact pass.
                    let mut f = force[k] + f_ext;
                    let mut t = torque[k] + ext_t[q];
                    for c in &walls.forces[walls.slots_of(q)] {
                        f -= c.force;
                        t += c.torque;
                    }
                    for &s in contacts.csr.of(q) {
                        let c = &contacts.forces[s as usize];
                        f += c.force;
                        t += c.torque;
                    }
                    force[k] = f;
                    torque[k] = t;
                    let fx = fixity[q];
                    let lin = advance::<ENERGY>(
                        &mut vel[k],
                        f,
                        f_ext,
                        im[q],
                        fx,
                        params.local_damping,
                        dt,
                    );
                    let mut sum = lin;
                    if params.rotation {
                        let rot = advance::<ENERGY>(
                            &mut spin[k],
                            t,
                            ext_t[q],
                            ii[q],
                            fx >> 3,
                            params.local_damping,
                            dt,
                        );
                        sum.0 += rot.0;
                        sum.1 += rot.1;
                        sum.2 += rot.2;
                        sum.3 += rot.3;
                        sum.4 += rot.4;
                    }
                    s.kinetic += sum.0;
                    s.damping_mid += sum.1;
                    s.damping_pending += sum.2;
                    s.external_mid += sum.3;
                    s.external_pending += sum.4;
                    pos[k] += vel[k] * dt;
                    if s.bad.len() < BAD_SHOWN && runaway(pos[k], vel[k], spin[k], radius[q], dt) {
                        s.bad.push(q);
                    }
                    let d2 = ref_pos
                        .get(q)
                        .map_or(f64::INFINITY, |r| (pos[k] - r).norm_squared());
                    s.max_disp2 = s.max_disp2.max(d2);
                }
                s
            });
        let mut total = MotionSums::default();
        for s in parts {
            total.kinetic += s.kinetic;
            total.damping_mid += s.damping_mid;
            total.damping_pending += s.damping_pending;
            total.external_mid += s.external_mid;
            total.external_pending += s.external_pending;
            total.max_disp2 = total.max_disp2.max(s.max_disp2);
            total.bad.extend(s.bad);
            total.bad.truncate(BAD_SHOWN);
        }
        total
    }
}

/// True if a particle's new state is unstable: a NaN or infinity anywhere makes the sum
/// non-finite (so does an overflow of the sum itself, which only a state near f64::MAX can
/// cause), and a move longer than the radius `r` (m) in one step `dt` (s) is no physical
/// motion but a timestep beyond the stability limit (it would also skip contacts).
#[inline(always)]
fn runaway(pos: Vec3, vel: Vec3, spin: Vec3, r: f64, dt: f64) -> bool {
    !(pos + vel + spin).sum().is_finite() || (vel * dt).norm_squared() > r * r
}

/// Leapfrog update of one velocity-like vector `v` under unbalanced load `f` (of which
/// `f_ext` is external), inertia `m`, fixity bits `fx` (low three), local damping `alpha`.
/// Returns (kinetic energy 1/2 m v-.v+, damping work midpoint and pending, external plus
/// constraint work midpoint and pending); the works are 0 unless `ENERGY`.
#[inline(always)]
fn advance<const ENERGY: bool>(
    v: &mut Vec3,
    f: Vec3,
    f_ext: Vec3,
    m: f64,
    fx: u8,
    alpha: f64,
    dt: f64,
) -> (f64, f64, f64, f64, f64) {
    let v_old = *v;
    let mut f_d = if alpha > 0.0 {
        local_damping(f, v_old, alpha)
    } else {
        Vec3::zeros()
    };
    let mut v_new = v_old + (f + f_d) * (dt / m);
    let mut f_c = Vec3::zeros();
    if fx & 7 != 0 {
        for k in 0..3 {
            if fx & (1 << k) != 0 {
                f_d[k] = 0.0;
                v_new[k] = v_old[k];
                f_c[k] = -f[k];
            }
        }
    }
    *v = v_new;
    if !ENERGY {
        return (0.5 * m * v_old.dot(&v_new), 0.0, 0.0, 0.0, 0.0);
    }
    let mean = (v_old + v_new) * (0.5 * dt);
    let half_new = v_new * (0.5 * dt);
    let supplied = f_ext + f_c;
    (
        0.5 * m * v_old.dot(&v_new),
        f_d.dot(&mean),
        f_d.dot(&half_new),
        supplied.dot(&mean),
        supplied.dot(&half_new),
    )
}

/// Splits `s` into consecutive pieces ending at `ends` (increasing, the last `s.len()`).
fn split_at_ends<T>(mut s: &mut [T], ends: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    let mut pieces = Vec::new();
    let mut at = 0;
    for end in ends {
        let (piece, rest) = std::mem::take(&mut s).split_at_mut(end - at);
        pieces.push(piece);
        s = rest;
        at = end;
    }
    pieces
}

fn draw(rng: &mut rand_xoshiro::Xoshiro256PlusPlus, mean: f64, std: f64) -> f64 {
    if std <= 0.0 {
        return mean;
    }
    let normal = Normal::new(mean, std).expect("std checked positive");
    loop {
        let x = normal.sample(rng);
        if x > 0.0 {
            return x;
        }
    }
}

fn validate_bond_params(p: &ParallelBondParams) -> Result<()> {
    use super::material::{non_negative, positive};
    positive("pb_kn", p.kn)?;
    positive("pb_ks", p.ks)?;
    positive("pb_radius", p.radius_multiplier)?;
    positive("pb_nstren", p.tensile_strength)?;
    positive("pb_sstren", p.shear_strength)?;
    non_negative("pb_nstren_std", p.tensile_std)?;
    non_negative("pb_sstren_std", p.shear_std)?;
    Ok(())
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
