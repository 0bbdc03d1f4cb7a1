//! `triax simulate SCENE.toml --out DIR [--threads N] [--fidelity PRESET] [--check-rate]`:
//! runs a scene file.

use super::progress::Bar;
use std::path::PathBuf;
use triax::progress::Silent;
use triax::scene::triaxial::RunOptions;
use triax::scene::triaxial::fidelity::Preset;

/// Arguments of `triax simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scene file (TOML, `kind = "free"` or `"triaxial"`; schema in docs/scenes.md).
    pub scene: PathBuf,
    /// Output directory for history.csv, contacts.csv, cracks.csv and summary.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores; a triaxial scene's non-zero `numerics.threads`
    /// sets its own). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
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

/// Runs the scene and prints a one-line summary.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let pool = super::thread_pool(args.threads)?;
    let bar = Bar::default();
    let options = RunOptions {
        observer: if args.quiet { &Silent } else { &bar },
        packings: None,
        fidelity: args.fidelity.map(Preset::fidelity),
        check_rate: args.check_rate,
    };
    let outcome = pool.install(|| triax::scene::simulate(&args.scene, &args.out, &options))?;
    match outcome {
        triax::scene::SceneOutcome::Free(summary) => println!(
            "{}: {} particles, {} steps to t = {:e} s, {} contacts, {} intact bonds, {} cracks; {:.3e} particle-steps/s; outputs in {}",
            args.scene.display(),
            summary.particles,
            summary.steps,
            summary.time_s,
            summary.contacts,
            summary.bonds_intact,
            summary.tensile_cracks + summary.shear_cracks,
            summary.particle_steps_per_s,
            args.out.display()
        ),
        triax::scene::SceneOutcome::Triaxial(s) => {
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
            println!(
                "{}: {} particles, confining {:e} Pa, peak deviator {:e} Pa at axial strain {:.4e}, max inertial number {:.2e}{rate}, {} steps in {:.1} s (genesis {:.1} s); outputs in {}",
                args.scene.display(),
                s.particles,
                s.confining.target_pa,
                s.peak.deviator_stress_pa,
                s.peak.axial_strain,
                s.inertial_number_max,
                s.steps,
                s.wall_time_s,
                s.genesis.wall_time_s,
                args.out.display()
            )
        }
    }
    Ok(())
}
