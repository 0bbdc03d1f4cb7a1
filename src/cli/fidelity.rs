//! `triax fidelity SCENE_OR_CONFIG --out DIR [--packings N] [--axes A,B] [--threads N]`:
//! the speed/accuracy ladder of one triaxial scene (docs/fidelity.md).

use super::progress::Bar;
use anyhow::Context;
use std::path::{Path, PathBuf};
use triax::Error;
use triax::calibrate::config;
use triax::fidelity::table::{table, write_all};
use triax::fidelity::{Axis, Ladder, run_ladder};
use triax::progress::{Observer, Silent};
use triax::scene::triaxial::spec::TriaxialSpec;

/// Arguments of `triax fidelity`.
#[derive(Debug, clap::Args)]
pub struct FidelityArgs {
    /// A triaxial scene file, or a calibration config (its scene template is used).
    #[arg(value_name = "SCENE_OR_CONFIG")]
    pub scene: PathBuf,
    /// Output directory for fidelity.csv, fidelity.md and fidelity.svg.
    #[arg(long)]
    pub out: PathBuf,
    /// Packings (seeds: the scene's, +1, +2...) per setting.
    #[arg(long, default_value_t = 2)]
    pub packings: usize,
    /// Axes to vary around the base (comma-separated): resolution, rate, density, damping,
    /// safety, lateral, presets. Default: all.
    #[arg(long, value_delimiter = ',')]
    pub axes: Option<Vec<Axis>>,
    /// Worker threads, one run each (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the ladder and writes the table.
pub fn run(args: FidelityArgs) -> anyhow::Result<()> {
    let scene = load_scene(&args.scene)?;
    let axes = args.axes.unwrap_or_else(|| Axis::ALL.to_vec());
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        anyhow::ensure!(n > 0, "--threads must be at least 1");
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("cannot start the thread pool")?;
    let ladder = Ladder::standard(&axes);
    let bar = Bar::default();
    let observer: &dyn Observer = if args.quiet { &Silent } else { &bar };
    let outcome = run_ladder(&scene, ladder, args.packings, &pool, observer)?;
    let t = table(&outcome)?;
    let names: Vec<&str> = axes.iter().map(|a| a.name()).collect();
    let command = format!(
        "triax fidelity {} --packings {} --axes {}",
        args.scene.display(),
        args.packings,
        names.join(",")
    );
    write_all(&args.out, &t, &command)?;
    for w in &t.warnings {
        eprintln!("warning: {w}");
    }
    for r in t.rows.iter().filter(|r| r.axis == "presets") {
        println!(
            "{}: {} balls, {} s per run, peak error {}",
            r.label,
            r.particles,
            r.wall_time_s
                .map_or("-".into(), |w| format!("{:.1}", w.mean)),
            r.peak_error
                .map_or("-".into(), |e| format!("{:+.2} %", 100.0 * e.mean))
        );
    }
    println!(
        "{} settings, {} runs; outputs in {}",
        t.rows.len(),
        outcome.runs.len(),
        args.out.display()
    );
    Ok(())
}

/// The triaxial spec of a scene file (`kind = "triaxial"`) or of a calibration config (its
/// scene template with the `[fixed]` values applied, analysed by its `[analysis]` profile).
fn load_scene(path: &Path) -> triax::Result<TriaxialSpec> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let table: toml::Table = config::parse_toml(path, &text)?;
    match (table.get("kind"), table.get("scene")) {
        (Some(_), _) => triax::scene::triaxial::read_scene(path, &text),
        (None, Some(_)) => {
            let cal = config::load(path)?;
            let mut spec = cal.space.template.resolve()?;
            spec.analysis = cal.analysis;
            Ok(spec)
        }
        (None, None) => Err(Error::parse(
            path,
            None,
            None,
            "neither a triaxial scene (`kind = \"triaxial\"`) nor a calibration config (`scene = ...`)",
        )),
    }
}
