//! The terminal rendering of library progress: an indicatif bar per task.

use indicatif::{ProgressBar, ProgressStyle};
use std::sync::Mutex;
use triax::progress::Observer;

/// Draws each task the library starts as a progress bar on standard error.
#[derive(Default)]
pub struct Bar(Mutex<Option<ProgressBar>>);

impl Bar {
    fn with(&self, f: impl FnOnce(&ProgressBar)) {
        if let Some(bar) = self.0.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            f(bar);
        }
    }
}

impl Observer for Bar {
    fn start(&self, total: u64, unit: &str) {
        let bar = ProgressBar::new(total);
        let template = format!("{{bar:30}} {{pos}}/{{len}} {unit}  {{msg}}  ETA {{eta}}");
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style);
        }
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar);
    }

    fn advance(&self, done: u64, status: &str) {
        self.with(|bar| {
            bar.set_position(done);
            bar.set_message(status.to_string());
        });
    }

    fn replayed(&self, done: u64) {
        self.with(|bar| {
            bar.set_position(done);
            bar.reset_eta();
        });
    }

    fn finish(&self, note: &str) {
        self.with(|bar| bar.finish_with_message(note.to_string()));
    }
}
