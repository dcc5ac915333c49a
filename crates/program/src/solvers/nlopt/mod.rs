//! The NLopt backend: the system NLopt 2.7 (Debian `libnlopt-dev`).
//!
//! NLopt's gradient-based local algorithms take the objective gradient and
//! dense constraint Jacobians; rows `lb <= g(x) <= ub` become
//! `g(x) - ub <= 0`, `lb - g(x) <= 0` and, where `lb == ub`, the equality
//! `g(x) - lb = 0`. The dense Jacobian rows are filled from the sparse
//! assembled Jacobian. NLopt gives no multipliers, and it has no way to
//! reject a trial point, so a failed evaluation (NaN, error, panic) stops
//! the solve (`nlopt_force_stop`).
//!
//! Separate NLopt optimizers are safe on separate threads: no lock.
//!
//! ```
//! use mott_program::{MathematicalProgram, NloptAlgorithm, NloptSolver, Solver, SparseMatrix};
//! let mut prog = MathematicalProgram::new();
//! let x = prog.new_continuous_variables(2, "x");
//! let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
//! prog.add_quadratic_cost(&q, &[0.0, 0.0], 0.0, &x).unwrap(); // |x|^2
//! let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
//! prog.add_linear_constraint(&a, 1.0, f64::INFINITY, &x).unwrap(); // x0 + x1 >= 1
//! let result = NloptSolver::new(NloptAlgorithm::Slsqp).solve(&prog).unwrap();
//! assert!(result.is_success());
//! assert!((result.get_solution(&x)[0] - 0.5).abs() < 1e-6);
//! ```

mod ffi;

use crate::assembly::Assembly;
use crate::error::SolveError;
use crate::program::MathematicalProgram;
use crate::result::{IterationInfo, MathematicalProgramResult, SolutionResult};
use crate::solvers::finish::{RawOutcome, finish};
use crate::solvers::{OptionValue, Solver, SolverId};
use std::time::Instant;

/// The unconstrained (or bound-constrained) method inside NLopt's
/// augmented Lagrangian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalAlgorithm {
    /// Limited-memory BFGS (`LD_LBFGS`).
    Lbfgs,
    /// Method of moving asymptotes (`LD_MMA`).
    Mma,
    /// Preconditioned truncated Newton (`LD_TNEWTON_PRECOND_RESTART`).
    TruncatedNewton,
}

/// The NLopt algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NloptAlgorithm {
    /// Sequential least squares QP (`LD_SLSQP`): equalities and
    /// inequalities. The default.
    Slsqp,
    /// Method of moving asymptotes (`LD_MMA`): inequalities only.
    Mma,
    /// Conservative convex separable quadratic approximations
    /// (`LD_CCSAQ`): inequalities only.
    Ccsaq,
    /// Augmented Lagrangian (`AUGLAG`) around a local gradient method:
    /// equalities and inequalities.
    AugLag(LocalAlgorithm),
    /// Augmented Lagrangian for the equalities only (`AUGLAG_EQ`); the
    /// inequalities go to the local method, which must then be MMA.
    AugLagEq(LocalAlgorithm),
    /// Limited-memory BFGS (`LD_LBFGS`): bounds only.
    Lbfgs,
}

impl NloptAlgorithm {
    /// NLopt's name for the algorithm.
    pub fn name(self) -> &'static str {
        match self {
            NloptAlgorithm::Slsqp => "LD_SLSQP",
            NloptAlgorithm::Mma => "LD_MMA",
            NloptAlgorithm::Ccsaq => "LD_CCSAQ",
            NloptAlgorithm::AugLag(_) => "AUGLAG",
            NloptAlgorithm::AugLagEq(_) => "AUGLAG_EQ",
            NloptAlgorithm::Lbfgs => "LD_LBFGS",
        }
    }

    fn supports_equalities(self) -> bool {
        matches!(
            self,
            NloptAlgorithm::Slsqp | NloptAlgorithm::AugLag(_) | NloptAlgorithm::AugLagEq(_)
        )
    }

    fn supports_inequalities(self) -> bool {
        match self {
            NloptAlgorithm::Lbfgs => false,
            NloptAlgorithm::AugLagEq(local) => local == LocalAlgorithm::Mma,
            _ => true,
        }
    }
}

/// Validated settings of the NLopt backend. Other NLopt settings are set
/// by name (`"xtol_rel"`, `"ftol_abs"`, `"maxeval"`, `"maxtime"`,
/// `"stopval"`, or any algorithm parameter of `nlopt_set_param`) with
/// [`NloptSolver::with_option`] or
/// [`MathematicalProgram::set_solver_option`].
#[derive(Debug, Clone, PartialEq)]
pub struct NloptSettings {
    /// The algorithm.
    pub algorithm: NloptAlgorithm,
    /// Relative tolerance on `x` (`xtol_rel`).
    pub xtol_rel: f64,
    /// Relative tolerance on `f` (`ftol_rel`).
    pub ftol_rel: f64,
    /// Tolerance NLopt allows on each constraint row.
    pub constraint_tol: f64,
    /// Largest violation accepted at the end for the solve to count as a
    /// success.
    pub feasibility_tol: f64,
    /// Maximum number of objective evaluations (`maxeval`).
    pub max_eval: usize,
    /// Maximum seconds (`maxtime`), if any.
    pub max_time: Option<f64>,
}

impl Default for NloptSettings {
    fn default() -> Self {
        Self {
            algorithm: NloptAlgorithm::Slsqp,
            xtol_rel: 1e-8,
            ftol_rel: 1e-12,
            constraint_tol: 1e-10,
            feasibility_tol: 1e-6,
            max_eval: 20_000,
            max_time: None,
        }
    }
}

impl NloptSettings {
    /// Defaults tuned on the conformance suite: tight tolerances, so that
    /// SLSQP reports `ROUNDOFF_LIMITED` where it stalls (HS100) instead of
    /// a false convergence; the augmented Lagrangian's outer loop fails
    /// with them (`NLOPT_FAILURE` at a converged HS007), so it gets 1e-8 /
    /// 1e-12.
    pub fn for_algorithm(algorithm: NloptAlgorithm) -> Self {
        let (xtol_rel, ftol_rel) = match algorithm {
            NloptAlgorithm::AugLag(_) | NloptAlgorithm::AugLagEq(_) => (1e-8, 1e-12),
            _ => (1e-10, 1e-14),
        };
        Self {
            algorithm,
            xtol_rel,
            ftol_rel,
            ..Self::default()
        }
    }

    /// Checks every field; the error names the bad one.
    pub fn validate(&self) -> Result<(), SolveError> {
        let bad = |name: &str, reason: String| SolveError::InvalidOption {
            solver: "NLopt",
            name: name.into(),
            reason,
        };
        for (name, v) in [
            ("xtol_rel", self.xtol_rel),
            ("ftol_rel", self.ftol_rel),
            ("constraint_tol", self.constraint_tol),
            ("feasibility_tol", self.feasibility_tol),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(bad(
                    name,
                    format!("must be non-negative and finite, got {v}"),
                ));
            }
        }
        if self.max_eval == 0 || self.max_eval > i32::MAX as usize {
            return Err(bad(
                "max_eval",
                format!("must be in 1..=2^31-1, got {}", self.max_eval),
            ));
        }
        if let Some(t) = self.max_time {
            if !(t > 0.0 && t.is_finite()) {
                return Err(bad(
                    "max_time",
                    format!("must be positive and finite, got {t}"),
                ));
            }
        }
        Ok(())
    }
}

/// The NLopt backend. See the module docs.
#[derive(Debug, Clone)]
pub struct NloptSolver {
    settings: NloptSettings,
    options: Vec<(String, OptionValue)>,
}

impl Default for NloptSolver {
    fn default() -> Self {
        Self::new(NloptAlgorithm::Slsqp)
    }
}

impl NloptSolver {
    /// A solver running `algorithm` with its default tolerances
    /// ([`NloptSettings::for_algorithm`]).
    pub fn new(algorithm: NloptAlgorithm) -> Self {
        Self {
            settings: NloptSettings::for_algorithm(algorithm),
            options: Vec::new(),
        }
    }

    /// Replaces the settings.
    pub fn with_settings(mut self, settings: NloptSettings) -> Self {
        self.settings = settings;
        self
    }

    /// The settings, to change them in place.
    pub fn settings_mut(&mut self) -> &mut NloptSettings {
        &mut self.settings
    }

    /// Sets an NLopt option by name; applied last.
    pub fn with_option(mut self, name: &str, value: impl Into<OptionValue>) -> Self {
        self.options.retain(|(n, _)| n != name);
        self.options.push((name.to_owned(), value.into()));
        self
    }

    /// Solves `prog`, calling `callback` after every objective evaluation;
    /// returning `false` stops the solve.
    pub fn solve_with_callback(
        &self,
        prog: &MathematicalProgram,
        callback: &mut dyn FnMut(&IterationInfo) -> bool,
    ) -> Result<MathematicalProgramResult, SolveError> {
        let started = Instant::now();
        self.settings.validate()?;
        let mut asm = Assembly::new(prog);
        let rows = ffi::RowSplit::new(&asm);
        let alg = self.settings.algorithm;
        let unsupported = |what: &str, row: usize| SolveError::Unsupported {
            solver: "NLopt",
            reason: format!(
                "{} has no {what} constraints, but row {row} of the program is one{}",
                alg.name(),
                binding_of_row(prog, &asm, row)
                    .map(|b| format!(" (`{b}`)"))
                    .unwrap_or_default()
            ),
        };
        if let (false, Some(&(row, _))) = (alg.supports_equalities(), rows.equalities.first()) {
            return Err(unsupported("equality", row));
        }
        if let (false, Some(&(row, _, _))) =
            (alg.supports_inequalities(), rows.inequalities.first())
        {
            return Err(unsupported("inequality", row));
        }
        let mut options: Vec<(String, OptionValue)> = prog.solver_options(SolverId::Nlopt).to_vec();
        options.extend(self.options.iter().cloned());
        let mut x = asm.initial_point();
        let raw = ffi::solve(
            &mut asm,
            &rows,
            &self.settings,
            &options,
            callback,
            started,
            &mut x,
        )?;

        let (mut status, status_name) = map_status(raw.code);
        if status.is_success() && max_violation(&mut asm, &x) > self.settings.feasibility_tol {
            status = SolutionResult::InfeasibleConstraints;
        }
        if raw.code == -5 && raw.failures.count > 0 && raw.fatal_panic.is_none() && !raw.user_stop {
            // Stopped because an evaluation returned NaN or an error.
            status = SolutionResult::InvalidNumberDetected;
        }
        let n = asm.n;
        let outcome = RawOutcome {
            solver: SolverId::Nlopt,
            status,
            status_code: raw.code,
            status_name,
            x,
            mult_g: None,
            mult_x_lower: vec![f64::NAN; n],
            mult_x_upper: vec![f64::NAN; n],
            iterations: raw.evaluations,
            iteration_log: raw.log,
            dual_infeasibility: f64::NAN,
            exact_hessian: false,
            algorithm: alg.name().into(),
            failures: raw.failures,
            started,
        };
        let result = finish(&mut asm, outcome);
        match raw.fatal_panic {
            Some(f) => Err(SolveError::EvaluatorPanicked {
                binding: f.binding.clone(),
                message: match &f.kind {
                    crate::assembly::EvalFailureKind::Panic(m) => m.clone(),
                    other => format!("{other:?}"),
                },
                result: Box::new(result),
            }),
            None => Ok(result),
        }
    }
}

impl Solver for NloptSolver {
    fn id(&self) -> SolverId {
        SolverId::Nlopt
    }

    fn solve(&self, prog: &MathematicalProgram) -> Result<MathematicalProgramResult, SolveError> {
        self.solve_with_callback(prog, &mut |_| true)
    }
}

/// The name of the constraint binding that owns global row `row`.
fn binding_of_row(prog: &MathematicalProgram, asm: &Assembly<'_>, row: usize) -> Option<String> {
    (0..prog.constraints.len())
        .find(|&i| asm.constraint_rows(i).is_some_and(|r| r.contains(&row)))
        .map(|i| prog.constraints[i].name.clone())
}

/// Largest bound or row violation at `x` (infinite if `g` fails).
fn max_violation(asm: &mut Assembly<'_>, x: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (i, &xi) in x.iter().enumerate() {
        worst = worst.max(asm.x_lower[i] - xi).max(xi - asm.x_upper[i]);
    }
    let mut g = vec![0.0; asm.m];
    if asm.constraints(x, &mut g).is_err() {
        return f64::INFINITY;
    }
    for (r, &v) in g.iter().enumerate() {
        worst = worst.max(asm.g_lower[r] - v).max(v - asm.g_upper[r]);
    }
    worst
}

/// NLopt's `nlopt_result` as a [`SolutionResult`] and its name.
fn map_status(code: i32) -> (SolutionResult, &'static str) {
    use SolutionResult as R;
    match code {
        1 => (R::SolutionFound, "NLOPT_SUCCESS"),
        2 => (R::StopValueReached, "NLOPT_STOPVAL_REACHED"),
        3 => (R::SolutionFound, "NLOPT_FTOL_REACHED"),
        4 => (R::SolutionFound, "NLOPT_XTOL_REACHED"),
        5 => (R::IterationLimit, "NLOPT_MAXEVAL_REACHED"),
        6 => (R::TimeLimit, "NLOPT_MAXTIME_REACHED"),
        -1 => (R::SolverFailure, "NLOPT_FAILURE"),
        -2 => (R::InvalidProblemDefinition, "NLOPT_INVALID_ARGS"),
        -3 => (R::InsufficientMemory, "NLOPT_OUT_OF_MEMORY"),
        -4 => (R::RoundoffLimited, "NLOPT_ROUNDOFF_LIMITED"),
        -5 => (R::UserRequestedStop, "NLOPT_FORCED_STOP"),
        _ => (R::InternalError, "unknown NLopt result"),
    }
}
