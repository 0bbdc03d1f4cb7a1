//! Parallel-bond closed forms (reference 4.5) under displacement control: with prescribed
//! velocities every increment is exact, so the bond breaks at the predicted step and the
//! force, moment and stresses at failure equal the closed forms to 1e-9 (rounding only).
//! Also: axial stiffness of a bonded overlapping pair (one bond, two bonds on the pair, and a
//! bond after a broken one whose balls parted), objectivity under rigid rotation, and the
//! contact bond's tension and shear strengths.

use std::f64::consts::PI;
use triax::dem::{
    ContactBond, CrackKind, Linear, Material, ParallelBondParams, Params, TimestepMode, Vec3,
    World, fix,
};

const R: f64 = 0.001;
const DT: f64 = 1e-7;

fn params(tensile: f64, shear: f64) -> ParallelBondParams {
    ParallelBondParams {
        kn: 6.56e12,
        ks: 6.56e12 / 3.5,
        radius_multiplier: 0.85,
        tensile_strength: tensile,
        shear_strength: shear,
        tensile_std: 0.0,
        shear_std: 0.0,
    }
}

/// Two free balls of radius `R` along x, `overlap` apart from touching, undamped, at a fixed
/// timestep `dt`.
fn pair(overlap: f64, dt: f64) -> World<Linear> {
    let mat = Material::linear("rock", 2650.0, 2e7, 2e7 / 3.5, 0.5);
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt },
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    w.add_particle(Vec3::zeros(), R, 0).unwrap();
    w.add_particle(Vec3::new(2.0 * R - overlap, 0.0, 0.0), R, 0)
        .unwrap();
    w
}

/// Prescribes both balls' velocities and spins.
fn prescribe(w: &mut World<Linear>) {
    for q in 0..2 {
        w.particles.fixity[q] = fix::VELOCITY | fix::SPIN;
    }
}

/// Two touching balls along x, bonded, both with all velocities and spins prescribed.
fn bonded_pair(p: &ParallelBondParams, overlap: f64) -> World<Linear> {
    let mut w = pair(overlap, DT);
    w.add_parallel_bond(0, 1, p).unwrap();
    prescribe(&mut w);
    w
}

/// Two touching balls along x joined by a contact bond, velocities and spins prescribed.
fn contact_bonded_pair(bond: ContactBond) -> World<Linear> {
    let mut w = pair(0.0, DT);
    w.add_contact_bond(0, 1, bond).unwrap();
    prescribe(&mut w);
    w
}

/// Steps until the bond breaks (at most `limit` steps); returns the 0-based break step.
fn steps_to_break(w: &mut World<Linear>, limit: u64) -> u64 {
    for _ in 0..limit {
        w.step().unwrap();
        if !w.bonds[0].intact {
            return w.cracks[0].step;
        }
    }
    panic!("bond did not break in {limit} steps");
}

fn close(got: f64, want: f64, what: &str) {
    let err = ((got - want) / want).abs();
    assert!(
        err < 1e-9,
        "{what}: {got:e} vs closed form {want:e} (rel {err:e})"
    );
}

/// Geometry of the test bond: radius, area, I, J.
fn section() -> (f64, f64, f64, f64) {
    let rb = 0.85 * R;
    (
        rb,
        PI * rb * rb,
        PI * rb.powi(4) / 4.0,
        PI * rb.powi(4) / 2.0,
    )
}

/// Steps a bond loaded in bending at `moment_per_step` (N m per step) until it breaks, and
/// checks the closed form: the break step, a tensile crack with sigma = |M| R / I for the
/// test section, and no shear stress (the contact point stays put). Returns the crack.
fn assert_pure_bending_break(
    w: &mut World<Linear>,
    p: &ParallelBondParams,
    moment_per_step: f64,
) -> triax::dem::Crack {
    let (radius, _, i, _) = section();
    let expected = (p.tensile_strength * i / radius / moment_per_step).ceil() as u64 - 1;
    let k = steps_to_break(w, 10 * expected + 10);
    assert_eq!(k, expected);
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Tensile);
    close(
        c.tensile,
        moment_per_step * (k + 1) as f64 * radius / i,
        "sigma = |M| R / I at break",
    );
    assert!(
        c.shear.abs() < 1e-6 * c.tensile,
        "the contact point slid: shear stress {} at break",
        c.shear
    );
    c
}

#[test]
fn pure_tension_breaks_at_tensile_strength_times_area() {
    let p = params(4e7, 1e12);
    let mut w = bonded_pair(&p, 0.0);
    let v = 1e-3;
    w.particles.vel[1] = Vec3::new(v, 0.0, 0.0);
    let (_, a, _, _) = section();
    // sigma after k+1 updates = kn (k+1) v dt; the first step whose sigma >= sigma_c breaks.
    let per_step = p.kn * v * DT;
    let expected = (p.tensile_strength / per_step).ceil() as u64 - 1;
    let k = steps_to_break(&mut w, 10 * expected + 10);
    assert_eq!(k, expected);
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Tensile);
    close(c.tensile, per_step * (k + 1) as f64, "sigma at break");
    // The force just before failure was the last sub-critical stress times A.
    assert!(per_step * k as f64 * a < p.tensile_strength * a);
}

#[test]
fn pure_shear_breaks_at_shear_strength_times_area() {
    // Tiny strengths keep the shear displacement at failure ~1e-9 R, so the contact-plane
    // rotation (second order in it) stays below the 1e-9 tolerance.
    let p = ParallelBondParams {
        tensile_strength: 1e12,
        shear_strength: 1e3,
        ..params(1e12, 1e3)
    };
    let mut w = bonded_pair(&p, 0.0);
    let v = 1e-6;
    w.particles.vel[1] = Vec3::new(0.0, v, 0.0);
    let per_step = p.ks * v * DT;
    let expected = (p.shear_strength / per_step).ceil() as u64 - 1;
    let k = steps_to_break(&mut w, 10 * expected + 10);
    assert_eq!(k, expected);
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Shear);
    close(c.shear, per_step * (k + 1) as f64, "tau at break");
}

#[test]
fn pure_bending_breaks_at_sigma_c_i_over_r() {
    // Counter-rotating balls (A at -w, B at +w about z): no contact-point motion, pure bending.
    let p = params(4e7, 1e15);
    let mut w = bonded_pair(&p, 0.0);
    let om = 1e-2;
    w.particles.spin[0] = Vec3::new(0.0, 0.0, -om);
    w.particles.spin[1] = Vec3::new(0.0, 0.0, om);
    let (_, _, i, _) = section();
    assert_pure_bending_break(&mut w, &p, p.kn * i * 2.0 * om * DT);
}

#[test]
fn pure_twist_breaks_at_tau_c_j_over_r() {
    let p = params(1e15, 4e7);
    let mut w = bonded_pair(&p, 0.0);
    let om = 1e-2;
    w.particles.spin[1] = Vec3::new(om, 0.0, 0.0);
    let (rb, _, _, j) = section();
    let per_step = p.ks * j * om * DT;
    let expected = (p.shear_strength * j / rb / per_step).ceil() as u64 - 1;
    let k = steps_to_break(&mut w, 10 * expected + 10);
    assert_eq!(k, expected);
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Shear);
    close(
        c.shear,
        per_step * (k + 1) as f64 * rb / j,
        "tau = |M_n| R / J at break",
    );
}

#[test]
fn tension_plus_bending_breaks_on_the_interaction_line() {
    for (v, om) in [(1e-3, 1e-2), (3e-4, 1e-1), (1e-2, 1e-3)] {
        let p = params(4e7, 1e15);
        let mut w = bonded_pair(&p, 0.0);
        w.particles.vel[1] = Vec3::new(v, 0.0, 0.0);
        w.particles.spin[0] = Vec3::new(0.0, 0.0, -om);
        w.particles.spin[1] = Vec3::new(0.0, 0.0, om);
        let (rb, a, i, _) = section();
        let tension = p.kn * v * DT; // -F/A per step
        let bending = p.kn * i * 2.0 * om * DT * rb / i; // |M| R/I per step
        let expected = (p.tensile_strength / (tension + bending)).ceil() as u64 - 1;
        let k = steps_to_break(&mut w, 10 * expected + 10);
        assert_eq!(k, expected, "v {v} om {om}");
        let c = w.cracks[0];
        close(
            c.tensile,
            (tension + bending) * (k + 1) as f64,
            "(-F/A) + |M|R/I at break",
        );
        assert!(
            c.tensile >= p.tensile_strength
                && (k as f64) * (tension + bending) < p.tensile_strength
        );
        let _ = a;
    }
}

/// Pushes ball `q` (right of ball 0, velocities prescribed) towards ball 0 at constant speed;
/// returns the change of the force on `q` over 50 steps divided by the approach (N/m).
fn axial_stiffness(w: &mut World<Linear>, q: usize) -> f64 {
    let v = -0.1;
    w.particles.vel[q] = Vec3::new(v, 0.0, 0.0);
    w.step().unwrap();
    let f0 = w.particles.force[q].x;
    let n = 50;
    w.run(n).unwrap();
    let f1 = w.particles.force[q].x;
    (f1 - f0) / (-v * DT * n as f64)
}

#[test]
fn axial_stiffness_is_contact_plus_bond() {
    // Overlapping bonded pair pushed together at constant speed: between two steps the
    // force on B changes by (K^n + kn A) times the approach (K^n = kn/2 for equal balls).
    let p = params(1e15, 1e15);
    let mut w = bonded_pair(&p, 1e-6);
    let (_, a, _, _) = section();
    close(
        axial_stiffness(&mut w, 1),
        2e7 / 2.0 + p.kn * a,
        "axial stiffness",
    );
}

#[test]
fn two_bonds_on_one_pair_both_carry_load() {
    // The axial stiffness of an overlapping pair with two identical parallel bonds is the
    // contact's plus twice the bond's.
    let p = params(1e15, 1e15);
    let mut w = bonded_pair(&p, 1e-6);
    w.add_parallel_bond(0, 1, &p).unwrap();
    let (_, a, _, _) = section();
    let k = axial_stiffness(&mut w, 1);
    close(k, 2e7 / 2.0 + 2.0 * p.kn * a, "axial stiffness");
    // Each bond was updated once per step: the two carry the same force.
    assert_eq!(w.bonds.len(), 2);
    assert_eq!(w.bonds[0].normal_force, w.bonds[1].normal_force);
    assert!(w.bonds[0].normal_force > 0.0);
}

#[test]
fn a_broken_bond_whose_balls_parted_leaves_the_next_bond_of_its_ball_working() {
    // Ball 1 left of ball 0, ball 2 right of it; bond (0, 1) breaks in tension and ball 1
    // moves away, so the pair loses its contact slot. Bond (0, 2), after it in key order,
    // must still act: its pair's axial stiffness is the contact's plus the bond's.
    let strong = params(1e15, 1e15);
    let mut w = pair(0.0, DT);
    w.particles.pos[1] = Vec3::new(-2.0 * R, 0.0, 0.0);
    w.add_particle(Vec3::new(2.0 * R - 1e-6, 0.0, 0.0), R, 0)
        .unwrap();
    w.add_parallel_bond(0, 1, &params(1.0, 1e15)).unwrap();
    w.add_parallel_bond(0, 2, &strong).unwrap();
    for q in 0..3 {
        w.particles.fixity[q] = fix::VELOCITY | fix::SPIN;
    }
    w.particles.vel[1] = Vec3::new(-0.1, 0.0, 0.0);
    steps_to_break(&mut w, 1000);
    w.particles.vel[1] = Vec3::zeros();
    w.particles.pos[1] = Vec3::new(-10.0 * R, 0.0, 0.0);
    w.run(3).unwrap();
    assert!(
        w.contacts.states.iter().all(|c| (c.i, c.j) != (0, 1)),
        "the parted pair kept its slot"
    );
    let (_, a, _, _) = section();
    let k = axial_stiffness(&mut w, 2);
    close(k, 2e7 / 2.0 + strong.kn * a, "axial stiffness");
}

/// Preloads the bond by moving B with `v` and spinning it with `spin` for 20 steps, then
/// turns the pair rigidly by 90 degrees about z (contact-point velocity zero) in `steps`
/// steps. Returns the largest relative error of the bond vectors against R(phi) v0.
fn rigid_turn_error(v: Vec3, spin: Vec3, steps: u64) -> f64 {
    let p = params(1e15, 1e15);
    let mut w = bonded_pair(&p, 0.0);
    w.particles.vel[1] = v;
    w.particles.spin[1] = spin;
    w.run(20).unwrap();
    // One step at rest brings the stored vectors to the normal of the current positions.
    w.particles.vel[1] = Vec3::zeros();
    w.particles.spin[1] = Vec3::zeros();
    w.step().unwrap();
    // The bond turns with its pair's contact slot (the only one).
    let (b0, n0) = (w.bonds[0], w.contacts.states[0].normal);
    let turn = Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2 / (DT * steps as f64));
    for _ in 0..steps {
        let c = 0.5 * (w.particles.pos[0] + w.particles.pos[1]);
        for q in 0..2 {
            w.particles.spin[q] = turn;
            w.particles.vel[q] = turn.cross(&(w.particles.pos[q] - c));
        }
        w.step().unwrap();
    }
    let (b1, n1) = (w.bonds[0], w.contacts.states[0].normal);
    let phi = n0.xy().perp(&n1.xy()).atan2(n0.xy().dot(&n1.xy()));
    assert!(
        (phi - std::f64::consts::FRAC_PI_2).abs() < 1e-3,
        "turned {phi}"
    );
    let rot = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), phi);
    let mut worst = ((b1.normal_force - b0.normal_force) / b0.normal_force).abs();
    for (got, before) in [
        (b1.shear_force, b0.shear_force),
        (b1.bending_moment, b0.bending_moment),
    ] {
        worst = worst.max((got - rot * before).norm() / before.norm());
    }
    worst
}

#[test]
fn rigid_rotation_of_a_bonded_pair_is_objective() {
    // Bond normal in the plane of the turn: the contact-plane rotation is exact, so the
    // tension, shear force and bending moment turn with the pair to rounding (1e-9).
    let planar = rigid_turn_error(Vec3::new(1e-3, 1e-3, 0.0), Vec3::new(0.0, 0.0, 1e-2), 2000);
    assert!(planar < 1e-9, "planar turn: relative error {planar:e}");
    // Normal out of the plane of the turn (B also moved along z and was bent about y): the
    // twist about the normal carries the rest of the frame rotation.
    let general = rigid_turn_error(
        Vec3::new(1e-3, 1e-3, 5e-4),
        Vec3::new(0.0, 2e-2, 1e-2),
        2000,
    );
    println!("objectivity: planar {planar:e}, general {general:e}");
    assert!(general < 1e-9, "general turn: relative error {general:e}");
}

#[test]
fn contact_bond_carries_tension_until_its_normal_strength() {
    let strength = 100.3737;
    let mut w = contact_bonded_pair(ContactBond {
        normal_strength: strength,
        shear_strength: 1e9,
    });
    let v = 1e-2;
    w.particles.vel[1] = Vec3::new(v, 0.0, 0.0);
    // Normal force after k steps of motion = -K^n k v dt (total form), K^n = kn/2.
    let per_step = 1e7 * v * DT;
    let expected = (strength / per_step).ceil() as u64;
    for step in 0..10 * expected {
        w.step().unwrap();
        if !w.cracks.is_empty() {
            break;
        }
        // The contact's elastic normal force (from its overlap, a gap) is the bond's tension;
        // rounding of the overlap is below 1e-11 N.
        let tension = per_step * step as f64;
        let elastic = w.contact_normal_force(&w.contacts.states[0]);
        assert!(
            (elastic + tension).abs() < 1e-9 * strength,
            "step {step}: elastic normal force {elastic} N, want -{tension} N"
        );
    }
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Tensile);
    assert_eq!(c.step, expected);
    close(c.tensile, per_step * expected as f64, "tension at break");
    // Broken and apart: no force any more.
    w.step().unwrap();
    assert_eq!(w.particles.force[1].x, 0.0);
    assert_eq!(w.contact_normal_force(&w.contacts.states[0]), 0.0);
}

#[test]
fn a_contact_bond_installed_in_a_gap_carries_no_force_until_its_first_update() {
    // Touching at 1e-8 m overlap, B leaves at v: after 20 steps the pair is apart and its
    // state was last updated in the gap, with no force.
    let v = 1e-2;
    let mut w = pair(1e-8, DT);
    prescribe(&mut w);
    w.particles.vel[1] = Vec3::new(v, 0.0, 0.0);
    w.run(20).unwrap();
    assert!(w.contacts.states[0].overlap < 0.0);
    let strong = ContactBond {
        normal_strength: 1e9,
        shear_strength: 1e9,
    };
    w.add_contact_bond(0, 1, strong).unwrap();
    assert_eq!(w.contact_normal_force(&w.contacts.states[0]), 0.0);
    // The bonded update carries the tension of the gap: K^n = 2e7 / 2 (the balls in series).
    w.step().unwrap();
    let gap = -w.contacts.states[0].overlap;
    let elastic = w.contact_normal_force(&w.contacts.states[0]);
    assert!(gap > 0.0);
    close(-elastic, 1e7 * gap, "tension of the bonded gap");
    close(-w.particles.force[1].x, 1e7 * gap, "force on B");
}

#[test]
fn a_contact_bond_holds_shear_without_slip_until_its_shear_strength() {
    // Touching balls (no overlap, no normal force): unbonded, friction would cap the shear
    // force at mu F_n = 0. Bonded, the shear spring loads without slip, K^s = ks/2 per unit
    // tangential displacement, until the force reaches the shear strength.
    let strength = 0.50123;
    let mut w = contact_bonded_pair(ContactBond {
        normal_strength: 1e9,
        shear_strength: strength,
    });
    let v = 1e-3;
    w.particles.vel[1] = Vec3::new(0.0, v, 0.0);
    let per_step = 2e7 / 3.5 / 2.0 * v * DT;
    let mut steps = 0u64;
    while w.cracks.is_empty() {
        let before = w.contacts.states[0].shear.norm();
        w.step().unwrap();
        steps += 1;
        assert!(steps < 10_000_000, "the bond never broke");
        if w.cracks.is_empty() {
            // No slip while bonded: every step adds K^s v dt to the shear force (to 1e-6: the
            // contact plane turns by the shear displacement over 2R, under 1e-4 rad here, and
            // the shear force with it, a change of second order, 1e-8).
            let after = w.contacts.states[0].shear.norm();
            assert!(
                (after - before - per_step).abs() < 1e-6 * per_step,
                "{before} -> {after}"
            );
        }
    }
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Shear);
    assert!(
        c.shear >= strength && c.shear - per_step < strength,
        "{} vs {strength}",
        c.shear
    );
    assert_eq!(c.step, (strength / per_step).ceil() as u64 - 1);
    // Broken and untouched by a normal force: the shear force is gone (friction cap 0).
    w.step().unwrap();
    assert!(
        w.particles.force[1].norm() < 1e-12,
        "{:?}",
        w.particles.force[1]
    );
}

#[test]
fn a_free_undamped_bonded_pair_in_bending_and_twist_conserves_energy_and_angular_momentum() {
    // Two free balls joined by an unbreakable parallel bond, no damping, one set spinning
    // about the bond axis (twist) and across it (bending): the pair vibrates in bending,
    // twist and shear. Forces and moments act equal and opposite at one contact point, so the
    // total angular momentum (spins and orbits) is constant; leapfrog keeps the energy
    // (kinetic, rotational, bond and contact strain) within its bounded O(dt^2) wobble.
    // dt a tenth of the other tests': the bond's bending and axial frequencies are about
    // 1e6 rad/s, so omega dt is about 0.01 and the wobble of kinetic energy (taken at half
    // steps) against strain (at whole steps) about 1 %.
    let mut w = pair(0.0, DT / 10.0);
    w.add_parallel_bond(0, 1, &params(1e15, 1e15)).unwrap();
    w.particles.spin[0] = Vec3::new(30.0, 20.0, 0.0);
    let momentum = |w: &World<Linear>| {
        let p = &w.particles;
        (0..2)
            .map(|q| p.pos[q].cross(&(p.vel[q] * p.mass[q])) + p.spin[q] * p.inertia[q])
            .fold(Vec3::zeros(), |a, b| a + b)
    };
    let energy = |w: &World<Linear>| {
        let e = w.energy();
        e.kinetic + e.bond_strain + e.contact_strain
    };
    // The ledger is booked by a step: the reference is the state after the first.
    w.step().unwrap();
    let (l0, e0) = (momentum(&w), energy(&w));
    assert!(l0.norm() > 0.0 && e0 > 0.0);
    let (mut worst_l, mut worst_e) = (0.0_f64, 0.0_f64);
    let mut strained = 0.0_f64;
    let mut series = Vec::new();
    for _ in 0..200_000 {
        w.step().unwrap();
        worst_l = worst_l.max((momentum(&w) - l0).norm() / l0.norm());
        worst_e = worst_e.max((energy(&w) - e0).abs() / e0);
        strained = strained.max(w.energy().bond_strain / e0);
        series.push(energy(&w));
    }
    let half = series.len() / 2;
    let worst = |s: &[f64]| s.iter().map(|e| (e - e0).abs() / e0).fold(0.0, f64::max);
    let drift = worst(&series[half..]) / worst(&series[..half]);
    println!(
        "bonded pair: |dL|/L {worst_l:.2e}, |dE|/E {worst_e:.2e}, second/first half {drift:.2}, bond strain up to {strained:.2} E"
    );
    assert!(w.bonds[0].intact);
    // The bond really works: a good share of the energy passes through its strain.
    assert!(strained > 0.2, "bond strain up to {strained} of the energy");
    // Equal and opposite at one point: conserved to rounding.
    assert!(worst_l < 1e-9, "angular momentum drifts by {worst_l:e}");
    // Within 1 % over some 300 periods. The deviation does grow slowly (0.08 % in the first
    // half, 0.3 % by the end): the incremental bond force and moment are carried in a
    // contact frame that turns as the pair tumbles, an error of order (omega dt)^2 per step.
    assert!(worst_e < 1e-2, "energy deviates by {worst_e:e}");
}

#[test]
fn a_bond_between_unequal_balls_takes_the_smaller_radius_and_bends_about_the_contact_point() {
    // A of radius R, B of radius 2R, touching. The bond radius is lambda min(R_A, R_B) and
    // the contact point sits R_A from A's centre (PFC: x_A + (R_A - U/2) n). Spins
    // omega_A = -omega_B R_B / R_A keep that point still on both balls, so the bond bends
    // without shear; a contact point anywhere else (the midpoint, or R_B from A) would slide
    // one ball past the other and load the shear spring.
    let p = params(4e7, 1e15);
    let mat = Material::linear("rock", 2650.0, 2e7, 2e7 / 3.5, 0.5);
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt: DT },
        ..Params::default()
    };
    let (ra, rb) = (R, 2.0 * R);
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    w.add_particle(Vec3::zeros(), ra, 0).unwrap();
    w.add_particle(Vec3::new(ra + rb, 0.0, 0.0), rb, 0).unwrap();
    w.add_parallel_bond(0, 1, &p).unwrap();
    prescribe(&mut w);
    let om = 1e-2;
    w.particles.spin[0] = Vec3::new(0.0, 0.0, -om * rb / ra);
    w.particles.spin[1] = Vec3::new(0.0, 0.0, om);
    // The section of the smaller ball's bond: the same as the equal-radius tests'.
    let (radius, _, i, _) = section();
    close(
        w.bonds[0].radius,
        radius,
        "bond radius lambda min(R_A, R_B)",
    );
    let c = assert_pure_bending_break(&mut w, &p, p.kn * i * om * (1.0 + rb / ra) * DT);
    // The crack is logged where the bond was: R_A from A's centre (the balls do not move).
    assert_eq!(c.position, [ra, 0.0, 0.0]);
}

#[test]
fn compression_raises_the_bending_moment_a_bond_holds() {
    // Pushed together while bent: sigma = -F^n/A + |M| R / I, with F^n > 0 in compression,
    // so the bond holds more moment than in pure bending. Per step the compression lowers
    // the peripheral stress by kn v dt and bending raises it by 2 kn omega dt R_b.
    let p = params(4e7, 1e15);
    let mut w = bonded_pair(&p, 0.0);
    let (v, om) = (-1e-3, 1.0);
    w.particles.vel[1] = Vec3::new(v, 0.0, 0.0);
    w.particles.spin[0] = Vec3::new(0.0, 0.0, -om);
    w.particles.spin[1] = Vec3::new(0.0, 0.0, om);
    let (rb, _, _, _) = section();
    let compression = p.kn * -v * DT; // F^n/A per step
    let bending = p.kn * 2.0 * om * DT * rb; // |M| R/I per step
    let per_step = bending - compression;
    let expected = (p.tensile_strength / per_step).ceil() as u64 - 1;
    let pure_bending = (p.tensile_strength / bending).ceil() as u64 - 1;
    let k = steps_to_break(&mut w, 10 * expected + 10);
    assert_eq!(k, expected);
    assert!(k > pure_bending, "compression did not delay the break");
    let c = w.cracks[0];
    assert_eq!(c.kind, CrackKind::Tensile);
    close(
        c.tensile,
        per_step * (k + 1) as f64,
        "-F/A + |M|R/I at break",
    );
}

#[test]
fn shear_and_twist_add_on_the_periphery() {
    // B slides along y and spins about the bond axis: tau = |F^s|/A + |M^n| R/J, each term
    // growing linearly, so the bond breaks in shear when their sum reaches the shear
    // strength, sooner than either alone. Tiny strengths keep the contact-plane rotation of
    // second order (as in the pure-shear test).
    for (v, om) in [(1e-6, 1e-3), (3e-7, 3e-3), (2e-6, 2e-4)] {
        let p = params(1e12, 1e3);
        let mut w = bonded_pair(&p, 0.0);
        w.particles.vel[1] = Vec3::new(0.0, v, 0.0);
        w.particles.spin[1] = Vec3::new(om, 0.0, 0.0);
        let (rb, _, _, j) = section();
        let shear = p.ks * v * DT; // |F^s|/A per step
        let twist = p.ks * j * om * DT * rb / j; // |M^n| R/J per step
        let expected = (p.shear_strength / (shear + twist)).ceil() as u64 - 1;
        let k = steps_to_break(&mut w, 10 * expected + 10);
        assert_eq!(k, expected, "v {v} om {om}");
        let c = w.cracks[0];
        assert_eq!(c.kind, CrackKind::Shear);
        close(
            c.shear,
            (shear + twist) * (k + 1) as f64,
            "|F|/A + |M_n|R/J at break",
        );
        assert!(k < (p.shear_strength / shear.max(twist)).ceil() as u64 - 1);
    }
}
