//! Auxiliary unknowns (`Evaluator::solve_auxiliary`) in the interior-point
//! backend: the same optimum with and without them, the equations held at
//! every iterate, the adjoint multipliers, and a failing solve treated as
//! a failed evaluation.
//!
//! The problem: `min (x - 3)^2 + 10 (z - 0.5)^2` subject to
//! `F(x, z) = z^3 + z - x = 0` and `x <= 1.5`, where `z` is `F`'s auxiliary
//! unknown (`F` is increasing in `z`, so `z(x)` is unique). Without the
//! bound the optimum is near `x = 1.79`; with it the bound is active:
//! `x = 1.5`, `z^3 + z = 1.5`.

use mott_program::{
    EvalError, EvalStage, Evaluator, InteriorPointSettings, InteriorPointSolver,
    MathematicalProgram, MathematicalProgramResult, SparseMatrix,
};

/// `F(x, z) = z^3 + z - x`; inputs `[x, z]`. With `fail_above`, solving
/// `z` fails for `x` above it.
struct Cubic {
    fail_above: f64,
}

impl Evaluator for Cubic {
    fn num_inputs(&self) -> usize {
        2
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(1, 1)])
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = x[1].powi(3) + x[1] - x[0];
        Ok(())
    }
    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values[0] = -1.0;
        values[1] = 3.0 * x[1] * x[1] + 1.0;
        Ok(())
    }
    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values[0] = lambda[0] * 6.0 * x[1];
        Ok(())
    }
    fn auxiliary_inputs(&self) -> Vec<usize> {
        vec![1]
    }
    fn solve_auxiliary(&self, x: &mut [f64]) -> Result<bool, EvalError> {
        if x[0] > self.fail_above {
            return Err(EvalError::new("no z above the limit"));
        }
        let mut z = x[1];
        for _ in 0..50 {
            let f = z.powi(3) + z - x[0];
            if f.abs() < 1e-14 {
                break;
            }
            z -= f / (3.0 * z * z + 1.0);
        }
        x[1] = z;
        Ok(true)
    }
    fn auxiliary_multipliers(
        &self,
        x: &[f64],
        r: &[f64],
        y: &mut [f64],
    ) -> Result<bool, EvalError> {
        y[0] = -r[0] / (3.0 * x[1] * x[1] + 1.0);
        Ok(true)
    }
}

struct Problem {
    prog: MathematicalProgram,
    x: mott_program::Variables,
    f: mott_program::Binding,
}

fn problem(fail_above: f64) -> Problem {
    let mut prog = MathematicalProgram::new();
    let v = prog.new_continuous_variables(2, "v");
    let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 20.0)]).unwrap();
    prog.add_quadratic_cost(&q, &[-6.0, -10.0], 11.5, &v)
        .unwrap();
    let f = prog
        .add_constraint(Cubic { fail_above }, 0.0, 0.0, &v)
        .unwrap();
    prog.add_bounding_box_constraint(f64::NEG_INFINITY, 1.5, &v.slice(0..1))
        .unwrap();
    // A consistent start: F(0, 0) = 0.
    prog.set_initial_guess(&v, &[0.0, 0.0]).unwrap();
    Problem { prog, x: v, f }
}

fn solve(
    prog: &MathematicalProgram,
    auxiliary: bool,
    log: &mut Vec<f64>,
) -> MathematicalProgramResult {
    let solver = InteriorPointSolver::new().with_settings(InteriorPointSettings {
        solve_auxiliary: auxiliary,
        ..Default::default()
    });
    solver
        .solve_with_callback(prog, &mut |info: &mott_program::IterationInfo| {
            log.push(info.primal_infeasibility);
            true
        })
        .unwrap()
}

/// The exact optimum: `x = 1.5`, `z^3 + z = 1.5`.
fn z_star() -> f64 {
    let mut z: f64 = 1.0;
    for _ in 0..60 {
        z -= (z.powi(3) + z - 1.5) / (3.0 * z * z + 1.0);
    }
    z
}

#[test]
fn same_optimum_and_multipliers_with_and_without() {
    let p = problem(f64::INFINITY);
    let (mut log_on, mut log_off) = (Vec::new(), Vec::new());
    let on = solve(&p.prog, true, &mut log_on);
    let off = solve(&p.prog, false, &mut log_off);
    assert!(on.is_success() && off.is_success());
    for r in [&on, &off] {
        let v = r.get_solution(&p.x);
        assert!((v[0] - 1.5).abs() < 1e-6, "x = {}", v[0]);
        assert!((v[1] - z_star()).abs() < 1e-6, "z = {}", v[1]);
    }
    // The multiplier of F: stationarity in z, 20 (z - 0.5) + y F_z = 0.
    let z = z_star();
    let y = -20.0 * (z - 0.5) / (3.0 * z * z + 1.0);
    for r in [&on, &off] {
        let d = r.get_dual_solution(&p.f).unwrap()[0];
        assert!((d - y).abs() < 1e-5, "dual {d} against {y}");
    }
    // With the auxiliary unknown solved, F holds at every iterate.
    assert!(log_on.iter().all(|&v| v < 1e-12), "{log_on:?}");
    // Without, the linear steps leave it violated on the way.
    assert!(log_off.iter().any(|&v| v > 1e-3), "{log_off:?}");
}

#[test]
fn evaluator_without_auxiliary_unknowns_is_unchanged() {
    // Without auxiliary unknowns the setting must not change a single
    // iterate.
    let mut prog = MathematicalProgram::new();
    let v = prog.new_continuous_variables(2, "v");
    let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
    prog.add_quadratic_cost(&q, &[-2.0, 0.0], 0.0, &v).unwrap();
    let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
    prog.add_linear_constraint(&a, 2.0, f64::INFINITY, &v)
        .unwrap();
    let (mut a_log, mut b_log) = (Vec::new(), Vec::new());
    let a = solve(&prog, true, &mut a_log);
    let b = solve(&prog, false, &mut b_log);
    assert_eq!(a.x(), b.x());
    assert_eq!(a_log, b_log);
}

#[test]
fn failed_solve_shortens_the_step() {
    // Solving z fails for x > 1: the line search must stay below, so the
    // solve ends at x <= 1 (the bound of the failing region acts as a
    // barrier), and the failures are reported with the binding's stage.
    let p = problem(1.0);
    let r = solve(&p.prog, true, &mut Vec::new());
    let v = r.get_solution(&p.x);
    assert!(v[0] <= 1.0 + 1e-12, "x = {}", v[0]);
    let d = r.details();
    assert!(d.evaluation_failure_count > 0);
    assert!(
        d.evaluation_failures
            .iter()
            .all(|f| f.stage == EvalStage::AuxiliarySolve),
        "{:?}",
        d.evaluation_failures
    );
}
