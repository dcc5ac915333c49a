//! `mott fk`: forward kinematics of a URDF (issue 4). Being written.

/// Arguments of `mott fk`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `mott fk`.
pub fn run(_args: Args) -> super::CmdResult {
    Err("`mott fk` is not written yet".into())
}
