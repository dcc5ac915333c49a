//! A pure-Rust primal-dual interior-point backend, in the spirit of
//! Wächter & Biegler, "On the implementation of an interior-point filter
//! line-search algorithm for large-scale nonlinear programming" (Math.
//! Prog. 106, 2006), with its own sparse `L D L^T` factorization.
//!
//! # The method
//!
//! - **Barrier problem.** Each inequality row `g_L <= g(x) <= g_U` gets a
//!   slack `s` (`g(x) - s = 0`, `g_L <= s <= g_U`); for a barrier parameter
//!   `mu` the method solves `min f(x) - mu sum ln(bound distances)` subject
//!   to the equalities, by Newton steps on the primal-dual equations. `mu`
//!   is decreased when the barrier problem is solved well enough
//!   ([`MuStrategy::Monotone`], Fiacco-McCormick), or set every iteration
//!   by Mehrotra's probing heuristic (the complementarity an affine-scaling
//!   step would reach) with a fall-back to the monotone mode when the
//!   optimality error stalls ([`MuStrategy::Adaptive`]).
//! - **KKT system.** With the slacks eliminated, each step solves
//!   `[W + Sigma + dw I, J^T; J, -D]`, `W` the Hessian of the Lagrangian,
//!   `Sigma` the barrier Hessian, `D` the eliminated slacks plus `dc`.
//!   The matrix has one fixed pattern per solve: an approximate minimum
//!   degree ordering and the symbolic factorization are computed once, the
//!   numeric `L D L^T` (without pivoting, quasi-definite style: tiny static
//!   regularization, iterative refinement) every iteration.
//! - **Inertia correction.** The signs of `D` give the inertia; unless it
//!   is `(n, m, 0)` (the Newton step is a descent direction), `dw` is raised
//!   as in Ipopt (1e-4 first, then x8 or x100); once a correction has been
//!   needed, every later iteration's first trial is a third of the last
//!   `dw` (not `dw = 0`), kept without refactorization when its inertia is
//!   right, which saves a factorization per iteration on problems whose
//!   Hessian stays indefinite; a numerically singular matrix gets
//!   `dc = 1e-8 mu^(1/4)`.
//! - **Convexified Hessians** (`convexify`, on by default; it acts only on
//!   programs with a constraint that offers
//!   [`crate::Evaluator::hessian_convexification`]). `dw I` shifts every
//!   direction by the most negative curvature anywhere. A constraint that
//!   knows where its negative curvature is (for `F(q, z) = 0` with
//!   auxiliary unknowns: the reduced Hessian `R = Z^T W Z`,
//!   `Z = [I; -J_z^-1 J_q]`, of each of its blocks) can give a positive
//!   semidefinite term `C` that cancels it there alone. On an iteration
//!   whose exact Hessian has the wrong inertia, the terms are added before
//!   any `dw` (which is then only tried when the inertia is still wrong);
//!   after such an iteration the next one starts from the convexified
//!   Hessian, until a full step is accepted or `mu` changes. The first
//!   trial of an iteration is then always `dw = 0`.
//! - **Filter line search.** Steps keep a fraction `tau = max(0.99, 1 -
//!   mu)` to the bounds; a trial point is accepted if the filter of
//!   `(constraint violation, barrier function)` pairs does not dominate it
//!   and it decreases one of them enough, or, when the switching condition
//!   holds, satisfies the Armijo condition on the barrier function. Second-
//!   order corrections are tried when the first trial increases the
//!   violation. When the step gets too short, a **feasibility
//!   restoration** phase minimizes `|c(x)|^2 / 2` within the bounds (a
//!   barrier method with Ipopt's proximal term `sqrt(mu)/2 |D_R (x -
//!   x_R)|^2` anchored where the phase started, on the same KKT pattern:
//!   `[W_c + Sigma + zeta D_R^2, J^T; J, -I]`) until the filter accepts
//!   the point; when it converges to
//!   an infeasible stationary point, the problem is reported
//!   [`SolutionResult::InfeasibleConstraints`].
//! - **Auxiliary unknowns** (`solve_auxiliary`, on by default). A
//!   constraint `F(q, z) = 0` that can solve itself for some of its inputs
//!   `z` given the others ([`crate::Evaluator::solve_auxiliary`], for
//!   example the contact points and normal of a distance query) has them
//!   solved at every trial point of the line search: the Newton step
//!   `(dq, dz)` comes from the full sparse KKT system as usual, the trial
//!   point is `(q + alpha dq, z(q + alpha dq))`, so `F = 0` holds at every
//!   iterate and the filter judges the other constraints at their true
//!   values (a feasible path for `F`, or nonlinear elimination of `z`).
//!   After every step the rows' multipliers are set to the adjoint ones,
//!   `J_z^T y_F = -r` with `r` the rest of the Lagrangian's gradient in
//!   `z` ([`crate::Evaluator::auxiliary_multipliers`]), so that the
//!   Lagrangian is stationary in `z` and its Hessian is the one a bi-level
//!   method would use. The fraction to the boundary does not cut `dz`
//!   (which the solve replaces); a trial point where the solve fails, or
//!   leaves `z` closer to a bound than the fraction to the boundary
//!   allows, is rejected like a failed evaluation. Second-order
//!   corrections and the restoration phase step `z` linearly, as without.
//! - **Termination** uses Ipopt's scaled optimality error (and its
//!   unscaled checks); the problem is scaled by Ipopt's gradient-based
//!   rule (largest gradient entry 100 at the start).
//!
//! Simplified against Ipopt: no watchdog or soft restoration, the
//! restoration problem is the `l2` violation with a proximal term (not
//! Ipopt's `l1` problem with its own filter), and no limited-memory
//! Hessian: every binding must have second derivatives.
//!
//! Failed evaluations are handled like the Ipopt backend does: a NaN or
//! an error at a trial point shortens the step (the failure is logged in
//! the details); a panic stops the solve with
//! [`SolveError::EvaluatorPanicked`]. There is no global lock: concurrent
//! solves on different threads are independent.
//!
//! ```
//! use mott_program::{InteriorPointSolver, MathematicalProgram, Solver, SparseMatrix};
//! let mut prog = MathematicalProgram::new();
//! let x = prog.new_continuous_variables(2, "x");
//! let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
//! prog.add_quadratic_cost(&q, &[0.0, 0.0], 0.0, &x).unwrap(); // |x|^2
//! let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
//! let c = prog.add_linear_constraint(&a, 1.0, f64::INFINITY, &x).unwrap(); // x0 + x1 >= 1
//! let mut iterations = 0;
//! let result = InteriorPointSolver::new()
//!     .solve_with_callback(&prog, &mut |info: &mott_program::IterationInfo| {
//!         iterations = info.iteration;
//!         true // keep going
//!     })
//!     .unwrap();
//! assert!(result.is_success());
//! assert!((result.get_solution(&x)[0] - 0.5).abs() < 1e-6);
//! // Ipopt's sign convention: an active lower bound has a negative multiplier.
//! assert!((result.get_dual_solution(&c).unwrap()[0] + 1.0).abs() < 1e-6);
//! assert_eq!(iterations, result.details().iterations);
//! ```

mod algorithm;
mod kkt;
mod ldl;
mod nlp;

use crate::assembly::{Assembly, EvalFailureKind};
use crate::error::SolveError;
use crate::program::MathematicalProgram;
use crate::result::{IterationInfo, MathematicalProgramResult, SolutionResult};
use crate::solvers::finish::{RawOutcome, finish};
use crate::solvers::ipopt::MuStrategy;
use crate::solvers::{OptionValue, Solver, SolverId};
use algorithm::{Ipm, Status};
use std::time::Instant;

/// Validated settings of the interior-point backend. The names follow
/// Ipopt's options of the same meaning; the same names are accepted by
/// [`InteriorPointSolver::with_option`] and
/// [`MathematicalProgram::set_solver_option`] with
/// [`SolverId::InteriorPoint`].
#[derive(Debug, Clone, PartialEq)]
pub struct InteriorPointSettings {
    /// Tolerance on the scaled optimality error (`tol`).
    pub tol: f64,
    /// "Acceptable" tolerance (`acceptable_tol`): the solve stops with
    /// [`SolutionResult::SolvedToAcceptableLevel`] after
    /// `acceptable_iter` consecutive iterations within it.
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterations needed (`acceptable_iter`; 0
    /// disables the test).
    pub acceptable_iter: usize,
    /// An iterate is acceptable only if the objective changed by at most
    /// this since the previous iterate, relative to `max(1, |f|)`
    /// (`acceptable_obj_change_tol`; Ipopt's default 1e20 turns the test
    /// off).
    pub acceptable_obj_change_tol: f64,
    /// Largest unscaled constraint violation at a solution
    /// (`constr_viol_tol`).
    pub constr_viol_tol: f64,
    /// Largest unscaled dual infeasibility at a solution (`dual_inf_tol`).
    pub dual_inf_tol: f64,
    /// Largest unscaled complementarity at a solution (`compl_inf_tol`).
    pub compl_inf_tol: f64,
    /// Iteration limit (`max_iter`), restoration iterations included.
    pub max_iter: usize,
    /// Wall-time limit in seconds (`max_wall_time`), if any.
    pub max_wall_time: Option<f64>,
    /// Barrier-parameter update (`mu_strategy`: `"monotone"` or
    /// `"adaptive"`).
    pub mu_strategy: MuStrategy,
    /// Initial barrier parameter (`mu_init`).
    pub mu_init: f64,
    /// Least absolute distance of the start to a bound (`bound_push`).
    pub bound_push: f64,
    /// Least relative distance of the start to a bound, as a fraction of
    /// the interval (`bound_frac`, at most 0.5).
    pub bound_frac: f64,
    /// `bound_push` and `bound_frac` when warm-starting the multipliers
    /// (`warm_start_bound_push`).
    pub warm_start_bound_push: f64,
    /// Least bound multiplier when warm-starting
    /// (`warm_start_mult_bound_push`).
    pub warm_start_mult_bound_push: f64,
    /// Gradient-based scaling: functions whose largest gradient entry at
    /// the start exceeds this are scaled down to it
    /// (`nlp_scaling_max_gradient`).
    pub nlp_scaling_max_gradient: f64,
    /// Iterative refinement of each KKT solve stops once the residual
    /// ratio `|r| / (|rhs| + |K| |sol|)` (max norms) is at most this
    /// (`residual_ratio_max`; at most 8 refinement steps). Ipopt's default
    /// is 1e-10; this backend's is 1e-12: the conformance suite then takes
    /// 131 iterations instead of 136 (HS 7 32 instead of 37). The
    /// trajectory solves of `mott-trajopt` use 1e-10 (fewer refinement
    /// solves, about the same iterations).
    pub residual_ratio_max: f64,
    /// Console output on stdout (`print_level`): 0 silent, 1 one line per
    /// iteration, 2 and 3 also line-search and regularization events.
    pub print_level: u8,
    /// Solve the constraints' auxiliary unknowns at every trial point of
    /// the line search and set their rows' multipliers after every step
    /// (`solve_auxiliary`, "yes"/"no"; module docs,
    /// [`crate::Evaluator::solve_auxiliary`]). Without constraints that
    /// have auxiliary unknowns it changes nothing.
    pub solve_auxiliary: bool,
    /// On an iteration whose KKT matrix has the wrong inertia, add the
    /// constraints' Hessian convexifications
    /// ([`crate::Evaluator::hessian_convexification`]) before regularizing
    /// the whole Hessian by `delta_w I` (`convexify`, "yes"/"no"; module
    /// docs). Without constraints that offer one it changes nothing.
    pub convexify: bool,
}

impl Default for InteriorPointSettings {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            acceptable_tol: 1e-6,
            acceptable_iter: 15,
            acceptable_obj_change_tol: 1e20,
            constr_viol_tol: 1e-6,
            dual_inf_tol: 1.0,
            compl_inf_tol: 1e-4,
            max_iter: 3000,
            max_wall_time: None,
            mu_strategy: MuStrategy::Monotone,
            mu_init: 0.1,
            bound_push: 1e-2,
            bound_frac: 1e-2,
            warm_start_bound_push: 1e-3,
            warm_start_mult_bound_push: 1e-3,
            nlp_scaling_max_gradient: 100.0,
            residual_ratio_max: 1e-12,
            print_level: 0,
            solve_auxiliary: true,
            convexify: true,
        }
    }
}

const NAME: &str = "InteriorPoint";

fn bad(name: &str, reason: String) -> SolveError {
    SolveError::InvalidOption {
        solver: NAME,
        name: name.into(),
        reason,
    }
}

impl InteriorPointSettings {
    /// Checks every field; the error names the bad one.
    pub fn validate(&self) -> Result<(), SolveError> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(name, format!("must be positive and finite, got {v}")))
            }
        };
        positive("tol", self.tol)?;
        positive("acceptable_tol", self.acceptable_tol)?;
        if self.acceptable_obj_change_tol.is_nan() || self.acceptable_obj_change_tol < 0.0 {
            return Err(bad(
                "acceptable_obj_change_tol",
                format!(
                    "must be non-negative, got {}",
                    self.acceptable_obj_change_tol
                ),
            ));
        }
        positive("constr_viol_tol", self.constr_viol_tol)?;
        positive("dual_inf_tol", self.dual_inf_tol)?;
        positive("compl_inf_tol", self.compl_inf_tol)?;
        positive("mu_init", self.mu_init)?;
        positive("bound_push", self.bound_push)?;
        positive("warm_start_bound_push", self.warm_start_bound_push)?;
        positive(
            "warm_start_mult_bound_push",
            self.warm_start_mult_bound_push,
        )?;
        positive("nlp_scaling_max_gradient", self.nlp_scaling_max_gradient)?;
        if !(self.residual_ratio_max > 0.0 && self.residual_ratio_max < 1.0) {
            return Err(bad(
                "residual_ratio_max",
                format!("must be in (0, 1), got {}", self.residual_ratio_max),
            ));
        }
        if !(self.bound_frac > 0.0 && self.bound_frac <= 0.5) {
            return Err(bad(
                "bound_frac",
                format!("must be in (0, 0.5], got {}", self.bound_frac),
            ));
        }
        if self.warm_start_bound_push > 0.5 {
            return Err(bad(
                "warm_start_bound_push",
                format!("must be at most 0.5, got {}", self.warm_start_bound_push),
            ));
        }
        if let Some(t) = self.max_wall_time {
            positive("max_wall_time", t)?;
        }
        if self.print_level > 3 {
            return Err(bad(
                "print_level",
                format!("must be 0..=3, got {}", self.print_level),
            ));
        }
        Ok(())
    }

    /// Sets one field by its (Ipopt-style) name.
    pub fn set_option(&mut self, name: &str, value: &OptionValue) -> Result<(), SolveError> {
        let num = || match value {
            OptionValue::Num(v) => Ok(*v),
            OptionValue::Int(v) => Ok(*v as f64),
            OptionValue::Str(_) => Err(bad(name, format!("expects a number, got {value}"))),
        };
        let int = || match value {
            OptionValue::Int(v) if *v >= 0 => Ok(usize::try_from(*v).unwrap_or(usize::MAX)),
            OptionValue::Num(v) if *v >= 0.0 && v.fract() == 0.0 => Ok(*v as usize),
            _ => Err(bad(
                name,
                format!("expects a non-negative integer, got {value}"),
            )),
        };
        let yes_no = || match value {
            OptionValue::Str(s) if s == "yes" => Ok(true),
            OptionValue::Str(s) if s == "no" => Ok(false),
            _ => Err(bad(name, format!("must be \"yes\" or \"no\", got {value}"))),
        };
        match name {
            "tol" => self.tol = num()?,
            "acceptable_tol" => self.acceptable_tol = num()?,
            "acceptable_iter" => self.acceptable_iter = int()?,
            "acceptable_obj_change_tol" => self.acceptable_obj_change_tol = num()?,
            "constr_viol_tol" => self.constr_viol_tol = num()?,
            "dual_inf_tol" => self.dual_inf_tol = num()?,
            "compl_inf_tol" => self.compl_inf_tol = num()?,
            "max_iter" => self.max_iter = int()?,
            "max_wall_time" | "max_cpu_time" => self.max_wall_time = Some(num()?),
            "mu_init" => self.mu_init = num()?,
            "bound_push" => self.bound_push = num()?,
            "bound_frac" => self.bound_frac = num()?,
            "warm_start_bound_push" => self.warm_start_bound_push = num()?,
            "warm_start_mult_bound_push" => self.warm_start_mult_bound_push = num()?,
            "nlp_scaling_max_gradient" => self.nlp_scaling_max_gradient = num()?,
            "residual_ratio_max" => self.residual_ratio_max = num()?,
            "print_level" => {
                self.print_level = u8::try_from(int()?)
                    .map_err(|_| bad(name, format!("must be 0..=3, got {value}")))?
            }
            "solve_auxiliary" => self.solve_auxiliary = yes_no()?,
            "convexify" => self.convexify = yes_no()?,
            "mu_strategy" => {
                self.mu_strategy = match value {
                    OptionValue::Str(s) if s == "monotone" => MuStrategy::Monotone,
                    OptionValue::Str(s) if s == "adaptive" => MuStrategy::Adaptive,
                    _ => {
                        return Err(bad(
                            name,
                            format!("must be \"monotone\" or \"adaptive\", got {value}"),
                        ));
                    }
                }
            }
            _ => return Err(bad(name, "unknown option".into())),
        }
        Ok(())
    }
}

/// Multipliers to start from, in Ipopt's sign convention: usually those
/// of a previous solve of a similar program
/// ([`WarmStart::from_result`]).
#[derive(Debug, Clone, PartialEq)]
pub struct WarmStart {
    /// Per constraint binding, in the program's order, its multipliers
    /// (ignored for bounding boxes, whose multipliers are the bound
    /// multipliers).
    pub constraint_duals: Vec<Vec<f64>>,
    /// Multipliers of the variables' lower bounds (`>= 0`).
    pub bound_lower_duals: Vec<f64>,
    /// Multipliers of the variables' upper bounds (`>= 0`).
    pub bound_upper_duals: Vec<f64>,
}

impl WarmStart {
    /// The multipliers of a result (of this backend or of Ipopt).
    pub fn from_result(result: &MathematicalProgramResult) -> Self {
        Self {
            constraint_duals: result
                .constraint_reports()
                .iter()
                .map(|r| r.duals.clone())
                .collect(),
            bound_lower_duals: result.bound_lower_duals().to_vec(),
            bound_upper_duals: result.bound_upper_duals().to_vec(),
        }
    }
}

/// A warm start mapped onto the rows of the assembly.
pub(crate) struct ResolvedWarmStart {
    y: Vec<f64>,
    z_lower: Vec<f64>,
    z_upper: Vec<f64>,
}

/// The interior-point backend. See the module docs.
#[derive(Debug, Clone, Default)]
pub struct InteriorPointSolver {
    settings: InteriorPointSettings,
    options: Vec<(String, OptionValue)>,
    warm_start: Option<WarmStart>,
}

impl InteriorPointSolver {
    /// A solver with default settings (`tol` 1e-8, monotone barrier
    /// update, silent).
    pub fn new() -> Self {
        Self::default()
    }

    /// Replaces the settings.
    pub fn with_settings(mut self, settings: InteriorPointSettings) -> Self {
        self.settings = settings;
        self
    }

    /// The settings, to change them in place.
    pub fn settings_mut(&mut self) -> &mut InteriorPointSettings {
        &mut self.settings
    }

    /// The settings.
    pub fn settings(&self) -> &InteriorPointSettings {
        &self.settings
    }

    /// Sets a setting by name (see [`InteriorPointSettings::set_option`]);
    /// applied last, over the settings and the program's options. Unknown
    /// names and bad values are reported by [`Solver::solve`] as
    /// [`SolveError::InvalidOption`].
    pub fn with_option(mut self, name: &str, value: impl Into<OptionValue>) -> Self {
        self.options.retain(|(n, _)| n != name);
        self.options.push((name.to_owned(), value.into()));
        self
    }

    /// Starts the multipliers from `warm` (the primal start is the
    /// program's initial guess); usually with a smaller `mu_init`.
    pub fn with_warm_start(mut self, warm: WarmStart) -> Self {
        self.warm_start = Some(warm);
        self
    }

    /// The settings in force for `prog`: this solver's settings, then the
    /// program's options, then this solver's options.
    pub fn effective_settings(
        &self,
        prog: &MathematicalProgram,
    ) -> Result<InteriorPointSettings, SolveError> {
        let mut s = self.settings.clone();
        for (name, value) in prog
            .solver_options(SolverId::InteriorPoint)
            .iter()
            .chain(&self.options)
        {
            s.set_option(name, value)?;
        }
        s.validate()?;
        Ok(s)
    }

    /// Solves `prog`, calling `callback` after every iteration (iteration 0
    /// is the starting point); returning `false` stops the solve
    /// ([`SolutionResult::UserRequestedStop`]).
    pub fn solve_with_callback(
        &self,
        prog: &MathematicalProgram,
        callback: &mut dyn FnMut(&IterationInfo) -> bool,
    ) -> Result<MathematicalProgramResult, SolveError> {
        let started = Instant::now();
        let settings = self.effective_settings(prog)?;
        let mut asm = Assembly::new(prog);
        if !asm.hessian_available {
            return Err(SolveError::Unsupported {
                solver: NAME,
                reason: format!(
                    "the interior-point backend needs exact second derivatives, and `{}` has none",
                    asm.missing_hessian.as_deref().unwrap_or("?")
                ),
            });
        }
        let warm = match &self.warm_start {
            Some(ws) => Some(resolve_warm_start(ws, &asm)?),
            None => None,
        };
        let x0 = asm.initial_point();
        let out =
            Ipm::new(&settings, nlp::Nlp::new(&mut asm), callback, started).run(&x0, warm.as_ref());
        let (status, code, name) = map_status(out.status);
        let raw = RawOutcome {
            solver: SolverId::InteriorPoint,
            status,
            status_code: code,
            status_name: name,
            x: out.x,
            mult_g: Some(out.y),
            mult_x_lower: out.zl,
            mult_x_upper: out.zu,
            iterations: out.log.last().map_or(0, |i| i.iteration),
            iteration_log: out.log,
            dual_infeasibility: out.dual_inf,
            exact_hessian: true,
            algorithm: format!(
                "primal-dual interior point ({} mu), sparse LDL^T: {} factorizations \
                 ({} of them beside another on a second thread), nnz(L) = {}",
                match settings.mu_strategy {
                    MuStrategy::Monotone => "monotone",
                    MuStrategy::Adaptive => "adaptive",
                },
                out.factorizations,
                out.paired,
                out.factor_nnz
            ),
            failures: out.failures,
            started,
        };
        let result = finish(&mut asm, raw);
        match out.fatal {
            Some(f) => Err(SolveError::EvaluatorPanicked {
                binding: f.binding.clone(),
                message: match &f.kind {
                    EvalFailureKind::Panic(m) => m.clone(),
                    other => format!("{other:?}"),
                },
                result: Box::new(result),
            }),
            None => Ok(result),
        }
    }
}

fn resolve_warm_start(ws: &WarmStart, asm: &Assembly<'_>) -> Result<ResolvedWarmStart, SolveError> {
    let prog = asm.program();
    let n = asm.n;
    let wrong = |what: &str, expected: usize, found: usize| {
        bad(
            "warm_start",
            format!("{what} has {found} entries, the program needs {expected}"),
        )
    };
    if ws.bound_lower_duals.len() != n {
        return Err(wrong("bound_lower_duals", n, ws.bound_lower_duals.len()));
    }
    if ws.bound_upper_duals.len() != n {
        return Err(wrong("bound_upper_duals", n, ws.bound_upper_duals.len()));
    }
    let bindings = prog.constraints().len();
    if ws.constraint_duals.len() != bindings {
        return Err(wrong(
            "constraint_duals",
            bindings,
            ws.constraint_duals.len(),
        ));
    }
    let mut y = vec![0.0; asm.m];
    for (index, duals) in ws.constraint_duals.iter().enumerate() {
        if let Some(rows) = asm.constraint_rows(index) {
            if duals.len() != rows.len() {
                return Err(wrong(
                    "a binding's constraint_duals",
                    rows.len(),
                    duals.len(),
                ));
            }
            y[rows].copy_from_slice(duals);
        }
    }
    let clean = |v: &[f64]| {
        v.iter()
            .map(|&z| if z.is_finite() { z.max(0.0) } else { 0.0 })
            .collect()
    };
    Ok(ResolvedWarmStart {
        y,
        z_lower: clean(&ws.bound_lower_duals),
        z_upper: clean(&ws.bound_upper_duals),
    })
}

impl Solver for InteriorPointSolver {
    fn id(&self) -> SolverId {
        SolverId::InteriorPoint
    }

    fn solve(&self, prog: &MathematicalProgram) -> Result<MathematicalProgramResult, SolveError> {
        self.solve_with_callback(prog, &mut |_| true)
    }
}

/// The status, with Ipopt's code and name for the same outcome.
fn map_status(s: Status) -> (SolutionResult, i32, &'static str) {
    use SolutionResult as R;
    match s {
        Status::Solved => (R::SolutionFound, 0, "Solve_Succeeded"),
        Status::Acceptable => (R::SolvedToAcceptableLevel, 1, "Solved_To_Acceptable_Level"),
        Status::Infeasible => (R::InfeasibleConstraints, 2, "Infeasible_Problem_Detected"),
        Status::StepTooSmall => (
            R::SearchDirectionTooSmall,
            3,
            "Search_Direction_Becomes_Too_Small",
        ),
        Status::Diverging => (R::DivergingIterates, 4, "Diverging_Iterates"),
        Status::UserStop => (R::UserRequestedStop, 5, "User_Requested_Stop"),
        Status::Panicked => (R::UserRequestedStop, 5, "Evaluator_Panicked"),
        Status::IterationLimit => (R::IterationLimit, -1, "Maximum_Iterations_Exceeded"),
        Status::RestorationFailed => (R::RestorationFailed, -2, "Restoration_Failed"),
        Status::StepFailed => (R::ErrorInStepComputation, -3, "Error_In_Step_Computation"),
        Status::TimeLimit => (R::TimeLimit, -4, "Maximum_WallTime_Exceeded"),
        Status::TooFewDegreesOfFreedom => (
            R::NotEnoughDegreesOfFreedom,
            -10,
            "Not_Enough_Degrees_Of_Freedom",
        ),
        Status::InvalidProblem => (
            R::InvalidProblemDefinition,
            -11,
            "Invalid_Problem_Definition",
        ),
        Status::InvalidNumber => (R::InvalidNumberDetected, -13, "Invalid_Number_Detected"),
    }
}
