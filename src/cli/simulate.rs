//! `triax simulate SCENE.toml --out DIR [--threads N] [--fidelity PRESET] [--check-rate]`:
//! runs a scene file.

use super::progress::Bar;
use std::path::PathBuf;
use triax::progress::Silent;
use triax::scene::triaxial::RunOptions;
use triax::scene::triaxial::fidelity::Preset;
use triax::scene::{SceneOutcome, SceneSummary};
use triax::units::{Dimension, show, sig4};

/// What each kind of scene writes into `--out` (the help's closing text).
const OUTPUTS: &str = "\
Outputs (in --out DIR; docs/scenes.md):
  free scenes      history.csv (time, particles, walls, energies), contacts.csv (unless
                   output.contacts = false), cracks.csv, summary.json (with the largest
                   overlap and contact force and the first impact)
  triaxial scenes  curve.csv (the shear stage, what `triax analyze` reads), summary.json,
                   monitor.csv, packing.txt, report/ (the figures and summary.json of
                   `triax analyze --report` for this curve) and, with output.vtk_every,
                   snapshots.pvd (open it in ParaView) listing vtk/step_N.vtp and
                   vtk/cracks_N.vtp";

/// Arguments of `triax simulate`.
#[derive(Debug, clap::Args)]
#[command(after_help = OUTPUTS)]
pub struct SimulateArgs {
    /// Scene file (TOML, `kind = "free"` or `"triaxial"`; schema in docs/scenes.md).
    pub scene: PathBuf,
    /// Output folder (created; an earlier run's snapshots in it are removed). What each kind
    /// of scene writes is listed below.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores; a triaxial scene's non-zero `numerics.threads`
    /// sets its own). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar (the phases of the run, with their ETA, on standard error).
    #[arg(long)]
    pub quiet: bool,
    /// Triaxial scenes: override the numerics with a preset (`fast`, `balanced`, `accurate`;
    /// docs/fidelity.md).
    #[arg(long, value_name = "PRESET")]
    pub fidelity: Option<Preset>,
    /// Triaxial scenes: rerun at half the strain rate and report the peak change (warns
    /// above 1 %).
    #[arg(long)]
    pub check_rate: bool,
}

/// Runs the scene, showing its phases on a bar labelled with the scene's name, and prints a
/// one-line summary.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let pool = super::thread_pool(args.threads)?;
    let name = args.scene.file_stem().map_or_else(
        || args.scene.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let bar = Bar::labelled(name);
    let options = RunOptions {
        observer: if args.quiet { &Silent } else { &bar },
        packings: None,
        fidelity: args.fidelity.map(Preset::fidelity),
        check_rate: args.check_rate,
    };
    let outcome = pool.install(|| triax::scene::simulate(&args.scene, &args.out, &options))?;
    let summary = match outcome {
        SceneOutcome::Free(s) => free_line(&s),
        SceneOutcome::Triaxial(s) => {
            for w in &s.warnings {
                eprintln!("warning: {w}");
            }
            let rate = s.rate_check.map_or(String::new(), |c| {
                format!(
                    ", peak change at {}/s {:+.2} %",
                    c.half_strain_rate,
                    100.0 * c.peak_change
                )
            });
            format!(
                "{} particles, confining {}, peak deviator {} at axial strain {} %, max inertial number {:.2e}{rate}, {} steps in {:.1} s (genesis {:.1} s)",
                s.particles,
                show(s.confining.target_pa, Dimension::Pressure),
                show(s.peak.deviator_stress_pa, Dimension::Pressure),
                sig4(100.0 * s.peak.axial_strain),
                s.inertial_number_max,
                s.steps,
                s.wall_time_s,
                s.genesis.wall_time_s,
            )
        }
    };
    println!(
        "{}: {summary}; outputs in {}",
        args.scene.display(),
        args.out.display()
    );
    Ok(())
}

/// The summary line of a free scene: counts, rate, and what its contacts did.
fn free_line(s: &SceneSummary) -> String {
    let mut line = format!(
        "{} particles, {} steps to t = {} s, {} contacts, {} intact bonds, {} cracks; {:.3e} particle-steps/s",
        s.particles,
        s.steps,
        sig4(s.time_s),
        s.contacts,
        s.bonds_intact,
        s.tensile_cracks + s.shear_cracks,
        s.particle_steps_per_s,
    );
    let i = &s.impact;
    if i.max_overlap_m > 0.0 {
        line += &format!(
            "; largest overlap {} m, largest contact force {} N",
            sig4(i.max_overlap_m),
            sig4(i.max_contact_force_n)
        );
    }
    if let Some(f) = &i.first_contact {
        line += &match (f.contact_duration_s, f.restitution_coefficient) {
            (Some(t), Some(e)) => format!(
                "; first contact lasted {}, restitution {}",
                show(t, Dimension::Time),
                sig4(e)
            ),
            (Some(t), None) => format!(
                "; first contact lasted {}, with no rebound",
                show(t, Dimension::Time)
            ),
            (None, _) => "; first contact still closed at the end".to_string(),
        };
    }
    line
}
