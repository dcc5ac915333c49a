//! `solve`, the counterpart of Drake's `Solve(prog)`: the backend
//! `choose_best_solver` picks, on every problem of the conformance suite
//! and on one without second derivatives.

mod conformance;

use mott_program::{
    AutoDiff, EvalError, Evaluator, MathematicalProgram, OptionValue, SolutionResult, SolverId,
    choose_best_solver, solve,
};

#[test]
fn every_conformance_problem_is_solved_by_the_interior_point_backend() {
    for p in conformance::all() {
        assert_eq!(
            choose_best_solver(&p.prog),
            SolverId::InteriorPoint,
            "{}",
            p.name
        );
        let r = solve(&p.prog).unwrap();
        assert_eq!(r.solver_id(), SolverId::InteriorPoint, "{}", p.name);
        assert!(r.details().exact_hessian, "{}", p.name);
        conformance::check(&p, &r, 1e-6, 1e-7);
    }
}

/// HS071's constraints with their first derivatives only.
struct FirstOrder;

impl Evaluator for FirstOrder {
    fn num_inputs(&self) -> usize {
        4
    }
    fn num_outputs(&self) -> usize {
        2
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        conformance::Hs071Handwritten.eval(x, y)
    }
    fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        conformance::Hs071Handwritten.jacobian(x, v)
    }
}

#[test]
fn a_program_without_second_derivatives_goes_to_ipopt_with_a_quasi_newton_hessian() {
    let mut p = conformance::hs071();
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    prog.add_cost(AutoDiff::new(conformance::Hs071Cost), &x)
        .unwrap();
    let inf = f64::INFINITY;
    prog.add_constraint(FirstOrder, [25.0, 40.0], [inf, 40.0], &x)
        .unwrap();
    prog.add_bounding_box_constraint(1.0, 5.0, &x).unwrap();
    prog.set_initial_guess(&x, &[1.0, 5.0, 5.0, 1.0]).unwrap();
    p.prog = prog;
    p.x = x;
    assert_eq!(choose_best_solver(&p.prog), SolverId::Ipopt);
    let r = solve(&p.prog).unwrap();
    assert_eq!(r.solver_id(), SolverId::Ipopt);
    assert!(!r.details().exact_hessian);
    conformance::check(&p, &r, 1e-5, 1e-6);
}

#[test]
fn the_programs_options_for_the_chosen_backend_apply() {
    let mut p = conformance::hs071();
    p.prog
        .set_solver_option(SolverId::InteriorPoint, "max_iter", OptionValue::Int(2));
    let r = solve(&p.prog).unwrap();
    assert_eq!(r.solution_result(), SolutionResult::IterationLimit);
    assert_eq!(r.details().iterations, 2);
}
