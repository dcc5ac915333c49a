//! A Drake-like mathematical program over the system Ipopt and NLopt, and a
//! pure-Rust interior-point solver.
//!
//! The crate states nonlinear programs
//!
//! ```text
//!   minimize    sum_c cost_c(x_c)
//!   subject to  lb_k <= g_k(x_k) <= ub_k,     x_L <= x <= x_U
//! ```
//!
//! with Drake's vocabulary: a [`MathematicalProgram`] owns decision
//! [`Variables`]; costs and constraints are *bindings* of a term to some of
//! them; a [`Solver`] returns a [`MathematicalProgramResult`].
//!
//! - Linear and quadratic terms ([`MathematicalProgram::add_linear_cost`],
//!   [`MathematicalProgram::add_quadratic_cost`],
//!   [`MathematicalProgram::add_linear_constraint`], ...) are stored as
//!   sparse coefficients and differentiated structurally.
//! - Generic terms are either written once, generic over the scalar
//!   ([`DifferentiableFunction`] wrapped in [`AutoDiff`]: exact first and
//!   second derivatives by dual numbers), or hand-written ([`Evaluator`]:
//!   value, sparse Jacobian, optional Hessian of `lambda^T f`).
//! - The global sparse Jacobian and the lower triangle of the Hessian of
//!   the Lagrangian are assembled from the per-binding patterns
//!   ([`assembly`]); solver callbacks allocate nothing.
//! - Backends: [`IpoptSolver`] (exact or limited-memory Hessian, any Ipopt
//!   option, an intermediate callback), [`NloptSolver`] (SLSQP, MMA,
//!   CCSAQ, augmented Lagrangian) and [`InteriorPointSolver`] (a pure-Rust
//!   interior-point method with its own sparse `L D L^T`, Ipopt's
//!   algorithm and result conventions, no global lock).
//!
//! # A worked example: HS071
//!
//! ```
//! use mott_program::*;
//!
//! /// x0 x1 x2 x3 >= 25 and x0^2 + x1^2 + x2^2 + x3^2 = 40, written once.
//! struct Hs071Constraints;
//! impl DifferentiableFunction for Hs071Constraints {
//!     fn num_inputs(&self) -> usize { 4 }
//!     fn num_outputs(&self) -> usize { 2 }
//!     fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
//!         y[0] = x[0] * x[1] * x[2] * x[3];
//!         y[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
//!     }
//! }
//! /// x0 x3 (x0 + x1 + x2) + x2
//! struct Hs071Cost;
//! impl DifferentiableFunction for Hs071Cost {
//!     fn num_inputs(&self) -> usize { 4 }
//!     fn num_outputs(&self) -> usize { 1 }
//!     fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
//!         y[0] = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
//!     }
//! }
//!
//! let mut prog = MathematicalProgram::new();
//! let x = prog.new_continuous_variables(4, "x");
//! prog.add_cost(AutoDiff::new(Hs071Cost), &x)?;
//! let c = prog.add_constraint(AutoDiff::new(Hs071Constraints), [25.0, 40.0], [f64::INFINITY, 40.0], &x)?;
//! prog.set_description(&c, "hs071 constraints")?;
//! prog.add_bounding_box_constraint(1.0, 5.0, &x)?;
//! prog.set_initial_guess(&x, &[1.0, 5.0, 5.0, 1.0])?;
//!
//! let result = IpoptSolver::new().solve(&prog)?;
//! assert!(result.is_success());
//! assert!((result.optimal_cost() - 17.0140173).abs() < 1e-6);
//! assert!(result.infeasible_constraints(1e-6).is_empty());
//!
//! let slsqp = NloptSolver::new(NloptAlgorithm::Slsqp).solve(&prog)?;
//! assert!((slsqp.optimal_cost() - 17.0140173).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod assembly;
pub mod derivative_check;
mod error;
mod eval_thread;
mod evaluator;
mod program;
mod result;
pub mod solvers;
mod sparse;
mod variables;

pub use assembly::{EvalFailure, EvalFailureKind, EvalStage};
pub use error::{ProgramError, SolveError};
pub use evaluator::{
    AutoDiff, DifferentiableFunction, EvalError, Evaluator, Scalar, dense_pattern,
    lower_triangle_pattern,
};
pub use program::{Binding, BindingKind, BoundArg, MathematicalProgram};
pub use result::{
    ConstraintReport, IterationInfo, MathematicalProgramResult, SolutionResult, SolverDetails,
};
pub use solvers::interior_point::{InteriorPointSettings, InteriorPointSolver, WarmStart};
pub use solvers::ipopt::{HessianApproximation, IpoptSettings, IpoptSolver, MuStrategy};
pub use solvers::nlopt::{LocalAlgorithm, NloptAlgorithm, NloptSettings, NloptSolver};
pub use solvers::{OptionValue, Solver, SolverId, SolverOptions, choose_best_solver, solve};
pub use sparse::SparseMatrix;
pub use variables::{MatrixVariables, ProgramId, Variable, Variables};

/// Re-export of the dual-number crate used for automatic derivatives.
pub use num_dual;

/// True when work may be shared with a second thread, as the constraint
/// evaluations are: `RAYON_NUM_THREADS` is 2 or more, or it is unset (or
/// 0) and the machine has two cores or more (read once). For callers that
/// split work of their own the same way, such as a trajectory program's
/// build.
pub fn two_threads_available() -> bool {
    eval_thread::two_cores()
}

/// `f` of every item, in order, shared by the calling thread and the
/// constraint evaluations' second thread when [`two_threads_available`]
/// (each takes the next item nobody has taken); on the calling thread
/// otherwise. That thread is kept awake between evaluations, so work
/// handed to it starts at once, where a newly spawned thread would
/// compete with it for the second core. The results do not depend on
/// which thread computed them; a panic of `f` is the caller's.
///
/// ```
/// let items: Vec<u64> = (1..=100).collect();
/// let squares = mott_program::map_on_two_threads(&items, |&k| k * k);
/// assert_eq!(squares[9], 100);
/// assert_eq!(squares.len(), 100);
/// ```
pub fn map_on_two_threads<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    eval_thread::map(items, f)
}

/// [`map_on_two_threads`] while the calling thread first runs `first`
/// (work of its own, which need not be `Send`): the second thread starts
/// on the items at once, and the calling thread takes the items left once
/// `first` returns. Without a second thread: `first`, then the items.
///
/// ```
/// let items: Vec<u64> = (1..=50).collect();
/// let mut log = Vec::new();
/// let (n, cubes) = mott_program::map_on_two_threads_after(&items, |&k| k * k * k, || {
///     log.push("built");
///     log.len()
/// });
/// assert_eq!((n, cubes[2]), (1, 27));
/// ```
pub fn map_on_two_threads_after<T: Sync, R: Send, B>(
    items: &[T],
    f: impl Fn(&T) -> R + Sync,
    first: impl FnOnce() -> B,
) -> (B, Vec<R>) {
    eval_thread::map_after(items, f, first)
}
