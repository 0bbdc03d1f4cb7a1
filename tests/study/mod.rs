//! `triax study`: a sweep of scene fields over packings gives one result per run, tables,
//! figures and trends that follow the physics (the peak rises with the confining pressure);
//! the results do not depend on the worker count; `--resume` reruns only what is missing;
//! bad study files are refused naming the field. The Slurm backend is in [`slurm`].

mod slurm;

use std::path::{Path, PathBuf};
use triax::progress::Silent;
use triax::study::{Backend, StudyOptions, run_study};

/// A study of 8 runs on the tiny scene: 2 confining pressures x 2 particle frictions x 2
/// packings.
pub(crate) const TINY_STUDY: &str = r#"
name = "tiny"
scene = "SCENE"
packings = 2

[[axes]]
name = "confining"
path = "loading.confining"
values = ["100 psi", "1000 psi"]

[[axes]]
name = "friction"
path = "materials.hydrostone.friction"
values = [0.3, 0.56]
"#;

/// A scratch folder holding the tiny study file (with `top` before its tables and `extra`
/// after them) and its scene.
pub(crate) fn study_dir(name: &str, top: &str, extra: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("triax-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/study_tiny_scene.toml");
    let text = top.to_string() + &TINY_STUDY.replace("SCENE", &scene.display().to_string()) + extra;
    std::fs::write(dir.join("study.toml"), text).unwrap();
    dir
}

fn run(
    dir: &Path,
    out: &str,
    threads: usize,
    resume: bool,
) -> triax::Result<triax::study::StudySummary> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let options = StudyOptions {
        backend: Backend::Local,
        resume,
        observer: &Silent,
    };
    run_study(&dir.join("study.toml"), &dir.join(out), &options, &pool)
}

/// The result files of a study folder, run by run, without the wall times (which differ from
/// run to run).
pub(crate) fn results_without_timing(out: &Path) -> Vec<serde_json::Value> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let mut v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
            let m = v.as_object_mut().unwrap();
            m.remove("wall_time_s");
            m.remove("genesis_wall_time_s");
            v
        })
        .collect()
}

#[test]
fn a_study_writes_tables_figures_and_trends_and_resume_reruns_only_missing_runs() {
    let dir = study_dir("local", "", "");
    let summary = run(&dir, "out", 2, false).unwrap();
    let out = dir.join("out");
    assert_eq!(summary.runs, 8);
    assert_eq!(summary.ran, 8);
    assert!(summary.missing.is_empty());
    // One row per run, one per point; Parquet files carry the format's magic bytes.
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(results.lines().count(), 1 + 8);
    let header = results.lines().next().unwrap();
    for column in [
        "run",
        "seed",
        "confining",
        "confining_psi",
        "friction",
        "peak_deviator_Pa",
        "youngs_modulus_Pa",
        "cracks_tensile",
        "wall_time_s",
    ] {
        assert!(
            header.split(',').any(|c| c == column),
            "{column} in {header}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(out.join("points.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 4
    );
    #[cfg(feature = "parquet")]
    for table in ["results.parquet", "points.parquet"] {
        let bytes = std::fs::read(out.join(table)).unwrap();
        assert!(
            bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"),
            "{table}"
        );
    }
    for figure in ["peak_confining.svg", "peak_friction.svg", "curves.svg"] {
        assert!(
            std::fs::read_to_string(out.join(figure))
                .unwrap()
                .starts_with("<svg"),
            "{figure}"
        );
    }
    // Physics: at either friction the peak of the weakly bonded specimen rises with the
    // confining pressure (100 to 1000 psi adds 6.2 MPa of confinement), beyond the scatter.
    let confining: Vec<_> = summary
        .trends
        .iter()
        .filter(|t| t.axis == "confining")
        .collect();
    assert_eq!(confining.len(), 2);
    for t in confining {
        assert_eq!(t.direction, "increasing", "{t:?}");
        assert!(t.slope_pa_per_unit.unwrap() > 0.0);
        assert_eq!(t.runs, 4);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(json["trends"][0]["slope_ci95_pa_per_unit"].is_array());
    assert!(json["points"][0]["peak_deviator_pa_mean"].is_number());

    // The same folder again is refused without --resume; with it, nothing runs.
    let e = run(&dir, "out", 2, false).unwrap_err().to_string();
    assert!(e.contains("--resume"), "{e}");
    let before = results_without_timing(&out);
    std::fs::remove_file(out.join("runs/run_00005.json")).unwrap();
    let again = run(&dir, "out", 2, true).unwrap();
    assert_eq!(again.ran, 1);
    assert_eq!(results_without_timing(&out), before);

    // One worker gives the same results as two.
    run(&dir, "one_thread", 1, false).unwrap();
    assert_eq!(results_without_timing(&dir.join("one_thread")), before);
}

#[test]
fn bad_study_files_are_refused_naming_the_field() {
    let cases = [
        (
            "[[axes]]\nname = \"x\"\npath = \"specimen.height.deep\"\nvalues = [1]\n",
            "specimen.height.deep",
        ),
        (
            "[[axes]]\nname = \"x\"\npath = \"loading.confining\"\nvalues = []\n",
            "axes[2].values",
        ),
        (
            "[[axes]]\nname = \"x\"\npath = \"loading.confining\"\nvalues = [\"1 psi\"]\nlabels = [\"a\", \"b\"]\n",
            "axes[2].labels",
        ),
        (
            "[[axes]]\nname = \"x\"\npath = \"loading.strain_rate\"\nvalues = [-1.0]\n",
            "strain_rate",
        ),
        ("[[axes]]\nname = \"x\"\nvalues = [1]\n", "axes[2].path"),
        ("[slurm]\nbundle = \"many\"\n", "study.toml:"),
    ];
    for (extra, expected) in cases {
        let dir = study_dir("bad", "", extra);
        let e = run(&dir, "out", 1, false).unwrap_err().to_string();
        assert!(e.contains(expected), "{expected} not in: {e}");
    }
    let dir = study_dir("bad", "fidelity = \"fastest\"\n", "");
    let e = run(&dir, "out", 1, false).unwrap_err().to_string();
    assert!(e.contains("unknown preset `fastest`"), "{e}");
}

#[test]
fn a_study_killed_while_it_writes_leaves_only_whole_results_and_resumes() {
    let dir = study_dir("kill", "", "");
    let out = dir.join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_triax"))
        .args(["study", dir.join("study.toml").to_str().unwrap()])
        .args(["--out", out.to_str().unwrap(), "--threads", "1", "--quiet"])
        .spawn()
        .unwrap();
    let results = |out: &Path| -> Vec<PathBuf> {
        std::fs::read_dir(out.join("runs"))
            .map(|d| {
                d.map(|e| e.unwrap().path())
                    .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("run_"))
                    .collect()
            })
            .unwrap_or_default()
    };
    let start = std::time::Instant::now();
    while results(&out).len() < 3 {
        assert!(start.elapsed().as_secs() < 60, "no results appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let left = results(&out);
    assert!(left.len() < 8, "the study finished before it was killed");
    for file in &left {
        let text = std::fs::read_to_string(file).unwrap();
        serde_json::from_str::<serde_json::Value>(&text)
            .unwrap_or_else(|e| panic!("{} is not whole: {e}", file.display()));
    }
    let summary = run(&dir, "out", 2, true).unwrap();
    assert_eq!(summary.ran, 8 - left.len());
    assert!(summary.missing.is_empty());
}
