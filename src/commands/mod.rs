//! The subcommands of `mott`, one module each.

pub mod bench;
pub mod fk;
pub mod progress;
pub mod render;
pub mod scenes;
pub mod solve;
pub mod static_scene;
pub mod sweep;

/// The error every subcommand returns: a message for the user.
pub type CmdResult = Result<(), Box<dyn std::error::Error>>;
