//! Reliability of the program crate under faulty user code (issue 7): an
//! evaluator that returns NaN, returns an error, panics, or writes more
//! outputs than it declared, at every evaluation stage (value, Jacobian,
//! Hessian; cost and constraint), on every backend (Ipopt, NLopt, the
//! interior-point method). Each solve must come back, never abort the
//! process: a panic as `SolveError::EvaluatorPanicked` naming the binding
//! and holding the last iterate, anything else as a result whose status
//! is not a success, whose failure reason names the binding and whose
//! iterate is finite. Also: restoration failure and local infeasibility.
//!
//! `tests/failures.rs` has one case of each fault on one stage; this file
//! takes the cross product.

use mott_program::*;

const INF: f64 = f64::INFINITY;

/// How an evaluation misbehaves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    Nan,
    Error,
    Panic,
    /// Writes one entry past the end of its output.
    Overrun,
}

/// Which evaluation misbehaves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    Value,
    Jacobian,
    Hessian,
}

/// `y = x0^2 + x1^2` (cost or constraint), faulty at `stage` once `x0`
/// exceeds `from` (`-inf`: always).
struct Faulty {
    fault: Fault,
    stage: Stage,
    from: f64,
}

impl Faulty {
    fn act(&self, stage: Stage, x: &[f64], out: &mut [f64]) -> Result<bool, EvalError> {
        if stage != self.stage || x[0] <= self.from {
            return Ok(false);
        }
        match self.fault {
            Fault::Nan => {
                out[0] = f64::NAN;
                Ok(true)
            }
            Fault::Error => Err(EvalError::new("the model is undefined here")),
            Fault::Panic => panic!("faulty evaluator at x0 = {}", x[0]),
            Fault::Overrun => {
                let n = out.len();
                // Deliberately past the end: a bug in user code.
                #[allow(clippy::needless_range_loop)]
                for k in 0..=n {
                    out[k] = 0.0;
                }
                Ok(true)
            }
        }
    }
}

impl Evaluator for Faulty {
    fn num_inputs(&self) -> usize {
        2
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0), (1, 1)])
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        if !self.act(Stage::Value, x, y)? {
            y[0] = x[0] * x[0] + x[1] * x[1];
        }
        Ok(())
    }
    fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        if !self.act(Stage::Jacobian, x, v)? {
            v[0] = 2.0 * x[0];
            v[1] = 2.0 * x[1];
        }
        Ok(())
    }
    fn hessian(&self, x: &[f64], l: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        if !self.act(Stage::Hessian, x, v)? {
            v[0] = 2.0 * l[0];
            v[1] = 2.0 * l[0];
        }
        Ok(())
    }
}

/// min (x0 - 2)^2 + (x1 - 1)^2 + [faulty cost] s.t. [faulty constraint] <= 4,
/// x in [-5, 5]^2, started at (0.5, 0.5).
fn program(faulty: Faulty, as_cost: bool) -> MathematicalProgram {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
    prog.add_quadratic_cost(&q, &[-4.0, -2.0], 5.0, &x).unwrap();
    let b = if as_cost {
        prog.add_cost(faulty, &x).unwrap()
    } else {
        prog.add_constraint(faulty, -INF, 4.0, &x).unwrap()
    };
    prog.set_description(&b, "the faulty one").unwrap();
    prog.add_bounding_box_constraint(-5.0, 5.0, &x).unwrap();
    prog.set_initial_guess(&x, &[0.5, 0.5]).unwrap();
    prog
}

fn solvers() -> Vec<(&'static str, Box<dyn Solver>)> {
    vec![
        (
            "ipopt",
            Box::new(IpoptSolver::new().with_option("max_iter", 200)),
        ),
        ("interior-point", Box::new(InteriorPointSolver::new())),
        (
            "nlopt-slsqp",
            Box::new(NloptSolver::new(NloptAlgorithm::Slsqp)),
        ),
    ]
}

/// The checks common to every faulty solve; returns a one-line summary.
fn check(
    label: &str,
    fault: Fault,
    from: f64,
    r: Result<MathematicalProgramResult, SolveError>,
) -> String {
    match r {
        Err(SolveError::EvaluatorPanicked {
            binding,
            message,
            result,
        }) => {
            assert!(
                matches!(fault, Fault::Panic | Fault::Overrun),
                "{label}: a {fault:?} was reported as a panic: {message}"
            );
            assert_eq!(binding, "the faulty one", "{label}");
            let needle = if fault == Fault::Panic {
                "faulty evaluator"
            } else {
                "index out of bounds"
            };
            assert!(message.contains(needle), "{label}: {message}");
            assert!(!result.is_success(), "{label}");
            assert_eq!(result.x().len(), 2, "{label}");
            assert!(
                result.x().iter().all(|v| v.is_finite()),
                "{label}: {:?}",
                result.x()
            );
            format!("{label}: panic caught ({})", result.solution_result())
        }
        Err(other) => panic!("{label}: unexpected error {other}"),
        Ok(r) => {
            assert_eq!(r.x().len(), 2, "{label}");
            assert!(r.x().iter().all(|v| v.is_finite()), "{label}: {:?}", r.x());
            assert!(!r.solution_result().to_string().is_empty());
            if r.is_success() {
                // Only a fault the solver could step around (or never
                // met) may end in a success.
                assert!(from > -INF, "{label}: success despite a fault everywhere");
            } else if r.details().evaluation_failure_count > 0 {
                let why = r.failure_reason().unwrap_or_default();
                assert!(why.contains("the faulty one"), "{label}: {why}");
            }
            assert!(
                !matches!(fault, Fault::Panic | Fault::Overrun)
                    || r.details().evaluation_failure_count == 0,
                "{label}: a panic must stop the solve"
            );
            format!(
                "{label}: {} ({} failed evaluations)",
                r.solution_result(),
                r.details().evaluation_failure_count
            )
        }
    }
}

#[test]
fn every_fault_at_every_stage_on_every_backend_comes_back() {
    let mut lines = Vec::new();
    for fault in [Fault::Nan, Fault::Error, Fault::Panic, Fault::Overrun] {
        for stage in [Stage::Value, Stage::Jacobian, Stage::Hessian] {
            for as_cost in [false, true] {
                // Always faulty, and faulty only past x0 = 1 (the optimum
                // is near x0 = 1.79: the solver walks into it).
                for from in [-INF, 1.0] {
                    for (name, solver) in solvers() {
                        if stage == Stage::Hessian && name == "nlopt-slsqp" {
                            continue; // first-order: never asks
                        }
                        let label = format!(
                            "{name}, {fault:?} in the {} {stage:?}{}",
                            if as_cost { "cost" } else { "constraint" },
                            if from > -INF { " past x0 = 1" } else { "" }
                        );
                        let prog = program(Faulty { fault, stage, from }, as_cost);
                        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            solver.solve(&prog)
                        }));
                        let r =
                            r.unwrap_or_else(|_| panic!("{label}: the panic escaped the solver"));
                        lines.push(check(&label, fault, from, r));
                    }
                }
            }
        }
    }
    if std::env::var_os("MOTT_SHOW_FAULTS").is_some() {
        eprintln!("{}", lines.join("\n"));
    }
}

/// The failure record names the binding, the stage and the position.
#[test]
fn evaluation_failures_say_which_binding_stage_and_entry() {
    let prog = program(
        Faulty {
            fault: Fault::Nan,
            stage: Stage::Jacobian,
            from: -INF,
        },
        false,
    );
    let r = IpoptSolver::new().solve(&prog).unwrap();
    let f = &r.details().evaluation_failures[0];
    assert_eq!(f.binding, "the faulty one");
    assert_eq!(f.stage, EvalStage::ConstraintJacobian);
    assert_eq!(f.kind, EvalFailureKind::NonFinite { position: 0 });
    assert_eq!(
        f.to_string(),
        "the faulty one: constraint Jacobian is not finite at position 0"
    );
    let prog = program(
        Faulty {
            fault: Fault::Error,
            stage: Stage::Value,
            from: -INF,
        },
        true,
    );
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    let f = &r.details().evaluation_failures[0];
    assert_eq!(f.stage, EvalStage::CostValue);
    assert_eq!(
        f.to_string(),
        "the faulty one: cost value failed: the model is undefined here"
    );
}

/// A function that writes past its declared outputs (AutoDiff): the index
/// panic is caught on the value, dual and hyper-dual paths.
#[test]
fn autodiff_functions_that_overrun_their_outputs_are_caught() {
    struct TooLong;
    impl DifferentiableFunction for TooLong {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
            y[0] = x[0];
            let k = y.len();
            y[k] = x[0]; // one too many
        }
    }
    for (name, solver) in solvers() {
        let mut prog = MathematicalProgram::new();
        let x = prog.new_continuous_variables(1, "x");
        let c = prog
            .add_constraint(AutoDiff::new(TooLong), 0.0, 1.0, &x)
            .unwrap();
        prog.set_description(&c, "too long").unwrap();
        match solver.solve(&prog) {
            Err(SolveError::EvaluatorPanicked {
                binding, message, ..
            }) => {
                assert_eq!(binding, "too long", "{name}");
                assert!(message.contains("index out of bounds"), "{name}: {message}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// Bounds whose length is not the evaluator's output count are refused
/// when the binding is added, naming it.
#[test]
fn bounds_of_the_wrong_length_are_refused() {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    let e = prog
        .add_constraint(
            Faulty {
                fault: Fault::Nan,
                stage: Stage::Value,
                from: INF,
            },
            [0.0, 0.0],
            [1.0, 1.0],
            &x,
        )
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
    assert_eq!(
        e.to_string(),
        "constraint #0: lower bound has 2 entries, expected 1"
    );
}

/// `c(x) = x - 1 = 0` from `x = 0`, NaN everywhere but at the start: no
/// step can be taken, so the solve ends in a failure status (restoration
/// failed, or an evaluation error) with the start as the iterate.
#[test]
fn no_step_possible_ends_in_a_failure_status_with_the_iterate() {
    struct OnlyAtZero;
    impl Evaluator for OnlyAtZero {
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
            y[0] = if x[0].abs() < 1e-300 { -1.0 } else { f64::NAN };
            Ok(())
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
    let mut statuses = Vec::new();
    for (name, solver) in solvers() {
        let mut prog = MathematicalProgram::new();
        let x = prog.new_continuous_variables(1, "x");
        let c = prog.add_constraint(OnlyAtZero, 0.0, 0.0, &x).unwrap();
        prog.set_description(&c, "only at zero").unwrap();
        prog.set_initial_guess(&x, &[0.0]).unwrap();
        let r = solver.solve(&prog).unwrap();
        assert!(!r.is_success(), "{name}: {:?}", r.solution_result());
        assert_eq!(r.x().len(), 1);
        assert!(r.x()[0].is_finite(), "{name}");
        statuses.push(format!("{name}: {}", r.solution_result()));
    }
    if std::env::var_os("MOTT_SHOW_FAULTS").is_some() {
        eprintln!("{statuses:?}");
    }
}

/// `x^2 + 1 = 0`: locally infeasible everywhere; reported, not hidden.
#[test]
fn locally_infeasible_equalities_are_reported() {
    struct Never;
    impl DifferentiableFunction for Never {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
            y[0] = x[0] * x[0] + T::from(1.0);
        }
    }
    for (name, solver) in solvers() {
        let mut prog = MathematicalProgram::new();
        let x = prog.new_continuous_variables(1, "x");
        let c = prog
            .add_constraint(AutoDiff::new(Never), 0.0, 0.0, &x)
            .unwrap();
        prog.set_description(&c, "x^2 + 1 = 0").unwrap();
        prog.set_initial_guess(&x, &[0.7]).unwrap();
        let r = solver.solve(&prog).unwrap();
        assert!(!r.is_success(), "{name}: {:?}", r.solution_result());
        assert!(r.x()[0].is_finite(), "{name}");
        assert!(
            r.infeasible_constraints(1e-6)
                .iter()
                .any(|n| n == "x^2 + 1 = 0"),
            "{name}: {:?}",
            r.infeasible_constraints(1e-6)
        );
        let why = r.failure_reason().unwrap_or_default();
        assert!(why.contains("x^2 + 1 = 0"), "{name}: {why}");
    }
}
