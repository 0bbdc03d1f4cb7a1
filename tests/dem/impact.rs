//! The impact quantities of a free scene's `summary.json` against closed forms: a Hertz
//! sphere-sphere impact (largest overlap and force, contact duration, restitution 1) and
//! linear springs (contact time pi sqrt(m*/k) ball-ball and ball-wall, the restitution and
//! duration of a normal dashpot).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use triax::progress::Silent;
use triax::scene::{SceneSummary, run_scene_file};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("triax-impact-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the scene `text` (written into a fresh folder `name`); the summary and its JSON.
fn run(name: &str, text: &str) -> (SceneSummary, serde_json::Value) {
    let dir = out_dir(name);
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("out");
    let summary = run_scene_file(&scene, &out, &Silent).unwrap();
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    (summary, serde_json::from_str(&json).unwrap())
}

fn close(got: f64, want: f64, tolerance: f64, what: &str) {
    assert!(
        (got / want - 1.0).abs() < tolerance,
        "{what}: {got:e} against {want:e}"
    );
}

fn ball_mass(density: f64, radius: f64) -> f64 {
    density * 4.0 / 3.0 * PI * radius.powi(3)
}

#[test]
fn the_hertz_impact_scene_gives_the_hertz_overlap_force_and_contact_time() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hertz_impact.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let scene: toml::Table = toml::from_str(&text).unwrap();
    let glass = &scene["materials"]["glass"];
    let (g, nu, rho) = (
        glass["shear_modulus"].as_float().unwrap(),
        glass["poisson"].as_float().unwrap(),
        glass["density"].as_float().unwrap(),
    );
    let balls = scene["particles"].as_array().unwrap();
    let r = balls[0]["radius"].as_float().unwrap();
    let speed = |k: usize| balls[k]["velocity"][0].as_float().unwrap();
    let v = speed(0) - speed(1);
    // Two identical spheres: 1/E* = 2 (1 - nu^2) / E, R* = R / 2, m* = m / 2.
    let e_star = 2.0 * g * (1.0 + nu) / (2.0 * (1.0 - nu * nu));
    let (r_star, m_star) = (r / 2.0, ball_mass(rho, r) / 2.0);
    let overlap = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let force = 4.0 / 3.0 * e_star * r_star.sqrt() * overlap.powf(1.5);
    let duration = 2.9432 * overlap / v;

    let (s, json) = run("hertz", &text);
    let i = &s.impact;
    // Every step is watched (t_c / dt = 2000): all within 0.2 %.
    close(i.max_overlap_m, overlap, 2e-3, "max overlap");
    close(i.max_contact_force_n, force, 2e-3, "max force");
    let first = i.first_contact.as_ref().unwrap();
    assert_eq!(
        (first.particles.as_slice(), &first.wall),
        (&[0, 1][..], &None)
    );
    close(
        first.contact_duration_s.unwrap(),
        duration,
        2e-3,
        "contact time",
    );
    close(first.impact_speed_m_s, v, 1e-3, "impact speed");
    close(
        first.restitution_coefficient.unwrap(),
        1.0,
        1e-3,
        "restitution",
    );
    for key in [
        "/max_overlap_m",
        "/max_contact_force_n",
        "/first_contact/contact_duration_s",
        "/first_contact/impact_speed_m_s",
        "/first_contact/rebound_speed_m_s",
        "/first_contact/restitution_coefficient",
    ] {
        assert!(json.pointer(key).is_some_and(|v| v.is_f64()), "{key}");
    }
}

/// Two linear balls (kn N/m, radius r m, density rho kg/m^3, normal dashpot ratio zeta) meeting
/// head-on at +-v/2, stepped at `dt` s for three contact times; or, with `wall_kn`, one ball
/// falling at v onto a plane of that stiffness.
#[derive(Clone, Copy)]
struct Linear {
    kn: f64,
    r: f64,
    rho: f64,
    v: f64,
    zeta: f64,
    wall_kn: Option<f64>,
}

impl Linear {
    /// m* and the series stiffness k of the contact.
    fn reduced(&self) -> (f64, f64) {
        let m = ball_mass(self.rho, self.r);
        match self.wall_kn {
            Some(kw) => (m, self.kn * kw / (self.kn + kw)),
            None => (m / 2.0, self.kn / 2.0),
        }
    }

    fn contact_time(&self) -> f64 {
        let (m, k) = self.reduced();
        PI * (m / k).sqrt() / (1.0 - self.zeta * self.zeta).sqrt()
    }

    fn scene(&self) -> String {
        let t_c = self.contact_time();
        let (r, v) = (self.r, self.v);
        let mut text = format!(
            "kind = \"free\"\n[run]\nduration = {}\ntimestep = {}\ndamping = 0.0\n\
             [materials.ball]\ndensity = {}\nkn = {}\nks = {}\nnormal_damping = {}\n",
            3.0 * t_c,
            t_c / 2000.0,
            self.rho,
            self.kn,
            self.kn,
            self.zeta
        );
        match self.wall_kn {
            Some(kw) => {
                text += &format!(
                    "[[particles]]\nposition = [0.0, 0.0, {}]\nradius = {r}\nmaterial = \"ball\"\nvelocity = [0.0, 0.0, {}]\n\
                 [[walls]]\nname = \"floor\"\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nkn = {kw}\nks = {kw}\n",
                    r * (1.0 + 1e-9),
                    -v
                )
            }
            None => {
                for side in [-1.0, 1.0] {
                    text += &format!(
                        "[[particles]]\nposition = [{}, 0.0, 0.0]\nradius = {r}\nmaterial = \"ball\"\nvelocity = [{}, 0.0, 0.0]\n",
                        side * r * (1.0 + 1e-9),
                        -side * v / 2.0
                    );
                }
            }
        }
        text
    }
}

#[test]
fn linear_contacts_last_pi_sqrt_m_over_k_and_a_dashpot_gives_its_restitution() {
    let elastic = Linear {
        kn: 1e6,
        r: 1e-3,
        rho: 2650.0,
        v: 0.5,
        zeta: 0.0,
        wall_kn: None,
    };
    let (s, _) = run("linear", &elastic.scene());
    let first = s.impact.first_contact.unwrap();
    close(
        first.contact_duration_s.unwrap(),
        elastic.contact_time(),
        2e-3,
        "ball-ball t_c",
    );
    let (m, k) = elastic.reduced();
    close(
        s.impact.max_overlap_m,
        elastic.v * (m / k).sqrt(),
        2e-3,
        "ball-ball overlap",
    );
    close(
        first.restitution_coefficient.unwrap(),
        1.0,
        1e-3,
        "elastic restitution",
    );

    let on_wall = Linear {
        wall_kn: Some(3e6),
        ..elastic
    };
    let (s, _) = run("wall", &on_wall.scene());
    let first = s.impact.first_contact.unwrap();
    assert_eq!(
        (first.particles, first.wall.as_deref()),
        (vec![0], Some("floor"))
    );
    close(
        first.contact_duration_s.unwrap(),
        on_wall.contact_time(),
        2e-3,
        "ball-wall t_c",
    );
    close(
        first.impact_speed_m_s,
        on_wall.v,
        1e-3,
        "ball-wall impact speed",
    );

    // Restitution 0.5: zeta = -ln e / sqrt(pi^2 + ln^2 e).
    let e: f64 = 0.5;
    let damped = Linear {
        zeta: -e.ln() / (PI * PI + e.ln().powi(2)).sqrt(),
        ..elastic
    };
    let (s, _) = run("dashpot", &damped.scene());
    let first = s.impact.first_contact.unwrap();
    close(
        first.restitution_coefficient.unwrap(),
        e,
        1e-2,
        "dashpot restitution",
    );
    close(
        first.contact_duration_s.unwrap(),
        damped.contact_time(),
        1e-2,
        "dashpot t_c",
    );
}
