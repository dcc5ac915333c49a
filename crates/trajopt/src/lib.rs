//! Collision-aware trajectory optimization with Minimum-Offset-To-Touch
//! (MOTT) constraints, on the `program`, `geometry` and `kinematics` crates.
//! (Being written: see issue 5.)

pub mod bodies;
pub mod dcol_constraint;
mod error;
pub mod interpolated;
pub mod mott_constraint;
pub mod problem;
pub mod reduced_constraint;
pub mod report;
pub mod scene;
pub mod solve;
pub mod verify;

pub use bodies::{CollisionBody, DirectionField};
pub use dcol_constraint::KnotDcol;
pub use error::TrajoptError;
pub use mott_constraint::{KnotMott, MottForm};
pub use problem::Method;
pub use problem::SubKnot;
pub use reduced_constraint::KnotMottReduced;
pub use report::SolveReport;
pub use solve::{
    Backend, ProgressEvent, SafeSettings, SolveOptions, SolveOutcome, Stage, default_continuation,
    solve,
};
pub use verify::Verification;
