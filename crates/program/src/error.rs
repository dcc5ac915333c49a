//! The error types of the crate.
//!
//! [`ProgramError`] is returned while a program is being built (a bad
//! binding, bad bounds, a variable of another program); [`SolveError`] is
//! returned by [`crate::Solver::solve`] when a solve cannot start or is
//! aborted by user code. A solve that runs and fails (infeasible, iteration
//! limit, ...) is *not* an error: it returns a
//! [`crate::MathematicalProgramResult`] whose status says so.

use crate::result::MathematicalProgramResult;
use thiserror::Error;

/// An error found while building a [`crate::MathematicalProgram`].
///
/// Every variant names the binding (cost or constraint) it concerns, by the
/// description the binding has or will have.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ProgramError {
    /// A variable handle belongs to another program.
    #[error("{binding}: variable #{index} belongs to another MathematicalProgram")]
    ForeignVariable {
        /// The binding being added.
        binding: String,
        /// Index of the variable in its own program.
        index: usize,
    },
    /// Two sizes that must agree do not.
    #[error("{binding}: {what} has {found} entries, expected {expected}")]
    DimensionMismatch {
        /// The binding being added.
        binding: String,
        /// What has the wrong size (e.g. "lower bound", "variables").
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A coefficient or a bound is NaN (or a coefficient is infinite).
    #[error("{binding}: {what} is not a finite number (entry {index})")]
    NonFinite {
        /// The binding being added.
        binding: String,
        /// Which data (e.g. "linear coefficient", "lower bound").
        what: &'static str,
        /// Position of the bad entry.
        index: usize,
    },
    /// A lower bound is above its upper bound.
    #[error("{binding}: row {row} has lower bound {lower} above upper bound {upper}")]
    InvertedBounds {
        /// The binding being added.
        binding: String,
        /// The row (or variable) of the binding.
        row: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A declared sparsity pattern is invalid.
    #[error("{binding}: invalid {which} sparsity: {reason}")]
    InvalidSparsity {
        /// The binding being added.
        binding: String,
        /// "Jacobian" or "Hessian".
        which: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A handle does not refer to a binding of this program.
    #[error("binding handle #{index} does not belong to this program")]
    UnknownBinding {
        /// Index in the handle.
        index: usize,
    },
    /// A matrix or vector argument has the wrong shape.
    #[error("{binding}: {reason}")]
    InvalidData {
        /// The binding being added.
        binding: String,
        /// What is wrong.
        reason: String,
    },
}

/// Why a solve could not start or was aborted.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The program is not valid for this solve (for example a NaN in the
    /// initial guess).
    #[error("invalid program: {0}")]
    InvalidProgram(#[from] ProgramError),
    /// A solver option is unknown, has the wrong type or a bad value.
    #[error("{solver}: invalid option `{name}`: {reason}")]
    InvalidOption {
        /// The solver ("Ipopt", "NLopt").
        solver: &'static str,
        /// The option's name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The solver cannot handle this program (for example equality
    /// constraints with NLopt's MMA).
    #[error("{solver} cannot solve this program: {reason}")]
    Unsupported {
        /// The solver.
        solver: &'static str,
        /// Why.
        reason: String,
    },
    /// The solver library refused to set the problem up.
    #[error("{solver}: could not set up the problem: {reason}")]
    SetupFailed {
        /// The solver.
        solver: &'static str,
        /// Why.
        reason: String,
    },
    /// User code (an evaluator) panicked; the solve was stopped. The result
    /// holds the last iterate the solver returned.
    #[error("the evaluator of `{binding}` panicked: {message}; the solve was stopped")]
    EvaluatorPanicked {
        /// Description of the binding whose evaluator panicked.
        binding: String,
        /// The panic message.
        message: String,
        /// What the solver returned when it stopped.
        result: Box<MathematicalProgramResult>,
    },
}
