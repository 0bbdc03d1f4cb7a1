//! Integration tests of `triax::calibrate` on the closed-form surrogate (a test double that
//! obeys the parallel-bond scaling relations): the physics-informed loop reaches every peak
//! within 2 % in at most 30 runs and needs fewer runs than plain Nelder-Mead; a resumed run
//! after a kill (log cut mid-line, and a real DEM calibration killed with SIGKILL) ends where an
//! uninterrupted one does; bounds that exclude the target give an honest status; config errors
//! name the field.

mod multi_fidelity;
mod profile;

use std::path::{Path, PathBuf};
use triax::calibrate::config::{self, Calibration};
use triax::calibrate::outputs::Summary;
use triax::calibrate::runlog::{ABORT_AFTER_RUNS, RUN_LOG_FILE};
use triax::calibrate::surrogate::Surrogate;
use triax::calibrate::targets::lab_targets;
use triax::calibrate::{Method, Options, Outcome, Stop, TriaxialModel, calibrate};
use triax::labdata::synth::write_preset;
use triax::progress::Silent;
use triax::scene::triaxial::fidelity::Preset;
use triax::scene::triaxial::spec::{TriaxialFile, TriaxialSpec};

/// Table 4.2 hydrostone micro-properties: the starting point of every calibration here.
const SCENE: &str = include_str!("../fixtures/table_4_2_hydrostone.toml");

/// Strengths, friction and both stiffnesses free; peaks and E are targets.
const CONFIG: &str = r#"
scene = "scene.toml"
method = "physics"
packings = 1
[lab]
paths = ["lab"]
[free."hydrostone.parallel_bond.normal_strength"]
lower = "5 MPa"
upper = "400 MPa"
scale = "log"
[free."hydrostone.parallel_bond.shear_strength"]
lower = "5 MPa"
upper = "400 MPa"
scale = "log"
[free."hydrostone.friction"]
lower = 0.1
upper = 2.0
[free."hydrostone.kn"]
lower = 1e6
upper = 1e9
scale = "log"
[free."hydrostone.parallel_bond.kn"]
lower = 1e11
upper = 1e14
scale = "log"
[targets]
youngs_modulus_weight = 1.0
[budget]
dem_runs = 30
"#;

/// A fresh folder with the hydrostone lab preset, the scene and a config.
fn setup(name: &str, config: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("triax-calibrate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    write_preset("hydrostone", &dir.join("lab")).unwrap();
    std::fs::write(dir.join("scene.toml"), SCENE).unwrap();
    std::fs::write(dir.join("calibration.toml"), config).unwrap();
    dir
}

/// `model` at every fidelity preset.
fn at_any<M: TriaxialModel + Clone + 'static>(
    model: M,
) -> impl Fn(Preset) -> Box<dyn TriaxialModel> {
    move |_| Box::new(model.clone())
}

/// A pool of `workers` threads (0: all cores).
fn pool(workers: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()
        .unwrap()
}

fn run(dir: &Path, cal: &Calibration, out: &str, resume: bool, workers: usize) -> Outcome {
    let lab = lab_targets(cal).unwrap();
    let opts = Options {
        out_dir: dir.join(out),
        resume,
    };
    calibrate(
        cal,
        &lab,
        &at_any(Surrogate),
        &opts,
        &pool(workers),
        &Silent,
    )
    .unwrap()
}

/// The scene of the best evaluation, resolved (the analysis profile left at the template's).
fn best_spec(cal: &Calibration, outcome: &Outcome) -> TriaxialSpec {
    cal.space
        .scene(&outcome.best().values)
        .unwrap()
        .resolve()
        .unwrap()
}

fn summary(dir: &Path, out: &str) -> Summary {
    serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("summary.json")).unwrap())
        .unwrap()
}

#[test]
fn physics_loop_reaches_every_peak_within_two_percent_in_at_most_30_runs() {
    let dir = setup("physics", CONFIG);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let outcome = run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    eprintln!(
        "physics: status {:?}, {} runs, {:.4} s, max peak error {:.4}, score {:.4}",
        s.status, s.dem_runs, s.wall_time_s, s.max_relative_error, s.score
    );
    assert_eq!(s.status, Stop::Converged);
    assert!(s.dem_runs <= 30, "{} runs", s.dem_runs);
    assert_eq!(s.targets.len(), 4);
    for t in &s.targets {
        assert!(t.relative_error.abs() <= 0.02, "{t:?}");
        let recomputed = t.dem_peak_pa / t.lab_peak_pa - 1.0;
        assert!((recomputed - t.relative_error).abs() < 1e-12);
    }
    // E is a target with weight 1: within the same 2 %.
    let (lab_e, dem_e) = (
        s.lab.youngs_modulus_pa.unwrap(),
        s.dem.youngs_modulus_pa.unwrap(),
    );
    assert!((dem_e / lab_e - 1.0).abs() <= 0.02, "E {dem_e} vs {lab_e}");
    // The lab side is the hydrostone preset: UCS 5846 psi, f = 0.56 (Mohr-Coulomb exact,
    // so the fit recovers it to the 1e-3 level of the sampled peaks).
    let psi = triax::units::PSI;
    assert!((s.lab.ucs_pa.unwrap() / (5846.0 * psi) - 1.0).abs() < 5e-3);
    assert!((s.lab.friction_coefficient.unwrap() - 0.56).abs() < 5e-3);
    // calibrated.toml is a full triaxial scene carrying the calibrated values, and running it
    // again reproduces the reported peaks.
    let text = std::fs::read_to_string(dir.join("out/calibrated.toml")).unwrap();
    let scene: TriaxialFile = toml::from_str(&text).unwrap();
    let spec = scene.resolve().unwrap();
    let pb = spec.materials[0].parallel_bond.as_ref().unwrap();
    assert_eq!(
        pb.normal_strength_pa,
        s.parameters["hydrostone.parallel_bond.normal_strength"]
    );
    for t in &s.targets {
        let again = Surrogate
            .run(&spec, t.confining_pressure_pa, spec.seed)
            .unwrap();
        let peak = again
            .curve
            .deviator_stress_pa
            .iter()
            .copied()
            .fold(f64::MIN, f64::max)
            + t.confining_pressure_pa;
        assert!((peak / t.dem_peak_pa - 1.0).abs() < 1e-9);
    }
    for f in [
        "table.md",
        "table.csv",
        "curves.svg",
        "envelopes.svg",
        "error.svg",
        "report.html",
        RUN_LOG_FILE,
    ] {
        assert!(dir.join("out").join(f).is_file(), "{f}");
    }
    let log = std::fs::read_to_string(dir.join("out").join(RUN_LOG_FILE)).unwrap();
    assert_eq!(
        log.lines().count(),
        outcome.dem_runs,
        "one log line per distinct run"
    );
    let table = std::fs::read_to_string(dir.join("out/table.md")).unwrap();
    assert!(
        table.contains("| UCS (MPa) |") && table.contains("Poisson"),
        "{table}"
    );
    // Each row says whether the calibration aimed at it: the peaks always, E and nu by weight.
    assert_eq!(
        table.matches("| target (tolerance 2.0 %) |").count(),
        outcome.best().response.peaks_pa.len(),
        "{table}"
    );
    assert!(
        table.contains("not a target: follows from the peaks' envelope"),
        "{table}"
    );
    let html = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    assert_eq!(
        html.matches("<svg").count(),
        3,
        "curves, envelopes and error figures inline"
    );
}

#[test]
fn plain_nelder_mead_needs_more_runs_on_the_same_problem() {
    let physics_dir = setup("cmp-physics", CONFIG);
    let cal = config::load(&physics_dir.join("calibration.toml")).unwrap();
    let physics = run(&physics_dir, &cal, "out", false, 0);
    let plain_config = CONFIG
        .replace("method = \"physics\"", "method = \"nelder_mead\"")
        .replace("dem_runs = 30", "dem_runs = 2000");
    let plain_dir = setup("cmp-plain", &plain_config);
    let plain_cal = config::load(&plain_dir.join("calibration.toml")).unwrap();
    assert_eq!(plain_cal.method, Method::NelderMead);
    let plain = run(&plain_dir, &plain_cal, "out", false, 0);
    eprintln!(
        "physics: {:?} in {} runs ({:.4} s); nelder-mead: {:?} in {} runs ({:.4} s), best score {:.4}",
        physics.stop(),
        physics.dem_runs,
        physics.wall_time_s,
        plain.stop(),
        plain.dem_runs,
        plain.wall_time_s,
        plain.best().score
    );
    assert_eq!(physics.stop(), Stop::Converged);
    assert!(physics.dem_runs < plain.dem_runs);
    // Runs to reach 2 % (or never): the plain optimiser's first evaluation within tolerance.
    let plain_to_tol = plain
        .evaluations()
        .into_iter()
        .find(|(_, _, e)| e.score <= 0.02)
        .map_or(usize::MAX, |(_, runs, _)| runs);
    assert!(physics.dem_runs < plain_to_tol);
}

#[test]
fn resume_after_a_kill_mid_write_ends_where_an_uninterrupted_run_does() {
    let dir = setup("resume", CONFIG);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let full = run(&dir, &cal, "full", false, 1);
    // Simulate SIGKILL: keep half of the log's lines plus half of the next line.
    let log = std::fs::read_to_string(dir.join("full").join(RUN_LOG_FILE)).unwrap();
    let lines: Vec<&str> = log.split_inclusive('\n').collect();
    let keep = lines.len() / 2;
    let mut cut: String = lines[..keep].concat();
    cut.push_str(&lines[keep][..lines[keep].len() / 2]);
    std::fs::create_dir_all(dir.join("resumed")).unwrap();
    std::fs::write(dir.join("resumed").join(RUN_LOG_FILE), cut).unwrap();
    let resumed = run(&dir, &cal, "resumed", true, 2);
    assert_eq!(resumed.best().values, full.best().values);
    assert_eq!(resumed.stop(), full.stop());
    assert_eq!(resumed.dem_runs, full.dem_runs);
    // The runs before the cut came from the log, the rest were simulated again.
    assert_eq!(full.replayed_runs, 0);
    assert_eq!(resumed.replayed_runs, keep);
    assert!(
        resumed.warnings.iter().any(|w| w.contains("half-written")),
        "{:?}",
        resumed.warnings
    );
    let (a, b) = (summary(&dir, "full"), summary(&dir, "resumed"));
    assert_eq!(a.targets, b.targets);
    assert_eq!(a.parameters, b.parameters);
    // Only the runs after the cut were simulated again: the log has every run once.
    let relog = std::fs::read_to_string(dir.join("resumed").join(RUN_LOG_FILE)).unwrap();
    assert_eq!(relog.lines().count(), full.dem_runs);
    assert!(
        relog
            .lines()
            .all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
    );
}

#[test]
fn bounds_that_exclude_the_target_give_an_honest_status() {
    // Friction capped at 0.4 and strengths within 35-45 MPa: the surrogate's envelope slope
    // cannot reach the lab's n = 2.91 (f = 0.56), whatever the strength level.
    let narrow = CONFIG
        .replace("lower = 0.1\nupper = 2.0", "lower = 0.3\nupper = 0.4")
        .replace(
            "lower = \"5 MPa\"\nupper = \"400 MPa\"",
            "lower = \"35 MPa\"\nupper = \"45 MPa\"",
        );
    let dir = setup("unreachable", &narrow);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let outcome = run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    eprintln!(
        "unreachable: {:?} after {} runs, max error {:.4}",
        s.status, s.dem_runs, s.max_relative_error
    );
    assert_eq!(s.status, Stop::UnreachableWithinBounds);
    assert!(s.status_note.starts_with("NOT converged"));
    assert!(s.max_relative_error > 0.02);
    // The friction sits on its upper bound in the reported compromise.
    assert_eq!(s.parameters["hydrostone.friction"], 0.4);
    assert!(outcome.dem_runs <= 30);
    let table = std::fs::read_to_string(dir.join("out/table.md")).unwrap();
    assert!(table.contains("NOT converged"));
}

#[test]
fn packing_scatter_is_reported() {
    let config = CONFIG
        .replace("packings = 1", "packings = 3")
        .replace("dem_runs = 30", "dem_runs = 120");
    let dir = setup("scatter", &config);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    assert_eq!(cal.seeds, vec![1, 2, 3]);
    run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    assert_eq!(s.scatter.packings, 3);
    // The surrogate's seed factor lies within +-1 %, so the sample sd of three draws is
    // positive and below 1.0 % * sqrt(3/2) (its largest possible value for values in [-1, 1] %).
    for sd in &s.scatter.peak_relative_sd {
        assert!(*sd > 0.0 && *sd < 0.01 * 1.5f64.sqrt(), "{sd}");
    }
    // Each target is the ensemble mean of its three packings, with the mean's standard error.
    for (t, sd) in s.targets.iter().zip(&s.scatter.peak_relative_sd) {
        assert_eq!(t.dem_peaks_pa.len(), 3, "{t:?}");
        let mean = t.dem_peaks_pa.iter().sum::<f64>() / 3.0;
        assert!((mean / t.dem_peak_pa - 1.0).abs() < 1e-12, "{t:?}");
        let var = t
            .dem_peaks_pa
            .iter()
            .map(|p| (p - mean).powi(2))
            .sum::<f64>()
            / 2.0;
        let se = (var / 3.0).sqrt();
        assert!(
            (t.dem_peak_standard_error_pa / se - 1.0).abs() < 1e-9,
            "{t:?}"
        );
        assert!((se * 3f64.sqrt() / mean / sd - 1.0).abs() < 1e-9);
    }
    // E over every run (4 pressures x 3 packings), its mean the reported DEM modulus.
    let e = s.dem_ensembles.youngs_modulus_pa.as_ref().unwrap();
    assert_eq!(e.values.len(), 12);
    assert!((e.mean / s.dem.youngs_modulus_pa.unwrap() - 1.0).abs() < 1e-12);
    assert!(e.standard_error > 0.0 && e.standard_error < 0.01 * e.mean);
}

#[test]
fn config_errors_name_the_field() {
    let cases = [
        (
            CONFIG.replace("hydrostone.friction\"]", "hydrostone.stickiness\"]"),
            "free.\"hydrostone.stickiness\"",
        ),
        (
            CONFIG.replace("lower = 0.1\nupper = 2.0", "lower = 2.0\nupper = 0.1"),
            "free.\"hydrostone.friction\".upper",
        ),
        (
            CONFIG.replace("\"hydrostone.kn\"]", "\"granite.kn\"]"),
            "granite",
        ),
        (CONFIG.replace("packings = 1", "packings = 0"), "packings"),
        (
            CONFIG.replace("packings = 1", "packings = 1\nfidelity = \"fastest\""),
            "unknown preset `fastest` (valid: fast, balanced, accurate)",
        ),
        (
            CONFIG.replace("lower = \"5 MPa\"", "lower = \"5 in\""),
            "free.\"hydrostone.parallel_bond.normal_strength\".lower",
        ),
        (
            CONFIG.replace("dem_runs = 30", "dem_runs = 30\nwall = 3"),
            "calibration.toml:",
        ),
        (
            CONFIG.replace("packings = 1", "packings = 2\nscatter_packings = 1"),
            "scatter_packings",
        ),
        (
            CONFIG.replace("[lab]", "[materials_from]\ngranite = \"scene.toml\"\n[lab]"),
            "materials_from.granite",
        ),
        (
            CONFIG.replace("[targets]", "[targets]\nfriction_coefficient_weight = -1"),
            "targets.friction_coefficient_weight",
        ),
        (
            CONFIG.replace("\"hydrostone.friction\"]", "\"walls.stickiness\"]"),
            "calibratable: friction, platen_friction",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let dir = setup(&format!("bad{i}"), text);
        let err = config::load(&dir.join("calibration.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "case {i}: `{err}` lacks `{needle}`");
    }
}

#[test]
fn budget_smaller_than_one_evaluation_is_a_parameter_error() {
    let dir = setup("tiny", &CONFIG.replace("dem_runs = 30", "dem_runs = 3"));
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let lab = lab_targets(&cal).unwrap();
    let opts = Options {
        out_dir: dir.join("out"),
        resume: false,
    };
    let err = calibrate(&cal, &lab, &at_any(Surrogate), &opts, &pool(1), &Silent)
        .unwrap_err()
        .to_string();
    assert!(err.contains("budget.dem_runs"), "{err}");
}

#[test]
fn physics_steps_reach_half_a_percent_within_30_runs() {
    // At 2 % a finite-difference probe may already hit the target; at 0.5 % the
    // Levenberg-Marquardt steps have to do the work.
    let dir = setup(
        "tight",
        &CONFIG.replace("packings = 1", "packings = 1\ntolerance = 0.005"),
    );
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let outcome = run(&dir, &cal, "out", false, 0);
    eprintln!(
        "physics at 0.5 %: {:?} in {} runs",
        outcome.stop(),
        outcome.dem_runs
    );
    assert_eq!(outcome.stop(), Stop::Converged);
    assert!(outcome.dem_runs <= 30);
    assert!(outcome.best().score <= 0.005);
}

#[test]
fn cli_runs_the_example_with_the_surrogate_and_labels_its_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = root.join("calibrations/hydrostone.toml");
    let out = std::env::temp_dir().join(format!("triax-calibrate-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let triax = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_triax"))
            .arg("calibrate")
            .arg(&config)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let ok = triax(&["--model", "surrogate", "--workers", "2"]);
    let stdout = String::from_utf8_lossy(&ok.stdout);
    assert!(
        ok.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // The shipped config is tuned to the DEM (one free strength in the tensile plateau), not to
    // the surrogate's envelope, so only the run itself is checked here: every target reported,
    // within the budget, the status printed.
    let s = summary(&out, "");
    assert!(stdout.contains("Status:"), "{stdout}");
    // Not on a terminal, the progress is a line per evaluation, not silence.
    let stderr = String::from_utf8_lossy(&ok.stderr);
    assert!(stderr.contains("/280 DEM runs: best error"), "{stderr}");
    assert_eq!(s.targets.len(), 4);
    assert!(s.dem_runs <= 280);
    // The platens' friction is free: the summary says it travels with the scene.
    assert!(
        s.warnings
            .iter()
            .any(|w| w.starts_with("walls.platen_friction is calibrated")),
        "{:?}",
        s.warnings
    );
    // The shipped config's targets are ensemble means over 7 packings.
    for t in &s.targets {
        assert_eq!(t.dem_peaks_pa.len(), 7, "{t:?}");
    }
    // Running again without --resume would overwrite the log: refused, naming the flag.
    let again = triax(&["--model", "surrogate"]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    // With --resume everything is replayed: same parameters.
    let resumed = triax(&["--model", "surrogate", "--resume"]);
    assert!(resumed.status.success());
    assert_eq!(summary(&out, "").parameters, s.parameters);
    assert_eq!(summary(&out, "").replayed_runs, s.dem_runs);
    assert!(
        String::from_utf8_lossy(&resumed.stdout).contains("(all replayed from the run log)"),
        "{}",
        String::from_utf8_lossy(&resumed.stdout)
    );
    // --resume on a folder without a run log says it starts afresh.
    let elsewhere = out.with_extension("fresh");
    let _ = std::fs::remove_dir_all(&elsewhere);
    let fresh = std::process::Command::new(env!("CARGO_BIN_EXE_triax"))
        .args(["calibrate", "--model", "surrogate", "--resume", "--out"])
        .arg(&elsewhere)
        .arg(&config)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&elsewhere);
    assert!(
        fresh.status.success()
            && String::from_utf8_lossy(&fresh.stderr).contains("holds no run log"),
        "{}",
        String::from_utf8_lossy(&fresh.stderr)
    );
    // Every logged run names its model, so a surrogate log can never be replayed as DEM runs.
    let log = std::fs::read_to_string(out.join("runs.jsonl")).unwrap();
    assert!(log.lines().count() > 0);
    assert!(
        log.lines().all(|l| l.contains("\"model\":\"surrogate\"")),
        "{log}"
    );
    // The default fidelity preset is stored with every run; another preset is not replayed.
    assert!(log.lines().all(|l| l.contains("\"fidelity\":\"balanced\"")));
    let fast = triax(&["--model", "surrogate", "--resume", "--fidelity", "fast"]);
    assert!(fast.status.success());
    let relog = std::fs::read_to_string(out.join("runs.jsonl")).unwrap();
    assert!(relog.lines().any(|l| l.contains("\"fidelity\":\"fast\"")));
    let bad = triax(&["--model", "surrogate", "--fidelity", "fastest"]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && stderr.contains("fastest"),
        "{stderr}"
    );
}

#[test]
fn physics_loop_also_matches_poisson_ratio_with_kn_over_ks_free() {
    // nu depends on kn/ks only (in the surrogate, as in P&C 2004): one more shape coordinate.
    let config = CONFIG.replace("[targets]", "[targets]\npoisson_ratio_weight = 1.0")
        + "[free.\"hydrostone.kn_over_ks\"]\nlower = 1.5\nupper = 12.0\n";
    let dir = setup("nu", &config);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let outcome = run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    eprintln!("physics with nu: {:?} in {} runs", s.status, s.dem_runs);
    assert_eq!(s.status, Stop::Converged);
    assert!(outcome.dem_runs <= 30);
    let (lab_nu, dem_nu) = (s.lab.poisson_ratio.unwrap(), s.dem.poisson_ratio.unwrap());
    assert!(
        (dem_nu / lab_nu - 1.0).abs() <= 0.02,
        "nu {dem_nu} vs {lab_nu}"
    );
}

#[test]
fn physics_loop_also_matches_the_envelope_ucs_and_friction_coefficient() {
    // The surrogate's slope depends on the ball friction (free in CONFIG): with the UCS and f
    // as targets at weight 1 the calibrated envelope must match the lab's within 2 %, which the
    // four peaks within 2 % alone do not force.
    let config = CONFIG.replace(
        "[targets]",
        "[targets]\nucs_weight = 1.0\nfriction_coefficient_weight = 1.0",
    );
    let dir = setup("envelope", &config);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let outcome = run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    eprintln!(
        "physics with UCS and f: {:?} in {} runs",
        s.status, s.dem_runs
    );
    assert_eq!(s.status, Stop::Converged);
    assert!(outcome.dem_runs <= 30);
    assert_eq!(s.target_weights.friction_coefficient, 1.0);
    // Four peaks, E, UCS and f.
    assert_eq!(outcome.best().residuals.len(), 7);
    let rel = |dem: Option<f64>, lab: Option<f64>| dem.unwrap() / lab.unwrap() - 1.0;
    let (du, df) = (
        rel(s.dem.ucs_pa, s.lab.ucs_pa),
        rel(s.dem.friction_coefficient, s.lab.friction_coefficient),
    );
    assert!(
        du.abs() <= 0.02 && df.abs() <= 0.02,
        "UCS {du:+.4}, f {df:+.4}"
    );
}

#[test]
fn a_target_the_model_cannot_produce_is_not_reported_as_success() {
    // Lab peaks on a straight Mohr-Coulomb line up to sigma3 = 2 UCS (f = 0.56, n = 2.9);
    // the surrogate's envelope is concave (sigma1 = sigma3 + U sqrt(1 + m sigma3/U)), so no
    // parameter set puts all four peaks within 2 %: the loop must say it did not converge.
    // (Its best compromise is about 11 %.)
    use triax::labdata::synth::{SynthSpec, write_load_frame_file};
    let dir = setup(
        "model-limit",
        &CONFIG.replace("dem_runs = 30", "dem_runs = 200"),
    );
    std::fs::remove_dir_all(dir.join("lab")).unwrap();
    std::fs::create_dir_all(dir.join("lab")).unwrap();
    for (i, sigma3) in [0.0, 20e6, 40e6, 80e6].into_iter().enumerate() {
        let spec = SynthSpec {
            ucs_pa: 40e6,
            friction_coefficient: 0.56,
            confining_pa: sigma3,
            seed: 7 + i as u64,
            ..SynthSpec::default()
        };
        std::fs::write(
            dir.join(format!("lab/t{i}.txt")),
            write_load_frame_file(&spec),
        )
        .unwrap();
    }
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let outcome = run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    eprintln!(
        "model limit: {:?} after {} runs, score {:.4}",
        s.status, s.dem_runs, s.score
    );
    // It notices that it stopped making progress well before the 200-run budget.
    assert_eq!(s.status, Stop::Stalled);
    assert!(outcome.dem_runs < 200);
    assert!(s.score > 0.02);
    assert!(
        s.status_note.starts_with("NOT converged"),
        "{}",
        s.status_note
    );
    let scene = std::fs::read_to_string(dir.join("out/calibrated.toml")).unwrap();
    assert!(scene.starts_with("# Calibrated") && scene.contains("NOT converged"));
}

/// A fresh folder with the hydrostone lab preset at 300 and 1000 psi and the small triaxial
/// scene (560 balls, 0.4 % strain) at 20/s: the DEM calibrations of a few seconds.
fn small_dem_setup(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("triax-calibrate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write_preset("hydrostone", &dir.join("lab")).unwrap();
    for psi in [500, 700] {
        std::fs::remove_file(dir.join(format!("lab/hydrostone_{psi}psi.txt"))).unwrap();
    }
    let scene = crate::triaxial::SMALL
        .replace("strain_rate = 5.0", "strain_rate = 20.0")
        .replace("vtk_every = 400", "vtk_every = 0");
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    dir
}

/// `triax calibrate DIR/calibration.toml --out DIR/OUT --workers 1 [--resume]`, quiet.
fn calibrate_command(dir: &Path) -> impl Fn(&str, bool) -> std::process::Command + '_ {
    move |out, resume| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_triax"));
        c.arg("calibrate")
            .arg(dir.join("calibration.toml"))
            .args(["--out", dir.join(out).to_str().unwrap(), "--workers", "1"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null());
        if resume {
            c.arg("--resume");
        }
        c
    }
}

#[test]
fn a_real_dem_calibration_reports_its_status_and_when_killed_resumes_to_the_same_answer() {
    // The small triaxial scene (560 balls, 0.4 % strain), two lab pressures, one free strength,
    // two packings per pressure (ensemble means): a DEM calibration of a few seconds, aborted
    // after its third logged run, in the middle of its first evaluation's ensemble.
    let dir = small_dem_setup("kill");
    let config = r#"
scene = "scene.toml"
packings = 2
[lab]
paths = ["lab"]
[free."hydrostone.parallel_bond.normal_strength"]
lower = "5 MPa"
upper = "400 MPa"
scale = "log"
[budget]
dem_runs = 28
"#;
    std::fs::write(dir.join("calibration.toml"), config).unwrap();
    let command = calibrate_command(&dir);
    assert!(command("whole", false).status().unwrap().success());
    let whole = summary(&dir, "whole");

    // At 0.4 % strain the small specimen has not failed: its peaks are lower bounds, far
    // below the lab's, and raising the strength cannot lift them. The real DEM loop says so
    // (stalled after 4 quasi-Newton steps without progress, not converged, each test named
    // as ended before failure) within its budget.
    assert_eq!(whole.status, Stop::Stalled, "{whole:?}");
    assert!(
        whole.dem_runs > 4 && whole.dem_runs <= 28,
        "{} runs",
        whole.dem_runs
    );
    assert!(whole.targets.iter().all(|t| t.dem_peaks_pa.len() == 2));
    assert_eq!(
        whole
            .warnings
            .iter()
            .filter(|w| w.contains("ended before failure"))
            .count(),
        2,
        "{:?}",
        whole.warnings
    );
    // Aborted (no unwinding, no flush: as a kill) right after its third logged run.
    let log = dir.join("killed").join(RUN_LOG_FILE);
    let killed = command("killed", false)
        .env(ABORT_AFTER_RUNS, "3")
        .status()
        .unwrap();
    assert!(!killed.success(), "the abort hook did not fire");
    let logged = std::fs::read_to_string(&log).map_or(0, |t| t.lines().count());
    assert_eq!(logged, 3);
    assert!(command("killed", true).status().unwrap().success());
    let resumed = summary(&dir, "killed");
    assert_eq!(resumed.parameters, whole.parameters);
    assert_eq!(resumed.targets, whole.targets);
    assert_eq!(resumed.dem_runs, whole.dem_runs);
    assert_eq!(resumed.status, whole.status);
}

#[test]
fn materials_from_takes_a_material_whole_from_another_scene() {
    let config = CONFIG.replace(
        "[lab]",
        "[materials_from]\nhydrostone = \"calibrated.toml\"\n[lab]",
    );
    let dir = setup("materials-from", &config);
    std::fs::write(
        dir.join("calibrated.toml"),
        SCENE.replace("friction = 0.56", "friction = 0.9"),
    )
    .unwrap();
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    assert_eq!(cal.space.template.materials["hydrostone"].friction, 0.9);
}

/// The surrogate, reporting `seconds` of wall time for every run: a budget in time that does
/// not depend on this machine's speed.
#[derive(Clone)]
struct Timed(f64);

impl TriaxialModel for Timed {
    fn name(&self) -> &'static str {
        "surrogate"
    }

    fn run(
        &self,
        spec: &triax::scene::triaxial::spec::TriaxialSpec,
        confining_pa: f64,
        seed: u64,
    ) -> triax::Result<triax::calibrate::model::ModelRun> {
        let mut run = Surrogate.run(spec, confining_pa, seed)?;
        run.wall_time_s = self.0;
        Ok(run)
    }
}

#[test]
fn a_budget_in_runs_or_in_time_stops_the_loop_honestly() {
    // Each evaluation is 4 runs (4 confining pressures, 1 packing).
    let by_runs = CONFIG.replace("dem_runs = 30", "dem_runs = 9");
    let by_time = CONFIG.replace("dem_runs = 30", "dem_runs = 30\nwall_time = \"1 min\"");
    for (name, config, model, max_runs) in [
        ("runs", by_runs, Timed(0.0), 8),
        ("time", by_time, Timed(10.0), 8),
    ] {
        let dir = setup(&format!("budget-{name}"), &config);
        let cal = config::load(&dir.join("calibration.toml")).unwrap();
        let lab = lab_targets(&cal).unwrap();
        let opts = Options {
            out_dir: dir.join("out"),
            resume: false,
        };
        let outcome = calibrate(&cal, &lab, &at_any(model), &opts, &pool(1), &Silent).unwrap();
        assert_eq!(outcome.stop(), Stop::BudgetExhausted, "{name}");
        // Runs: two evaluations fit in 9 runs, a third would not. Time: after 6 runs (60 s)
        // the next evaluation is refused, so the loop stops at 8 runs (80 s).
        assert_eq!(outcome.dem_runs, max_runs, "{name}");
        let table = std::fs::read_to_string(dir.join("out/table.md")).unwrap();
        assert!(
            table.contains("NOT converged: the budget ran out"),
            "{name}: {table}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn a_pressure_left_out_of_the_fit_is_predicted_and_reported() {
    let config = CONFIG.replace(
        "youngs_modulus_weight = 1.0",
        "youngs_modulus_weight = 1.0\nleave_out = \"1000 psi\"",
    );
    let dir = setup("leave-out", &config);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let full = config::load(&{
        let d = setup("leave-out-full", CONFIG);
        d.join("calibration.toml")
    })
    .unwrap();
    let (lab, lab_full) = (lab_targets(&cal).unwrap(), lab_targets(&full).unwrap());
    // The 1000 psi tests are out of every fitted quantity, E included.
    assert_eq!(lab.points.len(), 3);
    assert_eq!(lab.analysis.tests.len(), lab_full.analysis.tests.len() - 1);
    let held = lab.held_out.clone().unwrap();
    assert_eq!(&held, lab_full.points.last().unwrap());
    assert_ne!(
        lab.response.youngs_modulus_pa,
        lab_full.response.youngs_modulus_pa
    );
    let outcome = run(&dir, &cal, "out", false, 0);
    let s = summary(&dir, "out");
    assert_eq!(s.status, Stop::Converged);
    assert_eq!(s.targets.len(), 3);
    assert!(s.targets.iter().all(|t| t.confining_pressure_pa < 6e6));
    // The prediction is the model at the calibrated values and the held-out pressure.
    let o = s.out_of_sample.clone().unwrap();
    let mut spec = best_spec(&cal, &outcome);
    spec.analysis = cal.analysis;
    let direct = Surrogate
        .run(&spec, held.confining_pa, cal.seeds[0])
        .unwrap()
        .properties
        .peak
        .sigma1_pa;
    assert_eq!(o.dem_peaks_pa, vec![direct]);
    assert_eq!(
        (o.confining_pressure_pa, o.lab_peak_pa, o.dem_peak_pa),
        (held.confining_pa, held.peak_sigma1_pa, direct)
    );
    assert!((o.relative_error - (direct / held.peak_sigma1_pa - 1.0)).abs() < 1e-15);
    println!(
        "out of sample at 1000 psi: {:+.3} %",
        100.0 * o.relative_error
    );
    // Outside the budget, like the scatter check; and in the table as a prediction.
    assert_eq!(s.dem_runs, outcome.evaluations().last().unwrap().1);
    let table = std::fs::read_to_string(dir.join("out").join("table.md")).unwrap();
    assert!(table.contains("out of sample"), "{table}");
    // A pressure with no lab test is refused, naming the key and the pressures there are.
    let bad = CONFIG.replace(
        "youngs_modulus_weight = 1.0",
        "youngs_modulus_weight = 1.0\nleave_out = \"800 psi\"",
    );
    let dir = setup("leave-out-bad", &bad);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    let err = lab_targets(&cal).unwrap_err().to_string();
    assert!(
        err.contains("targets.leave_out") && err.contains("2.068 MPa") && err.contains("6.895 MPa"),
        "{err}"
    );
}
