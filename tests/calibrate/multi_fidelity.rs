//! Multi-fidelity calibration: the config's preset first, its answer carried to a costlier
//! preset with the first stage's Jacobian. On the surrogate, the costlier preset is made to
//! answer like the cheap one with stronger bonds and softer contacts, so the transfer and
//! its correction are known in closed form; on the real DEM, a calibration killed in its
//! second stage resumes to the uninterrupted answer.

use super::{CONFIG, pool, setup, summary};
use triax::calibrate::config;
use triax::calibrate::model::ModelRun;
use triax::calibrate::runlog::{ABORT_AFTER_RUNS, RUN_LOG_FILE};
use triax::calibrate::surrogate::Surrogate;
use triax::calibrate::targets::lab_targets;
use triax::calibrate::{Options, Stop, TriaxialModel, calibrate};
use triax::progress::Silent;
use triax::scene::triaxial::fidelity::Preset;
use triax::scene::triaxial::spec::TriaxialSpec;

/// How much stronger the bonds, softer the contacts and less frictional the balls are at
/// the costlier preset.
const STRONGER: f64 = 1.10;
const SOFTER: f64 = 0.85;
const SMOOTHER: f64 = 0.9;

/// The surrogate as the costlier preset: every bond strength times [`STRONGER`], every
/// stiffness times [`SOFTER`], the friction times [`SMOOTHER`] (a change of the envelope's
/// shape, which only the carried Jacobian's friction column can correct).
#[derive(Clone)]
struct Costlier;

impl TriaxialModel for Costlier {
    fn name(&self) -> &'static str {
        "surrogate"
    }

    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> triax::Result<ModelRun> {
        let mut spec = spec.clone();
        for m in &mut spec.materials {
            m.material.kn *= SOFTER;
            m.material.ks *= SOFTER;
            m.material.friction *= SMOOTHER;
            if let Some(pb) = &mut m.parallel_bond {
                pb.normal_strength_pa *= STRONGER;
                pb.shear_strength_pa *= STRONGER;
                pb.kn *= SOFTER;
                pb.ks *= SOFTER;
            }
        }
        Surrogate.run(&spec, confining_pa, seed)
    }
}

/// The surrogate at `balanced`, [`Costlier`] at `accurate`.
fn two_presets(preset: Preset) -> Box<dyn TriaxialModel> {
    match preset {
        Preset::Accurate => Box::new(Costlier),
        _ => Box::new(Surrogate),
    }
}

#[test]
fn the_cheap_answer_is_carried_to_the_costlier_preset_in_at_most_three_evaluations() {
    let config = CONFIG.replace("[budget]", "[refine]\nfidelity = \"accurate\"\n[budget]");
    let dir = setup("multi-fidelity", &config);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    assert_eq!(cal.refine.as_ref().unwrap().seeds.len(), 3);
    let lab = lab_targets(&cal).unwrap();
    let opts = Options {
        out_dir: dir.join("out"),
        resume: false,
    };
    let outcome = calibrate(&cal, &lab, &two_presets, &opts, &pool(0), &Silent).unwrap();
    let s = summary(&dir, "out");
    eprintln!(
        "multi-fidelity: {:?}, stages {:?}, transfer {:?}",
        s.status, s.fidelity_stages, s.transfer
    );
    assert_eq!(s.status, Stop::Converged);
    let [cheap, costly] = s.fidelity_stages.as_slice() else {
        panic!("{:?}", s.fidelity_stages)
    };
    assert_eq!((cheap.fidelity.as_str(), cheap.packings), ("balanced", 1));
    assert_eq!((costly.fidelity.as_str(), costly.packings), ("accurate", 3));
    assert_eq!(cheap.status, Stop::Converged);
    assert!(costly.evaluations <= 3, "{costly:?}");
    assert_eq!(s.dem_runs, cheap.dem_runs + costly.dem_runs);
    assert!(s.targets.iter().all(|t| t.dem_peaks_pa.len() == 3));
    // The history over both stages: each row's preset, runs counted over the stages.
    let presets: Vec<&str> = s.history.iter().map(|h| h.fidelity.as_str()).collect();
    let split = cheap.evaluations;
    assert!(
        presets[..split].iter().all(|p| *p == "balanced"),
        "{presets:?}"
    );
    assert!(
        presets[split..].iter().all(|p| *p == "accurate"),
        "{presets:?}"
    );
    assert_eq!(s.history[split].dem_runs, cheap.dem_runs + 4 * 3);
    // The cheap answer at the costlier preset: every peak higher (stronger bonds), E lower by
    // the stiffness factor (E is linear in the stiffnesses), so it was out of tolerance.
    let t = s.transfer.as_ref().unwrap();
    assert_eq!((t.from.as_str(), t.to.as_str()), ("balanced", "accurate"));
    assert!(t.score_to > 0.02 && t.score_from <= 0.02, "{t:?}");
    assert!(t.peak_ratios.iter().all(|r| r.unwrap() > 1.0), "{t:?}");
    assert!(
        (t.youngs_modulus_ratio.unwrap() - SOFTER).abs() < 0.01,
        "{t:?}"
    );
    // The envelope: smoother balls lean it (f lower), and the intercept follows the peaks.
    let (ucs, f) = (t.ucs_ratio.unwrap(), t.friction_coefficient_ratio.unwrap());
    assert!(ucs > 1.0 && f < 1.0, "{t:?}");
    // The answer at the costlier preset undoes the shift: strengths lower, stiffnesses and
    // friction higher than the cheap answer by about the factors.
    let first = &outcome.stages[0].best;
    let names = cal.space.names();
    for (name, factor) in [
        ("hydrostone.parallel_bond.normal_strength", 1.0 / STRONGER),
        ("hydrostone.kn", 1.0 / SOFTER),
        ("hydrostone.friction", 1.0 / SMOOTHER),
    ] {
        let k = names.iter().position(|n| n == name).unwrap();
        let ratio = outcome.best().values[k] / first.values[k];
        assert!((ratio / factor - 1.0).abs() < 0.05, "{name}: {ratio}");
    }
    let scene = std::fs::read_to_string(dir.join("out/calibrated.toml")).unwrap();
    assert!(scene.contains("--fidelity accurate"), "{scene}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_costlier_fidelity_on_the_command_line_adds_the_refinement_stage() {
    let dir = setup("at-fidelity", CONFIG);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    assert_eq!((cal.fidelity, cal.refine.clone()), (Preset::Balanced, None));
    let refined = cal.clone().at_fidelity(Preset::Accurate);
    let r = refined.refine.as_ref().unwrap();
    assert_eq!(
        (r.fidelity, r.seeds.len(), r.max_evaluations),
        (Preset::Accurate, 3, 3)
    );
    assert_eq!(refined.fidelity, Preset::Balanced);
    let stage = refined.refinement_stage(4).unwrap();
    assert_eq!((stage.fidelity, stage.max_runs), (Preset::Accurate, 36));
    // The config's preset or a cheaper one: one stage at it.
    let cheap = refined.clone().at_fidelity(Preset::Fast);
    assert_eq!((cheap.fidelity, cheap.refine), (Preset::Fast, None));
    assert!(cal.at_fidelity(Preset::Balanced).refine.is_none());
}

#[test]
fn refine_settings_are_checked_and_named() {
    for (table, needle) in [
        ("fidelity = \"balanced\"", "refine.fidelity"),
        ("fidelity = \"exact\"", "refine.fidelity"),
        ("fidelity = \"accurate\"\npackings = 0", "refine.packings"),
        (
            "fidelity = \"accurate\"\nevaluations = 0",
            "refine.evaluations",
        ),
        ("fidelity = \"accurate\"\nseeds = 3", "seeds"),
    ] {
        let config = CONFIG.replace("[budget]", &format!("[refine]\n{table}\n[budget]"));
        let dir = setup("refine-errors", &config);
        let err = config::load(&dir.join("calibration.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "`{table}`: `{err}` lacks `{needle}`");
    }
    let config = CONFIG
        .replace("method = \"physics\"", "method = \"nelder_mead\"")
        .replace("[budget]", "[refine]\nfidelity = \"accurate\"\n[budget]");
    let dir = setup("refine-method", &config);
    let err = config::load(&dir.join("calibration.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("refine") && err.contains("physics"), "{err}");
}

#[test]
fn a_multi_fidelity_dem_calibration_killed_in_its_second_stage_resumes_to_the_same_answer() {
    // The small triaxial scene at two lab pressures, one free strength: a first stage at the
    // `fast` preset (2 packings, at most 3 evaluations), then `balanced` (1 packing, at most
    // 2 evaluations); aborted after the first stage and one run of the second.
    let dir = super::small_dem_setup("multi-fidelity-kill");
    let config = r#"
scene = "scene.toml"
fidelity = "fast"
packings = 2
[lab]
paths = ["lab"]
[free."hydrostone.parallel_bond.normal_strength"]
lower = "5 MPa"
upper = "400 MPa"
scale = "log"
[refine]
fidelity = "balanced"
packings = 1
evaluations = 2
[budget]
dem_runs = 12
"#;
    std::fs::write(dir.join("calibration.toml"), config).unwrap();
    let command = super::calibrate_command(&dir);
    assert!(command("whole", false).status().unwrap().success());
    let whole = summary(&dir, "whole");
    let [fast, balanced] = whole.fidelity_stages.as_slice() else {
        panic!("{:?}", whole.fidelity_stages)
    };
    assert_eq!((fast.fidelity.as_str(), fast.packings), ("fast", 2));
    assert_eq!(
        (balanced.fidelity.as_str(), balanced.packings),
        ("balanced", 1)
    );
    assert!(
        balanced.evaluations >= 1 && balanced.evaluations <= 2,
        "{balanced:?}"
    );
    assert!(whole.transfer.is_some());
    assert!(whole.targets.iter().all(|t| t.dem_peaks_pa.len() == 1));

    let log = dir.join("killed").join(RUN_LOG_FILE);
    let killed = command("killed", false)
        .env(ABORT_AFTER_RUNS, (fast.dem_runs + 1).to_string())
        .status()
        .unwrap();
    assert!(!killed.success(), "the abort hook did not fire");
    let logged = std::fs::read_to_string(&log).map_or(0, |t| t.lines().count());
    assert_eq!(logged, fast.dem_runs + 1);
    assert!(command("killed", true).status().unwrap().success());
    let resumed = summary(&dir, "killed");
    assert_eq!(resumed.parameters, whole.parameters);
    assert_eq!(resumed.targets, whole.targets);
    assert_eq!(resumed.fidelity_stages.len(), 2);
    assert_eq!(resumed.dem_runs, whole.dem_runs);
    assert_eq!(resumed.replayed_runs, fast.dem_runs + 1);
    assert_eq!(resumed.status, whole.status);
    std::fs::remove_dir_all(&dir).unwrap();
}
