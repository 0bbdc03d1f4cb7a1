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
