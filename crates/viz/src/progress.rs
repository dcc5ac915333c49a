//! Progress on the command line: a live line during a solve and an overall
//! bar for batch commands, drawn on stderr with `indicatif`.
//!
//! Both are silent when `quiet` is set or when stderr is not a terminal
//! (piped, redirected, CI), so they never pollute a log or a `--json`
//! output; all their methods are then no-ops. They can be shared with a
//! solver callback: every method takes `&self`, and both types are `Send`
//! and `Sync` and cheap to clone.
//!
//! ```
//! use mott_viz::progress::{BatchProgress, Progress};
//! use std::time::Duration;
//!
//! let p = Progress::new(true); // quiet: draws nothing
//! p.set_label("bookshelf");
//! p.on_iteration(0, 12, 3.25, 1.5e-4, Duration::from_millis(840));
//! p.finish();
//!
//! let batch = BatchProgress::new(4, "bench", true);
//! for scene in ["freebody", "bookshelf", "drone", "dual_arm"] {
//!     batch.set_message(scene); // what runs now
//!     batch.inc(scene);         // one done
//! }
//! batch.finish();
//! ```
//!
//! The live line reads like
//! `⠙ bookshelf  round 1  iter  42  obj 1.2345e0  inf_pr 3.1e-6  1.24 s`,
//! the batch bar like `bench [=======>      ] 5/12  drone (mott, rho 3)  00:07`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// Where a reporter draws: stderr when it is a terminal and not `quiet`,
/// nowhere otherwise.
fn target(quiet: bool) -> ProgressDrawTarget {
    if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr_with_hz(10)
    }
}

/// The live line of one solve: label, round, iteration, objective, primal
/// infeasibility and elapsed time.
#[derive(Debug, Clone)]
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A reporter on stderr; silent if `quiet` or if stderr is not a
    /// terminal.
    pub fn new(quiet: bool) -> Self {
        Self::with_target(target(quiet))
    }

    /// A reporter drawing on any `indicatif` target (tests, custom
    /// terminals).
    pub fn with_target(target: ProgressDrawTarget) -> Self {
        let bar = ProgressBar::with_draw_target(None, target);
        bar.set_style(
            ProgressStyle::with_template("{spinner} {prefix}{msg}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message("starting");
        bar.enable_steady_tick(Duration::from_millis(120));
        Progress { bar }
    }

    /// True when nothing is drawn.
    pub fn is_hidden(&self) -> bool {
        self.bar.is_hidden()
    }

    /// A label before the numbers (the scene's name, say).
    pub fn set_label(&self, label: &str) {
        self.bar.set_prefix(if label.is_empty() {
            String::new()
        } else {
            format!("{label}  ")
        });
    }

    /// Report one solver iteration (call it from the solver's intermediate
    /// callback; redraws are limited to 10 per second).
    pub fn on_iteration(
        &self,
        round: usize,
        iteration: usize,
        objective: f64,
        inf_pr: f64,
        elapsed: Duration,
    ) {
        self.bar
            .set_message(iteration_line(round, iteration, objective, inf_pr, elapsed));
    }

    /// Print a line above the live line (without garbling it).
    pub fn println(&self, line: &str) {
        self.bar.println(line);
    }

    /// Remove the live line (call when the solve is over, before printing
    /// the result).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// The text of the live line after the label.
pub fn iteration_line(
    round: usize,
    iteration: usize,
    objective: f64,
    inf_pr: f64,
    elapsed: Duration,
) -> String {
    format!(
        "round {round}  iter {iteration:>4}  obj {objective:.4e}  inf_pr {inf_pr:.1e}  {:.2} s",
        elapsed.as_secs_f64()
    )
}

/// The overall bar of a batch command (`mott bench`, `mott sweep`).
#[derive(Debug, Clone)]
pub struct BatchProgress {
    bar: ProgressBar,
}

impl BatchProgress {
    /// A bar of `total` items labelled `label`, on stderr; silent if
    /// `quiet` or if stderr is not a terminal.
    pub fn new(total: u64, label: &str, quiet: bool) -> Self {
        Self::with_target(total, label, target(quiet))
    }

    /// A bar drawing on any `indicatif` target.
    pub fn with_target(total: u64, label: &str, target: ProgressDrawTarget) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), target);
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix} [{bar:30.cyan/blue}] {pos}/{len}  {msg}  {elapsed}",
            )
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_prefix(label.to_string());
        BatchProgress { bar }
    }

    /// True when nothing is drawn.
    pub fn is_hidden(&self) -> bool {
        self.bar.is_hidden()
    }

    /// Say what runs now.
    pub fn set_message(&self, msg: &str) {
        self.bar.set_message(msg.to_string());
    }

    /// One more item done; `msg` says which.
    pub fn inc(&self, msg: &str) {
        self.bar.set_message(msg.to_string());
        self.bar.inc(1);
    }

    /// Items done so far.
    pub fn position(&self) -> u64 {
        self.bar.position()
    }

    /// Print a line above the bar (a table row, a warning).
    pub fn println(&self, line: &str) {
        self.bar.println(line);
    }

    /// Remove the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
