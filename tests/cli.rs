//! The `triax` binary end to end: the public command names, flags and JSON keys (`docs/cli.md`,
//! `docs/json.md`),
//! and the `error: ...` contract (file and line named, exit status 1, no panic).

use std::process::Command;

fn triax(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_triax"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the triax binary runs")
}

#[test]
fn analyze_json_carries_the_documented_keys() {
    let out = triax(&["analyze", "lab_data/hydrostone", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let test = &doc["tests"][0];
    for key in ["source", "confining_pressure_pa"] {
        assert!(!test[key].is_null(), "tests[].{key}");
    }
    for key in ["deviator_stress_pa", "sigma1_pa", "axial_strain"] {
        assert!(test["peak"][key].is_number(), "tests[].peak.{key}");
    }
    let methods: Vec<&str> = test["youngs_modulus"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(methods, ["tangent_50", "secant_50", "linear_auto"]);
    assert!(test["youngs_modulus"][0]["value_pa"].is_number());
    assert!(test["poisson_ratio"][0]["value"].is_number());
    let b = &test["brittleness"][0];
    assert!(b["name"].is_string() && b["inputs"].is_object());
    let mc = &doc["envelope"]["mohr_coulomb"];
    for key in [
        "ucs_pa",
        "n",
        "friction_coefficient",
        "friction_angle_deg",
        "cohesion_pa",
        "r2",
    ] {
        assert!(mc[key].is_number(), "envelope.mohr_coulomb.{key}");
    }
    assert_eq!(mc["method"], "least_squares_sigma1_sigma3");
    assert_eq!(mc["ucs_ci95_pa"].as_array().unwrap().len(), 2);
    assert_eq!(mc["n_ci95"].as_array().unwrap().len(), 2);
    let hb = &doc["envelope"]["hoek_brown"];
    assert_eq!(hb["method"], "hoek_linear_regression");
    assert!(hb["sigma_ci_pa"].is_number() && hb["mi"].is_number() && hb["warnings"].is_array());
}

#[test]
fn analyze_table_speaks_the_chosen_unit() {
    let out = triax(&["analyze", "lab_data/hydrostone", "--units", "PSI"]);
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(
        table.contains("sigma3 (psi)") && table.contains("UCS 58") && table.contains("E (ksi)"),
        "{table}"
    );
    // File names, not whole paths, name the tests; the E method is stated.
    assert!(
        table.contains("\nhydrostone_300psi.txt ") && !table.contains("lab_data/"),
        "{table}"
    );
    assert!(table.contains("E, nu: linear_auto"), "{table}");
    // Warnings speak the chosen unit too (the cohesion caveat names the UCS in psi).
    assert!(
        table.contains("least-squares UCS is 58") && !table.contains("MPa"),
        "{table}"
    );
    // Standard error: one line per file saying which column became which channel...
    let notes = String::from_utf8(out.stderr).unwrap();
    let files = std::fs::read_dir("lab_data/hydrostone")
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "txt")
        })
        .count();
    assert_eq!(
        notes.lines().filter(|l| l.contains("rows;")).count(),
        files,
        "{notes}"
    );
    assert!(notes.contains("axial_force `Load (lbf)` [lbf]"), "{notes}");
    // ... the reasons with --verbose, nothing but warnings with --quiet.
    let verbose = triax(&["analyze", "lab_data/hydrostone", "--verbose"]);
    let notes = String::from_utf8(verbose.stderr).unwrap();
    assert!(
        notes.contains("`Load (lbf)` -> axial_force [lbf]"),
        "{notes}"
    );
    let quiet = triax(&["analyze", "lab_data/hydrostone", "--quiet"]);
    let notes = String::from_utf8(quiet.stderr).unwrap();
    assert!(notes.lines().all(|l| l.contains("warning")), "{notes}");
}

#[test]
fn analyze_flags_win_over_the_file_and_hint_at_what_was_meant() {
    let file = "lab_data/hydrostone/hydrostone_300psi.txt";
    let out = triax(&["analyze", file, "--confining", "1000psi", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s3 = doc["tests"][0]["confining_pressure_pa"].as_f64().unwrap();
    assert!(
        (s3 / 6_894_757.293_168_361 - 1.0).abs() < 1e-12,
        "sigma3 {s3}"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the given confining pressure 6.895 MPa is used"),
        "{stderr}"
    );
    for (args, hint) in [
        (&["--confining", "300"][..], "e.g. `300 psi`"),
        (&["--unit", "psi"][..], "`--units psi|mpa`"),
        (
            &["--confining=-300psi"][..],
            "`-300psi` must not be negative",
        ),
    ] {
        let out = triax(&[&["analyze", file][..], args].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && stderr.contains(hint),
            "{args:?}: {stderr}"
        );
    }
    let comma = triax(&["analyze", file, "--diameter", "25,4mm", "--json"]);
    assert!(
        comma.status.success(),
        "{}",
        String::from_utf8_lossy(&comma.stderr)
    );
}

#[test]
fn fit_reads_a_peak_table_with_units_in_the_header() {
    let dir = std::env::temp_dir().join(format!("triax_cli_fit_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("peaks.csv");
    // RSData tutorial 3 (docs: labdata reference, section 5).
    std::fs::write(
        &path,
        "sigma3 (MPa),sigma1 (MPa)\n0,15\n3,28\n5,49\n16,84\n27.5,102\n",
    )
    .unwrap();
    let out = triax(&["fit", path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ucs = doc["envelope"]["mohr_coulomb"]["ucs_pa"].as_f64().unwrap();
    assert!((ucs / 23.4e6 - 1.0).abs() < 0.003, "UCS {ucs}");
    // The points read are echoed in the chosen unit; --report writes the envelope page.
    let report = dir.join("report");
    let out = triax(&[
        "fit",
        path.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("5 points") && stderr.contains("sigma3 27.5 MPa, sigma1 102 MPa"),
        "{stderr}"
    );
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), 1, "the envelope");
    assert!(report.join("envelope.svg").is_file() && !report.join("stress_strain.svg").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_an_error_line_naming_file_and_line() {
    let dir = std::env::temp_dir().join(format!("triax_cli_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.csv");
    std::fs::write(&path, "Load (lbf),Disp (in)\n1,0.001\n2,oops\n").unwrap();
    let out = triax(&[
        "analyze",
        path.to_str().unwrap(),
        "--diameter",
        "1in",
        "--height",
        "2in",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with("error: ") && err.contains("bad.csv:3"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for (flag, bad) in [
        ("--diameter", "--diameter=1psi"),
        ("--diameter", "--diameter=-1in"),
        ("--height", "--height=0mm"),
        ("--confining", "--confining=-300psi"),
    ] {
        let out = triax(&["analyze", "lab_data/hydrostone", bad]);
        assert_eq!(out.status.code(), Some(1), "{bad}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(&format!("parameter `{flag}`")), "{bad}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn import_warnings_and_conventions_reach_the_user() {
    // Nothing is dropped silently: a NaN row and a duplicated row are reported on standard
    // error and in the JSON, and the sign convention applied is stated.
    let dir = std::env::temp_dir().join(format!("triax_cli_warn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("nan.csv");
    std::fs::write(
        &path,
        "Load (lbf),Disp (in)\n0,0\n1,0.001\nNaN,0.002\n3,0.003\n3,0.003\n2,0.004\n",
    )
    .unwrap();
    let file = path.to_str().unwrap();
    let out = triax(&[
        "analyze",
        file,
        "--diameter",
        "1in",
        "--height",
        "2in",
        "--confining",
        "1psi",
        "--json",
        "--verbose",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("dropped 1 rows") && stderr.contains("lines 4"),
        "{stderr}"
    );
    assert!(stderr.contains("duplicated"), "{stderr}");
    assert!(
        stderr.contains("convention: axial_force: compression positive"),
        "{stderr}"
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings = doc["tests"][0]["warnings"].to_string();
    assert!(warnings.contains("dropped 1 rows"), "{warnings}");
    let channels = doc["tests"][0]["channels"].as_array().unwrap();
    assert!(
        channels
            .iter()
            .any(|c| c["column"] == "Load (lbf)" && c["channel"] == "axial_force")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scenes_that_cannot_run_are_refused_before_they_start_naming_the_parameter() {
    let dir = std::env::temp_dir().join(format!("triax_cli_refuse_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/study_tiny_scene.toml"),
    )
    .unwrap();
    let cases = [
        (
            "particles = 250",
            "particles = 1000000000000",
            "specimen.particles",
        ),
        ("kn = 2e7", "kn = 1e300", "materials.hydrostone.kn"),
        (
            "confining = \"300 psi\"",
            "confining = \"1e30 psi\"",
            "loading.confining",
        ),
    ];
    for (from, to, parameter) in cases {
        let scene = dir.join("scene.toml");
        assert!(base.contains(from), "{from}");
        std::fs::write(&scene, base.replace(from, to)).unwrap();
        let start = std::time::Instant::now();
        let out = triax(&[
            "simulate",
            scene.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--quiet",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{to}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(parameter),
            "{to}: {err}"
        );
        // Refused at validation, not after a run: well under a second.
        assert!(
            start.elapsed().as_secs_f64() < 5.0,
            "{to}: {:?}",
            start.elapsed()
        );
    }
}

#[test]
fn simulate_help_says_what_each_kind_of_scene_writes() {
    let out = triax(&["simulate", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    let free = help.find("free scenes").expect("a line on free scenes");
    let triaxial = help
        .find("triaxial scenes")
        .expect("a line on triaxial scenes");
    let (free, triaxial) = (&help[free..triaxial], &help[triaxial..]);
    for file in ["history.csv", "contacts.csv", "cracks.csv", "summary.json"] {
        assert!(free.contains(file), "free: {file} in {help}");
    }
    for file in [
        "curve.csv",
        "summary.json",
        "monitor.csv",
        "packing.txt",
        "report/",
        "snapshots.pvd",
    ] {
        assert!(triaxial.contains(file), "triaxial: {file} in {help}");
    }
    assert!(!triaxial.contains("history.csv"), "{help}");
}

#[test]
fn simulate_into_a_file_says_it_is_a_file_not_a_folder() {
    let dir = std::env::temp_dir().join(format!("triax_cli_out_file_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("taken.txt");
    std::fs::write(&file, "not a folder\n").unwrap();
    for out in [file.clone(), file.join("inside")] {
        let run = triax(&[
            "simulate",
            "tests/fixtures/study_tiny_scene.toml",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{err}");
        let named = format!("{} is a file, not a folder", file.display());
        assert!(
            err.starts_with("error: ")
                && (err.contains(&named)
                    || err.contains(&format!("{}: is a file, not a folder", file.display())))
                && !err.contains("os error"),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_command_exits_1_on_bad_input_and_2_on_a_bad_command_line() {
    let missing = "no_such_scene.toml";
    for (args, names) in [
        (
            &["simulate", missing, "--out", "/tmp/triax-none"][..],
            missing,
        ),
        (
            &["fidelity", missing, "--out", "/tmp/triax-none"][..],
            missing,
        ),
        (&["study", missing, "--out", "/tmp/triax-none"][..], missing),
        (
            &["calibrate", missing, "--out", "/tmp/triax-none"][..],
            missing,
        ),
        (
            &["synth", "--preset", "granite", "--out", "/tmp/triax-none"][..],
            "granite",
        ),
        (&["bench", "--threads", "0"][..], "--threads"),
        (&["fit", missing][..], missing),
        (&["analyze", missing][..], missing),
    ] {
        let out = triax(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(names),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    for args in [
        &["analyze"][..],
        &["simulate", "--no-such-flag"],
        &["bench", "--threads", "two"],
    ] {
        let out = triax(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--help"),
            "{args:?}"
        );
    }
}

#[test]
fn bench_reuses_a_packing_file_to_the_bit_and_names_a_bad_one() {
    let dir = std::env::temp_dir().join(format!("triax-bench-packing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("sand_200.txt");
    let _ = std::fs::remove_file(&file);
    let path = file.to_str().unwrap();
    let args = [
        "bench",
        "--scene",
        "sand",
        "--particles",
        "200",
        "--steps",
        "20",
        "--packing",
        path,
        "--json",
    ];
    let run = || {
        let out = triax(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // The progress bar draws only on a terminal: nothing goes into a pipe.
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    // The first run makes the packing and writes it; the second reads it back.
    let made = run();
    let text = std::fs::read_to_string(&file).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with(
            "# triax bench packing: scene sand, 200 particles, seed 1, genesis input "
        ),
        "{header}"
    );
    let balls = made["particles"].as_u64().unwrap() as usize;
    assert_eq!(
        text.lines().count(),
        2 + balls,
        "two header lines, a line per ball"
    );
    let read = run();
    for key in ["lateral_stress", "axial_strain", "contacts_per_particle"] {
        assert!(made[key].is_number(), "{key}");
        assert_eq!(made[key], read[key], "{key}");
    }
    // A packing made for another scene or size is refused, and so is one with another
    // number of balls or a ball outside the specimen; the error names the file.
    let mut lines: Vec<&str> = text.lines().collect();
    lines[2] = "1 0 1e-2 5e-4";
    let outside = lines.join("\n");
    for (text, names) in [
        (text.replace("200 particles", "2000 particles"), "line 1"),
        (format!("{header}\n1 1 1 5e-4\n"), "1 balls, not 200"),
        (text.replacen("\n-", "\n9e-3 0 1 5e-4\n-", 1), "201 balls"),
        (outside, "particle 1 "),
    ] {
        std::fs::write(&file, text).unwrap();
        let out = triax(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(path) && err.contains(names), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
