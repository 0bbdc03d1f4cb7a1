//! `triax synth`: write synthetic load-frame files (a preset, or one explicit test).

use anyhow::Context;
use std::path::PathBuf;
use triax::labdata::synth::{self, SynthSpec};
use triax::units::{Dimension, PSI, parse_quantity};

/// Arguments of `triax synth`.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// A preset: hydrostone, sand, layered_1in or layered_half_in (writes its files and README.md).
    #[arg(long, conflicts_with_all = ["ucs", "friction", "modulus", "poisson", "confining", "rows", "seed", "noise"])]
    pub preset: Option<String>,
    /// Unconfined compressive strength with unit, e.g. `5846psi` (default: hydrostone).
    #[arg(long)]
    pub ucs: Option<String>,
    /// Friction coefficient f = tan(phi) (default 0.56).
    #[arg(long)]
    pub friction: Option<f64>,
    /// Young's modulus with unit, e.g. `900000psi` or `6.2GPa`.
    #[arg(long)]
    pub modulus: Option<String>,
    /// Poisson's ratio (default 0.28).
    #[arg(long)]
    pub poisson: Option<f64>,
    /// Confining pressure with unit, e.g. `300psi` (default 300 psi).
    #[arg(long)]
    pub confining: Option<String>,
    /// Number of shear-stage rows (default 1500).
    #[arg(long)]
    pub rows: Option<usize>,
    /// Noise seed (default 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Load noise, standard deviation as a fraction of the peak load (default 0.0005).
    #[arg(long)]
    pub noise: Option<f64>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `triax synth`.
pub fn run(args: SynthArgs) -> anyhow::Result<()> {
    if let Some(name) = &args.preset {
        for path in synth::write_preset(name, &args.out)? {
            println!("wrote {}", path.display());
        }
        return Ok(());
    }
    let base = SynthSpec::default();
    let pressure = |name: &str, text: &Option<String>, default: f64| -> anyhow::Result<f64> {
        text.as_deref()
            .map_or(Ok(default), |t| {
                parse_quantity(name, t, Dimension::Pressure)
            })
            .map_err(Into::into)
    };
    let spec = SynthSpec {
        ucs_pa: pressure("--ucs", &args.ucs, base.ucs_pa)?,
        youngs_modulus_pa: pressure("--modulus", &args.modulus, base.youngs_modulus_pa)?,
        confining_pa: pressure("--confining", &args.confining, base.confining_pa)?,
        friction_coefficient: args.friction.unwrap_or(base.friction_coefficient),
        poisson_ratio: args.poisson.unwrap_or(base.poisson_ratio),
        rows: args.rows.unwrap_or(base.rows),
        seed: args.seed.unwrap_or(base.seed),
        noise_fraction: args.noise.unwrap_or(base.noise_fraction),
        ..base
    };
    spec.validate()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let path = args.out.join(format!(
        "synthetic_{}psi_seed{}.txt",
        (spec.confining_pa / PSI).round(),
        spec.seed
    ));
    std::fs::write(&path, synth::write_load_frame_file(&spec))
        .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
