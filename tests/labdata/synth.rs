//! The synthetic generator: Mohr-Coulomb peaks exactly, a linear portion of slope E with
//! Poisson's ratio nu, files that import back to the record, determinism, and lab_data/ in
//! sync with the generator.

use std::path::Path;
use triax::analysis::result::ModulusMethod;
use triax::analysis::{AnalysisProfile, analyze};
use triax::labdata::synth::{
    PRESETS, SynthSpec, preset, preset_readme, synth_record, write_load_frame_file,
};
use triax::labdata::{ImportOptions, import_bytes};
use triax::record::Channel;
use triax::units::PSI;

fn noiseless(spec: &SynthSpec) -> SynthSpec {
    SynthSpec {
        noise_fraction: 0.0,
        ..spec.clone()
    }
}

#[test]
fn preset_peaks_follow_mohr_coulomb_before_noise() {
    for name in PRESETS {
        for (file, spec) in preset(name).unwrap() {
            spec.validate().unwrap();
            let r = synth_record(&noiseless(&spec));
            let q_max = r
                .channel(Channel::DeviatorStress)
                .unwrap()
                .iter()
                .copied()
                .fold(f64::MIN, f64::max);
            // n from the friction angle, an independent closed form: n = (1 + sin phi)/(1 - sin phi).
            let phi = spec.friction_coefficient.atan();
            let n = (1.0 + phi.sin()) / (1.0 - phi.sin());
            let expected = n * spec.confining_pa + spec.ucs_pa;
            let sigma1 = q_max + spec.confining_pa;
            assert!(
                (sigma1 - expected).abs() <= 1e-9 * expected,
                "{file}: {sigma1} vs {expected}"
            );
        }
    }
}

#[test]
fn hydrostone_n_matches_the_seed_parameters() {
    // f = 0.56: sqrt(1.3136) = 1.1461239, n = 1.7061239^2 = 2.910859 (hand calculation, 7 digits).
    let n = SynthSpec::default().n();
    assert!((n - 2.910_859).abs() < 1e-6, "{n}");
}

#[test]
fn linear_portion_has_slope_e_and_poisson_nu() {
    for name in PRESETS {
        let (_, spec) = preset(name).unwrap().remove(0);
        let spec = noiseless(&spec);
        let r = synth_record(&spec);
        let q = r.channel(Channel::DeviatorStress).unwrap();
        let ea = r.channel(Channel::AxialStrain).unwrap();
        let er = r.channel(Channel::RadialStrain).unwrap();
        let stage = r.channel(Channel::Stage).unwrap();
        let e0 = spec.confining_pa * (1.0 - 2.0 * spec.poisson_ratio) / spec.youngs_modulus_pa;
        let (start, end) = spec.linear_portion();
        let rows: Vec<usize> = (0..q.len())
            .filter(|&i| stage[i] == 2.0 && ea[i] - e0 >= start && ea[i] - e0 <= end)
            .collect();
        assert!(
            rows.len() > 50,
            "{name}: only {} rows in the linear portion",
            rows.len()
        );
        let (a, b) = (rows[0], *rows.last().unwrap());
        let modulus = (q[b] - q[a]) / (ea[b] - ea[a]);
        let poisson = -(er[b] - er[a]) / (ea[b] - ea[a]);
        // Exact formulas in f64: a few ulps, amplified by the strain difference (1e-9 is ample).
        assert!(
            (modulus / spec.youngs_modulus_pa - 1.0).abs() < 1e-9,
            "{name}: E {modulus}"
        );
        assert!(
            (poisson - spec.poisson_ratio).abs() < 1e-9,
            "{name}: nu {poisson}"
        );
        // The crack-closure part is softer: concave up.
        let first = (0..q.len()).find(|&i| stage[i] == 2.0).unwrap();
        let secant = (q[a] - q[first]) / (ea[a] - ea[first]);
        assert!(
            secant < 0.75 * spec.youngs_modulus_pa,
            "{name}: secant {secant}"
        );
    }
}

#[test]
fn load_frame_file_imports_back_to_the_record() {
    let spec = preset("hydrostone").unwrap().remove(1).1;
    let text = write_load_frame_file(&spec);
    let imported = import_bytes(
        Path::new("h.txt"),
        text.as_bytes(),
        &ImportOptions::default(),
    )
    .unwrap();
    let record = synth_record(&spec);
    assert_eq!(imported.len(), record.len());
    assert!((imported.specimen.diameter_m.unwrap() - spec.diameter_m).abs() < 1e-15);
    assert!((imported.confining_pressure_pa.unwrap() - 500.0 * PSI).abs() < 1e-9);
    let peak = |r: &triax::record::Record| {
        r.channel(Channel::DeviatorStress)
            .unwrap()
            .iter()
            .copied()
            .fold(f64::MIN, f64::max)
    };
    // Loads are written to 1e-4 lbf on ~5000 lbf: 1e-7 relative is well above the rounding.
    assert!((peak(&imported) / peak(&record) - 1.0).abs() < 1e-7);
    // Written precision: displacement 1e-9 in over 2 in, radial strain 1e-7 %, confining
    // 1e-4 psi, stage exact; the tolerances are half a last digit, rounded up.
    let tolerances = [
        (Channel::AxialStrain, 3e-10),
        (Channel::RadialStrain, 6e-10),
        (Channel::ConfiningPressure, 0.6e-4 * PSI),
        (Channel::Stage, 0.0),
    ];
    for (channel, tolerance) in tolerances {
        let a = imported.channel(channel).unwrap();
        let b = record.channel(channel).unwrap();
        let worst = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst <= tolerance, "{channel}: {worst}");
    }
    assert!(
        !imported.warnings.iter().any(|w| w.contains("not imported")),
        "{:?}",
        imported.warnings
    );
}

#[test]
fn same_seed_same_record_other_seed_other_noise() {
    let spec = SynthSpec::default();
    assert_eq!(write_load_frame_file(&spec), write_load_frame_file(&spec));
    let other = SynthSpec {
        seed: 2,
        ..spec.clone()
    };
    assert_ne!(synth_record(&spec).channels, synth_record(&other).channels);
}

#[test]
fn bad_presets_and_parameters_name_themselves() {
    let e = preset("granite").unwrap_err().to_string();
    assert!(e.contains("--preset") && e.contains("hydrostone"), "{e}");
    let e = SynthSpec {
        poisson_ratio: 0.7,
        ..SynthSpec::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("poisson"), "{e}");
}

#[test]
fn lab_data_folders_match_the_generator() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("lab_data");
    for name in PRESETS {
        let dir = root.join(name);
        for (file, spec) in preset(name).unwrap() {
            let on_disk = std::fs::read_to_string(dir.join(&file))
                .unwrap_or_else(|e| panic!("{name}/{file}: {e}"));
            assert!(
                on_disk == write_load_frame_file(&spec),
                "lab_data/{name}/{file} is stale; regenerate it"
            );
        }
        let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
        assert_eq!(readme, preset_readme(name).unwrap());
        assert!(readme.contains("GENERATED") && readme.contains(&format!("--preset {name}")));
    }
}

#[test]
fn analyze_hydrostone_folder_recovers_the_seed_properties() {
    // `triax analyze lab_data/hydrostone` recovers the generator's UCS 5846 psi, f 0.56 and
    // E 900,000 psi (the source study, section 3.2) to what the records' load noise (sd 0.05 %
    // of the peak) allows: each recorded maximum sits about 3 sd (0.15 %) high, which the
    // envelope's intercept carries (measured +0.18 %; bound 0.5 %); the slope over sigma3 2-7
    // MPa moves by the noise's spread between the peaks, a few thousandths of n, under 0.001 in
    // f (measured 0.0007; bound 0.003); E is a least-squares slope over ~600 rows of that noise
    // (measured within 0.05 %; bound 0.5 %). A failure means the pipeline (import, reduction,
    // linear-portion search, fit) is off, not the data.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("lab_data/hydrostone");
    let records = triax::labdata::import_path(&dir, &ImportOptions::default())
        .unwrap()
        .records;
    assert_eq!(records.len(), 4);
    let (_, analysis) = analyze(&records, &AnalysisProfile::default()).unwrap();
    let mc = analysis.envelope.mohr_coulomb.as_ref().unwrap();
    assert!(
        (mc.ucs_pa / (5846.0 * PSI) - 1.0).abs() < 0.005,
        "UCS {} psi",
        mc.ucs_pa / PSI
    );
    assert!(
        (mc.friction_coefficient - 0.56).abs() < 0.003,
        "f {}",
        mc.friction_coefficient
    );
    for test in &analysis.tests {
        let e = test
            .youngs_modulus
            .iter()
            .find(|m| m.method == ModulusMethod::LinearAuto)
            .unwrap();
        assert!(
            (e.value_pa / (900_000.0 * PSI) - 1.0).abs() < 0.005,
            "{}: E {} psi",
            test.source,
            e.value_pa / PSI
        );
    }
}
