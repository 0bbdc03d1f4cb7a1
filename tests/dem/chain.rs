//! A pre-compressed 1-D chain of balls between two fixed ends (reference 4.6): standing
//! waves oscillate at the lattice dispersion omega(q) = 2 sqrt(K/m) sin(q d / 2) as modified
//! by central differences, sin(Omega dt/2) = omega dt/2; long waves travel at c = d sqrt(K/m);
//! central differences are stable below dt = 2/omega_max and blow up above it.

use triax::dem::{Linear, Material, Params, TimestepMode, Vec3, World, fix};

const R: f64 = 0.001;
const KN: f64 = 1e6; // ball stiffness; contact K = KN/2
const N: usize = 40; // free balls between the two fixed ends

fn chain(mode: usize, amplitude: f64, timestep: TimestepMode) -> (World<Linear>, f64, f64) {
    let mat = Material::linear("m", 2650.0, KN, KN, 0.5);
    let prm = Params {
        local_damping: 0.0,
        timestep,
        rotation: false,
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    let d = 2.0 * R - 1e-5; // pre-compression 1e-5 m keeps every contact closed
    for n in 0..N + 2 {
        let u = amplitude * (std::f64::consts::PI * (mode * n) as f64 / (N + 1) as f64).sin();
        w.add_particle(Vec3::new(n as f64 * d + u, 0.0, 0.0), R, 0)
            .unwrap();
    }
    for end in [0, N + 1] {
        w.particles.fixity[end] = fix::VELOCITY | fix::SPIN;
    }
    let m = w.particles.mass[0];
    (w, d, m)
}

fn mode_frequency(mode: usize, m: f64) -> f64 {
    let q_d = std::f64::consts::PI * mode as f64 / (N + 1) as f64;
    2.0 * (KN / 2.0 / m).sqrt() * (q_d / 2.0).sin()
}

/// Angular frequency measured from upward zero crossings of ball `probe`'s displacement.
fn measured_frequency(w: &mut World<Linear>, probe: usize, x0: f64, steps: u64) -> f64 {
    let dt = w.timestep();
    let mut last = w.particles.pos[probe].x - x0;
    let mut crossings = Vec::new();
    for _ in 0..steps {
        w.step().unwrap();
        let now = w.particles.pos[probe].x - x0;
        if last < 0.0 && now >= 0.0 {
            // Linear interpolation of the crossing time.
            crossings.push(w.time - dt * now / (now - last));
        }
        last = now;
    }
    let periods = (crossings.len() - 1) as f64;
    2.0 * std::f64::consts::PI * periods / (crossings[crossings.len() - 1] - crossings[0])
}

#[test]
fn standing_waves_follow_the_discrete_dispersion_and_long_waves_travel_at_d_sqrt_k_over_m() {
    for mode in [1, 7, 30] {
        let (probe_w, d, m) = chain(mode, 1e-8, TimestepMode::Fixed { dt: 1.0 });
        drop(probe_w);
        let t0 = (m / (KN / 2.0)).sqrt();
        let dt = 0.05 * t0;
        let (mut w, _, _) = chain(mode, 1e-8, TimestepMode::Fixed { dt });
        let omega = mode_frequency(mode, m);
        let steps = ((12.0 * 2.0 * std::f64::consts::PI / omega / dt) as u64).max(20_000);
        let probe = ((N + 1) / (2 * mode)).max(1);
        let x0 = probe as f64 * d;
        let got = measured_frequency(&mut w, probe, x0, steps);
        let leapfrog = 2.0 / dt * (omega * dt / 2.0).asin();
        // Crossing interpolation errs by O((Omega dt)^2) per crossing, averaged over ~12 periods.
        assert!(
            (got / leapfrog - 1.0).abs() < 1e-4,
            "mode {mode}: {got} vs leapfrog dispersion {leapfrog}"
        );
        // And against the continuous-time lattice: the central-difference error (omega dt)^2/24.
        assert!(
            (got / omega - 1.0).abs() < 1e-3,
            "mode {mode}: {got} vs lattice dispersion {omega}"
        );
        if mode == 1 {
            let q = std::f64::consts::PI / ((N + 1) as f64 * d);
            let c = d * (KN / 2.0 / m).sqrt();
            // Long wave: omega/q = c (1 - (q d)^2/24 + ...) = c to 1e-3 for q d = pi/41.
            assert!(
                (got / q / c - 1.0).abs() < 1e-3,
                "phase speed {} vs {c}",
                got / q
            );
        }
    }
}

#[test]
fn central_difference_is_stable_just_below_and_unstable_just_above_two_over_omega_max() {
    let (_, _, m) = chain(N, 1e-9, TimestepMode::Fixed { dt: 1.0 });
    let omega_max = mode_frequency(N, m);
    let limit = 2.0 / omega_max;
    // Stable: the amplitude of the highest mode stays bounded.
    let (mut w, d, _) = chain(N, 1e-9, TimestepMode::Unchecked { dt: 0.99 * limit });
    let mut peak = 0.0_f64;
    for _ in 0..20_000 {
        w.step().unwrap();
        for n in 1..=N {
            peak = peak.max((w.particles.pos[n].x - n as f64 * d).abs());
        }
    }
    assert!(peak < 1e-7, "stable step grew to {peak}");
    // Unstable: growth by orders of magnitude within a few hundred steps.
    let (mut w, d, _) = chain(N, 1e-9, TimestepMode::Unchecked { dt: 1.01 * limit });
    let mut grown = false;
    for _ in 0..2_000 {
        if w.step().is_err() {
            grown = true;
            break;
        }
        if (1..=N).any(|n| (w.particles.pos[n].x - n as f64 * d).abs() > 1e-5) {
            grown = true;
            break;
        }
    }
    assert!(grown, "a step 1 % above the limit did not blow up");
}

#[test]
fn the_network_timestep_of_the_chain_is_two_over_omega_max() {
    let (mut w, _, m) = chain(N, 0.0, TimestepMode::Network { safety: 1.0 });
    w.prepare().unwrap();
    let limit = 2.0 / mode_frequency(N, m);
    let got = w.timestep();
    // Power iteration approaches omega_max^2 from below, so the step from above; the top
    // modes of the chain crowd together (sin^2 of q d / 2 near pi/2): 60 iterations from a
    // random start leave about 0.2 % (and the per-ball estimate, sqrt(m / 2K), is 0.71 of it).
    assert!(
        got >= limit * (1.0 - 1e-12) && got < 1.005 * limit,
        "{got:e} s vs 2/omega_max {limit:e} s"
    );
    assert!((w.critical_timestep().0 / limit - 0.5f64.sqrt()).abs() < 2e-3);
}

#[test]
fn fixed_timestep_above_the_critical_estimate_is_refused() {
    let (_, _, m) = chain(1, 0.0, TimestepMode::Fixed { dt: 1.0 });
    // Interior balls have two contacts: critical = sqrt(m / (2K)) with K = KN/2.
    let critical = (m / KN).sqrt();
    let (mut w, _, _) = chain(
        1,
        0.0,
        TimestepMode::Fixed {
            dt: 1.05 * critical,
        },
    );
    let err = w.step().unwrap_err().to_string();
    assert!(
        err.contains("timestep") && err.contains("critical"),
        "{err}"
    );
    let (mut ok, _, _) = chain(
        1,
        0.0,
        TimestepMode::Fixed {
            dt: 0.95 * critical,
        },
    );
    ok.step().unwrap();
}

#[test]
fn non_finite_state_is_reported_with_step_and_particle() {
    let (mut w, _, _) = chain(1, 1e-8, TimestepMode::Fixed { dt: 1e-7 });
    w.run(3).unwrap();
    w.particles.vel[7] = Vec3::new(f64::NAN, 0.0, 0.0);
    let err = w.step().unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, triax::Error::Numerical { .. }), "{text}");
    // The NaN reached the neighbours through their contacts within the same step.
    assert!(
        text.contains("particles [6, 7, 8]") && text.contains("step 3"),
        "{text}"
    );
}
