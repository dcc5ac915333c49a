//! Progress on the command line, for the subcommands to call.
//!
//! The reporters live in `mott_viz::progress` (with their tests) and are
//! re-exported here, so that a subcommand writes
//! `use super::progress::{Progress, BatchProgress};`. Both draw on stderr,
//! and only when stderr is a terminal and `--quiet` was not given; then
//! every call is a no-op, so callers never need to check.
//!
//! # A solve: one live line
//!
//! ```text
//! ⠙ bookshelf  round 1  iter   42  obj 1.2345e0  inf_pr 3.1e-6  1.24 s
//! ```
//!
//! ```ignore
//! let progress = Progress::new(args.quiet);
//! progress.set_label(&scene.name);
//! let start = std::time::Instant::now();
//! // in the solver's intermediate callback (every method takes &self, and
//! // Progress is Send + Sync + Clone):
//! progress.on_iteration(round, info.iteration, info.objective, info.inf_pr, start.elapsed());
//! // when the solve is over, before printing the result:
//! progress.finish();
//! ```
//!
//! # A batch (`mott bench`, `mott sweep`): one overall bar
//!
//! ```text
//! bench [===========>                  ] 5/12  drone (mott, rho 3)  00:07
//! ```
//!
//! ```ignore
//! let bar = BatchProgress::new(jobs.len() as u64, "bench", args.quiet);
//! for job in &jobs {
//!     bar.set_message(&job.label());   // what runs now
//!     let row = run(job)?;
//!     bar.println(&row.to_string());   // a table row above the bar
//!     bar.inc(&job.label());           // one more done
//! }
//! bar.finish();
//! ```
//!
//! [`Progress::println`] and [`BatchProgress::println`] print a line above
//! the live line without garbling it (plain `println!` to stdout is fine
//! too: the reporters draw on stderr).

// The subcommands that solve (solve, bench, static) use these; until each
// does, some are unused.
#[allow(unused_imports)]
pub use mott_viz::progress::{BatchProgress, Progress, iteration_line};
