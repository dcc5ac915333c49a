//! Solver backends behind one [`Solver`] trait, one module each.
//!
//! - [`ipopt`]: the system Ipopt (interior point, exact or limited-memory
//!   Hessian). The main backend.
//! - [`nlopt`]: the system NLopt (SLSQP, MMA, CCSAQ, augmented Lagrangian).
//! - [`interior_point`]: a pure-Rust primal-dual interior-point method
//!   (Ipopt's algorithm) with its own sparse `L D L^T`; no global lock.
//!
//! A backend reads the program through [`crate::assembly::Assembly`] (the
//! sparse global Jacobian and Hessian built from the bindings) and knows
//! nothing else of it; each backend's unsafe code lives in its `ffi`
//! module. [`solve`] picks a backend for a program, as Drake's
//! `Solve(prog)` does ([`choose_best_solver`]).

mod finish;
pub mod interior_point;
pub mod ipopt;
pub mod nlopt;

use crate::error::SolveError;
use crate::program::MathematicalProgram;
use crate::result::MathematicalProgramResult;
use std::fmt;

/// Which solver a result or an option belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolverId {
    /// The system Ipopt.
    Ipopt,
    /// The system NLopt.
    Nlopt,
    /// The pure-Rust interior-point backend.
    InteriorPoint,
}

impl fmt::Display for SolverId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SolverId::Ipopt => "Ipopt",
            SolverId::Nlopt => "NLopt",
            SolverId::InteriorPoint => "InteriorPoint",
        })
    }
}

/// The value of a solver option.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A floating-point option.
    Num(f64),
    /// An integer option.
    Int(i64),
    /// A string option.
    Str(String),
}

impl From<f64> for OptionValue {
    fn from(v: f64) -> Self {
        OptionValue::Num(v)
    }
}

impl From<i32> for OptionValue {
    fn from(v: i32) -> Self {
        OptionValue::Int(v.into())
    }
}

impl From<i64> for OptionValue {
    fn from(v: i64) -> Self {
        OptionValue::Int(v)
    }
}

impl From<usize> for OptionValue {
    fn from(v: usize) -> Self {
        OptionValue::Int(i64::try_from(v).unwrap_or(i64::MAX))
    }
}

impl From<&str> for OptionValue {
    fn from(v: &str) -> Self {
        OptionValue::Str(v.to_owned())
    }
}

impl From<String> for OptionValue {
    fn from(v: String) -> Self {
        OptionValue::Str(v)
    }
}

impl fmt::Display for OptionValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptionValue::Num(v) => write!(f, "{v}"),
            OptionValue::Int(v) => write!(f, "{v}"),
            OptionValue::Str(v) => write!(f, "{v:?}"),
        }
    }
}

/// Options per solver, in the order they were set (later ones win).
#[derive(Debug, Clone, Default)]
pub struct SolverOptions {
    ipopt: Vec<(String, OptionValue)>,
    nlopt: Vec<(String, OptionValue)>,
    interior_point: Vec<(String, OptionValue)>,
}

impl SolverOptions {
    /// Sets an option.
    pub fn set(&mut self, solver: SolverId, name: &str, value: OptionValue) {
        let list = match solver {
            SolverId::Ipopt => &mut self.ipopt,
            SolverId::Nlopt => &mut self.nlopt,
            SolverId::InteriorPoint => &mut self.interior_point,
        };
        list.retain(|(n, _)| n != name);
        list.push((name.to_owned(), value));
    }

    /// The options of one solver.
    pub fn get(&self, solver: SolverId) -> &[(String, OptionValue)] {
        match solver {
            SolverId::Ipopt => &self.ipopt,
            SolverId::Nlopt => &self.nlopt,
            SolverId::InteriorPoint => &self.interior_point,
        }
    }
}

/// The backend [`solve`] uses for `prog`, as Drake's `ChooseBestSolver`:
/// the interior-point backend when every binding has second derivatives
/// (it needs them; Ipopt's algorithm, so about Ipopt's iterations, 131
/// against 121 over the conformance suite, each 13-15x faster on a
/// unicycle trajectory and 25-300x on small problems, measured in
/// `docs/benchmarks.md`, "Interior-point backend"; and no global lock),
/// else Ipopt, which then uses its limited-memory Hessian. NLopt is never
/// chosen: its algorithms are first-order.
///
/// ```
/// use mott_program::{
///     EvalError, Evaluator, MathematicalProgram, SolverId, SparseMatrix, choose_best_solver,
/// };
/// let mut prog = MathematicalProgram::new();
/// let x = prog.new_continuous_variables(2, "x");
/// let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
/// prog.add_quadratic_cost(&q, &[0.0, 0.0], 0.0, &x).unwrap();
/// assert_eq!(choose_best_solver(&prog), SolverId::InteriorPoint);
///
/// // `sin(x0) <= 0.5` with first derivatives only
/// struct Sine;
/// impl Evaluator for Sine {
///     fn num_inputs(&self) -> usize { 1 }
///     fn num_outputs(&self) -> usize { 1 }
///     fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
///         y[0] = x[0].sin();
///         Ok(())
///     }
///     fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
///         v[0] = x[0].cos();
///         Ok(())
///     }
/// }
/// prog.add_constraint(Sine, f64::NEG_INFINITY, 0.5, &x.head(1)).unwrap();
/// assert_eq!(choose_best_solver(&prog), SolverId::Ipopt);
/// ```
pub fn choose_best_solver(prog: &MathematicalProgram) -> SolverId {
    match prog.first_without_hessian() {
        None => SolverId::InteriorPoint,
        Some(_) => SolverId::Ipopt,
    }
}

/// Solves `prog` with the backend [`choose_best_solver`] picks, at its
/// default settings (the program's own solver options for that backend,
/// [`MathematicalProgram::set_solver_option`], apply), as Drake's
/// `Solve(prog)`.
///
/// ```
/// use mott_program::{MathematicalProgram, SparseMatrix, solve};
/// // minimize (x0 - 1)^2 + (x1 - 2)^2  subject to  x0 + x1 = 1
/// let mut prog = MathematicalProgram::new();
/// let x = prog.new_continuous_variables(2, "x");
/// let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
/// prog.add_quadratic_cost(&q, &[-2.0, -4.0], 5.0, &x).unwrap();
/// let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
/// prog.add_linear_equality_constraint(&a, &[1.0], &x).unwrap();
/// let result = solve(&prog).unwrap();
/// assert!(result.is_success());
/// let xs = result.get_solution(&x);
/// assert!((xs[0] - 0.0).abs() < 1e-6 && (xs[1] - 1.0).abs() < 1e-6);
/// ```
pub fn solve(prog: &MathematicalProgram) -> Result<MathematicalProgramResult, SolveError> {
    match choose_best_solver(prog) {
        SolverId::InteriorPoint => interior_point::InteriorPointSolver::new().solve(prog),
        // never NLopt
        SolverId::Ipopt | SolverId::Nlopt => ipopt::IpoptSolver::new().solve(prog),
    }
}

/// A solver of [`MathematicalProgram`]s.
pub trait Solver {
    /// Which solver this is.
    fn id(&self) -> SolverId;

    /// Solves `prog`. A solve that runs returns `Ok` whatever its outcome
    /// (see [`MathematicalProgramResult::solution_result`]); `Err` means it
    /// could not start, or user code panicked.
    fn solve(&self, prog: &MathematicalProgram) -> Result<MathematicalProgramResult, SolveError>;
}
