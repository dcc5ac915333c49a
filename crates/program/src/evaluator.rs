//! The two ways to state a generic (nonlinear) cost or constraint.
//!
//! 1. **Written once, differentiated by the crate.** Implement
//!    [`DifferentiableFunction`]: one `eval` generic over the scalar type
//!    [`Scalar`]. Wrapped in [`AutoDiff`], it is evaluated with `f64` for
//!    values, with forward-mode dual numbers ([`num_dual::Dual64`], one pass
//!    per input) for the Jacobian, and with hyper-dual numbers
//!    ([`num_dual::HyperDual64`], one pass per lower-triangle entry) for the
//!    Hessian of `lambda^T f`. Derivatives are exact to rounding; the cost
//!    grows with the square of the number of inputs, which suits the small
//!    bindings of most problems.
//! 2. **Hand-written.** Implement [`Evaluator`]: the value, the Jacobian
//!    values in the order of a declared sparsity pattern, and optionally the
//!    Hessian of `lambda^T f` (lower triangle, declared pattern). Use it when
//!    the structure is known and speed matters.
//!
//! Both see only the binding's own variables, in the order they were bound.
//!
//! ```
//! use mott_program::{AutoDiff, DifferentiableFunction, Evaluator, Scalar};
//!
//! /// f(x) = [x0 * x1, sin(x1)]
//! struct F;
//! impl DifferentiableFunction for F {
//!     fn num_inputs(&self) -> usize { 2 }
//!     fn num_outputs(&self) -> usize { 2 }
//!     fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
//!         y[0] = x[0] * x[1];
//!         y[1] = x[1].sin();
//!     }
//! }
//! let f = AutoDiff::new(F);
//! let mut jac = vec![0.0; 4]; // dense pattern, row-major
//! f.jacobian(&[2.0, 0.0], &mut jac).unwrap();
//! assert_eq!(jac, vec![0.0, 2.0, 0.0, 1.0]);
//! ```

use nalgebra::RealField;
use num_dual::{Dual64, HyperDual64};
use std::cell::RefCell;
use std::fmt;
use std::ops::{Add, Div, Mul, Sub};

/// The scalar types a [`DifferentiableFunction`] is evaluated with: `f64`
/// and the dual numbers of `num-dual`. Everything of nalgebra's
/// [`RealField`] is available (`sin`, `sqrt`, matrices of `T`, ...), plus
/// arithmetic with plain `f64` constants and `T::from(c)`.
pub trait Scalar:
    RealField
    + Copy
    + From<f64>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
}

impl<T> Scalar for T where
    T: RealField
        + Copy
        + From<f64>
        + Add<f64, Output = T>
        + Sub<f64, Output = T>
        + Mul<f64, Output = T>
        + Div<f64, Output = T>
{
}

/// An evaluation that could not be done (for example outside the
/// function's domain). The solver treats it like a non-finite value: it
/// shortens the step.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalError {
    message: String,
}

impl EvalError {
    /// An error with a message for the user.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for EvalError {}

/// A dense row-major pattern of `rows x cols`.
pub fn dense_pattern(rows: usize, cols: usize) -> Vec<(usize, usize)> {
    (0..rows)
        .flat_map(|r| (0..cols).map(move |c| (r, c)))
        .collect()
}

/// The dense lower triangle (row >= col) of an `n x n` matrix.
pub fn lower_triangle_pattern(n: usize) -> Vec<(usize, usize)> {
    (0..n).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
}

/// A vector function `f: R^n -> R^m` with hand-written derivatives.
///
/// Indices are local: input `i` is the `i`-th variable of the binding,
/// output `k` the `k`-th row. The Jacobian is written as the values of the
/// entries of [`Evaluator::jacobian_sparsity`], in that order; the Hessian
/// of `sum_k lambda_k f_k` as the values of
/// [`Evaluator::hessian_sparsity`] (lower triangle, `row >= col`).
/// Patterns are read once, before the solve; they must not contain
/// duplicates.
///
/// Implementations must be `Send + Sync` (a program may be solved on
/// several threads). A caching evaluator needs interior mutability.
pub trait Evaluator: Send + Sync {
    /// Number of inputs `n`.
    fn num_inputs(&self) -> usize;
    /// Number of outputs `m`.
    fn num_outputs(&self) -> usize;
    /// The structural nonzeros of the `m x n` Jacobian. Default: dense,
    /// row-major.
    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        dense_pattern(self.num_outputs(), self.num_inputs())
    }
    /// The structural nonzeros of the lower triangle of the Hessian of
    /// `lambda^T f`, or `None` when the evaluator has no second derivatives
    /// (the solver then uses a quasi-Newton Hessian). Default: `None`.
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        None
    }
    /// Writes `f(x)` into `y` (`y.len() == m`).
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError>;
    /// Writes the Jacobian values at `x`, in the order of
    /// [`Evaluator::jacobian_sparsity`].
    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError>;
    /// Writes the Hessian of `lambda^T f` at `x`, in the order of
    /// [`Evaluator::hessian_sparsity`]. Only called when that is `Some`.
    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let _ = (x, lambda, values);
        Err(EvalError::new("this evaluator has no Hessian"))
    }
    /// Whether the evaluator offers a Hessian convexification
    /// ([`Evaluator::hessian_convexification`]). Default: `false`.
    fn has_hessian_convexification(&self) -> bool {
        false
    }
    /// Writes a positive semidefinite term `C` that removes the negative
    /// curvature this evaluator can find in the Hessian of `lambda^T f` at
    /// `x`, in the order of [`Evaluator::hessian_sparsity`] (zeros where it
    /// has none). Only called when [`Evaluator::has_hessian_convexification`]
    /// is `true`, usually right after [`Evaluator::hessian`] at the same
    /// `x` and `lambda`. Default: `C = 0`.
    ///
    /// For equations `F(q, z) = 0` that determine some inputs `z` (for
    /// example the auxiliary unknowns of [`Evaluator::solve_auxiliary`]),
    /// the curvature that matters is that of the reduced Hessian
    /// `R = Z^T H Z`, `Z = [I; -J_z^-1 J_q]`, over `q`: with
    /// `R = V diag(d) V^T`, the term `V diag(max(-d, 0)) V^T` on the
    /// `q`-`q` block makes `R + C` positive semidefinite and leaves `R`'s
    /// other directions as they were. The interior-point method adds the
    /// constraints' terms on an iteration whose exact Hessian gives the KKT
    /// matrix the wrong inertia, before it adds `delta_w I` to the whole
    /// Hessian ([`crate::InteriorPointSettings::convexify`]).
    fn hessian_convexification(
        &self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let _ = (x, lambda);
        values.fill(0.0);
        Ok(())
    }
    /// The inputs that this evaluator's equations determine once the
    /// others are fixed (its *auxiliary unknowns*, sorted; see
    /// [`Evaluator::solve_auxiliary`]). Default: none.
    fn auxiliary_inputs(&self) -> Vec<usize> {
        Vec::new()
    }
    /// Moves the auxiliary inputs of `x` to where the equations hold for
    /// the other inputs (for example by Newton's method from their values
    /// in `x`), in place. Returns `Ok(false)` when it left `x` as it was,
    /// and an error when it could not solve (the solver then treats the
    /// point as a failed evaluation and shortens its step).
    ///
    /// An evaluator whose outputs are equations `F(q, z) = 0` that are
    /// square and non-singular in some of its inputs `z` may offer this:
    /// the interior-point method then keeps `z` on the solution of
    /// `F(q, z) = 0` at every trial point (a feasible path for these
    /// equations, or nonlinear elimination of `z`), while its Newton steps
    /// still use the full sparse Jacobian and Hessian of `F`
    /// ([`crate::InteriorPointSettings::solve_auxiliary`]). Default:
    /// nothing to solve.
    fn solve_auxiliary(&self, x: &mut [f64]) -> Result<bool, EvalError> {
        let _ = x;
        Ok(false)
    }
    /// The multipliers `y` of the outputs that make the Lagrangian
    /// stationary in the auxiliary inputs: `J_z^T y = -r`, with `J_z` the
    /// Jacobian's columns of the auxiliary inputs and `r` the gradient of
    /// the rest of the Lagrangian (the objective, the other constraints and
    /// the bound multipliers) over them, in the order of
    /// [`Evaluator::auxiliary_inputs`]. These are the adjoint multipliers
    /// of a bi-level method; the interior-point method sets them after
    /// every step (with [`Evaluator::solve_auxiliary`] on). Returns
    /// `Ok(false)` when the evaluator has none (then `y` is ignored).
    fn auxiliary_multipliers(
        &self,
        x: &[f64],
        r: &[f64],
        y: &mut [f64],
    ) -> Result<bool, EvalError> {
        let _ = (x, r, y);
        Ok(false)
    }
}

/// A vector function written once, generic over the scalar type, that the
/// crate differentiates exactly. Wrap it in [`AutoDiff`] to bind it.
pub trait DifferentiableFunction: Send + Sync {
    /// Number of inputs `n`.
    fn num_inputs(&self) -> usize;
    /// Number of outputs `m`.
    fn num_outputs(&self) -> usize;
    /// Writes `f(x)` into `y` (`x.len() == n`, `y.len() == m`).
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]);
}

thread_local! {
    static DUAL_SCRATCH: RefCell<(Vec<Dual64>, Vec<Dual64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
    static HYPER_SCRATCH: RefCell<(Vec<HyperDual64>, Vec<HyperDual64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Runs `body` with two scratch vectors of lengths `n` and `m` taken from a
/// thread-local pool: no allocation once the pool is warm. Taking them out
/// of the pool (instead of borrowing) keeps nested use correct.
fn with_scratch<D: Copy + From<f64>, R>(
    pool: &'static std::thread::LocalKey<RefCell<(Vec<D>, Vec<D>)>>,
    n: usize,
    m: usize,
    body: impl FnOnce(&mut [D], &mut [D]) -> R,
) -> R {
    let (mut a, mut b) = pool.with(|p| std::mem::take(&mut *p.borrow_mut()));
    a.clear();
    a.resize(n, D::from(0.0));
    b.clear();
    b.resize(m, D::from(0.0));
    let r = body(&mut a, &mut b);
    pool.with(|p| *p.borrow_mut() = (a, b));
    r
}

/// Exact derivatives of a [`DifferentiableFunction`] by forward-mode
/// automatic differentiation; implements [`Evaluator`].
///
/// By default the Jacobian is dense over the binding's variables. When the
/// structure is known, [`AutoDiff::with_jacobian_sparsity`] declares it: the
/// Jacobian is then computed only for the declared columns, and the Hessian
/// pattern is the union over rows of the pairs of their columns.
pub struct AutoDiff<F> {
    f: F,
    jac_pattern: Vec<(usize, usize)>,
    /// For each column of the Jacobian pattern: the column and its entries
    /// as `(position in the pattern, row)`.
    columns: Vec<(usize, Vec<(usize, usize)>)>,
    hess_pattern: Vec<(usize, usize)>,
}

/// Groups the entries of a pattern by column.
fn group_by_column(pattern: &[(usize, usize)]) -> Vec<(usize, Vec<(usize, usize)>)> {
    let mut cols: Vec<usize> = pattern.iter().map(|&(_, c)| c).collect();
    cols.sort_unstable();
    cols.dedup();
    cols.into_iter()
        .map(|c| {
            let entries = pattern
                .iter()
                .enumerate()
                .filter(|(_, e)| e.1 == c)
                .map(|(k, e)| (k, e.0))
                .collect();
            (c, entries)
        })
        .collect()
}

impl<F: DifferentiableFunction> AutoDiff<F> {
    /// Wraps `f` with dense derivatives.
    pub fn new(f: F) -> Self {
        let (m, n) = (f.num_outputs(), f.num_inputs());
        let jac_pattern = dense_pattern(m, n);
        Self {
            columns: group_by_column(&jac_pattern),
            jac_pattern,
            hess_pattern: lower_triangle_pattern(n),
            f,
        }
    }

    /// Wraps `f` with a declared Jacobian sparsity (local `(row, col)`
    /// pairs). Entries outside the pattern are taken to be zero; a wrong
    /// pattern gives wrong derivatives, which
    /// [`crate::derivative_check`] detects.
    pub fn with_jacobian_sparsity(f: F, pattern: Vec<(usize, usize)>) -> Self {
        let n = f.num_inputs();
        let mut pattern = pattern;
        pattern.sort_unstable();
        pattern.dedup();
        let mut rows_cols: Vec<Vec<usize>> = vec![Vec::new(); f.num_outputs()];
        for &(r, c) in &pattern {
            if r < rows_cols.len() {
                rows_cols[r].push(c);
            }
        }
        let mut hess: Vec<(usize, usize)> = Vec::new();
        for cs in &rows_cols {
            for &a in cs {
                for &b in cs {
                    if a >= b && a < n {
                        hess.push((a, b));
                    }
                }
            }
        }
        hess.sort_unstable();
        hess.dedup();
        Self {
            columns: group_by_column(&pattern),
            jac_pattern: pattern,
            hess_pattern: hess,
            f,
        }
    }

    /// The wrapped function.
    pub fn function(&self) -> &F {
        &self.f
    }
}

impl<F: DifferentiableFunction> Evaluator for AutoDiff<F> {
    fn num_inputs(&self) -> usize {
        self.f.num_inputs()
    }

    fn num_outputs(&self) -> usize {
        self.f.num_outputs()
    }

    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        self.jac_pattern.clone()
    }

    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.hess_pattern.clone())
    }

    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        self.f.eval(x, y);
        Ok(())
    }

    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let (n, m) = (self.f.num_inputs(), self.f.num_outputs());
        with_scratch(&DUAL_SCRATCH, n, m, |xd, yd| {
            for (xi, &v) in xd.iter_mut().zip(x) {
                *xi = Dual64::from(v);
            }
            // One forward pass per column of the pattern.
            for (c, entries) in &self.columns {
                xd[*c].eps = 1.0;
                self.f.eval(xd, yd);
                xd[*c].eps = 0.0;
                for &(k, r) in entries {
                    values[k] = yd[r].eps;
                }
            }
        });
        Ok(())
    }

    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let (n, m) = (self.f.num_inputs(), self.f.num_outputs());
        with_scratch(&HYPER_SCRATCH, n, m, |xd, yd| {
            for (xi, &v) in xd.iter_mut().zip(x) {
                *xi = HyperDual64::from(v);
            }
            for (k, &(i, j)) in self.hess_pattern.iter().enumerate() {
                xd[i].eps1 = 1.0;
                xd[j].eps2 = 1.0;
                self.f.eval(xd, yd);
                xd[i].eps1 = 0.0;
                xd[j].eps2 = 0.0;
                values[k] = yd.iter().zip(lambda).map(|(y, l)| l * y.eps1eps2).sum();
            }
        });
        Ok(())
    }
}
