//! `triax study STUDY.toml --out DIR [--backend local|slurm] [--resume]` and its array task,
//! `triax study-task --out DIR --task N --bundle B`.

use super::progress::Bar;
use std::path::PathBuf;
use triax::progress::Silent;
use triax::study::{Backend, StudyOptions, execute, run_study};

/// Arguments of `triax study`.
#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// Study file (TOML: a base scene, axes of scene fields, packings per point; schema in
    /// docs/studies.md).
    pub study: PathBuf,
    /// Output folder: plan.json, runs/, results.csv/.parquet, points.csv/.parquet,
    /// peak_AXIS.svg, curves.svg, summary.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Where the runs execute: `local` (this machine's cores) or `slurm` (job arrays through
    /// sbatch; the output folder must be on a filesystem the nodes share).
    #[arg(long, default_value = "local")]
    pub backend: Backend,
    /// Continue the study in --out: only runs without a result file are run (on Slurm,
    /// arrays still queued from an earlier submission are waited for first).
    #[arg(long)]
    pub resume: bool,
    /// Worker threads of the local backend (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the study and prints each trend on one line.
pub fn run(args: StudyArgs) -> anyhow::Result<()> {
    let pool = super::thread_pool(args.threads)?;
    let bar = Bar::default();
    let options = StudyOptions {
        backend: args.backend,
        resume: args.resume,
        observer: if args.quiet { &Silent } else { &bar },
    };
    let summary = run_study(&args.study, &args.out, &options, &pool)?;
    for t in &summary.trends {
        let slice = if t.slice.is_empty() {
            String::new()
        } else {
            format!(" [{}]", t.slice)
        };
        println!(
            "{}{slice}: peak {} by {:+.1} % from first to last level ({} runs){}",
            t.axis,
            t.direction,
            100.0 * t.change_relative,
            t.runs,
            if t.monotonic {
                ", monotonic beyond the scatter"
            } else {
                ""
            }
        );
    }
    println!(
        "{} runs ({} run now) in {:.1} s; outputs in {}",
        summary.runs,
        summary.ran,
        summary.wall_time_s,
        args.out.display()
    );
    anyhow::ensure!(
        summary.missing.is_empty(),
        "{} runs have no result ({:?}); rerun with --resume",
        summary.missing.len(),
        summary.missing
    );
    Ok(())
}

/// Arguments of `triax study-task`, the entry point of a Slurm array task.
#[derive(Debug, clap::Args)]
pub struct StudyTaskArgs {
    /// The study's output folder (holding plan.json).
    #[arg(long)]
    pub out: PathBuf,
    /// Task number: runs task*bundle .. task*bundle+bundle-1 of the plan.
    #[arg(long)]
    pub task: usize,
    /// Runs per task.
    #[arg(long, default_value_t = 1)]
    pub bundle: usize,
}

/// Runs one array task's runs that have no result yet.
pub fn run_task(args: StudyTaskArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.bundle > 0, "--bundle must be at least 1");
    let plan = execute::read_plan(&args.out)?;
    let ran = execute::run_bundle(&plan, &args.out, args.task, args.bundle)?;
    println!("task {}: {ran} runs", args.task);
    Ok(())
}
