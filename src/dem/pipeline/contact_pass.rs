//! The contact pass: contacts and the parallel bonds of their pairs, in one pass over the
//! contact slots in chunks of whole particles (as A). The pair geometry is computed once and
//! the slot's force record holds both; A's share is summed into `particles.force` and
//! `torque` as the pass goes (slot order), B's is left in the record for the motion pass.

use super::geometry::{PairGeometry, old_rel_vel, pair_geometry};
use super::lanes::{self, BondedOutcomes, BondedSlot, Bonds, LaneOutcomes, LaneSlot, Lanes};
use super::{CHUNK, PassSums, prefetch};
use crate::dem::bond::contact_bond::ContactBond;
use crate::dem::bond::parallel_bond::{BondStiffness, BondStrength, ParallelBond};
use crate::dem::bond::{BondType, Crack, CrackKind, to_array};
use crate::dem::contacts::PairForce;
use crate::dem::law::{ContactLaw, ContactState, update_contact_in_frame};
use crate::dem::math::{FrameRotation, Vec3};
use crate::dem::particles::ParticleSet;
use crate::dem::team::Team;
use crate::dem::world::World;
use std::ops::Range;

/// Slots per batch of the contact pass: phase 1 prepares their geometry, phase 2 updates.
const BATCH: usize = 32;
/// How many batches ahead of the one being updated the pass asks the CPU to fetch the
/// contact states and force records into its cache: the hardware prefetcher alone leaves the
/// pass waiting for them in scenes past the caches.
const FETCH_AHEAD: usize = 2;
const _: () = assert!(
    BATCH.is_multiple_of(lanes::WIDTH),
    "whole groups of lanes per batch"
);

/// The lane slots of one kind in a batch, in slot order, their outcomes a group of lanes
/// at a time, and the next one to apply.
struct LaneBatch<S, O> {
    slots: [S; BATCH],
    outcomes: [O; BATCH / lanes::WIDTH],
    len: usize,
    next: usize,
}

/// A lane slot of either kind: which slot of the chunk it is.
trait ChunkSlot: Copy + Default {
    fn slot(&self) -> usize;
}

impl ChunkSlot for LaneSlot {
    #[inline(always)]
    fn slot(&self) -> usize {
        self.slot
    }
}

impl ChunkSlot for BondedSlot {
    #[inline(always)]
    fn slot(&self) -> usize {
        self.contact.slot
    }
}

impl<S: ChunkSlot, O: Copy + Default> LaneBatch<S, O> {
    fn new() -> Self {
        LaneBatch {
            slots: [S::default(); BATCH],
            outcomes: [O::default(); BATCH / lanes::WIDTH],
            len: 0,
            next: 0,
        }
    }

    /// Empties the batch.
    #[inline(always)]
    fn clear(&mut self) {
        (self.len, self.next) = (0, 0);
    }

    #[inline(always)]
    fn push(&mut self, s: S) {
        self.slots[self.len] = s;
        self.len += 1;
    }

    /// The next lane slot to apply, if it is the chunk's slot `slot`: its index in the batch.
    #[inline(always)]
    fn take_if_next(&mut self, slot: usize) -> Option<usize> {
        let q = self.next;
        (q < self.len && self.slots[q].slot() == slot).then(|| {
            self.next += 1;
            q
        })
    }
}

/// The lane slots of a batch: without intact parallel bond, and with one.
struct Lanesets {
    plain: LaneBatch<LaneSlot, LaneOutcomes>,
    bonded: LaneBatch<BondedSlot, BondedOutcomes>,
}

/// What phase 1 of the contact pass leaves for phase 2 about one slot that carries force
/// and is updated one at a time.
#[derive(Clone, Copy)]
struct Prepared {
    /// The pair's geometry; phase 2 fills in `kin.rel_vel_old` where energy is booked.
    g: PairGeometry,
    frame: FrameRotation,
    /// The pair's properties: its index in `pairs`.
    pair: usize,
    /// The slot's index in the chunk.
    slot: usize,
    /// The slot's bonds are `first_bond..end_bond` of the chunk's (none: not bonded).
    first_bond: usize,
    end_bond: usize,
    touching: bool,
}

/// What every chunk of the pass reads.
struct Shared<'a, L: ContactLaw> {
    p: &'a ParticleSet,
    pairs: &'a [L::Pair],
    /// Number of materials (the row length of `pairs`).
    nm: usize,
    time: f64,
    step: u64,
    bond_stiffness: &'a [BondStiffness],
    bond_strengths: &'a [BondStrength],
    contact_bonds: &'a [ContactBond],
    dt: f64,
}

/// One chunk of the pass: the slots whose A is one of its particles, their force records
/// and bonds, and the force and torque sums of its particles (the first is `p0`).
struct Chunk<'a> {
    p0: usize,
    states: &'a mut [ContactState],
    forces: &'a mut [PairForce],
    bonds: &'a mut [ParallelBond],
    fa: &'a mut [Vec3],
    ta: &'a mut [Vec3],
}

impl<L: ContactLaw> World<L> {
    /// Runs the pass over the contact slots of the particle chunks `chunks` (all of them:
    /// `0..n.div_ceil(CHUNK)`); returns the contact and the bond sums apart. Only the force
    /// and torque sums of those chunks' particles are written.
    pub(super) fn contact_pass<const ENERGY: bool>(
        &mut self,
        team: &Team,
        dt: f64,
        chunks: Range<usize>,
    ) -> (PassSums, PassSums) {
        let n = self.particles.len();
        let mut acc_f = std::mem::take(&mut self.particles.force);
        let mut acc_t = std::mem::take(&mut self.particles.torque);
        let shared = Shared::<L> {
            p: &self.particles,
            pairs: &self.pipeline.pairs,
            nm: self.materials.len(),
            time: self.time,
            step: self.step_count,
            bond_stiffness: &self.bond_stiffness,
            bond_strengths: &self.bond_strengths,
            contact_bonds: &self.contact_bonds,
            dt,
        };
        let starts = &self.contacts.starts;
        // Particle, slot and bond ranges of the chunks: contiguous and disjoint (the bonds
        // of a chunk are those whose A is in it; both lists are sorted by key).
        let first_particle = |c: usize| (c * CHUNK).min(n);
        let (p_lo, p_hi) = (first_particle(chunks.start), first_particle(chunks.end));
        let first_slot = |c: usize| starts[first_particle(c)] as usize;
        let bonds = &self.bonds;
        let first_bond = |c: usize| bonds.partition_point(|b| (b.i as usize) < first_particle(c));
        let (s_lo, b_lo) = (first_slot(chunks.start), first_bond(chunks.start));
        let ends = chunks.start + 1..=chunks.end;
        let slot_ends = ends.clone().map(|c| first_slot(c) - s_lo);
        let bond_ends: Vec<usize> = ends.map(|c| first_bond(c) - b_lo).collect();
        let (s_hi, b_hi) = (first_slot(chunks.end), first_bond(chunks.end));
        let states = split_at_ends(&mut self.contacts.states[s_lo..s_hi], slot_ends.clone());
        let forces = split_at_ends(&mut self.contacts.forces[s_lo..s_hi], slot_ends);
        let bonds = split_at_ends(&mut self.bonds[b_lo..b_hi], bond_ends.into_iter());
        let pieces: Vec<Chunk> = states
            .into_iter()
            .zip(forces)
            .zip(bonds)
            .zip(acc_f[p_lo..p_hi].chunks_mut(CHUNK))
            .zip(acc_t[p_lo..p_hi].chunks_mut(CHUNK))
            .enumerate()
            .map(|(k, ((((states, forces), bonds), fa), ta))| Chunk {
                p0: (chunks.start + k) * CHUNK,
                states,
                forces,
                bonds,
                fa,
                ta,
            })
            .collect();
        let lanes = if !ENERGY && self.params.simd && self.pipeline.lanes_pay {
            Lanes::detect()
        } else {
            None
        };
        let parts: Vec<(PassSums, PassSums)> = team.map(pieces, |_, mut chunk| match lanes {
            Some(lanes) => shared.chunk::<false, true>(&mut chunk, Some(lanes)),
            None => shared.chunk::<ENERGY, false>(&mut chunk, None),
        });
        self.particles.force = acc_f;
        self.particles.torque = acc_t;
        let (contact, bond): (Vec<_>, Vec<_>) = parts.into_iter().unzip();
        (PassSums::merge(contact), PassSums::merge(bond))
    }
}

impl<L: ContactLaw> Shared<'_, L> {
    /// The pass over one chunk's slots, a batch at a time; its contact and bond sums. With
    /// `LANES` (and then `lanes`, never with `ENERGY`), the slots that allow it are updated
    /// in SIMD lanes.
    #[inline(always)]
    fn chunk<const ENERGY: bool, const LANES: bool>(
        &self,
        c: &mut Chunk,
        lanes: Option<Lanes>,
    ) -> (PassSums, PassSums) {
        debug_assert!(LANES == lanes.is_some() && !(LANES && ENERGY));
        let mut sums = PassSums::default();
        let mut bond_sums = PassSums::default();
        // The chunk's first bond not yet visited.
        let mut next_bond = 0;
        c.fa.fill(Vec3::zeros());
        c.ta.fill(Vec3::zeros());
        let mut lane = Lanesets {
            plain: LaneBatch::new(),
            bonded: LaneBatch::new(),
        };
        for base in (0..c.states.len()).step_by(BATCH) {
            let end = (base + BATCH).min(c.states.len());
            let ahead = (base + FETCH_AHEAD * BATCH).min(c.states.len());
            let ahead = ahead..(ahead + BATCH).min(c.states.len());
            prefetch(&c.states[ahead.clone()]);
            prefetch(&c.forces[ahead]);
            let mut prepared = [None; BATCH];
            lane.plain.clear();
            lane.bonded.clear();
            self.prepare_batch::<LANES>(
                base,
                &c.states[base..end],
                c.bonds,
                &mut next_bond,
                &mut prepared,
                &mut lane,
            );
            if LANES && let Some(lanes) = lanes {
                self.update_lanes(lanes, c, &mut lane);
            }
            // Phase 2: the force updates, in slot order.
            for (k, entry) in prepared[..end - base].iter_mut().enumerate() {
                let slot = base + k;
                if !LANES {
                    if let Some(prep) = entry {
                        self.update_slot::<ENERGY>(c, prep, &mut sums, &mut bond_sums);
                    }
                } else if let Some(q) = lane.plain.take_if_next(slot) {
                    lane.plain.apply(q, c);
                    sums.lane_slots += 1;
                } else if let Some(q) = lane.bonded.take_if_next(slot) {
                    if lane.bonded.apply(q, c) {
                        sums.lane_slots += 1;
                    } else {
                        // The bond breaks: the scalar path books the crack.
                        sums.scalar_slots += 1;
                        let b = lane.bonded.slots[q].bond;
                        let mut prep = self.prepare(&c.states[slot], slot, b..b + 1, true);
                        self.update_slot::<ENERGY>(c, &mut prep, &mut sums, &mut bond_sums);
                    }
                } else if let Some(prep) = entry {
                    sums.scalar_slots += 1;
                    self.update_slot::<ENERGY>(c, prep, &mut sums, &mut bond_sums);
                }
            }
        }
        (sums, bond_sums)
    }

    /// Phase 1: geometry and frame rotation of a few slots at once (the slots `base..` of the
    /// chunk); they do not depend on each other, so their square roots and divisions overlap.
    /// A slot that carries no force leaves its entry of `prepared` as it is (`None`); with
    /// `LANES`, one that allows it is added to the plain or the bonded lanes of `lane` instead.
    /// `next_bond` advances past the bonds of each slot as it is visited: whether a slot is
    /// bonded is then a comparison, not the exit of a loop, which the branch predictor would
    /// miss at random on a bonded specimen.
    #[inline(always)]
    fn prepare_batch<const LANES: bool>(
        &self,
        base: usize,
        states: &[ContactState],
        bonds: &[ParallelBond],
        next_bond: &mut usize,
        prepared: &mut [Option<Prepared>; BATCH],
        lane: &mut Lanesets,
    ) {
        let p = self.p;
        for (k, (st, entry)) in states.iter().zip(prepared.iter_mut()).enumerate() {
            let (i, j) = (st.i as usize, st.j as usize);
            let key = slot_key(st.i, st.j);
            // Bonds without a slot (broken ones whose balls moved apart) are skipped.
            while bonds
                .get(*next_bond)
                .is_some_and(|b| slot_key(b.i, b.j) < key)
            {
                *next_bond += 1;
            }
            let first_bond = *next_bond;
            let bonded = bonds
                .get(first_bond)
                .is_some_and(|b| slot_key(b.i, b.j) == key);
            *next_bond += usize::from(bonded);
            // More bonds on the same pair: rare, so this loop is almost never entered.
            while bonds
                .get(*next_bond)
                .is_some_and(|b| slot_key(b.i, b.j) == key)
            {
                *next_bond += 1;
            }
            let reach = p.radius[i] + p.radius[j];
            let touching = st.bond.is_some()
                || st.overlap > 0.0
                || (p.pos[j] - p.pos[i]).norm_squared() < reach * reach;
            if !touching && !bonded {
                // Apart now and at the last update: the record is already zero (written so
                // by that update, or by the rebuild).
                continue;
            }
            let slot_bonds = first_bond..*next_bond;
            if LANES
                && touching
                && st.bond.is_none()
                && let Some(linear) = L::plain_linear(&self.pairs[self.pair_index(i, j)])
            {
                let contact = LaneSlot {
                    slot: base + k,
                    i,
                    j,
                    pair: linear,
                };
                if !bonded {
                    lane.plain.push(contact);
                    continue;
                }
                // Broken parallel bonds act no more: they leave the slot to its contact.
                let mut intact = slot_bonds.clone().filter(|&b| bonds[b].intact);
                match (intact.next(), intact.next()) {
                    (None, _) => {
                        lane.plain.push(contact);
                        continue;
                    }
                    (Some(bond), None) => {
                        lane.bonded.push(BondedSlot { contact, bond });
                        continue;
                    }
                    _ => {}
                }
            }
            *entry = Some(self.prepare(st, base + k, slot_bonds, touching));
        }
    }

    /// The index in `pairs` of the properties of the pair (`i`, `j`).
    #[inline(always)]
    fn pair_index(&self, i: usize, j: usize) -> usize {
        self.p.material[i] as usize * self.nm + self.p.material[j] as usize
    }

    /// What phase 2 needs to update slot `slot` of the chunk (state `st`, bonds `bonds` of
    /// the chunk's, the contact `touching` or not) one at a time.
    #[inline(always)]
    fn prepare(
        &self,
        st: &ContactState,
        slot: usize,
        bonds: Range<usize>,
        touching: bool,
    ) -> Prepared {
        let (i, j) = (st.i as usize, st.j as usize);
        let pair = self.pair_index(i, j);
        let dashpot = L::damping_ratio(&self.pairs[pair]) > 0.0;
        let g = pair_geometry(self.p, i, j, L::NEEDS_RADIUS, dashpot);
        // The frame rotation from the slot's last normal, shared with the slot's bonds (they
        // turn with the slot's normal).
        let frame = FrameRotation::new(st.normal, g.kin.normal, g.kin.twist_rate * self.dt);
        Prepared {
            g,
            frame,
            pair,
            slot,
            first_bond: bonds.start,
            end_bond: bonds.end,
            touching,
        }
    }

    /// Updates the lane slots of the batch `lane` (of chunk `c`) in SIMD lanes.
    #[inline(always)]
    fn update_lanes(&self, lanes: Lanes, c: &Chunk, lane: &mut Lanesets) {
        let (plain, bonded) = (&mut lane.plain, &mut lane.bonded);
        if plain.len > 0 {
            let slots = &plain.slots[..plain.len];
            lanes.update_linear(self.p, c.states, slots, self.dt, &mut plain.outcomes);
        }
        if bonded.len > 0 {
            let bonds = Bonds {
                bonds: c.bonds,
                stiffness: self.bond_stiffness,
                strengths: self.bond_strengths,
            };
            let slots = &bonded.slots[..bonded.len];
            lanes.update_bonded(
                self.p,
                c.states,
                bonds,
                slots,
                self.dt,
                &mut bonded.outcomes,
            );
        }
    }

    /// Phase 2 for the slot of `prep`: the contact update, then its pair's bonds; A's share
    /// goes into the chunk's sums, B's into the slot's force record.
    #[inline(always)]
    fn update_slot<const ENERGY: bool>(
        &self,
        c: &mut Chunk,
        prep: &mut Prepared,
        sums: &mut PassSums,
        bond_sums: &mut PassSums,
    ) {
        let p = self.p;
        let (st, out) = (&mut c.states[prep.slot], &mut c.forces[prep.slot]);
        let (i, j) = (st.i as usize, st.j as usize);
        let pair = &self.pairs[prep.pair];
        let (mut force, mut moment) = (Vec3::zeros(), Vec3::zeros());
        if prep.touching && ENERGY {
            prep.g.kin.rel_vel_old = old_rel_vel(p, i, j, st.normal, st.overlap);
        }
        let g = &prep.g;
        if prep.touching {
            let o = update_contact_in_frame::<L, ENERGY>(
                pair,
                &g.kin,
                st,
                self.contact_bonds,
                self.dt,
                Some(&prep.frame),
            );
            force = o.force;
            sums.add_contact::<ENERGY>(&o);
            if let Some(crack) = o.crack {
                sums.cracks
                    .push(self.crack(i, j, g.arm_a, BondType::Contact, crack));
            }
        }
        if prep.end_bond > prep.first_bond {
            // The bond's frame is the slot's: keep its normal current.
            st.normal = g.kin.normal;
            (force, moment) = self.update_bonds::<ENERGY>(
                &mut c.bonds[prep.first_bond..prep.end_bond],
                (i, j),
                (g, &prep.frame),
                (force, moment),
                bond_sums,
            );
        }
        c.fa[i - c.p0] -= force;
        c.ta[i - c.p0] += g.arm_a.cross(&(-force)) - moment;
        *out = PairForce {
            force,
            torque: g.arm_b.cross(&force) + moment,
        };
    }

    /// Updates the intact ones of `bonds` (those of the pair (`i`, `j`)) with the pair's
    /// geometry `g` in its slot's `frame`; returns `load` (force on B, moment) with their
    /// forces and moments added.
    #[inline(always)]
    fn update_bonds<const ENERGY: bool>(
        &self,
        bonds: &mut [ParallelBond],
        (i, j): (usize, usize),
        (g, frame): (&PairGeometry, &FrameRotation),
        load: (Vec3, Vec3),
        sums: &mut PassSums,
    ) -> (Vec3, Vec3) {
        let (mut force, mut moment) = load;
        let rel_spin = self.p.spin[j] - self.p.spin[i];
        for b in bonds.iter_mut().filter(|b| b.intact) {
            let o = b.update_in_frame(
                (
                    &self.bond_stiffness[b.stiffness_index as usize],
                    &self.bond_strengths[b.strength_index as usize],
                ),
                frame,
                g.kin.normal,
                g.kin.rel_vel,
                rel_spin,
                self.dt,
                ENERGY,
            );
            force += o.force;
            moment += o.moment;
            sums.strain += o.strain;
            sums.released += o.released;
            if let Some(crack) = o.crack {
                sums.cracks
                    .push(self.crack(i, j, g.arm_a, BondType::Parallel, crack));
            }
        }
        (force, moment)
    }

    /// A crack log entry at the contact point (`arm_a` from A's centre) of pair (`i`, `j`):
    /// the bond type, and the kind with the tensile and shear measures that broke it.
    fn crack(
        &self,
        i: usize,
        j: usize,
        arm_a: Vec3,
        bond: BondType,
        (kind, tensile, shear): (CrackKind, f64, f64),
    ) -> Crack {
        let p = self.p;
        Crack {
            kind,
            bond,
            position: to_array(p.pos[i] + arm_a),
            time: self.time,
            step: self.step,
            particles: [p.id[i], p.id[j]],
            tensile,
            shear,
        }
    }
}

impl LaneBatch<LaneSlot, LaneOutcomes> {
    /// Applies the outcome of lane slot `q` to its slot of chunk `c`.
    #[inline(always)]
    fn apply(&self, q: usize, c: &mut Chunk) {
        let (slot, a) = (self.slots[q].slot, self.slots[q].i - c.p0);
        self.outcomes[q / lanes::WIDTH].apply(
            q % lanes::WIDTH,
            &mut c.states[slot],
            (&mut c.fa[a], &mut c.ta[a]),
            &mut c.forces[slot],
        );
    }
}

impl LaneBatch<BondedSlot, BondedOutcomes> {
    /// Applies the outcome of bonded lane slot `q` to its slot of chunk `c` and its bond;
    /// false, nothing applied, if the bond breaks.
    #[inline(always)]
    fn apply(&self, q: usize, c: &mut Chunk) -> bool {
        let s = &self.slots[q];
        let (slot, a) = (s.contact.slot, s.contact.i - c.p0);
        self.outcomes[q / lanes::WIDTH].apply(
            q % lanes::WIDTH,
            &mut c.states[slot],
            (&mut c.fa[a], &mut c.ta[a]),
            &mut c.forces[slot],
            &mut c.bonds[s.bond],
        )
    }
}

/// A slot's key (i, j) as one integer, in the same order.
#[inline(always)]
fn slot_key(i: u32, j: u32) -> u64 {
    (u64::from(i) << 32) | u64::from(j)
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
