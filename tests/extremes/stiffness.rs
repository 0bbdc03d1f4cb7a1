//! Stiffness contrasts: a column of four balls of two alternating materials settles under
//! gravity on a floor. At rest every contact carries the weight above it (static balance) and
//! its overlap is that weight over the series stiffness k_a k_b / (k_a + k_b) (PFC's linear
//! law). Ball-ball contrasts 1e-3 to 1e3 and ball-wall contrasts 1e-3 to 1e3 all settle to it.

use triax::dem::material::series;
use triax::dem::{Linear, Material, Params, Vec3, Wall, WallShape, World};

const R: f64 = 0.001;
const KN: f64 = 1e6;
const G: f64 = 9.81;
const BALLS: usize = 4;

/// The column (balls touching, bottom one on the floor), materials A and B alternating from
/// the bottom, `kn_b = contrast * KN`, the floor's stiffness `wall_kn`.
fn column(contrast: f64, wall_kn: f64) -> World<Linear> {
    let a = Material::linear("a", 2650.0, KN, KN, 0.5);
    let b = Material::linear("b", 2650.0, contrast * KN, contrast * KN, 0.5);
    let floor = Material::linear("floor", 1.0, wall_kn, wall_kn, 0.5).surface();
    let params = Params {
        gravity: Vec3::new(0.0, 0.0, -G),
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![a, b], params).unwrap();
    for q in 0..BALLS {
        let z = R + 2.0 * R * q as f64;
        w.add_particle(Vec3::new(0.0, 0.0, z), R, q % 2).unwrap();
    }
    let plane = WallShape::Plane {
        point: Vec3::zeros(),
        normal: Vec3::z(),
    };
    w.add_wall(Wall::new("floor", plane, floor));
    w
}

/// Steps until the largest unbalanced force is below 1e-7 of a ball's weight (rounding of
/// the positions, ulp 2e-19 m times k = 1e6 N/m, leaves a few 1e-9); returns the steps taken
/// (fails after `limit`).
fn settle(w: &mut World<Linear>, limit: u64) -> u64 {
    let weight = w.particles.mass[0] * G;
    while w.step_count < limit {
        w.run(500).unwrap();
        super::assert_state_finite(w);
        let worst = w
            .particles
            .force
            .iter()
            .map(|f| f.norm())
            .fold(0.0, f64::max);
        if worst < 1e-7 * weight {
            return w.step_count;
        }
    }
    panic!("not settled in {limit} steps");
}

/// Checks the settled column against the closed forms; `floor_kn` is the floor's stiffness.
fn check_closed_forms(w: &World<Linear>, floor_kn: f64, what: &str) {
    let p = &w.particles;
    let kn = |q: usize| w.materials[p.material[q] as usize].kn;
    let weight_above = |q: usize| (q..BALLS).map(|k| p.mass[k] * G).sum::<f64>();
    // The floor carries the whole column (the ball forces on the wall point down).
    let total = weight_above(0);
    let floor_force = -w.walls()[0].force.z;
    assert!(
        (floor_force / total - 1.0).abs() < 1e-6,
        "{what}: floor {floor_force} N vs {total} N"
    );
    // Overlaps from the positions; the residual force (1e-7 of a weight) bounds the error of
    // each by 1e-7 weight / k, a tenth of the 1e-6 relative tolerance used.
    let floor_overlap = R - p.pos[0].z;
    let want = total / series(kn(0), floor_kn);
    assert!(
        (floor_overlap / want - 1.0).abs() < 1e-6,
        "{what}: floor overlap {floor_overlap:e} vs {want:e}"
    );
    for q in 1..BALLS {
        let overlap = 2.0 * R - (p.pos[q].z - p.pos[q - 1].z);
        let want = weight_above(q) / series(kn(q - 1), kn(q));
        assert!(
            (overlap / want - 1.0).abs() < 1e-6,
            "{what}: contact {q}: {overlap:e} vs {want:e}"
        );
    }
}

#[test]
fn two_materials_from_1e_minus_3_to_1e3_settle_to_the_series_spring_overlaps() {
    for contrast in [1e-3, 1e-1, 1.0, 1e1, 1e3] {
        let mut w = column(contrast, KN);
        let steps = settle(&mut w, 400_000);
        check_closed_forms(&w, KN, &format!("kn_b/kn_a = {contrast}"));
        eprintln!(
            "kn_b/kn_a = {contrast:e}: settled in {steps} steps, dt {:e} s",
            w.timestep()
        );
    }
}

#[test]
fn ball_wall_contrast_from_1e_minus_3_to_1e3_settles_to_the_series_spring_overlap() {
    for contrast in [1e-3, 1.0, 1e3] {
        let mut w = column(1.0, contrast * KN);
        let steps = settle(&mut w, 400_000);
        check_closed_forms(&w, contrast * KN, &format!("kn_wall/kn_ball = {contrast}"));
        eprintln!("kn_wall/kn_ball = {contrast:e}: settled in {steps} steps");
    }
}
