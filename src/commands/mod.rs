//! The subcommands of `mott`, one module each.
//!
//! They print their results with [`outln!`] and [`out!`] rather than
//! `println!`: when stdout is a pipe that closes early (`mott fk ... |
//! head`), the program ends quietly instead of panicking.

/// Like `println!`, but a closed stdout ends the program quietly.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::commands::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Like `print!`, but a closed stdout ends the program quietly.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::commands::write_stdout(format_args!($($arg)*))
    };
}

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

/// Writes to stdout. A closed pipe exits with status 0 (the reader has
/// what it wanted); any other write error exits with status 1.
pub fn write_stdout(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("mott: error: cannot write to stdout: {e}");
        std::process::exit(1);
    }
}
