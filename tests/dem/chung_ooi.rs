//! Chung & Ooi (2011) benchmarks (reference 4.1-4.3): Hertz normal impacts (tests 1-2)
//! against the closed forms of Hertz theory, restitution with the linear spring-dashpot
//! (test 3), and oblique impacts in the gross-sliding regime (tests 4-8) against rigid-body
//! impulse theory; Hertz-Mindlin oblique impacts from sticking to sliding (test 9) against the
//! contact equations integrated apart from the engine.

use triax::dem::{
    HertzMindlin, Linear, Material, Params, Surface, TimestepMode, Vec3, Wall, WallShape, World,
};

fn undamped(dt: f64) -> Params {
    Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt },
        ..Params::default()
    }
}

/// Hertz: maximum overlap (m), force (N) and contact time (s) for effective modulus (Pa),
/// radius (m), mass (kg) and approach speed (m/s) (reference 4.2).
fn hertz_closed_form(e_star: f64, r_star: f64, m_star: f64, v: f64) -> (f64, f64, f64) {
    let delta = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let force = 4.0 / 3.0 * e_star * r_star.sqrt() * delta.powf(1.5);
    let time = 2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2);
    (delta, force, time)
}

/// What one impact produced.
struct Impact {
    /// Largest overlap in m.
    overlap: f64,
    /// Largest elastic normal force in N.
    force: f64,
    /// Contact duration in s.
    duration: f64,
    /// Impulse of the compressive part of the total normal force (spring + dashpot) in N s.
    compressive_impulse: f64,
}

/// Runs a world with a single contact (ball-ball or ball-wall, no other loads) until it has
/// opened again.
fn record_impact<L: triax::dem::ContactLaw>(world: &mut World<L>, max_steps: u64) -> Impact {
    let (mut u_max, mut f_max, mut steps_in_contact) = (0.0_f64, 0.0_f64, 0u64);
    let mut j_plus = 0.0;
    let mut started = false;
    for _ in 0..max_steps {
        world.step().unwrap();
        let ball = world.contacts.states.iter().find(|c| c.overlap > 0.0);
        let wall = world.wall_contacts.states.iter().find(|c| c.overlap > 0.0);
        // Total normal force from the ball's unbalanced force (the contact is its only load),
        // and the contact's elastic normal force.
        let (normal_total, elastic) = match (ball, wall) {
            (Some(c), _) => (
                world.particles.force[c.j as usize].dot(&c.normal),
                world.contact_normal_force(c),
            ),
            (None, Some(c)) => (
                -world.particles.force[c.i as usize].dot(&c.normal),
                world.wall_contact_normal_force(c),
            ),
            _ => (0.0, 0.0),
        };
        match ball.or(wall) {
            Some(c) => {
                started = true;
                j_plus += normal_total.max(0.0) * world.timestep();
                steps_in_contact += 1;
                u_max = u_max.max(c.overlap);
                f_max = f_max.max(elastic);
            }
            None if started => break,
            None => {}
        }
    }
    Impact {
        overlap: u_max,
        force: f_max,
        duration: steps_in_contact as f64 * world.timestep(),
        compressive_impulse: j_plus,
    }
}

fn hertz_material(name: &str, e: f64, nu: f64, rho: f64) -> Material {
    Material::hertz(name, rho, e / (2.0 * (1.0 + nu)), nu, 0.35)
}

#[test]
fn test1_hertz_sphere_sphere_normal_impact() {
    // Glass and limestone, R = 10 mm, +-10 m/s. Tolerance 0.5 % (reference 4.2): at
    // dt = t_c/2000 the timing error is one step (0.05 %).
    for (e, nu, rho) in [(48e9, 0.20, 2800.0), (20e9, 0.25, 2500.0)] {
        let r: f64 = 0.01;
        let mat = hertz_material("m", e, nu, rho);
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let (delta, force, time) = hertz_closed_form(e_star, r / 2.0, m / 2.0, 20.0);
        let mut w: World<HertzMindlin> = World::new(vec![mat], undamped(time / 2000.0)).unwrap();
        let a = w
            .add_particle(Vec3::new(-r - 1e-7, 0.0, 0.0), r, 0)
            .unwrap();
        let b = w.add_particle(Vec3::new(r + 1e-7, 0.0, 0.0), r, 0).unwrap();
        w.particles.vel[a] = Vec3::new(10.0, 0.0, 0.0);
        w.particles.vel[b] = Vec3::new(-10.0, 0.0, 0.0);
        let Impact {
            overlap: u,
            force: f,
            duration: t,
            ..
        } = record_impact(&mut w, 10_000);
        for (got, want, what) in [
            (u, delta, "overlap"),
            (f, force, "force"),
            (t, time, "time"),
        ] {
            let err = (got / want - 1.0).abs();
            println!("test 1 E={e:e}: {what} rel. error {err:.2e}");
            assert!(
                err < 0.005,
                "test 1 E={e:e}: {what} {got:e} vs Hertz {want:e} ({err:e})"
            );
        }
        // Elastic: the spheres leave with their approach speed.
        let v_out = w.particles.vel[b].x - w.particles.vel[a].x;
        assert!((v_out / 20.0 - 1.0).abs() < 1e-3, "rebound {v_out}");
    }
}

#[test]
fn test2_and_3_hertz_sphere_rigid_wall_normal_impact() {
    // Al alloy and Mg alloy, R = 0.1 m, 0.2 m/s onto a rigid plane: R* = R, E* = E/(1-nu^2);
    // and the elastic limit (e = 1) of test 3: Al oxide and cast iron, R = 2.5 mm, 3.9 m/s.
    for (e, nu, rho, r, v) in [
        (70e9, 0.30, 2699.0, 0.1, 0.2),
        (40e9, 0.35, 1800.0, 0.1, 0.2),
        (380e9, 0.23, 4000.0, 0.0025, 3.9),
        (100e9, 0.25, 7000.0, 0.0025, 3.9),
    ] {
        let r: f64 = r;
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let (delta, force, time) = hertz_closed_form(e / (1.0 - nu * nu), r, m, v);
        let mut w: World<HertzMindlin> = World::new(
            vec![hertz_material("m", e, nu, rho)],
            undamped(time / 2000.0),
        )
        .unwrap();
        let rigid = Surface {
            kn: 0.0,
            ks: 0.0,
            friction: 0.35,
            shear_modulus: None,
            poisson: None,
            normal_damping: 0.0,
        };
        w.add_wall(Wall::new(
            "floor",
            WallShape::Plane {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
            rigid,
        ));
        let b = w.add_particle(Vec3::new(0.0, 0.0, r + 1e-8), r, 0).unwrap();
        w.particles.vel[b] = Vec3::new(0.0, 0.0, -v);
        let Impact {
            overlap: u,
            force: f,
            duration: t,
            ..
        } = record_impact(&mut w, 10_000);
        for (got, want, what) in [
            (u, delta, "overlap"),
            (f, force, "force"),
            (t, time, "time"),
        ] {
            let err = (got / want - 1.0).abs();
            println!("test 2 E={e:e}: {what} rel. error {err:.2e}");
            assert!(
                err < 0.005,
                "test 2 E={e:e}: {what} {got:e} vs Hertz {want:e} ({err:e})"
            );
        }
    }
}

/// Linear spring-dashpot: the damping ratio giving restitution `e` (reference 4.1 test 3).
fn zeta_for(e: f64) -> f64 {
    -e.ln() / (std::f64::consts::PI.powi(2) + e.ln().powi(2)).sqrt()
}

fn linear_ball(rho: f64, kn: f64, ks: f64, mu: f64, e: f64) -> Material {
    Material {
        normal_damping: zeta_for(e),
        ..Material::linear("ball", rho, kn, ks, mu)
    }
}

fn stiff_wall(mu: f64) -> Surface {
    // 1e6 times the ball stiffness: the series stiffness is the ball's to 1e-6.
    Surface {
        kn: 1e14,
        ks: 1e14,
        friction: mu,
        shear_modulus: None,
        poisson: None,
        normal_damping: 0.0,
    }
}

/// A ball of radius `r` just above a stiff floor with velocity `v` and spin `w`; runs the
/// impact and returns the world and the impact record.
fn wall_impact(mat: Material, r: f64, v: Vec3, spin: Vec3) -> (World<Linear>, Impact) {
    let kn = mat.kn;
    let mu = mat.friction;
    let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let t_c = std::f64::consts::PI * (m / kn).sqrt();
    let mut w: World<Linear> = World::new(vec![mat], undamped(t_c / 2000.0)).unwrap();
    w.add_wall(Wall::new(
        "floor",
        WallShape::Plane {
            point: Vec3::zeros(),
            normal: Vec3::z(),
        },
        stiff_wall(mu),
    ));
    let b = w
        .add_particle(Vec3::new(0.0, 0.0, r + 1e-12), r, 0)
        .unwrap();
    w.particles.vel[b] = v;
    w.particles.spin[b] = spin;
    let impact = record_impact(&mut w, 20_000);
    (w, impact)
}

#[test]
fn test3_restitution_of_linear_spring_dashpot() {
    // Al oxide, R = 2.5 mm, 3.9 m/s. The dashpot ratio from e must give back e; Chung & Ooi
    // ask for 1 %; the residual error here is the O(dt) lag of the dashpot velocity.
    for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.98] {
        let (w, _) = wall_impact(
            linear_ball(4000.0, 1e8, 1e8, 0.0, e),
            0.0025,
            Vec3::new(0.0, 0.0, -3.9),
            Vec3::zeros(),
        );
        let got = w.particles.vel[0].z / 3.9;
        println!("test 3 e={e}: rel. error {:.2e}", (got / e - 1.0).abs());
        assert!(
            (got / e - 1.0).abs() < 0.01,
            "restitution {got} for input {e}"
        );
    }
}

/// A rigid sphere before impact (a wall: infinite mass).
struct Body {
    v: Vec3,
    w: Vec3,
    r: f64,
    m: f64,
}

/// Rigid-body impulse theory for two spheres in gross sliding (reference 4.3): returns the
/// velocity and spin changes of A and B for normal restitution `e` and a friction impulse of
/// `mu` times the compressive normal impulse (`compressive_ratio` times the total one: 1
/// without a dashpot, slightly above 1 with one, whose force turns tensile just before
/// separation and carries no friction then), or None if slip would stop during the impact.
fn sliding_impulse(
    a: &Body,
    b: &Body,
    n: Vec3,
    e: f64,
    mu: f64,
    compressive_ratio: f64,
) -> Option<(Vec3, Vec3, Vec3, Vec3)> {
    let inv = |x: &Body| if x.m.is_finite() { 1.0 / x.m } else { 0.0 };
    let inv_i = |x: &Body| {
        if x.m.is_finite() {
            1.0 / (0.4 * x.m * x.r * x.r)
        } else {
            0.0
        }
    };
    let rel = (b.v + b.w.cross(&(-n * b.r))) - (a.v + a.w.cross(&(n * a.r)));
    let vn = rel.dot(&n);
    let vt = rel - n * vn;
    let t = vt.normalize();
    let m_star = 1.0 / (inv(a) + inv(b));
    let jn = -(1.0 + e) * m_star * vn;
    let p = n * jn - t * (mu * jn * compressive_ratio);
    let dvb = p * inv(b);
    let dva = -p * inv(a);
    let dwb = (-n * b.r).cross(&p) * inv_i(b);
    let dwa = (n * a.r).cross(&(-p)) * inv_i(a);
    let rel_after =
        (b.v + dvb + (b.w + dwb).cross(&(-n * b.r))) - (a.v + dva + (a.w + dwa).cross(&(n * a.r)));
    let vt_after = rel_after - n * rel_after.dot(&n);
    (vt_after.dot(&t) > 0.0).then_some((dva, dwa, dvb, dwb))
}

/// Checks the ball's tangential velocity and spin changes against gross-sliding theory
/// within 1 % of their size (the required bound; the measured normal restitution is used).
fn check_sliding(
    label: &str,
    before: (&Body, &Body),
    after: (Vec3, Vec3, Vec3, Vec3),
    n: Vec3,
    mu: f64,
    impact: &Impact,
) {
    let (a, b) = before;
    let rel_n_before = (b.v - a.v).dot(&n);
    let rel_n_after = (b.v + after.2 - a.v - after.0).dot(&n);
    let e = -rel_n_after / rel_n_before;
    let m_star = 1.0 / (1.0 / a.m + if b.m.is_finite() { 1.0 / b.m } else { 0.0 });
    let ratio = impact.compressive_impulse / ((1.0 + e) * m_star * -rel_n_before);
    assert!(
        (1.0..1.1).contains(&ratio),
        "{label}: compressive/total normal impulse {ratio}"
    );
    let (dva, dwa, dvb, dwb) = sliding_impulse(a, b, n, e, mu, ratio)
        .unwrap_or_else(|| panic!("{label}: not gross sliding"));
    for (got, want, what) in [
        (after.0, dva, "dv A"),
        (after.1, dwa, "dw A"),
        (after.2, dvb, "dv B"),
        (after.3, dwb, "dw B"),
    ] {
        let scale = want.norm();
        if scale == 0.0 {
            continue;
        }
        let got_t = got - n * got.dot(&n);
        let want_t = want - n * want.dot(&n);
        if want_t.norm() < 1e-12 * scale {
            continue;
        }
        let err = (got_t - want_t).norm() / want_t.norm();
        println!("{label}: {what} rel. error {err:.2e}");
        assert!(
            err < 0.01,
            "{label}: {what} {got_t:?} vs rigid-body {want_t:?} ({err:e})"
        );
    }
}

#[test]
fn test4_and_5_oblique_impacts_in_gross_sliding() {
    // Test 4: Al oxide, R = 2.5 mm, |v| = 3.9 m/s, mu = 0.092, e = 0.98; theta* = 32.5 deg.
    // Test 5: R = 10 um, v_n = 5 m/s, normalised incident slip Psi1 = v_t/(mu v_n) above
    // 3.5 (1 + e) = 6.93.
    let mu = 0.092;
    let mut cases = Vec::new();
    for deg in [40.0_f64, 55.0, 70.0, 85.0] {
        let th = deg.to_radians();
        cases.push((
            format!("test 4 {deg} deg"),
            0.0025,
            Vec3::new(3.9 * th.sin(), 0.0, -3.9 * th.cos()),
        ));
    }
    for psi in [8.0, 12.0, 20.0] {
        cases.push((
            format!("test 5 Psi1 {psi}"),
            1e-5,
            Vec3::new(psi * mu * 5.0, 0.0, -5.0),
        ));
    }
    for (label, r, v) in cases {
        let mat = linear_ball(4000.0, 1e8 * r / 0.0025, 0.8e8 * r / 0.0025, mu, 0.98);
        let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let (w, impact) = wall_impact(mat, r, v, Vec3::zeros());
        let ball = Body {
            v,
            w: Vec3::zeros(),
            r,
            m,
        };
        let wall = Body {
            v: Vec3::zeros(),
            w: Vec3::zeros(),
            r: 0.0,
            m: f64::INFINITY,
        };
        let after = (
            w.particles.vel[0] - v,
            w.particles.spin[0],
            Vec3::zeros(),
            Vec3::zeros(),
        );
        check_sliding(&label, (&ball, &wall), after, -Vec3::z(), mu, &impact);
    }
}

#[test]
fn test6_spinning_sphere_on_wall_in_gross_sliding() {
    // Al alloy sphere R = 0.1 m, v_n = 0.2 m/s, mu = 0.4, e = 0.5, spinning backwards.
    let (r, mu): (f64, f64) = (0.1, 0.4);
    for spin in [-10.0, -20.0, 15.0] {
        let mat = linear_ball(2700.0, 1e8, 0.8e8, mu, 0.5);
        let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let v = Vec3::new(0.1, 0.0, -0.2);
        let w0 = Vec3::new(0.0, spin, 0.0);
        let (w, impact) = wall_impact(mat, r, v, w0);
        let ball = Body { v, w: w0, r, m };
        let wall = Body {
            v: Vec3::zeros(),
            w: Vec3::zeros(),
            r: 0.0,
            m: f64::INFINITY,
        };
        let after = (
            w.particles.vel[0] - v,
            w.particles.spin[0] - w0,
            Vec3::zeros(),
            Vec3::zeros(),
        );
        check_sliding(
            &format!("test 6 spin {spin}"),
            (&ball, &wall),
            after,
            -Vec3::z(),
            mu,
            &impact,
        );
    }
}

/// Two spheres A (left, spinning) and B approaching along x; returns the changes.
///
/// The dashpot makes the normal force jump to c v_n at first touch while the shear spring
/// starts from zero, so slip begins only after a short stick phase whose friction deficit is
/// about 1 % with ks = 0.8 kn here. As in Chung & Ooi's test 8 case A ("stiff tangential"),
/// the tangential spring is made 10 times stiffer than the normal one, which cuts the stick
/// phase, and the deficit, by more than ten.
fn sphere_pair_impact(ra: f64, rb: f64, rho_a: f64, rho_b: f64, spin_a: f64, mu: f64) {
    let kn = 2e8;
    let mut ma = linear_ball(rho_a, kn, 10.0 * kn, mu, 0.5);
    ma.name = "a".into();
    let mut mb = linear_ball(rho_b, kn, 10.0 * kn, mu, 0.5);
    mb.name = "b".into();
    let mass = |rho: f64, r: f64| rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let (m_a, m_b) = (mass(rho_a, ra), mass(rho_b, rb));
    let m_star = m_a * m_b / (m_a + m_b);
    let t_c = std::f64::consts::PI * (m_star / (kn / 2.0)).sqrt();
    let mut w: World<Linear> = World::new(vec![ma, mb], undamped(t_c / 2000.0)).unwrap();
    w.add_particle(Vec3::new(-ra - 1e-9, 0.0, 0.0), ra, 0)
        .unwrap();
    w.add_particle(Vec3::new(rb + 1e-9, 0.0, 0.0), rb, 1)
        .unwrap();
    let (va, vb) = (Vec3::new(0.2, 0.0, 0.0), Vec3::new(-0.2, 0.0, 0.0));
    let wa = Vec3::new(0.0, 0.0, spin_a);
    w.particles.vel[0] = va;
    w.particles.vel[1] = vb;
    w.particles.spin[0] = wa;
    let impact = record_impact(&mut w, 20_000);
    let p = &w.particles;
    let before = (
        Body {
            v: va,
            w: wa,
            r: ra,
            m: m_a,
        },
        Body {
            v: vb,
            w: Vec3::zeros(),
            r: rb,
            m: m_b,
        },
    );
    let after = (p.vel[0] - va, p.spin[0] - wa, p.vel[1] - vb, p.spin[1]);
    check_sliding(
        &format!("pair R {ra}/{rb} spin {spin_a}"),
        (&before.0, &before.1),
        after,
        Vec3::x(),
        mu,
        &impact,
    );
}

#[test]
fn test7_identical_spheres_with_spin_in_gross_sliding() {
    // Copper, R = 0.1 m, v_n = 0.2 m/s each, mu = 0.4, e = 0.5.
    for spin in [10.0, 20.0, -30.0] {
        sphere_pair_impact(0.1, 0.1, 8900.0, 8900.0, spin, 0.4);
    }
}

#[test]
fn test8_different_spheres_with_spin_in_gross_sliding() {
    // Al alloy R = 0.1 m against a nylon sphere R = 0.5 m with density x1000 (nearly fixed).
    for spin in [10.0, 22.0] {
        sphere_pair_impact(0.1, 0.5, 2700.0, 1000.0 * 1000.0, spin, 0.4);
    }
}

/// The slip velocity of the contact point after a solid sphere (mass `m`, radius `r`)
/// strikes a rigid wall at normal speed `v_n` with tangential slip `v_s0`, under
/// Hertz-Mindlin contact (normal 4/3 E* sqrt(R) U^1.5, incremental tangent stiffness
/// 8 G* sqrt(R U), Coulomb cap mu F_n): the contact equations integrated here, apart from
/// the engine, with 200 000 steps per contact time. The tangential effective mass of a solid
/// sphere is 2m/7 (the slip changes by F_t (1/m + r^2/I)).
fn mindlin_reference(pair: (f64, f64, f64), r: f64, m: f64, v_n: f64, v_s0: f64) -> f64 {
    let (e_star, g_star, mu) = pair;
    let dt = hertz_closed_form(e_star, r, m, v_n).2 / 2e5;
    let m_t = 2.0 * m / 7.0;
    let (mut u, mut w, mut v_s, mut f_t) = (0.0_f64, v_n, v_s0, 0.0_f64);
    loop {
        let f_n = 4.0 / 3.0 * e_star * r.sqrt() * u.max(0.0).powf(1.5);
        w -= f_n / m * dt;
        u += w * dt;
        if u <= 0.0 && w < 0.0 {
            return v_s;
        }
        f_t -= 8.0 * g_star * (r * u.max(0.0)).sqrt() * v_s * dt;
        let f_n = 4.0 / 3.0 * e_star * r.sqrt() * u.max(0.0).powf(1.5);
        f_t = f_t.clamp(-mu * f_n, mu * f_n);
        v_s += f_t / m_t * dt;
    }
}

#[test]
fn test9_hertz_mindlin_oblique_impacts_from_sticking_to_gross_sliding() {
    // Al alloy sphere (E 70 GPa, nu 0.3), R = 0.1 m, v_n = 0.2 m/s on a rigid wall, mu 0.3;
    // incidence from tan(theta) = 0.05 (the contact sticks, the slip reverses) to 3 (gross
    // sliding). The engine's Hertz-Mindlin shear law must give the contact equations'
    // rebound slip, to 1 % of the incident slip.
    let (e, nu, rho, r, v_n, mu): (f64, f64, f64, f64, f64, f64) =
        (70e9, 0.3, 2699.0, 0.1, 0.2, 0.3);
    let g = e / (2.0 * (1.0 + nu));
    let (e_star, g_star) = (e / (1.0 - nu * nu), g / (2.0 - nu));
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let t_c = hertz_closed_form(e_star, r, m, v_n).2;
    let mut reversed = 0;
    for ratio in [0.05, 0.2, 0.5, 1.0, 3.0] {
        let v_t = ratio * v_n;
        let mut w: World<HertzMindlin> = World::new(
            vec![Material::hertz("al", rho, g, nu, mu)],
            undamped(t_c / 2000.0),
        )
        .unwrap();
        w.add_wall(Wall::new(
            "floor",
            WallShape::Plane {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
            Surface {
                kn: 0.0,
                ks: 0.0,
                friction: mu,
                shear_modulus: None,
                poisson: None,
                normal_damping: 0.0,
            },
        ));
        let b = w.add_particle(Vec3::new(0.0, 0.0, r + 1e-8), r, 0).unwrap();
        w.particles.vel[b] = Vec3::new(v_t, 0.0, -v_n);
        record_impact(&mut w, 20_000);
        let slip = w.particles.vel[b].x - r * w.particles.spin[b].y;
        let want = mindlin_reference((e_star, g_star, mu), r, m, v_n, v_t);
        let err = (slip - want).abs() / v_t;
        println!("test 9 tan(theta) {ratio}: slip after {slip:.5e} vs {want:.5e} ({err:.2e})");
        assert!(err < 0.01, "tan(theta) {ratio}: {slip:e} vs {want:e}");
        reversed += usize::from(want < 0.0);
    }
    // Both regimes are covered: a slip thrown back by the tangential spring while the
    // contact sticks (reversed, Maw et al. 1976) and gross sliding (sign kept).
    assert!((1..5).contains(&reversed), "{reversed} of 5 reversed");
}
