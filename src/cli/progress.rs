//! The terminal rendering of library progress: an indicatif bar per task.
//!
//! A plain [`Bar`] shows each task as `done/total unit` (a calibration's DEM runs, a study's
//! runs). A [`Bar::labelled`] one shows the tasks of one job under its name, each task a
//! phase of it (a scene's genesis, consolidation, shearing): the phase, the percentage, the
//! ETA and the library's note (cut to the terminal's width); a task of unknown length is a
//! spinner with its elapsed time. Finished phases stay on screen with their closing note
//! (a counted one's on a line of its own, whole). Where standard error is not a terminal
//! (a log file, a batch job) a plain bar writes a line per unit done instead of drawing.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Duration;
use triax::progress::Observer;

/// How often a spinner redraws itself.
const SPINNER_TICK: Duration = Duration::from_millis(200);

/// Draws each task the library starts as a progress bar on standard error.
#[derive(Default)]
pub struct Bar {
    label: Option<String>,
    task: Mutex<Option<Task>>,
}

/// The task being drawn: its bar, what it counts and how many (0: unknown).
struct Task {
    bar: ProgressBar,
    unit: String,
    total: u64,
    /// Write a line per advance (a plain bar, standard error not a terminal).
    log: bool,
}

impl Bar {
    /// A bar whose tasks are the phases of the job `label` (a scene's name).
    pub fn labelled(label: impl Into<String>) -> Self {
        Bar {
            label: Some(label.into()),
            task: Mutex::default(),
        }
    }

    fn with(&self, f: impl FnOnce(&Task)) {
        if let Some(task) = self.task.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            f(task);
        }
    }

    /// The style of a task of `total` units (0: unknown) named `unit`, running or `done`.
    fn style(&self, total: u64, unit: &str, done: bool) -> Option<ProgressStyle> {
        let head = match self.label {
            Some(_) => format!("{{prefix}}  {unit}  "),
            None => String::new(),
        };
        let body = match (total > 0, self.label.is_some(), done) {
            (false, true, false) => "{spinner} {elapsed}  {wide_msg}".to_string(),
            (false, false, false) => "{spinner} {elapsed}  {msg}".to_string(),
            (false, _, true) => "done in {elapsed}  {msg}".to_string(),
            (true, false, false) => {
                format!("{{bar:30}} {{pos}}/{{len}} {unit}  {{msg}}  ETA {{eta}}")
            }
            (true, false, true) => {
                format!("{{bar:30}} {{pos}}/{{len}} {unit}  {{msg}}  in {{elapsed}}")
            }
            (true, true, false) => "{bar:20} {percent:>3} %  ETA {eta}  {wide_msg}".to_string(),
            (true, true, true) => "{bar:20} {percent:>3} %  in {elapsed}\n  {msg}".to_string(),
        };
        ProgressStyle::with_template(&(head + &body)).ok()
    }
}

impl Observer for Bar {
    fn start(&self, total: u64, unit: &str) {
        let bar = if total > 0 {
            ProgressBar::new(total)
        } else {
            ProgressBar::new_spinner()
        };
        if let Some(style) = self.style(total, unit, false) {
            bar.set_style(style);
        }
        if let Some(label) = &self.label {
            bar.set_prefix(label.clone());
        }
        if total == 0 {
            bar.enable_steady_tick(SPINNER_TICK);
        }
        let task = Task {
            bar,
            unit: unit.to_string(),
            total,
            log: self.label.is_none() && !std::io::stderr().is_terminal(),
        };
        let previous = self
            .task
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .replace(task);
        if let Some(previous) = previous.filter(|p| !p.bar.is_finished()) {
            previous.bar.abandon();
        }
    }

    fn advance(&self, done: u64, status: &str) {
        self.with(|task| {
            if task.log && done > task.bar.position() {
                eprintln!(
                    "{done}/{} {}: {status} ({} s)",
                    task.total,
                    task.unit,
                    task.bar.elapsed().as_secs()
                );
            }
            task.bar.set_position(done);
            task.bar.set_message(status.to_string());
        });
    }

    fn replayed(&self, done: u64) {
        self.with(|task| {
            task.bar.set_position(done);
            task.bar.reset_eta();
        });
    }

    fn finish(&self, note: &str) {
        self.with(|task| {
            if let Some(style) = self.style(task.total, &task.unit, true) {
                task.bar.set_style(style);
            }
            if task.log {
                eprintln!("{}: {note} ({} s)", task.unit, task.bar.elapsed().as_secs());
            }
            task.bar.finish_with_message(note.to_string());
        });
    }
}
