//! Per-test properties on piecewise-linear curves whose slopes, areas and thresholds are
//! known by hand: moduli by each method, Poisson's ratio, residual, unloading modulus, crack
//! damage and each brittleness index. Exact data: tolerances are round-off (1e-9 relative)
//! unless a sampling step enters, as stated.

use super::{curve, path};
use triax::analysis::properties::{PropertyOptions, test_properties};
use triax::analysis::result::{ModulusMethod, TestResult};

const MPA: f64 = 1e6;
const GPA: f64 = 1e9;

fn close(a: f64, b: f64, rel: f64) {
    assert!((a - b).abs() <= rel * b.abs(), "{a} vs {b}");
}

/// Toe 10 GPa to 10 MPa, 30 GPa to the 100 MPa peak at 0.4 %, drop at -40 GPa to 60 MPa,
/// flat residual to 0.8 %. Radial strain: -0.1 ea on the toe, slope -0.3 to 80 MPa, -0.8 above.
fn rock() -> triax::analysis::result::Curve {
    let e80 = 0.001 + 70.0 / 30_000.0;
    let knots = [
        (0.0, 0.0),
        (0.001, 10.0 * MPA),
        (e80, 80.0 * MPA),
        (0.004, 100.0 * MPA),
        (0.005, 60.0 * MPA),
        (0.008, 60.0 * MPA),
    ];
    let pts = path(&knots, 500);
    let mut c = curve(&pts, 5.0 * MPA);
    let er: Vec<f64> = c
        .axial_strain
        .iter()
        .map(|&e| {
            let r80 = -0.0001 - 0.3 * (e80 - 0.001);
            if e <= 0.001 {
                -0.1 * e
            } else if e <= e80 {
                -0.0001 - 0.3 * (e - 0.001)
            } else {
                r80 - 0.8 * (e - e80)
            }
        })
        .collect();
    c.volumetric_strain = Some(
        c.axial_strain
            .iter()
            .zip(&er)
            .map(|(a, r)| a + 2.0 * r)
            .collect(),
    );
    c.radial_strain = Some(er);
    c
}

fn modulus(t: &TestResult, m: ModulusMethod) -> f64 {
    t.youngs_modulus
        .iter()
        .find(|x| x.method == m)
        .unwrap()
        .value_pa
}

fn index(t: &TestResult, name: &str) -> Option<f64> {
    t.brittleness.iter().find(|b| b.name == name).unwrap().value
}

#[test]
fn moduli_and_poisson_on_a_piecewise_linear_curve() {
    let opts = PropertyOptions {
        modulus_window: Some((0.2, 0.6)),
        ..Default::default()
    };
    let t = test_properties(&rock(), &opts).unwrap();
    close(t.peak.deviator_stress_pa, 100.0 * MPA, 1e-12);
    close(t.peak.sigma1_pa, 105.0 * MPA, 1e-12);
    close(t.peak.axial_strain, 0.004, 1e-12);
    close(modulus(&t, ModulusMethod::Tangent50), 30.0 * GPA, 1e-9);
    close(modulus(&t, ModulusMethod::Window), 30.0 * GPA, 1e-9);
    close(modulus(&t, ModulusMethod::LinearAuto), 30.0 * GPA, 1e-9);
    // Secant to 50 MPa, reached at ea = 0.001 + 40/30000.
    let e50 = 0.001 + 40.0 / 30_000.0;
    close(modulus(&t, ModulusMethod::Secant50), 50.0 * MPA / e50, 1e-9);
    let auto = t
        .youngs_modulus
        .iter()
        .find(|m| m.method == ModulusMethod::LinearAuto)
        .unwrap();
    assert!(
        auto.window.lower >= 0.1 - 1e-9 && auto.window.upper >= 0.6,
        "{:?}",
        auto.window
    );
    let nu = |m| {
        t.poisson_ratio
            .iter()
            .find(|p| p.method == m)
            .unwrap()
            .value
    };
    close(nu(ModulusMethod::Tangent50), 0.3, 1e-9);
    close(nu(ModulusMethod::Window), 0.3, 1e-9);
    close(
        nu(ModulusMethod::Secant50),
        (0.0001 + 0.3 * 40.0 / 30_000.0) / e50,
        1e-9,
    );
    // Volumetric strain turns at 80 MPa (slope 1 - 0.6 > 0 below, 1 - 1.6 < 0 above); the knot
    // is a sample, so the threshold is exact.
    close(t.crack_damage_pa.unwrap(), 80.0 * MPA, 1e-9);
    close(t.residual.deviator_stress_pa.unwrap(), 60.0 * MPA, 1e-9);
    assert!(t.unloading_moduli.is_empty());
}

#[test]
fn brittleness_indices_match_hand_calculations() {
    let opts = PropertyOptions {
        tensile_strength_pa: Some(10.0 * MPA),
        ..Default::default()
    };
    let t = test_properties(&rock(), &opts).unwrap();
    close(index(&t, "stress_drop_bishop").unwrap(), 0.4, 1e-9);
    // Post-peak modulus M = (60 - 100) MPa / 0.1 % = -40 GPa; E = 30 GPa.
    close(
        index(&t, "tarasov_potvin_k").unwrap(),
        (-40.0 - 30.0) / -40.0,
        1e-9,
    );
    close(index(&t, "tarasov_potvin_a").unwrap(), 30.0 / -40.0, 1e-9);
    close(
        index(&t, "meng_bd").unwrap(),
        0.4 * 40_000f64.log10() / 10.0,
        1e-9,
    );
    // Elastic strain 100 MPa / 30 GPa over 0.4 %; energies: 5 kJ/m^3 toe + 165 kJ/m^3, elastic
    // 100^2/(2 * 30000) MJ/m^3.
    close(
        index(&t, "hucka_das_strain_ratio").unwrap(),
        (100.0 / 30_000.0) / 0.004,
        1e-9,
    );
    close(
        index(&t, "hucka_das_energy_ratio").unwrap(),
        (1e16 / 6e10) / 170_000.0,
        1e-9,
    );
    close(index(&t, "strain_at_peak").unwrap(), 0.004, 1e-12);
    // Confined test: B1/B2 wait for the envelope UCS.
    let b1 = t
        .brittleness
        .iter()
        .find(|b| b.name == "hucka_das_b1")
        .unwrap();
    assert!(b1.value.is_none() && b1.reason.as_ref().unwrap().contains("confined"));
    assert!(index(&t, "rickman").is_some());
    let mut unconfined = rock();
    unconfined.confining_pressure_pa = 0.0;
    let u = test_properties(&unconfined, &opts).unwrap();
    close(index(&u, "hucka_das_b1").unwrap(), 10.0, 1e-12);
    close(index(&u, "hucka_das_b2").unwrap(), 90.0 / 110.0, 1e-12);
    assert!(t.brittleness.len() >= 9);
}

#[test]
fn unloading_modulus_of_a_loop_and_loading_moduli_without_it() {
    // 30 GPa to 60 MPa, unload to 20 MPa at 200 GPa, reload, on to a 90 MPa peak, drop.
    let knots = [
        (0.0, 0.0),
        (0.002, 60.0 * MPA),
        (0.0018, 20.0 * MPA),
        (0.002, 60.0 * MPA),
        (0.003, 90.0 * MPA),
        (0.0035, 40.0 * MPA),
    ];
    let t = test_properties(&curve(&path(&knots, 200), 0.0), &PropertyOptions::default()).unwrap();
    assert_eq!(t.unloading_moduli.len(), 1);
    close(t.unloading_moduli[0].value_pa, 200.0 * GPA, 1e-9);
    for m in [
        ModulusMethod::Tangent50,
        ModulusMethod::Secant50,
        ModulusMethod::LinearAuto,
    ] {
        close(modulus(&t, m), 30.0 * GPA, 1e-9);
    }
    // Hucka-Das uses the unloading modulus when a loop exists.
    close(
        index(&t, "hucka_das_strain_ratio").unwrap(),
        (90.0 / 200_000.0) / 0.003,
        1e-9,
    );
    // The record ends while the stress still drops: no residual, with the reason.
    assert!(t.residual.deviator_stress_pa.is_none());
    assert!(
        t.residual
            .reason
            .as_ref()
            .unwrap()
            .contains("still changing"),
        "{:?}",
        t.residual
    );
    assert!(index(&t, "stress_drop_bishop").is_none());
}

#[test]
fn linear_auto_keeps_smooth_toe_and_yield_out_of_its_window() {
    // A noiseless synthetic curve with a gradual crack-closure toe (concave up) and gradual
    // pre-peak yielding around an exactly linear portion of slope E and Poisson's ratio nu.
    // The linear-portion average must be E and nu to sampling precision (0.3 %), which only
    // holds if neither curved end leaks into the window.
    use triax::analysis::reduce::{ReduceOptions, reduce};
    use triax::labdata::synth::{SynthSpec, synth_record};
    let spec = SynthSpec {
        noise_fraction: 0.0,
        ..SynthSpec::default()
    };
    let curve = reduce(&synth_record(&spec), &ReduceOptions::default()).unwrap();
    let t = test_properties(&curve, &PropertyOptions::default()).unwrap();
    close(
        modulus(&t, ModulusMethod::LinearAuto),
        spec.youngs_modulus_pa,
        3e-3,
    );
    let nu = t
        .poisson_ratio
        .iter()
        .find(|p| p.method == ModulusMethod::LinearAuto)
        .unwrap()
        .value;
    close(nu, spec.poisson_ratio, 3e-3);
}
