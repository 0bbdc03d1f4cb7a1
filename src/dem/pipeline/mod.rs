//! The calculation cycle, one [`World::step`] at a time:
//! 1. [`rebuild`]: pair tables when properties changed, and the neighbour list (cell grid
//!    plus Verlet skin) with the timestep when a particle may have crossed the skin;
//! 2. [`wall_pass`]: the ball-wall forces and each wall's measurements;
//!    [`contact_pass`]: contact and bond forces in parallel over chunks of whole particles,
//!    A's share summed as the pass goes, B's left in a flat per-contact record;
//! 3. [`motion_pass`]: each particle gathers the rest in a fixed order, adds damping and
//!    moves (leapfrog); on one thread chunk by chunk behind the contact pass;
//! 4. walls move and the energies are booked.
//!
//! Steps 1 to 3 run on the world's [`Team`] chunk by chunk (as many threads as the rayon pool
//! it is stepped in; the calling thread alone up to 512 particles); results are
//! bitwise identical for any thread count. [`reorder`] renumbers particles in cell order;
//! [`timestep`] holds the stiffness sums and the timestep choice.

mod contact_pass;
mod geometry;
mod lanes;
mod motion_pass;
mod network;
mod rebuild;
mod reorder;
mod timestep;
mod wall_pass;

use super::bond::Crack;
use super::law::{ContactLaw, Outcome};
use super::math::Vec3;
use super::team::{Team, TeamSlot};
use super::world::World;
use crate::error::{Error, Result};
use motion_pass::MotionSums;
use std::sync::Arc;

use crate::dem::neighbors::CHUNK;

/// What the cycle derives from a world's data and keeps between steps (pair tables, the
/// Verlet reference positions, the timestep), and the world's thread team. A clone starts
/// without a team and makes its own.
#[derive(Debug, Clone)]
pub(super) struct Pipeline<L: ContactLaw> {
    dt: f64,
    /// Ball-ball pair properties, `material(A) * materials + material(B)`.
    pairs: Vec<L::Pair>,
    /// Ball-wall pair properties, `wall * materials + material(ball)`.
    wall_pairs: Vec<L::Pair>,
    stale_pairs: bool,
    rebuild_due: bool,
    /// Whether the contact pass uses its SIMD lanes (where `Params::simd` allows them and the
    /// CPU has them): set at each neighbour rebuild, and kept after a step only if at least
    /// half of the slots it updated went through the lanes (those of contact-bonded or damped
    /// specimens seldom do).
    lanes_pay: bool,
    /// Share of the slots updated in the last step that went through the lanes (0 when the
    /// lanes did not run).
    lane_share: f64,
    /// Positions at the last neighbour rebuild, in single precision (12 B per ball; the
    /// displacement check allows for the rounding, [`Pipeline::ref_rounding`]).
    ref_pos: Vec<nalgebra::Vector3<f32>>,
    /// Bound in m on the error of a displacement measured from `ref_pos` that its rounding
    /// to single precision causes.
    ref_rounding: f64,
    /// Largest wall travel summed since the last rebuild, in m.
    wall_travel: f64,
    /// The network's stiffest mode at the last timestep refresh (warm start of the next).
    mode: network::StoredMode,
    team: TeamSlot,
}

impl<L: ContactLaw> Default for Pipeline<L> {
    fn default() -> Self {
        Pipeline {
            dt: 0.0,
            pairs: Vec::new(),
            wall_pairs: Vec::new(),
            stale_pairs: true,
            rebuild_due: true,
            lanes_pay: true,
            lane_share: 0.0,
            ref_pos: Vec::new(),
            ref_rounding: 0.0,
            wall_travel: 0.0,
            mode: Vec::new(),
            team: TeamSlot::default(),
        }
    }
}

impl<L: ContactLaw> Pipeline<L> {
    /// See [`World::lane_share`].
    pub(super) fn lane_share(&self) -> f64 {
        self.lane_share
    }

    /// Books a step's slots updated in the lanes and one at a time (both 0 where the lanes
    /// did not run): the share, and whether the lanes stay on (see `lanes_pay`).
    fn count_lanes(&mut self, lane_slots: usize, scalar_slots: usize) {
        let updated = lane_slots + scalar_slots;
        self.lane_share = 0.0;
        if updated > 0 {
            self.lanes_pay = lane_slots >= scalar_slots;
            self.lane_share = lane_slots as f64 / updated as f64;
        }
    }

    /// Current timestep in s (0 before the first rebuild).
    pub(super) fn timestep(&self) -> f64 {
        self.dt
    }

    /// Re-reads material and wall properties before the next step.
    pub(super) fn invalidate_pairs(&mut self) {
        self.stale_pairs = true;
    }

    /// Rebuilds the neighbour lists (and re-chooses the timestep) before the next step.
    pub(super) fn invalidate_neighbors(&mut self) {
        self.rebuild_due = true;
    }

    /// Bytes held by the reference positions and the stiffest mode.
    pub(super) fn memory_bytes(&self) -> usize {
        self.ref_pos.len() * std::mem::size_of::<nalgebra::Vector3<f32>>()
            + self.mode.len() * std::mem::size_of::<[nalgebra::Vector3<f32>; 2]>()
    }

    /// Forgets the stiffest mode (the particles were renumbered or replaced).
    pub(super) fn forget_mode(&mut self) {
        self.mode.clear();
    }

    /// Keeps `pos` as the reference positions of the displacement check, in single
    /// precision, with the bound on their rounding: half an f32 unit in the last place of the
    /// largest coordinate, on each of three components.
    fn keep_reference_positions(&mut self, pos: &[Vec3]) {
        self.ref_pos.clear();
        self.ref_pos.extend(pos.iter().map(|p| p.cast::<f32>()));
        let largest = pos.iter().fold(0.0f64, |m, p| m.max(p.amax()));
        self.ref_rounding = 3f64.sqrt() * 0.5 * f64::from(f32::EPSILON) * largest;
    }
}

/// Per-chunk partial sums of a force pass.
#[derive(Debug, Default)]
struct PassSums {
    /// Slots updated (touching or bonded now or at the last update) in SIMD lanes and one at
    /// a time, counted only when the lanes ran.
    lane_slots: usize,
    scalar_slots: usize,
    strain: f64,
    slip: f64,
    residual: f64,
    viscous: f64,
    released: f64,
    cracks: Vec<Crack>,
}

impl PassSums {
    /// Adds one contact update's energy terms (its crack, if any, is recorded by the caller);
    /// without `ENERGY` they are all zero, and nothing is added.
    #[inline(always)]
    fn add_contact<const ENERGY: bool>(&mut self, o: &Outcome) {
        if !ENERGY {
            return;
        }
        self.strain += o.strain;
        self.slip += o.slip;
        self.residual += o.residual;
        self.viscous += o.viscous;
    }

    /// The chunks' sums added in chunk order.
    fn merge(parts: Vec<PassSums>) -> PassSums {
        let mut total = PassSums::default();
        for p in parts {
            total.lane_slots += p.lane_slots;
            total.scalar_slots += p.scalar_slots;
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

/// What the passes of one step summed.
struct StepSums {
    contact: PassSums,
    bond: PassSums,
    wall: PassSums,
    motion: MotionSums,
}

impl<L: ContactLaw> World<L> {
    /// Builds pair tables and neighbour lists and sets the timestep (done by the first step;
    /// call it explicitly to inspect contacts or install bonds before stepping).
    pub fn prepare(&mut self) -> Result<()> {
        if self.pipeline.stale_pairs {
            self.refresh_pairs();
        }
        if self.pipeline.rebuild_due {
            self.rebuild()?;
        }
        Ok(())
    }

    /// Runs `n` steps.
    pub fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// The team that runs the passes of a step: [`super::Params::threads`] threads (by
    /// default as many as the rayon pool the world is stepped in), one (no helper thread)
    /// while a single chunk holds every particle.
    fn team(&mut self) -> Arc<Team> {
        let threads = if self.particles.len() > CHUNK {
            self.params
                .threads
                .unwrap_or_else(rayon::current_num_threads)
        } else {
            1
        };
        self.pipeline.team.get(threads)
    }

    /// One calculation cycle. Fails with [`Error::Numerical`] on a non-finite state or a
    /// particle that moved more than its radius in the step (an unstable timestep).
    pub fn step(&mut self) -> Result<()> {
        self.prepare()?;
        let dt = self.pipeline.dt;
        let team = self.team();
        let sums = if self.params.track_energy {
            self.passes::<true>(&team, dt)
        } else {
            self.passes::<false>(&team, dt)
        };
        if !sums.motion.bad.is_empty() {
            return Err(self.unstable(&sums.motion.bad, dt));
        }
        let travel = self.move_walls(dt);
        let max_disp2 = sums.motion.max_disp2;
        self.pipeline
            .count_lanes(sums.contact.lane_slots, sums.contact.scalar_slots);
        self.book(sums);
        self.time += dt;
        self.step_count += 1;
        self.pipeline.wall_travel += travel;
        let skin = self.skin();
        let d = max_disp2.sqrt() + self.pipeline.ref_rounding;
        if 2.0 * d >= skin || d + self.pipeline.wall_travel >= skin {
            self.pipeline.rebuild_due = true;
        }
        Ok(())
    }

    /// The force passes and the motion pass of one step. The wall pass runs first; it
    /// reads the state at the start of the step, as the contact pass does. On one thread the
    /// particles of each chunk move as soon as the contact pass has been over the chunk's
    /// slots, while their records are still in the cache. A slot's B comes after its A, so
    /// the slots of later chunks read none of the chunk's particles, and a particle's gather
    /// reads only the records of slots in its own chunk or earlier ones: the results are
    /// those of the two passes one after the other, to the bit.
    fn passes<const ENERGY: bool>(&mut self, team: &Team, dt: f64) -> StepSums {
        let wall = if self.walls.is_empty() {
            PassSums::default()
        } else {
            self.wall_pass::<ENERGY>(team, dt)
        };
        let n_chunks = self.particles.len().div_ceil(CHUNK);
        let (contact, bond, motion) = if team.threads() > 1 {
            let (contact, bond) = self.contact_pass::<ENERGY>(team, dt, 0..n_chunks);
            let motion = self.motion_pass::<ENERGY>(team, dt, 0..n_chunks);
            (contact, bond, motion)
        } else {
            let (mut contact, mut bond, mut motion) = (Vec::new(), Vec::new(), Vec::new());
            for c in 0..n_chunks {
                let (contact_sums, bond_sums) = self.contact_pass::<ENERGY>(team, dt, c..c + 1);
                contact.push(contact_sums);
                bond.push(bond_sums);
                motion.push(self.motion_pass::<ENERGY>(team, dt, c..c + 1));
            }
            (
                PassSums::merge(contact),
                PassSums::merge(bond),
                MotionSums::merge(motion),
            )
        };
        StepSums {
            contact,
            bond,
            wall,
            motion,
        }
    }

    /// The error for the particles (indices) whose motion became unstable in this step.
    fn unstable(&self, bad: &[usize], dt: f64) -> Error {
        let ids: Vec<u32> = bad.iter().map(|&q| self.particles.id[q]).collect();
        Error::Numerical {
            message: format!(
                "unstable motion (non-finite state, or a move longer than the radius in one step) at step {} (t = {:e} s, timestep {:e} s) of particles {ids:?} (ids; first {} shown)",
                self.step_count,
                self.time,
                dt,
                ids.len()
            ),
        }
    }

    /// Books the walls' work of the step and moves them; returns the largest travel in m.
    fn move_walls(&mut self, dt: f64) -> f64 {
        let mut travel = 0.0_f64;
        let (mut mid, mut pending) = (0.0, 0.0);
        for w in &mut self.walls {
            let (m, p) = w.work_terms(dt);
            mid += m;
            pending += p;
            travel = travel.max(w.advance(dt));
        }
        self.wall_work.add(mid, pending);
        travel
    }

    /// Books the step's energies and cracks.
    fn book(&mut self, sums: StepSums) {
        let StepSums {
            contact,
            bond,
            wall,
            motion,
        } = sums;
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
    }
}

/// Asks the CPU to fetch the cache lines of `s` (a hint: no effect on results, none on
/// architectures other than x86-64).
#[inline(always)]
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
pub(super) fn prefetch<T>(s: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let start = s.as_ptr().cast::<i8>();
        for offset in (0..std::mem::size_of_val(s)).step_by(64) {
            // SAFETY: a prefetch reads nothing and cannot fault; SSE is part of x86-64.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(start.wrapping_add(offset)) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::Linear;

    #[test]
    fn the_reference_rounding_bounds_every_rounded_position() {
        // Positions of a 25 mm specimen centred off the origin, with awkward last bits.
        let pos: Vec<Vec3> = (0..1000)
            .map(|k| {
                let t = k as f64 * 0.618_033_988_749;
                Vec3::new(0.0127 * t.sin(), 0.0127 * t.cos(), 0.0508 * t.fract() + 0.1)
            })
            .collect();
        let mut pipeline = Pipeline::<Linear>::default();
        pipeline.keep_reference_positions(&pos);
        let worst = pos
            .iter()
            .zip(&pipeline.ref_pos)
            .map(|(p, r)| (p - r.cast::<f64>()).norm())
            .fold(0.0f64, f64::max);
        assert!(
            worst > 0.0 && worst <= pipeline.ref_rounding,
            "{worst} {}",
            pipeline.ref_rounding
        );
        // The bound is tight to within the sqrt 3 of its three components and a factor 2
        // of the largest coordinate's binade: it does not hide the displacement check.
        assert!(
            pipeline.ref_rounding < 8.0 * worst,
            "{worst} {}",
            pipeline.ref_rounding
        );
    }
}
