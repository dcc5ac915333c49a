//! Finite-difference checks of an [`Evaluator`]'s derivatives and declared
//! sparsity.
//!
//! [`check_derivatives`] compares, at a point `x`:
//!
//! - the Jacobian, scattered from its declared pattern into a dense matrix,
//!   against central differences of `eval` over *every* entry: a nonzero
//!   left out of the pattern shows up as an error;
//! - the Hessian of `lambda^T f` (lower triangle, symmetrized) against
//!   central differences of `lambda^T J`.
//!
//! Differences are central and Richardson-extrapolated (steps `h` and
//! `h/2`, error `O(h^4)`), so that strongly curved functions such as
//! high-exponent superquadrics are checked to many digits. Errors are
//! relative, `|a - b| / max(1, |b|)`.
//!
//! ```
//! use mott_program::{AutoDiff, DifferentiableFunction, Scalar};
//! use mott_program::derivative_check::check_derivatives;
//! struct F;
//! impl DifferentiableFunction for F {
//!     fn num_inputs(&self) -> usize { 2 }
//!     fn num_outputs(&self) -> usize { 1 }
//!     fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) { y[0] = x[0].exp() * x[1].sin(); }
//! }
//! let report = check_derivatives(&AutoDiff::new(F), &[0.3, -1.2], &[1.5]).unwrap();
//! assert!(report.max_jacobian_error < 1e-7 && report.max_hessian_error.unwrap() < 1e-6);
//! ```

use crate::evaluator::{EvalError, Evaluator};
use nalgebra::DMatrix;

/// The largest discrepancies found by [`check_derivatives`].
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeReport {
    /// Largest relative Jacobian error.
    pub max_jacobian_error: f64,
    /// Where it is, `(row, col)`.
    pub worst_jacobian_entry: (usize, usize),
    /// Largest relative Hessian error (`None` without a Hessian).
    pub max_hessian_error: Option<f64>,
    /// Where it is, `(row, col)`.
    pub worst_hessian_entry: (usize, usize),
    /// The Jacobian from the evaluator, dense.
    pub jacobian: DMatrix<f64>,
    /// The Jacobian by central differences.
    pub jacobian_fd: DMatrix<f64>,
}

impl DerivativeReport {
    /// True when both errors are at most `tol`.
    pub fn passes(&self, tol: f64) -> bool {
        self.max_jacobian_error <= tol && self.max_hessian_error.is_none_or(|e| e <= tol)
    }
}

/// The evaluator's Jacobian at `x` as a dense matrix.
pub fn dense_jacobian(f: &dyn Evaluator, x: &[f64]) -> Result<DMatrix<f64>, EvalError> {
    let pattern = f.jacobian_sparsity();
    let mut values = vec![0.0; pattern.len()];
    f.jacobian(x, &mut values)?;
    let mut j = DMatrix::zeros(f.num_outputs(), f.num_inputs());
    for (&(r, c), v) in pattern.iter().zip(values) {
        j[(r, c)] += v;
    }
    Ok(j)
}

/// The evaluator's Hessian of `lambda^T f` at `x` as a dense symmetric
/// matrix (`None` without a Hessian).
pub fn dense_hessian(
    f: &dyn Evaluator,
    x: &[f64],
    lambda: &[f64],
) -> Result<Option<DMatrix<f64>>, EvalError> {
    let Some(pattern) = f.hessian_sparsity() else {
        return Ok(None);
    };
    let mut values = vec![0.0; pattern.len()];
    f.hessian(x, lambda, &mut values)?;
    let n = f.num_inputs();
    let mut h = DMatrix::zeros(n, n);
    for (&(r, c), v) in pattern.iter().zip(values) {
        h[(r, c)] += v;
        if r != c {
            h[(c, r)] += v;
        }
    }
    Ok(Some(h))
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// Compares the derivatives of `f` at `x` with central differences (see
/// the module docs); `lambda` weighs the outputs for the Hessian check.
pub fn check_derivatives(
    f: &dyn Evaluator,
    x: &[f64],
    lambda: &[f64],
) -> Result<DerivativeReport, EvalError> {
    let (m, n) = (f.num_outputs(), f.num_inputs());
    if x.len() != n || lambda.len() != m {
        return Err(EvalError::new(format!(
            "x has {} entries and lambda {}, the evaluator needs {n} and {m}",
            x.len(),
            lambda.len()
        )));
    }
    let jacobian = dense_jacobian(f, x)?;
    let mut jacobian_fd = DMatrix::zeros(m, n);
    let (mut yp, mut ym) = (vec![0.0; m], vec![0.0; m]);
    let mut xp = x.to_vec();
    for c in 0..n {
        let h = 1e-4 * x[c].abs().max(1.0);
        let mut central = |h: f64, out: &mut [f64]| -> Result<(), EvalError> {
            xp[c] = x[c] + h;
            f.eval(&xp, &mut yp)?;
            xp[c] = x[c] - h;
            f.eval(&xp, &mut ym)?;
            xp[c] = x[c];
            for r in 0..m {
                out[r] = (yp[r] - ym[r]) / (2.0 * h);
            }
            Ok(())
        };
        let (mut d1, mut d2) = (vec![0.0; m], vec![0.0; m]);
        central(h, &mut d1)?;
        central(0.5 * h, &mut d2)?;
        for r in 0..m {
            jacobian_fd[(r, c)] = (4.0 * d2[r] - d1[r]) / 3.0;
        }
    }
    let (mut max_j, mut worst_j) = (0.0, (0, 0));
    for r in 0..m {
        for c in 0..n {
            let e = relative(jacobian[(r, c)], jacobian_fd[(r, c)]);
            if e > max_j || e.is_nan() {
                max_j = if e.is_nan() { f64::INFINITY } else { e };
                worst_j = (r, c);
            }
        }
    }

    let (mut max_h, mut worst_h) = (None, (0, 0));
    if let Some(h_an) = dense_hessian(f, x, lambda)? {
        // Central differences of the gradient of lambda^T f.
        let grad = |xx: &[f64]| -> Result<Vec<f64>, EvalError> {
            let j = dense_jacobian(f, xx)?;
            Ok((0..n)
                .map(|c| (0..m).map(|r| lambda[r] * j[(r, c)]).sum())
                .collect())
        };
        let mut worst = 0.0;
        for c in 0..n {
            let h = 1e-4 * x[c].abs().max(1.0);
            let mut central = |h: f64| -> Result<Vec<f64>, EvalError> {
                xp[c] = x[c] + h;
                let gp = grad(&xp)?;
                xp[c] = x[c] - h;
                let gm = grad(&xp)?;
                xp[c] = x[c];
                Ok(gp
                    .iter()
                    .zip(&gm)
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect())
            };
            let (d1, d2) = (central(h)?, central(0.5 * h)?);
            for r in 0..n {
                let fd = (4.0 * d2[r] - d1[r]) / 3.0;
                let e = relative(h_an[(r, c)], fd);
                if e > worst || e.is_nan() {
                    worst = if e.is_nan() { f64::INFINITY } else { e };
                    worst_h = (r, c);
                }
            }
        }
        max_h = Some(worst);
    }
    Ok(DerivativeReport {
        max_jacobian_error: max_j,
        worst_jacobian_entry: worst_j,
        max_hessian_error: max_h,
        worst_hessian_entry: worst_h,
        jacobian,
        jacobian_fd,
    })
}
