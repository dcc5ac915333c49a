//! The `mott` command-line tool.
//!
//! Each subcommand lives in its own module under `src/commands/`; this file
//! only parses the command line and reports errors.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod commands;

/// Collision-aware trajectory optimization with Minimum-Offset-To-Touch
/// conditions.
#[derive(Parser)]
#[command(name = "mott", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a trajectory scene (MOTT, literal MOTT or minimum scaling).
    Solve(commands::solve::Args),
    /// Repeated solves of scenes and methods: medians beside the paper's.
    Bench(commands::bench::Args),
    /// The static scene: MOTT queries on fixed pairs, for rho 1..9.
    Static(commands::static_scene::Args),
    /// Forward kinematics of a URDF: the world pose of every link.
    Fk(commands::fk::Args),
    /// Draw a saved result: filmstrip.png, convergence.png, viewer.html.
    Render(commands::render::Args),
    /// Seeded variants of the freebody, bookshelf, drone and dual-arm scenes: success rate, clearance, times.
    Sweep(commands::sweep::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(args) => commands::solve::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Static(args) => commands::static_scene::run(args),
        Command::Fk(args) => commands::fk::run(args),
        Command::Render(args) => commands::render::run(args),
        Command::Sweep(args) => commands::sweep::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("mott: error: {e}");
            ExitCode::FAILURE
        }
    }
}
