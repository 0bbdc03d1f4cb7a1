//! The lanes against the scalar path, bit for bit.

use super::*;
use crate::dem::bond::CrackKind;
use crate::dem::bond::parallel_bond::{BondStiffness, BondStrength, ParallelBond};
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
    let o =
        update_contact_in_frame::<Linear, false>(&s.pair, &g.kin, &mut st, &[], dt, Some(&frame));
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

/// The slots of [`cases`], each with a parallel bond.
struct BondedCases {
    p: ParticleSet,
    states: Vec<ContactState>,
    slots: Vec<BondedSlot>,
    bonds: Vec<ParallelBond>,
    stiffness: Vec<BondStiffness>,
    strengths: Vec<BondStrength>,
}

impl BondedCases {
    fn tables(&self) -> Bonds<'_> {
        Bonds {
            bonds: &self.bonds,
            stiffness: &self.stiffness,
            strengths: &self.strengths,
        }
    }
}

/// A bond for each slot of [`cases`], loaded at random (tensile and compressive normal
/// force, shear force in the bond's plane, twisting and bending moments), with strengths
/// such that some break in the step and some hold; and the tables they index.
fn bonded_cases() -> BondedCases {
    let (p, states, slots) = cases();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
    let mut r = |lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
    let stiffness = vec![BondStiffness {
        kn: 1e12,
        ks: 1e12 / 3.5,
    }];
    let (mut bonds, mut strengths, mut bonded) = (Vec::new(), Vec::new(), Vec::new());
    for (k, s) in slots.iter().enumerate() {
        let radii = (p.radius[s.i], p.radius[s.j]);
        let mut b = ParallelBond::new((s.i as u32, s.j as u32), radii, 0.85, 0, k as u32);
        let n = states[s.slot].normal;
        let inplane = |v: Vec3| v - n * v.dot(&n);
        b.normal_force = r(-5.0, 5.0);
        b.shear_force = inplane(Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0))) * 3.0;
        b.twist_moment = r(-1e-3, 1e-3);
        b.bending_moment = inplane(Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0))) * 1e-3;
        strengths.push(BondStrength {
            tensile: r(1e6, 8e6),
            shear: r(1e6, 8e6),
        });
        bonds.push(b);
        bonded.push(BondedSlot {
            contact: *s,
            bond: k,
        });
    }
    BondedCases {
        p,
        states,
        slots: bonded,
        bonds,
        stiffness,
        strengths,
    }
}

/// The scalar path's outcome for one bonded slot, as the contact pass computes it (the bits
/// of the contact's outcome, then of the bond's new force and moments), and how the bond
/// breaks, if it does.
fn scalar_bonded(
    p: &ParticleSet,
    st: &ContactState,
    s: &BondedSlot,
    t: Bonds,
    dt: f64,
) -> (Vec<u64>, Option<CrackKind>) {
    let (i, j) = (s.contact.i, s.contact.j);
    let g = pair_geometry(p, i, j, false, false);
    let frame = FrameRotation::new(st.normal, g.kin.normal, g.kin.twist_rate * dt);
    let mut st = *st;
    let o = update_contact_in_frame::<Linear, false>(
        &s.contact.pair,
        &g.kin,
        &mut st,
        &[],
        dt,
        Some(&frame),
    );
    let mut b = t.bonds[s.bond];
    let tables = (
        &t.stiffness[b.stiffness_index as usize],
        &t.strengths[b.strength_index as usize],
    );
    let rel_spin = p.spin[j] - p.spin[i];
    let bo = b.update_in_frame(
        tables,
        &frame,
        g.kin.normal,
        g.kin.rel_vel,
        rel_spin,
        dt,
        false,
    );
    let force = o.force + bo.force;
    let moment = Vec3::zeros() + bo.moment;
    let torque_a = g.arm_a.cross(&(-force)) - moment;
    let torque_b = g.arm_b.cross(&force) + moment;
    let mut e = bits((st.normal, st.shear, st.overlap), force, torque_a, torque_b);
    e.extend(bond_bits(&b));
    (e, bo.crack.map(|(kind, ..)| kind))
}

fn bond_bits(b: &ParallelBond) -> Vec<u64> {
    [b.shear_force, b.bending_moment]
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .chain([b.normal_force.to_bits(), b.twist_moment.to_bits()])
        .collect()
}

/// Checks the lanes' outcomes `out` against the scalar path's `expected` bits and crack.
fn check_bonded(
    out: &[BondedOutcomes],
    expected: &[(Vec<u64>, Option<CrackKind>)],
    t: Bonds,
    what: &str,
) {
    let (mut held, mut tensile, mut shear) = (0, 0, 0);
    for (k, (e, crack)) in expected.iter().enumerate() {
        let breaks = &crack.is_some();
        let (o, l) = (&out[k / WIDTH], k % WIDTH);
        assert_eq!(o.breaks[l], *breaks, "{what}: slot {k}");
        let mut b = t.bonds[k];
        let mut st = ContactState::new(0, 0);
        let (mut fa, mut ta, mut record) = (Vec3::zeros(), Vec3::zeros(), PairForce::default());
        let applied = o.apply(l, &mut st, (&mut fa, &mut ta), &mut record, &mut b);
        assert_eq!(applied, !breaks, "{what}: slot {k}");
        if *breaks {
            assert_eq!(
                b, t.bonds[k],
                "{what}: slot {k}: a breaking bond is left as it was"
            );
            let untouched = (ContactState::new(0, 0), Vec3::zeros(), Vec3::zeros());
            assert_eq!((st, fa, ta), untouched, "{what}: slot {k}");
            assert_eq!(record, PairForce::default(), "{what}: slot {k}");
            match crack {
                Some(CrackKind::Tensile) => tensile += 1,
                _ => shear += 1,
            }
            continue;
        }
        let s = &o.slot;
        let state = (s.normal.get(l), s.shear.get(l), s.overlap.0[l]);
        let mut got = bits(state, s.force.get(l), s.torque_a.get(l), s.torque_b.get(l));
        got.extend(bond_bits(&b));
        assert_eq!(&got, e, "{what}: slot {k}");
        held += 1;
    }
    assert!(
        held > 3 && tensile > 1 && shear > 1,
        "{what}: {held} held, {tensile} broke in tension, {shear} in shear"
    );
}

#[test]
fn bonded_lanes_give_the_scalar_results_to_the_bit() {
    let cases = bonded_cases();
    let (p, states, slots, t) = (&cases.p, &cases.states, &cases.slots, cases.tables());
    let dt = 1e-6;
    let expected: Vec<_> = slots
        .iter()
        .map(|s| scalar_bonded(p, &states[s.contact.slot], s, t, dt))
        .collect();
    let mut out = vec![BondedOutcomes::default(); slots.len().div_ceil(WIDTH)];
    bond::kernel(p, states, t, slots, dt, &mut out);
    check_bonded(&out, &expected, t, "lanes of this build's instruction set");
    if let Some(lanes) = Lanes::detect() {
        let mut out = vec![BondedOutcomes::default(); slots.len().div_ceil(WIDTH)];
        lanes.update_bonded(p, states, t, slots, dt, &mut out);
        check_bonded(&out, &expected, t, "AVX2 lanes");
    }
}
