//! Slots with one intact parallel bond in SIMD lanes: the slot's contact as the unbonded
//! lanes update it, then its bond as `ParallelBond::update_in_frame` does in the slot's
//! frame, and the moments of the contact pass's `update_slot` with the bond's moment. A lane
//! whose bond breaks in this step is flagged and not applied: the pass updates that slot on
//! the scalar path, which books the crack.
#![allow(clippy::needless_range_loop)]

use super::numbers::{M4, V4, X4, either};
use super::{Frame, Input, LaneOutcomes, LaneSlot, WIDTH, contact, geometry};
use crate::dem::bond::parallel_bond::{BondStiffness, BondStrength, ParallelBond};
use crate::dem::contacts::PairForce;
use crate::dem::law::ContactState;
use crate::dem::math::Vec3;
use crate::dem::particles::ParticleSet;
use std::f64::consts::PI;

/// A lane slot with one intact parallel bond, `bond` its index in the chunk's bonds.
#[derive(Clone, Copy, Default)]
pub(in crate::dem::pipeline) struct BondedSlot {
    pub(in crate::dem::pipeline) contact: LaneSlot,
    pub(in crate::dem::pipeline) bond: usize,
}

/// The parallel bonds of a chunk and the world's tables of their stiffnesses and strengths.
#[derive(Clone, Copy)]
pub(in crate::dem::pipeline) struct Bonds<'a> {
    pub(in crate::dem::pipeline) bonds: &'a [ParallelBond],
    pub(in crate::dem::pipeline) stiffness: &'a [BondStiffness],
    pub(in crate::dem::pipeline) strengths: &'a [BondStrength],
}

/// What the update of a group of bonded lane slots produced, lane by lane: the slot's
/// outcome with the bond's force and moment included, the bond's new force and moments,
/// and whether the bond breaks.
#[derive(Clone, Copy, Default)]
pub(in crate::dem::pipeline) struct BondedOutcomes {
    pub(super) slot: LaneOutcomes,
    normal_force: X4,
    shear_force: V4,
    twist_moment: X4,
    bending_moment: V4,
    pub(super) breaks: M4,
}

impl BondedOutcomes {
    /// Applies lane `l`'s outcome as [`LaneOutcomes::apply`] does and stores the bond's new
    /// force and moments in `bond`; returns false, applying nothing, if the bond breaks.
    #[inline(always)]
    pub(in crate::dem::pipeline) fn apply(
        &self,
        l: usize,
        st: &mut ContactState,
        sums: (&mut Vec3, &mut Vec3),
        out: &mut PairForce,
        bond: &mut ParallelBond,
    ) -> bool {
        if self.breaks[l] {
            return false;
        }
        self.slot.apply(l, st, sums, out);
        bond.normal_force = self.normal_force.0[l];
        bond.shear_force = self.shear_force.get(l);
        bond.twist_moment = self.twist_moment.0[l];
        bond.bending_moment = self.bending_moment.get(l);
        true
    }
}

/// [`super::Lanes::update_bonded`], compiled for the instruction set of its caller.
#[inline(always)]
pub(super) fn kernel(
    p: &ParticleSet,
    states: &[ContactState],
    bonds: Bonds,
    slots: &[BondedSlot],
    dt: f64,
    out: &mut [BondedOutcomes],
) {
    for (group, out) in slots.chunks(WIDTH).zip(out.iter_mut()) {
        let last = group.len() - 1;
        let contacts: [LaneSlot; WIDTH] = std::array::from_fn(|l| group[l.min(last)].contact);
        let input = Input::gather(p, states, &contacts);
        *out = law(&input, &BondInput::gather(bonds, group), dt);
    }
}

/// The bonds' inputs of a lane group: force and moments at the last step, radius,
/// stiffnesses per unit area (N/m^3) and strengths (Pa).
#[derive(Default)]
struct BondInput {
    normal_force: X4,
    shear_force: V4,
    twist_moment: X4,
    bending_moment: V4,
    radius: X4,
    kn: X4,
    ks: X4,
    tensile: X4,
    shear: X4,
}

impl BondInput {
    /// The inputs of the bonds of `group`, its last slot repeated past its end.
    #[inline(always)]
    fn gather(t: Bonds, group: &[BondedSlot]) -> BondInput {
        let last = group.len() - 1;
        let mut r = BondInput::default();
        for l in 0..WIDTH {
            let b = &t.bonds[group[l.min(last)].bond];
            let k = &t.stiffness[b.stiffness_index as usize];
            let s = &t.strengths[b.strength_index as usize];
            r.normal_force.0[l] = b.normal_force;
            r.shear_force.set(l, b.shear_force);
            r.twist_moment.0[l] = b.twist_moment;
            r.bending_moment.set(l, b.bending_moment);
            r.radius.0[l] = b.radius;
            (r.kn.0[l], r.ks.0[l]) = (k.kn, k.ks);
            (r.tensile.0[l], r.shear.0[l]) = (s.tensile, s.shear);
        }
        r
    }
}

/// The scalar path's steps for four bonded slots.
#[inline(always)]
fn law(s: &Input, b: &BondInput, dt: f64) -> BondedOutcomes {
    let zero = X4::splat(0.0);
    let g = geometry(s);
    let n = g.normal;
    let frame = Frame::new(s.normal, n, g.twist_rate, dt);
    let (shear, contact_force) = contact(s, &g, &frame, dt);
    // ParallelBond::update_in_frame
    let shear_force = frame.apply(b.shear_force);
    let bending_moment = frame.apply(b.bending_moment);
    let r2 = b.radius * b.radius;
    let area = X4::splat(PI) * b.radius * b.radius;
    let inertia = X4::splat(0.25 * PI) * r2 * r2;
    let polar = X4::splat(2.0) * inertia;
    let dt4 = X4::splat(dt);
    let vn = g.rel_vel.dot(n);
    let du_n = vn * dt4;
    let du_s = (g.rel_vel - n * vn) * dt4;
    let dth = (s.spin_b - s.spin_a) * dt4;
    let dth_n = dth.dot(n);
    let dth_s = dth - n * dth_n;
    let normal_force = b.normal_force - b.kn * area * du_n;
    let shear_force = shear_force - du_s * (b.ks * area);
    let twist_moment = b.twist_moment - b.ks * polar * dth_n;
    let bending_moment = bending_moment - dth_s * (b.kn * inertia);
    // ParallelBond::failure
    let inv_r = X4::splat(1.0) / b.radius;
    let inv_a = inv_r * inv_r * X4::splat(1.0 / PI);
    let r_over_i = X4::splat(4.0) * inv_a * inv_r;
    let rhs = b.tensile + normal_force * inv_a;
    let bent = (zero + bending_moment.dot(bending_moment)) * (r_over_i * r_over_i);
    let tensile = either(rhs.le(zero), bent.ge(rhs * rhs));
    let rhs = b.shear - twist_moment.abs() * (X4::splat(0.5) * r_over_i);
    let sheared = (zero + shear_force.dot(shear_force)) * (inv_a * inv_a);
    let breaks = either(tensile, either(rhs.le(zero), sheared.ge(rhs * rhs)));
    // update_slot: the contact's force, then the bond's
    let force = contact_force + (n * normal_force + shear_force);
    let moment = V4::default() + (n * twist_moment + bending_moment);
    BondedOutcomes {
        slot: LaneOutcomes::new(&g, shear, force, moment),
        normal_force,
        shear_force,
        twist_moment,
        bending_moment,
        breaks,
    }
}
