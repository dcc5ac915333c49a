//! `mott static`: the static scene (issue 3). Being written.

/// Arguments of `mott static`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `mott static`.
pub fn run(_args: Args) -> super::CmdResult {
    Err("`mott static` is not written yet".into())
}
