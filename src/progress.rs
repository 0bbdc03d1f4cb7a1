//! Progress of long work, reported to an observer the caller owns.
//!
//! The library never draws anything: a simulation, a calibration or a ladder of runs calls
//! an [`Observer`] as it goes, and the command line renders it (a progress bar); tests and
//! library users pass [`Silent`].

/// What a long job reports as it goes. Every method has an empty default, so an observer
/// implements only what it shows. Calls may come from several threads.
pub trait Observer: Sync {
    /// A task of `total` units starts; `unit` names them ("DEM runs", "steps").
    fn start(&self, _total: u64, _unit: &str) {}
    /// `done` units of the current task are complete; `status` is a short note (the best
    /// error so far, say), possibly empty.
    fn advance(&self, _done: u64, _status: &str) {}
    /// `done` units were replayed from an earlier run rather than computed, so they say
    /// nothing about the rate of the work still to do.
    fn replayed(&self, _done: u64) {}
    /// The task ended, with a closing note.
    fn finish(&self, _note: &str) {}
}

/// An observer that shows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

/// One report an observer received: the call (`"start"`, `"advance"`, `"replayed"` or
/// `"finish"`), its count (the task's total, the units done, or 0 for `finish`) and its
/// text (the unit, the status or the closing note; empty for `replayed`).
pub type Event = (&'static str, u64, String);

/// An observer that keeps every report in order: what a job reported, for tests and logs.
#[derive(Debug, Default)]
pub struct Recorder(std::sync::Mutex<Vec<Event>>);

impl Recorder {
    fn push(&self, event: &'static str, n: u64, text: &str) {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((event, n, text.to_string()));
    }

    /// The reports received, in order.
    pub fn into_events(self) -> Vec<Event> {
        self.0.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

impl Observer for Recorder {
    fn start(&self, total: u64, unit: &str) {
        self.push("start", total, unit);
    }
    fn advance(&self, done: u64, status: &str) {
        self.push("advance", done, status);
    }
    fn replayed(&self, done: u64) {
        self.push("replayed", done, "");
    }
    fn finish(&self, note: &str) {
        self.push("finish", 0, note);
    }
}
