//! Lab data at the extremes, made with `labdata::synth` (whose peaks obey Mohr-Coulomb
//! exactly and whose linear portion has slope E) and run through the import and analysis API:
//! no post-peak part, 5 % load noise, a million rows, one confining pressure only, and two
//! tests at the same confining pressure. Every analysis survives a JSON round trip unchanged,
//! which no NaN or infinity can (JSON writes both as null).

use triax::analysis::reduce::{ReduceOptions, ZeroOffset};
use triax::analysis::result::{Analysis, ModulusMethod};
use triax::analysis::{AnalysisProfile, analyze};
use triax::labdata::synth::{SynthSpec, synth_record, write_load_frame_file};
use triax::labdata::{ImportOptions, import_bytes};
use triax::record::Record;
use triax::units::PSI;

fn spec(confining_psi: f64, noise: f64, seed: u64) -> SynthSpec {
    SynthSpec {
        confining_pa: confining_psi * PSI,
        noise_fraction: noise,
        seed,
        ..SynthSpec::default()
    }
}

/// Writes the load-frame file of `spec` and imports it back.
fn imported(spec: &SynthSpec, name: &str) -> Record {
    let text = write_load_frame_file(spec);
    import_bytes(name.as_ref(), text.as_bytes(), &ImportOptions::default()).unwrap()
}

/// The analysis with the default reduction, or with no zero offset if `raw`.
fn analysis(records: &[Record], raw: bool) -> Analysis {
    let reduce = ReduceOptions {
        zero: if raw {
            ZeroOffset::None
        } else {
            ZeroOffset::Auto
        },
        ..ReduceOptions::default()
    };
    let profile = AnalysisProfile {
        reduce,
        ..AnalysisProfile::default()
    };
    let (_, a) = analyze(records, &profile).unwrap();
    let json = serde_json::to_string(&a).unwrap();
    let back: Analysis = serde_json::from_str(&json).unwrap();
    assert_eq!(back, a, "the analysis holds a NaN or an infinity");
    a
}

fn linear_e(a: &Analysis, test: usize) -> f64 {
    let e = a.tests[test]
        .youngs_modulus
        .iter()
        .find(|m| m.method == ModulusMethod::LinearAuto);
    e.expect("a linear modulus").value_pa
}

#[test]
fn a_record_cut_at_its_peak_has_no_residual_and_says_why() {
    let mut r = imported(&spec(300.0, 0.0, 1), "rising.txt");
    let q = r.channel(triax::record::Channel::DeviatorStress).unwrap();
    let peak = (0..q.len()).max_by(|&a, &b| q[a].total_cmp(&q[b])).unwrap();
    for v in r.channels.values_mut() {
        v.truncate(peak + 1);
    }
    let a = analysis(&[r], false);
    let t = &a.tests[0];
    assert!(t.residual.deviator_stress_pa.is_none());
    let why = t.residual.reason.as_deref().unwrap_or("");
    assert!(why.contains("ends at the peak"), "{why}");
    // The file prints loads to 8 significant digits (in lbf): 1e-6 covers the rounding.
    let want = spec(300.0, 0.0, 1).peak_deviator_pa();
    assert!((t.peak.deviator_stress_pa / want - 1.0).abs() < 1e-6);
}

/// How close the smoothed peak of a 5 %-noise record comes to the clean peak.
const SMOOTHED_PEAK_TOLERANCE: f64 = 0.04;

#[test]
fn five_percent_noise_keeps_peak_and_modulus_near_the_clean_values() {
    let clean = analysis(&[imported(&spec(300.0, 0.0, 1), "clean.txt")], false);
    let (q0, e0) = (clean.tests[0].peak.deviator_stress_pa, linear_e(&clean, 0));
    // A clean record has no noise and its smoothed peak is its peak (within the curvature of
    // the top over a few samples).
    let p = &clean.tests[0].peak;
    assert!(p.noise_pa < 1e-3 * q0, "clean noise {:e}", p.noise_pa);
    assert!((p.smoothed_deviator_pa / q0 - 1.0).abs() < 1e-3);
    for seed in 1..=4 {
        let noisy = imported(&spec(300.0, 0.05, seed), "noisy.txt");
        // The synthetic shear stage starts at q = 0: the raw curve needs no zeroing.
        let a = analysis(std::slice::from_ref(&noisy), true);
        let (q, e) = (a.tests[0].peak.deviator_stress_pa, linear_e(&a, 0));
        // The peak is the largest of ~300 samples within 5 % of the top, each with noise of
        // sigma = 5 % of it: the expected maximum is about 3 sigma (15 %); 20 % is 4 sigma.
        assert!(
            (q / q0 - 1.0).abs() < 0.2,
            "seed {seed}: peak {q:e} vs {q0:e}"
        );
        // The noise band: the noise estimate recovers the generator's sigma (5 % of the peak)
        // and the smoothed peak, a moving mean over 2h + 1 samples, averages it out: the
        // recorded maximum's bias of about 3 sigma falls to a few per cent.
        let p = &a.tests[0].peak;
        assert!(
            (p.noise_pa / (0.05 * q0) - 1.0).abs() < 0.15,
            "seed {seed}: noise {:e}",
            p.noise_pa
        );
        assert!(p.smoothed_deviator_pa <= q, "seed {seed}");
        assert!(
            (p.smoothed_deviator_pa / q0 - 1.0).abs() < SMOOTHED_PEAK_TOLERANCE,
            "seed {seed}: smoothed peak {:e} vs {q0:e}",
            p.smoothed_deviator_pa
        );
        assert!(
            a.tests[0]
                .warnings
                .iter()
                .any(|w| w.contains("smoothed peak")),
            "seed {seed}"
        );
        // A least-squares slope over the ~600-row linear portion: its standard error is about
        // 2 % of E; 10 % is 5 of them.
        assert!((e / e0 - 1.0).abs() < 0.1, "seed {seed}: E {e:e} vs {e0:e}");
        // The default automatic zero: the few samples up to the start (the last minimum
        // before the rise) read low by about a sigma, which a naive zero would subtract as a
        // negative offset (+13 to +22 % on these seeds). Within its noise it is no offset, so
        // the peak is the raw record's.
        let auto = analysis(&[noisy], false);
        let q_auto = auto.tests[0].peak.deviator_stress_pa;
        assert!(
            (q_auto / q - 1.0).abs() < 1e-12,
            "seed {seed}: {q_auto:e} vs raw {q:e}"
        );
        assert!(
            auto.tests[0]
                .corrections
                .iter()
                .any(|c| c.contains("within its noise")),
            "seed {seed}: {:?}",
            auto.tests[0].corrections
        );
    }
}

#[test]
fn a_million_rows_give_the_peak_of_a_decimated_copy() {
    let big = SynthSpec {
        rows: 1_000_000,
        ..spec(300.0, 0.0, 1)
    };
    let start = std::time::Instant::now();
    let full = imported(&big, "million.txt");
    assert!(full.len() > 1_000_000, "rows kept: {}", full.len());
    let mut decimated = full.clone();
    for v in decimated.channels.values_mut() {
        *v = v.iter().step_by(100).copied().collect();
    }
    let a = analysis(&[full, decimated], false);
    eprintln!(
        "1 M rows: import and analysis in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    let (qf, qd) = (
        a.tests[0].peak.deviator_stress_pa,
        a.tests[1].peak.deviator_stress_pa,
    );
    // The top of the curve is a parabola; the decimated copy samples it 100 times coarser,
    // missing the apex by at most (E / (2 strain span)) (100 h / 2)^2, under 1e-6 of the peak.
    assert!((qf / qd - 1.0).abs() < 1e-6, "{qf:e} vs {qd:e}");
    assert!((qf / big.peak_deviator_pa() - 1.0).abs() < 1e-6);
    assert!((linear_e(&a, 0) / linear_e(&a, 1) - 1.0).abs() < 1e-3);
}

#[test]
fn one_confining_pressure_gives_no_envelope_and_a_warning() {
    let records: Vec<Record> = (1..=3)
        .map(|seed| synth_record(&spec(300.0, 5e-4, seed)))
        .collect();
    let a = analysis(&records, false);
    assert!(a.envelope.mohr_coulomb.is_none() && a.envelope.hoek_brown.is_none());
    let w = &a.envelope.warnings;
    assert!(
        w.iter()
            .any(|w| w.contains("same confining pressure: no envelope")),
        "{w:?}"
    );
}

#[test]
fn two_tests_at_one_confining_pressure_still_fit_with_a_warning() {
    let s3 = [300.0, 300.0, 600.0, 1000.0];
    let records: Vec<Record> = s3.iter().map(|&p| synth_record(&spec(p, 0.0, 1))).collect();
    let a = analysis(&records, false);
    let w = &a.envelope.warnings;
    assert!(w.iter().any(|w| w.contains("same sigma3")), "{w:?}");
    // Noise-free peaks lie on sigma1 = n sigma3 + UCS exactly: the fit recovers both.
    let mc = a.envelope.mohr_coulomb.as_ref().expect("an envelope");
    let want = SynthSpec::default();
    assert!((mc.n / want.n() - 1.0).abs() < 1e-6, "n {}", mc.n);
    assert!(
        (mc.ucs_pa / want.ucs_pa - 1.0).abs() < 1e-6,
        "UCS {:e}",
        mc.ucs_pa
    );
}
