//! The network timestep (power iteration on the linearised contact network) against closed
//! forms. A bonded pair of equal balls has four decoupled families of modes, each a rank-one
//! problem: normal stretch 2 kn A / m, shear with rotation ks A (2/m + 2 R^2/I) (or 2 R^2/I
//! with the translations held), bending 2 kn I_b / I and twist 2 ks J / I (I the ball's
//! inertia, A, I_b, J the bond's area and moments); leapfrog is stable below 2 / omega_max of
//! the largest, and blows up just above it.

use triax::dem::{Linear, Material, ParallelBondParams, Params, TimestepMode, Vec3, World, fix};

const R: f64 = 0.001;
const KN: f64 = 6.56e12;
const LAMBDA: f64 = 0.85;

fn bond(kn_over_ks: f64) -> ParallelBondParams {
    ParallelBondParams {
        kn: KN,
        ks: KN / kn_over_ks,
        radius_multiplier: LAMBDA,
        tensile_strength: 1e30,
        shear_strength: 1e30,
        tensile_std: 0.0,
        shear_std: 0.0,
    }
}

/// Two touching balls along x joined by a parallel bond (the balls' own stiffness is
/// negligible, so the bond alone sets the modes), undamped.
fn bonded_pair(
    b: &ParallelBondParams,
    timestep: TimestepMode,
    translations: bool,
) -> World<Linear> {
    damped_bonded_pair(b, timestep, translations, 0.0)
}

/// [`bonded_pair`] with local damping `alpha`.
fn damped_bonded_pair(
    b: &ParallelBondParams,
    timestep: TimestepMode,
    translations: bool,
    alpha: f64,
) -> World<Linear> {
    let mat = Material::linear("rock", 2650.0, 1e-3, 1e-3, 0.5);
    let prm = Params {
        local_damping: alpha,
        timestep,
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    w.add_particle(Vec3::zeros(), R, 0).unwrap();
    w.add_particle(Vec3::new(2.0 * R, 0.0, 0.0), R, 0).unwrap();
    w.add_parallel_bond(0, 1, b).unwrap();
    if !translations {
        for q in 0..2 {
            w.particles.fixity[q] = fix::VELOCITY;
        }
    }
    w
}

/// 2 / omega_max of the bonded pair from the four families.
fn closed_form_limit(w: &World<Linear>, b: &ParallelBondParams, translations: bool) -> f64 {
    let (m, i) = (w.particles.mass[0], w.particles.inertia[0]);
    let rb = LAMBDA * R;
    let area = std::f64::consts::PI * rb * rb;
    let ib = 0.25 * std::f64::consts::PI * rb.powi(4);
    let free = if translations { 1.0 } else { 0.0 };
    let families = [
        free * 2.0 * b.kn * area / m,
        b.ks * area * (free * 2.0 / m + 2.0 * R * R / i),
        2.0 * b.kn * ib / i,
        2.0 * b.ks * 2.0 * ib / i,
    ];
    2.0 / families.iter().fold(0.0f64, |a, &x| a.max(x)).sqrt()
}

#[test]
fn the_network_step_of_a_bonded_pair_is_the_closed_form_of_its_stiffest_family() {
    // kn/ks 3.5: normal and shear-with-rotation tie; 1: shear with rotation leads; translations
    // held with kn/ks 100: bending leads.
    for (ratio, translations) in [(3.5, true), (1.0, true), (100.0, false)] {
        let b = bond(ratio);
        let mut w = bonded_pair(&b, TimestepMode::Network { safety: 1.0 }, translations);
        w.prepare().unwrap();
        let want = closed_form_limit(&w, &b, translations);
        let got = w.network_critical_timestep();
        // Few distinct eigenvalues: power iteration converges to rounding.
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "kn/ks {ratio}: {got:e} s vs closed form {want:e} s"
        );
        // The automatic step is the safety factor times it.
        assert!(
            (w.timestep() / want - 1.0).abs() < 1e-9,
            "{:e} vs {want:e}",
            w.timestep()
        );
        // PFC's per-ball sums leave out the coupling of the bond's shear stiffness with the
        // rotations: below the limit while kn/ks >= 3.5, 1.32 x above it at kn/ks = 1.
        let per_ball = w.critical_timestep().0;
        if ratio >= 3.5 {
            assert!(per_ball < got, "kn/ks {ratio}: per ball {per_ball:e} s");
        } else {
            assert!((per_ball / got - 1.3229).abs() < 1e-3, "{per_ball:e} s");
        }
    }
}

/// Largest spin of either ball over `steps` steps with local damping `alpha`, or `None` once
/// the motion is reported unstable; starts from opposite velocities and equal spins across
/// the bond.
fn largest_spin(
    b: &ParallelBondParams,
    timestep: TimestepMode,
    alpha: f64,
    steps: u64,
) -> Option<f64> {
    let mut w = damped_bonded_pair(b, timestep, true, alpha);
    w.particles.vel[0] = Vec3::new(1e-4, -2e-4, 1e-4);
    w.particles.vel[1] = -w.particles.vel[0];
    for q in 0..2 {
        w.particles.spin[q] = Vec3::new(0.3, 0.1, -0.2);
    }
    let mut largest = 0.0f64;
    for _ in 0..steps {
        w.step().ok()?;
        largest = largest.max(w.particles.spin[0].norm().max(w.particles.spin[1].norm()));
    }
    Some(largest)
}

#[test]
fn a_bonded_pair_is_stable_just_below_the_network_limit_and_blows_up_just_above() {
    let b = bond(1.0);
    let mut probe = bonded_pair(&b, TimestepMode::Network { safety: 1.0 }, true);
    probe.prepare().unwrap();
    let limit = probe.network_critical_timestep();
    // Below: the spins stay within the invariant ellipse of leapfrog (a factor of a few
    // around the initial 0.37 rad/s at 0.99 of the limit).
    let below = largest_spin(&b, TimestepMode::Network { safety: 0.99 }, 0.0, 20_000);
    assert!(below.is_some_and(|s| s < 10.0), "0.99 x limit: {below:?}");
    // Above: the stiffest mode grows by |lambda| = 1.33 per step at 1.01 x the limit.
    let above = largest_spin(&b, TimestepMode::Unchecked { dt: 1.01 * limit }, 0.0, 2_000);
    assert!(above.is_none_or(|s| s > 1e4), "1.01 x limit: {above:?}");
}

#[test]
fn local_damping_lowers_the_limit_by_sqrt_one_plus_alpha_and_the_network_step_follows() {
    // Local damping alpha |F| acts along the force while the velocity opposes it, so the
    // stiffest mode sees (1 + alpha) K in that half of its cycle.
    let b = bond(1.0);
    let alpha = 0.7;
    let mut probe = bonded_pair(&b, TimestepMode::Network { safety: 1.0 }, true);
    probe.prepare().unwrap();
    let damped_limit = probe.network_critical_timestep() / (1.0f64 + alpha).sqrt();
    let mut w = damped_bonded_pair(&b, TimestepMode::Network { safety: 0.8 }, true, alpha);
    w.prepare().unwrap();
    assert!((w.timestep() / (0.8 * damped_limit) - 1.0).abs() < 1e-9);
    let below = largest_spin(&b, TimestepMode::Network { safety: 0.99 }, alpha, 20_000);
    assert!(
        below.is_some_and(|s| s < 10.0),
        "0.99 x damped limit: {below:?}"
    );
    for factor in [1.03, 1.15] {
        let dt = factor * damped_limit;
        let above = largest_spin(&b, TimestepMode::Unchecked { dt }, alpha, 2_000);
        assert!(
            above.is_none_or(|s| s > 1e4),
            "{factor} x damped limit: {above:?}"
        );
    }
}

#[test]
fn balls_without_contacts_keep_the_per_ball_step_of_a_free_ball() {
    // Two balls ten radii apart: no spring anywhere, so the network step is the per-ball
    // estimate's for a ball touching its twin (a free ball may meet another before the next
    // refresh), not infinite; undamped, the two modes give the same step.
    let step = |timestep: TimestepMode| {
        let mat = Material::linear("rock", 2650.0, 2e7, 2e7 / 3.5, 0.5);
        let prm = Params {
            local_damping: 0.0,
            timestep,
            ..Params::default()
        };
        let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
        w.add_particle(Vec3::zeros(), R, 0).unwrap();
        w.add_particle(Vec3::new(10.0 * R, 0.0, 0.0), R, 0).unwrap();
        w.prepare().unwrap();
        w.timestep()
    };
    let network = step(TimestepMode::Network { safety: 0.8 });
    assert!(network.is_finite() && network > 0.0, "{network:e} s");
    assert_eq!(network, step(TimestepMode::Auto { safety: 0.8 }));
}
