//! Evaluation on two threads (`assembly`, "Evaluation on two threads"):
//! the assembled values, the reported failure and a whole interior-point
//! solve are bitwise those of the sequential evaluation (the solve also
//! factorizes some inertia-correction trials two at a time when the
//! second thread is awake).

use mott_program::assembly::{Assembly, EvalFailureKind, EvalStage};
use mott_program::*;
use std::time::Duration;

/// Inputs of each binding of [`program`].
const WINDOW: usize = 16;

/// A smooth function of a window of 16 variables with a dense Jacobian and
/// Hessian.
struct Window {
    scale: f64,
}

impl DifferentiableFunction for Window {
    fn num_inputs(&self) -> usize {
        WINDOW
    }
    fn num_outputs(&self) -> usize {
        2
    }
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
        let mut a = x[0] * 0.0;
        let mut b = x[0] * 0.0;
        for i in 0..WINDOW {
            let j = (i + 1) % WINDOW;
            a += x[i].sin() * x[j] * self.scale;
            b += x[i] * x[i] / (x[j] * x[j] + 1.0);
        }
        y[0] = a;
        y[1] = b;
    }
}

/// [`Window`], failing where its first input exceeds the threshold, if
/// any: with an error, or (`panics`) with a panic.
struct Failing(AutoDiff<Window>, Option<f64>, bool);

impl Evaluator for Failing {
    fn num_inputs(&self) -> usize {
        self.0.num_inputs()
    }
    fn num_outputs(&self) -> usize {
        self.0.num_outputs()
    }
    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        self.0.jacobian_sparsity()
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        self.0.hessian_sparsity()
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        match self.1 {
            Some(t) if x[0] > t && self.2 => panic!("x[0] is past the threshold"),
            Some(t) if x[0] > t => Err(EvalError::new("x[0] is past the threshold")),
            _ => self.0.eval(x, y),
        }
    }
    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.0.jacobian(x, values)
    }
    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.0.hessian(x, lambda, values)
    }
}

/// 160 overlapping windows over 200 variables (so that bindings share
/// Hessian slots and the order of the sums matters), a quadratic cost and
/// bounds; `failing` lists the bindings that fail where their first input
/// exceeds 0.5 (with a panic when `panics`). `parallel` is the program's
/// switch.
fn program_failing(parallel: bool, failing: &[usize], panics: bool) -> MathematicalProgram {
    let mut prog = MathematicalProgram::new();
    let n = 200;
    let x = prog.new_continuous_variables(n, "x");
    for k in 0..160 {
        let vars = Variables::new((0..WINDOW).map(|i| x[(3 * k + 7 * i) % n]).collect());
        let f = Window {
            scale: 1.0 + 0.01 * k as f64,
        };
        let fail = failing.contains(&k).then_some(0.5);
        let b = prog
            .add_constraint(Failing(AutoDiff::new(f), fail, panics), -50.0, 50.0, &vars)
            .unwrap();
        prog.set_description(&b, format!("window {k}")).unwrap();
    }
    // sum (x_i - t_i)^2 / 2, up to a constant.
    let q = SparseMatrix::from_triplets(n, n, &(0..n).map(|i| (i, i, 1.0)).collect::<Vec<_>>())
        .unwrap();
    let b: Vec<f64> = (0..n).map(|i| -(i as f64 * 0.37).sin()).collect();
    prog.add_quadratic_cost(&q, &b, 0.0, &x).unwrap();
    prog.add_bounding_box_constraint(-2.0, 2.0, &x).unwrap();
    prog.set_parallel_evaluation(parallel);
    prog
}

fn program(parallel: bool, failing: &[usize]) -> MathematicalProgram {
    program_failing(parallel, failing, false)
}

fn point(n: usize) -> Vec<f64> {
    (0..n).map(|i| 0.3 * (i as f64 * 1.7).cos()).collect()
}

/// Whether the evaluations may use two threads here: two cores or more,
/// unless `RAYON_NUM_THREADS` (0: one per core) says otherwise.
fn pool_has_two_threads() -> bool {
    match std::env::var("RAYON_NUM_THREADS").map(|v| v.trim().parse::<usize>()) {
        Ok(Ok(t)) if t > 0 => t >= 2,
        _ => std::thread::available_parallelism().is_ok_and(|p| p.get() >= 2),
    }
}

#[test]
fn two_threads_give_the_sequential_values_bitwise() {
    // Every evaluation split (threshold zero) against none.
    let (par, seq) = (program(true, &[]), program(false, &[]));
    let mut a = Assembly::new(&par).with_parallel_threshold(Duration::ZERO);
    let mut b = Assembly::new(&seq).with_parallel_threshold(Duration::ZERO);
    assert!(a.jac_nnz() + a.hess_nnz() > 0);
    assert!(!b.evaluates_on_two_threads());
    assert_eq!(a.evaluates_on_two_threads(), pool_has_two_threads());
    let x = point(a.n);
    let lambda: Vec<f64> = (0..a.m).map(|k| 0.1 * k as f64 - 3.0).collect();
    for _ in 0..3 {
        let (mut ga, mut gb) = (vec![0.0; a.m], vec![0.0; b.m]);
        a.constraints(&x, &mut ga).unwrap();
        b.constraints(&x, &mut gb).unwrap();
        assert_eq!(ga, gb);
        let (mut ja, mut jb) = (vec![0.0; a.jac_nnz()], vec![0.0; b.jac_nnz()]);
        a.jacobian_values(&x, &mut ja).unwrap();
        b.jacobian_values(&x, &mut jb).unwrap();
        assert_eq!(ja, jb);
        let (mut ha, mut hb) = (vec![0.0; a.hess_nnz()], vec![0.0; b.hess_nnz()]);
        a.hessian_values(&x, 0.7, &lambda, &mut ha).unwrap();
        b.hessian_values(&x, 0.7, &lambda, &mut hb).unwrap();
        assert_eq!(ha, hb);
        // Some multipliers zero: those bindings are skipped, in both.
        let mut sparse = lambda.clone();
        sparse.iter_mut().step_by(3).for_each(|l| *l = 0.0);
        a.hessian_values(&x, 0.7, &sparse, &mut ha).unwrap();
        b.hessian_values(&x, 0.7, &sparse, &mut hb).unwrap();
        assert_eq!(ha, hb);
    }
}

#[test]
fn the_first_failing_binding_is_reported_as_sequentially() {
    // Failing bindings in different chunks: the first one, in binding
    // order, is named.
    for parallel in [true, false] {
        let prog = program(parallel, &[150, 12, 90]);
        let mut asm = Assembly::new(&prog).with_parallel_threshold(Duration::ZERO);
        let x = vec![0.9; asm.n];
        let mut g = vec![0.0; asm.m];
        let err = asm.constraints(&x, &mut g).unwrap_err();
        assert_eq!(err.binding, "window 12", "parallel: {parallel}");
        assert_eq!(err.stage, EvalStage::ConstraintValue);
        // Where nothing fails, the same assembly evaluates again.
        asm.constraints(&vec![0.1; asm.n], &mut g).unwrap();
    }
}

#[test]
fn a_panic_in_a_shared_evaluation_is_caught_and_named() {
    // Window 150 is in the last chunk, which either thread may take.
    let prog = program_failing(true, &[150], true);
    let mut asm = Assembly::new(&prog).with_parallel_threshold(Duration::ZERO);
    let x = vec![0.9; asm.n];
    let mut g = vec![0.0; asm.m];
    let err = asm.constraints(&x, &mut g).unwrap_err();
    assert_eq!(err.binding, "window 150");
    assert!(
        matches!(&err.kind, EvalFailureKind::Panic(m) if m.contains("past the threshold")),
        "{err}"
    );
}

#[test]
fn an_interior_point_solve_has_the_sequential_iterates() {
    let mut results = Vec::new();
    for parallel in [true, false] {
        let mut prog = program(parallel, &[]);
        let all = prog.decision_variables();
        prog.set_initial_guess(&all, &point(all.len())).unwrap();
        let r = InteriorPointSolver::new().solve(&prog).unwrap();
        assert!(r.is_success(), "{:?}", r.solution_result());
        results.push((r.x().to_vec(), r.details().iterations, r.optimal_cost()));
    }
    assert_eq!(results[0], results[1]);
}

#[test]
fn a_single_binding_is_evaluated_sequentially() {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(WINDOW, "x");
    prog.add_constraint(AutoDiff::new(Window { scale: 1.0 }), -1.0, 1.0, &x)
        .unwrap();
    assert!(!Assembly::new(&prog).evaluates_on_two_threads());
}
