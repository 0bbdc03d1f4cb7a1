//! Timestep extremes: the automatic step with safety factor up to 1 is stable (undamped, the
//! mechanical energy never exceeds what the packing started with), and so is the network
//! step up to 0.95 of its limit; a fixed step above the
//! critical one is refused before the first step, naming the particle that sets the limit;
//! an unchecked step far above it is caught within 100 steps as a numerical error naming the
//! step and the particles.

use super::lattice;
use triax::dem::{Linear, Material, Params, TimestepMode, World};

const R: f64 = 0.001;

/// 216 balls, radii 0.96-1 mm, 1.95 mm apart, in a box of six walls that touch the outer
/// layer: a pre-stressed irregular packing that stays in contact.
fn packing(timestep: TimestepMode) -> World<Linear> {
    let mat = Material::linear("rock", 2650.0, 1e7, 0.5e7, 0.5);
    let params = Params {
        local_damping: 0.0,
        timestep,
        ..Params::default()
    };
    let spacing = 1.95 * R;
    let mut w = lattice(vec![mat.clone()], params, 6, spacing, (0.96 * R, R), 11);
    super::add_box(&mut w, -0.97 * R, 5.0 * spacing + 0.97 * R, mat.surface());
    w
}

fn critical() -> f64 {
    let mut w = packing(TimestepMode::default());
    w.prepare().unwrap();
    w.critical_timestep().0
}

#[test]
fn safety_factor_one_is_stable() {
    let per_ball = [0.5, 0.8, 1.0].map(|safety| TimestepMode::Auto { safety });
    let network = [0.8, 0.95].map(|safety| TimestepMode::Network { safety });
    for mode in per_ball.into_iter().chain(network) {
        let mut w = packing(mode);
        w.step().unwrap();
        let stored = w.energy().kinetic + w.energy().contact_strain;
        let mut highest = stored;
        for _ in 0..3000 {
            w.step().unwrap();
            let e = w.energy();
            highest = highest.max(e.kinetic + e.contact_strain);
        }
        super::assert_state_finite(&w);
        // No energy enters (no walls, no gravity, no damping; slip only dissipates): an
        // unstable step would grow it by orders of magnitude. 1 % covers the leapfrog error of
        // contacts that open or close within a step.
        assert!(
            highest <= 1.01 * stored,
            "{mode:?}: {highest:e} J from {stored:e} J"
        );
    }
}

#[test]
fn fixed_step_above_the_critical_one_is_refused_naming_the_particle() {
    let dt = 1.5 * critical();
    let mut w = packing(TimestepMode::Fixed { dt });
    w.sort_spatially();
    let err = w.step().unwrap_err().to_string();
    // The limiting ball, by its id (the index it was added with), found by hand.
    let (t, q) = w.critical_timestep();
    let id = w.particles.id[q];
    assert!(
        err.contains("timestep")
            && err.contains(&format!("{t:e}"))
            && err.contains(&format!("particle {id})"))
            && err.contains("step 0"),
        "{err}"
    );
}

#[test]
fn unchecked_step_beyond_the_critical_one_is_caught_within_100_steps() {
    for factor in [3.0, 10.0] {
        let mut w = packing(TimestepMode::Unchecked {
            dt: factor * critical(),
        });
        let mut outcome = Ok(());
        for _ in 0..100 {
            outcome = w.step();
            if outcome.is_err() {
                break;
            }
        }
        let err = outcome.expect_err(&format!("{factor} x critical ran 100 steps"));
        let text = err.to_string();
        assert!(matches!(err, triax::Error::Numerical { .. }), "{text}");
        assert!(
            text.contains("at step ") && text.contains("particles ["),
            "{text}"
        );
    }
}
