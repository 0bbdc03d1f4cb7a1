//! Friction from 0 to 10: a ball with locked spin on a plane inclined at 30 degrees (a
//! sliding block). Below tan 30 = 0.577 it slides with the closed-form acceleration
//! g (sin t - mu cos t); from mu = 2 up it sticks: undamped, the shear spring oscillates
//! between no load and about twice the static load (2.09 times with the leapfrog at the
//! automatic step, so mu >= 2.09 tan t = 1.21 never slips), and the ball never travels further
//! down the slope than that closed form, for mu = 2 as for mu = 10.

use triax::dem::material::series;
use triax::dem::{Linear, Material, Params, Vec3, Wall, WallShape, World, fix};

const R: f64 = 0.001;
const KN: f64 = 1e6;
const G: f64 = 9.81;
const TILT: f64 = std::f64::consts::PI / 6.0;

/// The ball resting at its static overlap on the incline (plane through the origin, normal
/// tilted about y), gravity along -z; returns the world and the unit vector down the slope.
fn incline(friction: f64) -> (World<Linear>, Vec3) {
    let mat = Material::linear("m", 2650.0, KN, KN, friction);
    let params = Params {
        gravity: Vec3::new(0.0, 0.0, -G),
        local_damping: 0.0,
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat.clone()], params).unwrap();
    let normal = Vec3::new(TILT.sin(), 0.0, TILT.cos());
    let down = Vec3::new(TILT.cos(), 0.0, -TILT.sin());
    let mass = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let overlap = mass * G * TILT.cos() / series(KN, KN);
    w.add_particle(normal * (R - overlap), R, 0).unwrap();
    w.particles.fixity[0] = fix::SPIN;
    let plane = WallShape::Plane {
        point: Vec3::zeros(),
        normal,
    };
    w.add_wall(Wall::new("incline", plane, mat.surface()));
    (w, down)
}

#[test]
fn below_tan_theta_the_ball_slides_with_the_closed_form_acceleration() {
    for mu in [0.0, 0.2] {
        let (mut w, down) = incline(mu);
        let x0 = w.particles.pos[0];
        w.run(20_000).unwrap();
        super::assert_state_finite(&w);
        let travelled = (w.particles.pos[0] - x0).dot(&down);
        let t = w.time;
        let want = 0.5 * G * (TILT.sin() - mu * TILT.cos()) * t * t;
        // The shear spring needs about a quarter period sqrt(m / k_s) (~50 steps of 20 000)
        // to reach the sliding force: a lag well under 1 % of the travel.
        assert!(
            (travelled / want - 1.0).abs() < 0.01,
            "mu {mu}: {travelled:e} m vs {want:e} m"
        );
    }
}

#[test]
fn from_mu_2_up_the_ball_sticks_even_at_mu_10() {
    for mu in [2.0, 10.0] {
        let (mut w, down) = incline(mu);
        let mass = w.particles.mass[0];
        let x0 = w.particles.pos[0];
        let ks = series(KN, KN);
        let static_travel = mass * G * TILT.sin() / ks;
        let mut furthest = 0.0_f64;
        for _ in 0..20_000 {
            w.step().unwrap();
            furthest = furthest.max((w.particles.pos[0] - x0).dot(&down));
        }
        super::assert_state_finite(&w);
        let slip = w.energy().slip;
        assert!(slip == 0.0, "mu {mu}: slipped ({slip:e} J)");
        // The leapfrog's discrete oscillator started at rest: x_n = d (1 - cos(W (n + 1/2)) /
        // cos(W / 2)) with sin(W / 2) = h / 2, h = omega dt, so it peaks at most at
        // d (1 + 1 / sqrt(1 - h^2 / 4)) (2.09 d at the automatic step, h = 0.8).
        let h = (ks / mass).sqrt() * w.timestep();
        let bound = static_travel * (1.0 + 1.0 / (1.0 - h * h / 4.0).sqrt());
        assert!(
            furthest <= bound * (1.0 + 1e-9),
            "mu {mu}: {furthest:e} m, bound {bound:e} m"
        );
        assert!(
            furthest >= 1.9 * static_travel,
            "mu {mu}: never loaded: {furthest:e} m"
        );
    }
}
