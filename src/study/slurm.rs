//! The Slurm backend: one job array per submission, each task running this same binary on a
//! bundle of runs (`triax study-task`), each run writing its result file atomically into the
//! shared output folder. The result files are the truth: after the arrays leave the queue,
//! tasks with a missing run are resubmitted by index; a run that failed deterministically
//! has a result (its error) and is not retried. The submitting process may die: the arrays
//! go on, and `--resume` waits for them (job ids in `slurm/jobs.txt`) before resubmitting.

use super::execute::bundle_runs;
use super::plan::Plan;
use super::result::read_result;
use crate::atomic::write_atomically;
use crate::error::{Error, Result};
use crate::progress::Observer;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// `[slurm]` of a study file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmFile {
    /// Runs per array task (bundle short runs: a task should last minutes).
    #[serde(default = "one")]
    pub bundle: usize,
    /// Extra `sbatch` options, one per `#SBATCH` line (`"--partition=short"`, `"--account=x"`).
    #[serde(default)]
    pub sbatch: Vec<String>,
    /// Time limit of a task, whole minutes (`--time`); none: the partition's default.
    pub time_minutes: Option<u32>,
    /// Seconds between queue polls (real clusters: 30-60).
    #[serde(default = "default_poll")]
    pub poll_s: f64,
    /// Resubmissions of tasks whose runs left no result.
    #[serde(default = "default_retries")]
    pub retries: usize,
    /// The triax executable the tasks run (default: the one submitting), e.g. a build on the
    /// cluster's shared filesystem.
    pub program: Option<PathBuf>,
    /// Largest array index the cluster accepts (`MaxArraySize` - 1); larger studies are
    /// split into several arrays with an index offset.
    #[serde(default = "default_max_index")]
    pub max_array_index: usize,
}

fn one() -> usize {
    1
}
fn default_poll() -> f64 {
    5.0
}
fn default_retries() -> usize {
    2
}
fn default_max_index() -> usize {
    1000
}

impl Default for SlurmFile {
    fn default() -> Self {
        SlurmFile {
            bundle: 1,
            sbatch: Vec::new(),
            time_minutes: None,
            poll_s: default_poll(),
            retries: default_retries(),
            program: None,
            max_array_index: default_max_index(),
        }
    }
}

/// The folder of the array script, the job ids and the task logs.
fn slurm_dir(out: &Path) -> PathBuf {
    out.join("slurm")
}

/// Runs the runs of `plan` without a result through Slurm: waits for arrays an earlier
/// submitter left in the queue, submits the tasks with missing runs, waits, and resubmits up
/// to `config.retries` times. Returns the runs still without a result.
pub fn run_slurm(
    plan: &Plan,
    config: &SlurmFile,
    out: &Path,
    observer: &dyn Observer,
) -> Result<Vec<usize>> {
    if config.bundle == 0 {
        return Err(Error::parameter("slurm.bundle", "must be at least 1"));
    }
    let out = std::fs::canonicalize(out).map_err(|e| Error::io(out, e))?;
    let dir = slurm_dir(&out);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let script = dir.join("array.sh");
    write_atomically(&script, array_script(plan, config, &out)?)?;
    observer.start(plan.runs.len() as u64, "runs");
    let progress = || {
        let done = plan
            .runs
            .iter()
            .filter(|r| read_result(&out, r).is_some())
            .count();
        observer.advance(done as u64, "on Slurm");
    };
    wait(&known_jobs(&dir), config.poll_s, &progress)?;
    for _ in 0..=config.retries {
        let tasks = missing_tasks(plan, &out, config.bundle);
        if tasks.is_empty() {
            break;
        }
        let mut jobs = Vec::new();
        for (offset, indices) in chunks(&tasks, config.max_array_index) {
            jobs.push(submit(&script, offset, &indices)?);
        }
        record_jobs(&dir, &jobs)?;
        wait(&jobs, config.poll_s, &progress)?;
    }
    observer.finish("");
    Ok(super::result::missing(&out, plan))
}

/// The array tasks with at least one run without a result.
fn missing_tasks(plan: &Plan, out: &Path, bundle: usize) -> Vec<usize> {
    (0..plan.runs.len().div_ceil(bundle))
        .filter(|&t| {
            bundle_runs(plan, t, bundle)
                .iter()
                .any(|r| read_result(out, r).is_none())
        })
        .collect()
}

/// Splits task numbers into arrays whose indices (task - offset) stay at most `max_index`.
fn chunks(tasks: &[usize], max_index: usize) -> Vec<(usize, Vec<usize>)> {
    let width = max_index + 1;
    let mut out: Vec<(usize, Vec<usize>)> = Vec::new();
    for &t in tasks {
        let offset = t / width * width;
        match out.last_mut() {
            Some((o, v)) if *o == offset => v.push(t - offset),
            _ => out.push((offset, vec![t - offset])),
        }
    }
    out
}

/// `1,3,5-7`: Slurm's `--array` list of sorted indices.
fn array_list(indices: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        while k + 1 < indices.len() && indices[k + 1] == indices[k] + 1 {
            k += 1;
        }
        parts.push(if indices[k] == start {
            start.to_string()
        } else {
            format!("{start}-{}", indices[k])
        });
        k += 1;
    }
    parts.join(",")
}

/// The array script: each task runs `triax study-task` on its bundle.
fn array_script(plan: &Plan, config: &SlurmFile, out: &Path) -> Result<String> {
    let exe = match &config.program {
        Some(p) => p.clone(),
        None => std::env::current_exe().map_err(|e| Error::io("the triax executable", e))?,
    };
    let quote = |p: &Path| format!("'{}'", p.display().to_string().replace('\'', "'\\''"));
    let mut s = String::from("#!/bin/bash\n");
    s += &format!("#SBATCH --job-name=triax-{}\n", plan.name.replace(' ', "_"));
    s += &format!(
        "#SBATCH --output={}\n",
        slurm_dir(out).join("task_%A_%a.log").display()
    );
    s += "#SBATCH --open-mode=append\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
    if let Some(minutes) = config.time_minutes {
        s += &format!("#SBATCH --time={minutes}\n");
    }
    for line in &config.sbatch {
        s += &format!("#SBATCH {line}\n");
    }
    s += "# The first argument is the index offset of this array (large studies use several).\n";
    s += &format!(
        "exec {} study-task --out {} --task \"$((SLURM_ARRAY_TASK_ID + ${{1:-0}}))\" --bundle {}\n",
        quote(&exe),
        quote(out),
        config.bundle
    );
    Ok(s)
}

/// Runs a Slurm command and returns its standard output; a missing command or a non-zero
/// exit is an error quoting its standard error.
fn slurm(program: &str, args: &[String]) -> Result<String> {
    let output = Command::new(program).args(args).output().map_err(|e| {
        Error::parameter(
            "--backend slurm",
            format!("cannot run `{program}` ({e}); is Slurm installed and on PATH?"),
        )
    })?;
    if !output.status.success() {
        return Err(Error::parameter(
            "--backend slurm",
            format!(
                "`{program} {}` failed ({}): {}",
                args.join(" "),
                output.status,
                String::from_utf8_lossy(&output.stderr).trim()
            ),
        ));
    }
    Ok(String::from_utf8_lossy(&output.stdout).into_owned())
}

/// Submits `indices` of the array script with index `offset`; returns the job id.
fn submit(script: &Path, offset: usize, indices: &[usize]) -> Result<String> {
    let args = vec![
        "--parsable".to_string(),
        format!("--array={}", array_list(indices)),
        script.display().to_string(),
        offset.to_string(),
    ];
    let id = slurm("sbatch", &args)?;
    // `--parsable` prints `ID` or `ID;CLUSTER`.
    Ok(id.trim().split(';').next().unwrap_or_default().to_string())
}

fn jobs_file(dir: &Path) -> PathBuf {
    dir.join("jobs.txt")
}

/// Job ids submitted for this output folder, oldest first.
fn known_jobs(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(jobs_file(dir))
        .unwrap_or_default()
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

fn record_jobs(dir: &Path, jobs: &[String]) -> Result<()> {
    let mut all = known_jobs(dir);
    all.extend(jobs.iter().cloned());
    write_atomically(&jobs_file(dir), all.join("\n") + "\n")
}

/// Waits until none of `jobs` is in the queue, calling `progress` after every poll.
fn wait(jobs: &[String], poll_s: f64, progress: &dyn Fn()) -> Result<()> {
    loop {
        progress();
        if !jobs.iter().any(|job| queued(job)) {
            return Ok(());
        }
        std::thread::sleep(Duration::from_secs_f64(poll_s.max(0.1)));
    }
}

/// Whether `job` (or a task of it) is still in the queue. `squeue` prints no line for a job
/// that finished, and fails for one that has left the controller's memory: both mean no.
fn queued(job: &str) -> bool {
    let args = ["-h", "-o", "%i %T", "-j", job].map(String::from);
    slurm("squeue", &args).is_ok_and(|text| text.lines().any(|l| !l.trim().is_empty()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_compress_runs_and_chunks_respect_the_largest_index() {
        assert_eq!(array_list(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
        assert_eq!(array_list(&[3]), "3");
        assert_eq!(
            chunks(&[0, 5, 999, 1000, 1003, 2500], 999),
            vec![(0, vec![0, 5, 999]), (1000, vec![0, 3]), (2000, vec![500])]
        );
    }
}
