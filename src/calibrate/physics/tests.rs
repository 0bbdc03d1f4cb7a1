//! Unit tests of the physics loop's pieces: the step, its cap, Broyden's update and the
//! strength level in closed form.

use super::*;

#[test]
fn broyden_update_satisfies_the_secant_condition() {
    let mut j = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
    let (dx, dr) = ([0.3, -0.1], [0.5, 0.7]);
    broyden(&mut j, &dx, &dr);
    let got = &j * DVector::from_column_slice(&dx);
    assert!((got[0] - dr[0]).abs() < 1e-12 && (got[1] - dr[1]).abs() < 1e-12);
}

#[test]
fn strength_level_step_is_exact_for_a_linear_envelope() {
    // Simulated peaks 30 MPa + 3 sigma3, lab peaks 45 MPa + 3 sigma3: scaling the strengths
    // by 1.5 scales the intercept only, so the step is ln 1.5 to rounding.
    let sigma3 = [2e6, 3.5e6, 5e6, 7e6];
    let sim: Vec<f64> = sigma3.iter().map(|s| 30e6 + 3.0 * s).collect();
    let lab: Vec<f64> = sigma3.iter().map(|s| 45e6 + 3.0 * s).collect();
    let t = strength_level_step(&lab, &sigma3, &sim, 3.0);
    assert!((t - 1.5f64.ln()).abs() < 1e-12, "{t}");
    // No information (every simulated peak equal to n sigma3): no step.
    let flat: Vec<f64> = sigma3.iter().map(|s| 3.0 * s).collect();
    assert_eq!(strength_level_step(&lab, &sigma3, &flat, 3.0), 0.0);
}

#[test]
fn step_solves_a_linear_problem_and_respects_frozen_coordinates() {
    // r + J d = 0 with J = diag(2, 4), r = (-0.2, 0.4): d = (0.1, -0.1), up to the
    // relative damping 1e-6 (the smallest the loop uses).
    let j = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 4.0]);
    let (d, capped) = step(&j, &[-0.2, 0.4], &[None, None], DAMPING_MIN, &[STEP_CAP; 2]);
    assert!(
        (d[0] - 0.1).abs() < 1e-6 && (d[1] + 0.1).abs() < 1e-6 && !capped,
        "{d:?}"
    );
    let (d, _) = step(
        &j,
        &[-0.2, 0.4],
        &[None, Some(0.0)],
        DAMPING_MIN,
        &[STEP_CAP; 2],
    );
    assert_eq!(d[1], 0.0);
    // A huge residual is capped.
    let (d, capped) = step(
        &j,
        &[-200.0, 0.0],
        &[None, None],
        DAMPING_MIN,
        &[STEP_CAP; 2],
    );
    assert!((d[0] - STEP_CAP).abs() < 1e-12 && capped, "{d:?}");
}

#[test]
fn the_cap_grows_after_held_steps_that_helped_and_shrinks_below_a_failed_one() {
    // Held and better: 0.5, 1, 2, then no further.
    let mut cap = STEP_CAP;
    for want in [1.0, 2.0, 2.0] {
        cap = next_cap(cap, true, true, cap);
        assert_eq!(cap, want);
    }
    // Better but not held: kept.
    assert_eq!(next_cap(1.0, true, false, 0.3), 1.0);
    // Worse: half the failed trial's largest move, never above the starting cap, so the
    // next trial differs from the failed one.
    assert_eq!(next_cap(2.0, false, true, 2.0), STEP_CAP);
    assert_eq!(next_cap(2.0, false, false, 0.3), 0.15);
}

#[test]
fn a_linear_coordinate_keeps_its_own_cap() {
    // r + J d = 0 with J = I, r = (-3, -3): both would move 3; caps (2, 0.5).
    let j = DMatrix::identity(2, 2);
    let (d, capped) = step(&j, &[-3.0, -3.0], &[None, None], DAMPING_MIN, &[2.0, 0.5]);
    assert!(capped);
    assert_eq!((d[0], d[1]), (2.0, 0.5));
}

#[test]
fn a_capped_coordinate_leaves_the_others_their_full_move() {
    // r + J d = 0 with J = [[1, 1], [0, 1]], r = (-0.3, -2): d = (-1.7, 2). The cap holds
    // the second coordinate at 0.5 and the first is re-solved for the first residual:
    // d0 = 0.3 - 0.5 = -0.2, where shrinking the whole step would give (-0.425, 0.5).
    let j = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
    let (d, capped) = step(
        &j,
        &[-0.3, -2.0],
        &[None, None],
        DAMPING_MIN,
        &[STEP_CAP; 2],
    );
    assert!(capped);
    assert_eq!(d[1], STEP_CAP);
    assert!((d[0] + 0.2).abs() < 1e-6, "{d:?}");
}

#[test]
fn a_coordinate_held_short_of_its_step_leaves_the_others_re_solved() {
    // r + J d = 0 with J = [[1, 1], [0, 1]], r = (-0.3, -0.1): d = (0.2, 0.1). With the
    // second coordinate held to 0.05 (its bound), the first makes up the rest of the
    // first residual: min (d0 + 0.05 - 0.3)^2 gives d0 = 0.25, not the free step's 0.2.
    let j = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
    let (free, _) = step(
        &j,
        &[-0.3, -0.1],
        &[None, None],
        DAMPING_MIN,
        &[STEP_CAP; 2],
    );
    assert!(
        (free[0] - 0.2).abs() < 1e-6 && (free[1] - 0.1).abs() < 1e-6,
        "{free:?}"
    );
    let (held, _) = step(
        &j,
        &[-0.3, -0.1],
        &[None, Some(0.05)],
        DAMPING_MIN,
        &[STEP_CAP; 2],
    );
    assert_eq!(held[1], 0.05);
    assert!((held[0] - 0.25).abs() < 1e-6, "{held:?}");
}

#[test]
fn the_predicted_reduction_is_that_of_the_linear_model() {
    // r = (1, 1), J = diag(1, 0): the step (-1, 5) zeroes the first residual and leaves the
    // second, so the squares fall from 2 to 1; a zero Jacobian predicts nothing.
    let j = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
    assert!((predicted_reduction(&j, &[1.0, 1.0], &[-1.0, 5.0]) - 1.0).abs() < 1e-15);
    let zero = DMatrix::zeros(2, 2);
    assert_eq!(predicted_reduction(&zero, &[1.0, 1.0], &[-1.0, 5.0]), 0.0);
}
