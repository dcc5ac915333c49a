//! `mott render`: draw a saved solve result.
//!
//! ```text
//! mott render RESULT.json --out DIR [--smoothed] [--panels | --overlay] [--snapshots N]
//! ```
//!
//! Reads the `result.json` that `mott solve --out DIR` saved (or `mott
//! solve --json` printed) and writes the same pictures as the solve did:
//! `DIR/filmstrip.png`, `DIR/convergence.png` and `DIR/viewer.html` (see
//! `docs/viewer.md`). `--smoothed` draws the smoothed sets in the filmstrip
//! and opens the viewer with them shown.

use super::CmdResult;
use mott_viz::{Layout, RenderOptions};
use std::path::PathBuf;

/// Arguments of `mott render`.
#[derive(clap::Args)]
pub struct Args {
    /// The saved result (`result.json` of `mott solve --out DIR`).
    pub result: PathBuf,
    /// Where to write filmstrip.png, convergence.png and viewer.html
    /// (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Draw the smoothed sets (filmstrip) and show them first (viewer).
    #[arg(long)]
    pub smoothed: bool,
    /// Filmstrip: one panel per snapshot, side by side (default for robots).
    #[arg(long, conflicts_with = "overlay")]
    pub panels: bool,
    /// Filmstrip: all snapshots in one picture (default for free bodies).
    #[arg(long)]
    pub overlay: bool,
    /// Filmstrip: how many knots to show (default 6 overlaid, 4 panels).
    #[arg(long)]
    pub snapshots: Option<usize>,
}

/// Run `mott render`.
pub fn run(args: Args) -> CmdResult {
    let report = mott_viz::read_report(&args.result)?;
    let options = RenderOptions {
        smoothed: args.smoothed,
        layout: if args.panels {
            Some(Layout::Panels)
        } else if args.overlay {
            Some(Layout::Overlay)
        } else {
            None
        },
        snapshots: args.snapshots,
        ..RenderOptions::default()
    };
    let written = mott_viz::write_all(&report, &args.out, &options)?;
    for path in written.paths() {
        outln!("{}", path.display());
    }
    Ok(())
}
