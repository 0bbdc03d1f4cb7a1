//! The linear contact law in SIMD lanes: four contact slots at a time, one per lane, on CPUs
//! with AVX2. It covers the commonest slot of an unbonded specimen: a ball-ball contact of
//! the linear law without dashpot, contact bond or intact parallel bond, stepped without
//! energy books. Each lane performs the IEEE-754 operations of the scalar path (`pair_geometry`,
//! `FrameRotation`, `update_contact_in_frame`, and the moments of the pass's `update_slot`)
//! in the same order, and [`LaneOutcomes::apply`] adds them to the sums as that pass does, so
//! the results are the same to the bit on every CPU, with lanes or without.
//!
//! The numbers are plain arrays with element-wise loops over the lane index; compiled inside
//! a function with AVX2 enabled, each operation becomes one vector instruction.
#![allow(clippy::needless_range_loop)]

use crate::dem::contacts::PairForce;
use crate::dem::law::{ContactState, LinearPair};
use crate::dem::math::Vec3;
use crate::dem::particles::ParticleSet;
use std::ops::{Add, Div, Mul, Neg, Sub};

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
        // Lanes past the group's slots repeat its last one; their results are not applied.
        let last = group.len() - 1;
        let (mut a, mut b, mut slot) = ([0; WIDTH], [0; WIDTH], [0; WIDTH]);
        let (mut kn, mut ks, mut friction) = ([0.0; WIDTH], [0.0; WIDTH], [0.0; WIDTH]);
        for l in 0..WIDTH {
            let s = &group[l.min(last)];
            (a[l], b[l], slot[l]) = (s.i, s.j, s.slot);
            (kn[l], ks[l], friction[l]) = (s.pair.kn, s.pair.ks, s.pair.friction);
        }
        let input = Input {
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
        };
        *out = law(&input, dt);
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

/// The scalar path's steps for four slots; the comments name the scalar code each follows.
#[inline(always)]
fn law(s: &Input, dt: f64) -> LaneOutcomes {
    let zero = X4::splat(0.0);
    // pair_geometry
    let d = s.pos_b - s.pos_a;
    let dist = (zero + d.dot(d)).sqrt();
    let n = V4::select(dist.gt(zero), d / dist, V4::splat(Vec3::z()));
    let overlap = s.r_a + s.r_b - dist;
    let arm_a = n * (s.r_a - X4::splat(0.5) * overlap);
    let arm_b = arm_a - d;
    let rel_vel = (s.vel_b + s.spin_b.cross(arm_b)) - (s.vel_a + s.spin_a.cross(arm_a));
    let twist_rate = X4::splat(0.5) * (s.spin_a + s.spin_b).dot(n);
    // FrameRotation::new and apply
    let sdot = s.normal.dot(n);
    let t = X4::splat(0.5) * (twist_rate * X4::splat(dt));
    let inv = X4::splat(1.0) / (X4::splat(1.0) + t * t);
    let c = s.normal.cross(n);
    let inv_1ps = X4::splat(1.0) / (X4::splat(1.0) + sdot);
    let cos = (X4::splat(1.0) - t * t) * inv;
    let sin = X4::splat(2.0) * t * inv;
    let f = s.shear;
    let g = V4::select(
        sdot.le(X4::splat(-0.999_999)),
        f - n * f.dot(n),
        f * sdot + c.cross(f) + c * (c.dot(f) * inv_1ps),
    );
    let fs_old = g * cos + n.cross(g) * sin;
    // update_contact_in_frame, linear law, no dashpot (the viscous force is 0)
    let vn = rel_vel.dot(n);
    let vs = rel_vel - n * vn;
    let fn_el = s.kn * overlap;
    let trial = fs_old - vs * (s.ks * X4::splat(dt));
    // bond_or_slip, unbonded and touching
    let f_max = s.friction * (fn_el + zero).max(zero);
    let mag2 = zero + trial.dot(trial);
    let slips = mag2.gt(f_max * f_max);
    let fs = V4::select(slips, trial * (f_max / mag2.sqrt()), trial);
    let contact_force = n * fn_el + fs + n * zero;
    // Apart: no force, and the state keeps only the normal and the gap.
    let apart = overlap.le(zero);
    let force = V4::select(apart, V4::default(), contact_force);
    // update_slot: A's moment and B's record (no bond moment)
    LaneOutcomes {
        normal: n,
        shear: V4::select(apart, V4::default(), fs),
        overlap,
        force,
        torque_a: arm_a.cross(-force) - V4::default(),
        torque_b: arm_b.cross(force) + V4::default(),
    }
}

/// Four f64, one per lane.
#[derive(Clone, Copy, Default)]
#[repr(align(32))]
struct X4([f64; WIDTH]);

/// Four lane masks.
type M4 = [bool; WIDTH];

macro_rules! lane_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for X4 {
            type Output = X4;
            #[inline(always)]
            fn $f(self, o: X4) -> X4 {
                let mut r = [0.0; WIDTH];
                for l in 0..WIDTH {
                    r[l] = self.0[l] $op o.0[l];
                }
                X4(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl X4 {
    #[inline(always)]
    fn splat(x: f64) -> X4 {
        X4([x; WIDTH])
    }

    /// `src[k]` for the four lanes' `k`.
    #[inline(always)]
    fn gather(src: &[f64], k: [usize; WIDTH]) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = src[k[l]];
        }
        X4(r)
    }

    #[inline(always)]
    fn sqrt(self) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l].sqrt();
        }
        X4(r)
    }

    /// `f64::max` per lane.
    #[inline(always)]
    fn max(self, o: X4) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l].max(o.0[l]);
        }
        X4(r)
    }

    #[inline(always)]
    fn gt(self, o: X4) -> M4 {
        let mut r = [false; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l] > o.0[l];
        }
        r
    }

    #[inline(always)]
    fn le(self, o: X4) -> M4 {
        let mut r = [false; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l] <= o.0[l];
        }
        r
    }

    #[inline(always)]
    fn select(m: M4, a: X4, b: X4) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = if m[l] { a.0[l] } else { b.0[l] };
        }
        X4(r)
    }
}

/// Four 3-vectors, one per lane; the operations are nalgebra's, in its order.
#[derive(Clone, Copy, Default)]
struct V4 {
    x: X4,
    y: X4,
    z: X4,
}

impl V4 {
    #[inline(always)]
    fn splat(v: Vec3) -> V4 {
        V4 {
            x: X4::splat(v.x),
            y: X4::splat(v.y),
            z: X4::splat(v.z),
        }
    }

    /// `src[k]` for the four lanes' `k`.
    #[inline(always)]
    fn gather(src: &[Vec3], k: [usize; WIDTH]) -> V4 {
        V4::gather_with(src, k, |v| *v)
    }

    /// `f(&src[k])` for the four lanes' `k`.
    #[inline(always)]
    fn gather_with<T>(src: &[T], k: [usize; WIDTH], f: impl Fn(&T) -> Vec3) -> V4 {
        let mut r = [[0.0; WIDTH]; 3];
        for l in 0..WIDTH {
            let v = f(&src[k[l]]);
            (r[0][l], r[1][l], r[2][l]) = (v.x, v.y, v.z);
        }
        V4 {
            x: X4(r[0]),
            y: X4(r[1]),
            z: X4(r[2]),
        }
    }

    #[inline(always)]
    fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// nalgebra's dot product of 3-vectors: `(x x' + y y') + z z'`.
    #[inline(always)]
    fn dot(self, o: V4) -> X4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    fn cross(self, o: V4) -> V4 {
        V4 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    #[inline(always)]
    fn select(m: M4, a: V4, b: V4) -> V4 {
        V4 {
            x: X4::select(m, a.x, b.x),
            y: X4::select(m, a.y, b.y),
            z: X4::select(m, a.z, b.z),
        }
    }
}

macro_rules! vector_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for V4 {
            type Output = V4;
            #[inline(always)]
            fn $f(self, o: V4) -> V4 {
                V4 { x: self.x $op o.x, y: self.y $op o.y, z: self.z $op o.z }
            }
        }
    };
}
vector_op!(Add, add, +);
vector_op!(Sub, sub, -);

macro_rules! scalar_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait<X4> for V4 {
            type Output = V4;
            #[inline(always)]
            fn $f(self, s: X4) -> V4 {
                V4 { x: self.x $op s, y: self.y $op s, z: self.z $op s }
            }
        }
    };
}
scalar_op!(Mul, mul, *);
scalar_op!(Div, div, /);

impl Neg for X4 {
    type Output = X4;
    #[inline(always)]
    fn neg(self) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = -self.0[l];
        }
        X4(r)
    }
}

impl Neg for V4 {
    type Output = V4;
    #[inline(always)]
    fn neg(self) -> V4 {
        V4 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::law::{Linear, update_contact_in_frame};
    use crate::dem::math::FrameRotation;
    use crate::dem::pipeline::geometry::pair_geometry;
    use rand::{Rng, SeedableRng};

    /// Pairs touching, just apart (gap, touching at the last update) and first touching,
    /// with old normals near, far from and opposite to the current one, shear forces below
    /// and far above the Coulomb limit, and a pair at one point.
    fn cases() -> (ParticleSet, Vec<ContactState>, Vec<LaneSlot>) {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let mut r = |lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
        let mut p = ParticleSet::default();
        let (mut states, mut slots) = (Vec::new(), Vec::new());
        for k in 0..23 {
            let ra = r(0.8e-3, 1.2e-3);
            let rb = r(0.8e-3, 1.2e-3);
            let dir = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)).normalize();
            let gap = if k % 5 == 4 {
                r(1e-6, 1e-5)
            } else {
                -r(0.0, 5e-5)
            };
            let centre = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 1e-2;
            let dist = if k == 22 { 0.0 } else { ra + rb + gap };
            let i = p.add(centre, ra, 2650.0, 0);
            let j = p.add(centre + dir * dist, rb, 2650.0, 0);
            for q in [i, j] {
                p.vel[q] = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 0.1;
                p.spin[q] = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 100.0;
            }
            let mut st = ContactState::new(i as u32, j as u32);
            if k % 7 != 6 {
                let tilt = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 0.3;
                st.normal = match k % 3 {
                    0 => (dir + tilt * 0.01).normalize(),
                    1 => (dir + tilt).normalize(),
                    _ => -dir,
                };
                let shear = Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
                st.shear = (shear - st.normal * shear.dot(&st.normal)) * r(0.0, 20.0);
                st.overlap = r(1e-6, 5e-5);
            }
            let pair = LinearPair {
                kn: r(1e5, 1e6),
                ks: r(1e5, 1e6),
                friction: r(0.1, 0.9),
                damping: 0.0,
            };
            slots.push(LaneSlot {
                slot: k,
                i,
                j,
                pair,
            });
            states.push(st);
        }
        (p, states, slots)
    }

    /// The bits of an outcome: the state's normal, shear force and overlap, the force on
    /// B, A's moment and B's moment.
    fn bits(state: (Vec3, Vec3, f64), force: Vec3, torque_a: Vec3, torque_b: Vec3) -> Vec<u64> {
        [state.0, state.1, force, torque_a, torque_b]
            .iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .chain([state.2.to_bits()])
            .collect()
    }

    /// The scalar path's outcome for one slot, as the contact pass computes it, and the
    /// updated state.
    fn scalar(
        p: &ParticleSet,
        st: &ContactState,
        s: &LaneSlot,
        dt: f64,
    ) -> (Vec<u64>, ContactState, Vec3) {
        let g = pair_geometry(p, s.i, s.j, false, false);
        let frame = FrameRotation::new(st.normal, g.kin.normal, g.kin.twist_rate * dt);
        let mut st = *st;
        let o = update_contact_in_frame::<Linear, false>(
            &s.pair,
            &g.kin,
            &mut st,
            &[],
            dt,
            Some(&frame),
        );
        let torque_a = g.arm_a.cross(&(-o.force)) - Vec3::zeros();
        let torque_b = g.arm_b.cross(&o.force) + Vec3::zeros();
        let state = (st.normal, st.shear, st.overlap);
        (bits(state, o.force, torque_a, torque_b), st, o.force)
    }

    fn check(out: &[LaneOutcomes], expected: &[Vec<u64>], what: &str) {
        for (k, e) in expected.iter().enumerate() {
            let (o, l) = (&out[k / WIDTH], k % WIDTH);
            let state = (o.normal.get(l), o.shear.get(l), o.overlap.0[l]);
            let got = bits(state, o.force.get(l), o.torque_a.get(l), o.torque_b.get(l));
            assert_eq!(&got, e, "{what}: slot {k}");
        }
    }

    #[test]
    fn lanes_give_the_scalar_results_to_the_bit() {
        let (p, states, slots) = cases();
        let dt = 1e-6;
        let mut expected = Vec::new();
        let (mut apart, mut slipping, mut sticking) = (0, 0, 0);
        for s in &slots {
            let (e, st, force) = scalar(&p, &states[s.slot], s, dt);
            expected.push(e);
            let limit = s.pair.friction * s.pair.kn * st.overlap;
            if force == Vec3::zeros() {
                apart += 1;
            } else if (st.shear.norm() - limit).abs() < 1e-9 * limit {
                slipping += 1;
            } else if st.shear.norm() < 0.99 * limit {
                sticking += 1;
            }
        }
        assert!(
            apart > 0 && slipping > 0 && sticking > 0,
            "{apart} {slipping} {sticking}"
        );
        // 23 slots: five full groups of lanes and a part one.
        let mut out = vec![LaneOutcomes::default(); slots.len().div_ceil(WIDTH)];
        kernel(&p, &states, &slots, dt, &mut out);
        check(&out, &expected, "lanes of this build's instruction set");
        // Where the CPU has AVX2, also the lanes compiled for it.
        if let Some(lanes) = Lanes::detect() {
            let mut out = vec![LaneOutcomes::default(); slots.len().div_ceil(WIDTH)];
            lanes.update_linear(&p, &states, &slots, dt, &mut out);
            check(&out, &expected, "AVX2 lanes");
        }
    }
}
