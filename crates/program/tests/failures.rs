//! What must be reported, not hidden: infeasible problems, iteration limits,
//! evaluators that panic or return NaN, bad input, bad options.

mod conformance;

use mott_program::*;

const INF: f64 = f64::INFINITY;

struct Panicky;
impl Evaluator for Panicky {
    fn num_inputs(&self) -> usize {
        1
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        if x[0] > 0.5 {
            panic!("boom at x = {}", x[0]);
        }
        y[0] = x[0];
        Ok(())
    }
    fn jacobian(&self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v[0] = 1.0;
        Ok(())
    }
}

/// `y = sqrt(1 - x)`: NaN for x > 1 (the solver must back off), always
/// NaN when `always` is set.
struct Domain {
    always: bool,
}
impl Evaluator for Domain {
    fn num_inputs(&self) -> usize {
        1
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0)])
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = if self.always {
            f64::NAN
        } else {
            (1.0 - x[0]).sqrt()
        };
        Ok(())
    }
    fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v[0] = -0.5 / (1.0 - x[0]).sqrt();
        Ok(())
    }
    fn hessian(&self, x: &[f64], l: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v[0] = -0.25 * l[0] * (1.0 - x[0]).powf(-1.5);
        Ok(())
    }
}

fn one_var(cost: f64) -> (MathematicalProgram, Variables) {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(1, "x");
    prog.add_linear_cost(&[cost], 0.0, &x).unwrap();
    prog.add_bounding_box_constraint(-2.0, 2.0, &x).unwrap();
    (prog, x)
}

#[test]
fn infeasible_problem_is_reported_as_infeasible() {
    // x0^2 + x1^2 <= 1 and x0 + x1 >= 3.
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_linear_cost(&[1.0, 1.0], 0.0, &x).unwrap();
    let disk = prog
        .add_constraint(AutoDiff::new(conformance::DiskSq), -INF, 1.0, &x)
        .unwrap();
    prog.set_description(&disk, "unit disk").unwrap();
    let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
    let far = prog.add_linear_constraint(&a, 3.0, INF, &x).unwrap();
    prog.set_description(&far, "far away").unwrap();
    let r = IpoptSolver::new().solve(&prog).unwrap();
    assert_eq!(r.solution_result(), SolutionResult::InfeasibleConstraints);
    assert!(!r.is_success());
    let bad = r.infeasible_constraints(1e-6);
    assert!(
        !bad.is_empty() && bad.iter().all(|n| n == "unit disk" || n == "far away"),
        "{bad:?}"
    );
    let r = NloptSolver::new(NloptAlgorithm::Slsqp)
        .solve(&prog)
        .unwrap();
    assert!(!r.is_success(), "{:?}", r.solution_result());
    assert!(
        r.failure_reason().unwrap().contains("violated"),
        "{:?}",
        r.failure_reason()
    );
}

#[test]
fn iteration_limit_is_reported_with_the_last_iterate() {
    let p = conformance::rosenbrock();
    let r = IpoptSolver::new()
        .with_option("max_iter", 3)
        .solve(&p.prog)
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::IterationLimit);
    assert_eq!(r.details().iterations, 3);
    assert_ne!(
        r.get_solution(&p.x).as_slice(),
        &[-1.2, 1.0],
        "the last iterate, not the start"
    );
    let mut nl = NloptSolver::new(NloptAlgorithm::Slsqp);
    nl.settings_mut().max_eval = 5;
    let r = nl.solve(&p.prog).unwrap();
    assert_eq!(r.solution_result(), SolutionResult::IterationLimit);
    assert!(r.x().iter().all(|v| v.is_finite()));
}

#[test]
fn callback_can_stop_the_solve() {
    let p = conformance::rosenbrock();
    let mut seen = 0;
    let r = IpoptSolver::new()
        .solve_with_callback(&p.prog, &mut |info| {
            seen = info.iteration;
            info.iteration < 2
        })
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::UserRequestedStop);
    assert_eq!(seen, 2);
    let r = NloptSolver::default()
        .solve_with_callback(&p.prog, &mut |info| info.iteration < 4)
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::UserRequestedStop);
}

#[test]
fn panicking_evaluator_is_caught_and_named() {
    for solver in [&IpoptSolver::new() as &dyn Solver, &NloptSolver::default()] {
        let (mut prog, x) = one_var(-1.0); // pushes x up, into the panic
        let c = prog.add_constraint(Panicky, -INF, 10.0, &x).unwrap();
        prog.set_description(&c, "fragile constraint").unwrap();
        match solver.solve(&prog) {
            Err(SolveError::EvaluatorPanicked {
                binding,
                message,
                result,
            }) => {
                assert_eq!(binding, "fragile constraint");
                assert!(message.contains("boom"), "{message}");
                assert!(!result.is_success());
                assert_eq!(result.x().len(), 1);
            }
            other => panic!(
                "{:?}: expected EvaluatorPanicked, got {other:?}",
                solver.id()
            ),
        }
    }
}

#[test]
fn nan_is_reported_to_the_solver_and_named() {
    // min -x s.t. sqrt(1 - x) >= 0: the optimum x = 1 is at the edge of the
    // domain; Ipopt's trial steps past it get NaN and are cut back.
    let (mut prog, x) = one_var(-1.0);
    let c = prog
        .add_constraint(Domain { always: false }, 0.0, INF, &x)
        .unwrap();
    prog.set_description(&c, "sqrt domain").unwrap();
    prog.set_initial_guess(&x, &[0.0]).unwrap();
    let r = IpoptSolver::new().solve(&prog).unwrap();
    let d = r.details();
    if d.evaluation_failure_count > 0 {
        assert_eq!(d.evaluation_failures[0].binding, "sqrt domain");
        assert!(matches!(
            d.evaluation_failures[0].kind,
            EvalFailureKind::NonFinite { .. }
        ));
    }
    assert!(r.x()[0] <= 1.0 + 1e-9);

    // Always NaN: the solve cannot succeed, and the reason names the binding.
    let (mut prog, x) = one_var(-1.0);
    let c = prog
        .add_constraint(Domain { always: true }, 0.0, INF, &x)
        .unwrap();
    prog.set_description(&c, "always NaN").unwrap();
    for solver in [&IpoptSolver::new() as &dyn Solver, &NloptSolver::default()] {
        let r = solver.solve(&prog).unwrap();
        assert!(!r.is_success(), "{:?}", r.solution_result());
        assert!(r.details().evaluation_failure_count > 0);
        let why = r.failure_reason().unwrap();
        assert!(
            why.contains("always NaN") && why.contains("not finite"),
            "{why}"
        );
    }
    let _ = x;
}

#[test]
fn evaluator_errors_are_reported_like_nan() {
    struct Refuses;
    impl Evaluator for Refuses {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Err(EvalError::new("outside the workspace"))
        }
        fn jacobian(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Err(EvalError::new("outside the workspace"))
        }
    }
    let (mut prog, x) = one_var(1.0);
    prog.add_constraint(Refuses, 0.0, 1.0, &x).unwrap();
    let r = IpoptSolver::new().solve(&prog).unwrap();
    assert!(!r.is_success());
    assert!(
        r.failure_reason()
            .unwrap()
            .contains("outside the workspace")
    );
}

#[test]
fn bad_input_gives_errors_that_name_the_binding() {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    let mut other = MathematicalProgram::new();
    let y = other.new_continuous_variables(2, "y");
    let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();

    let e = prog
        .add_linear_constraint(&a, [0.0, 1.0], 2.0, &x)
        .unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::DimensionMismatch {
                what: "lower bound",
                expected: 1,
                found: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("linear constraint #0"), "{e}");
    let e = prog.add_linear_constraint(&a, 0.0, 1.0, &y).unwrap_err();
    assert!(matches!(e, ProgramError::ForeignVariable { .. }), "{e}");
    let e = prog.add_linear_constraint(&a, 2.0, 1.0, &x).unwrap_err();
    assert!(
        matches!(e, ProgramError::InvertedBounds { row: 0, .. }),
        "{e}"
    );
    let e = prog
        .add_linear_constraint(&a, f64::NAN, 1.0, &x)
        .unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::NonFinite {
                what: "lower bound",
                ..
            }
        ),
        "{e}"
    );
    let e = prog.add_linear_cost(&[1.0, f64::NAN], 0.0, &x).unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::NonFinite {
                what: "linear coefficient",
                index: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = prog.add_linear_cost(&[1.0], 0.0, &x).unwrap_err();
    assert!(matches!(e, ProgramError::DimensionMismatch { .. }), "{e}");
    let e = prog
        .add_constraint(AutoDiff::new(conformance::Hs071Cons), 0.0, 1.0, &x)
        .unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::DimensionMismatch {
                what: "variables",
                expected: 4,
                found: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = prog
        .add_cost(AutoDiff::new(conformance::Hs071Cons), &x)
        .unwrap_err();
    assert!(e.to_string().contains("outputs of a cost"), "{e}");
    let e = prog
        .set_initial_guess(&x, &[1.0, f64::INFINITY])
        .unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::NonFinite {
                what: "initial guess",
                index: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(SparseMatrix::from_triplets(1, 1, &[(1, 0, 1.0)]).is_err());

    struct BadPattern(Vec<(usize, usize)>, Option<Vec<(usize, usize)>>);
    impl Evaluator for BadPattern {
        fn num_inputs(&self) -> usize {
            2
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
            self.0.clone()
        }
        fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
            self.1.clone()
        }
        fn eval(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
        fn jacobian(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
    }
    for (jac, hess, needle) in [
        (vec![(0, 2)], None, "outside"),
        (vec![(0, 0), (0, 0)], None, "twice"),
        (vec![(0, 0)], Some(vec![(0, 1)]), "above the diagonal"),
        (vec![(0, 0)], Some(vec![(2, 0)]), "outside"),
    ] {
        let e = prog
            .add_constraint(BadPattern(jac, hess), 0.0, 1.0, &x)
            .unwrap_err();
        assert!(
            matches!(e, ProgramError::InvalidSparsity { .. }) && e.to_string().contains(needle),
            "{e}"
        );
    }
    assert_eq!(
        prog.constraints().len(),
        0,
        "no failed add leaves a binding behind"
    );
}

#[test]
fn bad_options_are_rejected_with_their_name() {
    let p = conformance::hs071();
    let e = IpoptSolver::new()
        .with_option("no_such_option", 1.0)
        .solve(&p.prog)
        .unwrap_err();
    assert!(
        matches!(&e, SolveError::InvalidOption { name, .. } if name == "no_such_option"),
        "{e}"
    );
    let e = IpoptSolver::new()
        .with_option("linear_solver", "ma97")
        .solve(&p.prog)
        .unwrap_err();
    assert!(e.to_string().contains("only MUMPS"), "{e}");
    let e = IpoptSolver::new()
        .with_option("mu_strategy", "sideways")
        .solve(&p.prog)
        .unwrap_err();
    assert!(
        matches!(&e, SolveError::InvalidOption { name, .. } if name == "mu_strategy"),
        "{e}"
    );
    let e = IpoptSolver::new()
        .with_settings(IpoptSettings {
            tol: -1.0,
            ..Default::default()
        })
        .solve(&p.prog);
    assert!(matches!(&e, Err(SolveError::InvalidOption { name, .. }) if name == "tol"));
    let e = NloptSolver::default()
        .with_option("xtol_rel", "tight")
        .solve(&p.prog)
        .unwrap_err();
    assert!(
        matches!(&e, SolveError::InvalidOption { name, .. } if name == "xtol_rel"),
        "{e}"
    );
    // The program's own options reach the solver too.
    let mut prog = conformance::rosenbrock().prog;
    prog.set_solver_option(SolverId::Ipopt, "max_iter", 2);
    assert_eq!(
        IpoptSolver::new().solve(&prog).unwrap().solution_result(),
        SolutionResult::IterationLimit
    );
}

#[test]
fn hessian_modes() {
    // An evaluator without second derivatives: Auto falls back to
    // limited-memory, Exact is refused with the binding's name.
    let (mut prog, x) = one_var(1.0);
    let c = prog.add_constraint(Panicky, -1.0, 0.25, &x).unwrap();
    prog.set_description(&c, "first-order only").unwrap();
    let r = IpoptSolver::new().solve(&prog).unwrap();
    assert!(r.is_success() && !r.details().exact_hessian);
    let e = IpoptSolver::new()
        .with_settings(IpoptSettings {
            hessian: HessianApproximation::Exact,
            ..Default::default()
        })
        .solve(&prog)
        .unwrap_err();
    assert!(e.to_string().contains("first-order only"), "{e}");
}

/// Ipopt would read `./ipopt.opt` and let it override the options set in
/// code; the backend disables the option file.
#[test]
fn ipopt_opt_in_the_working_directory_is_ignored() {
    let dir = std::env::temp_dir().join(format!("mott-ipopt-opt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("ipopt.opt"), "max_iter 1\n").unwrap();
    let old = std::env::current_dir().unwrap();
    std::env::set_current_dir(&dir).unwrap();
    let p = conformance::hs071();
    let r = IpoptSolver::new().solve(&p.prog);
    std::env::set_current_dir(old).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(r.unwrap().is_success());
}

#[test]
fn constraint_bounds_can_be_updated_between_solves() {
    let (mut prog, x) = one_var(1.0); // minimize x on [-2, 2]
    let a = SparseMatrix::from_triplets(1, 1, &[(0, 0, 1.0)]).unwrap();
    let c = prog.add_linear_constraint(&a, -1.0, INF, &x).unwrap();
    let r = IpoptSolver::new().solve(&prog).unwrap();
    assert!((r.x()[0] + 1.0).abs() < 1e-6);
    prog.update_constraint_bounds(&c, 0.5, INF).unwrap();
    let r = IpoptSolver::new().solve(&prog).unwrap();
    assert!((r.x()[0] - 0.5).abs() < 1e-6);
    let e = prog
        .update_constraint_bounds(&c, [1.0, 2.0], INF)
        .unwrap_err();
    assert!(matches!(e, ProgramError::DimensionMismatch { .. }), "{e}");
    let e = prog.update_constraint_bounds(&c, 3.0, 1.0).unwrap_err();
    assert!(matches!(e, ProgramError::InvertedBounds { .. }), "{e}");
}

// ----- the pure-Rust interior-point backend -------------------------------

/// `Panicky` with a (zero) Hessian, which the interior-point backend needs.
struct PanickyWithHessian;
impl Evaluator for PanickyWithHessian {
    fn num_inputs(&self) -> usize {
        1
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0)])
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        Panicky.eval(x, y)
    }
    fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        Panicky.jacobian(x, v)
    }
    fn hessian(&self, _: &[f64], _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v[0] = 0.0;
        Ok(())
    }
}

#[test]
fn interior_point_reports_infeasible_problems() {
    // x0^2 + x1^2 <= 1 and x0 + x1 >= 3.
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_linear_cost(&[1.0, 1.0], 0.0, &x).unwrap();
    let disk = prog
        .add_constraint(AutoDiff::new(conformance::DiskSq), -INF, 1.0, &x)
        .unwrap();
    prog.set_description(&disk, "unit disk").unwrap();
    let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
    let far = prog.add_linear_constraint(&a, 3.0, INF, &x).unwrap();
    prog.set_description(&far, "far away").unwrap();
    let mut saw_restoration = false;
    let r = InteriorPointSolver::new()
        .solve_with_callback(&prog, &mut |info| {
            saw_restoration |= info.restoration;
            true
        })
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::InfeasibleConstraints);
    assert!(
        saw_restoration,
        "infeasibility is found by the restoration phase"
    );
    assert_eq!(
        r.details().iteration_log.len(),
        r.details().iterations + 1,
        "one log entry per iteration, restoration included"
    );
    let bad = r.infeasible_constraints(1e-6);
    assert!(
        !bad.is_empty() && bad.iter().all(|n| n == "unit disk" || n == "far away"),
        "{bad:?}"
    );
    // The closest point: x0 = x1 on the line between the disk and the
    // half-plane.
    assert!((r.x()[0] - r.x()[1]).abs() < 1e-4, "{:?}", r.x());
    // Inconsistent equalities (x0 + x1 = 1 and = 2), and more equalities
    // than free variables.
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_linear_equality_constraint(&a, 1.0, &x).unwrap();
    prog.add_linear_equality_constraint(&a, 2.0, &x).unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert_eq!(r.solution_result(), SolutionResult::InfeasibleConstraints);
    let (mut prog, x) = one_var(0.0);
    let one = SparseMatrix::from_triplets(1, 1, &[(0, 0, 1.0)]).unwrap();
    prog.add_linear_equality_constraint(&one, 1.0, &x).unwrap();
    prog.add_linear_equality_constraint(&one, 2.0, &x).unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert_eq!(
        r.solution_result(),
        SolutionResult::NotEnoughDegreesOfFreedom
    );
    let (mut prog, x) = one_var(1.0);
    prog.add_bounding_box_constraint(3.0, 4.0, &x).unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert_eq!(
        r.solution_result(),
        SolutionResult::InvalidProblemDefinition
    );
}

#[test]
fn interior_point_iteration_and_time_limits() {
    let p = conformance::rosenbrock();
    let r = InteriorPointSolver::new()
        .with_option("max_iter", 3)
        .solve(&p.prog)
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::IterationLimit);
    assert_eq!(r.details().iterations, 3);
    assert_eq!(r.details().iteration_log.len(), 4);
    assert_ne!(
        r.get_solution(&p.x).as_slice(),
        &[-1.2, 1.0],
        "the last iterate, not the start"
    );
    let r = InteriorPointSolver::new()
        .with_option("max_wall_time", 1e-9)
        .solve(&p.prog)
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::TimeLimit);
    // The program's own options reach the solver too.
    let mut prog = conformance::rosenbrock().prog;
    prog.set_solver_option(SolverId::InteriorPoint, "max_iter", 2);
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert_eq!(r.solution_result(), SolutionResult::IterationLimit);
    assert_eq!(r.details().iterations, 2);
}

#[test]
fn interior_point_callback_can_stop_the_solve() {
    let p = conformance::rosenbrock();
    let mut seen = 0;
    let r = InteriorPointSolver::new()
        .solve_with_callback(&p.prog, &mut |info| {
            seen = info.iteration;
            info.iteration < 2
        })
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::UserRequestedStop);
    assert_eq!(seen, 2);
    assert_eq!(r.details().iterations, 2);
    assert_eq!(r.solver_id(), SolverId::InteriorPoint);
    // A panicking callback stops the solve and is named.
    let e = InteriorPointSolver::new()
        .solve_with_callback(&p.prog, &mut |_| panic!("callback bug"))
        .unwrap_err();
    assert!(
        matches!(&e, SolveError::EvaluatorPanicked { binding, .. } if binding == "<intermediate callback>"),
        "{e}"
    );
}

#[test]
fn interior_point_panicking_evaluator_is_caught_and_named() {
    let (mut prog, x) = one_var(-1.0); // pushes x up, into the panic
    let c = prog
        .add_constraint(PanickyWithHessian, -INF, 10.0, &x)
        .unwrap();
    prog.set_description(&c, "fragile constraint").unwrap();
    match InteriorPointSolver::new().solve(&prog) {
        Err(SolveError::EvaluatorPanicked {
            binding,
            message,
            result,
        }) => {
            assert_eq!(binding, "fragile constraint");
            assert!(message.contains("boom"), "{message}");
            assert!(!result.is_success());
            assert_eq!(result.x().len(), 1);
            assert!(result.x()[0] <= 0.5, "the last accepted iterate");
        }
        other => panic!("expected EvaluatorPanicked, got {other:?}"),
    }
}

#[test]
fn interior_point_backs_off_from_nan_and_names_it() {
    // min -x s.t. sqrt(1 - x) >= 0: trial steps past x = 1 get NaN.
    let (mut prog, x) = one_var(-1.0);
    let c = prog
        .add_constraint(Domain { always: false }, 0.0, INF, &x)
        .unwrap();
    prog.set_description(&c, "sqrt domain").unwrap();
    prog.set_initial_guess(&x, &[0.0]).unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    let d = r.details();
    if d.evaluation_failure_count > 0 {
        assert_eq!(d.evaluation_failures[0].binding, "sqrt domain");
        assert!(matches!(
            d.evaluation_failures[0].kind,
            EvalFailureKind::NonFinite { .. }
        ));
    }
    assert!(r.x()[0] <= 1.0 + 1e-9);
    assert!(
        (r.x()[0] - 1.0).abs() < 1e-4,
        "{:?} {:?}",
        r.x(),
        r.solution_result()
    );

    // Always NaN: the solve cannot succeed, and the reason names the binding.
    let (mut prog, x) = one_var(-1.0);
    let c = prog
        .add_constraint(Domain { always: true }, 0.0, INF, &x)
        .unwrap();
    prog.set_description(&c, "always NaN").unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert_eq!(r.solution_result(), SolutionResult::InvalidNumberDetected);
    assert!(r.details().evaluation_failure_count > 0);
    let why = r.failure_reason().unwrap();
    assert!(
        why.contains("always NaN") && why.contains("not finite"),
        "{why}"
    );
}

#[test]
fn interior_point_evaluator_errors_are_reported_like_nan() {
    struct Refuses;
    impl Evaluator for Refuses {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
            Some(vec![(0, 0)])
        }
        fn eval(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Err(EvalError::new("outside the workspace"))
        }
        fn jacobian(&self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            v[0] = 1.0;
            Ok(())
        }
        fn hessian(&self, _: &[f64], _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            v[0] = 0.0;
            Ok(())
        }
    }
    let (mut prog, x) = one_var(1.0);
    prog.add_constraint(Refuses, 0.0, 1.0, &x).unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert!(!r.is_success());
    assert!(
        r.failure_reason()
            .unwrap()
            .contains("outside the workspace")
    );
}

#[test]
fn interior_point_rejects_bad_settings_and_first_order_bindings() {
    let p = conformance::hs071();
    let e = InteriorPointSolver::new()
        .with_settings(InteriorPointSettings {
            tol: -1.0,
            ..Default::default()
        })
        .solve(&p.prog)
        .unwrap_err();
    assert!(
        matches!(&e, SolveError::InvalidOption { name, .. } if name == "tol"),
        "{e}"
    );
    for (name, value) in [
        ("no_such_option", OptionValue::Num(1.0)),
        ("mu_strategy", OptionValue::Str("sideways".into())),
        ("max_iter", OptionValue::Int(-3)),
        ("bound_frac", OptionValue::Num(0.9)),
        ("residual_ratio_max", OptionValue::Num(1.0)),
        ("print_level", OptionValue::Int(9)),
        ("max_wall_time", OptionValue::Num(f64::NAN)),
        ("acceptable_tol", OptionValue::Str("tight".into())),
        ("acceptable_obj_change_tol", OptionValue::Num(-1.0)),
    ] {
        let e = InteriorPointSolver::new()
            .with_option(name, value)
            .solve(&p.prog)
            .unwrap_err();
        assert!(
            matches!(&e, SolveError::InvalidOption { name: n, solver: "InteriorPoint", .. } if n == name),
            "{name}: {e}"
        );
    }
    // The program's options are validated too.
    let mut prog = conformance::hs071().prog;
    prog.set_solver_option(SolverId::InteriorPoint, "tol", 0.0);
    assert!(InteriorPointSolver::new().solve(&prog).is_err());
    // Bindings without second derivatives are refused by name.
    let (mut prog, x) = one_var(1.0);
    let c = prog.add_constraint(Panicky, -1.0, 0.25, &x).unwrap();
    prog.set_description(&c, "first-order only").unwrap();
    let e = InteriorPointSolver::new().solve(&prog).unwrap_err();
    assert!(
        matches!(&e, SolveError::Unsupported { .. }) && e.to_string().contains("first-order only"),
        "{e}"
    );
    // A warm start of the wrong size.
    let p = conformance::hs071();
    let e = InteriorPointSolver::new()
        .with_warm_start(WarmStart {
            constraint_duals: vec![vec![0.0; 2], vec![0.0; 4]],
            bound_lower_duals: vec![0.0; 3],
            bound_upper_duals: vec![0.0; 4],
        })
        .solve(&p.prog)
        .unwrap_err();
    assert!(e.to_string().contains("bound_lower_duals"), "{e}");
}
