//! Scene outputs: `history.csv` (one row per output step: time, chosen particles' state,
//! walls, contact count, energies), `contacts.csv` (long format: one row per active contact
//! per output step), `cracks.csv` (the crack log) and `summary.json` (with the extremes of
//! the contacts and the first impact). All values in SI units, named in the column headers
//! and keys.

use crate::dem::{ContactLaw, Crack, Energy, World};
use crate::error::{Error, Result};
use serde::Serialize;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `history.csv` and `contacts.csv` as a run proceeds.
pub struct HistoryWriter {
    history: BufWriter<File>,
    history_path: PathBuf,
    contacts: Option<(BufWriter<File>, PathBuf)>,
    chosen: Vec<usize>,
    out: PathBuf,
}

/// Creates the output folder `out` and its parents; a file in the way is an error naming it.
pub(crate) fn create_out_dir(out: &Path) -> Result<()> {
    if let Some(file) = out.ancestors().find(|a| a.is_file()) {
        let what = if file == out {
            "is a file, not a folder".to_string()
        } else {
            format!("{} is a file, not a folder", file.display())
        };
        let cause = std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("{what} (the outputs of a run go into a folder)"),
        );
        return Err(Error::io(out, cause));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))
}

fn create(path: &Path) -> Result<BufWriter<File>> {
    File::create(path)
        .map(BufWriter::new)
        .map_err(|e| Error::io(path, e))
}

impl HistoryWriter {
    /// Creates the files in `out` (and `out` itself) and writes the headers.
    pub fn create<L: ContactLaw>(
        out: &Path,
        world: &World<L>,
        chosen: Vec<usize>,
        contacts: bool,
    ) -> Result<Self> {
        create_out_dir(out)?;
        let history_path = out.join("history.csv");
        let mut history = create(&history_path)?;
        let mut header = vec![
            "step".to_string(),
            "time_s".into(),
            "contacts".into(),
            "bonds_intact".into(),
            "cracks".into(),
        ];
        for &q in &chosen {
            let id = world.particles.id[q];
            for c in [
                "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s", "wy_rad_s",
                "wz_rad_s",
            ] {
                header.push(format!("p{id}_{c}"));
            }
        }
        for w in world.walls() {
            for c in [
                "x_m", "y_m", "z_m", "radius_m", "vx_m_s", "vy_m_s", "vz_m_s", "vr_m_s", "fx_N",
                "fy_N", "fz_N", "fr_N", "contacts",
            ] {
                header.push(format!("{}_{c}", w.name));
            }
        }
        for c in [
            "kinetic",
            "contact_strain",
            "bond_strain",
            "slip",
            "viscous",
            "damping",
            "bond_break",
            "boundary_work",
            "external_work",
            "balance",
        ] {
            header.push(format!("energy_{c}_J"));
        }
        writeln!(history, "{}", header.join(",")).map_err(|e| Error::io(&history_path, e))?;
        let contacts = if contacts {
            let path = out.join("contacts.csv");
            let mut f = create(&path)?;
            writeln!(
                f,
                "step,time_s,i,j,overlap_m,normal_force_N,shear_force_N,bonded"
            )
            .map_err(|e| Error::io(&path, e))?;
            Some((f, path))
        } else {
            None
        };
        Ok(HistoryWriter {
            history,
            history_path,
            contacts,
            chosen,
            out: out.to_path_buf(),
        })
    }

    /// Appends the state of `world`; particles are named by their ids (ball-wall contacts have
    /// `j` = `wall:NAME`).
    pub fn record<L: ContactLaw>(&mut self, world: &World<L>) -> Result<()> {
        let p = &world.particles;
        let mut row = vec![
            world.step_count.to_string(),
            world.time.to_string(),
            world.contact_count().to_string(),
            world.intact_bond_count().to_string(),
            world.cracks.len().to_string(),
        ];
        for &q in &self.chosen {
            for v in [p.pos[q], p.vel[q], p.spin[q]] {
                row.extend(v.iter().map(f64::to_string));
            }
        }
        for w in world.walls() {
            let (point, radius) = match w.shape {
                crate::dem::WallShape::Plane { point, .. } => (point, 0.0),
                crate::dem::WallShape::Cylinder { point, radius, .. } => (point, radius),
            };
            row.extend(point.iter().map(f64::to_string));
            row.push(radius.to_string());
            row.extend(w.velocity.iter().map(f64::to_string));
            row.push(w.radial_velocity.to_string());
            row.extend(w.force.iter().map(f64::to_string));
            row.push(w.radial_force.to_string());
            row.push(w.contact_count.to_string());
        }
        let e = world.energy();
        for v in [
            e.kinetic,
            e.contact_strain,
            e.bond_strain,
            e.slip,
            e.viscous,
            e.damping,
            e.bond_break,
            e.boundary_work,
            e.external_work,
            e.total(),
        ] {
            row.push(v.to_string());
        }
        writeln!(self.history, "{}", row.join(","))
            .map_err(|e| Error::io(&self.history_path, e))?;
        if let Some((f, path)) = &mut self.contacts {
            let (step, time) = (world.step_count, world.time);
            for c in world.contacts.states.iter().filter(|c| c.is_active()) {
                writeln!(
                    f,
                    "{step},{time},{},{},{},{},{},{}",
                    p.id[c.i as usize],
                    p.id[c.j as usize],
                    c.overlap,
                    world.contact_normal_force(c),
                    c.shear.norm(),
                    c.bond.is_some()
                )
                .map_err(|e| Error::io(&*path, e))?;
            }
            for c in world.wall_contacts.states.iter().filter(|c| c.is_active()) {
                let name = &world.walls()[c.j as usize].name;
                writeln!(
                    f,
                    "{step},{time},{},wall:{name},{},{},{},false",
                    p.id[c.i as usize],
                    c.overlap,
                    world.wall_contact_normal_force(c),
                    c.shear.norm()
                )
                .map_err(|e| Error::io(&*path, e))?;
            }
        }
        Ok(())
    }

    /// Flushes the files and writes `cracks.csv`.
    pub fn finish<L: ContactLaw>(mut self, world: &World<L>) -> Result<()> {
        self.history
            .flush()
            .map_err(|e| Error::io(&self.history_path, e))?;
        if let Some((mut f, path)) = self.contacts.take() {
            f.flush().map_err(|e| Error::io(&path, e))?;
        }
        let path = self.out.join("cracks.csv");
        let mut f = create(&path)?;
        let io = |e| Error::io(&path, e);
        writeln!(f, "step,time_s,kind,bond,i,j,x_m,y_m,z_m,tensile,shear").map_err(io)?;
        for c in &world.cracks {
            writeln!(
                f,
                "{},{},{:?},{:?},{},{},{},{},{},{},{}",
                c.step,
                c.time,
                c.kind,
                c.bond,
                c.particles[0],
                c.particles[1],
                c.position[0],
                c.position[1],
                c.position[2],
                c.tensile,
                c.shear
            )
            .map_err(|e| Error::io(&path, e))?;
        }
        f.flush().map_err(|e| Error::io(&path, e))
    }
}

/// Final wall state in the summary.
#[derive(Debug, Clone, Serialize)]
pub struct WallSummary {
    /// Wall name.
    pub name: String,
    /// Force of the balls on the wall in N.
    pub force_n: [f64; 3],
    /// Cylinder: outward radial force in N.
    pub radial_force_n: f64,
    /// Balls touching it.
    pub contacts: usize,
}

/// What the contacts of a run did, watched after every step.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Impact {
    /// Largest overlap of any contact (ball-ball or ball-wall) over the run, m.
    pub max_overlap_m: f64,
    /// Largest elastic normal force of any contact over the run, N.
    pub max_contact_force_n: f64,
    /// The first contact to close between bodies neither bonded nor touching at the start,
    /// followed until it opens (`null`: none closed).
    pub first_contact: Option<FirstContact>,
}

/// The first contact of a run to close between bodies neither bonded nor touching at the
/// start: an impact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FirstContact {
    /// Ids of its particles: two balls, or one ball touching `wall`.
    pub particles: Vec<u32>,
    /// The wall's name, for a ball-wall contact.
    pub wall: Option<String>,
    /// Simulated time at the end of the step in which it closed, s.
    pub start_time_s: f64,
    /// How long it stayed closed, s (`null`: still closed at the end).
    pub contact_duration_s: Option<f64>,
    /// Normal closing speed of its two bodies as it closed, m/s.
    pub impact_speed_m_s: f64,
    /// Normal separation speed as it opened, m/s.
    pub rebound_speed_m_s: Option<f64>,
    /// Rebound speed over impact speed (`null`: still closed, or the bodies were not
    /// separating as it opened).
    pub restitution_coefficient: Option<f64>,
}

/// What `summary.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct SceneSummary {
    /// Scene kind.
    pub kind: String,
    /// Contact law.
    pub law: String,
    /// Number of particles.
    pub particles: usize,
    /// Steps run.
    pub steps: u64,
    /// Final simulated time in s.
    pub time_s: f64,
    /// Final timestep in s.
    pub timestep_s: f64,
    /// Active ball-ball contacts at the end.
    pub contacts: usize,
    /// Intact bonds at the end.
    pub bonds_intact: usize,
    /// Tensile cracks.
    pub tensile_cracks: usize,
    /// Shear cracks.
    pub shear_cracks: usize,
    /// Final energies in J.
    pub energy: Energy,
    /// Energy balance residual (J): change of kinetic + strain + dissipated - supplied.
    pub energy_balance_j: f64,
    /// Final wall states.
    pub walls: Vec<WallSummary>,
    /// Wall-clock time of the stepping in s.
    pub wall_clock_s: f64,
    /// Particle-steps per second of wall-clock time.
    pub particle_steps_per_s: f64,
    /// Largest overlap and contact force, and the first contact (keys at the top level).
    #[serde(flatten)]
    pub impact: Impact,
}

impl SceneSummary {
    /// Builds the summary of a finished run (what its contacts did: `impact`) and writes
    /// `summary.json` into `out`.
    pub fn write<L: ContactLaw>(
        out: &Path,
        kind: &str,
        law: &str,
        world: &World<L>,
        (steps, elapsed): (u64, f64),
        impact: Impact,
    ) -> Result<Self> {
        let count =
            |k: crate::dem::CrackKind| world.cracks.iter().filter(|c: &&Crack| c.kind == k).count();
        let e = world.energy();
        let summary = SceneSummary {
            kind: kind.into(),
            law: law.into(),
            particles: world.particles.len(),
            steps,
            time_s: world.time,
            timestep_s: world.timestep(),
            contacts: world.contact_count(),
            bonds_intact: world.intact_bond_count(),
            tensile_cracks: count(crate::dem::CrackKind::Tensile),
            shear_cracks: count(crate::dem::CrackKind::Shear),
            energy: e,
            energy_balance_j: e.total() - world.initial_energy_total(),
            walls: world
                .walls()
                .iter()
                .map(|w| WallSummary {
                    name: w.name.clone(),
                    force_n: w.force.into(),
                    radial_force_n: w.radial_force,
                    contacts: w.contact_count,
                })
                .collect(),
            wall_clock_s: elapsed,
            particle_steps_per_s: if elapsed > 0.0 {
                world.particles.len() as f64 * steps as f64 / elapsed
            } else {
                0.0
            },
            impact,
        };
        let path = out.join("summary.json");
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| Error::analysis("summary.json", e.to_string()))?;
        crate::atomic::write_atomically(&path, text + "\n")?;
        Ok(summary)
    }
}
