//! A team of threads for the passes of a step: the calling thread and helpers that wait for
//! the next pass spinning instead of asleep.
//!
//! Why not rayon for the passes: a rayon worker that finds no work spins for about 33
//! yields (microseconds) and then sleeps, and waking it costs tens of microseconds (a
//! park/unpark round trip, against a fraction of a microsecond for a spin round trip). A
//! step has three passes with short serial gaps between them, and the thread that finishes
//! its share of a pass first also sleeps in the join, so on 2 threads a 2000-ball step pays
//! about three wake-ups and runs no faster than on one. rayon offers no setting for this; a
//! team does one thing: run `f(c)` for `c in 0..n` across its threads and return when all
//! are done.
//!
//! Each thread owns a contiguous block of a pass's indices and takes them from the front;
//! one that runs out takes from the back of another's block. So, in passes of the same
//! length (the contact and the motion pass: one chunk per 512 particles), a thread keeps to
//! the same chunks pass after pass (their particles and force records stay in its core's
//! cache), and the load still balances. A helper that is late for a pass (parked, or off
//! its core) simply misses it: the others take its block. Helpers spin for up to
//! [`SPIN_LIMIT`] after a pass, then park until the next one.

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
    /// Helpers that joined the current pass and have not left it.
    active: AtomicUsize,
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
    /// helpers (fewer if the system refuses to start more; none for `threads <= 1`).
    pub fn new(threads: usize) -> Self {
        let helpers = threads.saturating_sub(1);
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            blocks: (0..=helpers).map(|_| AtomicU64::new(0)).collect(),
            active: AtomicUsize::new(0),
            parked: (0..helpers).map(|_| AtomicBool::new(false)).collect(),
            stop: AtomicBool::new(false),
            panic: Mutex::new(None),
        });
        let helpers = (0..helpers)
            .map_while(|k| {
                let shared = Arc::clone(&shared);
                thread::Builder::new()
                    .name(format!("triax-team-{}", k + 1))
                    .spawn(move || helper(&shared, k))
                    .ok()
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
    /// calls have returned. A panic in `f` is raised again here once the pass has ended (at
    /// once, with the rest of the pass skipped, when the caller runs it alone: no helpers or
    /// `n <= 1`). `f` must not call `run` on the same team (it would wait for itself).
    pub fn run(&self, n: usize, f: &(dyn Fn(usize) + Sync)) {
        if self.helpers.is_empty() || n <= 1 {
            (0..n).for_each(f);
            return;
        }
        assert!(n <= u32::MAX as usize, "a pass of {n} chunks");
        let _busy = lock(&self.busy);
        let s = &*self.shared;
        // Blocks of helpers that failed to start stay empty.
        let threads = self.threads();
        for (k, block) in s.blocks.iter().enumerate() {
            let (front, back) = (
                k.min(threads) * n / threads,
                (k + 1).min(threads) * n / threads,
            );
            block.store(Block::pack(front, back), SeqCst);
        }
        // SAFETY: a helper dereferences the erased closure only after joining the pass, which
        // it can do only while `job` holds it; `PassEnd` (dropped on every way out of this
        // function, unwinding included) clears `job` and waits until every helper that
        // joined has left, so no use outlives `f`.
        let erased: *const (dyn Fn(usize) + Sync + 'static) = unsafe { std::mem::transmute(f) };
        *lock(&s.job) = Some(Job { f: erased });
        let end = PassEnd(s);
        s.generation.fetch_add(1, SeqCst);
        for (k, parked) in s.parked.iter().enumerate() {
            if parked.load(SeqCst) {
                self.helpers[k].thread().unpark();
            }
        }
        claim(s, 0, f);
        drop(end);
        if let Some(payload) = lock(&s.panic).take() {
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
            let item = lock(&slots[c])
                .0
                .take()
                .expect("each chunk is claimed once");
            let result = f(c, item);
            lock(&slots[c]).1 = Some(result);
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

/// A world's team, made on first use; a clone of the world starts without one (worlds
/// stepped on different threads must not queue behind each other's passes).
#[derive(Debug, Default)]
pub(crate) struct TeamSlot(Option<(usize, Arc<Team>)>);

impl Clone for TeamSlot {
    fn clone(&self) -> Self {
        TeamSlot(None)
    }
}

impl TeamSlot {
    /// The team of `threads` threads, made (or remade, if the count changed) here.
    pub(crate) fn get(&mut self, threads: usize) -> Arc<Team> {
        match &self.0 {
            Some((asked, team)) if *asked == threads => Arc::clone(team),
            _ => Arc::clone(&self.0.insert((threads, Arc::new(Team::new(threads)))).1),
        }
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
            // Panics in `f` are caught; a helper ends early only if a caught panic's payload
            // panics when dropped, and then there is nothing left to report.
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
                lock(&s.panic).get_or_insert(payload);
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
        // Join the pass if it is still on (a late helper may find it over, or find a later
        // one: either is fine, the blocks belong to whatever pass `job` holds).
        let job = {
            let job = lock(&s.job);
            if job.is_some() {
                s.active.fetch_add(1, SeqCst);
            }
            *job
        };
        if let Some(job) = job {
            let _leave = Leave(s);
            // SAFETY: see `Team::run`: the pass outlives every helper that joined it.
            let f = unsafe { &*job.f };
            claim(s, k + 1, f);
        }
    }
}

/// Ends a pass on drop: no helper joins any more, and the ones that joined have left.
struct PassEnd<'a>(&'a Shared);

impl Drop for PassEnd<'_> {
    fn drop(&mut self) {
        *lock(&self.0.job) = None;
        let since = Instant::now();
        while self.0.active.load(SeqCst) > 0 {
            // Usually a few microseconds; a helper that lost its core takes longer, so
            // give the core back after a while.
            if since.elapsed() < SPIN_LIMIT {
                std::hint::spin_loop();
            } else {
                thread::yield_now();
            }
        }
    }
}

/// A helper leaving its pass (on drop, so also if it unwinds).
struct Leave<'a>(&'a Shared);

impl Drop for Leave<'_> {
    fn drop(&mut self) {
        self.0.active.fetch_sub(1, SeqCst);
    }
}

/// Locks `m`, ignoring poisoning (every value guarded here stays valid if a holder panics).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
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
    fn uneven_work_is_shared_and_map_keeps_chunk_order() {
        let team = Team::new(3);
        // The last block is the heaviest, so the others must steal from it.
        let items: Vec<u64> = (0..60).collect();
        let out = team.map(items, |c, x| {
            let spins = if c >= 40 { 20_000 } else { 10 };
            (0..spins).fold(x, |a, k| std::hint::black_box(a ^ k))
                ^ (0..spins).fold(0, |a, k| a ^ k)
        });
        assert_eq!(out, (0..60).collect::<Vec<u64>>());
    }

    #[test]
    fn two_callers_share_a_team_one_pass_at_a_time() {
        let team = Team::new(2);
        let count = AtomicUsize::new(0);
        thread::scope(|scope| {
            for _ in 0..2 {
                scope.spawn(|| {
                    for _ in 0..200 {
                        team.run(16, &|_| {
                            count.fetch_add(1, SeqCst);
                        });
                    }
                });
            }
        });
        assert_eq!(count.load(SeqCst), 2 * 200 * 16);
    }

    fn on_helper() -> bool {
        thread::current()
            .name()
            .is_some_and(|n| n.starts_with("triax-team"))
    }

    /// A pass of two indices on a 2-thread team in which the caller's index waits (up to
    /// 10 s) until the helper has taken the other, then `helper_does` on the helper. True if
    /// the helper took its index.
    fn pass_with_the_helper(team: &Team, helper_does: impl Fn() + Sync) -> bool {
        let helper_ran = AtomicBool::new(false);
        team.run(2, &|_| {
            if on_helper() {
                helper_ran.store(true, SeqCst);
                helper_does();
            } else {
                let since = Instant::now();
                while !helper_ran.load(SeqCst) && since.elapsed() < Duration::from_secs(10) {
                    thread::sleep(Duration::from_micros(50));
                }
            }
        });
        helper_ran.load(SeqCst)
    }

    #[test]
    fn a_panic_on_a_helper_reaches_the_caller() {
        let team = Team::new(2);
        let caught = catch_unwind(AssertUnwindSafe(|| {
            pass_with_the_helper(&team, || panic!("on the helper"))
        }));
        assert!(
            caught.is_err(),
            "the helper's panic is raised in the caller"
        );
    }

    #[test]
    fn parked_helpers_wake_for_the_next_pass() {
        let team = Team::new(2);
        assert!(
            pass_with_the_helper(&team, || ()),
            "the helper joins a pass"
        );
        // The helper parks once it has spun SPIN_LIMIT (it may be scheduled late).
        let since = Instant::now();
        while !team.shared.parked[0].load(SeqCst) {
            assert!(
                since.elapsed() < Duration::from_secs(10),
                "idle helper parks"
            );
            thread::sleep(SPIN_LIMIT);
        }
        assert!(
            pass_with_the_helper(&team, || ()),
            "the parked helper wakes and joins the next pass"
        );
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
