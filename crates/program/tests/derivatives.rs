//! Derivatives against finite differences, and sparsity patterns against
//! dense evaluation: per evaluator (automatic and hand-written) and for the
//! assembled global Jacobian and Hessian of the Lagrangian.

mod conformance;

use mott_program::assembly::Assembly;
use mott_program::derivative_check::{check_derivatives, dense_jacobian};
use mott_program::*;
use nalgebra::DMatrix;

/// A function with every kind of operation the crate's users write.
struct Mixed;
impl DifferentiableFunction for Mixed {
    fn num_inputs(&self) -> usize {
        3
    }
    fn num_outputs(&self) -> usize {
        3
    }
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
        y[0] = x[0].sin() * x[1].exp() + x[2].powi(3) / (x[0] * x[0] + 1.0);
        y[1] = (x[0] * x[1] + 2.0).ln() - x[2].sqrt() * x[1].cos();
        y[2] = x[0].atan2(x[1]) + (x[2] * 0.5).tanh();
    }
}

fn points() -> Vec<Vec<f64>> {
    vec![
        vec![0.3, 1.1, 0.7],
        vec![-1.2, 0.4, 2.5],
        vec![2.0, -0.3, 0.1],
    ]
}

#[test]
fn autodiff_matches_finite_differences() {
    let f = AutoDiff::new(Mixed);
    for x in points() {
        let r = check_derivatives(&f, &x, &[0.7, -1.3, 2.1]).unwrap();
        assert!(r.passes(1e-6), "at {x:?}: {r:?}");
    }
    let hs = AutoDiff::new(conformance::Hs100Cons);
    let x = [2.3, 1.9, -0.5, 4.4, -0.6, 1.0, 1.6];
    let r = check_derivatives(&hs, &x, &[1.0, -2.0, 0.5, 3.0]).unwrap();
    assert!(r.passes(1e-6), "{r:?}");
}

#[test]
fn handwritten_matches_finite_differences_and_autodiff() {
    let hand = conformance::Hs071Handwritten;
    let auto = AutoDiff::new(conformance::Hs071Cons);
    for x in [[1.0, 4.7, 3.8, 1.4], [2.0, 1.5, 3.0, 4.5]] {
        let r = check_derivatives(&hand, &x, &[0.8, -0.4]).unwrap();
        assert!(r.passes(1e-6), "{r:?}");
        let diff = dense_jacobian(&hand, &x).unwrap() - dense_jacobian(&auto, &x).unwrap();
        assert!(diff.amax() < 1e-12);
    }
}

/// The check itself must catch a wrong derivative and a pattern that
/// leaves out a nonzero.
#[test]
fn check_detects_wrong_derivatives_and_missing_pattern_entries() {
    struct Wrong;
    impl Evaluator for Wrong {
        fn num_inputs(&self) -> usize {
            2
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
            y[0] = x[0] * x[1];
            Ok(())
        }
        fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            v[0] = x[1];
            v[1] = 2.0 * x[0]; // wrong: should be x[0]
            Ok(())
        }
    }
    let r = check_derivatives(&Wrong, &[1.0, 2.0], &[1.0]).unwrap();
    assert!(!r.passes(1e-6));
    assert_eq!(r.worst_jacobian_entry, (0, 1));

    // The Jacobian pattern of Mixed without the (1, 2) entry.
    let mut pattern = dense_pattern(3, 3);
    pattern.retain(|&e| e != (1, 2));
    let f = AutoDiff::with_jacobian_sparsity(Mixed, pattern);
    let r = check_derivatives(&f, &points()[0], &[1.0, 1.0, 1.0]).unwrap();
    assert!(!r.passes(1e-6));
    assert_eq!(r.worst_jacobian_entry, (1, 2));
}

/// A declared sparse pattern gives the same derivatives as the dense one.
#[test]
fn declared_sparsity_matches_dense() {
    struct Chain;
    impl DifferentiableFunction for Chain {
        fn num_inputs(&self) -> usize {
            5
        }
        fn num_outputs(&self) -> usize {
            4
        }
        fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
            for k in 0..4 {
                y[k] = x[k] * x[k + 1] + x[k + 1].sin();
            }
        }
    }
    let pattern: Vec<_> = (0..4).flat_map(|k| [(k, k), (k, k + 1)]).collect();
    let sparse = AutoDiff::with_jacobian_sparsity(Chain, pattern);
    let dense = AutoDiff::new(Chain);
    let x = [0.3, -0.2, 1.5, 0.9, -1.1];
    let diff = dense_jacobian(&sparse, &x).unwrap() - dense_jacobian(&dense, &x).unwrap();
    assert_eq!(diff.amax(), 0.0);
    assert!(sparse.hessian_sparsity().unwrap().len() < dense.hessian_sparsity().unwrap().len());
    let r = check_derivatives(&sparse, &x, &[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert!(r.passes(1e-6), "{r:?}");
}

/// A program whose bindings overlap, repeat variables and mix structural
/// and generic terms. The assembled global Jacobian and Hessian of the
/// Lagrangian must equal finite differences of the assembled functions.
fn tangled_program() -> MathematicalProgram {
    struct Sq;
    impl DifferentiableFunction for Sq {
        fn num_inputs(&self) -> usize {
            2
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
            y[0] = x[0] * x[1] + x[0].sin();
        }
    }
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    // Costs: quadratic with off-diagonal terms, generic on a repeated var.
    let q =
        SparseMatrix::from_triplets(3, 3, &[(0, 0, 2.0), (0, 2, 1.0), (2, 1, -0.5), (1, 1, 3.0)])
            .unwrap();
    prog.add_quadratic_cost(
        &q,
        &[1.0, 0.0, -1.0],
        0.5,
        &Variables::new(vec![x[3], x[0], x[2]]),
    )
    .unwrap();
    prog.add_cost(AutoDiff::new(Sq), &Variables::new(vec![x[1], x[1]]))
        .unwrap();
    prog.add_linear_cost(&[2.0, -1.0], 0.0, &x.segment(1, 2))
        .unwrap();
    // Constraints: generic on overlapping and repeated variables, linear.
    prog.add_constraint(
        AutoDiff::new(Mixed),
        -10.0,
        10.0,
        &Variables::new(vec![x[2], x[0], x[2]]),
    )
    .unwrap();
    prog.add_constraint(
        conformance::Hs071Handwritten,
        -100.0,
        100.0,
        &Variables::new(vec![x[3], x[1], x[0], x[3]]),
    )
    .unwrap();
    let a = SparseMatrix::from_triplets(2, 3, &[(0, 0, 1.0), (0, 2, 2.0), (1, 1, -1.0)]).unwrap();
    prog.add_linear_constraint(&a, -5.0, 5.0, &Variables::new(vec![x[1], x[3], x[1]]))
        .unwrap();
    prog.add_bounding_box_constraint(-3.0, 3.0, &x).unwrap();
    prog
}

#[test]
fn assembled_jacobian_and_hessian_match_finite_differences() {
    let prog = tangled_program();
    let mut asm = Assembly::new(&prog);
    let (n, m) = (asm.n, asm.m);
    let x = [0.4, 1.3, 0.8, -0.6];
    let lambda: Vec<f64> = (0..m).map(|k| 0.3 * k as f64 - 0.7).collect();
    let sigma = 1.7;

    // Patterns are sorted and free of duplicates; the Hessian is lower.
    let jac: Vec<_> = asm.jac_rows.iter().zip(&asm.jac_cols).collect();
    assert!(jac.windows(2).all(|w| w[0] < w[1]));
    assert!(
        asm.hess_rows
            .iter()
            .zip(&asm.hess_cols)
            .all(|(r, c)| r >= c)
    );

    let mut values = vec![0.0; asm.jac_nnz()];
    asm.jacobian_values(&x, &mut values).unwrap();
    let mut j = DMatrix::<f64>::zeros(m, n);
    for (k, &v) in values.iter().enumerate() {
        j[(asm.jac_rows[k], asm.jac_cols[k])] += v;
    }
    let mut grad = vec![0.0; n];
    asm.gradient(&x, &mut grad).unwrap();

    let h = 1e-6;
    let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
    for c in 0..n {
        let (mut xp, mut xm) = (x, x);
        xp[c] += h;
        xm[c] -= h;
        asm.constraints(&xp, &mut gp).unwrap();
        asm.constraints(&xm, &mut gm).unwrap();
        for r in 0..m {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            assert!(
                (j[(r, c)] - fd).abs() < 1e-6 * fd.abs().max(1.0),
                "J[{r},{c}] = {} vs {fd}",
                j[(r, c)]
            );
        }
        let fd = (asm.objective(&xp).unwrap() - asm.objective(&xm).unwrap()) / (2.0 * h);
        assert!(
            (grad[c] - fd).abs() < 1e-6 * fd.abs().max(1.0),
            "grad[{c}] = {} vs {fd}",
            grad[c]
        );
    }

    // Hessian of the Lagrangian against differences of its gradient.
    let mut hv = vec![0.0; asm.hess_nnz()];
    asm.hessian_values(&x, sigma, &lambda, &mut hv).unwrap();
    let mut hd = DMatrix::<f64>::zeros(n, n);
    for (k, &v) in hv.iter().enumerate() {
        let (r, c) = (asm.hess_rows[k], asm.hess_cols[k]);
        hd[(r, c)] += v;
        if r != c {
            hd[(c, r)] += v;
        }
    }
    let mut lag_grad = |xx: &[f64]| -> Vec<f64> {
        let mut g = vec![0.0; n];
        asm.gradient(xx, &mut g).unwrap();
        let mut v = vec![0.0; asm.jac_nnz()];
        asm.jacobian_values(xx, &mut v).unwrap();
        let mut out: Vec<f64> = g.iter().map(|gi| sigma * gi).collect();
        for (k, &vk) in v.iter().enumerate() {
            out[asm.jac_cols[k]] += lambda[asm.jac_rows[k]] * vk;
        }
        out
    };
    let h = 1e-5;
    for c in 0..n {
        let (mut xp, mut xm) = (x, x);
        xp[c] += h;
        xm[c] -= h;
        let (a, b) = (lag_grad(&xp), lag_grad(&xm));
        for r in 0..n {
            let fd = (a[r] - b[r]) / (2.0 * h);
            assert!(
                (hd[(r, c)] - fd).abs() < 1e-5 * fd.abs().max(1.0),
                "H[{r},{c}] = {} vs {fd}",
                hd[(r, c)]
            );
        }
    }
}
