//! Density scaling (PFC's inertial-mass scaling): scaling a ball's inertial mass and inertia by
//! s leaves statics alone (gravity acts on the true mass), stretches its dynamics by sqrt(s)
//! (a contact oscillation's period 2 pi sqrt(s m / K)) and the stable timestep with it; the
//! triaxial scene's `numerics.density_scale` scales exactly that and nothing else.

use super::wall_surface;
use std::f64::consts::PI;
use std::path::Path;
use triax::dem::{Linear, Material, Params, TimestepMode, Vec3, Wall, WallShape, World};
use triax::progress::Silent;
use triax::scene::triaxial::assemble::assemble;
use triax::scene::triaxial::genesis::generate;
use triax::scene::triaxial::{genesis_input, read_scene};

const R: f64 = 1e-3;
const G: f64 = 9.81;

/// One ball resting on the plane z = 0 under gravity, its inertial mass and inertia scaled
/// by `scale`, at the automatic timestep with `safety`.
fn ball_on_plane(scale: f64, damping: f64, safety: f64) -> World<Linear> {
    let prm = Params {
        gravity: Vec3::new(0.0, 0.0, -G),
        local_damping: damping,
        timestep: TimestepMode::Auto { safety },
        ..Params::default()
    };
    let mat = Material::linear("m", 2650.0, 1e5, 1e5, 0.5);
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    let q = w.add_particle(Vec3::new(0.0, 0.0, R), R, 0).unwrap();
    w.particles.inertial_mass[q] *= scale;
    w.particles.inertial_inertia[q] *= scale;
    w.add_wall(Wall::new(
        "floor",
        WallShape::Plane {
            point: Vec3::zeros(),
            normal: Vec3::z(),
        },
        wall_surface(1e5, 0.5),
    ));
    w
}

/// The overlap in m at rest (damped to equilibrium).
fn static_overlap(scale: f64) -> f64 {
    let mut w = ball_on_plane(scale, 0.7, 0.05);
    w.run(40_000).unwrap();
    assert!(
        w.particles.vel[0].norm() < 1e-12,
        "{:?}",
        w.particles.vel[0]
    );
    R - w.particles.pos[0].z
}

/// The period in s of the undamped vertical oscillation about the rest overlap `rest` (m),
/// from the upward zero crossings of the velocity over 20 periods; and the timestep.
fn oscillation_period(scale: f64, rest: f64) -> (f64, f64) {
    let mut w = ball_on_plane(scale, 0.0, 0.05);
    w.particles.pos[0].z = R - 1.3 * rest;
    let mut crossings = Vec::new();
    let (mut t, mut last) = (0.0, 0.0);
    while crossings.len() < 21 {
        w.step().unwrap();
        let (dt, v) = (w.timestep(), w.particles.vel[0].z);
        t += dt;
        if last < 0.0 && v >= 0.0 {
            crossings.push(t - dt * v / (v - last));
        }
        last = v;
        assert!(t < 1.0, "no oscillation");
    }
    let period = (crossings[20] - crossings[0]) / 20.0;
    (period, w.timestep())
}

#[test]
fn density_scaling_stretches_dynamics_by_sqrt_s_and_leaves_statics_alone() {
    let rest = static_overlap(1.0);
    let rest_scaled = static_overlap(4.0);
    assert!(
        ((rest_scaled - rest) / rest).abs() < 1e-9,
        "rest overlap {rest_scaled:e} with s = 4 against {rest:e}: gravity must act on the true mass"
    );
    // K = m g / rest, so the closed-form period is 2 pi sqrt(s rest / g).
    let (period, dt) = oscillation_period(1.0, rest);
    let (period_scaled, dt_scaled) = oscillation_period(4.0, rest);
    for (got, s) in [(period, 1.0), (period_scaled, 4.0)] {
        let want = 2.0 * PI * (s * rest / G).sqrt();
        // About 100 steps a period (safety 0.05): leapfrog's period error (omega dt)^2 / 24
        // is under 1e-4; the crossings are interpolated linearly, to about 1e-4 of a period.
        assert!(
            ((got - want) / want).abs() < 1e-3,
            "s = {s}: period {got:e} s against 2 pi sqrt(s m / K) = {want:e} s"
        );
    }
    assert!(
        ((dt_scaled / dt) - 2.0).abs() < 1e-12,
        "the stable timestep grew by {} for s = 4, not sqrt(4)",
        dt_scaled / dt
    );
}

#[test]
fn a_triaxial_scene_scales_the_inertial_masses_only() {
    let text = include_str!("../fixtures/study_tiny_scene.toml");
    let assembled = |scale: f64| {
        let scene = format!("{text}[numerics]\ndensity_scale = {scale}\n");
        let spec = read_scene(Path::new("tiny.toml"), &scene).unwrap();
        let packing = generate(&genesis_input(&spec), &Silent).unwrap().0;
        let mut a = assemble::<Linear>(&spec, &packing).unwrap();
        a.world.step().unwrap();
        a.world
    };
    let (plain, scaled) = (assembled(1.0), assembled(9.0));
    let (p, s) = (&plain.particles, &scaled.particles);
    assert!(p.len() > 200 && p.len() == s.len());
    for q in 0..p.len() {
        assert_eq!(s.mass[q], p.mass[q]);
        assert_eq!(s.inertia[q], p.inertia[q]);
        assert!((s.inertial_mass[q] / p.inertial_mass[q] - 9.0).abs() < 1e-12);
        assert!((s.inertial_inertia[q] / p.inertial_inertia[q] - 9.0).abs() < 1e-12);
    }
    let ratio = scaled.timestep() / plain.timestep();
    assert!(
        (ratio - 3.0).abs() < 1e-12,
        "timestep ratio {ratio} for s = 9"
    );
}
