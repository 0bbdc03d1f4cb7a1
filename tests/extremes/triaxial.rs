//! Triaxial extremes on a coarse bonded specimen (300 balls; one genesis, cached in the
//! process, serves every case): confinement from 0 (UCS) to 100 MPa and friction from 0 to 10
//! give finite peaks that rise with both and a servo error under 0.5 %; walls too soft for
//! 100 MPa and walls without stiffness are clear errors naming `walls.kn`, walls too soft
//! for the peak only a warning; the network timestep passes the same extremes. (A confinement the
//! servo cannot reach is covered by `scene::triaxial::tests`.)

use std::path::Path;
use triax::scene::triaxial::{TriaxialSummary, read_scene, run_triaxial};

/// Replaces `from`, which must occur, by `to` in `text`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` is not in the scene");
    text.replace(from, to)
}

/// The Table 4.2 hydrostone specimen of `triaxial::SMALL` (1 in x 2 in, bonded, 300 psi,
/// servo, 5/s) made coarser, 300 balls of radius 1.9-2.8 mm, and sheared to 3 % axial strain
/// or a 20 % post-peak drop.
fn scene() -> String {
    let edits = [
        ("radius_min = \"1500 um\"", "radius_min = \"1900 um\""),
        ("radius_max = \"2250 um\"", "radius_max = \"2800 um\""),
        ("particles = 560", "particles = 300"),
        (
            "axial_strain_limit = 0.004",
            "axial_strain_limit = 0.03\npost_peak_drop = 0.2",
        ),
    ];
    let small = crate::triaxial::SMALL.to_string();
    edits.iter().fold(small, |s, (from, to)| edit(&s, from, to))
}

fn run(text: &str) -> triax::Result<TriaxialSummary> {
    let spec = read_scene(Path::new("extremes.toml"), text)?;
    Ok(run_triaxial(&spec, &Default::default())?.summary)
}

/// Panics unless the run's numbers are finite and the servo held its target (RMS relative
/// error under 0.5 %, the bound; a UCS test has no target to hold).
fn check(s: &TriaxialSummary, what: &str) {
    let numbers = [
        s.peak.deviator_stress_pa,
        s.peak.sigma1_pa,
        s.peak.axial_strain,
        s.confining.mean_applied_pa,
        s.inertial_number,
        s.inertial_number_max,
        s.unbalanced_force_ratio,
        s.timestep_s,
    ];
    let moduli = s.youngs_modulus.iter().map(|m| m.value_pa);
    let ratios = s.poisson_ratio.iter().map(|p| p.value);
    for v in numbers.into_iter().chain(moduli).chain(ratios) {
        assert!(v.is_finite(), "{what}: {v} in {s:?}");
    }
    assert!(s.peak.deviator_stress_pa > 0.0, "{what}: no load carried");
    match s.confining.rms_relative_error {
        Some(e) => assert!(e < 5e-3, "{what}: servo error {e}"),
        None => assert_eq!(s.confining.target_pa, 0.0, "{what}"),
    }
}

fn peak(text: &str, what: &str) -> f64 {
    let s = run(text).unwrap_or_else(|e| panic!("{what}: {e}"));
    check(&s, what);
    s.peak.deviator_stress_pa
}

#[test]
fn confining_stress_from_ucs_to_100_mpa() {
    let confined = |p: &str| edit(&scene(), "\"300 psi\"", p);
    let ucs = peak(&confined("0"), "UCS");
    let low = peak(&scene(), "300 psi");
    // With the source study's soft walls (W_stiff 1e6 N/m) 100 MPa pushes balls through the wall:
    // a clear error naming the stiffness, not a curve.
    let err = run(&confined("\"100 MPa\"")).unwrap_err().to_string();
    assert!(
        err.contains("walls.kn") && err.contains("into wall `lateral`"),
        "{err}"
    );
    // Walls 5 times stiffer than the balls carry it.
    let stiff = confined("\"100 MPa\"") + "[walls]\nkn = 1e8\n";
    let high = peak(&stiff, "100 MPa");
    // Mohr-Coulomb behaviour: the peak deviator grows with the confinement.
    assert!(
        ucs < low && low < high,
        "peaks {ucs:e}, {low:e}, {high:e} Pa"
    );
}

#[test]
fn the_network_timestep_holds_the_extremes_and_keeps_the_peak() {
    // The network step (about 1.6 times the per-ball one here) through the same extremes:
    // finite results and the servo held at UCS, 300 psi, 100 MPa on stiff walls and friction 10.
    let network = |text: String| text + "[numerics]\ntimestep = \"network\"\n";
    let confined = |p: &str| edit(&scene(), "\"300 psi\"", p);
    let cases = [
        ("UCS", network(confined("0"))),
        ("300 psi", network(scene())),
        (
            "100 MPa",
            network(confined("\"100 MPa\"")) + "[walls]\nkn = 1e8\n",
        ),
        (
            "friction 10",
            network(edit(&scene(), "friction = 0.56", "friction = 10")),
        ),
    ];
    for (what, text) in &cases {
        peak(text, what);
    }
    // Fewer steps for the same test, and a peak within the packing's sensitivity to any
    // perturbation of its history (a halved per-ball step moves it by up to 2 %).
    let per_ball = run(&scene()).unwrap();
    let net = run(&cases[1].1).unwrap();
    assert!(
        net.timestep_s > 1.3 * per_ball.timestep_s,
        "{} s",
        net.timestep_s
    );
    let change = net.peak.deviator_stress_pa / per_ball.peak.deviator_stress_pa - 1.0;
    assert!(change.abs() < 0.05, "peak changed by {change}");
}

#[test]
fn friction_from_0_to_10() {
    let with = |mu: &str| edit(&scene(), "friction = 0.56", &format!("friction = {mu}"));
    let peaks: Vec<f64> = ["0", "0.56", "10"]
        .iter()
        .map(|mu| peak(&with(mu), mu))
        .collect();
    // More friction never weakens the specimen (the bonds carry most of it, so the gain is
    // modest: 10-20 % here).
    assert!(peaks[0] < peaks[1] && peaks[1] < peaks[2], "{peaks:?}");
}

#[test]
fn walls_too_soft_for_the_peak_give_a_warning_and_the_curve() {
    // 1e5 N/m carries the 300 psi consolidation (about 0.3 r deep) but not the peak, about
    // eight times the confinement: the run finishes and says so (a calibration trial with a
    // high peak keeps its curve).
    let s = run(&(scene() + "[walls]\nkn = 1e5\n")).unwrap();
    check(&s, "soft walls");
    let w = &s.warnings;
    assert!(
        w.iter()
            .any(|w| w.starts_with("walls.kn:") && w.contains("axial strain")),
        "{w:?}"
    );
}

#[test]
fn a_wall_without_stiffness_is_refused_by_name() {
    let text = scene() + "[walls]\nkn = 0\n";
    let err = run(&text).unwrap_err().to_string();
    assert!(err.contains("walls.kn"), "{err}");
}
