//! The progress bar: DEM runs used out of the budget, the best error so far and an ETA.

use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar over the run budget (hidden in tests and when not wanted).
pub struct Progress(ProgressBar);

impl Progress {
    /// A visible bar over `budget` runs, or a hidden one.
    pub fn new(budget: usize, visible: bool) -> Self {
        if !visible {
            return Progress(ProgressBar::hidden());
        }
        let bar = ProgressBar::new(budget as u64);
        let style = ProgressStyle::with_template(
            "{bar:30} {pos}/{len} DEM runs  best error {msg}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        Progress(bar)
    }

    /// Records `runs` used with the best error so far; `fresh` runs were just simulated
    /// (replayed runs do not count toward the ETA's rate).
    pub fn update(&self, runs: usize, best_error: f64, fresh: usize) {
        self.0.set_position(runs as u64);
        if fresh == 0 {
            self.0.reset_eta();
        }
        self.0.set_message(format!("{:.2} %", 100.0 * best_error));
    }

    /// Ends the bar with a final message.
    pub fn finish(&self, message: &str) {
        self.0.finish_with_message(message.to_string());
    }
}
