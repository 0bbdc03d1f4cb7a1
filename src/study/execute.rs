//! Running a study's runs: one run into its result file ([`run_one`]), a bundle of runs (a
//! Slurm array task, [`run_bundle`]), or every missing run on a local pool ([`run_local`]).

use super::plan::{Plan, Run};
use super::result::{Measured, RunOutcome, RunResult, missing, read_result, write_result};
use super::runner::{run_jobs, run_test};
use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::scene::triaxial::genesis::PackingCache;
use std::path::Path;

/// The plan's file in a study's output folder.
pub const PLAN_FILE: &str = "plan.json";

/// Runs `run` of `plan` and writes its result file into `out`. A run that fails for a reason
/// a rerun would repeat (numerical trouble, an invalid parameter set) is written as a failed
/// result; trouble reading or writing files is returned, and no result is written.
pub fn run_one(plan: &Plan, run: &Run, out: &Path, packings: &PackingCache) -> Result<RunResult> {
    let outcome = match run_test(&plan.spec(run), run.seed, packings) {
        Ok(o) => RunOutcome::Ok(Box::new(Measured::of(&o))),
        Err(e @ Error::Io { .. }) => return Err(e),
        Err(e) => RunOutcome::Failed {
            error: e.to_string(),
        },
    };
    let result = RunResult {
        run: run.index,
        point: run.point,
        seed: run.seed,
        hash: run.hash.clone(),
        outcome,
    };
    write_result(out, &result)?;
    Ok(result)
}

/// Writes `plan` into `out` (created if needed). An `out` that holds another study's plan
/// is refused unless `resume`; with `resume`, results whose hash no longer matches are rerun.
pub fn prepare(out: &Path, plan: &Plan, resume: bool) -> Result<()> {
    let path = out.join(PLAN_FILE);
    if path.exists() && !resume {
        return Err(Error::parameter(
            "--out",
            format!(
                "{} already holds a study; pass --resume to continue it, or choose another folder",
                out.display()
            ),
        ));
    }
    let runs = super::result::runs_dir(out);
    std::fs::create_dir_all(&runs).map_err(|e| Error::io(&runs, e))?;
    let json =
        serde_json::to_string_pretty(plan).map_err(|e| Error::parameter("plan", e.to_string()))?;
    crate::atomic::write_atomically(&path, &json)
}

/// Reads the plan written by [`prepare`].
pub fn read_plan(out: &Path) -> Result<Plan> {
    let path = out.join(PLAN_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::parse(&path, Some(e.line()), Some(e.column()), e.to_string()))
}

/// The runs of array task `task` when each task runs `bundle` consecutive runs.
pub fn bundle_runs(plan: &Plan, task: usize, bundle: usize) -> &[Run] {
    let start = (task * bundle).min(plan.runs.len());
    let end = (start + bundle).min(plan.runs.len());
    &plan.runs[start..end]
}

/// Runs the runs of task `task` (of `bundle` runs each) that have no result yet; returns
/// how many it ran.
pub fn run_bundle(plan: &Plan, out: &Path, task: usize, bundle: usize) -> Result<usize> {
    let runs = bundle_runs(plan, task, bundle);
    if runs.is_empty() {
        return Err(Error::parameter(
            "--task",
            format!(
                "task {task} has no runs (the plan has {} runs, {bundle} per task)",
                plan.runs.len()
            ),
        ));
    }
    let packings = PackingCache::default();
    let mut ran = 0;
    for run in runs.iter().filter(|r| read_result(out, r).is_none()) {
        run_one(plan, run, out, &packings)?;
        ran += 1;
    }
    Ok(ran)
}

/// Runs every run of `plan` without a result on `pool`, one run per worker, and reports each
/// finished run to `observer`. Returns how many it ran; the first I/O error after all runs.
pub fn run_local(
    plan: &Plan,
    out: &Path,
    pool: &rayon::ThreadPool,
    observer: &dyn Observer,
) -> Result<usize> {
    let todo: Vec<&Run> = missing(out, plan)
        .into_iter()
        .map(|i| &plan.runs[i])
        .collect();
    let done = plan.runs.len() - todo.len();
    observer.start(plan.runs.len() as u64, "runs");
    observer.replayed(done as u64);
    let packings = PackingCache::default();
    let offset = ProgressOffset {
        inner: observer,
        done: done as u64,
    };
    let cost = |r: &&Run| {
        let s = &plan.points[r.point].spec;
        s.particles as f64 / s.strain_rate
    };
    let results = run_jobs(pool, &todo, cost, &offset, |r| {
        run_one(plan, r, out, &packings)
    });
    observer.finish("");
    let ran = results.len();
    results.into_iter().collect::<Result<Vec<_>>>()?;
    Ok(ran)
}

/// Forwards progress counts shifted by the runs already done before this session.
struct ProgressOffset<'a> {
    inner: &'a dyn Observer,
    done: u64,
}

impl Observer for ProgressOffset<'_> {
    fn advance(&self, done: u64, status: &str) {
        self.inner.advance(self.done + done, status);
    }
}
