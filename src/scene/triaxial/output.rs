//! Outputs of a triaxial run: the canonical [`Record`] (written as `curve.csv`), `monitor.csv`
//! (cracks by type, inertial number and unbalanced-force ratio over strain) and legacy-ASCII
//! VTK snapshots that ParaView opens (the packing is written by [`crate::scene::packing`]).

use super::protocol::{Frame, Run, Sample};
use super::spec::{LateralBoundary, TriaxialSpec};
use crate::error::Result;
use crate::record::{Channel, ChannelSource, Record, Specimen};
use std::fmt::Write as _;
use std::path::Path;

/// The `source` of a simulated record: boundary, confinement and seed.
pub fn source(spec: &TriaxialSpec) -> String {
    format!(
        "triaxial simulation ({} boundary, confining {:e} Pa, seed {})",
        match spec.lateral {
            LateralBoundary::Servo => "servo",
            LateralBoundary::Membrane => "membrane",
        },
        spec.confining_pa,
        spec.seed
    )
}

/// The canonical record of the shear stage (SI, compression positive).
pub fn record(spec: &TriaxialSpec, run: &Run, source: &str) -> Record {
    let channels = channels(spec, &run.samples);
    let mut record = Record {
        source: source.to_string(),
        specimen: Specimen {
            diameter_m: Some(spec.diameter_m),
            height_m: Some(run.initial_height_m),
            membrane_thickness_m: None,
        },
        confining_pressure_pa: Some(spec.confining_pa),
        conventions: vec![
            "simulated: compression positive, radial extension negative, zero at the start of shearing".into(),
        ],
        ..Record::default()
    };
    for (channel, values, reason) in channels {
        record.provenance.push(ChannelSource {
            channel,
            column: "simulated".into(),
            unit: channel
                .dimension()
                .map_or(String::new(), |d| d.si_symbol().to_string()),
            reason: reason.into(),
        });
        record.channels.insert(channel, values);
    }
    record
}

/// Each channel of the record: its values over the samples `s` and how they were measured.
fn channels(spec: &TriaxialSpec, s: &[Sample]) -> Vec<(Channel, Vec<f64>, &'static str)> {
    let column = |f: fn(&Sample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    vec![
        (
            Channel::Time,
            column(|x| x.time_s),
            "time since the start of shearing",
        ),
        (
            Channel::AxialForce,
            column(|x| x.axial_force_n),
            "mean of the two platen forces",
        ),
        (
            Channel::AxialDisplacement,
            column(|x| x.axial_displacement_m),
            "platen approach since the start of shearing",
        ),
        (
            Channel::AxialStress,
            column(|x| x.axial_stress_pa),
            "mean platen force over the current cross-section",
        ),
        (
            Channel::DeviatorStress,
            column(|x| x.axial_stress_pa - x.confining_pa),
            "axial stress minus the confinement applied",
        ),
        (
            Channel::AxialStrain,
            column(|x| x.axial_strain),
            "platen approach over the height at the start of shearing",
        ),
        (
            Channel::ConfiningPressure,
            column(|x| x.confining_pa),
            match spec.lateral {
                LateralBoundary::Servo => "measured stress on the servo wall",
                LateralBoundary::Membrane => {
                    "membrane pressure P + sigma_bp (source study eq. 14-15)"
                }
            },
        ),
        (
            Channel::RadialStrain,
            column(|x| x.radial_strain),
            match spec.lateral {
                LateralBoundary::Servo => "servo wall radius change",
                LateralBoundary::Membrane => "mean radial position of the membrane particles",
            },
        ),
        (
            Channel::VolumeChange,
            column(|x| x.volume_change_m3),
            "cylinder volume from height and radius",
        ),
    ]
}

/// `monitor.csv`: per sample, strain, cracks by type, inertial number, unbalanced ratio.
pub fn monitor_csv(run: &Run) -> String {
    let mut out = String::from(
        "step,time_s,axial_strain_fraction,confining_pressure_Pa,tensile_cracks,shear_cracks,inertial_number,unbalanced_force_ratio\n",
    );
    for s in &run.samples {
        let _ = writeln!(
            out,
            "{},{:e},{:e},{:e},{},{},{:e},{:e}",
            s.step,
            s.time_s,
            s.axial_strain,
            s.confining_pa,
            s.tensile_cracks,
            s.shear_cracks,
            s.inertial_number,
            s.unbalanced_ratio
        );
    }
    out
}

/// Writes `text` to `path` atomically.
pub fn write(path: &Path, text: &str) -> Result<()> {
    crate::atomic::write_atomically(path, text)
}

/// A legacy-ASCII VTK polydata snapshot: particles as vertices with radius, material,
/// displacement since the start of shearing (m) and broken-bond count; intact parallel
/// bonds as lines.
pub fn vtk(frame: &Frame) -> String {
    let (p, start) = (frame.particles, frame.start);
    let n = p.len();
    let mut broken = vec![0u32; n];
    let mut lines = Vec::new();
    for b in frame.bonds {
        if b.intact {
            lines.push((b.i, b.j));
        } else {
            broken[b.i as usize] += 1;
            broken[b.j as usize] += 1;
        }
    }
    let mut out = String::from(
        "# vtk DataFile Version 3.0\ntriax triaxial snapshot\nASCII\nDATASET POLYDATA\n",
    );
    let _ = writeln!(out, "POINTS {n} double");
    for x in &p.pos {
        let _ = writeln!(out, "{:e} {:e} {:e}", x.x, x.y, x.z);
    }
    let _ = writeln!(out, "VERTICES {n} {}", 2 * n);
    for q in 0..n {
        let _ = writeln!(out, "1 {q}");
    }
    let _ = writeln!(out, "LINES {} {}", lines.len(), 3 * lines.len());
    for (i, j) in &lines {
        let _ = writeln!(out, "2 {i} {j}");
    }
    let _ = writeln!(
        out,
        "POINT_DATA {n}\nSCALARS radius_m double 1\nLOOKUP_TABLE default"
    );
    for r in &p.radius {
        let _ = writeln!(out, "{r:e}");
    }
    out.push_str("SCALARS material int 1\nLOOKUP_TABLE default\n");
    for m in &p.material {
        let _ = writeln!(out, "{m}");
    }
    out.push_str("SCALARS broken_bonds int 1\nLOOKUP_TABLE default\n");
    for b in &broken {
        let _ = writeln!(out, "{b}");
    }
    out.push_str("VECTORS displacement_m double\n");
    for (x, x0) in p.pos.iter().zip(start) {
        let d = x - x0;
        let _ = writeln!(out, "{:e} {:e} {:e}", d.x, d.y, d.z);
    }
    out
}
