//! The Slurm backend on a real (localhost) cluster: a study of 8 runs submitted as a held
//! job array; the submitter is killed, one array task is cancelled, the rest run; `--resume`
//! resubmits only the missing run, and the study then holds every result exactly once, each
//! equal to a local run of the same study. Needs Slurm: `scripts/slurm-local.sh ensure` starts
//! a single-node cluster (installing it on Debian as root); where it cannot, the test says so
//! and passes only outside CI.

use super::{results_without_timing, study_dir};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn triax() -> Command {
    Command::new(env!("CARGO_BIN_EXE_triax"))
}

fn shell(program: &str, args: &[&str]) -> String {
    let out = Command::new(program).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{program} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Whether a cluster answers; `false` (with the reason printed) where none can be started.
fn cluster() -> bool {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-local.sh");
    let out = Command::new("bash")
        .arg(&script)
        .arg("ensure")
        .output()
        .unwrap();
    if out.status.success() {
        return true;
    }
    let why = String::from_utf8_lossy(&out.stderr);
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must run the Slurm test, but no cluster could be started: {why}"
    );
    eprintln!("skipping the Slurm test: {why}");
    false
}

fn wait_until(what: &str, limit: Duration, done: impl Fn() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[test]
fn a_killed_slurm_study_resumes_to_every_result_once_equal_to_a_local_run() {
    if !cluster() {
        return;
    }
    let slurm = "[slurm]\npoll_s = 0.5\nsbatch = [\"--hold\"]\n";
    let dir = study_dir("slurm", "", slurm);
    let study = dir.join("study.toml");
    let out = dir.join("out");
    let mut submitter = triax()
        .args([
            "study",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--backend", "slurm", "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let jobs = out.join("slurm/jobs.txt");
    wait_until("the array's submission", Duration::from_secs(60), || {
        jobs.exists()
    });
    submitter.kill().unwrap();
    submitter.wait().unwrap();
    let job = std::fs::read_to_string(&jobs).unwrap().trim().to_string();
    // Task 3 never runs; the others do, although nobody waits for them.
    shell("scancel", &[&format!("{job}_3")]);
    shell("scontrol", &["release", &job]);
    let queued = || {
        shell("squeue", &["-h", "-o", "%i %T", "-j", &job])
            .trim()
            .is_empty()
    };
    wait_until(
        "the array to leave the queue",
        Duration::from_secs(300),
        queued,
    );
    let runs = out.join("runs");
    let present = |i: usize| runs.join(format!("run_{i:05}.json")).exists();
    assert!(!present(3));
    assert!((0..8).filter(|&i| i != 3).all(present));

    // Resume without the hold: only the missing run is resubmitted.
    std::fs::write(
        &study,
        std::fs::read_to_string(&study)
            .unwrap()
            .replace("sbatch = [\"--hold\"]\n", ""),
    )
    .unwrap();
    let resumed = triax()
        .args([
            "study",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--backend", "slurm", "--resume", "--quiet"])
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let ids = std::fs::read_to_string(&jobs).unwrap();
    assert_eq!(ids.split_whitespace().count(), 2, "one resubmission: {ids}");
    let files: Vec<String> = std::fs::read_dir(&runs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        files.len(),
        8,
        "every result once, no temporary files: {files:?}"
    );

    let local = triax()
        .args([
            "study",
            study.to_str().unwrap(),
            "--out",
            dir.join("local").to_str().unwrap(),
        ])
        .args(["--quiet"])
        .output()
        .unwrap();
    assert!(
        local.status.success(),
        "{}",
        String::from_utf8_lossy(&local.stderr)
    );
    assert_eq!(
        results_without_timing(&out),
        results_without_timing(&dir.join("local"))
    );
}

#[test]
fn a_calibration_run_on_slurm_equals_the_same_run_here() {
    use triax::calibrate::model::{DemModel, SlurmModel, TriaxialModel};
    use triax::scene::triaxial::fidelity::Preset;
    if !cluster() {
        return;
    }
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/study_tiny_scene.toml");
    let file: triax::scene::triaxial::spec::TriaxialFile =
        toml::from_str(&std::fs::read_to_string(scene).unwrap()).unwrap();
    let mut spec = file.resolve().unwrap();
    spec.axial_strain_limit = 0.004;
    // The tiny scene is coarser than every preset; `fast` rescales it to D/d 8.
    let dir = study_dir("slurm-model", "", "");
    let on_slurm = SlurmModel {
        fidelity: Preset::Fast,
        config: triax::study::slurm::SlurmFile {
            poll_s: 0.5,
            program: Some(env!("CARGO_BIN_EXE_triax").into()),
            ..Default::default()
        },
        dir: dir.join("runs"),
    };
    let here = DemModel {
        fidelity: Preset::Fast,
        packings: Default::default(),
    };
    let a = on_slurm.run(&spec, 2e6, 4).unwrap();
    let b = here.run(&spec, 2e6, 4).unwrap();
    assert_eq!(a.curve, b.curve);
    assert_eq!(a.properties, b.properties);
    assert!(a.properties.peak.deviator_stress_pa > 0.0);
}
