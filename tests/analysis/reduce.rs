//! Reduction: stress from force and geometry, zero offset at the start of deviatoric loading,
//! true strain, area and membrane corrections and stage selection, each against a hand
//! calculation on a small record.

use std::f64::consts::PI;
use triax::analysis::reduce::{
    AreaCorrection, MembraneCorrection, ReduceOptions, StrainMeasure, ZeroOffset,
    membrane_correction_pa, reduce,
};
use triax::record::{Channel, Record, Specimen};

const D: f64 = 0.05;
const L: f64 = 0.1;

fn record(channels: &[(Channel, Vec<f64>)]) -> Record {
    Record {
        source: "hand.csv".into(),
        specimen: Specimen {
            diameter_m: Some(D),
            height_m: Some(L),
            membrane_thickness_m: Some(0.3e-3),
        },
        confining_pressure_pa: Some(2e6),
        channels: channels.iter().cloned().collect(),
        ..Record::default()
    }
}

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol * b.abs().max(1.0), "{a} vs {b}");
}

#[test]
fn force_and_displacement_become_stress_and_strain_from_the_loading_start() {
    // A seating part (force constant at 100 N while the piston closes 0.1 mm), then loading.
    let a0 = PI / 4.0 * D * D;
    let force = vec![100.0, 100.0, 100.0, 1100.0, 2100.0, 3100.0];
    let disp = vec![0.0, 0.05e-3, 0.1e-3, 0.2e-3, 0.3e-3, 0.4e-3];
    let rec = record(&[
        (Channel::AxialForce, force),
        (Channel::AxialDisplacement, disp),
    ]);
    let c = reduce(&rec, &ReduceOptions::default()).unwrap();
    // The last sample before the rise (index 2) is the zero of the strain: 4 samples remain.
    // The 100 N seating load is load the specimen carried: kept.
    assert_eq!(c.axial_strain.len(), 4);
    close(c.axial_strain[3], 0.3e-3 / L, 1e-12);
    close(c.deviator_stress_pa[3], 3100.0 / a0, 1e-12);
    close(c.deviator_stress_pa[0], 100.0 / a0, 1e-12);
    // On request (a known tare) it goes.
    let tared = reduce(
        &rec,
        &ReduceOptions {
            zero_stress: true,
            ..Default::default()
        },
    )
    .unwrap();
    close(tared.deviator_stress_pa[3], 3000.0 / a0, 1e-12);
    assert_eq!(tared.deviator_stress_pa[0], 0.0);
    assert_eq!(c.confining_pressure_pa, 2e6);
    assert!(
        c.corrections
            .iter()
            .any(|s| s.contains("zero offset at sample 2")),
        "{:?}",
        c.corrections
    );
    // Manual override and no zeroing.
    let at1 = reduce(
        &rec,
        &ReduceOptions {
            zero: ZeroOffset::Index(1),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(at1.axial_strain.len(), 5);
    let raw = reduce(
        &rec,
        &ReduceOptions {
            zero: ZeroOffset::None,
            ..Default::default()
        },
    )
    .unwrap();
    close(raw.deviator_stress_pa[0], 100.0 / a0, 1e-12);
}

#[test]
fn area_corrections_and_true_strain_match_hand_values() {
    // ea = 10 %, ev = 4 %, q = 1 MPa on A0.
    let rec = record(&[
        (Channel::AxialStrain, vec![0.0, 0.1]),
        (Channel::DeviatorStress, vec![0.0, 1e6]),
        (Channel::RadialStrain, vec![0.0, -0.03]),
    ]);
    let opts = |area, strain| ReduceOptions {
        area,
        strain,
        zero: ZeroOffset::None,
        ..Default::default()
    };
    let none = reduce(
        &rec,
        &opts(AreaCorrection::None, StrainMeasure::Engineering),
    )
    .unwrap();
    close(none.deviator_stress_pa[1], 1e6, 1e-12);
    close(
        none.volumetric_strain.as_ref().unwrap()[1],
        0.1 - 0.06,
        1e-12,
    );
    let cyl = reduce(
        &rec,
        &opts(AreaCorrection::RightCylinder, StrainMeasure::Engineering),
    )
    .unwrap();
    close(cyl.deviator_stress_pa[1], 1e6 * 0.9, 1e-12);
    let drained = reduce(
        &rec,
        &opts(AreaCorrection::Drained, StrainMeasure::Engineering),
    )
    .unwrap();
    close(drained.deviator_stress_pa[1], 1e6 * 0.9 / 0.96, 1e-12);
    let t = reduce(&rec, &opts(AreaCorrection::None, StrainMeasure::True)).unwrap();
    close(t.axial_strain[1], -(0.9f64).ln(), 1e-12); // 0.10536
    close(t.radial_strain.as_ref().unwrap()[1], -(1.03f64).ln(), 1e-12);
}

#[test]
fn membrane_corrections_match_hand_values() {
    // ASTM D4767: 4 * 1.4 MPa * 0.3 mm * 2 % / 50 mm = 672 Pa.
    let astm = MembraneCorrection::Astm {
        modulus_pa: 1.4e6,
        thickness_m: None,
    };
    close(membrane_correction_pa(astm, D, 0.3e-3, 0.02), 672.0, 1e-12);
    // Source study eq. 15 at D = 38 mm, ea = 10 %: 1 - 0.17 + 1.295 + 0.0517 = 2.1767 kPa.
    close(
        membrane_correction_pa(MembraneCorrection::SeedEq15, 0.038, 0.0, 0.1),
        2176.7,
        1e-9,
    );
    let rec = record(&[
        (Channel::AxialStrain, vec![0.0, 0.02]),
        (Channel::DeviatorStress, vec![0.0, 1e6]),
    ]);
    let opts = ReduceOptions {
        membrane: Some(astm),
        zero: ZeroOffset::None,
        ..Default::default()
    };
    let c = reduce(&rec, &opts).unwrap();
    close(c.deviator_stress_pa[1], 1e6 - 672.0, 1e-12);
}

#[test]
fn the_stage_with_the_largest_deviator_rise_is_analysed() {
    // Stage 1 consolidation (q rises 0.1 MPa), stage 2 shear (rises 5 MPa); stage 3 unloads.
    let stage = vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0];
    let q = vec![0.0, 0.05e6, 0.1e6, 0.1e6, 2.0e6, 5.1e6, 3.0e6, 0.0];
    let ea = vec![0.0, 0.001, 0.002, 0.002, 0.004, 0.006, 0.005, 0.004];
    let rec = record(&[
        (Channel::Stage, stage),
        (Channel::DeviatorStress, q),
        (Channel::AxialStrain, ea),
    ]);
    let c = reduce(&rec, &ReduceOptions::default()).unwrap();
    assert_eq!(c.deviator_stress_pa.len(), 3);
    // The 0.1 MPa the specimen carried when shearing began is kept.
    close(c.deviator_stress_pa[2], 5.1e6, 1e-12);
    close(c.axial_strain[2], 0.004, 1e-12);
    let one = reduce(
        &rec,
        &ReduceOptions {
            stage: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(one.deviator_stress_pa.len(), 3);
    let err = reduce(
        &rec,
        &ReduceOptions {
            stage: Some(7),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("stage"), "{err}");
}

#[test]
fn pore_pressure_gives_effective_confining_stress() {
    let rec = record(&[
        (Channel::AxialStrain, vec![0.0, 0.01, 0.02]),
        (Channel::DeviatorStress, vec![0.0, 3e6, 2e6]),
        (Channel::PorePressure, vec![0.5e6, 0.8e6, 0.9e6]),
    ]);
    let c = reduce(&rec, &ReduceOptions::default()).unwrap();
    close(c.confining_pressure_pa, 2e6 - 0.8e6, 1e-12);
}

#[test]
fn missing_geometry_is_named() {
    let mut rec = record(&[
        (Channel::AxialForce, vec![0.0, 1.0]),
        (Channel::AxialStrain, vec![0.0, 0.1]),
    ]);
    rec.specimen.diameter_m = None;
    let err = reduce(&rec, &ReduceOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("diameter_m") && err.contains("hand.csv"),
        "{err}"
    );
    let empty = Record {
        source: "empty.csv".into(),
        ..Record::default()
    };
    assert!(reduce(&empty, &ReduceOptions::default()).is_err());
    let nan = record(&[
        (Channel::AxialStrain, vec![0.0, 0.1]),
        (Channel::DeviatorStress, vec![0.0, f64::NAN]),
    ]);
    let err = reduce(&nan, &ReduceOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("deviator_stress") && err.contains("sample 1"),
        "{err}"
    );
}

#[test]
fn radial_displacement_and_volume_change_use_the_specimen_geometry() {
    // er = dr / (D0/2) = -0.05 mm / 25 mm = -0.2 %; ev = dV / V0 with V0 = pi/4 D^2 L.
    let v0 = PI / 4.0 * D * D * L;
    let rec = record(&[
        (Channel::AxialStrain, vec![0.0, 0.01]),
        (Channel::DeviatorStress, vec![0.0, 1e6]),
        (Channel::RadialDisplacement, vec![0.0, -0.05e-3]),
        (Channel::VolumeChange, vec![0.0, 0.006 * v0]),
    ]);
    let c = reduce(
        &rec,
        &ReduceOptions {
            zero: ZeroOffset::None,
            ..Default::default()
        },
    )
    .unwrap();
    close(c.radial_strain.as_ref().unwrap()[1], -0.002, 1e-12);
    close(c.volumetric_strain.as_ref().unwrap()[1], 0.006, 1e-12);
    // The confining channel is read at the peak deviator (sample 1).
    let mut with_cell = rec.clone();
    with_cell
        .channels
        .insert(Channel::ConfiningPressure, vec![1.9e6, 2.1e6]);
    let c = reduce(
        &with_cell,
        &ReduceOptions {
            zero: ZeroOffset::None,
            ..Default::default()
        },
    )
    .unwrap();
    close(c.confining_pressure_pa, 2.1e6, 1e-12);
}

#[test]
fn a_seating_load_stays_in_the_strength_and_a_negative_tare_is_removed() {
    // A UCS record: 2 % of the peak load as a seating load while the piston closes (10
    // samples), then loading to 50 kN and a drop (linear pieces, 40 samples). ASTM D7012: the
    // strength is the largest load over the initial area.
    let a0 = PI / 4.0 * D * D;
    let mut force = vec![1000.0; 10];
    force.extend((1..=25).map(|i| 1000.0 + 49e3 * i as f64 / 25.0));
    force.extend((1..=15).map(|i| 50e3 - 10e3 * i as f64 / 15.0));
    let disp: Vec<f64> = (0..force.len())
        .map(|i| {
            if i < 10 {
                0.002e-3 * i as f64
            } else {
                0.02e-3 + 0.01e-3 * (i - 9) as f64
            }
        })
        .collect();
    let seated = record(&[
        (Channel::AxialForce, force.clone()),
        (Channel::AxialDisplacement, disp.clone()),
    ]);
    let c = reduce(&seated, &ReduceOptions::default()).unwrap();
    let peak = c
        .deviator_stress_pa
        .iter()
        .copied()
        .fold(f64::MIN, f64::max);
    close(peak, 50e3 / a0, 1e-12);
    assert!(
        c.corrections
            .iter()
            .any(|n| n.contains("kept") && n.contains("2.00 % of the peak")),
        "{:?}",
        c.corrections
    );
    // A load cell reading -500 N before loading (on a record without noise) is an offset:
    // removed, and said so.
    let tare: Vec<f64> = force.iter().map(|f| f - 1500.0).collect();
    let offset = record(&[
        (Channel::AxialForce, tare),
        (Channel::AxialDisplacement, disp),
    ]);
    let c = reduce(&offset, &ReduceOptions::default()).unwrap();
    let peak = c
        .deviator_stress_pa
        .iter()
        .copied()
        .fold(f64::MIN, f64::max);
    close(peak, 49e3 / a0, 1e-12);
    assert!(
        c.corrections
            .iter()
            .any(|n| n.contains("removed") && n.contains("load-cell offset")),
        "{:?}",
        c.corrections
    );
}
