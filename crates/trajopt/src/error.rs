//! The error type of the trajectory layer.

use crate::scene::SceneError;

/// Why a trajectory problem could not be built or solved. (A solve that
/// runs and fails is not an error: its report says so.)
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrajoptError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A body's smoothed set could not be built (for example empty at
    /// `rho = 1` for a thin hull with many facets).
    #[error("body `{body}`: {source}")]
    Body {
        /// The body.
        body: String,
        /// What the geometry crate said.
        #[source]
        source: mott_geometry::GeometryError,
    },
    /// Building the mathematical program failed (a bug of this crate if it
    /// ever happens: the message names the binding).
    #[error("building the program: {0}")]
    Program(#[from] mott_program::ProgramError),
    /// The solver could not start or user code panicked.
    #[error("solver: {0}")]
    Solve(#[from] mott_program::SolveError),
    /// Forward kinematics or a distance query failed while initializing or
    /// verifying.
    #[error("{context}: {message}")]
    Evaluation {
        /// Where.
        context: String,
        /// What happened.
        message: String,
    },
    /// An option is out of range.
    #[error("invalid option `{name}`: {message}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// What is wrong.
        message: String,
    },
}
