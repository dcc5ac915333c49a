//! The outcome of a solve: status, solution, multipliers, solver details.

use crate::assembly::EvalFailure;
use crate::error::ProgramError;
use crate::program::{Binding, BindingKind};
use crate::solvers::SolverId;
use crate::variables::{MatrixVariables, ProgramId, Variable, Variables};
use nalgebra::{DMatrix, DVector};
use std::time::Duration;

/// How a solve ended. Covers every Ipopt 3.11 return status and every NLopt
/// result; [`SolverDetails::status_code`] keeps the solver's own code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SolutionResult {
    /// Converged to the requested tolerances (Ipopt `Solve_Succeeded`;
    /// NLopt `SUCCESS`, `FTOL_REACHED`, `XTOL_REACHED` with the constraints
    /// satisfied).
    SolutionFound,
    /// Converged to Ipopt's "acceptable" tolerances only.
    SolvedToAcceptableLevel,
    /// NLopt reached the objective value set with `stopval`.
    StopValueReached,
    /// Ipopt's `Feasible_Point_Found` (square problems).
    FeasiblePointFound,
    /// The constraints appear to be infeasible (Ipopt
    /// `Infeasible_Problem_Detected`, or NLopt stopped at a point that
    /// violates them).
    InfeasibleConstraints,
    /// Ipopt's `Search_Direction_Becomes_Too_Small`.
    SearchDirectionTooSmall,
    /// Ipopt's `Diverging_Iterates` (the problem may be unbounded).
    DivergingIterates,
    /// The intermediate callback (or a caught evaluator panic) stopped the
    /// solve; NLopt's `FORCED_STOP`.
    UserRequestedStop,
    /// The iteration limit (Ipopt `max_iter`) or the evaluation limit
    /// (NLopt `maxeval`) was reached.
    IterationLimit,
    /// The time limit was reached (Ipopt `max_cpu_time`, NLopt `maxtime`).
    TimeLimit,
    /// Ipopt's restoration phase failed.
    RestorationFailed,
    /// Ipopt's `Error_In_Step_Computation`.
    ErrorInStepComputation,
    /// Ipopt's `Not_Enough_Degrees_Of_Freedom`.
    NotEnoughDegreesOfFreedom,
    /// Ipopt's `Invalid_Problem_Definition`, NLopt's `INVALID_ARGS`.
    InvalidProblemDefinition,
    /// Ipopt's `Invalid_Option`.
    InvalidOption,
    /// Ipopt's `Invalid_Number_Detected`: an evaluation returned NaN or an
    /// infinity where Ipopt could not recover.
    InvalidNumberDetected,
    /// NLopt's `ROUNDOFF_LIMITED`.
    RoundoffLimited,
    /// Ipopt's `Insufficient_Memory`, NLopt's `OUT_OF_MEMORY`.
    InsufficientMemory,
    /// NLopt's generic `FAILURE`.
    SolverFailure,
    /// Ipopt's `Unrecoverable_Exception`, `NonIpopt_Exception_Thrown`,
    /// `Internal_Error`, or an unknown code.
    InternalError,
}

impl SolutionResult {
    /// True for the statuses that deliver a solution.
    pub fn is_success(self) -> bool {
        matches!(
            self,
            SolutionResult::SolutionFound
                | SolutionResult::SolvedToAcceptableLevel
                | SolutionResult::StopValueReached
                | SolutionResult::FeasiblePointFound
        )
    }
}

impl std::fmt::Display for SolutionResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// What a solver reports at the end of one iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationInfo {
    /// Iteration number (0 is the starting point).
    pub iteration: usize,
    /// Objective value.
    pub objective: f64,
    /// Primal infeasibility (largest constraint violation, Ipopt's
    /// `inf_pr`).
    pub primal_infeasibility: f64,
    /// Dual infeasibility (Ipopt's `inf_du`; NaN where unknown).
    pub dual_infeasibility: f64,
    /// Barrier parameter (Ipopt; NaN elsewhere).
    pub mu: f64,
    /// Primal step length (Ipopt; NaN elsewhere).
    pub alpha_primal: f64,
    /// True while Ipopt is in its restoration phase.
    pub restoration: bool,
    /// Time since the solve started.
    pub elapsed: Duration,
}

/// Solver-specific facts about a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverDetails {
    /// The solver.
    pub solver: SolverId,
    /// The solver's own status code (Ipopt `ApplicationReturnStatus`,
    /// NLopt `nlopt_result`).
    pub status_code: i32,
    /// The solver's own name for the status.
    pub status_name: &'static str,
    /// Iterations (Ipopt) or objective evaluations (NLopt).
    pub iterations: usize,
    /// Wall time of the whole solve, set-up included.
    pub wall_time: Duration,
    /// Time spent in function and derivative evaluations (user code plus
    /// assembly); the rest of `wall_time` is the solver's own.
    pub eval_time: Duration,
    /// Evaluation calls: objective, gradient, constraints, Jacobian,
    /// Hessian, the solves of auxiliary unknowns
    /// ([`crate::Evaluator::solve_auxiliary`]) and their multipliers
    /// ([`crate::Evaluator::auxiliary_multipliers`]).
    pub eval_calls: [u64; 7],
    /// Time in each kind of evaluation, in the order of `eval_calls`.
    pub eval_times: [Duration; 7],
    /// Largest violation of a constraint or bound at the returned point.
    pub primal_infeasibility: f64,
    /// Last dual infeasibility the solver reported (NaN where unknown).
    pub dual_infeasibility: f64,
    /// True when second derivatives were exact, false for a quasi-Newton
    /// (limited-memory) Hessian or a first-order method.
    pub exact_hessian: bool,
    /// One entry per iteration.
    pub iteration_log: Vec<IterationInfo>,
    /// Evaluations that failed (NaN, error, panic), first ones first; the
    /// solver was told and shortened its step. At most 100 are kept.
    pub evaluation_failures: Vec<EvalFailure>,
    /// Total number of failed evaluations.
    pub evaluation_failure_count: usize,
    /// The algorithm (e.g. `"LD_SLSQP"`) or Hessian mode used.
    pub algorithm: String,
}

/// The values of one constraint binding at the returned point.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintReport {
    /// The binding's name.
    pub name: String,
    /// Its rows at the returned point (NaN when they could not be
    /// evaluated).
    pub values: Vec<f64>,
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
    /// Multipliers, one per row (Ipopt's convention: the Lagrangian is
    /// `f + lambda^T g`, so an active upper bound has `lambda >= 0` and an
    /// active lower bound `lambda <= 0`; for a bounding box `z_U - z_L`).
    pub duals: Vec<f64>,
}

impl ConstraintReport {
    /// Largest violation of the bounds over the rows (infinite for NaN).
    pub fn violation(&self) -> f64 {
        self.values
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&l, &u))| {
                if v.is_nan() {
                    f64::INFINITY
                } else {
                    (l - v).max(v - u).max(0.0)
                }
            })
            .fold(0.0, f64::max)
    }
}

/// The result of a solve (Drake's `MathematicalProgramResult`). A failed
/// solve still carries the solver's last iterate.
#[derive(Debug, Clone, PartialEq)]
pub struct MathematicalProgramResult {
    pub(crate) program: ProgramId,
    pub(crate) solution_result: SolutionResult,
    pub(crate) x: Vec<f64>,
    pub(crate) optimal_cost: f64,
    pub(crate) constraints: Vec<ConstraintReport>,
    pub(crate) bound_lower_duals: Vec<f64>,
    pub(crate) bound_upper_duals: Vec<f64>,
    pub(crate) details: SolverDetails,
}

impl MathematicalProgramResult {
    /// True when the solver delivered a solution.
    pub fn is_success(&self) -> bool {
        self.solution_result.is_success()
    }

    /// How the solve ended.
    pub fn solution_result(&self) -> SolutionResult {
        self.solution_result
    }

    /// The solver that produced this result.
    pub fn solver_id(&self) -> SolverId {
        self.details.solver
    }

    /// The objective at the returned point.
    pub fn optimal_cost(&self) -> f64 {
        self.optimal_cost
    }

    /// The whole returned decision vector.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The values of `vars` at the returned point.
    ///
    /// # Panics
    /// When a variable is not of the solved program (see
    /// [`MathematicalProgramResult::try_get_solution`]).
    pub fn get_solution(&self, vars: &Variables) -> DVector<f64> {
        self.try_get_solution(vars)
            .unwrap_or_else(|e| panic!("get_solution: {e}"))
    }

    /// The values of `vars`, or an error for a variable of another program.
    pub fn try_get_solution(&self, vars: &Variables) -> Result<DVector<f64>, ProgramError> {
        let values = vars
            .iter()
            .map(|v| self.try_value(v))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(DVector::from_vec(values))
    }

    /// The value of one variable.
    ///
    /// # Panics
    /// When the variable is not of the solved program.
    pub fn get_solution_var(&self, v: Variable) -> f64 {
        self.try_value(v)
            .unwrap_or_else(|e| panic!("get_solution_var: {e}"))
    }

    /// The values of a matrix of variables.
    ///
    /// # Panics
    /// When a variable is not of the solved program.
    pub fn get_solution_matrix(&self, vars: &MatrixVariables) -> DMatrix<f64> {
        DMatrix::from_fn(vars.rows(), vars.cols(), |r, c| {
            self.get_solution_var(vars.get(r, c))
        })
    }

    fn try_value(&self, v: Variable) -> Result<f64, ProgramError> {
        if v.program != self.program || v.index >= self.x.len() {
            return Err(ProgramError::ForeignVariable {
                binding: "result".into(),
                index: v.index,
            });
        }
        Ok(self.x[v.index])
    }

    /// The multipliers of a constraint binding (see
    /// [`ConstraintReport::duals`] for the sign convention).
    pub fn get_dual_solution(&self, binding: &Binding) -> Result<DVector<f64>, ProgramError> {
        let report = self.report(binding)?;
        Ok(DVector::from_vec(report.duals.clone()))
    }

    /// Multipliers of the variables' lower bounds (`z_L >= 0`).
    pub fn bound_lower_duals(&self) -> &[f64] {
        &self.bound_lower_duals
    }

    /// Multipliers of the variables' upper bounds (`z_U >= 0`).
    pub fn bound_upper_duals(&self) -> &[f64] {
        &self.bound_upper_duals
    }

    /// The report of one constraint binding.
    pub fn report(&self, binding: &Binding) -> Result<&ConstraintReport, ProgramError> {
        if binding.program != self.program || binding.kind != BindingKind::Constraint {
            return Err(ProgramError::UnknownBinding {
                index: binding.index,
            });
        }
        self.constraints
            .get(binding.index)
            .ok_or(ProgramError::UnknownBinding {
                index: binding.index,
            })
    }

    /// The reports of every constraint binding, in the program's order.
    pub fn constraint_reports(&self) -> &[ConstraintReport] {
        &self.constraints
    }

    /// The names of the constraint bindings (custom ones included) violated
    /// by more than `tol` at the returned point (Drake's
    /// `GetInfeasibleConstraintNames`).
    pub fn infeasible_constraints(&self, tol: f64) -> Vec<String> {
        self.constraints
            .iter()
            .filter(|c| c.violation() > tol)
            .map(|c| c.name.clone())
            .collect()
    }

    /// Solver-specific details: iterations, timings, status code,
    /// iteration log, failed evaluations.
    pub fn details(&self) -> &SolverDetails {
        &self.details
    }

    /// Why the solve failed, in words, naming the binding whose evaluation
    /// failed if that is the cause; `None` on success.
    pub fn failure_reason(&self) -> Option<String> {
        if self.is_success() {
            return None;
        }
        let mut s = format!(
            "{} ended with {}",
            self.details.solver, self.details.status_name
        );
        if let Some(first) = self.details.evaluation_failures.first() {
            s.push_str(&format!(
                "; {} failed evaluation(s), the first: {first}",
                self.details.evaluation_failure_count
            ));
        }
        let bad = self.infeasible_constraints(1e-6);
        if !bad.is_empty() {
            let shown: Vec<_> = bad.iter().take(5).cloned().collect();
            s.push_str(&format!("; violated: {}", shown.join(", ")));
            if bad.len() > 5 {
                s.push_str(&format!(" and {} more", bad.len() - 5));
            }
        }
        Some(s)
    }
}
