//! The Ipopt backend: the system Ipopt 3.11 (Debian `coinor-libipopt-dev`)
//! through its C interface.
//!
//! Ipopt is a primal-dual interior-point method. It sees the program as
//! assembled by [`crate::assembly::Assembly`]: the sparse constraint
//! Jacobian and the lower triangle of the Hessian of the Lagrangian
//! `sigma * f + lambda^T g`, exact by default ([`HessianApproximation`]).
//!
//! Facts of the Debian build this module takes care of:
//! - only MUMPS is linked: `linear_solver` values other than `mumps` are
//!   rejected (asking Ipopt for `ma27`..`ma97` makes it exit the process);
//! - MUMPS is not re-entrant: two solves at once crash the process, so
//!   solves are serialized by a process-wide lock (other threads wait);
//! - `./ipopt.opt` would override options set here: the option file is
//!   disabled (`option_file_name` = `""`), and the banner is off (`sb`).
//!
//! ```
//! use mott_program::{IpoptSolver, HessianApproximation, MathematicalProgram, Solver};
//! let mut prog = MathematicalProgram::new();
//! let x = prog.new_continuous_variables(1, "x");
//! prog.add_linear_cost(&[1.0], 0.0, &x).unwrap();
//! prog.add_bounding_box_constraint(2.0, 3.0, &x).unwrap();
//! let mut iterations = 0;
//! let solver = IpoptSolver::new().with_option("tol", 1e-10);
//! let result = solver
//!     .solve_with_callback(&prog, &mut |info: &mott_program::IterationInfo| {
//!         iterations = info.iteration;
//!         true // keep going
//!     })
//!     .unwrap();
//! assert!(result.is_success());
//! assert!((result.get_solution(&x)[0] - 2.0).abs() < 1e-8);
//! assert_eq!(iterations, result.details().iterations);
//! ```

mod ffi;

use crate::assembly::Assembly;
use crate::error::SolveError;
use crate::program::MathematicalProgram;
use crate::result::{IterationInfo, MathematicalProgramResult, SolutionResult};
use crate::solvers::finish::{RawOutcome, finish};
use crate::solvers::{OptionValue, Solver, SolverId};
use std::sync::Mutex;
use std::time::Instant;

/// Serializes Ipopt solves in this process (MUMPS is not re-entrant).
static IPOPT_LOCK: Mutex<()> = Mutex::new(());

/// Which Hessian of the Lagrangian Ipopt uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HessianApproximation {
    /// Exact when every binding has second derivatives, limited-memory
    /// (L-BFGS) otherwise.
    #[default]
    Auto,
    /// Exact second derivatives; an error if a binding has none.
    Exact,
    /// Ipopt's limited-memory quasi-Newton approximation.
    LimitedMemory,
}

/// Ipopt's barrier-parameter update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuStrategy {
    /// Fiacco-McCormick (Ipopt's default; fastest on small problems here).
    Monotone,
    /// Adaptive (quality-function or probing based).
    Adaptive,
}

/// Validated settings of the Ipopt backend. Anything not here is set by
/// name with [`IpoptSolver::with_option`] or
/// [`MathematicalProgram::set_solver_option`].
#[derive(Debug, Clone, PartialEq)]
pub struct IpoptSettings {
    /// Desired convergence tolerance (Ipopt `tol`).
    pub tol: f64,
    /// Tolerance on the constraint violation (`constr_viol_tol`).
    pub constr_viol_tol: f64,
    /// Maximum number of iterations (`max_iter`).
    pub max_iter: usize,
    /// Maximum CPU seconds (`max_cpu_time`), if any.
    pub max_cpu_time: Option<f64>,
    /// Ipopt's console output, 0 (silent) to 12.
    pub print_level: u8,
    /// Exact or limited-memory Hessian.
    pub hessian: HessianApproximation,
    /// Barrier update; `None` keeps Ipopt's default.
    pub mu_strategy: Option<MuStrategy>,
}

impl Default for IpoptSettings {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            constr_viol_tol: 1e-6,
            max_iter: 3000,
            max_cpu_time: None,
            print_level: 0,
            hessian: HessianApproximation::Auto,
            mu_strategy: None,
        }
    }
}

impl IpoptSettings {
    /// Checks every field; the error names the bad one.
    pub fn validate(&self) -> Result<(), SolveError> {
        let bad = |name: &str, reason: String| SolveError::InvalidOption {
            solver: "Ipopt",
            name: name.into(),
            reason,
        };
        if !(self.tol > 0.0 && self.tol.is_finite()) {
            return Err(bad(
                "tol",
                format!("must be positive and finite, got {}", self.tol),
            ));
        }
        if !(self.constr_viol_tol > 0.0 && self.constr_viol_tol.is_finite()) {
            return Err(bad(
                "constr_viol_tol",
                format!("must be positive and finite, got {}", self.constr_viol_tol),
            ));
        }
        if self.max_iter > i32::MAX as usize {
            return Err(bad(
                "max_iter",
                format!("{} does not fit Ipopt's int", self.max_iter),
            ));
        }
        if let Some(t) = self.max_cpu_time {
            if !(t > 0.0 && t.is_finite()) {
                return Err(bad(
                    "max_cpu_time",
                    format!("must be positive and finite, got {t}"),
                ));
            }
        }
        if self.print_level > 12 {
            return Err(bad(
                "print_level",
                format!("must be 0..=12, got {}", self.print_level),
            ));
        }
        Ok(())
    }
}

/// The Ipopt backend. See the module docs.
#[derive(Debug, Clone, Default)]
pub struct IpoptSolver {
    settings: IpoptSettings,
    options: Vec<(String, OptionValue)>,
}

impl IpoptSolver {
    /// A solver with default settings (exact Hessian where available,
    /// `tol` 1e-8, silent).
    pub fn new() -> Self {
        Self::default()
    }

    /// Replaces the settings.
    pub fn with_settings(mut self, settings: IpoptSettings) -> Self {
        self.settings = settings;
        self
    }

    /// The settings, to change them in place.
    pub fn settings_mut(&mut self) -> &mut IpoptSettings {
        &mut self.settings
    }

    /// The settings.
    pub fn settings(&self) -> &IpoptSettings {
        &self.settings
    }

    /// Sets any Ipopt option by its Ipopt name; applied last, over the
    /// settings and the program's options. Unknown names and bad values are
    /// reported by [`Solver::solve`] as [`SolveError::InvalidOption`].
    pub fn with_option(mut self, name: &str, value: impl Into<OptionValue>) -> Self {
        self.options.retain(|(n, _)| n != name);
        self.options.push((name.to_owned(), value.into()));
        self
    }

    /// Solves `prog`, calling `callback` after every iteration with
    /// Ipopt's progress; returning `false` stops the solve
    /// ([`SolutionResult::UserRequestedStop`]).
    pub fn solve_with_callback(
        &self,
        prog: &MathematicalProgram,
        callback: &mut dyn FnMut(&IterationInfo) -> bool,
    ) -> Result<MathematicalProgramResult, SolveError> {
        let started = Instant::now();
        self.settings.validate()?;
        let mut asm = Assembly::new(prog);
        let exact = match (self.settings.hessian, asm.hessian_available) {
            (HessianApproximation::LimitedMemory, _) | (HessianApproximation::Auto, false) => false,
            (_, true) => true,
            (HessianApproximation::Exact, false) => {
                return Err(SolveError::Unsupported {
                    solver: "Ipopt",
                    reason: format!(
                        "an exact Hessian was asked for, but `{}` has no second derivatives",
                        asm.missing_hessian.as_deref().unwrap_or("?")
                    ),
                });
            }
        };
        let options = self.option_list(prog, exact)?;
        let mut x = asm.initial_point();
        let mut state = ffi::CallbackState::new(&mut asm, callback, started);
        let raw = {
            let _guard = IPOPT_LOCK
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner());
            ffi::solve(&mut state, &options, &mut x)?
        };
        let ffi::CallbackState {
            log,
            failures,
            fatal,
            last_dual_inf,
            ..
        } = state;
        let (status, status_name) = map_status(raw.status);
        let outcome = RawOutcome {
            solver: SolverId::Ipopt,
            status: if fatal.is_some() {
                SolutionResult::UserRequestedStop
            } else {
                status
            },
            status_code: raw.status,
            status_name,
            x,
            mult_g: Some(raw.mult_g),
            mult_x_lower: raw.mult_x_lower,
            mult_x_upper: raw.mult_x_upper,
            iterations: log.last().map_or(0, |i| i.iteration),
            iteration_log: log,
            dual_infeasibility: last_dual_inf,
            exact_hessian: exact,
            algorithm: if exact {
                "exact Hessian".into()
            } else {
                "limited-memory Hessian".into()
            },
            failures,
            started,
        };
        let result = finish(&mut asm, outcome);
        match fatal {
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

    /// Every option passed to Ipopt, in order: fixed defaults, settings,
    /// the program's options, this solver's options.
    fn option_list(
        &self,
        prog: &MathematicalProgram,
        exact: bool,
    ) -> Result<Vec<(String, OptionValue)>, SolveError> {
        let s = &self.settings;
        let mut list: Vec<(String, OptionValue)> = vec![
            ("option_file_name".into(), "".into()),
            ("sb".into(), "yes".into()),
            ("print_level".into(), i64::from(s.print_level).into()),
            ("tol".into(), s.tol.into()),
            ("constr_viol_tol".into(), s.constr_viol_tol.into()),
            ("max_iter".into(), s.max_iter.into()),
            (
                "hessian_approximation".into(),
                if exact { "exact" } else { "limited-memory" }.into(),
            ),
        ];
        if let Some(t) = s.max_cpu_time {
            list.push(("max_cpu_time".into(), t.into()));
        }
        if let Some(mu) = s.mu_strategy {
            list.push((
                "mu_strategy".into(),
                if mu == MuStrategy::Monotone {
                    "monotone"
                } else {
                    "adaptive"
                }
                .into(),
            ));
        }
        list.extend(prog.solver_options(SolverId::Ipopt).iter().cloned());
        list.extend(self.options.iter().cloned());
        for (name, value) in &list {
            if name == "linear_solver" && *value != OptionValue::Str("mumps".into()) {
                return Err(SolveError::InvalidOption {
                    solver: "Ipopt",
                    name: name.clone(),
                    reason: format!(
                        "{value}: Debian's Ipopt 3.11 has only MUMPS (asking for an HSL solver exits the process)"
                    ),
                });
            }
            if name == "hessian_approximation"
                && exact
                && *value == OptionValue::Str("exact".into())
            {
                continue;
            }
            if name == "hessian_approximation"
                && *value == OptionValue::Str("exact".into())
                && !exact
            {
                return Err(SolveError::Unsupported {
                    solver: "Ipopt",
                    reason: "hessian_approximation=exact, but a binding has no second derivatives"
                        .into(),
                });
            }
        }
        Ok(list)
    }
}

impl Solver for IpoptSolver {
    fn id(&self) -> SolverId {
        SolverId::Ipopt
    }

    fn solve(&self, prog: &MathematicalProgram) -> Result<MathematicalProgramResult, SolveError> {
        self.solve_with_callback(prog, &mut |_| true)
    }
}

/// Ipopt's `ApplicationReturnStatus` as a [`SolutionResult`] and its name.
fn map_status(code: i32) -> (SolutionResult, &'static str) {
    use SolutionResult as R;
    match code {
        0 => (R::SolutionFound, "Solve_Succeeded"),
        1 => (R::SolvedToAcceptableLevel, "Solved_To_Acceptable_Level"),
        2 => (R::InfeasibleConstraints, "Infeasible_Problem_Detected"),
        3 => (
            R::SearchDirectionTooSmall,
            "Search_Direction_Becomes_Too_Small",
        ),
        4 => (R::DivergingIterates, "Diverging_Iterates"),
        5 => (R::UserRequestedStop, "User_Requested_Stop"),
        6 => (R::FeasiblePointFound, "Feasible_Point_Found"),
        -1 => (R::IterationLimit, "Maximum_Iterations_Exceeded"),
        -2 => (R::RestorationFailed, "Restoration_Failed"),
        -3 => (R::ErrorInStepComputation, "Error_In_Step_Computation"),
        -4 => (R::TimeLimit, "Maximum_CpuTime_Exceeded"),
        -10 => (
            R::NotEnoughDegreesOfFreedom,
            "Not_Enough_Degrees_Of_Freedom",
        ),
        -11 => (R::InvalidProblemDefinition, "Invalid_Problem_Definition"),
        -12 => (R::InvalidOption, "Invalid_Option"),
        -13 => (R::InvalidNumberDetected, "Invalid_Number_Detected"),
        -100 => (R::InternalError, "Unrecoverable_Exception"),
        -101 => (R::InternalError, "NonIpopt_Exception_Thrown"),
        -102 => (R::InsufficientMemory, "Insufficient_Memory"),
        -199 => (R::InternalError, "Internal_Error"),
        _ => (R::InternalError, "unknown status"),
    }
}
