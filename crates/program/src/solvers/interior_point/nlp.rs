//! The scaled problem the interior-point method iterates on: the
//! assembly's evaluations with Ipopt-style gradient-based scaling
//! (`f` times `obj_scale`, row `k` of `g` times `row_scale[k]`), and the
//! record of failed evaluations.

use crate::assembly::{Assembly, EvalFailure, EvalFailureKind};
use crate::solvers::finish::FailureLog;

/// The scaled evaluations.
pub(super) struct Nlp<'a, 'p> {
    pub asm: &'a mut Assembly<'p>,
    pub obj_scale: f64,
    pub row_scale: Vec<f64>,
    pub failures: FailureLog,
    /// The first panic: the solve stops.
    pub fatal: Option<EvalFailure>,
    jac_rows: Vec<usize>,
    lambda: Vec<f64>,
}

impl<'a, 'p> Nlp<'a, 'p> {
    pub fn new(asm: &'a mut Assembly<'p>) -> Self {
        let m = asm.m;
        Self {
            jac_rows: asm.jac_rows.clone(),
            asm,
            obj_scale: 1.0,
            row_scale: vec![1.0; m],
            failures: FailureLog::default(),
            fatal: None,
            lambda: vec![0.0; m],
        }
    }

    pub fn record(&mut self, f: EvalFailure) {
        if matches!(f.kind, EvalFailureKind::Panic(_)) && self.fatal.is_none() {
            self.fatal = Some(f.clone());
        }
        self.failures.record(f);
    }

    fn check(&mut self, r: Result<(), EvalFailure>) -> bool {
        match r {
            Ok(()) => true,
            Err(f) => {
                self.record(f);
                false
            }
        }
    }

    /// Solves the constraints' auxiliary unknowns at `x` into `solved`
    /// ([`Assembly::solve_auxiliary`]; the scaling does not enter); `None`
    /// when it failed (recorded).
    pub fn solve_auxiliary(&mut self, x: &[f64], solved: &mut [f64]) -> Option<bool> {
        match self.asm.solve_auxiliary(x, solved) {
            Ok(changed) => Some(changed),
            Err(f) => {
                self.record(f);
                None
            }
        }
    }

    /// The scaled multipliers of the rows with auxiliary unknowns, from
    /// `r`, the scaled Lagrangian's gradient without those rows, written
    /// into `y` (scaled). The evaluators see unscaled rows: with row scale
    /// `s_k`, `J_scaled^T y = J^T (s y)`, so they give `s y`.
    pub fn auxiliary_multipliers(&mut self, x: &[f64], r: &[f64], y: &mut [f64]) -> bool {
        // Rows no binding sets stay NaN here, and keep their `y`.
        self.lambda.fill(f64::NAN);
        if let Err(f) = self.asm.auxiliary_multipliers(x, r, &mut self.lambda) {
            self.record(f);
            return false;
        }
        for ((yk, &u), &s) in y.iter_mut().zip(&self.lambda).zip(&self.row_scale) {
            if !u.is_nan() {
                *yk = u / s;
            }
        }
        true
    }

    /// Scaled objective.
    pub fn f(&mut self, x: &[f64]) -> Option<f64> {
        match self.asm.objective(x) {
            Ok(v) if v.is_finite() => Some(v * self.obj_scale),
            Ok(_) => None,
            Err(f) => {
                self.record(f);
                None
            }
        }
    }

    /// Scaled gradient.
    pub fn grad(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        let r = self.asm.gradient(x, out);
        let s = self.obj_scale;
        out.iter_mut().for_each(|v| *v *= s);
        self.check(r)
    }

    /// Scaled constraint rows.
    pub fn g(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        let r = self.asm.constraints(x, out);
        for (v, &s) in out.iter_mut().zip(&self.row_scale) {
            *v *= s;
        }
        self.check(r)
    }

    /// Scaled Jacobian values.
    pub fn jac(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        let r = self.asm.jacobian_values(x, out);
        for (v, &row) in out.iter_mut().zip(&self.jac_rows) {
            *v *= self.row_scale[row];
        }
        self.check(r)
    }

    /// Hessian of `obj_factor * f_scaled + y^T g_scaled`.
    pub fn hess(&mut self, x: &[f64], obj_factor: f64, y: &[f64], out: &mut [f64]) -> bool {
        self.scale_multipliers(y);
        let r = self
            .asm
            .hessian_values(x, obj_factor * self.obj_scale, &self.lambda, out);
        self.check(r)
    }

    /// The constraints' convexification of the Hessian of `y^T g_scaled`
    /// ([`Assembly::convexification_values`]).
    pub fn convexification(&mut self, x: &[f64], y: &[f64], out: &mut [f64]) -> bool {
        self.scale_multipliers(y);
        let r = self.asm.convexification_values(x, &self.lambda, out);
        self.check(r)
    }

    /// The evaluators see unscaled rows: their multipliers are `s y`.
    fn scale_multipliers(&mut self, y: &[f64]) {
        for ((l, &yk), &s) in self.lambda.iter_mut().zip(y).zip(&self.row_scale) {
            *l = yk * s;
        }
    }
}
