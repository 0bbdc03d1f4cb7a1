//! The linear contact law, and the parallel bond where a slot has one, in SIMD lanes: four
//! contact slots at a time, one per lane, on CPUs with AVX2. It covers the commonest slots of
//! both kinds of specimen: a ball-ball contact of the linear law without dashpot or contact
//! bond, stepped without energy books, with no intact parallel bond or with one ([`bond`]).
//! Each lane performs the IEEE-754 operations of the scalar path (`pair_geometry`,
//! `FrameRotation`, `update_contact_in_frame`, `ParallelBond::update_in_frame` with its
//! strength check, and the moments of the pass's `update_slot`) in the same order, and
//! [`LaneOutcomes::apply`] adds them to the sums as that pass does, so the results are the
//! same to the bit on every CPU, with lanes or without.
//!
//! The numbers are plain arrays with element-wise loops over the lane index; compiled inside
//! a function with AVX2 enabled, each operation becomes one vector instruction.
#![allow(clippy::needless_range_loop)]

mod bond;
mod numbers;
#[cfg(test)]
mod tests;

pub(super) use bond::{BondedOutcomes, BondedSlot, Bonds};

use crate::dem::contacts::PairForce;
use crate::dem::law::{ContactState, LinearPair};
use crate::dem::math::Vec3;
use crate::dem::particles::ParticleSet;
use numbers::{M4, V4, X4};

/// Slots per lane group.
pub(super) const WIDTH: usize = 4;

/// Proof that this CPU runs the lanes (x86-64 with AVX2): only [`Lanes::detect`] makes one
/// (never on other architectures).
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
#[derive(Clone, Copy)]
pub(super) struct Lanes(());

impl Lanes {
    /// The lanes, if this CPU has them.
    pub(super) fn detect() -> Option<Lanes> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            return Some(Lanes(()));
        }
        None
    }

    /// Updates the lane slots `slots` of a chunk whose contact states are `states`, step
    /// `dt` (s): the outcome of `slots[k]` is lane `k % WIDTH` of `out[k / WIDTH]`.
    pub(super) fn update_linear(
        self,
        p: &ParticleSet,
        states: &[ContactState],
        slots: &[LaneSlot],
        dt: f64,
        out: &mut [LaneOutcomes],
    ) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a `Lanes` exists only where the CPU has AVX2.
        unsafe {
            update_linear_avx2(p, states, slots, dt, out)
        }
        #[cfg(not(target_arch = "x86_64"))]
        kernel(p, states, slots, dt, out)
    }

    /// Updates the bonded lane slots `slots` of a chunk whose contact states are `states`
    /// and whose bonds are `bonds`, step `dt` (s): the outcome of `slots[k]` is lane
    /// `k % WIDTH` of `out[k / WIDTH]`.
    pub(super) fn update_bonded(
        self,
        p: &ParticleSet,
        states: &[ContactState],
        bonds: Bonds,
        slots: &[BondedSlot],
        dt: f64,
        out: &mut [BondedOutcomes],
    ) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a `Lanes` exists only where the CPU has AVX2.
        unsafe {
            update_bonded_avx2(p, states, bonds, slots, dt, out)
        }
        #[cfg(not(target_arch = "x86_64"))]
        bond::kernel(p, states, bonds, slots, dt, out)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_bonded_avx2(
    p: &ParticleSet,
    states: &[ContactState],
    bonds: Bonds,
    slots: &[BondedSlot],
    dt: f64,
    out: &mut [BondedOutcomes],
) {
    bond::kernel(p, states, bonds, slots, dt, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_linear_avx2(
    p: &ParticleSet,
    states: &[ContactState],
    slots: &[LaneSlot],
    dt: f64,
    out: &mut [LaneOutcomes],
) {
    kernel(p, states, slots, dt, out)
}

/// A slot whose update runs in a lane: its index in the chunk, its particles and its pair.
#[derive(Clone, Copy, Default)]
pub(super) struct LaneSlot {
    pub(super) slot: usize,
    pub(super) i: usize,
    pub(super) j: usize,
    pub(super) pair: LinearPair,
}

/// What the update of a group of lane slots produced, lane by lane: the slots' new state
/// fields, the force and moment A receives, and B's force record.
#[derive(Clone, Copy, Default)]
pub(super) struct LaneOutcomes {
    normal: V4,
    shear: V4,
    overlap: X4,
    force: V4,
    torque_a: V4,
    torque_b: V4,
}

impl LaneOutcomes {
    /// Applies lane `l`'s outcome: to the slot's state `st`, to A's force and moment sums
    /// `fa` and `ta`, and to B's record `out` (as the scalar path's `update_slot` does).
    #[inline(always)]
    pub(super) fn apply(
        &self,
        l: usize,
        st: &mut ContactState,
        (fa, ta): (&mut Vec3, &mut Vec3),
        out: &mut PairForce,
    ) {
        st.normal = self.normal.get(l);
        st.shear = self.shear.get(l);
        st.overlap = self.overlap.0[l];
        let force = self.force.get(l);
        *fa -= force;
        *ta += self.torque_a.get(l);
        *out = PairForce {
            force,
            torque: self.torque_b.get(l),
        };
    }
}

/// [`Lanes::update_linear`], compiled for the instruction set of its caller.
#[inline(always)]
fn kernel(
    p: &ParticleSet,
    states: &[ContactState],
    slots: &[LaneSlot],
    dt: f64,
    out: &mut [LaneOutcomes],
) {
    for (group, out) in slots.chunks(WIDTH).zip(out.iter_mut()) {
        *out = law(&Input::gather(p, states, group), dt);
    }
}

/// The inputs of a lane group.
struct Input {
    pos_a: V4,
    pos_b: V4,
    vel_a: V4,
    vel_b: V4,
    spin_a: V4,
    spin_b: V4,
    /// The contact's normal and shear force at its last update.
    normal: V4,
    shear: V4,
    r_a: X4,
    r_b: X4,
    kn: X4,
    ks: X4,
    friction: X4,
}

impl Input {
    /// The inputs of the slots `group` (one to four); lanes past them repeat its last slot,
    /// and their results are not applied.
    #[inline(always)]
    fn gather(p: &ParticleSet, states: &[ContactState], group: &[LaneSlot]) -> Input {
        let last = group.len() - 1;
        let (mut a, mut b, mut slot) = ([0; WIDTH], [0; WIDTH], [0; WIDTH]);
        let (mut kn, mut ks, mut friction) = ([0.0; WIDTH], [0.0; WIDTH], [0.0; WIDTH]);
        for l in 0..WIDTH {
            let s = &group[l.min(last)];
            (a[l], b[l], slot[l]) = (s.i, s.j, s.slot);
            (kn[l], ks[l], friction[l]) = (s.pair.kn, s.pair.ks, s.pair.friction);
        }
        Input {
            pos_a: V4::gather(&p.pos, a),
            pos_b: V4::gather(&p.pos, b),
            vel_a: V4::gather(&p.vel, a),
            vel_b: V4::gather(&p.vel, b),
            spin_a: V4::gather(&p.spin, a),
            spin_b: V4::gather(&p.spin, b),
            normal: V4::gather_with(states, slot, |st| st.normal),
            shear: V4::gather_with(states, slot, |st| st.shear),
            r_a: X4::gather(&p.radius, a),
            r_b: X4::gather(&p.radius, b),
            kn: X4(kn),
            ks: X4(ks),
            friction: X4(friction),
        }
    }
}

/// The pair geometry of a lane group (`pair_geometry` without R* and m*).
struct Geometry {
    normal: V4,
    overlap: X4,
    arm_a: V4,
    arm_b: V4,
    rel_vel: V4,
    twist_rate: X4,
}

/// `pair_geometry` for a lane group.
#[inline(always)]
fn geometry(s: &Input) -> Geometry {
    let zero = X4::splat(0.0);
    let d = s.pos_b - s.pos_a;
    let dist = (zero + d.dot(d)).sqrt();
    let n = V4::select(dist.gt(zero), d / dist, V4::splat(Vec3::z()));
    let overlap = s.r_a + s.r_b - dist;
    let arm_a = n * (s.r_a - X4::splat(0.5) * overlap);
    let arm_b = arm_a - d;
    Geometry {
        normal: n,
        overlap,
        arm_a,
        arm_b,
        rel_vel: (s.vel_b + s.spin_b.cross(arm_b)) - (s.vel_a + s.spin_a.cross(arm_a)),
        twist_rate: X4::splat(0.5) * (s.spin_a + s.spin_b).dot(n),
    }
}

/// `FrameRotation` for a lane group.
struct Frame {
    n: V4,
    s: X4,
    c: V4,
    inv_1ps: X4,
    cos: X4,
    sin: X4,
    reversed: M4,
}

impl Frame {
    /// `FrameRotation::new(from, to, twist_rate * dt)`.
    #[inline(always)]
    fn new(from: V4, to: V4, twist_rate: X4, dt: f64) -> Frame {
        let one = X4::splat(1.0);
        let s = from.dot(to);
        let t = X4::splat(0.5) * (twist_rate * X4::splat(dt));
        let inv = one / (one + t * t);
        Frame {
            n: to,
            s,
            c: from.cross(to),
            inv_1ps: one / (one + s),
            cos: (one - t * t) * inv,
            sin: X4::splat(2.0) * t * inv,
            reversed: s.le(X4::splat(-0.999_999)),
        }
    }

    /// `FrameRotation::apply`.
    #[inline(always)]
    fn apply(&self, f: V4) -> V4 {
        let g = V4::select(
            self.reversed,
            f - self.n * f.dot(self.n),
            f * self.s + self.c.cross(f) + self.c * (self.c.dot(f) * self.inv_1ps),
        );
        g * self.cos + self.n.cross(g) * self.sin
    }
}

/// `update_contact_in_frame` for a lane group (linear law, no dashpot, no contact bond, no
/// energy books): the contact's new shear force and its force on B, both zero where the
/// pair is apart.
#[inline(always)]
fn contact(s: &Input, g: &Geometry, frame: &Frame, dt: f64) -> (V4, V4) {
    let zero = X4::splat(0.0);
    let n = g.normal;
    let fs_old = frame.apply(s.shear);
    let vn = g.rel_vel.dot(n);
    let vs = g.rel_vel - n * vn;
    let fn_el = s.kn * g.overlap;
    let trial = fs_old - vs * (s.ks * X4::splat(dt));
    // bond_or_slip, unbonded and touching (the viscous force is 0)
    let f_max = s.friction * (fn_el + zero).max(zero);
    let mag2 = zero + trial.dot(trial);
    let slips = mag2.gt(f_max * f_max);
    let fs = V4::select(slips, trial * (f_max / mag2.sqrt()), trial);
    let force = n * fn_el + fs + n * zero;
    // Apart: no force, and the state keeps only the normal and the gap.
    let apart = g.overlap.le(zero);
    (
        V4::select(apart, V4::default(), fs),
        V4::select(apart, V4::default(), force),
    )
}

impl LaneOutcomes {
    /// The outcomes of a lane group with geometry `g`, the contact's new shear force
    /// `shear`, the force on B `force` and the moment on B `moment` (as `update_slot`).
    #[inline(always)]
    fn new(g: &Geometry, shear: V4, force: V4, moment: V4) -> LaneOutcomes {
        LaneOutcomes {
            normal: g.normal,
            shear,
            overlap: g.overlap,
            force,
            torque_a: g.arm_a.cross(-force) - moment,
            torque_b: g.arm_b.cross(force) + moment,
        }
    }
}

/// The scalar path's steps for four slots.
#[inline(always)]
fn law(s: &Input, dt: f64) -> LaneOutcomes {
    let g = geometry(s);
    let frame = Frame::new(s.normal, g.normal, g.twist_rate, dt);
    let (shear, force) = contact(s, &g, &frame, dt);
    // No bond: the moment is zero.
    LaneOutcomes::new(&g, shear, force, V4::default())
}
