//! Progress display for long runs: simulated time, steps per second, ETA.
//! Drawn on stderr, only when it is a terminal and the run is not `--quiet`
//! or `--json`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::Instant;

pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    end_time_s: f64,
}

impl Progress {
    /// A bar over `total_steps` steps of a run that ends at `end_time_s`.
    pub fn new(total_steps: u64, end_time_s: f64, visible: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(total_steps),
            if visible {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{bar:32} {pos}/{len} steps  {msg}  ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Self {
            bar,
            start: Instant::now(),
            end_time_s,
        }
    }

    /// Report that `step` steps are done at simulated time `time_s`.
    pub fn update(&self, step: u64, time_s: f64) {
        let elapsed = self.start.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_position(step);
        self.bar.set_message(format!(
            "t = {:.4} / {:.4} s  {:.1} steps/s",
            time_s,
            self.end_time_s,
            step as f64 / elapsed
        ));
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
