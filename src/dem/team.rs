//! A team of threads for the passes of a step: the calling thread and helpers that wait for
//! the next pass spinning instead of asleep.
//!
//! Why not rayon for the passes: a rayon worker that finds no work spins for about 33
//! yields (8 us here) and then sleeps, and waking it costs tens of microseconds (on the
//! 2-core machine a park/unpark round trip measures 63 us, a spin round trip 0.14 us). A
//! step has three passes with short serial gaps between them, and the thread that finishes
//! its share of a pass first also sleeps in the join, so on 2 threads a 2000-ball step paid
//! about three wake-ups (measured: 3.5 context switches per step) and ran no faster than
//! on one. rayon offers no setting for this; a team does one thing: run `f(c)` for
//! `c in 0..n` across its threads and return when all are done.
//!
//! Each thread owns a contiguous block of a pass's indices and takes them from the front;
//! one that runs out takes from the back of another's block. So a thread keeps to the same
//! chunks pass after pass (their particles and force records stay in its core's cache) and
//! the load still balances. Helpers spin for up to [`SPIN_LIMIT`] after a pass, then park
//! until the next one.

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::SeqCst};
use std::sync::{Arc, Mutex};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

/// How long a helper spins for the next pass before it parks.
const SPIN_LIMIT: Duration = Duration::from_micros(500);

type Payload = Box<dyn std::any::Any + Send>;

/// The pass being run: `f` with its lifetime erased (see the SAFETY note in [`Team::run`]).
#[derive(Clone, Copy)]
struct Job {
    f: *const (dyn Fn(usize) + Sync),
}

// SAFETY: `f` points to a `Sync` closure, so calling it from another thread is allowed; the
// pointer is only dereferenced while `Team::run` keeps the closure alive.
unsafe impl Send for Job {}

/// State shared by the caller and the helpers.
struct Shared {
    /// Bumped to publish a pass (or the stop).
    generation: AtomicU64,
    job: Mutex<Option<Job>>,
    /// Each thread's block of the current pass (thread 0 is the caller), see [`Block`].
    blocks: Vec<AtomicU64>,
    /// Helpers done with the current pass.
    arrived: AtomicUsize,
    /// One flag per helper: parked (or about to park).
    parked: Vec<AtomicBool>,
    stop: AtomicBool,
    panic: Mutex<Option<Payload>>,
}

/// A fixed set of threads that run parallel passes (see the module doc).
pub struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
    /// Held for a whole pass: a team shared by two worlds runs their passes one at a time.
    busy: Mutex<()>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Team({} threads)", self.threads())
    }
}

impl Team {
    /// A team of `threads` threads in all: the caller of [`Team::run`] and `threads - 1`
    /// helpers (at least none).
    pub fn new(threads: usize) -> Self {
        let helpers = threads.saturating_sub(1);
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            blocks: (0..=helpers).map(|_| AtomicU64::new(0)).collect(),
            arrived: AtomicUsize::new(0),
            parked: (0..helpers).map(|_| AtomicBool::new(false)).collect(),
            stop: AtomicBool::new(false),
            panic: Mutex::new(None),
        });
        let helpers = (0..helpers)
            .map(|k| {
                let shared = Arc::clone(&shared);
                thread::Builder::new()
                    .name(format!("triax-team-{}", k + 1))
                    .spawn(move || helper(&shared, k))
                    .expect("spawning a team thread")
            })
            .collect();
        Team {
            shared,
            helpers,
            busy: Mutex::new(()),
        }
    }

    /// Threads in the team, the caller included.
    pub fn threads(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Calls `f(c)` once for every `c` in `0..n`, spread over the team, and returns when all
    /// calls have returned. A panic in `f` is raised again here, after the pass has ended.
    pub fn run(&self, n: usize, f: &(dyn Fn(usize) + Sync)) {
        if self.helpers.is_empty() || n <= 1 {
            (0..n).for_each(f);
            return;
        }
        let _busy = self.busy.lock().unwrap_or_else(|e| e.into_inner());
        let s = &*self.shared;
        // SAFETY: the erased closure is dereferenced only by helpers that saw this pass's
        // generation, and this function does not return (or unwind) before every helper
        // has arrived, that is, has stopped calling it; the job is cleared before return.
        let erased: *const (dyn Fn(usize) + Sync + 'static) = unsafe { std::mem::transmute(f) };
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(Job { f: erased });
        let threads = s.blocks.len();
        for (k, block) in s.blocks.iter().enumerate() {
            block.store(Block::pack(k * n / threads, (k + 1) * n / threads), SeqCst);
        }
        s.arrived.store(0, SeqCst);
        s.generation.fetch_add(1, SeqCst);
        for (k, parked) in s.parked.iter().enumerate() {
            if parked.load(SeqCst) {
                self.helpers[k].thread().unpark();
            }
        }
        claim(s, 0, f);
        while s.arrived.load(SeqCst) < self.helpers.len() {
            std::hint::spin_loop();
        }
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
        if let Some(payload) = s.panic.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(payload);
        }
    }

    /// `f(c, items[c])` for every chunk `c`, spread over the team; the results in chunk
    /// order (so whatever thread ran a chunk, the caller sees the same vector).
    pub fn map<I: Send, R: Send>(&self, items: Vec<I>, f: impl Fn(usize, I) -> R + Sync) -> Vec<R> {
        if self.helpers.is_empty() || items.len() <= 1 {
            return items
                .into_iter()
                .enumerate()
                .map(|(c, i)| f(c, i))
                .collect();
        }
        let slots: Vec<Mutex<(Option<I>, Option<R>)>> = items
            .into_iter()
            .map(|i| Mutex::new((Some(i), None)))
            .collect();
        self.run(slots.len(), &|c| {
            let mut slot = slots[c].lock().unwrap_or_else(|e| e.into_inner());
            let item = slot.0.take().expect("each chunk is claimed once");
            slot.1 = Some(f(c, item));
        });
        slots
            .into_iter()
            .map(|m| {
                m.into_inner()
                    .unwrap_or_else(|e| e.into_inner())
                    .1
                    .expect("every chunk ran")
            })
            .collect()
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.stop.store(true, SeqCst);
        self.shared.generation.fetch_add(1, SeqCst);
        for h in &self.helpers {
            h.thread().unpark();
        }
        for h in self.helpers.drain(..) {
            // A helper never panics itself (panics in `f` are caught).
            let _ = h.join();
        }
    }
}

/// A block of indices `front..back` packed in one atomic word (front low, back high), so
/// that its owner and a thief claim from it without a lock.
struct Block;

impl Block {
    fn pack(front: usize, back: usize) -> u64 {
        front as u64 | (back as u64) << 32
    }

    /// Claims the block's first index (`from_back`: its last), if any is left.
    fn take(block: &AtomicU64, from_back: bool) -> Option<usize> {
        let mut word = block.load(SeqCst);
        loop {
            let (front, back) = ((word & 0xffff_ffff) as usize, (word >> 32) as usize);
            if front >= back {
                return None;
            }
            let (taken, rest) = if from_back {
                (back - 1, Block::pack(front, back - 1))
            } else {
                (front, Block::pack(front + 1, back))
            };
            match block.compare_exchange_weak(word, rest, SeqCst, SeqCst) {
                Ok(_) => return Some(taken),
                Err(now) => word = now,
            }
        }
    }
}

/// Thread `k`'s part of the current pass: its own block from the front, then the others'
/// from the back, calling `f` on each index; the first panic is kept for the caller.
fn claim(s: &Shared, k: usize, f: &(dyn Fn(usize) + Sync)) {
    let threads = s.blocks.len();
    let others = (1..threads).map(|d| ((k + d) % threads, true));
    for (b, from_back) in std::iter::once((k, false)).chain(others) {
        while let Some(c) = Block::take(&s.blocks[b], from_back) {
            if let Err(payload) = catch_unwind(AssertUnwindSafe(|| f(c))) {
                s.panic
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(payload);
            }
        }
    }
}

/// Helper `k`: waits for each new generation (spinning, then parked), joins its pass.
fn helper(s: &Shared, k: usize) {
    let mut seen = 0;
    loop {
        let since = Instant::now();
        loop {
            let g = s.generation.load(SeqCst);
            if g != seen {
                seen = g;
                break;
            }
            if since.elapsed() < SPIN_LIMIT {
                std::hint::spin_loop();
                continue;
            }
            s.parked[k].store(true, SeqCst);
            // Checked again after raising the flag: a pass published in between is seen
            // here, or its publisher sees the flag and unparks.
            if s.generation.load(SeqCst) == seen {
                thread::park();
            }
            s.parked[k].store(false, SeqCst);
        }
        if s.stop.load(SeqCst) {
            return;
        }
        let job = *s.job.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(job) = job {
            // SAFETY: see `Team::run`: the pass is live until this helper arrives.
            let f = unsafe { &*job.f };
            claim(s, k + 1, f);
        }
        s.arrived.fetch_add(1, SeqCst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn every_index_runs_exactly_once_pass_after_pass() {
        let team = Team::new(3);
        for n in [0, 1, 2, 7, 100] {
            let hits: Vec<AtomicU32> = (0..n).map(|_| AtomicU32::new(0)).collect();
            for _ in 0..50 {
                team.run(n, &|c| {
                    hits[c].fetch_add(1, SeqCst);
                });
            }
            assert!(hits.iter().all(|h| h.load(SeqCst) == 50), "n = {n}");
        }
    }

    #[test]
    fn parked_helpers_wake_for_the_next_pass() {
        let team = Team::new(2);
        let sum = AtomicUsize::new(0);
        team.run(4, &|c| {
            sum.fetch_add(c, SeqCst);
        });
        // The helper parks once it has spun SPIN_LIMIT (it may be scheduled late).
        let since = Instant::now();
        while !team.shared.parked[0].load(SeqCst) {
            assert!(since.elapsed() < Duration::from_secs(10), "idle helper parks");
            thread::sleep(SPIN_LIMIT);
        }
        team.run(4, &|c| {
            sum.fetch_add(c, SeqCst);
        });
        assert_eq!(sum.load(SeqCst), 12);
    }

    #[test]
    fn a_panic_in_a_pass_reaches_the_caller_and_the_team_goes_on() {
        let team = Team::new(2);
        let caught = catch_unwind(AssertUnwindSafe(|| {
            team.run(8, &|c| assert!(c != 5, "index five"));
        }));
        assert!(caught.is_err());
        let count = AtomicUsize::new(0);
        team.run(8, &|_| {
            count.fetch_add(1, SeqCst);
        });
        assert_eq!(count.load(SeqCst), 8);
    }
}
