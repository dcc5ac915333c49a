//! Hessian convexification (`Evaluator::hessian_convexification`) in the
//! interior-point backend: used only where the exact Hessian gives the KKT
//! matrix the wrong inertia, never without the setting, and the same
//! optimum either way.
//!
//! The problem: `min (x - 0.2)^2 + (y - 0.1)^2` outside the unit disk,
//! `c(x, y) = x^2 + y^2 >= 1`, from a start inside it. The constraint is
//! convex, so its curvature enters the Lagrangian's Hessian
//! `2 I - 2 lambda I` with the wrong sign: wherever the multiplier exceeds
//! 1, the Hessian is indefinite. The optimum is the point of the circle
//! nearest `(0.2, 0.1)`, `(2, 1) / sqrt(5)`, with multiplier
//! `1 - |(0.2, 0.1)| < 1`.

use mott_program::{
    EvalError, Evaluator, InteriorPointSettings, InteriorPointSolver, MathematicalProgram,
    OptionValue, SolutionResult, SolveError, Solver,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `c(x, y) = x^2 + y^2`, counting the calls of its convexification.
struct Disk {
    convexifications: AtomicUsize,
}

impl Evaluator for Disk {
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
        y[0] = x[0] * x[0] + x[1] * x[1];
        Ok(())
    }
    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values[0] = 2.0 * x[0];
        values[1] = 2.0 * x[1];
        Ok(())
    }
    fn hessian(&self, _x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values.fill(2.0 * lambda[0]);
        Ok(())
    }
    fn has_hessian_convexification(&self) -> bool {
        true
    }
    /// The negative part of `2 lambda I`.
    fn hessian_convexification(
        &self,
        _x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.convexifications.fetch_add(1, Ordering::Relaxed);
        values.fill((-2.0 * lambda[0]).max(0.0));
        Ok(())
    }
}

fn solve(convexify: bool) -> (Vec<f64>, usize, usize) {
    let disk = Arc::new(Disk {
        convexifications: AtomicUsize::new(0),
    });
    let mut prog = MathematicalProgram::new();
    let v = prog.new_continuous_variables(2, "v");
    let q = mott_program::SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
    prog.add_quadratic_cost(&q, &[-0.4, -0.2], 0.05, &v)
        .unwrap();
    prog.add_constraint_shared(disk.clone(), 1.0, f64::INFINITY, &v)
        .unwrap();
    prog.set_initial_guess(&v, &[0.25, 0.1]).unwrap();
    let r = InteriorPointSolver::new()
        .with_settings(InteriorPointSettings {
            convexify,
            ..Default::default()
        })
        .solve(&prog)
        .unwrap();
    assert_eq!(r.solution_result(), SolutionResult::SolutionFound);
    (
        r.get_solution(&v).as_slice().to_vec(),
        r.details().iterations,
        disk.convexifications.load(Ordering::Relaxed),
    )
}

#[test]
fn used_where_the_inertia_is_wrong_with_the_same_optimum() {
    let (on, it_on, calls_on) = solve(true);
    let (off, it_off, calls_off) = solve(false);
    let s = 5f64.sqrt();
    for v in [&on, &off] {
        assert!((v[0] - 2.0 / s).abs() < 1e-6, "x = {}", v[0]);
        assert!((v[1] - 1.0 / s).abs() < 1e-6, "y = {}", v[1]);
    }
    // From the start inside the disk the multiplier passes 1 on the way
    // and the exact Hessian is indefinite there: those iterations ask for
    // the term, at most once each (the exact Hessian first, or the term
    // carried over from the iteration before).
    assert!(calls_on > 0, "never convexified ({it_on} iterations)");
    assert!(calls_on <= it_on, "{calls_on} calls in {it_on} iterations");
    assert_eq!(
        calls_off, 0,
        "convexified with the setting off ({it_off} iterations)"
    );
}

#[test]
fn the_setting_is_validated_by_name() {
    let mut s = InteriorPointSettings::default();
    assert!(s.convexify, "on by default: only evaluators that offer it");
    s.set_option("convexify", &OptionValue::Str("no".into()))
        .unwrap();
    assert!(!s.convexify);
    let err = s
        .set_option("convexify", &OptionValue::Str("maybe".into()))
        .unwrap_err();
    assert!(
        matches!(&err, SolveError::InvalidOption { name, .. } if name == "convexify"),
        "{err}"
    );
}
