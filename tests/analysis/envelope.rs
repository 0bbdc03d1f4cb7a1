//! Envelope fits on public peak tables and the source study's hydrostone numbers. The data:
//! RSData Tutorial 3 ("Analysis of triaxial lab data", rocscience.com/help/rsdata/tutorials/
//! rock-strength-tutorials/analysis-of-triaxial-lab-data) and a four-point sandstone textbook
//! problem. The expected fits are computed independently of triax (least squares by hand from
//! the sums, quoted where they matter), to half their last digit; the non-linear Hoek-Brown fit,
//! which has no closed form, is checked as a minimum of its own cost, and exact recovery is
//! checked on points lying on known Mohr-Coulomb and Hoek-Brown curves.

use triax::analysis::envelope::{fit_envelope, friction_angle_deg, n_from_friction};
use triax::analysis::result::FailurePoint;
use triax::units::PSI;

const MPA: f64 = 1e6;

fn points(s3: &[f64], s1: &[f64], unit: f64) -> Vec<FailurePoint> {
    s3.iter()
        .zip(s1)
        .enumerate()
        .map(|(i, (a, b))| FailurePoint {
            source: format!("row {i}"),
            sigma3_pa: a * unit,
            sigma1_pa: b * unit,
        })
        .collect()
}

fn close(value: f64, expected: f64, half_digit: f64) {
    assert!(
        (value - expected).abs() <= half_digit,
        "{value} vs {expected} +- {half_digit}"
    );
}

#[test]
fn rsdata_tutorial_3_reproduced() {
    let env = fit_envelope(&points(
        &[0.0, 3.0, 5.0, 16.0, 27.5],
        &[15.0, 28.0, 49.0, 84.0, 102.0],
        MPA,
    ));
    let mc = env.mohr_coulomb.as_ref().unwrap();
    assert_eq!(mc.method, "least_squares_sigma1_sigma3");
    close(mc.ucs_pa / MPA, 23.4, 0.05);
    close(mc.n, 3.13, 0.005);
    // phi = asin((n-1)/(n+1)) = 31.049 deg against the table's 31.1: the published value was
    // evidently rounded from an unrounded n, so the tolerance is half a digit plus 0.001 deg.
    close(mc.friction_angle_deg, 31.1, 0.051);
    close(mc.cohesion_pa / MPA, 6.6, 0.05);
    // The interval is t(3 dof) = 3.182 standard errors either side.
    let ci = mc.ucs_ci95_pa.unwrap();
    let se = mc.ucs_se_pa.unwrap();
    close((ci[1] - ci[0]) / 2.0, 3.182 * se, 1e-6 * se);
    let phi = mc.friction_angle_ci95_deg.unwrap();
    assert!(phi[0] < mc.friction_angle_deg && mc.friction_angle_deg < phi[1]);
    eprintln!(
        "RSData 3 MC: UCS {:.2} +- {:.2} MPa (se), n {:.3} +- {:.3}, r2 {:.4}, phi 95% {phi:?}",
        mc.ucs_pa / MPA,
        se / MPA,
        mc.n,
        mc.n_se.unwrap(),
        mc.r2
    );
    // Tangent to the circles, by hand in s-t space (s = (s1+s3)/2, t = (s1-s3)/2):
    // Sst = 1224.35, Sss = 2289.55, tan(alpha) = 0.534755 = sin(phi), phi = 32.327 deg,
    // a = 22.65 - 0.534755 * 32.95 = 5.0298, c = a / cos(phi) = 5.9524 MPa,
    // n = (1 + sin)/(1 - sin) = 3.29880, UCS = 2 c sqrt(n) = 21.622 MPa.
    let tc = env
        .mohr_coulomb_alternatives
        .iter()
        .find(|m| m.method == "tangent_to_circles")
        .unwrap();
    close(tc.friction_angle_deg, 32.327, 0.001);
    close(tc.cohesion_pa / MPA, 5.9524, 0.0005);
    close(tc.n, 3.2988, 0.0005);
    close(tc.ucs_pa / MPA, 21.622, 0.002);
    let hb = env.hoek_brown.as_ref().unwrap();
    assert_eq!(hb.method, "hoek_linear_regression");
    close(hb.sigma_ci_pa.unwrap() / MPA, 22.4, 0.05);
    close(hb.mi.unwrap(), 9.06, 0.005);
    let nls = &env.hoek_brown_alternatives[0];
    assert_eq!(nls.method, "nonlinear_least_squares");
    close(nls.sigma_ci_pa.unwrap() / MPA, 15.6, 0.05);
    close(nls.mi.unwrap(), 14.4, 0.05);
}

/// Sum of squared sigma1 residuals of the intact Hoek-Brown criterion.
fn hb_sse(s3: &[f64], s1: &[f64], sci: f64, mi: f64) -> f64 {
    s3.iter()
        .zip(s1)
        .map(|(&a, &b)| (b - a - sci * (mi * a / sci + 1.0).max(0.0).sqrt()).powi(2))
        .sum()
}

#[test]
fn nonlinear_hoek_brown_is_a_least_squares_minimum() {
    let (s3, s1) = ([0.0, 3.0, 5.0, 16.0, 27.5], [15.0, 28.0, 49.0, 84.0, 102.0]);
    let env = fit_envelope(&points(&s3, &s1, MPA));
    let nls = &env.hoek_brown_alternatives[0];
    let (sci, mi) = (nls.sigma_ci_pa.unwrap() / MPA, nls.mi.unwrap());
    let best = hb_sse(&s3, &s1, sci, mi);
    // Below the linear regression's fit (which minimises another residual) and below every
    // neighbour 0.1 % away in either parameter.
    let linear = env.hoek_brown.as_ref().unwrap();
    let at_linear = hb_sse(
        &s3,
        &s1,
        linear.sigma_ci_pa.unwrap() / MPA,
        linear.mi.unwrap(),
    );
    assert!(best < at_linear, "{best} vs {at_linear}");
    for (ds, dm) in [(1.001, 1.0), (0.999, 1.0), (1.0, 1.001), (1.0, 0.999)] {
        let near = hb_sse(&s3, &s1, sci * ds, mi * dm);
        assert!(best <= near, "({ds}, {dm}): {best} vs {near}");
    }
}

#[test]
fn points_on_a_hoek_brown_curve_give_back_sigma_ci_and_mi() {
    // sigma1 = sigma3 + sigma_ci sqrt(mi sigma3 / sigma_ci + 1), sigma_ci = 100 MPa, mi = 12,
    // sigma3 within Hoek's range (up to 0.5 sigma_ci).
    let s3 = [0.0, 5.0, 10.0, 20.0, 35.0, 45.0];
    let s1: Vec<f64> = s3
        .iter()
        .map(|x| x + 100.0 * (12.0 * x / 100.0 + 1.0_f64).sqrt())
        .collect();
    let env = fit_envelope(&points(&s3, &s1, MPA));
    let hb = env.hoek_brown.as_ref().unwrap();
    close(hb.sigma_ci_pa.unwrap() / MPA, 100.0, 1e-9);
    close(hb.mi.unwrap(), 12.0, 1e-9);
    let nls = &env.hoek_brown_alternatives[0];
    close(nls.sigma_ci_pa.unwrap() / MPA, 100.0, 1e-5);
    close(nls.mi.unwrap(), 12.0, 1e-6);
    assert!(
        hb.warnings.is_empty() && nls.warnings.is_empty(),
        "{hb:?} {nls:?}"
    );
}

#[test]
fn four_point_sandstone_is_linear_and_hoek_brown_degenerate() {
    let env = fit_envelope(&points(
        &[1.0, 5.0, 9.5, 15.0],
        &[9.2, 28.0, 48.7, 74.0],
        MPA,
    ));
    let mc = env.mohr_coulomb.as_ref().unwrap();
    close(mc.ucs_pa / MPA, 4.71, 0.005);
    close(mc.n, 4.62, 0.005);
    close(mc.friction_angle_deg, 40.1, 0.05);
    close(mc.cohesion_pa / MPA, 1.10, 0.005);
    let hb = env.hoek_brown.as_ref().unwrap();
    assert!(hb.sigma_ci_pa.is_none() && hb.mi.is_none());
    assert!(
        hb.warnings
            .iter()
            .any(|w| w.contains("negative sigma_ci^2")),
        "{:?}",
        hb.warnings
    );
    let nls = &env.hoek_brown_alternatives[0];
    assert!(
        nls.sigma_ci_pa.is_none() && !nls.warnings.is_empty(),
        "{nls:?}"
    );
    assert!(nls.warnings.iter().any(|w| w.contains("ill-conditioned")));
    eprintln!("sandstone HB: {:?} / {:?}", hb.warnings, nls.warnings);
}

#[test]
fn frio_sand_through_the_origin() {
    let pc = [3.4, 6.9, 10.3];
    let s1: Vec<f64> = pc
        .iter()
        .zip([7.1, 20.6, 29.7])
        .map(|(p, q)| p + q)
        .collect();
    let env = fit_envelope(&points(&pc, &s1, MPA));
    let mc = env
        .mohr_coulomb_alternatives
        .iter()
        .find(|m| m.method == "through_origin")
        .unwrap();
    close(mc.n, 3.86, 0.005);
    close(mc.friction_angle_deg, 36.0, 0.05);
    assert_eq!(mc.ucs_pa, 0.0);
    // Two degrees of freedom: n +- t(0.975, 2) se, with t = 4.303 (Student's table).
    let (se, [lo, hi]) = (mc.n_se.unwrap(), mc.n_ci95.unwrap());
    close(hi - mc.n, 4.303 * se, 1e-9 * se);
    close(mc.n - lo, 4.303 * se, 1e-9 * se);
    // The sand's least-squares intercept is below zero: no cohesion caveat.
    assert!(!env.warnings.iter().any(|w| w.contains("cohesionless")));
}

#[test]
fn a_cohesive_rock_is_warned_off_the_through_origin_line() {
    let s3 = [300.0, 500.0, 700.0, 1000.0];
    let s1: Vec<f64> = s3
        .iter()
        .map(|x| n_from_friction(0.56) * x + 5846.0)
        .collect();
    let env = fit_envelope(&points(&s3, &s1, PSI));
    assert!(
        env.warnings
            .iter()
            .any(|w| w.contains("through_origin assumes a cohesionless material")),
        "{:?}",
        env.warnings
    );
}

#[test]
fn seed_hydrostone_line_gives_back_f_and_ucs() {
    // Points exactly on sigma1 = n sigma3 + 5846 psi with f = 0.56 (source study eq. 5-6) at the source study's
    // confining pressures; exact data, so only round-off separates the fit from the input.
    let n = n_from_friction(0.56);
    let s3 = [300.0, 500.0, 700.0, 1000.0];
    let s1: Vec<f64> = s3.iter().map(|s| n * s + 5846.0).collect();
    let env = fit_envelope(&points(&s3, &s1, PSI));
    let mc = env.mohr_coulomb.unwrap();
    close(mc.friction_coefficient, 0.56, 1e-9);
    close(mc.ucs_pa / PSI, 5846.0, 1e-6);
    close(mc.friction_angle_deg, 0.56f64.atan().to_degrees(), 1e-9);
    close(mc.cohesion_pa, mc.ucs_pa / (2.0 * n.sqrt()), 1e-6);
    // Exact line: the tangent-to-circles fit agrees with the sigma1-sigma3 fit.
    let tc = env
        .mohr_coulomb_alternatives
        .iter()
        .find(|m| m.method == "tangent_to_circles")
        .unwrap();
    close(tc.n, n, 1e-9);
    close(tc.ucs_pa / PSI, 5846.0, 1e-6);
    assert!(friction_angle_deg(n) > 29.0);
}

#[test]
fn near_equal_confinements_are_replicates_not_an_envelope() {
    // Three servo-controlled 300 psi tests (sigma3 2.068-2.095 MPa) once gave
    // UCS -657 MPa, n 335; 300 and 306 psi replicates gave phi 8.9 deg.
    let servo = fit_envelope(&points(&[2.068, 2.080, 2.095], &[31.2, 33.6, 29.1], MPA));
    let replicates = fit_envelope(&points(&[300.0, 306.0], &[7000.0, 7100.0], PSI));
    for env in [servo, replicates] {
        assert!(env.mohr_coulomb.is_none() && env.hoek_brown.is_none());
        assert!(env.mohr_coulomb_alternatives.is_empty());
        assert!(
            env.warnings
                .iter()
                .any(|w| w.contains("same confining pressure: no envelope")),
            "{:?}",
            env.warnings
        );
    }
    // A low but real spread (0-2 MPa under sigma1 up to 60 MPa, 3.3 %) still fits, and a
    // replicate pair beside other confinements is named and kept.
    let low = fit_envelope(&points(&[0.0, 1.0, 2.0], &[50.0, 55.0, 60.0], MPA));
    close(low.mohr_coulomb.expect("a fit").n, 5.0, 1e-9);
    let mixed = fit_envelope(&points(&[2.068, 2.095, 6.9], &[30.0, 30.2, 50.0], MPA));
    assert!(mixed.mohr_coulomb.is_some());
    assert!(
        mixed
            .warnings
            .iter()
            .any(|w| w.contains("2 tests at about the same sigma3")),
        "{:?}",
        mixed.warnings
    );
}

#[test]
fn single_test_and_repeated_confining_give_warnings() {
    let one = fit_envelope(&points(&[5.0], &[50.0], MPA));
    assert!(one.mohr_coulomb.is_none() && one.hoek_brown.is_none());
    assert!(
        one.warnings.iter().any(|w| w.contains("1 test")),
        "{:?}",
        one.warnings
    );
    let same = fit_envelope(&points(&[5.0, 5.0], &[50.0, 52.0], MPA));
    assert!(same.mohr_coulomb.is_none());
    assert!(same.warnings.iter().any(|w| w.contains("same sigma3")));
    // Two tests at one sigma3 plus one elsewhere: a warning, and still a fit.
    let three = fit_envelope(&points(&[5.0, 5.0, 10.0], &[50.0, 52.0, 70.0], MPA));
    assert!(three.warnings.iter().any(|w| w.contains("same sigma3")));
    let mc = three.mohr_coulomb.unwrap();
    close(mc.n, 19.0 / 5.0, 1e-12);
    // Two distinct tests: the line is exact by construction; say so, give no intervals.
    let two = fit_envelope(&points(&[5.0, 10.0], &[50.0, 70.0], MPA));
    let mc = two.mohr_coulomb.unwrap();
    assert!(mc.ucs_ci95_pa.is_none() && mc.n_ci95.is_none());
    assert!(
        two.warnings.iter().any(|w| w.contains("from 2 tests")),
        "{:?}",
        two.warnings
    );
}

#[test]
fn an_envelope_with_a_negative_intercept_or_a_slope_below_one_is_warned_about() {
    // sigma1 = 3 sigma3 - 5 MPa: a negative UCS, hence a negative cohesion; sigma1 = 0.8
    // sigma3 + 100 MPa: n < 1, a negative friction angle. The hydrostone line has neither.
    let s3 = [10.0, 20.0, 30.0];
    let warned = |n: f64, ucs: f64, needle: &str| {
        let s1: Vec<f64> = s3.iter().map(|s| n * s + ucs).collect();
        let env = fit_envelope(&points(&s3, &s1, MPA));
        env.warnings.iter().any(|w| w.contains(needle))
    };
    assert!(warned(3.0, -5.0, "negative UCS"));
    assert!(!warned(3.0, -5.0, "negative friction angle"));
    assert!(warned(0.8, 100.0, "negative friction angle"));
    assert!(!warned(0.8, 100.0, "negative UCS"));
    assert!(!warned(n_from_friction(0.56), 40.0, "negative"));
}
