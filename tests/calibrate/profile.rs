//! One analysis profile for both sides of a calibration: lab records analysed with a membrane
//! correction (the config's `[analysis]` table) and the simulated tests matched against them
//! get the same correction, sample for sample.

use super::{CONFIG, best_spec, run, setup};
use triax::analysis::reduce::{MembraneCorrection, membrane_correction_pa, reduce};
use triax::analysis::result::Curve;
use triax::analysis::{AnalysisProfile, analyze};
use triax::calibrate::TriaxialModel;
use triax::calibrate::config;
use triax::calibrate::runlog::RUN_LOG_FILE;
use triax::calibrate::surrogate::Surrogate;
use triax::labdata::import_path;

/// The membrane correction subtracted from `uncorrected` to give `corrected`, checked at every
/// sample against eq. 15 for diameter `d`; the corrected curve names it in its notes.
fn assert_membrane_corrected(corrected: &Curve, uncorrected: &Curve, d: f64) {
    assert_eq!(corrected.axial_strain, uncorrected.axial_strain);
    assert!(
        corrected
            .corrections
            .iter()
            .any(|n| n.contains("membrane correction (source study eq. 15)")),
        "{}: {:?}",
        corrected.source,
        corrected.corrections
    );
    let pairs = corrected.deviator_stress_pa.iter();
    for ((c, u), &ea) in pairs
        .zip(&uncorrected.deviator_stress_pa)
        .zip(&corrected.axial_strain)
    {
        let dq = membrane_correction_pa(MembraneCorrection::SeedEq15, d, 0.0, ea);
        assert!(dq > 0.0);
        assert!(
            (u - c - dq).abs() < 1e-6,
            "{}: {u} - {c} != {dq}",
            corrected.source
        );
    }
}

#[test]
fn a_membrane_corrected_calibration_corrects_lab_and_simulated_curves_alike() {
    let config = CONFIG.replace("[budget]", "[analysis]\nmembrane = \"seed-eq15\"\n[budget]");
    let dir = setup("membrane", &config);
    let cal = config::load(&dir.join("calibration.toml")).unwrap();
    assert_eq!(
        cal.analysis.reduce.membrane,
        Some(MembraneCorrection::SeedEq15)
    );

    // The lab side: the calibration's lab curves against the same records without correction.
    let records = import_path(&dir.join("lab"), &cal.import).unwrap().records;
    let (plain, _) = analyze(&records, &AnalysisProfile::default()).unwrap();
    let outcome = run(&dir, &cal, "out", false, 2);
    let lab = triax::calibrate::targets::lab_targets(&cal).unwrap();
    for ((corrected, uncorrected), record) in lab.curves.iter().zip(&plain).zip(&records) {
        let d = record.specimen.diameter_m.unwrap();
        assert_membrane_corrected(corrected, uncorrected, d);
        assert_eq!(*corrected, reduce(record, &cal.analysis.reduce).unwrap());
    }

    // The simulated side: the best point's curves against the same runs without correction.
    let mut spec = best_spec(&cal, &outcome);
    let seed = cal.seeds[0];
    assert_eq!(outcome.best().curves.len(), lab.points.len());
    for (curve, point) in outcome.best().curves.iter().zip(&lab.points) {
        spec.analysis = AnalysisProfile::default();
        let uncorrected = Surrogate.run(&spec, point.confining_pa, seed).unwrap();
        assert_membrane_corrected(curve, &uncorrected.curve, spec.diameter_m);
        spec.analysis = cal.analysis;
        let again = Surrogate.run(&spec, point.confining_pa, seed).unwrap();
        assert_eq!(*curve, again.curve);
    }
    // The calibrated scene carries the profile, so `triax simulate calibrated.toml` reduces
    // its run as the calibration did.
    let calibrated = dir.join("out").join("calibrated.toml");
    let text = std::fs::read_to_string(&calibrated).unwrap();
    let scene = triax::scene::triaxial::read_scene(&calibrated, &text).unwrap();
    assert_eq!(scene.analysis, cal.analysis);
    // Every logged run names its profile, so a resume under another profile reruns it.
    let log = std::fs::read_to_string(dir.join("out").join(RUN_LOG_FILE)).unwrap();
    assert!(
        log.lines()
            .all(|l| l.contains("\"membrane\":\"seed-eq15\""))
    );
    // The peaks the loop matched are the corrected ones.
    let peak = |c: &Curve| {
        c.deviator_stress_pa
            .iter()
            .copied()
            .fold(f64::MIN, f64::max)
    };
    let test = &outcome.best().analysis.tests[0];
    assert_eq!(
        test.peak.deviator_stress_pa,
        peak(&outcome.best().curves[0])
    );
}
