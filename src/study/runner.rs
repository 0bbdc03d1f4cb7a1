//! The "run many scenes" service: a work queue of jobs on a caller's thread pool.

use crate::error::Result;
use crate::progress::Observer;
use crate::scene::triaxial::genesis::PackingCache;
use crate::scene::triaxial::spec::TriaxialSpec;
use crate::scene::triaxial::{RunOptions, TriaxialOutcome, run_triaxial};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One triaxial test of a study: `spec` with packing `seed`, on one thread (a study runs its
/// tests side by side on the caller's pool), its genesis through the study's `packings`.
pub fn run_test(
    spec: &TriaxialSpec,
    seed: u64,
    packings: &PackingCache,
) -> Result<TriaxialOutcome> {
    let mut spec = spec.clone();
    spec.seed = seed;
    spec.numerics.threads = 1;
    let options = RunOptions {
        packings: Some(packings),
        ..Default::default()
    };
    run_triaxial(&spec, &options)
}

/// Runs `work` on every job on `pool`, one job per worker at a time; jobs start in order of
/// decreasing `cost` (ties keep their order), so the long ones do not finish last. Returns the
/// results in job order, whatever the pool size. `observer` hears `advance` after each job
/// (the number done so far); starting and finishing the task is the caller's.
pub fn run_jobs<J, R>(
    pool: &rayon::ThreadPool,
    jobs: &[J],
    cost: impl Fn(&J) -> f64,
    observer: &dyn Observer,
    work: impl Fn(&J) -> R + Sync,
) -> Vec<R>
where
    J: Sync,
    R: Send,
{
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| cost(&jobs[b]).total_cmp(&cost(&jobs[a])));
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::with_capacity(jobs.len()));
    pool.install(|| {
        rayon::scope(|scope| {
            for _ in 0..rayon::current_num_threads().min(jobs.len()) {
                scope.spawn(|_| {
                    while let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                        let result = work(&jobs[i]);
                        let mut done = done.lock().unwrap_or_else(|e| e.into_inner());
                        done.push((i, result));
                        observer.advance(done.len() as u64, "");
                    }
                });
            }
        })
    });
    let mut done = done.into_inner().unwrap_or_else(|e| e.into_inner());
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    #[test]
    fn results_come_in_job_order_and_long_jobs_start_first() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let started = Mutex::new(Vec::new());
        let jobs = [1.0, 3.0, 2.0, 3.0];
        let out = run_jobs(
            &pool,
            &jobs,
            |&c| c,
            &Silent,
            |&c| {
                started.lock().unwrap().push(c);
                10.0 * c
            },
        );
        assert_eq!(out, vec![10.0, 30.0, 20.0, 30.0]);
        assert_eq!(started.into_inner().unwrap(), vec![3.0, 3.0, 2.0, 1.0]);
        let wide = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        assert_eq!(run_jobs(&wide, &jobs, |&c| c, &Silent, |&c| 10.0 * c), out);
    }
}
