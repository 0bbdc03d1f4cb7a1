//! Bad and extreme input: every case gives a result without NaN or a clear error (never a
//! panic): empty and constant curves, no post-peak part, a single test, 5 % noise, 1 M rows.

use super::{curve, path};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use triax::analysis::properties::{PropertyOptions, test_properties};
use triax::analysis::result::{Analysis, Curve, ModulusMethod, TestResult};
use triax::analysis::{AnalysisProfile, analyze, analyze_curves};
use triax::record::{Channel, Record, Specimen};

const MPA: f64 = 1e6;

/// Every number of a test result is finite.
fn assert_finite(t: &TestResult) {
    let mut all = vec![
        t.peak.deviator_stress_pa,
        t.peak.sigma1_pa,
        t.peak.axial_strain,
        t.confining_pressure_pa,
    ];
    all.extend(
        t.youngs_modulus
            .iter()
            .chain(&t.unloading_moduli)
            .map(|m| m.value_pa),
    );
    all.extend(t.poisson_ratio.iter().map(|p| p.value));
    all.extend(t.brittleness.iter().filter_map(|b| b.value));
    all.extend(t.residual.deviator_stress_pa);
    all.extend(t.crack_damage_pa);
    assert!(all.iter().all(|v| v.is_finite()), "{t:?}");
}

fn assert_analysis_finite(a: &Analysis) {
    a.tests.iter().for_each(assert_finite);
    let e = &a.envelope;
    for mc in e.mohr_coulomb.iter().chain(&e.mohr_coulomb_alternatives) {
        let v = [
            mc.ucs_pa,
            mc.n,
            mc.friction_angle_deg,
            mc.cohesion_pa,
            mc.r2,
            mc.friction_coefficient,
        ];
        assert!(v.iter().all(|x| x.is_finite()), "{mc:?}");
    }
    for hb in e.hoek_brown.iter().chain(&e.hoek_brown_alternatives) {
        assert!(
            hb.sigma_ci_pa.into_iter().chain(hb.mi).all(f64::is_finite),
            "{hb:?}"
        );
    }
}

fn triangle(sigma3: f64) -> Curve {
    curve(
        &path(
            &[
                (0.0, 0.0),
                (0.004, 100.0 * MPA),
                (0.006, 50.0 * MPA),
                (0.01, 50.0 * MPA),
            ],
            100,
        ),
        sigma3,
    )
}

#[test]
fn empty_constant_and_short_curves_give_clear_errors() {
    let opts = PropertyOptions::default();
    let err = test_properties(&curve(&[], 0.0), &opts)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("synthetic") && err.contains("samples"),
        "{err}"
    );
    let flat = curve(&path(&[(0.0, 5.0 * MPA), (0.01, 5.0 * MPA)], 50), 0.0);
    let err = test_properties(&flat, &opts).unwrap_err().to_string();
    assert!(err.contains("never rises"), "{err}");
    let bad = PropertyOptions {
        modulus_window: Some((0.6, 0.2)),
        ..Default::default()
    };
    let err = test_properties(&triangle(0.0), &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("modulus_window"), "{err}");
    let mut nan = triangle(0.0);
    nan.deviator_stress_pa[3] = f64::NAN;
    assert!(test_properties(&nan, &opts).is_err());
}

#[test]
fn a_record_without_post_peak_has_no_residual_and_says_why() {
    let rising = curve(&path(&[(0.0, 0.0), (0.004, 100.0 * MPA)], 100), 0.0);
    let t = test_properties(&rising, &PropertyOptions::default()).unwrap();
    assert!(t.residual.deviator_stress_pa.is_none());
    assert!(
        t.residual
            .reason
            .as_ref()
            .unwrap()
            .contains("ends at the peak")
    );
    for name in [
        "stress_drop_bishop",
        "tarasov_potvin_k",
        "tarasov_potvin_a",
        "meng_bd",
    ] {
        let b = t.brittleness.iter().find(|b| b.name == name).unwrap();
        assert!(b.value.is_none() && b.reason.is_some(), "{b:?}");
    }
    assert_finite(&t);
}

#[test]
fn a_single_test_gives_no_envelope_and_a_warning() {
    let a = analyze_curves(&[triangle(5.0 * MPA)], &PropertyOptions::default()).unwrap();
    assert!(a.envelope.mohr_coulomb.is_none());
    assert!(
        a.envelope
            .warnings
            .iter()
            .any(|w| w.contains("at least 2 tests"))
    );
    let sin_phi = a.tests[0]
        .brittleness
        .iter()
        .find(|b| b.name == "sin_phi")
        .unwrap();
    assert!(sin_phi.value.is_none() && sin_phi.reason.is_some());
    assert_analysis_finite(&a);
}

#[test]
fn envelope_indices_are_added_over_several_tests() {
    // Peaks 100 MPa deviator at sigma3 = 0, 10, 20 MPa plus 3 sigma3 each: sigma1 = 100 + 4 sigma3.
    let curves: Vec<Curve> = [0.0, 10.0, 20.0]
        .iter()
        .map(|&s3| {
            let q = 100.0 + 3.0 * s3;
            curve(
                &path(
                    &[
                        (0.0, 0.0),
                        (0.004, q * MPA),
                        (0.006, 0.5 * q * MPA),
                        (0.01, 0.5 * q * MPA),
                    ],
                    100,
                ),
                s3 * MPA,
            )
        })
        .collect();
    let props = PropertyOptions {
        tensile_strength_pa: Some(10.0 * MPA),
        ..Default::default()
    };
    let a = analyze_curves(&curves, &props).unwrap();
    let mc = a.envelope.mohr_coulomb.as_ref().unwrap();
    assert!((mc.n - 4.0).abs() < 1e-9 && (mc.ucs_pa - 100.0 * MPA).abs() < 1e-3);
    for t in &a.tests {
        let sin_phi = t
            .brittleness
            .iter()
            .find(|b| b.name == "sin_phi")
            .unwrap()
            .value
            .unwrap();
        assert!((sin_phi - 3.0 / 5.0).abs() < 1e-12); // (n - 1)/(n + 1)
        let b1 = t
            .brittleness
            .iter()
            .find(|b| b.name == "hucka_das_b1")
            .unwrap()
            .value
            .unwrap();
        assert!((b1 - 10.0).abs() < 1e-9);
    }
    assert_analysis_finite(&a);
}

#[test]
fn five_percent_noise_still_gives_finite_properties() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let noise = Normal::new(0.0, 0.05 * 100.0 * MPA).unwrap();
    let mut c = curve(
        &path(
            &[
                (0.0, 0.0),
                (0.004, 100.0 * MPA),
                (0.006, 50.0 * MPA),
                (0.01, 50.0 * MPA),
            ],
            2000,
        ),
        0.0,
    );
    c.deviator_stress_pa
        .iter_mut()
        .for_each(|q| *q += noise.sample(&mut rng));
    let t = test_properties(&c, &PropertyOptions::default()).unwrap();
    assert_finite(&t);
    // The noise is 5 % of peak: over a 20 %-of-peak window (~160 samples, 0.08 % strain) the
    // slope's standard error is about 7 %, so 25 % is 3.5 of them; the peak, the maximum of
    // ~6000 noisy samples, sits about 3.5 sigma (17 %) above the curve.
    let e = t
        .youngs_modulus
        .iter()
        .find(|m| m.method == ModulusMethod::LinearAuto)
        .unwrap()
        .value_pa;
    assert!((e / 25e9 - 1.0).abs() < 0.25, "E = {e}");
    eprintln!(
        "5 % noise: linear_auto E = {e:e} Pa, window {:?}, loops {}",
        t.youngs_modulus
            .iter()
            .map(|m| (m.method, m.window.lower, m.window.upper, m.value_pa))
            .collect::<Vec<_>>(),
        t.unloading_moduli.len()
    );
    // Noise on q alone is no unload-reload loop: a loop needs the strain to go back.
    assert!(t.unloading_moduli.is_empty());
    assert!((t.peak.deviator_stress_pa / (100.0 * MPA) - 1.0).abs() < 0.25);
}

#[test]
fn a_million_rows_are_analysed() {
    let n = 1_000_000;
    let d = 0.05;
    let a0 = std::f64::consts::PI / 4.0 * d * d;
    let pts = path(
        &[
            (0.0, 0.0),
            (0.004, 100.0 * MPA),
            (0.006, 50.0 * MPA),
            (0.01, 50.0 * MPA),
        ],
        n / 3,
    );
    let rec = Record {
        source: "big.csv".into(),
        specimen: Specimen {
            diameter_m: Some(d),
            height_m: Some(0.1),
            membrane_thickness_m: None,
        },
        confining_pressure_pa: Some(0.0),
        channels: [
            (
                Channel::AxialDisplacement,
                pts.iter().map(|p| p.0 * 0.1).collect(),
            ),
            (Channel::AxialForce, pts.iter().map(|p| p.1 * a0).collect()),
            (
                Channel::RadialStrain,
                pts.iter().map(|p| -0.25 * p.0).collect(),
            ),
        ]
        .into_iter()
        .collect(),
        ..Record::default()
    };
    let (curves, a) = analyze(&[rec], &AnalysisProfile::default()).unwrap();
    assert!(
        curves[0].axial_strain.len() > 900_000,
        "rows kept: {}",
        curves[0].axial_strain.len()
    );
    assert_analysis_finite(&a);
    assert!((a.tests[0].peak.deviator_stress_pa / (100.0 * MPA) - 1.0).abs() < 1e-9);
}

#[test]
fn constant_strain_gives_reasons_not_nan() {
    // The strain gauge is stuck at 0: no modulus, no strain-based index, yet a peak.
    let mut c = triangle(0.0);
    c.axial_strain.iter_mut().for_each(|e| *e = 0.0);
    let t = test_properties(&c, &PropertyOptions::default()).unwrap();
    assert_finite(&t);
    assert!(t.youngs_modulus.is_empty() && !t.warnings.is_empty());
    let ratio = t
        .brittleness
        .iter()
        .find(|b| b.name == "hucka_das_strain_ratio")
        .unwrap();
    assert!(ratio.value.is_none() && ratio.reason.is_some());
}

#[test]
fn record_errors_name_the_source() {
    let rec = Record {
        source: "short.csv".into(),
        channels: [
            (Channel::AxialStrain, vec![0.0, 0.1, 0.2]),
            (Channel::DeviatorStress, vec![0.0, 1.0]),
        ]
        .into_iter()
        .collect(),
        ..Record::default()
    };
    let err = analyze(&[rec], &AnalysisProfile::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("short.csv") && err.contains("samples"),
        "{err}"
    );
}

#[test]
fn a_class_two_snap_back_has_a_positive_post_peak_modulus() {
    // Peak 100 MPa at 0.4 %, snap-back to 50 MPa at 0.35 % (M = +100 GPa), then flat to 0.6 %.
    let knots = [
        (0.0, 0.0),
        (0.004, 100.0 * MPA),
        (0.0035, 50.0 * MPA),
        (0.006, 50.0 * MPA),
    ];
    let t = test_properties(&curve(&path(&knots, 200), 0.0), &PropertyOptions::default()).unwrap();
    let k = t
        .brittleness
        .iter()
        .find(|b| b.name == "tarasov_potvin_k")
        .unwrap()
        .value
        .unwrap();
    // E = 25 GPa: K = (100 - 25)/100 between 0 and 1, Class II.
    assert!((k - 0.75).abs() < 1e-9, "{k}");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let curves: Vec<Curve> = (0..6).map(|k| triangle(k as f64 * 2.0 * MPA)).collect();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| analyze_curves(&curves, &PropertyOptions::default()).unwrap())
    };
    assert_eq!(run(1), run(4));
}
