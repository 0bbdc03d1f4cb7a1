//! Energy: an undamped, frictionless-slip-free elastic assembly conserves energy without
//! secular drift; with friction, slip, local damping, gravity and walls the balance
//! (kinetic + strain + dissipated - work supplied) closes.

use super::wall_surface;
use rand::{Rng, SeedableRng};
use triax::dem::{
    Linear, Material, Params, Surface, TimestepMode, Vec3, Wall, WallId, WallShape, World,
};

/// Six planes bounding [lo, hi]^3 (five without the top); returns them in the order
/// low x, high x, low y, high y, low z[, high z].
fn add_box<L: triax::dem::ContactLaw>(
    w: &mut World<L>,
    lo: f64,
    hi: f64,
    s: Surface,
    with_top: bool,
) -> Vec<WallId> {
    let mut walls = Vec::new();
    for axis in 0..3 {
        let mut n = Vec3::zeros();
        n[axis] = 1.0;
        walls.push(w.add_wall(Wall::new(
            "low",
            WallShape::Plane {
                point: n * lo,
                normal: n,
            },
            s,
        )));
        if axis < 2 || with_top {
            walls.push(w.add_wall(Wall::new(
                "high",
                WallShape::Plane {
                    point: n * hi,
                    normal: -n,
                },
                s,
            )));
        }
    }
    walls
}

#[test]
fn undamped_elastic_lattice_conserves_energy_without_drift() {
    // 1000 balls on a simple-cubic lattice pre-compressed by 2e-5 m between six walls of the
    // same contact stiffness (a static equilibrium), set vibrating by random velocities and
    // spins small enough that no contact opens, friction high enough that nothing slips.
    // Mechanical energy (kinetic + contact strain; the ledger's slip term is the contact
    // work that did not go into strain, so here it must stay at rounding level) then shows
    // only the bounded O(dt^2) oscillation of leapfrog, measured against the vibrational
    // energy put in (the initial kinetic energy; the prestress is static).
    let (r, n) = (1e-3, 10);
    let squeeze = 2e-5;
    let mat = Material::linear("m", 2650.0, 1e7, 0.7e7, 1e6);
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Auto { safety: 0.5 },
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    let d = 2.0 * r - squeeze;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
    let mut random = move |scale: f64| {
        Vec3::new(
            rng.random::<f64>() - 0.5,
            rng.random::<f64>() - 0.5,
            rng.random::<f64>() - 0.5,
        ) * scale
    };
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let q = w
                    .add_particle(Vec3::new(i as f64, j as f64, k as f64) * d, r, 0)
                    .unwrap();
                w.particles.vel[q] = random(0.02);
                w.particles.spin[q] = random(20.0);
            }
        }
    }
    add_box(
        &mut w,
        -r + squeeze,
        (n - 1) as f64 * d + r - squeeze,
        wall_surface(1e7, 1e6),
        true,
    );
    let steps = 100_000;
    let mut series = Vec::with_capacity(steps / 100);
    for s in 0..steps {
        w.step().unwrap();
        if s % 100 == 0 {
            series.push(w.energy());
        }
    }
    let vibration = series[0].kinetic;
    let mech = |e: &triax::dem::Energy| e.kinetic + e.contact_strain;
    let e0 = mech(&series[0]);
    let dev = series
        .iter()
        .map(|e| (mech(e) - e0).abs())
        .fold(0.0, f64::max)
        / vibration;
    let tenth = series.len() / 10;
    let mean = |s: &[triax::dem::Energy]| s.iter().map(mech).sum::<f64>() / s.len() as f64;
    let drift = (mean(&series[series.len() - tenth..]) - mean(&series[..tenth])) / vibration;
    println!(
        "energy: max |E-E0| = {dev:e} of the vibrational energy, drift first->last tenth {drift:e}"
    );
    assert_eq!(w.contact_count(), 3 * n * n * (n - 1), "a contact opened");
    // Bounds on the deviation and drift of the vibrational energy over 1e5 steps (the
    // measured values are printed).
    // Tightened to 10x the measured 1.6e-6 / 8e-7 so that a real regression fails.
    assert!(dev < 2e-5, "energy deviation {dev:e}");
    assert!(drift.abs() < 1e-5, "secular drift {drift:e}");
    let last = series.last().unwrap();
    assert_eq!(last.slip, 0.0, "an elastic lattice never slips");
}

#[test]
fn energy_balance_closes_with_slip_damping_gravity_and_walls() {
    // 1000 balls rain into a frictional box under gravity with local damping 0.7; one side
    // wall moves in. Every joule supplied by gravity and the wall is kinetic, strain, slip or
    // damping to 0.1 % of the supplied work. Slip is booked directly (sliding force times slip
    // displacement, as in PFC), so the contact residual (work on contacts not found in strain
    // or slip) is an independent check of the slip and strain books: it must stay below 0.1 %
    // of the supplied work too, and slip can never be negative.
    let r = 1e-3;
    let mat = Material::linear("m", 2650.0, 1e6, 0.7e6, 0.5);
    let prm = Params {
        gravity: Vec3::new(0.0, 0.0, -9.81),
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..10 {
                let jitter = Vec3::new(
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                ) * 0.2
                    * r;
                let x = Vec3::new(i as f64, j as f64, k as f64) * 2.5 * r
                    + Vec3::repeat(1.5 * r)
                    + jitter;
                let q = w
                    .add_particle(x, r * (0.8 + 0.2 * rng.random::<f64>()), 0)
                    .unwrap();
                w.particles.vel[q] =
                    Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, 0.0) * 0.05;
            }
        }
    }
    let walls = add_box(&mut w, 0.0, 26.0 * r, wall_surface(1e6, 0.3), false);
    w.wall_mut(walls[1]).velocity = Vec3::new(-0.01, 0.0, 0.0);
    let mut worst = 0.0_f64;
    let mut worst_contact = 0.0_f64;
    let mut e0 = None;
    for s in 0..20_000 {
        w.step().unwrap();
        let e = w.energy();
        assert!(
            e.slip >= 0.0,
            "negative slip dissipation at step {s}: {e:?}"
        );
        let base = *e0.get_or_insert(e.total());
        let supplied = e.external_work.abs() + e.boundary_work.abs();
        if s > 100 && supplied > 0.0 {
            worst = worst.max((e.total() - base).abs() / supplied);
            worst_contact = worst_contact.max(e.contact_residual.abs() / supplied);
        }
    }
    let e = w.energy();
    println!(
        "balance: worst residual / supplied = {worst:e}, contact residual / supplied = \
         {worst_contact:e}; final {e:?}"
    );
    assert!(
        worst_contact < 1e-3,
        "contact residual {worst_contact:e} of the supplied work: slip or strain mis-booked"
    );
    assert!(
        e.slip > 0.0 && e.damping > 0.0 && e.boundary_work != 0.0,
        "{e:?}"
    );
    assert!(
        worst < 1e-3,
        "energy balance residual {worst:e} of the supplied work"
    );
}

#[test]
fn a_cylinder_wall_closing_radially_supplies_the_strain_energy_of_its_contacts() {
    // Four fixed balls touching a cylinder of radius 10 R from inside. The wall closes at
    // radial speed v for n steps (overlap U at each ball, force K U with K the series
    // stiffness of ball and wall), then opens again: the work it supplies is 4 K U^2 / 2 on
    // the way in, all stored as contact strain, and comes back on the way out. A sign slip in
    // the radial term (force times radial speed) would book it negative or not at all.
    let (r, kn, dt) = (1e-3, 1e5, 1e-7);
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt },
        ..Params::default()
    };
    let mut w: World<Linear> =
        World::new(vec![Material::linear("m", 2650.0, kn, kn, 0.5)], prm).unwrap();
    let rc = 10.0 * r;
    for (x, y) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
        let q = w
            .add_particle(Vec3::new(x, y, 0.0) * (rc - r), r, 0)
            .unwrap();
        w.particles.fixity[q] = triax::dem::fix::VELOCITY | triax::dem::fix::SPIN;
    }
    let wall = w.add_wall(Wall::new(
        "lateral",
        WallShape::Cylinder {
            point: Vec3::zeros(),
            axis: Vec3::z(),
            radius: rc,
        },
        wall_surface(kn, 0.5),
    ));
    let (v, n) = (1e-3, 1000);
    w.wall_mut(wall).radial_velocity = -v;
    w.run(n).unwrap();
    // The contact forces of the last step saw the overlap after n - 1 moves (the wall moves
    // after the forces).
    let k = kn * kn / (kn + kn);
    let u = v * (n - 1) as f64 * dt;
    let e = w.energy();
    let stored = 4.0 * 0.5 * k * u * u;
    println!("closing: {e:?}, closed form {stored:e} J");
    // The wall radius (1e-2 m) steps by 1e-10 m: its rounding, some 1e3 x 2e-18 m, is 2e-8
    // of the overlap.
    let rel = |got: f64, want: f64| ((got - want) / want).abs();
    let radial = w.wall(wall).radial_force;
    assert!(rel(radial, 4.0 * k * u) < 1e-7, "radial force {radial:e} N");
    assert!(rel(e.contact_strain, stored) < 1e-7, "strain {e:?}");
    // The midpoint book is exact for a force linear in the wall's travel: rounding only.
    assert!(
        rel(e.boundary_work, stored) < 1e-7,
        "the wall supplied {:e} J against {stored:e} J",
        e.boundary_work
    );
    w.wall_mut(wall).radial_velocity = v;
    w.run(n).unwrap();
    let e = w.energy();
    println!("reopened: {e:?}");
    // n moves in, n - 1 out as the forces saw them: one move's overlap is left, and all the
    // work but its strain has come back.
    let left = 4.0 * 0.5 * k * (v * dt).powi(2);
    assert!(rel(e.contact_strain, left) < 1e-6, "strain {e:?}");
    assert!(
        rel(e.boundary_work, left) < 1e-6,
        "{:e} J left of {stored:e} J after reopening, not {left:e} J",
        e.boundary_work
    );
}

#[test]
fn a_contact_without_shear_stiffness_books_only_its_normal_strain() {
    // ks = 0 (a frictionless-in-effect material): the shear spring holds nothing and its
    // energy is 0, not 0/0; the ledger is the normal spring's K U^2 / 2 exactly.
    let (r, kn, overlap) = (1e-3, 1e6, 1e-6);
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt: 1e-7 },
        ..Params::default()
    };
    let mut w: World<Linear> =
        World::new(vec![Material::linear("m", 2650.0, kn, 0.0, 0.5)], prm).unwrap();
    for x in [0.0, 2.0 * r - overlap] {
        let q = w.add_particle(Vec3::new(x, 0.0, 0.0), r, 0).unwrap();
        w.particles.fixity[q] = triax::dem::fix::VELOCITY | triax::dem::fix::SPIN;
    }
    w.particles.vel[1] = Vec3::new(0.0, 1e-3, 0.0);
    w.run(10).unwrap();
    let e = w.energy();
    let want = 0.5 * (kn / 2.0) * overlap * overlap;
    assert!(
        ((e.contact_strain - want) / want).abs() < 1e-6,
        "strain {e:?} against K U^2 / 2 = {want:e} J"
    );
}

#[test]
fn a_hertz_impact_turns_kinetic_energy_into_strain_and_back() {
    // Chung & Ooi test 1 (glass, R = 10 mm, 10 m/s each way), undamped: kinetic plus Hertz
    // strain energy (2/5 F U) stays the initial kinetic energy through the contact, and at the
    // deepest overlap nearly all of it is strain. dt is t_c / 2000: leapfrog's wobble between
    // half-step kinetic and whole-step strain energy is of order (omega dt)^2, about 1e-5
    // (6e-7 seen).
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt: 2e-8 },
        ..Params::default()
    };
    let glass = Material::hertz("glass", 2800.0, 2e10, 0.2, 0.35);
    let mut w: World<triax::dem::HertzMindlin> = World::new(vec![glass], prm).unwrap();
    let r = 0.01;
    for (x, v) in [(-1.00001 * r, 10.0), (1.00001 * r, -10.0)] {
        let q = w.add_particle(Vec3::new(x, 0.0, 0.0), r, 0).unwrap();
        w.particles.vel[q] = Vec3::new(v, 0.0, 0.0);
    }
    let mass = w.particles.mass[0];
    let e0 = 2.0 * 0.5 * mass * 10.0 * 10.0;
    let (mut worst, mut most_strain) = (0.0_f64, 0.0_f64);
    for _ in 0..3000 {
        w.step().unwrap();
        let e = w.energy();
        worst = worst.max(((e.kinetic + e.contact_strain) - e0).abs() / e0);
        most_strain = most_strain.max(e.contact_strain / e0);
    }
    println!("hertz impact: worst |dE|/E {worst:e}, strain up to {most_strain} E");
    assert!(worst < 1e-5, "energy off by {worst:e} of the impact energy");
    assert!(
        most_strain > 0.99,
        "strain reached only {most_strain} of the energy"
    );
}
