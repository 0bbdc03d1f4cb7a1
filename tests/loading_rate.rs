//! The adaptive loading rate (`loading.adaptive_rate`): a bonded specimen is sheared faster
//! while it is intact and after its peak, at the scene's rate through the damage before the
//! peak, so its peak is the constant-rate peak for fewer steps; samples stay evenly spaced in
//! platen travel; a specimen with an unbonded material (a sand layer, or no bonds at all)
//! has damage it cannot sense and is sheared at the scene's rate throughout; bad settings are
//! named.

use std::path::Path;
use triax::scene::triaxial::{RunOptions, TriaxialOutcome, read_scene, run_triaxial};

/// The 250-ball brittle scene (weak bonds, 50 psi, 20/s, post-peak drop 10 %): halving its
/// rate lowers its peak by 14 % (seed 1), so a peak reached at the fast rate would show. The
/// scenario needs a packing that stays intact for several samples and whose first stress
/// drop is its peak: seed 1 does. Of seeds 1-6 of the genesis in cell order, seed 3 (the
/// fixture's) starts to crack within 4 samples, too few to check the spacing and the servo
/// at the fast rate; on seeds 4, 5 and 6 the stress drops 5 % and then rises to a higher
/// peak, which the rate reaches fast again (the run warns, see
/// `a_peak_after_the_rate_rose_again_is_warned_about`).
fn brittle() -> String {
    crate::scenes::brittle(1)
}

const ADAPTIVE: &str = "[loading.adaptive_rate]\nfast_factor = 2\nresume_drop = 0.05\n";

fn run(text: &str) -> TriaxialOutcome {
    let spec = read_scene(Path::new("scene.toml"), text).unwrap();
    run_triaxial(&spec, &RunOptions::default()).unwrap()
}

/// `text` without its parallel-bond table.
fn without_bonds(text: &str) -> String {
    let mut in_bond = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with('[') {
            in_bond = line == "[materials.hydrostone.parallel_bond]";
        }
        if !in_bond {
            out += line;
            out.push('\n');
        }
    }
    out
}

/// (strain, rate) of every sample.
fn rates(outcome: &TriaxialOutcome) -> Vec<(f64, f64)> {
    outcome
        .run
        .samples
        .iter()
        .map(|s| (s.axial_strain, s.strain_rate))
        .collect()
}

#[test]
fn the_peak_is_the_constant_rate_peak_for_fewer_steps() {
    let constant = run(&brittle());
    let adaptive = run(&(brittle() + ADAPTIVE));
    let (c, a) = (&constant.summary, &adaptive.summary);
    let change = a.peak.deviator_stress_pa / c.peak.deviator_stress_pa - 1.0;
    // A seventh of the change that halving the rate makes.
    assert!(change.abs() < 0.02, "peak {:+.2} %", 100.0 * change);
    let shear = |o: &TriaxialOutcome| o.run.shear_steps;
    assert!(
        (shear(&adaptive) as f64) < 0.9 * shear(&constant) as f64,
        "{} against {} shear steps",
        shear(&adaptive),
        shear(&constant)
    );
    assert!(rates(&constant).iter().all(|&(_, r)| r == 20.0));
}

#[test]
fn fast_while_intact_at_the_scene_rate_through_the_peak_fast_again_after_it() {
    let outcome = run(&(brittle() + ADAPTIVE));
    let lr = &outcome.summary.loading_rate;
    let peak = outcome.summary.peak.axial_strain;
    let (slowed, fast_again) = (
        lr.history.slowed_at_strain[0],
        lr.history.fast_again_at_strain[0],
    );
    assert!(
        slowed < peak && peak < fast_again,
        "{slowed} {peak} {fast_again}"
    );
    assert_eq!((lr.history.fast_factor, lr.rate_at_peak), (2.0, 20.0));
    let series = rates(&outcome);
    let max_before = |strain: f64| {
        series
            .iter()
            .filter(|&&(e, _)| e <= strain)
            .map(|&(_, r)| r)
            .fold(0.0, f64::max)
    };
    // The onset comes before the rise over `transition_strain` is complete.
    assert!(max_before(slowed) > 30.0, "faster before the onset");
    let at_peak = series
        .iter()
        .filter(|&&(e, _)| e > slowed + 1e-3 && e <= fast_again);
    assert!(at_peak.clone().count() > 5 && at_peak.clone().all(|&(_, r)| r == 20.0));
    assert_eq!(series.last().unwrap().1, 40.0, "fast again after the peak");
    assert!(
        outcome
            .summary
            .warnings
            .iter()
            .all(|w| !w.contains("adaptive_rate")),
        "{:?}",
        outcome.summary.warnings
    );
}

#[test]
fn a_peak_after_the_rate_rose_again_is_warned_about() {
    // Seed 4: the stress drops 5 % before its peak, the rate rises again, and the peak comes
    // while the rate is still above the scene's.
    let outcome = run(&(crate::scenes::brittle(4) + ADAPTIVE));
    let s = &outcome.summary;
    assert!(s.loading_rate.rate_at_peak > 20.0, "{:?}", s.loading_rate);
    let fast_again = s.loading_rate.history.fast_again_at_strain.first();
    assert!(
        fast_again.is_some_and(|&e| e < s.peak.axial_strain),
        "{:?}, peak at {}",
        s.loading_rate,
        s.peak.axial_strain
    );
    let warned: Vec<_> = s
        .warnings
        .iter()
        .filter(|w| w.contains("adaptive_rate"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", s.warnings);
    assert!(warned[0].contains("raise resume_drop"), "{}", warned[0]);
}

#[test]
fn samples_are_spaced_by_platen_travel_at_either_rate() {
    // `curve_every = 20` steps at the scene's rate: every 10 steps at twice that rate.
    let outcome = run(&(brittle() + ADAPTIVE));
    let samples = &outcome.run.samples;
    let gaps = |rate: f64| -> Vec<u64> {
        samples
            .windows(2)
            .filter(|w| w[0].strain_rate == rate && w[1].strain_rate == rate)
            .map(|w| w[1].step - w[0].step)
            .collect()
    };
    let (fast, slow) = (gaps(40.0), gaps(20.0));
    assert!(fast.len() > 5 && fast.iter().all(|&g| g == 10), "{fast:?}");
    assert!(slow.len() > 5 && slow.iter().all(|&g| g == 20), "{slow:?}");
}

/// Mean relative excess of the confinement over `target_pa` over the samples with axial strain
/// in `range`.
fn confinement_lag(outcome: &TriaxialOutcome, range: (f64, f64), target_pa: f64) -> f64 {
    let excess: Vec<f64> = outcome
        .run
        .samples
        .iter()
        .filter(|s| s.axial_strain >= range.0 && s.axial_strain <= range.1)
        .map(|s| s.confining_pa / target_pa - 1.0)
        .collect();
    assert!(excess.len() > 5, "{} samples in {range:?}", excess.len());
    excess.iter().sum::<f64>() / excess.len() as f64
}

#[test]
fn the_servo_confines_as_at_the_scene_rate_while_the_rate_is_faster() {
    // The servo wall's stress error grows with the radial speed it follows; fed forward, it
    // lags at four times the rate as it lags at the scene's rate over the same strains.
    let constant = run(&brittle());
    let fast = run(&(brittle()
        + "[loading.adaptive_rate]\nfast_factor = 4\nonset_cracks = 0.05\ntransition_strain = 2e-4\n"));
    let at_full_speed: Vec<f64> = rates(&fast)
        .into_iter()
        .filter(|&(_, r)| r == 80.0)
        .map(|(e, _)| e)
        .collect();
    assert!(!at_full_speed.is_empty(), "no sample at 4x");
    let range = (at_full_speed[0], *at_full_speed.last().unwrap());
    let target = constant.summary.confining.target_pa;
    let (lag_constant, lag_fast) = (
        confinement_lag(&constant, range, target),
        confinement_lag(&fast, range, target),
    );
    // Measured on an earlier packing: 2.3 times the constant rate's lag without the feed,
    // 2.7 times with the last step's velocity fed forward unaveraged, 1.00 times with the
    // average.
    assert!(lag_constant > 1e-4, "constant-rate lag {lag_constant:e}");
    assert!(
        (lag_fast / lag_constant - 1.0).abs() < 0.25,
        "lag {lag_fast:e} at 4x against {lag_constant:e} at the scene's rate"
    );
}

/// The brittle scene in two layers, sand below and the bonded hydrostone above.
fn layered() -> String {
    brittle()
        .replace("material = \"hydrostone\"\n", "")
        .replace(
            "[materials.hydrostone]",
            "[alternating]\ncount = 2\nmaterials = [\"sand\", \"hydrostone\"]\n\
         [materials.sand]\nkn = 2e7\nkn_over_ks = 3.5\nfriction = 0.56\n\
         [materials.hydrostone]",
        )
}

#[test]
fn a_specimen_not_bonded_throughout_is_sheared_at_the_scene_rate() {
    // The sand layer yields without breaking a bond: its damage cannot be sensed.
    let outcome = run(&(layered() + ADAPTIVE));
    assert!(outcome.summary.bonds.installed > 0);
    assert!(rates(&outcome).iter().all(|&(_, r)| r == 20.0));
    let history = &outcome.summary.loading_rate.history;
    assert!(history.slowed_at_strain.is_empty());
    assert_eq!(history.fast_factor, 1.0, "the factor that acted");
    let unbonded = run(&(without_bonds(&brittle()) + ADAPTIVE));
    assert_eq!(unbonded.summary.bonds.installed, 0);
    assert!(rates(&unbonded).iter().all(|&(_, r)| r == 20.0));
}

#[test]
fn bad_settings_are_named() {
    for (setting, key) in [
        ("fast_factor = 0.5", "loading.adaptive_rate.fast_factor"),
        ("resume_drop = 1.5", "loading.adaptive_rate.resume_drop"),
        ("onset_cracks = -1", "loading.adaptive_rate.onset_cracks"),
        (
            "transition_strain = -1e-3",
            "loading.adaptive_rate.transition_strain",
        ),
    ] {
        let text = format!("{}[loading.adaptive_rate]\n{setting}\n", brittle());
        let err = read_scene(Path::new("scene.toml"), &text)
            .unwrap_err()
            .to_string();
        assert!(err.contains(key), "{err}");
    }
}
