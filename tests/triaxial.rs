//! The triaxial scene end to end: `curve.csv` is canonical (the lab importer reads it back and
//! the lab analysis finds the summary's peak in it), `simulate` dispatches on `kind`, packings
//! written by a run can be read back as the `specimen.packing` of another, and every example
//! scene resolves.

use std::path::{Path, PathBuf};
use triax::analysis::properties::{PropertyOptions, test_properties};
use triax::analysis::reduce::{ReduceOptions, reduce};
use triax::labdata::{ImportOptions, import_file};
use triax::record::Channel;
use triax::scene::{SceneOutcome, simulate};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("triax-triaxial-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// About 560 particles of Table 4.2 hydrostone in the 1 in x 2 in cylinder, 300 psi, servo.
pub(crate) const SMALL: &str = r#"
kind = "triaxial"
[specimen]
diameter = "1 in"
height = "2 in"
radius_min = "1500 um"
radius_max = "2250 um"
particles = 560
seed = 3
material = "hydrostone"
[materials.hydrostone]
kn = 2e7
kn_over_ks = 3.5
friction = 0.56
[materials.hydrostone.parallel_bond]
kn = 6.56e12
kn_over_ks = 3.5
radius_multiplier = 0.85
normal_strength = "40 MPa"
shear_strength = "40 MPa"
[loading]
confining = "300 psi"
strain_rate = 5.0
axial_strain_limit = 0.004
[output]
curve_every = 20
vtk_every = 400
"#;

fn run(dir: &Path, text: &str) -> triax::scene::triaxial::TriaxialSummary {
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    match simulate(&scene, &dir.join("out"), &Default::default()).unwrap() {
        SceneOutcome::Triaxial(s) => *s,
        SceneOutcome::Free(_) => panic!("a triaxial scene ran as free"),
    }
}

#[test]
fn curve_csv_is_read_back_by_the_lab_importer() {
    let dir = out_dir("curve");
    let summary = run(&dir, SMALL);
    let out = dir.join("out");
    let record = import_file(&out.join("curve.csv"), &ImportOptions::default()).unwrap();
    let q = record.channel(Channel::DeviatorStress).unwrap();
    let ea = record.channel(Channel::AxialStrain).unwrap();
    assert!(q.len() > 10);
    // The lab analysis of the file read back gives the summary's peak and moduli exactly:
    // the CSV holds every value with round-trip precision and both go through the same code.
    let curve = reduce(&record, &ReduceOptions::default()).unwrap();
    let props = test_properties(&curve, &PropertyOptions::default()).unwrap();
    assert_eq!(props.peak, summary.peak);
    assert_eq!(props.youngs_modulus, summary.youngs_modulus);
    assert_eq!(props.poisson_ratio, summary.poisson_ratio);
    // The peak is the largest deviator of the file, less the auto zero offset at the start of
    // loading (a small fraction of the peak).
    let q_max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!((q_max - summary.peak.deviator_stress_pa).abs() <= 0.05 * q_max);
    assert!(ea.iter().all(|e| e.is_finite()));
    assert_eq!(record.specimen.diameter_m, Some(0.0254));
    assert!((record.confining_pressure_pa.unwrap() - 300.0 * triax::units::PSI).abs() < 1e-6);
    for c in [
        Channel::Time,
        Channel::AxialForce,
        Channel::AxialStress,
        Channel::ConfiningPressure,
        Channel::RadialStrain,
        Channel::VolumeChange,
    ] {
        assert_eq!(record.channel(c).map(<[f64]>::len), Some(q.len()), "{c}");
    }
    // The other outputs are there: summary keys, monitor, packing, VTK snapshots.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "/peak/deviator_stress_pa",
        "/peak/sigma1_pa",
        "/peak/axial_strain",
        "/confining/target_pa",
        "/confining/rms_relative_error",
        "/youngs_modulus/0/value_pa",
        "/poisson_ratio/0/value",
        "/cracks/tensile",
        "/cracks/shear",
        "/inertial_number",
        "/particles",
        "/steps",
        "/wall_time_s",
    ] {
        assert!(json.pointer(key).is_some(), "summary.json lacks {key}");
    }
    let monitor = std::fs::read_to_string(out.join("monitor.csv")).unwrap();
    assert_eq!(monitor.lines().count(), q.len() + 1);
    let vtk = std::fs::read_to_string(out.join("vtk/step_00000000.vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0") && vtk.contains("POINTS 560 double"));
}

#[test]
fn an_exported_packing_is_reused_as_is() {
    let dir = out_dir("packing");
    let first = run(&dir, SMALL);
    let packing = dir.join("out/packing.txt");
    let reuse = SMALL.replace(
        "material = \"hydrostone\"",
        &format!(
            "material = \"hydrostone\"\npacking = \"{}\"",
            packing.display()
        ),
    );
    let dir2 = out_dir("packing2");
    let second = run(&dir2, &reuse);
    // The same particles in the same places and the same protocol: the same test, bit for bit.
    assert_eq!(second.particles, first.particles);
    assert_eq!(second.peak, first.peak);
    // A packing outside the specimen is refused, naming the field and the file.
    let bad = dir.join("bad.txt");
    std::fs::write(&bad, "0 0 0.01 0.001\n0.05 0 0.01 0.001\n").unwrap();
    let scene = dir.join("bad.toml");
    std::fs::write(
        &scene,
        SMALL.replace(
            "material = \"hydrostone\"",
            &format!("material = \"hydrostone\"\npacking = \"{}\"", bad.display()),
        ),
    )
    .unwrap();
    let err = simulate(&scene, &dir.join("bad_out"), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("specimen.packing") && err.contains("particle 2"),
        "{err}"
    );
}

#[test]
fn example_scenes_resolve() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut seen = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        if !text.contains("kind = \"triaxial\"") {
            continue;
        }
        let spec = triax::scene::triaxial::read_scene(&path, &text)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // Table 4.1: 15102 particles in 1 in x 2 in, 300 psi.
        assert_eq!(spec.particles, 15102, "{}", path.display());
        assert!((spec.confining_pa - 300.0 * triax::units::PSI).abs() < 1e-6);
        seen += 1;
    }
    assert_eq!(seen, 4, "hydrostone, sand and the two layered scenes");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let spec = triax::scene::triaxial::read_scene(Path::new("scene.toml"), SMALL).unwrap();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| triax::scene::triaxial::run_triaxial(&spec, &Default::default()))
            .unwrap()
    };
    let (a, b) = (on(1), on(2));
    assert_eq!(a.record.channels, b.record.channels);
    assert_eq!(a.summary.peak, b.summary.peak);
}
