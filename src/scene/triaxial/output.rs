//! Outputs of a triaxial run: the canonical [`Record`] (written as `curve.csv`), `monitor.csv`
//! (cracks by type, inertial number and unbalanced-force ratio over strain), the snapshots
//! ([`Series`]: VTK XML PolyData files and the ParaView collection listing them by time) and
//! the progress notes of the stages (the packing is written by [`crate::scene::packing`]).

use super::protocol::{Run, Sample};
use super::spec::{LateralBoundary, TriaxialSpec};
use crate::dem::{BondType, ContactLaw, Crack, CrackKind, ParallelBond, ParticleSet, Vec3, World};
use crate::error::{Error, Result};
use crate::record::{Channel, ChannelSource, Record, Specimen};
use crate::units::{Dimension, show};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// `monitor.csv`: per sample, strain, cracks by type, inertial number, unbalanced ratio and
/// the strain rate of the step.
pub fn monitor_csv(run: &Run) -> String {
    let mut out = String::from(
        "step,time_s,axial_strain_fraction,confining_pressure_Pa,tensile_cracks,shear_cracks,inertial_number,unbalanced_force_ratio,strain_rate_per_s\n",
    );
    for s in &run.samples {
        let _ = writeln!(
            out,
            "{},{:e},{:e},{:e},{},{},{:e},{:e},{:e}",
            s.step,
            s.time_s,
            s.axial_strain,
            s.confining_pa,
            s.tensile_cracks,
            s.shear_cracks,
            s.inertial_number,
            s.unbalanced_ratio,
            s.strain_rate
        );
    }
    out
}

/// Writes `text` to `path` atomically.
pub fn write(path: &Path, text: &str) -> Result<()> {
    crate::atomic::write_atomically(path, text)
}

/// The folder of the snapshot files, inside the output folder.
pub const SNAPSHOT_DIR: &str = "vtk";
/// The ParaView collection of the snapshots, inside the output folder.
pub const COLLECTION_FILE: &str = "snapshots.pvd";

/// What changes during shearing, copied out of the world for a snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Steps since the start of shearing.
    pub step: u64,
    /// Simulated time since the start of shearing, s.
    pub time_s: f64,
    /// Particle positions, m.
    pub pos: Vec<Vec3>,
    /// Particle velocities, m/s.
    pub vel: Vec<Vec3>,
    /// Whether each parallel bond (in the world's order) is intact.
    pub intact: Vec<bool>,
    /// Length of the crack log (the cracks of this state are its first `cracks` entries).
    pub cracks: usize,
}

impl State {
    /// The state of `world`, `step` steps and `time_s` seconds into shearing.
    pub fn of<L: ContactLaw>(world: &World<L>, step: u64, time_s: f64) -> Self {
        State {
            step,
            time_s,
            pos: world.particles.pos.clone(),
            vel: world.particles.vel.clone(),
            intact: world.bonds.iter().map(|b| b.intact).collect(),
            cracks: world.cracks.len(),
        }
    }
}

/// Why a snapshot was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moment {
    /// The start of shearing.
    Start,
    /// Every `output.vtk_every` steps.
    Every,
    /// The sample of the largest deviator.
    Peak,
    /// The end of the run.
    End,
}

impl Moment {
    fn describe(self) -> &'static str {
        match self {
            Moment::Start => "start of shearing",
            Moment::Every => "output.vtk_every",
            Moment::Peak => "peak deviator",
            Moment::End => "end of the run",
        }
    }
}

/// What a snapshot sees: a state and what does not change during shearing.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Positions, velocities, bond states and crack count.
    pub state: &'a State,
    /// Why it is shown.
    pub moment: Moment,
    /// The particles (radii, materials and ids; positions from `state`).
    pub particles: &'a ParticleSet,
    /// The parallel bonds (pairs; intact or broken from `state`).
    pub bonds: &'a [ParallelBond],
    /// The crack log of the run (at least `state.cracks` long).
    pub cracks: &'a [Crack],
    /// Particle positions at the start of shearing, m.
    pub start: &'a [Vec3],
    /// World step and simulated time (s) at the start of shearing.
    pub shear_start: (u64, f64),
}

/// The snapshots of a run: for each, `vtk/step_NNNNNNNN.vtp` (particles and intact bonds)
/// and `vtk/cracks_NNNNNNNN.vtp` (broken bonds), and at the end `snapshots.pvd` listing them
/// by time since the start of shearing (NNNNNNNN: steps since then).
#[derive(Debug)]
pub struct Series {
    out: PathBuf,
    shown: BTreeMap<u64, (f64, Vec<Moment>)>,
}

impl Series {
    /// Removes an earlier run's snapshots from the output folder `out` (its collection and
    /// the files of `vtk/` named as a series names them), so that a rerun into the same folder
    /// lists only its own steps; `vtk/` itself goes when that leaves it empty.
    pub fn clear(out: &Path) -> Result<()> {
        let collection = out.join(COLLECTION_FILE);
        if collection.is_file() {
            std::fs::remove_file(&collection).map_err(|e| Error::io(&collection, e))?;
        }
        let dir = out.join(SNAPSHOT_DIR);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            return Ok(());
        };
        for entry in entries {
            let path = entry.map_err(|e| Error::io(&dir, e))?.path();
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let ours = (name.starts_with("step_") || name.starts_with("cracks_"))
                && (name.ends_with(".vtp") || name.ends_with(".vtk"));
            if ours && path.is_file() {
                std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
            }
        }
        // Only an empty folder is removed; one holding other files stays.
        let _ = std::fs::remove_dir(&dir);
        Ok(())
    }

    /// A series writing into the output folder `out` (creates `vtk/`).
    pub fn new(out: &Path) -> Result<Self> {
        let dir = out.join(SNAPSHOT_DIR);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(Series {
            out: out.to_path_buf(),
            shown: BTreeMap::new(),
        })
    }

    /// Writes the snapshot of `frame`; a step already written is only marked with the
    /// frame's moment as well (its state is the same).
    pub fn write(&mut self, frame: &Frame) -> Result<()> {
        let step = frame.state.step;
        if let Some((_, moments)) = self.shown.get_mut(&step) {
            moments.push(frame.moment);
            return Ok(());
        }
        let (particles, cracks) = snapshot_files(step);
        write(&self.out.join(particles), &particles_vtp(frame))?;
        write(&self.out.join(cracks), &cracks_vtp(frame))?;
        self.shown
            .insert(step, (frame.state.time_s, vec![frame.moment]));
        Ok(())
    }

    /// Writes `snapshots.pvd`: every snapshot in order of time, with its moments.
    pub fn finish(self) -> Result<()> {
        let mut out = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (step, (time_s, moments)) in &self.shown {
            let why: Vec<&str> = moments.iter().map(|m| m.describe()).collect();
            let _ = writeln!(out, "<!-- step {step}: {} -->", why.join(", "));
            let (particles, cracks) = snapshot_files(*step);
            for (part, name, file) in [(0, "particles", particles), (1, "cracks", cracks)] {
                let _ = writeln!(
                    out,
                    "<DataSet timestep=\"{time_s:e}\" group=\"\" part=\"{part}\" name=\"{name}\" file=\"{file}\"/>"
                );
            }
        }
        out.push_str("</Collection>\n</VTKFile>\n");
        write(&self.out.join(COLLECTION_FILE), &out)
    }
}

/// The two files of the snapshot at `step`, relative to the output folder.
fn snapshot_files(step: u64) -> (String, String) {
    (
        format!("{SNAPSHOT_DIR}/step_{step:08}.vtp"),
        format!("{SNAPSHOT_DIR}/cracks_{step:08}.vtp"),
    )
}

/// The particles of `frame` as vertices (radius, material, id, broken-bond count,
/// displacement since the start of shearing, velocity) and its intact parallel bonds as lines.
fn particles_vtp(frame: &Frame) -> String {
    let (p, state) = (frame.particles, frame.state);
    let mut broken = vec![0i64; p.len()];
    let mut lines = Vec::new();
    for (b, &intact) in frame.bonds.iter().zip(&state.intact) {
        if intact {
            lines.extend([b.i as i64, b.j as i64]);
        } else {
            broken[b.i as usize] += 1;
            broken[b.j as usize] += 1;
        }
    }
    let mut out = vtp_head(state, p.len(), lines.len() / 2);
    out.push_str("<PointData Scalars=\"radius_m\" Vectors=\"displacement_m\">\n");
    floats(&mut out, "radius_m", 1, p.radius.iter().copied());
    ints(&mut out, "material", p.material.iter().map(|&m| m as i64));
    ints(&mut out, "id", p.id.iter().map(|&i| i as i64));
    ints(&mut out, "broken_bonds", broken);
    let moved = state.pos.iter().zip(frame.start).map(|(x, x0)| x - x0);
    floats(
        &mut out,
        "displacement_m",
        3,
        moved.flat_map(|d| [d.x, d.y, d.z]),
    );
    floats(&mut out, "velocity_m_s", 3, flat(&state.vel));
    out.push_str("</PointData>\n");
    vtp_geometry(&mut out, flat(&state.pos), p.len(), &lines);
    out
}

/// The broken bonds of `frame`, each a vertex at its contact point at failure: its type
/// (`crack_type` 0 tensile, 1 shear; `bond_type` 0 contact, 1 parallel) and when it broke
/// (`broken_step` and `broken_time_s` since the start of shearing; negative during
/// consolidation).
fn cracks_vtp(frame: &Frame) -> String {
    let cracks = &frame.cracks[..frame.state.cracks];
    let (s0, t0) = frame.shear_start;
    let mut out = vtp_head(frame.state, cracks.len(), 0);
    out.push_str("<PointData Scalars=\"crack_type\">\n");
    let kind = |c: &Crack| i64::from(c.kind == CrackKind::Shear);
    ints(&mut out, "crack_type", cracks.iter().map(kind));
    let bond = |c: &Crack| i64::from(c.bond == BondType::Parallel);
    ints(&mut out, "bond_type", cracks.iter().map(bond));
    let step = |c: &Crack| c.step as i64 - s0 as i64;
    ints(&mut out, "broken_step", cracks.iter().map(step));
    floats(
        &mut out,
        "broken_time_s",
        1,
        cracks.iter().map(|c| c.time - t0),
    );
    out.push_str("</PointData>\n");
    let points = cracks.iter().flat_map(|c| c.position);
    vtp_geometry(&mut out, points, cracks.len(), &[]);
    out
}

/// The opening of a PolyData file of `points` vertices and `lines` lines, with the state's
/// time (s since the start of shearing) and step as field data.
fn vtp_head(state: &State, points: usize, lines: usize) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n<FieldData>\n",
    );
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray>",
        state.time_s
    );
    let _ = writeln!(
        out,
        "<DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n</FieldData>",
        state.step
    );
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{points}\" NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    out
}

/// The points (m), one vertex per point and the lines (pairs of point indices), closing the
/// file.
fn vtp_geometry(out: &mut String, points: impl Iterator<Item = f64>, n: usize, lines: &[i64]) {
    out.push_str("<Points>\n");
    floats(out, "position_m", 3, points);
    out.push_str("</Points>\n<Verts>\n");
    ints(out, "connectivity", 0..n as i64);
    ints(out, "offsets", 1..=n as i64);
    out.push_str("</Verts>\n<Lines>\n");
    ints(out, "connectivity", lines.iter().copied());
    ints(out, "offsets", (1..=lines.len() as i64 / 2).map(|k| 2 * k));
    out.push_str("</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n");
}

fn flat(v: &[Vec3]) -> impl Iterator<Item = f64> + '_ {
    v.iter().flat_map(|x| [x.x, x.y, x.z])
}

/// An ASCII `Float64` array of `components` per tuple, one tuple a line.
fn floats(out: &mut String, name: &str, components: usize, values: impl Iterator<Item = f64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">"
    );
    for (k, v) in values.enumerate() {
        let end = if (k + 1) % components == 0 { '\n' } else { ' ' };
        let _ = write!(out, "{v:e}{end}");
    }
    out.push_str("</DataArray>\n");
}

/// An ASCII `Int64` array, one value a line.
fn ints(out: &mut String, name: &str, values: impl IntoIterator<Item = i64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Int64\" Name=\"{name}\" format=\"ascii\">"
    );
    for v in values {
        let _ = writeln!(out, "{v}");
    }
    out.push_str("</DataArray>\n");
}

/// The consolidation's progress note after `steps` steps: the (measured, target) lateral
/// and axial stresses, Pa.
pub fn consolidation_status(steps: u64, lateral: (f64, f64), axial: (f64, f64)) -> String {
    let pa = |v: f64| show(v, Dimension::Pressure);
    format!(
        "{steps} steps: lateral {} of {}, axial {} of {}",
        pa(lateral.0),
        pa(lateral.1),
        pa(axial.0),
        pa(axial.1)
    )
}

/// The shear stage's progress note: the `last` sample's strain and deviator against the
/// strain `limit`, and the peak deviator `q_peak` so far (Pa).
pub fn shear_status(last: &Sample, limit: f64, q_peak: f64) -> String {
    format!(
        "axial strain {} of {}, deviator {} (peak {})",
        show(last.axial_strain, Dimension::Strain),
        show(limit, Dimension::Strain),
        show(
            last.axial_stress_pa - last.confining_pa,
            Dimension::Pressure
        ),
        show(q_peak, Dimension::Pressure)
    )
}

/// The shear stage's closing note: why it ended (`stopped_at`: the axial strain at which the
/// post-peak drop ended it; `None`: the strain limit) and its `peak` (deviator in Pa, axial
/// strain).
pub fn shear_note(spec: &TriaxialSpec, stopped_at: Option<f64>, peak: (f64, f64)) -> String {
    let strain = |e: f64| show(e, Dimension::Strain);
    let peak = format!(
        "peak deviator {} at {} axial strain",
        show(peak.0, Dimension::Pressure),
        strain(peak.1)
    );
    match stopped_at {
        None => format!(
            "reached the axial strain limit of {}; {peak}",
            strain(spec.axial_strain_limit)
        ),
        Some(at) => format!(
            "stopped after the peak at {} axial strain: the deviator fell {} below it (loading.post_peak_drop); {peak}",
            strain(at),
            strain(spec.post_peak_drop.unwrap_or(0.0))
        ),
    }
}
