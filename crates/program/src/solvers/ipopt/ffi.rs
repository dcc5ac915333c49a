//! The unsafe half of the Ipopt backend: the C callbacks and the calls into
//! `ipopt-sys`. Every callback catches panics (none may unwind into C) and
//! turns evaluation failures into Ipopt's "evaluation error" return.

#![allow(unsafe_code)]

use crate::assembly::{Assembly, EvalFailure, EvalFailureKind, EvalStage};
use crate::error::SolveError;
use crate::result::IterationInfo;
use crate::solvers::OptionValue;
use crate::solvers::finish::FailureLog;
use ipopt_sys as sys;
use std::ffi::{CString, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

const TRUE: sys::Bool = 1;
const FALSE: sys::Bool = 0;

/// Everything the callbacks need, reached through Ipopt's `user_data`.
pub(super) struct CallbackState<'a, 'p> {
    asm: &'a mut Assembly<'p>,
    callback: &'a mut dyn FnMut(&IterationInfo) -> bool,
    started: Instant,
    jac_rows: Vec<sys::Index>,
    jac_cols: Vec<sys::Index>,
    hess_rows: Vec<sys::Index>,
    hess_cols: Vec<sys::Index>,
    /// One entry per iteration.
    pub log: Vec<IterationInfo>,
    /// Failed evaluations (Ipopt was told and backtracked).
    pub failures: FailureLog,
    /// A panic in user code: the solve is stopped at the next iteration.
    pub fatal: Option<EvalFailure>,
    /// The last `inf_du` Ipopt reported.
    pub last_dual_inf: f64,
}

impl<'a, 'p> CallbackState<'a, 'p> {
    pub(super) fn new(
        asm: &'a mut Assembly<'p>,
        callback: &'a mut dyn FnMut(&IterationInfo) -> bool,
        started: Instant,
    ) -> Self {
        let cast = |v: &[usize]| v.iter().map(|&i| i as sys::Index).collect::<Vec<_>>();
        Self {
            jac_rows: cast(&asm.jac_rows),
            jac_cols: cast(&asm.jac_cols),
            hess_rows: cast(&asm.hess_rows),
            hess_cols: cast(&asm.hess_cols),
            asm,
            callback,
            started,
            log: Vec::new(),
            failures: FailureLog::default(),
            fatal: None,
            last_dual_inf: f64::NAN,
        }
    }

    /// Records a failed evaluation; a panic also stops the solve.
    fn failed(&mut self, f: EvalFailure) -> sys::Bool {
        if matches!(f.kind, EvalFailureKind::Panic(_)) && self.fatal.is_none() {
            self.fatal = Some(f.clone());
        }
        self.failures.record(f);
        FALSE
    }

    fn status(&mut self, r: Result<(), EvalFailure>) -> sys::Bool {
        match r {
            Ok(()) => TRUE,
            Err(f) => self.failed(f),
        }
    }
}

/// What `IpoptSolve` returned.
pub(super) struct RawSolve {
    pub status: i32,
    pub mult_g: Vec<f64>,
    pub mult_x_lower: Vec<f64>,
    pub mult_x_upper: Vec<f64>,
}

/// Runs `body` on the state behind `user_data`; a panic (a bug of this
/// crate: user code is already guarded by the assembly) becomes a stop.
///
/// # Safety
/// `user_data` must be the `CallbackState` pointer given to `IpoptSolve`,
/// which is alive and not otherwise borrowed during the solve.
unsafe fn with_state(
    user_data: sys::UserDataPtr,
    body: impl FnOnce(&mut CallbackState<'_, '_>) -> sys::Bool,
) -> sys::Bool {
    // SAFETY: guaranteed by the caller (see above); Ipopt calls back on the
    // thread that called IpoptSolve, one callback at a time.
    let state = unsafe { &mut *(user_data as *mut CallbackState<'_, '_>) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *state))) {
        Ok(b) => b,
        Err(payload) => state.failed(EvalFailure {
            binding: "<mott-program internals>".into(),
            stage: EvalStage::CostValue,
            kind: EvalFailureKind::Panic(crate::assembly::panic_message(payload.as_ref())),
        }),
    }
}

unsafe extern "C" fn eval_f(
    n: sys::Index,
    x: *mut sys::Number,
    _new_x: sys::Bool,
    obj_value: *mut sys::Number,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    // SAFETY: Ipopt passes `x` with `n` entries and a valid `obj_value`;
    // `user_data` is our state (see `solve`).
    unsafe {
        with_state(user_data, |s| {
            let x = std::slice::from_raw_parts(x, n as usize);
            match s.asm.objective(x) {
                Ok(v) => {
                    *obj_value = v;
                    TRUE
                }
                Err(f) => s.failed(f),
            }
        })
    }
}

unsafe extern "C" fn eval_grad_f(
    n: sys::Index,
    x: *mut sys::Number,
    _new_x: sys::Bool,
    grad_f: *mut sys::Number,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    // SAFETY: `x` and `grad_f` have `n` entries and do not alias.
    unsafe {
        with_state(user_data, |s| {
            let x = std::slice::from_raw_parts(x, n as usize);
            let g = std::slice::from_raw_parts_mut(grad_f, n as usize);
            let r = s.asm.gradient(x, g);
            s.status(r)
        })
    }
}

unsafe extern "C" fn eval_g(
    n: sys::Index,
    x: *mut sys::Number,
    _new_x: sys::Bool,
    m: sys::Index,
    g: *mut sys::Number,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    if m == 0 {
        return TRUE;
    }
    // SAFETY: `x` has `n` entries, `g` has `m`, and they do not alias.
    unsafe {
        with_state(user_data, |s| {
            let x = std::slice::from_raw_parts(x, n as usize);
            let g = std::slice::from_raw_parts_mut(g, m as usize);
            let r = s.asm.constraints(x, g);
            s.status(r)
        })
    }
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn eval_jac_g(
    n: sys::Index,
    x: *mut sys::Number,
    _new_x: sys::Bool,
    _m: sys::Index,
    nele_jac: sys::Index,
    i_row: *mut sys::Index,
    j_col: *mut sys::Index,
    values: *mut sys::Number,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    if nele_jac == 0 {
        return TRUE;
    }
    // SAFETY: with `values` null, Ipopt asks for the structure and passes
    // `i_row`, `j_col` with `nele_jac` entries; otherwise `x` has `n`
    // entries and `values` has `nele_jac`.
    unsafe {
        with_state(user_data, |s| {
            let nnz = nele_jac as usize;
            if values.is_null() {
                std::slice::from_raw_parts_mut(i_row, nnz).copy_from_slice(&s.jac_rows);
                std::slice::from_raw_parts_mut(j_col, nnz).copy_from_slice(&s.jac_cols);
                return TRUE;
            }
            let x = std::slice::from_raw_parts(x, n as usize);
            let v = std::slice::from_raw_parts_mut(values, nnz);
            let r = s.asm.jacobian_values(x, v);
            s.status(r)
        })
    }
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn eval_h(
    n: sys::Index,
    x: *mut sys::Number,
    _new_x: sys::Bool,
    obj_factor: sys::Number,
    m: sys::Index,
    lambda: *mut sys::Number,
    _new_lambda: sys::Bool,
    nele_hess: sys::Index,
    i_row: *mut sys::Index,
    j_col: *mut sys::Index,
    values: *mut sys::Number,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    if nele_hess == 0 {
        return TRUE;
    }
    // SAFETY: as for `eval_jac_g`; `lambda` has `m` entries (it may be null
    // when m == 0).
    unsafe {
        with_state(user_data, |s| {
            let nnz = nele_hess as usize;
            if values.is_null() {
                std::slice::from_raw_parts_mut(i_row, nnz).copy_from_slice(&s.hess_rows);
                std::slice::from_raw_parts_mut(j_col, nnz).copy_from_slice(&s.hess_cols);
                return TRUE;
            }
            let x = std::slice::from_raw_parts(x, n as usize);
            let lambda: &[f64] = if m == 0 {
                &[]
            } else {
                std::slice::from_raw_parts(lambda, m as usize)
            };
            let v = std::slice::from_raw_parts_mut(values, nnz);
            let r = s.asm.hessian_values(x, obj_factor, lambda, v);
            s.status(r)
        })
    }
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn intermediate(
    alg_mod: sys::Index,
    iter_count: sys::Index,
    obj_value: sys::Number,
    inf_pr: sys::Number,
    inf_du: sys::Number,
    mu: sys::Number,
    _d_norm: sys::Number,
    _regularization_size: sys::Number,
    _alpha_du: sys::Number,
    alpha_pr: sys::Number,
    _ls_trials: sys::Index,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    // SAFETY: `user_data` is our state.
    unsafe {
        with_state(user_data, |s| {
            let info = IterationInfo {
                iteration: iter_count.max(0) as usize,
                objective: obj_value,
                primal_infeasibility: inf_pr,
                dual_infeasibility: inf_du,
                mu,
                alpha_primal: alpha_pr,
                restoration: alg_mod == 1,
                elapsed: s.started.elapsed(),
            };
            s.last_dual_inf = inf_du;
            s.log.push(info);
            if s.fatal.is_some() {
                return FALSE;
            }
            let cb = &mut *s.callback;
            match catch_unwind(AssertUnwindSafe(|| cb(&info))) {
                Ok(true) => TRUE,
                Ok(false) => FALSE,
                Err(payload) => s.failed(EvalFailure {
                    binding: "<intermediate callback>".into(),
                    stage: EvalStage::CostValue,
                    kind: EvalFailureKind::Panic(crate::assembly::panic_message(payload.as_ref())),
                }),
            }
        })
    }
}

/// Frees the Ipopt problem however `solve` returns.
struct Problem(sys::IpoptProblem);

impl Drop for Problem {
    fn drop(&mut self) {
        // SAFETY: the pointer came from CreateIpoptProblem and is freed once.
        unsafe { sys::FreeIpoptProblem(self.0) }
    }
}

fn add_option(problem: &Problem, name: &str, value: &OptionValue) -> Result<(), SolveError> {
    let bad = |reason: String| SolveError::InvalidOption {
        solver: "Ipopt",
        name: name.to_owned(),
        reason,
    };
    let cname = CString::new(name).map_err(|_| bad("the name contains a NUL byte".into()))?;
    // SAFETY: `problem.0` is a live problem; the strings are NUL-terminated
    // and outlive the calls (Ipopt copies them).
    let ok = unsafe {
        match value {
            OptionValue::Str(v) => {
                let cv = CString::new(v.as_str())
                    .map_err(|_| bad("the value contains a NUL byte".into()))?;
                sys::AddIpoptStrOption(problem.0, cname.as_ptr() as *mut _, cv.as_ptr() as *mut _)
                    != 0
            }
            OptionValue::Num(v) => {
                sys::AddIpoptNumOption(problem.0, cname.as_ptr() as *mut _, *v) != 0
                    || (v.fract() == 0.0
                        && v.abs() < f64::from(i32::MAX)
                        && sys::AddIpoptIntOption(
                            problem.0,
                            cname.as_ptr() as *mut _,
                            *v as sys::Int,
                        ) != 0)
            }
            OptionValue::Int(v) => {
                let fits = i32::try_from(*v).is_ok();
                (fits
                    && sys::AddIpoptIntOption(problem.0, cname.as_ptr() as *mut _, *v as sys::Int)
                        != 0)
                    || sys::AddIpoptNumOption(problem.0, cname.as_ptr() as *mut _, *v as f64) != 0
            }
        }
    };
    if ok {
        Ok(())
    } else {
        Err(bad(format!(
            "Ipopt rejected the value {value} (unknown option, wrong type or out of range)"
        )))
    }
}

fn to_index(v: usize, what: &str) -> Result<sys::Index, SolveError> {
    sys::Index::try_from(v).map_err(|_| SolveError::SetupFailed {
        solver: "Ipopt",
        reason: format!("{what} = {v} does not fit Ipopt's 32-bit index"),
    })
}

/// Creates the Ipopt problem, sets the options and solves from `x` (which
/// receives the final point).
pub(super) fn solve(
    state: &mut CallbackState<'_, '_>,
    options: &[(String, OptionValue)],
    x: &mut [f64],
) -> Result<RawSolve, SolveError> {
    let asm = &*state.asm;
    let n = to_index(asm.n, "number of variables")?;
    let m = to_index(asm.m, "number of constraint rows")?;
    let nele_jac = to_index(asm.jac_nnz(), "Jacobian nonzeros")?;
    let nele_hess = to_index(asm.hess_nnz(), "Hessian nonzeros")?;
    let mut x_l = asm.x_lower.clone();
    let mut x_u = asm.x_upper.clone();
    let mut g_l = asm.g_lower.clone();
    let mut g_u = asm.g_upper.clone();
    // SAFETY: the bound arrays have n and m entries and are copied by
    // Ipopt; the callbacks match the C signatures.
    let raw = unsafe {
        sys::CreateIpoptProblem(
            n,
            x_l.as_mut_ptr(),
            x_u.as_mut_ptr(),
            m,
            g_l.as_mut_ptr(),
            g_u.as_mut_ptr(),
            nele_jac,
            nele_hess,
            0,
            Some(eval_f),
            Some(eval_g),
            Some(eval_grad_f),
            Some(eval_jac_g),
            Some(eval_h),
        )
    };
    if raw.is_null() {
        return Err(SolveError::SetupFailed {
            solver: "Ipopt",
            reason: "CreateIpoptProblem returned null".into(),
        });
    }
    let problem = Problem(raw);
    for (name, value) in options {
        add_option(&problem, name, value)?;
    }
    // SAFETY: the problem is live; `intermediate` matches Intermediate_CB.
    let set = unsafe { sys::SetIntermediateCallback(problem.0, Some(intermediate)) };
    if set == 0 {
        return Err(SolveError::SetupFailed {
            solver: "Ipopt",
            reason: "SetIntermediateCallback failed".into(),
        });
    }
    let mut g = vec![0.0; asm.m];
    let mut obj = 0.0;
    let mut mult_g = vec![0.0; asm.m];
    let mut mult_x_lower = vec![0.0; asm.n];
    let mut mult_x_upper = vec![0.0; asm.n];
    let user_data = state as *mut CallbackState<'_, '_> as *mut c_void;
    // SAFETY: every array has the size Ipopt expects (x, mult_x_*: n;
    // g, mult_g: m); `user_data` points to `state`, which outlives the call
    // and is only used by the callbacks during it.
    let status = unsafe {
        sys::IpoptSolve(
            problem.0,
            x.as_mut_ptr(),
            g.as_mut_ptr(),
            &mut obj,
            mult_g.as_mut_ptr(),
            mult_x_lower.as_mut_ptr(),
            mult_x_upper.as_mut_ptr(),
            user_data,
        )
    };
    Ok(RawSolve {
        status: status.0,
        mult_g,
        mult_x_lower,
        mult_x_upper,
    })
}
