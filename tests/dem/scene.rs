//! Free scenes end to end: the example scenes run and write consistent outputs; bad scene
//! files fail with errors that name the file, line and column or the parameter.

use std::path::{Path, PathBuf};
use triax::progress::Silent;
use triax::scene::run_scene_file;

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("triax-dem-scene-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

#[test]
fn bonded_chain_breaks_every_bond_in_tension_and_writes_outputs() {
    let out = out_dir("chain");
    let s = run_scene_file(&scene("bonded_chain.toml"), &out, &Silent).unwrap();
    assert_eq!(
        (
            s.particles,
            s.steps,
            s.tensile_cracks,
            s.shear_cracks,
            s.bonds_intact
        ),
        (5, 20_000, 4, 0, 0)
    );
    // Energy books close to rounding (the bonds' strain went to kinetic, damping and breaks).
    assert!(
        s.energy_balance_j.abs() < 1e-9 * (s.energy.damping + s.energy.bond_break),
        "{s:?}"
    );
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header = history.lines().next().unwrap();
    assert!(
        header.starts_with("step,time_s,contacts,bonds_intact,cracks,p0_x_m"),
        "{header}"
    );
    assert!(header.contains("p4_vx_m_s") && !header.contains("p2_x_m"));
    // Rows: the initial state plus every 200 steps.
    assert_eq!(history.lines().count(), 1 + 1 + 20_000 / 200);
    let cracks = std::fs::read_to_string(out.join("cracks.csv")).unwrap();
    assert_eq!(
        cracks
            .lines()
            .filter(|l| l.contains("Tensile,Parallel"))
            .count(),
        4
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["tensile_cracks"], 4);
}

#[test]
fn hertz_impact_scene_rebounds_elastically() {
    let out = out_dir("hertz");
    run_scene_file(&scene("hertz_impact.toml"), &out, &Silent).unwrap();
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = history.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let last: Vec<f64> = history
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // Elastic Hertz impact: the velocities are exchanged (to the 1e-3 of test 1).
    assert!(
        (last[col("p0_vx_m_s")] + 10.0).abs() < 1e-2,
        "{}",
        last[col("p0_vx_m_s")]
    );
    assert!((last[col("p1_vx_m_s")] - 10.0).abs() < 1e-2);
    let contacts = std::fs::read_to_string(out.join("contacts.csv")).unwrap();
    let f_max = contacts
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    // Sampled every 50 steps, the peak force is within a few per cent of Hertz's 10.70 kN.
    assert!((f_max / 10.70e3 - 1.0).abs() < 0.03, "{f_max}");
}

#[test]
fn settling_scene_loads_the_platens_and_the_cylinder() {
    let out = out_dir("settle");
    let s = run_scene_file(&scene("settle_in_cylinder.toml"), &out, &Silent).unwrap();
    let (bottom, top) = (&s.walls[0], &s.walls[1]);
    // Pressed by the top platen far beyond the balls' weight (under 1 mN): top and bottom
    // carry nearly the same load (slow, damped loading), the cylinder holds the sides.
    assert!(
        top.force_n[2] > 1.0 && -bottom.force_n[2] > 1.0,
        "{:?}",
        s.walls
    );
    assert!(
        (top.force_n[2] + bottom.force_n[2]).abs() < 0.1 * top.force_n[2],
        "{:?}",
        s.walls
    );
    assert!(s.walls[2].contacts > 0, "{:?}", s.walls);
    let supplied = s.energy.boundary_work.abs() + s.energy.external_work.abs();
    assert!(s.energy_balance_j.abs() < 1e-3 * supplied, "{s:?}");
}

/// Writes `text` as a scene (and optional packing) in a fresh directory; returns the error.
fn scene_error(name: &str, text: &str, packing: Option<&str>) -> String {
    let dir = out_dir(name);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    if let Some(p) = packing {
        std::fs::write(dir.join("pack.txt"), p).unwrap();
    }
    run_scene_file(&path, &dir.join("out"), &Silent)
        .unwrap_err()
        .to_string()
}

const HEAD: &str =
    "kind = \"free\"\n[run]\nsteps = 10\n[materials.m]\ndensity = 2650.0\nkn = 1e6\nks = 1e6\n";

#[test]
fn bad_scenes_fail_with_located_errors() {
    let e = scene_error("field", &format!("{HEAD}frictoin = 0.5\n"), None);
    assert!(
        e.contains("scene.toml:8:1") && e.contains("frictoin"),
        "{e}"
    );
    let e = scene_error(
        "material",
        &format!("{HEAD}[[particles]]\nposition = [0,0,0]\nradius = 0.001\nmaterial = \"x\"\n"),
        None,
    );
    assert!(
        e.contains("particles[0].material") && e.contains("unknown material `x`"),
        "{e}"
    );
    let e = scene_error(
        "radius",
        &format!("{HEAD}[[particles]]\nposition = [0,0,0]\nradius = -0.001\nmaterial = \"m\"\n"),
        None,
    );
    assert!(
        e.contains("particles[0].radius") && e.contains("positive"),
        "{e}"
    );
    let two = "[[particles]]\nposition = [0,0,0]\nradius = 0.001\nmaterial = \"m\"\n[[particles]]\nposition = [0.0015,0,0]\nradius = 0.001\nmaterial = \"m\"\n";
    let e = scene_error("overlap", &format!("{HEAD}{two}"), None);
    assert!(
        e.contains("overlap") && e.contains("particles 0 and 1"),
        "{e}"
    );
    let fixed = HEAD.replace("steps = 10\n", "steps = 10\ntimestep = 1.0\n");
    let e = scene_error(
        "dt",
        &format!("{fixed}[[particles]]\nposition = [0,0,0]\nradius = 0.001\nmaterial = \"m\"\n"),
        None,
    );
    assert!(e.contains("timestep") && e.contains("critical"), "{e}");
    let e = scene_error(
        "packing",
        &format!("{HEAD}[packing]\nfile = \"pack.txt\"\nmaterial = \"m\"\n"),
        Some("0 0 0 0.001\n0 0.1 zero 0.001\n"),
    );
    assert!(
        e.contains("pack.txt:2:7") && e.contains("`zero` is not a number"),
        "{e}"
    );
    let e = scene_error("kind", "kind = \"triangle\"\n", None);
    assert!(e.contains("unknown scene kind `triangle`"), "{e}");
    let e = scene_error(
        "wall",
        &format!(
            "{HEAD}[[particles]]\nposition = [0,0,0]\nradius = 0.001\nmaterial = \"m\"\n[[walls]]\ntype = \"plane\"\npoint = [0,0,0]\n"
        ),
        None,
    );
    assert!(e.contains("walls[0].normal"), "{e}");
    // A linear-law wall needs a stiffness, or balls would pass through it.
    let e = scene_error(
        "wall_kn",
        &format!(
            "{HEAD}[[particles]]\nposition = [0,0,0.002]\nradius = 0.001\nmaterial = \"m\"\n[[walls]]\ntype = \"plane\"\npoint = [0,0,0]\nnormal = [0,0,1]\n"
        ),
        None,
    );
    assert!(e.contains("walls[0].kn") && e.contains("positive"), "{e}");
    // A Hertz wall may be rigid (kn = 0) but not of negative stiffness.
    let hertz = "kind = \"free\"\nlaw = \"hertz\"\n[run]\nsteps = 10\n[materials.m]\ndensity = 2650.0\nshear_modulus = 1e9\npoisson = 0.2\n";
    let e = scene_error(
        "hertz_wall_kn",
        &format!(
            "{hertz}[[particles]]\nposition = [0,0,0.002]\nradius = 0.001\nmaterial = \"m\"\n[[walls]]\ntype = \"plane\"\npoint = [0,0,0]\nnormal = [0,0,1]\nkn = -1.0\n"
        ),
        None,
    );
    assert!(e.contains("walls[0].kn"), "{e}");
    // A bond between particles half a metre apart is refused, naming them.
    let e = scene_error(
        "far_bond",
        &format!(
            "{HEAD}[[particles]]\nposition = [0,0,0]\nradius = 0.001\nmaterial = \"m\"\n[[particles]]\nposition = [0.5,0,0]\nradius = 0.001\nmaterial = \"m\"\n[[bonds]]\ntype = \"contact\"\npairs = [[0, 1]]\nnormal_strength = 1.0\nshear_strength = 1.0\n"
        ),
        None,
    );
    assert!(
        e.contains("particles 0 and 1") && e.contains("apart"),
        "{e}"
    );
}
