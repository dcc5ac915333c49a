//! A collision evaluator at a configuration between two knots.
//!
//! Wraps an evaluator whose inputs start with a configuration `q` (the
//! knot evaluators of [`crate::mott_constraint`], [`crate::dcol_constraint`],
//! [`crate::reduced_constraint`]) so that it sees
//! `q(s) = (1 - s) q^t + s q^{t+1}`: its inputs become
//! `[q^t, q^{t+1}, rest]`. By the chain rule the Jacobian columns of `q^t`
//! are `(1 - s)` times those of `q`, those of `q^{t+1}` are `s` times, and
//! the Hessian blocks scale by `(1 - s)^2`, `s (1 - s)`, `s^2` (`q`-`q`) and
//! `(1 - s)`, `s` (`q`-rest). The safe mode adds such constraints where the
//! motion between two knots brings bodies into contact.

use mott_program::{EvalError, Evaluator};
use std::sync::{Arc, Mutex};

/// `inner` evaluated at `(1 - s) q0 + s q1`. See the module docs.
pub struct Interpolated {
    inner: Arc<dyn Evaluator>,
    nq: usize,
    s: f64,
    jac: Vec<(usize, usize)>,
    /// For each entry of `jac`: the inner entry and the factor.
    jac_map: Vec<(usize, f64)>,
    hess: Vec<(usize, usize)>,
    /// The outer slots and factors of inner Hessian entry `k`:
    /// `hess_targets[hess_start[k]..hess_start[k + 1]]`.
    hess_start: Vec<usize>,
    hess_targets: Vec<(usize, f64)>,
    scratch: Mutex<Buffers>,
}

/// Reused per-call buffers: the inner inputs and the inner Jacobian and
/// Hessian values.
struct Buffers {
    x: Vec<f64>,
    jac: Vec<f64>,
    hess: Vec<f64>,
}

impl Interpolated {
    /// `inner` (whose first `nq` inputs are a configuration) at fraction
    /// `s` in `[0, 1]` of a segment.
    pub fn new(inner: Arc<dyn Evaluator>, nq: usize, s: f64) -> Self {
        let map_col = |c: usize| -> Vec<(usize, f64)> {
            if c < nq {
                vec![(c, 1.0 - s), (nq + c, s)]
            } else {
                vec![(c + nq, 1.0)]
            }
        };
        let mut jac = Vec::new();
        let mut jac_map = Vec::new();
        let inner_jac = inner.jacobian_sparsity();
        let inner_jac_len = inner_jac.len();
        for (k, &(r, c)) in inner_jac.iter().enumerate() {
            for (cc, f) in map_col(c) {
                jac.push((r, cc));
                jac_map.push((k, f));
            }
        }
        let inner_hess = inner.hessian_sparsity().unwrap_or_default();
        let mut entries: Vec<(usize, usize)> = Vec::new();
        let mut per_inner: Vec<Vec<((usize, usize), f64)>> = Vec::new();
        for &(r, c) in &inner_hess {
            let mut out = Vec::new();
            // The outer Hessian is A^T H A. An off-diagonal inner entry
            // (r > c) maps to every pair of images (the images of distinct
            // inner inputs are distinct); a diagonal one to the lower
            // triangle of its images' pairs.
            for (rr, fr) in map_col(r) {
                for (cc, fc) in map_col(c) {
                    if r == c && rr < cc {
                        continue;
                    }
                    let e = if rr >= cc { (rr, cc) } else { (cc, rr) };
                    out.push((e, fr * fc));
                    entries.push(e);
                }
            }
            per_inner.push(out);
        }
        entries.sort_unstable();
        entries.dedup();
        let mut hess_start = Vec::with_capacity(per_inner.len() + 1);
        let mut hess_targets = Vec::new();
        hess_start.push(0);
        for v in per_inner {
            for (e, f) in v {
                hess_targets.push((entries.binary_search(&e).expect("in pattern"), f));
            }
            hess_start.push(hess_targets.len());
        }
        let scratch = Buffers {
            x: vec![0.0; inner.num_inputs()],
            jac: vec![0.0; inner_jac_len],
            hess: vec![0.0; inner_hess.len()],
        };
        Self {
            inner,
            nq,
            s,
            jac,
            jac_map,
            hess: entries,
            hess_start,
            hess_targets,
            scratch: Mutex::new(scratch),
        }
    }

    fn inner_x(&self, x: &[f64], out: &mut [f64]) {
        let nq = self.nq;
        for k in 0..nq {
            out[k] = (1.0 - self.s) * x[k] + self.s * x[nq + k];
        }
        out[nq..].copy_from_slice(&x[2 * nq..]);
    }
}

impl Evaluator for Interpolated {
    fn num_inputs(&self) -> usize {
        self.inner.num_inputs() + self.nq
    }

    fn num_outputs(&self) -> usize {
        self.inner.num_outputs()
    }

    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        self.jac.clone()
    }

    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        self.inner.hessian_sparsity().map(|_| self.hess.clone())
    }

    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let mut g = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        self.inner_x(x, &mut g.x);
        self.inner.eval(&g.x, y)
    }

    /// The inner evaluator's auxiliary inputs other than the configuration.
    fn auxiliary_inputs(&self) -> Vec<usize> {
        self.inner
            .auxiliary_inputs()
            .into_iter()
            .filter(|&k| k >= self.nq)
            .map(|k| k + self.nq)
            .collect()
    }

    fn solve_auxiliary(&self, x: &mut [f64]) -> Result<bool, EvalError> {
        let mut g = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        self.inner_x(x, &mut g.x);
        let changed = self.inner.solve_auxiliary(&mut g.x)?;
        if changed {
            x[2 * self.nq..].copy_from_slice(&g.x[self.nq..]);
        }
        Ok(changed)
    }

    fn auxiliary_multipliers(
        &self,
        x: &[f64],
        r: &[f64],
        y: &mut [f64],
    ) -> Result<bool, EvalError> {
        let mut g = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        self.inner_x(x, &mut g.x);
        self.inner.auxiliary_multipliers(&g.x, r, y)
    }

    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let mut g = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let b = &mut *g;
        self.inner_x(x, &mut b.x);
        b.jac.fill(0.0);
        self.inner.jacobian(&b.x, &mut b.jac)?;
        for (v, &(k, f)) in values.iter_mut().zip(&self.jac_map) {
            *v = f * b.jac[k];
        }
        Ok(())
    }

    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.mapped_hessian(x, lambda, values, false)
    }

    fn has_hessian_convexification(&self) -> bool {
        self.inner.has_hessian_convexification()
    }

    /// The inner evaluator's convexification `C`, mapped: with `A` the
    /// interpolation, `A^T C A` is positive semidefinite too.
    fn hessian_convexification(
        &self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.mapped_hessian(x, lambda, values, true)
    }
}

impl Interpolated {
    /// The inner evaluator's Hessian (its convexification with
    /// `convexify`) on this evaluator's inputs.
    fn mapped_hessian(
        &self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
        convexify: bool,
    ) -> Result<(), EvalError> {
        let mut g = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let b = &mut *g;
        self.inner_x(x, &mut b.x);
        b.hess.fill(0.0);
        if convexify {
            self.inner
                .hessian_convexification(&b.x, lambda, &mut b.hess)?;
        } else {
            self.inner.hessian(&b.x, lambda, &mut b.hess)?;
        }
        values.fill(0.0);
        for (k, v) in b.hess.iter().enumerate() {
            for &(slot, f) in &self.hess_targets[self.hess_start[k]..self.hess_start[k + 1]] {
                values[slot] += f * v;
            }
        }
        Ok(())
    }
}
