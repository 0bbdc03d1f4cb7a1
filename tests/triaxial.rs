//! The triaxial scene end to end: `curve.csv` is canonical (the lab importer reads it back and
//! the lab analysis finds the summary's peak in it), the run draws the figures of its own
//! curve, its snapshots are a ParaView series holding the peak and the end (and replace those
//! of an earlier run), its progress names each phase and ends full, `simulate` dispatches on
//! `kind`, packings written by a run can be read back as the `specimen.packing` of another,
//! and every example scene resolves.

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
        "/packing/porosity",
        "/packing/coordination_number",
        "/packing/bonds_per_ball",
    ] {
        assert!(json.pointer(key).is_some(), "summary.json lacks {key}");
    }
    let monitor = std::fs::read_to_string(out.join("monitor.csv")).unwrap();
    assert_eq!(monitor.lines().count(), q.len() + 1);
    let vtk = std::fs::read_to_string(out.join("vtk/step_00000000.vtp")).unwrap();
    assert!(vtk.starts_with("<?xml") && vtk.contains("<Piece NumberOfPoints=\"560\""));
    // The figures of `analyze --report`, from the run's own analysis: the same peak.
    for figure in triax::report::FIGURE_FILES {
        let svg = std::fs::read_to_string(out.join("report").join(figure)).unwrap();
        assert!(svg.contains("<svg"), "{figure}");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report/summary.json")).unwrap())
            .unwrap();
    assert_eq!(report["tests"][0]["peak"], json["peak"]);
}

/// A 250-ball scene with weak bonds at 50 psi and room to fail: its post-peak drop ends it
/// well before the strain limit, with bonds still breaking.
fn brittle() -> String {
    crate::scenes::brittle(3)
}

fn brittle_with_snapshots_every(steps: u64) -> String {
    brittle().replace(
        "curve_every = 20",
        &format!("curve_every = 20\nvtk_every = {steps}"),
    )
}

/// The value of attribute `name` in an XML element's `line`.
fn attribute<'a>(line: &'a str, name: &str) -> &'a str {
    let key = format!("{name}=\"");
    let start = line.find(&key).map(|k| k + key.len()).unwrap();
    &line[start..start + line[start..].find('"').unwrap()]
}

/// The data sets of `snapshots.pvd`: (time in s, file relative to `out`).
fn collection(out: &Path) -> Vec<(f64, String)> {
    std::fs::read_to_string(out.join("snapshots.pvd"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("<DataSet"))
        .map(|l| {
            let time = attribute(l, "timestep").parse().unwrap();
            (time, attribute(l, "file").to_string())
        })
        .collect()
}

/// `monitor.csv` as rows of numbers (step, time_s, strain, confinement, tensile, shear, ...).
fn monitor(out: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(out.join("monitor.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

fn points_in(file: &Path) -> usize {
    let text = std::fs::read_to_string(file).unwrap();
    let piece = text.lines().find(|l| l.starts_with("<Piece")).unwrap();
    attribute(piece, "NumberOfPoints").parse().unwrap()
}

/// Checks the series in `out`: every listed file exists and nothing else is in `vtk/`, two
/// parts per time, times strictly increasing, and the peak and final samples are listed,
/// the peak's cracks those of the peak sample (the state then, not a later one).
fn check_series(out: &Path, summary: &triax::scene::triaxial::TriaxialSummary) {
    let sets = collection(out);
    let mut listed: Vec<PathBuf> = sets.iter().map(|(_, f)| out.join(f)).collect();
    listed.sort();
    let mut present: Vec<PathBuf> = std::fs::read_dir(out.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    present.sort();
    assert_eq!(present, listed, "vtk/ holds exactly the listed snapshots");
    assert!(sets.chunks(2).all(|p| p[0].0 == p[1].0 && p.len() == 2));
    let times: Vec<f64> = sets.iter().step_by(2).map(|s| s.0).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    let rows = monitor(out);
    let record = import_file(&out.join("curve.csv"), &ImportOptions::default()).unwrap();
    let q = record.channel(Channel::DeviatorStress).unwrap();
    let peak = (0..q.len()).fold(0, |best, k| if q[k] > q[best] { k } else { best });
    let cracks = |row: &[f64]| (row[4] + row[5]) as usize;
    for (row, cracks_then) in [
        (&rows[peak], cracks(&rows[peak])),
        (
            rows.last().unwrap(),
            summary.cracks.tensile + summary.cracks.shear,
        ),
    ] {
        let step = row[0] as u64;
        assert!(times.contains(&row[1]), "step {step} at {} s", row[1]);
        let file = out.join(format!("vtk/cracks_{step:08}.vtp"));
        assert!(listed.contains(&file), "{}", file.display());
        assert_eq!(points_in(&file), cracks_then, "{}", file.display());
    }
    assert!(
        cracks(rows.last().unwrap()) > cracks(&rows[peak]),
        "the scene must crack after its peak for the peak snapshot to tell"
    );
}

#[test]
fn snapshots_are_a_paraview_series_with_the_peak_and_the_end_and_replace_earlier_ones() {
    let dir = out_dir("series");
    // Every 70 steps, then into the same folder only the start, the peak and the end (no
    // regular step in range): the peak can only come from the state kept when it was reached,
    // and the first run's files must be gone.
    let first = run(&dir, &brittle_with_snapshots_every(70));
    let out = dir.join("out");
    check_series(&out, &first);
    let many = collection(&out).len();
    let second = run(&dir, &brittle_with_snapshots_every(1_000_000));
    check_series(&out, &second);
    assert_eq!(collection(&out).len(), 2 * 3);
    assert!(many > 2 * 3);
    // A run without snapshots leaves none of the earlier run's.
    run(&dir, &brittle());
    assert!(!out.join("snapshots.pvd").exists() && !out.join("vtk").exists());
}

#[test]
fn progress_names_each_phase_and_ends_full_when_the_post_peak_drop_stops_the_run() {
    let spec = triax::scene::triaxial::read_scene(Path::new("brittle.toml"), &brittle()).unwrap();
    let recorder = triax::progress::Recorder::default();
    let options = triax::scene::triaxial::RunOptions {
        observer: &recorder,
        ..Default::default()
    };
    let outcome = triax::scene::triaxial::run_triaxial(&spec, &options).unwrap();
    let events = recorder.into_events();
    let phases: Vec<&str> = events
        .iter()
        .filter(|e| e.0 == "start")
        .map(|e| e.2.as_str())
        .collect();
    assert_eq!(phases, ["genesis", "consolidation", "shearing"]);
    let shearing = events.iter().position(|e| e.2 == "shearing").unwrap();
    let total = events[shearing].1;
    let tail = &events[events.len() - 2..];
    // The post-peak drop ended the test before the strain limit, yet the bar ends full and
    // says why it stopped, at the last sample's strain.
    let last = outcome.run.samples.last().unwrap().axial_strain;
    assert!(last < spec.axial_strain_limit, "{last}");
    assert_eq!((tail[0].0, tail[0].1), ("advance", total));
    let strain = triax::units::show(last, triax::units::Dimension::Strain);
    assert_eq!(tail[1].0, "finish");
    assert!(
        tail[1]
            .2
            .starts_with(&format!("stopped after the peak at {strain} axial strain")),
        "{}",
        tail[1].2
    );
}

#[test]
fn a_shorter_post_peak_strain_stops_sooner_at_the_same_peak() {
    let run = |text: &str| {
        let spec = triax::scene::triaxial::read_scene(Path::new("brittle.toml"), text).unwrap();
        let outcome = triax::scene::triaxial::run_triaxial(&spec, &Default::default()).unwrap();
        (outcome.summary.peak.deviator_stress_pa, outcome.run)
    };
    let (peak, long) = run(&brittle());
    let short_text = brittle().replace(
        "post_peak_drop = 0.1",
        "post_peak_drop = 0.1\npost_peak_strain = 0.001",
    );
    let (short_peak, short) = run(&short_text);
    // The run to the peak is the same to the bit; the default waits 0.5 % strain past it.
    assert_eq!(short_peak, peak);
    let q = |s: &triax::scene::triaxial::protocol::Sample| s.axial_stress_pa - s.confining_pa;
    let strain_at = |run: &triax::scene::triaxial::protocol::Run| {
        let s = &run.samples;
        let at = (0..s.len())
            .max_by(|&a, &b| q(&s[a]).total_cmp(&q(&s[b])))
            .unwrap();
        (s[at].axial_strain, s.last().unwrap().axial_strain)
    };
    let ((peak_at, long_end), (short_peak_at, short_end)) = (strain_at(&long), strain_at(&short));
    assert_eq!(peak_at, short_peak_at);
    assert!(long_end >= peak_at + 5e-3, "{long_end} {peak_at}");
    assert!(short.shear_steps < long.shear_steps);
    // The two runs are the same sample for sample up to the short one's stop, which is the
    // first sample 0.1 % past the peak and 10 % below it.
    let q_peak = short.samples.iter().map(q).fold(f64::MIN, f64::max);
    let stop = long
        .samples
        .iter()
        .position(|s| s.axial_strain >= peak_at + 1e-3 && q(s) < 0.9 * q_peak)
        .unwrap();
    assert_eq!(
        short.samples.len(),
        stop + 1,
        "{short_end} {long_end} {peak_at}"
    );
    let state = |s: &triax::scene::triaxial::protocol::Sample| (s.axial_strain, q(s));
    assert!(
        short
            .samples
            .iter()
            .map(state)
            .eq(long.samples[..=stop].iter().map(state))
    );
    // Outside [0, 1] it is refused by name.
    let bad = brittle().replace(
        "post_peak_drop = 0.1",
        "post_peak_drop = 0.1\npost_peak_strain = -0.001",
    );
    let err = triax::scene::triaxial::read_scene(Path::new("brittle.toml"), &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("loading.post_peak_strain"), "{err}");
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

#[test]
fn platen_friction_grips_the_ends_and_defaults_to_the_wall_friction() {
    // Frictional platens hold the specimen's ends from spreading, so the peak rises; the
    // 250-ball scene at 300 psi, the same packing each time. Unset, the platens take
    // `walls.friction`; set, the servo wall keeps `walls.friction`.
    let scene = include_str!("fixtures/study_tiny_scene.toml")
        .replace("axial_strain_limit = 0.02", "axial_strain_limit = 0.05");
    let with = |name: &str, walls: &str| {
        let dir = out_dir(&format!("platens-{name}"));
        run(&dir, &format!("{scene}[walls]\nkn = 2e7\n{walls}"))
            .peak
            .sigma1_pa
    };
    let frictionless = with("none", "");
    let gripped = with("platens", "platen_friction = 0.5\n");
    let rise = gripped / frictionless - 1.0;
    assert!(
        rise > 0.03,
        "peak {:+.2} % with platen friction 0.5",
        100.0 * rise
    );
    let every_wall = with("every", "friction = 0.5\n");
    let both_set = with("both", "friction = 0.5\nplaten_friction = 0.5\n");
    assert_eq!(
        every_wall, both_set,
        "unset, the platens take walls.friction"
    );
    assert_ne!(
        every_wall, gripped,
        "platen friction alone leaves the servo wall frictionless"
    );
}
