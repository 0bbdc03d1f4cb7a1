//! `triax bench`: time the DEM engine on a consolidated triaxial-like scene.

use super::progress::Bar;
use anyhow::Context;
use triax::bench::{self, BenchScene};
use triax::progress::Silent;
use triax::scene::triaxial::spec::TimestepEstimate;

/// Arguments of `triax bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Scene: `sand` (Table 4.3-like, unbonded) or `hydrostone` (Table 4.2, bonded).
    #[arg(long, default_value = "sand")]
    pub scene: String,
    /// Number of balls.
    #[arg(long, default_value_t = 15000)]
    pub particles: usize,
    /// Timed shearing steps (the build is timed apart).
    #[arg(long, default_value_t = 2000)]
    pub steps: u64,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Critical timestep the safety factor (0.8) multiplies: `per_ball` (PFC's estimate; the
    /// sand then runs at the peers' fixed step) or `network` (the whole network's).
    #[arg(long, default_value = "per_ball", value_parser = ["per_ball", "network"])]
    pub timestep: String,
    /// Packing file: read if it exists, else made by genesis and written there, so that later
    /// runs skip genesis (`build_s` then times assembly, consolidation and bonding). Its first
    /// line names the scene, size, seed and genesis input it was made for, and must match
    /// (docs/bench.md).
    #[arg(long, value_name = "FILE")]
    pub packing: Option<std::path::PathBuf>,
    /// Update every contact one at a time, without SIMD lanes (to compare the two paths;
    /// the results are the same to the bit).
    #[arg(long)]
    pub no_simd: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// No progress bar (the phases on standard error: genesis or the packing file,
    /// consolidation, the timed steps; drawn only where standard error is a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `triax bench`.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let scene: BenchScene = args.scene.parse()?;
    anyhow::ensure!(args.threads > 0, "--threads must be at least 1");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("cannot start the thread pool")?;
    let estimate = if args.timestep == "network" {
        TimestepEstimate::Network
    } else {
        TimestepEstimate::PerBall
    };
    let bar = Bar::labelled(format!("bench {} {}", scene.name(), args.particles));
    let r = pool.install(|| {
        bench::run(
            scene,
            args.particles,
            args.steps,
            (estimate, !args.no_simd),
            args.packing.as_deref(),
            if args.quiet { &Silent } else { &bar },
        )
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    println!(
        "{} particles ({} scene), {} thread{}, timestep {:.3e} s ({}), build {:.1} s",
        r.particles,
        r.scene,
        r.threads,
        if r.threads == 1 { "" } else { "s" },
        r.timestep_s,
        args.timestep,
        r.build_s
    );
    println!(
        "{} steps in {:.2} s ({:.2} s CPU): {:.1} steps/s, {:.3e} particle-steps/s, {:.3e} simulated s per s",
        r.steps, r.run_s, r.cpu_s, r.steps_per_s, r.particle_steps_per_s, r.simulated_s_per_s
    );
    println!(
        "contacts per particle {:.2}, bonds {}, engine {:.0} B/particle, peak RSS {:.1} MiB",
        r.contacts_per_particle,
        r.bonds,
        r.engine_bytes_per_particle,
        r.peak_rss_bytes as f64 / 1048576.0
    );
    println!(
        "memory traffic: the engine's arrays once per step {:.2} GB/s, against {:.2} GB/s that this host streams through a buffer of that size on the same threads (near it, the passes are bound by memory)",
        r.engine_bytes_per_s / 1e9,
        r.stream_bytes_per_s / 1e9
    );
    println!(
        "axial strain {:.3e}, lateral stress {:.4} MPa",
        r.axial_strain,
        r.lateral_stress / 1e6
    );
    Ok(())
}
