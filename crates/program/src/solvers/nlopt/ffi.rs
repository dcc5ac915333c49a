//! The unsafe half of the NLopt backend: the C callbacks and the calls into
//! `nlopt-sys`. Every callback catches panics; a failed evaluation stops the
//! solve with `nlopt_force_stop`.

#![allow(unsafe_code)]

use super::{LocalAlgorithm, NloptAlgorithm, NloptSettings};
use crate::assembly::{Assembly, EvalFailure, EvalFailureKind, EvalStage};
use crate::error::SolveError;
use crate::result::IterationInfo;
use crate::solvers::OptionValue;
use crate::solvers::finish::FailureLog;
use nlopt_sys as sys;
use std::ffi::{CString, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// The rows of `g` as NLopt constraints: `g[row] - value = 0`, and
/// `sign * (g[row] - bound) <= 0`.
pub(super) struct RowSplit {
    /// `(row, value)`.
    pub equalities: Vec<(usize, f64)>,
    /// `(row, sign, bound)`.
    pub inequalities: Vec<(usize, f64, f64)>,
}

impl RowSplit {
    pub(super) fn new(asm: &Assembly<'_>) -> Self {
        let mut equalities = Vec::new();
        let mut inequalities = Vec::new();
        for r in 0..asm.m {
            let (l, u) = (asm.g_lower[r], asm.g_upper[r]);
            if l == u {
                equalities.push((r, l));
                continue;
            }
            if u.is_finite() {
                inequalities.push((r, 1.0, u));
            }
            if l.is_finite() {
                inequalities.push((r, -1.0, l));
            }
        }
        Self {
            equalities,
            inequalities,
        }
    }
}

struct State<'a, 'p> {
    asm: &'a mut Assembly<'p>,
    rows: &'a RowSplit,
    callback: &'a mut dyn FnMut(&IterationInfo) -> bool,
    opt: sys::nlopt_opt,
    started: Instant,
    /// `x` at which `g` and `jac` were evaluated.
    cached_x: Vec<f64>,
    g_valid: bool,
    jac_valid: bool,
    g: Vec<f64>,
    jac: Vec<f64>,
    /// Global Jacobian entries of row r: `row_start[r]..row_start[r + 1]`.
    row_start: Vec<usize>,
    log: Vec<IterationInfo>,
    failures: FailureLog,
    fatal_panic: Option<EvalFailure>,
    user_stop: bool,
    evaluations: usize,
}

impl State<'_, '_> {
    fn stop(&mut self, f: EvalFailure) {
        if matches!(f.kind, EvalFailureKind::Panic(_)) && self.fatal_panic.is_none() {
            self.fatal_panic = Some(f.clone());
        }
        self.failures.record(f);
        // SAFETY: `opt` is the live optimizer running this callback;
        // nlopt_force_stop only sets a flag.
        unsafe {
            sys::nlopt_force_stop(self.opt);
        }
    }

    /// Evaluates `g` (and the Jacobian if `jac`) at `x` unless cached.
    fn refresh(&mut self, x: &[f64], jac: bool) -> bool {
        if self.cached_x.as_slice() != x {
            self.cached_x.copy_from_slice(x);
            self.g_valid = false;
            self.jac_valid = false;
        }
        if !self.g_valid {
            if let Err(f) = self.asm.constraints(x, &mut self.g) {
                self.stop(f);
                return false;
            }
            self.g_valid = true;
        }
        if jac && !self.jac_valid {
            if let Err(f) = self.asm.jacobian_values(x, &mut self.jac) {
                self.stop(f);
                return false;
            }
            self.jac_valid = true;
        }
        true
    }

    /// Fills dense row `out` (length n) with `sign *` the Jacobian row `r`.
    fn dense_row(&self, r: usize, sign: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for k in self.row_start[r]..self.row_start[r + 1] {
            out[self.asm.jac_cols[k]] = sign * self.jac[k];
        }
    }
}

/// Runs `body` on the state behind `data`, catching panics of this crate.
///
/// # Safety
/// `data` must be the `State` pointer registered with the optimizer, alive
/// for the whole `nlopt_optimize` call.
unsafe fn with_state<R>(
    data: *mut c_void,
    fallback: R,
    body: impl FnOnce(&mut State<'_, '_>) -> R,
) -> R {
    // SAFETY: guaranteed by the caller; NLopt calls back on the calling
    // thread, one callback at a time.
    let state = unsafe { &mut *(data as *mut State<'_, '_>) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *state))) {
        Ok(r) => r,
        Err(payload) => {
            state.stop(EvalFailure {
                binding: "<mott-program internals>".into(),
                stage: EvalStage::CostValue,
                kind: EvalFailureKind::Panic(crate::assembly::panic_message(payload.as_ref())),
            });
            fallback
        }
    }
}

unsafe extern "C" fn objective(n: u32, x: *const f64, grad: *mut f64, data: *mut c_void) -> f64 {
    // SAFETY: NLopt passes `x` with n entries and `grad` null or with n
    // entries; `data` is our state.
    unsafe {
        with_state(data, f64::NAN, |s| {
            let x = std::slice::from_raw_parts(x, n as usize);
            s.evaluations += 1;
            let f = match s.asm.objective(x) {
                Ok(f) => f,
                Err(e) => {
                    s.stop(e);
                    return f64::NAN;
                }
            };
            if !grad.is_null() {
                let g = std::slice::from_raw_parts_mut(grad, n as usize);
                if let Err(e) = s.asm.gradient(x, g) {
                    s.stop(e);
                    return f64::NAN;
                }
            }
            let info = IterationInfo {
                iteration: s.evaluations,
                objective: f,
                primal_infeasibility: f64::NAN,
                dual_infeasibility: f64::NAN,
                mu: f64::NAN,
                alpha_primal: f64::NAN,
                restoration: false,
                elapsed: s.started.elapsed(),
            };
            s.log.push(info);
            let cb = &mut *s.callback;
            match catch_unwind(AssertUnwindSafe(|| cb(&info))) {
                Ok(true) => {}
                Ok(false) => {
                    s.user_stop = true;
                    // SAFETY: see `State::stop`.
                    sys::nlopt_force_stop(s.opt);
                }
                Err(p) => s.stop(EvalFailure {
                    binding: "<callback>".into(),
                    stage: EvalStage::CostValue,
                    kind: EvalFailureKind::Panic(crate::assembly::panic_message(p.as_ref())),
                }),
            }
            f
        })
    }
}

unsafe extern "C" fn equalities(
    m: u32,
    result: *mut f64,
    n: u32,
    x: *const f64,
    grad: *mut f64,
    data: *mut c_void,
) {
    // SAFETY: `result` has m entries, `x` n, `grad` null or m*n.
    unsafe {
        with_state(data, (), |s| {
            let x = std::slice::from_raw_parts(x, n as usize);
            let res = std::slice::from_raw_parts_mut(result, m as usize);
            if !s.refresh(x, !grad.is_null()) {
                res.iter_mut().for_each(|v| *v = f64::NAN);
                return;
            }
            for (i, &(r, value)) in s.rows.equalities.iter().enumerate() {
                res[i] = s.g[r] - value;
            }
            if !grad.is_null() {
                let gr = std::slice::from_raw_parts_mut(grad, (m * n) as usize);
                for (i, &(r, _)) in s.rows.equalities.iter().enumerate() {
                    s.dense_row(r, 1.0, &mut gr[i * n as usize..(i + 1) * n as usize]);
                }
            }
        })
    }
}

unsafe extern "C" fn inequalities(
    m: u32,
    result: *mut f64,
    n: u32,
    x: *const f64,
    grad: *mut f64,
    data: *mut c_void,
) {
    // SAFETY: `result` has m entries, `x` n, `grad` null or m*n.
    unsafe {
        with_state(data, (), |s| {
            let x = std::slice::from_raw_parts(x, n as usize);
            let res = std::slice::from_raw_parts_mut(result, m as usize);
            if !s.refresh(x, !grad.is_null()) {
                res.iter_mut().for_each(|v| *v = f64::NAN);
                return;
            }
            for (i, &(r, sign, bound)) in s.rows.inequalities.iter().enumerate() {
                res[i] = sign * (s.g[r] - bound);
            }
            if !grad.is_null() {
                let gr = std::slice::from_raw_parts_mut(grad, (m * n) as usize);
                for (i, &(r, sign, _)) in s.rows.inequalities.iter().enumerate() {
                    s.dense_row(r, sign, &mut gr[i * n as usize..(i + 1) * n as usize]);
                }
            }
        })
    }
}

/// Destroys an optimizer however `solve` returns.
struct Opt(sys::nlopt_opt);

impl Drop for Opt {
    fn drop(&mut self) {
        // SAFETY: created by nlopt_create, destroyed once.
        unsafe { sys::nlopt_destroy(self.0) }
    }
}

fn create(alg: sys::nlopt_algorithm, n: u32) -> Result<Opt, SolveError> {
    // SAFETY: plain constructor; a null return is handled.
    let opt = unsafe { sys::nlopt_create(alg, n) };
    if opt.is_null() {
        return Err(SolveError::SetupFailed {
            solver: "NLopt",
            reason: "nlopt_create returned null".into(),
        });
    }
    Ok(Opt(opt))
}

fn check(code: sys::nlopt_result, what: &str) -> Result<(), SolveError> {
    if code.0 > 0 {
        Ok(())
    } else {
        Err(SolveError::SetupFailed {
            solver: "NLopt",
            reason: format!("{what} failed (code {})", code.0),
        })
    }
}

fn algorithm_id(alg: NloptAlgorithm) -> sys::nlopt_algorithm {
    match alg {
        NloptAlgorithm::Slsqp => sys::nlopt_algorithm::NLOPT_LD_SLSQP,
        NloptAlgorithm::Mma => sys::nlopt_algorithm::NLOPT_LD_MMA,
        NloptAlgorithm::Ccsaq => sys::nlopt_algorithm::NLOPT_LD_CCSAQ,
        NloptAlgorithm::AugLag(_) => sys::nlopt_algorithm::NLOPT_AUGLAG,
        NloptAlgorithm::AugLagEq(_) => sys::nlopt_algorithm::NLOPT_AUGLAG_EQ,
        NloptAlgorithm::Lbfgs => sys::nlopt_algorithm::NLOPT_LD_LBFGS,
    }
}

fn local_id(alg: LocalAlgorithm) -> sys::nlopt_algorithm {
    match alg {
        LocalAlgorithm::Lbfgs => sys::nlopt_algorithm::NLOPT_LD_LBFGS,
        LocalAlgorithm::Mma => sys::nlopt_algorithm::NLOPT_LD_MMA,
        LocalAlgorithm::TruncatedNewton => sys::nlopt_algorithm::NLOPT_LD_TNEWTON_PRECOND_RESTART,
    }
}

/// Applies one named option.
fn set_option(opt: &Opt, name: &str, value: &OptionValue) -> Result<(), SolveError> {
    let bad = |reason: String| SolveError::InvalidOption {
        solver: "NLopt",
        name: name.to_owned(),
        reason,
    };
    let num = match value {
        OptionValue::Num(v) => *v,
        OptionValue::Int(v) => *v as f64,
        OptionValue::Str(s) => {
            return Err(bad(format!(
                "NLopt options are numbers, got the string {s:?}"
            )));
        }
    };
    if num.is_nan() {
        return Err(bad("NaN".into()));
    }
    // SAFETY: `opt.0` is a live optimizer; the name is NUL-terminated.
    let code = unsafe {
        match name {
            "xtol_rel" => sys::nlopt_set_xtol_rel(opt.0, num),
            "xtol_abs" => sys::nlopt_set_xtol_abs1(opt.0, num),
            "ftol_rel" => sys::nlopt_set_ftol_rel(opt.0, num),
            "ftol_abs" => sys::nlopt_set_ftol_abs(opt.0, num),
            "stopval" => sys::nlopt_set_stopval(opt.0, num),
            "maxtime" => sys::nlopt_set_maxtime(opt.0, num),
            "maxeval" => {
                if num.fract() != 0.0 || num < 1.0 || num > f64::from(i32::MAX) {
                    return Err(bad(format!("must be a positive integer, got {num}")));
                }
                sys::nlopt_set_maxeval(opt.0, num as i32)
            }
            _ => {
                let c =
                    CString::new(name).map_err(|_| bad("the name contains a NUL byte".into()))?;
                sys::nlopt_set_param(opt.0, c.as_ptr(), num)
            }
        }
    };
    if code.0 > 0 {
        Ok(())
    } else {
        Err(bad(format!("NLopt rejected {value} (code {})", code.0)))
    }
}

/// What `nlopt_optimize` left behind.
pub(super) struct RawSolve {
    pub code: i32,
    pub evaluations: usize,
    pub log: Vec<IterationInfo>,
    pub failures: FailureLog,
    pub fatal_panic: Option<EvalFailure>,
    pub user_stop: bool,
}

/// Creates the optimizer, registers the callbacks and runs it from `x`.
pub(super) fn solve(
    asm: &mut Assembly<'_>,
    rows: &RowSplit,
    settings: &NloptSettings,
    options: &[(String, OptionValue)],
    callback: &mut dyn FnMut(&IterationInfo) -> bool,
    started: Instant,
    x: &mut [f64],
) -> Result<RawSolve, SolveError> {
    let n = u32::try_from(asm.n).map_err(|_| SolveError::SetupFailed {
        solver: "NLopt",
        reason: "too many variables".into(),
    })?;
    let opt = create(algorithm_id(settings.algorithm), n)?;
    let local = match settings.algorithm {
        NloptAlgorithm::AugLag(l) | NloptAlgorithm::AugLagEq(l) => Some(create(local_id(l), n)?),
        _ => None,
    };
    // Row starts of the (row-sorted) global Jacobian pattern.
    let mut row_start = vec![0usize; asm.m + 1];
    for &r in &asm.jac_rows {
        row_start[r + 1] += 1;
    }
    for r in 0..asm.m {
        row_start[r + 1] += row_start[r];
    }
    let (x_lower, x_upper) = (asm.x_lower.clone(), asm.x_upper.clone());
    let eq_tol = vec![settings.constraint_tol; rows.equalities.len()];
    let ineq_tol = vec![settings.constraint_tol; rows.inequalities.len()];
    let (m, nnz) = (asm.m, asm.jac_nnz());
    let mut state = State {
        asm,
        rows,
        callback,
        opt: opt.0,
        started,
        cached_x: vec![f64::NAN; n as usize],
        g_valid: false,
        jac_valid: false,
        g: vec![0.0; m],
        jac: vec![0.0; nnz],
        row_start,
        log: Vec::new(),
        failures: FailureLog::default(),
        fatal_panic: None,
        user_stop: false,
        evaluations: 0,
    };
    let data = &mut state as *mut State<'_, '_> as *mut c_void;
    // SAFETY: `opt` (and `local`) are live; the bound and tolerance arrays
    // have the sizes NLopt expects and are copied; `data` points to `state`,
    // which outlives nlopt_optimize and is only used by the callbacks.
    let code = unsafe {
        check(
            sys::nlopt_set_lower_bounds(opt.0, x_lower.as_ptr()),
            "nlopt_set_lower_bounds",
        )?;
        check(
            sys::nlopt_set_upper_bounds(opt.0, x_upper.as_ptr()),
            "nlopt_set_upper_bounds",
        )?;
        check(
            sys::nlopt_set_min_objective(opt.0, Some(objective), data),
            "nlopt_set_min_objective",
        )?;
        if !rows.equalities.is_empty() {
            let k = rows.equalities.len() as u32;
            check(
                sys::nlopt_add_equality_mconstraint(
                    opt.0,
                    k,
                    Some(equalities),
                    data,
                    eq_tol.as_ptr(),
                ),
                "nlopt_add_equality_mconstraint",
            )?;
        }
        if !rows.inequalities.is_empty() {
            let k = rows.inequalities.len() as u32;
            check(
                sys::nlopt_add_inequality_mconstraint(
                    opt.0,
                    k,
                    Some(inequalities),
                    data,
                    ineq_tol.as_ptr(),
                ),
                "nlopt_add_inequality_mconstraint",
            )?;
        }
        check(
            sys::nlopt_set_xtol_rel(opt.0, settings.xtol_rel),
            "nlopt_set_xtol_rel",
        )?;
        check(
            sys::nlopt_set_ftol_rel(opt.0, settings.ftol_rel),
            "nlopt_set_ftol_rel",
        )?;
        check(
            sys::nlopt_set_maxeval(opt.0, settings.max_eval as i32),
            "nlopt_set_maxeval",
        )?;
        if let Some(t) = settings.max_time {
            check(sys::nlopt_set_maxtime(opt.0, t), "nlopt_set_maxtime")?;
        }
        if let Some(local) = &local {
            check(
                sys::nlopt_set_xtol_rel(local.0, settings.xtol_rel),
                "nlopt_set_xtol_rel (local)",
            )?;
            check(
                sys::nlopt_set_ftol_rel(local.0, settings.ftol_rel),
                "nlopt_set_ftol_rel (local)",
            )?;
            check(
                sys::nlopt_set_local_optimizer(opt.0, local.0),
                "nlopt_set_local_optimizer",
            )?;
        }
        for (name, value) in options {
            set_option(&opt, name, value)?;
        }
        let mut f = 0.0;
        sys::nlopt_optimize(opt.0, x.as_mut_ptr(), &mut f).0
    };
    let State {
        log,
        failures,
        fatal_panic,
        user_stop,
        evaluations,
        ..
    } = state;
    Ok(RawSolve {
        code,
        evaluations,
        log,
        failures,
        fatal_panic,
        user_stop,
    })
}
