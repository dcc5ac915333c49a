//! The primal-dual interior-point iteration (see the module docs of
//! [`super`] for the method).
//!
//! Notation: the primal vector is `w = (x, s)` with one slack per
//! constraint row (only the slacks of inequality rows move; an equality
//! row's slack is its bound, a free row is ignored), the constraints are
//! `c(w) = g(x) - s = 0`, `y` their multipliers and `zl`, `zu` the
//! multipliers of the bounds of `w`. All quantities are of the scaled
//! problem.

// Index loops over parallel arrays (w, bounds, multipliers, steps) read
// better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use super::kkt::{Kkt, max_abs};
use super::ldl::Inertia;
use super::nlp::Nlp;
use super::{InteriorPointSettings, ResolvedWarmStart};
use crate::MuStrategy;
use crate::assembly::{EvalFailure, EvalFailureKind, EvalStage};
use crate::result::IterationInfo;
use crate::solvers::finish::FailureLog;
use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// A line of the console log (`print_level`) on stdout. A failed write (a
/// closed pipe) is ignored: the log must not end or panic the solve.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

// Ipopt's defaults (Wächter & Biegler 2006, and the Ipopt options).
const KAPPA_EPS: f64 = 10.0;
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
const TAU_MIN: f64 = 0.99;
const KAPPA_SIGMA: f64 = 1e10;
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const DELTA_SWITCH: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const ETA_PHI: f64 = 1e-8;
const ALPHA_MIN_FRAC: f64 = 0.05;
const MAX_SOC: usize = 4;
const KAPPA_SOC: f64 = 0.99;
const KAPPA_D: f64 = 1e-5;
const S_MAX: f64 = 100.0;
const BOUND_RELAX: f64 = 1e-8;
const MU_MIN: f64 = 1e-11;
/// The adaptive mu is at most this times the average complementarity
/// at the start (Ipopt's `mu_max_fact`), and at most `MU_MAX`.
const MU_MAX_FACT: f64 = 1e3;
const MU_MAX: f64 = 1e5;
const DW_0: f64 = 1e-4;
const DW_MIN: f64 = 1e-20;
const DW_MAX: f64 = 1e40;
const KW_MINUS: f64 = 1.0 / 3.0;
const KW_PLUS: f64 = 8.0;
const KW_PLUS_BAR: f64 = 100.0;
const DC_BAR: f64 = 1e-8;
const KAPPA_C: f64 = 0.25;
const KAPPA_RESTO: f64 = 0.9;
const MULT_INIT_MAX: f64 = 1e3;
const BOUND_MULT_RESET: f64 = 1e3;
const SINGULAR_RATIO: f64 = 1e-5;
const ADAPTIVE_KKT_RED: f64 = 0.9999;
const ADAPTIVE_REFS: usize = 4;
const DIVERGING: f64 = 1e20;

/// How the iteration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Status {
    Solved,
    Acceptable,
    Infeasible,
    IterationLimit,
    TimeLimit,
    UserStop,
    RestorationFailed,
    StepTooSmall,
    Diverging,
    StepFailed,
    InvalidNumber,
    InvalidProblem,
    TooFewDegreesOfFreedom,
    Panicked,
}

/// What the iteration returns (multipliers unscaled, Ipopt's signs).
pub(super) struct Output {
    pub status: Status,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub zl: Vec<f64>,
    pub zu: Vec<f64>,
    pub log: Vec<IterationInfo>,
    pub dual_inf: f64,
    pub failures: FailureLog,
    pub fatal: Option<EvalFailure>,
    pub factorizations: usize,
    /// Factorizations made beside another, on the second thread.
    pub paired: usize,
    pub factor_nnz: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Row {
    Eq,
    Ineq,
    Free,
}

enum Search {
    Accepted,
    Restoration,
}

/// The state of one solve.
pub(super) struct Ipm<'a, 'p> {
    set: &'a InteriorPointSettings,
    nlp: Nlp<'a, 'p>,
    callback: &'a mut dyn FnMut(&IterationInfo) -> bool,
    started: Instant,
    n: usize,
    m: usize,
    jr: Vec<usize>,
    jc: Vec<usize>,
    row: Vec<Row>,
    /// Bounds of `w` (infinite where absent; relaxed).
    wl: Vec<f64>,
    wu: Vec<f64>,
    hl: Vec<bool>,
    hu: Vec<bool>,
    /// Entries of `w` that never move: fixed variables, slacks of
    /// equality and free rows.
    fixed: Vec<bool>,
    /// Original variable bounds (to project the final point).
    x_lower: Vec<f64>,
    x_upper: Vec<f64>,
    // Iterate.
    w: Vec<f64>,
    y: Vec<f64>,
    zl: Vec<f64>,
    zu: Vec<f64>,
    f: f64,
    grad: Vec<f64>,
    g: Vec<f64>,
    c: Vec<f64>,
    jac: Vec<f64>,
    hess: Vec<f64>,
    // Trial point.
    wt: Vec<f64>,
    /// The auxiliary unknowns among the variables (`solve_auxiliary` and
    /// some constraint has them; empty otherwise, see the module docs):
    /// the fraction to the boundary of the main line search does not limit
    /// their steps, their solved values are checked instead.
    auxiliary: Vec<bool>,
    /// The rows of the constraints with auxiliary unknowns.
    auxiliary_rows: Vec<bool>,
    /// Scratch: the trial point's variables while the auxiliary unknowns
    /// are solved, and the Lagrangian's gradient over them.
    aux_x: Vec<f64>,
    aux_r: Vec<f64>,
    gt: Vec<f64>,
    ct: Vec<f64>,
    ft: f64,
    // Step.
    dw: Vec<f64>,
    dy: Vec<f64>,
    dzl: Vec<f64>,
    dzu: Vec<f64>,
    saved: [Vec<f64>; 4],
    bg: Vec<f64>,
    rs: Vec<f64>,
    sigma: Vec<f64>,
    jty: Vec<f64>,
    rhs: Vec<f64>,
    sol: Vec<f64>,
    diag_x: Vec<f64>,
    diag_y: Vec<f64>,
    /// `D_x` and `D_y` of a spare trial ([`Ipm::paired_trial`]).
    spare_diagonals: (Vec<f64>, Vec<f64>),
    kkt: Kkt,
    delta_w: f64,
    delta_w_last: f64,
    /// The constraints' convexification of `hess`
    /// ([`Ipm::factorize_with_correction`]).
    hess_convexification: Vec<f64>,
    /// The last iteration's factorization needed the convexified Hessian:
    /// the next one starts from it, until a full step is accepted or the
    /// barrier parameter changes ([`Ipm::factorize_with_correction`]).
    convexify_next: bool,
    /// Inertia-correction trials may be factorized two at a time
    /// ([`Ipm::factorize_with_correction`]): the program allows a second
    /// thread.
    paired_trials: bool,
    /// The last inertia correction needed more than one trial.
    corrected: bool,
    delta_c: f64,
    mu: f64,
    tau: f64,
    filter: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
    iter: usize,
    log: Vec<IterationInfo>,
    last_alpha: f64,
    acceptable_count: usize,
    /// The objective (unscaled) at the previous iterate of the main loop,
    /// for `acceptable_obj_change_tol`.
    last_objective: Option<f64>,
    free_mode: bool,
    kkt_refs: Vec<f64>,
    fixed_mode_ref: f64,
    last_dual_inf: f64,
    /// Restoration: proximal weights and its own bound multipliers.
    dr: Vec<f64>,
    zlr: Vec<f64>,
    zur: Vec<f64>,
    mu_resto: f64,
    /// Restoration: the proximal anchor and weight.
    wr: Vec<f64>,
    zeta_r: f64,
    just_restored: bool,
    mu_max: f64,
}

fn push_into(v: f64, l: f64, u: f64, push: f64, frac: f64) -> f64 {
    let (hl, hu) = (l.is_finite(), u.is_finite());
    let pl = if hu {
        (push * l.abs().max(1.0)).min(frac * (u - l))
    } else {
        push * l.abs().max(1.0)
    };
    let pu = if hl {
        (push * u.abs().max(1.0)).min(frac * (u - l))
    } else {
        push * u.abs().max(1.0)
    };
    let mut v = v;
    if hl && hu && l + pl > u - pu {
        return 0.5 * (l + u);
    }
    if hl {
        v = v.max(l + pl);
    }
    if hu {
        v = v.min(u - pu);
    }
    v
}

fn relax(v: f64, down: bool) -> f64 {
    if !v.is_finite() {
        return v;
    }
    let d = BOUND_RELAX * v.abs().max(1.0);
    if down { v - d } else { v + d }
}

impl<'a, 'p> Ipm<'a, 'p> {
    pub(super) fn new(
        set: &'a InteriorPointSettings,
        nlp: Nlp<'a, 'p>,
        callback: &'a mut dyn FnMut(&IterationInfo) -> bool,
        started: Instant,
    ) -> Self {
        let asm = &*nlp.asm;
        let (n, m) = (asm.n, asm.m);
        let nw = n + m;
        let (auxiliary, auxiliary_rows) = if set.solve_auxiliary && asm.has_auxiliary() {
            (asm.auxiliary_variables.clone(), asm.auxiliary_rows.clone())
        } else {
            (Vec::new(), Vec::new())
        };
        let row: Vec<Row> = (0..m)
            .map(|k| {
                let (l, u) = (asm.g_lower[k], asm.g_upper[k]);
                if l == u {
                    Row::Eq
                } else if l == f64::NEG_INFINITY && u == f64::INFINITY {
                    Row::Free
                } else {
                    Row::Ineq
                }
            })
            .collect();
        let mut fixed = vec![false; nw];
        for i in 0..n {
            fixed[i] = asm.x_lower[i] == asm.x_upper[i];
        }
        for k in 0..m {
            fixed[n + k] = row[k] != Row::Ineq;
        }
        let free_row: Vec<bool> = row.iter().map(|&r| r == Row::Free).collect();
        let kkt = Kkt::new(
            n,
            m,
            (&asm.hess_rows, &asm.hess_cols),
            (&asm.jac_rows, &asm.jac_cols),
            &fixed[..n],
            &free_row,
            set.residual_ratio_max,
        );
        let z = || vec![0.0; nw];
        Self {
            set,
            callback,
            started,
            n,
            m,
            jr: asm.jac_rows.clone(),
            jc: asm.jac_cols.clone(),
            row,
            wl: vec![f64::NEG_INFINITY; nw],
            wu: vec![f64::INFINITY; nw],
            hl: vec![false; nw],
            hu: vec![false; nw],
            fixed,
            x_lower: asm.x_lower.clone(),
            x_upper: asm.x_upper.clone(),
            w: z(),
            y: vec![0.0; m],
            zl: z(),
            zu: z(),
            f: 0.0,
            grad: vec![0.0; n],
            g: vec![0.0; m],
            c: vec![0.0; m],
            jac: vec![0.0; asm.jac_nnz()],
            hess: vec![0.0; asm.hess_nnz()],
            wt: z(),
            aux_x: vec![0.0; if auxiliary.is_empty() { 0 } else { n }],
            aux_r: vec![0.0; if auxiliary.is_empty() { 0 } else { n }],
            auxiliary,
            auxiliary_rows,
            gt: vec![0.0; m],
            ct: vec![0.0; m],
            ft: 0.0,
            dw: z(),
            dy: vec![0.0; m],
            dzl: z(),
            dzu: z(),
            saved: [z(), vec![0.0; m], z(), z()],
            bg: z(),
            rs: vec![0.0; m],
            sigma: z(),
            jty: vec![0.0; n],
            rhs: vec![0.0; nw],
            sol: vec![0.0; nw],
            diag_x: vec![0.0; n],
            diag_y: vec![0.0; m],
            spare_diagonals: (Vec::new(), Vec::new()),
            kkt,
            delta_w: 0.0,
            delta_w_last: 0.0,
            hess_convexification: Vec::new(),
            convexify_next: false,
            paired_trials: nlp.asm.parallel,
            corrected: false,
            delta_c: 0.0,
            mu: set.mu_init,
            tau: TAU_MIN.max(1.0 - set.mu_init),
            filter: Vec::new(),
            theta_max: 0.0,
            theta_min: 0.0,
            iter: 0,
            log: Vec::new(),
            last_alpha: f64::NAN,
            acceptable_count: 0,
            last_objective: None,
            free_mode: set.mu_strategy == MuStrategy::Adaptive,
            kkt_refs: Vec::new(),
            fixed_mode_ref: f64::INFINITY,
            last_dual_inf: f64::NAN,
            dr: z(),
            zlr: z(),
            zur: z(),
            mu_resto: 0.0,
            wr: z(),
            zeta_r: 0.0,
            just_restored: false,
            mu_max: MU_MAX,
            nlp,
        }
    }

    /// Runs the method from `x0` (inside the original bounds).
    pub(super) fn run(mut self, x0: &[f64], warm: Option<&ResolvedWarmStart>) -> Output {
        let status = match self.initialize(x0, warm) {
            Ok(()) => self.main_loop(),
            Err(s) => s,
        };
        self.output(status)
    }

    fn stop_for_failure(&self) -> Status {
        if self.nlp.fatal.is_some() {
            Status::Panicked
        } else {
            Status::InvalidNumber
        }
    }

    // ----- set-up ---------------------------------------------------------

    fn initialize(&mut self, x0: &[f64], warm: Option<&ResolvedWarmStart>) -> Result<(), Status> {
        let (n, m) = (self.n, self.m);
        for i in 0..n {
            if self.x_lower[i] > self.x_upper[i] {
                return Err(Status::InvalidProblem);
            }
        }
        let free_x = (0..n).filter(|&i| !self.fixed[i]).count();
        let eq_rows = self.row.iter().filter(|&&r| r == Row::Eq).count();
        if eq_rows > free_x {
            return Err(Status::TooFewDegreesOfFreedom);
        }
        self.w[..n].copy_from_slice(x0);
        // Scaling from the derivatives at the start.
        if !self.nlp.grad(&self.w[..n], &mut self.grad) {
            return Err(self.stop_for_failure());
        }
        if !self.nlp.jac(&self.w[..n], &mut self.jac) {
            return Err(self.stop_for_failure());
        }
        let max_g = self.set.nlp_scaling_max_gradient;
        let gmax = max_abs(&self.grad);
        self.nlp.obj_scale = if gmax > max_g {
            (max_g / gmax).max(1e-8)
        } else {
            1.0
        };
        let mut row_max = vec![0.0f64; m];
        for (e, &r) in self.jr.iter().enumerate() {
            if !self.fixed[self.jc[e]] {
                row_max[r] = row_max[r].max(self.jac[e].abs());
            }
        }
        for k in 0..m {
            self.nlp.row_scale[k] = if row_max[k] > max_g {
                (max_g / row_max[k]).max(1e-8)
            } else {
                1.0
            };
        }
        // Bounds of w, relaxed.
        for i in 0..n {
            if self.fixed[i] {
                continue;
            }
            self.wl[i] = relax(self.x_lower[i], true);
            self.wu[i] = relax(self.x_upper[i], false);
        }
        for k in 0..m {
            let s = self.nlp.row_scale[k];
            let (l, u) = (self.nlp.asm.g_lower[k] * s, self.nlp.asm.g_upper[k] * s);
            match self.row[k] {
                Row::Ineq => {
                    self.wl[n + k] = relax(l, true);
                    self.wu[n + k] = relax(u, false);
                }
                Row::Eq => self.w[n + k] = l,
                Row::Free => {}
            }
        }
        for i in 0..n + m {
            self.hl[i] = !self.fixed[i] && self.wl[i].is_finite();
            self.hu[i] = !self.fixed[i] && self.wu[i].is_finite();
        }
        // Starting point strictly inside the bounds.
        let (push, frac) = match warm {
            Some(_) => (
                self.set.warm_start_bound_push,
                self.set.warm_start_bound_push,
            ),
            None => (self.set.bound_push, self.set.bound_frac),
        };
        for i in 0..n {
            if !self.fixed[i] {
                self.w[i] = push_into(self.w[i], self.wl[i], self.wu[i], push, frac);
            }
        }
        if !self.evaluate_all_at_w() {
            return Err(self.stop_for_failure());
        }
        for k in 0..m {
            if self.row[k] == Row::Ineq {
                self.w[n + k] = push_into(self.g[k], self.wl[n + k], self.wu[n + k], push, frac);
            }
        }
        self.update_c();
        // Multipliers.
        for i in 0..n + m {
            self.zl[i] = if self.hl[i] { 1.0 } else { 0.0 };
            self.zu[i] = if self.hu[i] { 1.0 } else { 0.0 };
        }
        match warm {
            Some(ws) => {
                let so = self.nlp.obj_scale;
                let floor = self.set.warm_start_mult_bound_push;
                for i in 0..n {
                    if self.hl[i] {
                        self.zl[i] = (ws.z_lower[i] * so).max(floor);
                    }
                    if self.hu[i] {
                        self.zu[i] = (ws.z_upper[i] * so).max(floor);
                    }
                }
                for k in 0..m {
                    if self.row[k] == Row::Free {
                        continue;
                    }
                    // y_scaled = y * obj_scale / row_scale.
                    let yk = ws.y[k] * so / self.nlp.row_scale[k];
                    self.y[k] = if yk.is_finite() { yk } else { 0.0 };
                    if self.row[k] == Row::Ineq {
                        // -y - zl + zu = 0 for the slack.
                        let i = n + k;
                        if self.hl[i] {
                            self.zl[i] = (-self.y[k]).max(floor);
                        }
                        if self.hu[i] {
                            self.zu[i] = self.y[k].max(floor);
                        }
                    }
                }
            }
            None => self.least_squares_multipliers(),
        }
        self.set_auxiliary_multipliers();
        let avg = self.average_complementarity();
        if avg > 0.0 {
            self.mu_max = (MU_MAX_FACT * avg).min(MU_MAX);
        }
        let theta0 = self.theta(&self.c);
        self.theta_max = 1e4 * theta0.max(1.0);
        self.theta_min = 1e-4 * theta0.max(1.0);
        Ok(())
    }

    /// Evaluates f, g, gradient and Jacobian at `w` (x part).
    fn evaluate_all_at_w(&mut self) -> bool {
        let x = &self.w[..self.n];
        match self.nlp.f(x) {
            Some(f) => self.f = f,
            None => return false,
        }
        self.nlp.g(x, &mut self.g)
            && self.nlp.grad(x, &mut self.grad)
            && self.nlp.jac(x, &mut self.jac)
    }

    fn update_c(&mut self) {
        let n = self.n;
        for k in 0..self.m {
            self.c[k] = if self.row[k] == Row::Free {
                0.0
            } else {
                self.g[k] - self.w[n + k]
            };
        }
    }

    fn theta(&self, c: &[f64]) -> f64 {
        c.iter().map(|v| v.abs()).sum()
    }

    /// `y` by least squares on the dual equations (kept at zero when
    /// large, as Ipopt does).
    fn least_squares_multipliers(&mut self) {
        let (n, m) = (self.n, self.m);
        if m == 0 {
            return;
        }
        self.jty.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.diag_x[i] = 1.0;
            self.rhs[i] = if self.fixed[i] {
                0.0
            } else {
                -(self.grad[i] - self.zl[i] + self.zu[i])
            };
        }
        for k in 0..m {
            let i = n + k;
            match self.row[k] {
                Row::Ineq => {
                    self.diag_y[k] = 1.0;
                    self.rhs[i] = self.zl[i] - self.zu[i];
                }
                _ => {
                    self.diag_y[k] = 0.0;
                    self.rhs[i] = 0.0;
                }
            }
        }
        self.kkt
            .assemble(None, &self.jac, &self.diag_x, &self.diag_y);
        self.kkt.factorize();
        let ratio = self.kkt.solve(&self.rhs, &mut self.sol);
        let y = &self.sol[n..];
        if ratio > SINGULAR_RATIO || max_abs(y) > MULT_INIT_MAX || y.iter().any(|v| !v.is_finite())
        {
            self.y.iter_mut().for_each(|v| *v = 0.0);
        } else {
            self.y.copy_from_slice(y);
            for k in 0..m {
                if self.row[k] == Row::Free {
                    self.y[k] = 0.0;
                }
            }
        }
    }

    // ----- residuals ------------------------------------------------------

    fn sl(&self, w: &[f64], i: usize) -> f64 {
        w[i] - self.wl[i]
    }

    fn su(&self, w: &[f64], i: usize) -> f64 {
        self.wu[i] - w[i]
    }

    /// `J^T y` into `jty`.
    fn compute_jty(&mut self, y_is_c: bool) {
        self.jty.iter_mut().for_each(|v| *v = 0.0);
        let y = if y_is_c { &self.c } else { &self.y };
        for (e, (&r, &col)) in self.jr.iter().zip(&self.jc).enumerate() {
            self.jty[col] += self.jac[e] * y[r];
        }
    }

    /// Scaled dual infeasibility (without the barrier terms), primal
    /// infeasibility (max norm) and complementarity `max |S z - mu|`.
    fn errors(&mut self, mu: f64) -> (f64, f64, f64) {
        self.compute_jty(false);
        let n = self.n;
        let mut du: f64 = 0.0;
        for i in 0..n {
            if !self.fixed[i] {
                du = du.max((self.grad[i] + self.jty[i] - self.zl[i] + self.zu[i]).abs());
            }
        }
        for k in 0..self.m {
            if self.row[k] == Row::Ineq {
                let i = n + k;
                du = du.max((-self.y[k] - self.zl[i] + self.zu[i]).abs());
            }
        }
        let pr = max_abs(&self.c);
        (du, pr, self.complementarity(mu))
    }

    /// `max |S z - mu|` over the bounds.
    fn complementarity(&self, mu: f64) -> f64 {
        let mut co: f64 = 0.0;
        for i in 0..self.n + self.m {
            if self.hl[i] {
                co = co.max((self.sl(&self.w, i) * self.zl[i] - mu).abs());
            }
            if self.hu[i] {
                co = co.max((self.su(&self.w, i) * self.zu[i] - mu).abs());
            }
        }
        co
    }

    /// Ipopt's `s_d`, `s_c` scaling of the optimality error.
    fn error_scales(&self) -> (f64, f64) {
        let mut zsum = 0.0;
        let mut nz = 0usize;
        for i in 0..self.n + self.m {
            if self.hl[i] {
                zsum += self.zl[i].abs();
                nz += 1;
            }
            if self.hu[i] {
                zsum += self.zu[i].abs();
                nz += 1;
            }
        }
        let ysum: f64 = self.y.iter().map(|v| v.abs()).sum();
        let ny = self.row.iter().filter(|&&r| r != Row::Free).count();
        let sd = if ny + nz > 0 {
            S_MAX.max((ysum + zsum) / (ny + nz) as f64) / S_MAX
        } else {
            1.0
        };
        let sc = if nz > 0 {
            S_MAX.max(zsum / nz as f64) / S_MAX
        } else {
            1.0
        };
        (sd, sc)
    }

    fn optimality_error(&mut self, mu: f64) -> f64 {
        let (du, pr, co) = self.errors(mu);
        let (sd, sc) = self.error_scales();
        (du / sd).max(pr).max(co / sc)
    }

    /// Unscaled largest constraint violation.
    fn unscaled_violation(&self, c: &[f64]) -> f64 {
        c.iter()
            .zip(&self.nlp.row_scale)
            .map(|(v, s)| (v / s).abs())
            .fold(0.0, f64::max)
    }

    /// The barrier function at `w` with objective `f`.
    fn barrier(&self, w: &[f64], f: f64, mu: f64) -> f64 {
        let mut phi = f;
        for i in 0..self.n + self.m {
            if self.hl[i] {
                let s = self.sl(w, i);
                phi -= mu * s.ln();
                if !self.hu[i] {
                    phi += KAPPA_D * mu * s;
                }
            }
            if self.hu[i] {
                let s = self.su(w, i);
                phi -= mu * s.ln();
                if !self.hl[i] {
                    phi += KAPPA_D * mu * s;
                }
            }
        }
        if phi.is_nan() { f64::INFINITY } else { phi }
    }

    /// Gradient of the barrier terms (and of `f` when `with_f`) into `bg`.
    fn barrier_gradient(&mut self, mu: f64, with_f: bool) {
        let n = self.n;
        for i in 0..n + self.m {
            let mut v = if with_f && i < n { self.grad[i] } else { 0.0 };
            if self.hl[i] {
                v -= mu / self.sl(&self.w, i);
                if !self.hu[i] {
                    v += KAPPA_D * mu;
                }
            }
            if self.hu[i] {
                v += mu / self.su(&self.w, i);
                if !self.hl[i] {
                    v -= KAPPA_D * mu;
                }
            }
            self.bg[i] = if self.fixed[i] { 0.0 } else { v };
        }
    }

    // ----- the main loop --------------------------------------------------

    fn main_loop(&mut self) -> Status {
        loop {
            let (du, pr, co) = self.errors(0.0);
            let (sd, sc) = self.error_scales();
            let e0 = (du / sd).max(pr).max(co / sc);
            let so = self.nlp.obj_scale;
            let pr_unscaled = self.unscaled_violation(&self.c);
            self.last_dual_inf = du / so;
            // After a restoration phase its last iteration was reported.
            if !std::mem::take(&mut self.just_restored) && !self.report(false) {
                return self.stopped_by_callback();
            }
            let unscaled_ok = pr_unscaled <= self.set.constr_viol_tol
                && du / so <= self.set.dual_inf_tol
                && co / so <= self.set.compl_inf_tol;
            if e0 <= self.set.tol && unscaled_ok {
                return Status::Solved;
            }
            let objective = self.f / so;
            let change = self.last_objective.replace(objective).map_or(0.0, |last| {
                (objective - last).abs() / objective.abs().max(1.0)
            });
            if e0 <= self.set.acceptable_tol
                && pr_unscaled <= 1e-2
                && co / so <= 1e-2
                && change <= self.set.acceptable_obj_change_tol
            {
                self.acceptable_count += 1;
                if self.acceptable_count >= self.set.acceptable_iter {
                    return Status::Acceptable;
                }
            } else {
                self.acceptable_count = 0;
            }
            if self.iter >= self.set.max_iter {
                return Status::IterationLimit;
            }
            if self.out_of_time() {
                return Status::TimeLimit;
            }
            if max_abs(&self.w[..self.n]) > DIVERGING {
                return Status::Diverging;
            }
            if self.set.mu_strategy == MuStrategy::Adaptive {
                self.adaptive_mode_check(e0);
            }
            if !self.free_mode {
                self.monotone_update(du, pr, e0);
            }
            if !self
                .nlp
                .hess(&self.w[..self.n], 1.0, &self.y, &mut self.hess)
            {
                return self.stop_for_failure();
            }
            self.compute_sigma(None);
            if self.factorize_with_correction(false).is_err() {
                return Status::StepFailed;
            }
            if self.free_mode {
                if !self.newton_step(0.0, false) {
                    return Status::StepFailed;
                }
                self.mu = self.probe_mu();
                self.tau = TAU_MIN.max(1.0 - self.mu);
                self.filter.clear();
            }
            if !self.newton_step(self.mu, false) {
                return Status::StepFailed;
            }
            match self.line_search() {
                Ok(Search::Accepted) => {}
                Ok(Search::Restoration) => {
                    if let Err(s) = self.restoration() {
                        return s;
                    }
                    self.just_restored = true;
                    continue;
                }
                Err(s) => return s,
            }
            self.iter += 1;
        }
    }

    fn out_of_time(&self) -> bool {
        self.set
            .max_wall_time
            .is_some_and(|t| self.started.elapsed().as_secs_f64() > t)
    }

    /// Decreases mu while the barrier problem is solved (Fiacco-McCormick).
    /// `du`, `pr`: the scaled dual and primal infeasibilities, `e0` the
    /// optimality error, all at the current iterate.
    fn monotone_update(&mut self, du: f64, pr: f64, e0: f64) {
        let mu_floor = self.set.tol / 10.0;
        let (sd, sc) = self.error_scales();
        loop {
            let e_mu = (du / sd).max(pr).max(self.complementarity(self.mu) / sc);
            if e_mu > KAPPA_EPS * self.mu || self.mu <= mu_floor {
                break;
            }
            let new = mu_floor.max((KAPPA_MU * self.mu).min(self.mu.powf(THETA_MU)));
            if new >= self.mu {
                break;
            }
            self.mu = new;
            self.tau = TAU_MIN.max(1.0 - self.mu);
            self.filter.clear();
            self.convexify_next = false;
            if self.set.mu_strategy == MuStrategy::Adaptive
                && e_mu <= ADAPTIVE_KKT_RED * self.fixed_mode_ref
                && e0 <= ADAPTIVE_KKT_RED * self.fixed_mode_ref
            {
                // Enough progress in the fixed mode: back to the free mode.
                self.free_mode = true;
                self.kkt_refs.clear();
                break;
            }
        }
    }

    /// The adaptive strategy's globalization: in the free mode, the
    /// optimality error must decrease against the last few accepted
    /// values, or the method switches to the monotone (fixed) mode.
    fn adaptive_mode_check(&mut self, e0: f64) {
        if !self.free_mode {
            return;
        }
        let reference = self.kkt_refs.iter().copied().fold(f64::INFINITY, f64::min);
        if self.kkt_refs.is_empty() || e0 <= ADAPTIVE_KKT_RED * reference {
            self.kkt_refs.push(e0);
            if self.kkt_refs.len() > ADAPTIVE_REFS {
                self.kkt_refs.remove(0);
            }
        } else {
            self.free_mode = false;
            self.fixed_mode_ref = e0;
            self.mu = MU_MIN.max(0.8 * self.average_complementarity());
            self.tau = TAU_MIN.max(1.0 - self.mu);
            self.filter.clear();
        }
    }

    fn average_complementarity(&self) -> f64 {
        let (mut sum, mut count) = (0.0, 0usize);
        for i in 0..self.n + self.m {
            if self.hl[i] {
                sum += self.sl(&self.w, i) * self.zl[i];
                count += 1;
            }
            if self.hu[i] {
                sum += self.su(&self.w, i) * self.zu[i];
                count += 1;
            }
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// Mehrotra's probing: the complementarity after the affine-scaling
    /// step (in `dw`, `dz*`) gives the centering `sigma = (mu_aff /
    /// mu_avg)^3`.
    fn probe_mu(&mut self) -> f64 {
        let avg = self.average_complementarity();
        if avg == 0.0 {
            return MU_MIN;
        }
        let ap = self.max_primal_step(1.0);
        let ad = self.max_dual_step(1.0);
        let (mut sum, mut count) = (0.0, 0usize);
        for i in 0..self.n + self.m {
            if self.hl[i] {
                sum += (self.sl(&self.w, i) + ap * self.dw[i]) * (self.zl[i] + ad * self.dzl[i]);
                count += 1;
            }
            if self.hu[i] {
                sum += (self.su(&self.w, i) - ap * self.dw[i]) * (self.zu[i] + ad * self.dzu[i]);
                count += 1;
            }
        }
        let aff = (sum / count as f64).max(0.0);
        let sigma = (aff / avg).powi(3).min(1.0);
        (sigma * avg).clamp(MU_MIN, self.mu_max.max(MU_MIN))
    }

    // ----- the Newton system ---------------------------------------------

    /// Barrier Hessian `Sigma` from the bound multipliers (`zr`: the
    /// restoration's multipliers instead of the main ones).
    fn compute_sigma(&mut self, resto: Option<()>) {
        for i in 0..self.n + self.m {
            let (zl, zu) = if resto.is_some() {
                (self.zlr[i], self.zur[i])
            } else {
                (self.zl[i], self.zu[i])
            };
            let mut s = 0.0;
            if self.hl[i] {
                s += zl / self.sl(&self.w, i);
            }
            if self.hu[i] {
                s += zu / self.su(&self.w, i);
            }
            self.sigma[i] = s;
        }
    }

    /// The effective diagonal of slack `i` (eliminated from the system).
    fn slack_diag(&self, i: usize, resto: bool) -> f64 {
        self.slack_diag_with(i, resto, self.delta_w)
    }

    /// [`Ipm::slack_diag`] with the Hessian regularization `delta_w`.
    fn slack_diag_with(&self, i: usize, resto: bool, delta_w: f64) -> f64 {
        let prox = if resto {
            self.resto_zeta() * self.dr[i] * self.dr[i]
        } else {
            0.0
        };
        self.sigma[i] + prox + delta_w
    }

    fn resto_zeta(&self) -> f64 {
        self.zeta_r
    }

    /// Adds the gradient of the restoration's proximal term to `bg`.
    fn add_prox_gradient(&mut self) {
        for i in 0..self.n + self.m {
            if !self.fixed[i] {
                self.bg[i] += self.zeta_r * self.dr[i] * self.dr[i] * (self.w[i] - self.wr[i]);
            }
        }
    }

    /// Writes the KKT matrix at the current `delta_w` and `delta_c`: all
    /// of it (`full`), or only its diagonal when the Hessian and the
    /// Jacobian are those of the last full assembly (the further trials of
    /// an inertia correction, the retries of an inaccurate solve).
    fn assemble(&mut self, resto: bool, full: bool) {
        let (mut dx, mut dy) = (
            std::mem::take(&mut self.diag_x),
            std::mem::take(&mut self.diag_y),
        );
        self.diagonals(resto, self.delta_w, &mut dx, &mut dy);
        (self.diag_x, self.diag_y) = (dx, dy);
        if full {
            self.kkt
                .assemble(Some(&self.hess), &self.jac, &self.diag_x, &self.diag_y);
        } else {
            self.kkt.set_diagonal(&self.diag_x, &self.diag_y);
        }
    }

    /// The diagonals `D_x` and `D_y` of the KKT matrix with the Hessian
    /// regularization `delta_w` (and the current `delta_c`).
    fn diagonals(&self, resto: bool, delta_w: f64, dx: &mut [f64], dy: &mut [f64]) {
        let n = self.n;
        let zeta = if resto { self.resto_zeta() } else { 0.0 };
        for ((d, &sigma), &dr) in dx.iter_mut().zip(&self.sigma).zip(&self.dr) {
            *d = sigma + delta_w + zeta * dr * dr;
        }
        let base = if resto { 1.0 } else { 0.0 };
        for (k, d) in dy.iter_mut().enumerate() {
            *d = base
                + self.delta_c
                + if self.row[k] == Row::Ineq {
                    1.0 / self.slack_diag_with(n + k, resto, delta_w)
                } else {
                    0.0
                };
        }
    }

    /// Factorizes with Ipopt's inertia correction: `delta_w` is raised
    /// until the inertia is `(n, m)`; a numerically singular matrix first
    /// gets `delta_c > 0`.
    ///
    /// The first trial is `delta_w = 0` until a correction has been needed;
    /// from then on it is `max(delta_w_min, kappa_w^- delta_w_last)` (as
    /// Ipopt does once it considers the Hessian degenerate), so an
    /// iteration whose Hessian is again indefinite does not spend a
    /// factorization on the unperturbed matrix. A first trial with the
    /// right inertia is kept (no refactorization), and the last successful
    /// `delta_w` is remembered.
    ///
    /// A program whose constraints offer a Hessian convexification
    /// ([`crate::Evaluator::hessian_convexification`];
    /// [`crate::InteriorPointSettings::convexify`]) is treated differently
    /// outside the restoration phase: the first trial is the exact Hessian
    /// with `delta_w = 0`; when its inertia is wrong, the constraints'
    /// convexification terms are added to it (the negative curvature of
    /// each constraint's reduced Hessian removed where it is, instead of
    /// shifting every direction by `delta_w`), and only if that inertia is
    /// wrong too does `delta_w` grow, from the remembered one. After an
    /// iteration that needed the convexification, the next one starts from
    /// it (one factorization instead of two), until a step of length 1 is
    /// accepted or the barrier parameter changes: then the exact Hessian
    /// is tried first again.
    ///
    /// Trials after the first (and the first, when the last correction
    /// needed more than one) are factorized two at a time when a second
    /// thread is awake ([`Ipm::paired_trial`]): the trial on the calling
    /// thread, the one that would follow it on the other. A trial whose
    /// factorization was made that way is not factorized again. Each
    /// factorization is bitwise the sequential one, so the sequence of
    /// trials, and the iterates, do not change.
    fn factorize_with_correction(&mut self, resto: bool) -> Result<(), ()> {
        let mut convexify = !resto && self.set.convexify && self.nlp.asm.convexifiable;
        self.delta_w = if self.delta_w_last > 0.0 && !convexify {
            DW_MIN.max(KW_MINUS * self.delta_w_last)
        } else {
            0.0
        };
        self.delta_c = 0.0;
        let mut used = false;
        if convexify && self.convexify_next && self.convexify_hessian() {
            convexify = false;
            used = true;
        }
        let mut full = true;
        // The next trial's factorization, made beside the last one: its
        // `delta_w`, `delta_c` and inertia.
        let mut spare: Option<(f64, f64, Inertia)> = None;
        let mut trials = 0;
        loop {
            let inertia = match spare.take() {
                Some((dw, dc, inertia)) if (dw, dc) == (self.delta_w, self.delta_c) && !full => {
                    self.kkt.adopt_spare();
                    inertia
                }
                _ => {
                    self.assemble(resto, std::mem::take(&mut full));
                    let pair = self.paired_trial(resto, trials, convexify);
                    match pair {
                        Some((dw, first, second)) => {
                            spare = Some((dw, self.delta_c, second));
                            first
                        }
                        None => self.kkt.factorize(),
                    }
                }
            };
            trials += 1;
            let right = self.kkt.inertia_is_right(inertia);
            if right && inertia.replaced == 0 {
                break;
            }
            if inertia.replaced > 0 && self.delta_c == 0.0 {
                self.delta_c = DC_BAR * self.mu.powf(KAPPA_C);
                if right {
                    continue;
                }
            }
            if right && self.delta_w > 0.0 {
                break;
            }
            if std::mem::take(&mut convexify) && self.convexify_hessian() {
                used = true;
                full = true;
                continue;
            }
            self.increase_delta_w()?;
        }
        if !resto {
            self.convexify_next = used;
        }
        self.corrected = trials > 1;
        if self.delta_w > 0.0 {
            self.delta_w_last = self.delta_w;
        }
        Ok(())
    }

    /// Factorizes the assembled trial and, beside it on the second thread,
    /// the trial that follows it when its inertia is wrong
    /// ([`Ipm::next_delta_w`], the same `delta_c`): returns that trial's
    /// `delta_w` and the two inertias. Done for a trial after the first
    /// one of an iteration, or for the first one when the last correction
    /// needed more than one; not while a convexification is still to be
    /// tried (it would come first), and `None` (nothing factorized) when
    /// the program or the machine has no second thread for it. The
    /// iterates are the same either way: a spare is used only for the
    /// trial it was made for.
    fn paired_trial(
        &mut self,
        resto: bool,
        trials: usize,
        convexify: bool,
    ) -> Option<(f64, Inertia, Inertia)> {
        if !self.paired_trials || convexify || (trials == 0 && !self.corrected) {
            return None;
        }
        let dw = self.next_delta_w();
        if dw > DW_MAX {
            return None;
        }
        let (mut dx, mut dy) = std::mem::take(&mut self.spare_diagonals);
        dx.resize(self.n, 0.0);
        dy.resize(self.m, 0.0);
        self.diagonals(resto, dw, &mut dx, &mut dy);
        let pair = self.kkt.factorize_pair(&dx, &dy);
        self.spare_diagonals = (dx, dy);
        pair.map(|(first, second)| (dw, first, second))
    }

    /// Adds the constraints' convexification to `hess`; false (and `hess`
    /// as it was) when its evaluation failed.
    fn convexify_hessian(&mut self) -> bool {
        let mut c = std::mem::take(&mut self.hess_convexification);
        c.resize(self.hess.len(), 0.0);
        let ok = self.nlp.convexification(&self.w[..self.n], &self.y, &mut c);
        if ok {
            self.hess.iter_mut().zip(&c).for_each(|(h, &d)| *h += d);
            if self.set.print_level >= 3 {
                say!("    inertia correction: convexified Hessian");
            }
        }
        self.hess_convexification = c;
        ok
    }

    /// The `delta_w` of the inertia-correction trial after the current one.
    fn next_delta_w(&self) -> f64 {
        if self.delta_w == 0.0 {
            if self.delta_w_last == 0.0 {
                DW_0
            } else {
                DW_MIN.max(KW_MINUS * self.delta_w_last)
            }
        } else if self.delta_w_last == 0.0 {
            KW_PLUS_BAR * self.delta_w
        } else {
            KW_PLUS * self.delta_w
        }
    }

    fn increase_delta_w(&mut self) -> Result<(), ()> {
        self.delta_w = self.next_delta_w();
        if self.set.print_level >= 3 {
            say!("    inertia correction: delta_w = {:.2e}", self.delta_w);
        }
        if self.delta_w > DW_MAX {
            Err(())
        } else {
            Ok(())
        }
    }

    /// Solves for the step with barrier parameter `mu`, of the main
    /// problem or (`resto`) of the restoration problem. Retries with more
    /// regularization when the solve is inaccurate. Writes `dw`, `dy`,
    /// `dzl`, `dzu`.
    fn newton_step(&mut self, mu: f64, resto: bool) -> bool {
        for _attempt in 0..8 {
            if self.solve_step(mu, false, resto) {
                return true;
            }
            // Numerically singular: regularize more and refactorize.
            if self.delta_c == 0.0 {
                self.delta_c = DC_BAR * self.mu.powf(KAPPA_C);
            } else if self.increase_delta_w().is_err() {
                return false;
            }
            self.assemble(resto, false);
            self.kkt.factorize();
        }
        false
    }

    /// One solve of the Newton system; false when inaccurate.
    fn solve_step(&mut self, mu: f64, soc: bool, resto: bool) -> bool {
        let n = self.n;
        if resto {
            self.barrier_gradient(mu, false);
            self.add_prox_gradient();
        } else {
            self.barrier_gradient(mu, true);
            self.compute_jty(false);
        }
        for i in 0..n {
            self.rhs[i] = if self.fixed[i] {
                0.0
            } else if resto {
                -self.bg[i]
            } else {
                -(self.bg[i] + self.jty[i])
            };
        }
        for k in 0..self.m {
            let i = n + k;
            let ck = if soc { self.ct[k] } else { self.c[k] };
            match self.row[k] {
                Row::Ineq => {
                    let r = if resto {
                        self.bg[i]
                    } else {
                        self.bg[i] - self.y[k]
                    };
                    self.rs[k] = r;
                    self.rhs[i] = -ck - r / self.slack_diag(i, resto);
                }
                Row::Eq => self.rhs[i] = -ck,
                Row::Free => self.rhs[i] = 0.0,
            }
        }
        let ratio = self.kkt.solve(&self.rhs, &mut self.sol);
        if ratio.is_nan() || ratio > SINGULAR_RATIO {
            if self.set.print_level >= 3 {
                say!("    inaccurate solve: residual ratio {ratio:.2e}");
            }
            return false;
        }
        self.dw[..n].copy_from_slice(&self.sol[..n]);
        for k in 0..self.m {
            let i = n + k;
            self.dy[k] = self.sol[i];
            self.dw[i] = if self.row[k] == Row::Ineq {
                (self.sol[i] - self.rs[k]) / self.slack_diag(i, resto)
            } else {
                0.0
            };
            if self.row[k] == Row::Free {
                self.dy[k] = 0.0;
            }
        }
        for i in 0..n {
            if self.fixed[i] {
                self.dw[i] = 0.0;
            }
        }
        for i in 0..n + self.m {
            let (zl, zu) = if resto {
                (self.zlr[i], self.zur[i])
            } else {
                (self.zl[i], self.zu[i])
            };
            self.dzl[i] = if self.hl[i] {
                let s = self.sl(&self.w, i);
                (mu - zl * s - zl * self.dw[i]) / s
            } else {
                0.0
            };
            self.dzu[i] = if self.hu[i] {
                let s = self.su(&self.w, i);
                (mu - zu * s + zu * self.dw[i]) / s
            } else {
                0.0
            };
        }
        true
    }

    /// Largest step in `(0, 1]` keeping `w` a fraction `tau` inside its
    /// bounds.
    fn max_primal_step(&self, tau: f64) -> f64 {
        self.max_primal_step_skipping(tau, &[])
    }

    /// [`Ipm::max_primal_step`] over the entries not marked in `skip`.
    fn max_primal_step_skipping(&self, tau: f64, skip: &[bool]) -> f64 {
        let mut a: f64 = 1.0;
        for i in 0..self.n + self.m {
            if skip.get(i).copied().unwrap_or(false) {
                continue;
            }
            let d = self.dw[i];
            if self.hl[i] && d < 0.0 {
                a = a.min(-tau * self.sl(&self.w, i) / d);
            }
            if self.hu[i] && d > 0.0 {
                a = a.min(tau * self.su(&self.w, i) / d);
            }
        }
        a
    }

    fn max_dual_step_of(&self, tau: f64, zl: &[f64], zu: &[f64]) -> f64 {
        let mut a: f64 = 1.0;
        for i in 0..self.n + self.m {
            if self.hl[i] && self.dzl[i] < 0.0 {
                a = a.min(-tau * zl[i] / self.dzl[i]);
            }
            if self.hu[i] && self.dzu[i] < 0.0 {
                a = a.min(-tau * zu[i] / self.dzu[i]);
            }
        }
        a
    }

    fn max_dual_step(&self, tau: f64) -> f64 {
        self.max_dual_step_of(tau, &self.zl, &self.zu)
    }

    // ----- the filter line search ----------------------------------------

    /// Evaluates f and c at `wt`; false on a failed evaluation.
    fn evaluate_trial(&mut self) -> bool {
        let n = self.n;
        let x = &self.wt[..n];
        match self.nlp.f(x) {
            Some(f) => self.ft = f,
            None => return false,
        }
        if !self.nlp.g(x, &mut self.gt) {
            return false;
        }
        for k in 0..self.m {
            self.ct[k] = if self.row[k] == Row::Free {
                0.0
            } else {
                self.gt[k] - self.wt[n + k]
            };
        }
        true
    }

    fn set_trial(&mut self, alpha: f64) {
        for i in 0..self.n + self.m {
            self.wt[i] = self.w[i] + alpha * self.dw[i];
        }
    }

    /// Solves the auxiliary unknowns at the trial point `wt` (module
    /// docs). False when the trial point is to be rejected: the solve
    /// failed, or took an auxiliary unknown closer to a bound than the
    /// fraction to the boundary allows.
    fn solve_auxiliary_at_trial(&mut self) -> bool {
        if self.auxiliary.is_empty() {
            return true;
        }
        let n = self.n;
        self.aux_x.copy_from_slice(&self.wt[..n]);
        match self.nlp.solve_auxiliary(&self.wt[..n], &mut self.aux_x) {
            Some(true) => self.wt[..n].copy_from_slice(&self.aux_x),
            Some(false) => {}
            None => return false,
        }
        let tau = self.tau;
        (0..n).filter(|&i| self.auxiliary[i]).all(|i| {
            let v = self.wt[i];
            (!self.hl[i] || v - self.wl[i] >= (1.0 - tau) * self.sl(&self.w, i))
                && (!self.hu[i] || self.wu[i] - v >= (1.0 - tau) * self.su(&self.w, i))
        })
    }

    /// Sets the multipliers of the rows with auxiliary unknowns so that
    /// the Lagrangian is stationary in those unknowns at `w` (module docs):
    /// `J_z^T y_F = -r`, `r` the gradient over them of the objective, the
    /// other rows and the bound multipliers. A failure leaves `y` as it is.
    fn set_auxiliary_multipliers(&mut self) {
        if self.auxiliary.is_empty() {
            return;
        }
        let n = self.n;
        for i in 0..n {
            self.aux_r[i] = if self.auxiliary[i] {
                self.grad[i] - self.zl[i] + self.zu[i]
            } else {
                0.0
            };
        }
        for (e, (&row, &col)) in self.jr.iter().zip(&self.jc).enumerate() {
            if self.auxiliary[col] && !self.auxiliary_rows[row] {
                self.aux_r[col] += self.jac[e] * self.y[row];
            }
        }
        let x = &self.w[..n];
        self.nlp.auxiliary_multipliers(x, &self.aux_r, &mut self.y);
    }

    fn in_filter(&self, theta: f64, phi: f64) -> bool {
        self.filter.iter().any(|&(t, p)| theta >= t && phi >= p)
    }

    /// Filter acceptance of a trial point; `Some(f_type)` when accepted.
    fn acceptable(
        &self,
        theta_t: f64,
        phi_t: f64,
        (theta0, phi0, dphi): (f64, f64, f64),
        alpha: f64,
    ) -> Option<bool> {
        if theta_t.is_nan()
            || theta_t > self.theta_max
            || !phi_t.is_finite()
            || self.in_filter(theta_t, phi_t)
        {
            return None;
        }
        let slack = 10.0 * f64::EPSILON * phi0.abs();
        let switching =
            dphi < 0.0 && alpha * (-dphi).powf(S_PHI) > DELTA_SWITCH * theta0.powf(S_THETA);
        if switching && theta0 <= self.theta_min {
            (phi_t - phi0 - ETA_PHI * alpha * dphi <= slack).then_some(true)
        } else {
            (theta_t <= (1.0 - GAMMA_THETA) * theta0
                || phi_t - (phi0 - GAMMA_PHI * theta0) <= slack)
                .then_some(false)
        }
    }

    fn save_step(&mut self) {
        self.saved[0].copy_from_slice(&self.dw);
        self.saved[1].copy_from_slice(&self.dy);
        self.saved[2].copy_from_slice(&self.dzl);
        self.saved[3].copy_from_slice(&self.dzu);
    }

    fn restore_step(&mut self) {
        self.dw.copy_from_slice(&self.saved[0]);
        self.dy.copy_from_slice(&self.saved[1]);
        self.dzl.copy_from_slice(&self.saved[2]);
        self.dzu.copy_from_slice(&self.saved[3]);
    }

    fn line_search(&mut self) -> Result<Search, Status> {
        let theta0 = self.theta(&self.c);
        let phi0 = self.barrier(&self.w, self.f, self.mu);
        // bg holds the barrier gradient of the last step computation.
        self.barrier_gradient(self.mu, true);
        let dphi: f64 = self.bg.iter().zip(&self.dw).map(|(g, d)| g * d).sum();
        let reference = (theta0, phi0, dphi);
        let alpha_max = self.max_primal_step_skipping(self.tau, &self.auxiliary);
        let alpha_min = if dphi < 0.0 {
            let mut a = GAMMA_THETA.min(GAMMA_PHI * theta0 / -dphi);
            if theta0 <= self.theta_min {
                a = a.min(DELTA_SWITCH * theta0.powf(S_THETA) / (-dphi).powf(S_PHI));
            }
            ALPHA_MIN_FRAC * a
        } else {
            ALPHA_MIN_FRAC * GAMMA_THETA
        };
        // A tiny step: take it (Ipopt's tiny-step rule).
        let tiny = (0..self.n + self.m)
            .all(|i| self.dw[i].abs() <= 10.0 * f64::EPSILON * (1.0 + self.w[i].abs()));
        let mut alpha = alpha_max;
        let mut first = true;
        loop {
            if !tiny && (alpha < alpha_min || alpha < 1e-16) {
                return self.line_search_failed(theta0);
            }
            self.set_trial(alpha);
            if !self.solve_auxiliary_at_trial() || !self.evaluate_trial() {
                if self.nlp.fatal.is_some() {
                    return Err(Status::Panicked);
                }
                alpha *= 0.5;
                first = false;
                continue;
            }
            let theta_t = self.theta(&self.ct);
            let phi_t = self.barrier(&self.wt, self.ft, self.mu);
            let verdict = if tiny {
                Some(true)
            } else {
                self.acceptable(theta_t, phi_t, reference, alpha)
            };
            if let Some(f_type) = verdict {
                let alpha_z = self.max_dual_step(self.tau);
                return self
                    .accept(alpha, alpha_z, f_type, reference)
                    .map(|_| Search::Accepted);
            }
            if first && theta_t >= theta0 && self.m > 0 {
                if let Some(accepted) = self.second_order_correction(alpha, reference)? {
                    return Ok(accepted);
                }
            }
            first = false;
            alpha *= 0.5;
        }
    }

    fn line_search_failed(&mut self, theta0: f64) -> Result<Search, Status> {
        if self.set.print_level >= 2 {
            say!("    line search failed (theta = {theta0:.2e})");
        }
        let active_rows = self.row.iter().any(|&r| r != Row::Free);
        if !active_rows || theta0 <= 1e-3 * self.set.tol {
            // Nothing to restore: the step cannot make progress.
            let e0 = self.optimality_error(0.0);
            return Err(if e0 <= self.set.acceptable_tol {
                Status::Acceptable
            } else {
                Status::StepTooSmall
            });
        }
        Ok(Search::Restoration)
    }

    /// Ipopt's second-order correction; `Some` when a corrected step is
    /// accepted. `ct` holds the constraints at the first trial point.
    fn second_order_correction(
        &mut self,
        alpha0: f64,
        reference: (f64, f64, f64),
    ) -> Result<Option<Search>, Status> {
        self.save_step();
        let mut theta_old = self.theta(&self.ct);
        // c_soc = alpha c + c(trial), kept in `ct` for the solve.
        let mut csoc: Vec<f64> = (0..self.m)
            .map(|k| alpha0 * self.c[k] + self.ct[k])
            .collect();
        let mut result = None;
        for _ in 0..MAX_SOC {
            self.ct.copy_from_slice(&csoc);
            if !self.solve_step(self.mu, true, false) {
                break;
            }
            let alpha_soc = self.max_primal_step(self.tau);
            self.set_trial(alpha_soc);
            if !self.evaluate_trial() {
                if self.nlp.fatal.is_some() {
                    return Err(Status::Panicked);
                }
                break;
            }
            let theta_t = self.theta(&self.ct);
            let phi_t = self.barrier(&self.wt, self.ft, self.mu);
            if let Some(f_type) = self.acceptable(theta_t, phi_t, reference, alpha0) {
                let alpha_z = self.max_dual_step(self.tau);
                self.accept(alpha_soc, alpha_z, f_type, reference)?;
                result = Some(Search::Accepted);
                break;
            }
            if theta_t > KAPPA_SOC * theta_old {
                break;
            }
            theta_old = theta_t;
            for k in 0..self.m {
                csoc[k] = alpha_soc * csoc[k] + self.ct[k];
            }
        }
        if result.is_none() {
            self.restore_step();
        }
        Ok(result)
    }

    /// Moves to the trial point `wt` (f, g, c already evaluated there).
    fn accept(
        &mut self,
        alpha: f64,
        alpha_z: f64,
        f_type: bool,
        (theta0, phi0, _): (f64, f64, f64),
    ) -> Result<(), Status> {
        if !f_type {
            let entry = ((1.0 - GAMMA_THETA) * theta0, phi0 - GAMMA_PHI * theta0);
            self.filter
                .retain(|&(t, p)| !(t >= entry.0 && p >= entry.1));
            self.filter.push(entry);
        }
        self.w.copy_from_slice(&self.wt);
        self.g.copy_from_slice(&self.gt);
        self.update_c();
        self.f = self.ft;
        for k in 0..self.m {
            self.y[k] += alpha * self.dy[k];
        }
        for i in 0..self.n + self.m {
            self.zl[i] += alpha_z * self.dzl[i];
            self.zu[i] += alpha_z * self.dzu[i];
        }
        self.safeguard_z(false);
        self.last_alpha = alpha;
        if alpha >= 1.0 {
            self.convexify_next = false;
        }
        let x = &self.w[..self.n];
        if !self.nlp.grad(x, &mut self.grad) || !self.nlp.jac(x, &mut self.jac) {
            return Err(self.stop_for_failure());
        }
        self.set_auxiliary_multipliers();
        Ok(())
    }

    /// Keeps every `z_i` within a factor `kappa_sigma` of `mu / s_i`.
    fn safeguard_z(&mut self, resto: bool) {
        let mu = if resto { self.mu_resto } else { self.mu };
        for i in 0..self.n + self.m {
            if self.hl[i] {
                let s = self.sl(&self.w, i);
                let z = if resto {
                    &mut self.zlr[i]
                } else {
                    &mut self.zl[i]
                };
                *z = z.min(KAPPA_SIGMA * mu / s).max(mu / (KAPPA_SIGMA * s));
            }
            if self.hu[i] {
                let s = self.su(&self.w, i);
                let z = if resto {
                    &mut self.zur[i]
                } else {
                    &mut self.zu[i]
                };
                *z = z.min(KAPPA_SIGMA * mu / s).max(mu / (KAPPA_SIGMA * s));
            }
        }
    }

    // ----- feasibility restoration ---------------------------------------

    /// Minimizes `1/2 |c(w)|^2` within the bounds (a barrier method with
    /// Ipopt's proximal term `sqrt(mu)/2 |D_R (w - w_R)|^2`, anchored at the
    /// point where the phase started, re-anchored when only that term
    /// holds the iterate back)
    /// until the constraint violation is reduced enough for the point to
    /// be acceptable to the filter. A stationary point of the violation
    /// that is not feasible is reported as infeasible.
    fn restoration(&mut self) -> Result<(), Status> {
        let theta_start = self.start_restoration();
        let tol_r = self.set.tol.max(1e-10);
        loop {
            if self.iter >= self.set.max_iter {
                return Err(Status::IterationLimit);
            }
            if self.out_of_time() {
                return Err(Status::TimeLimit);
            }
            let (du, mut du_prox, co) = self.restoration_optimality();
            let cmax = max_abs(&self.c);
            if du <= tol_r * cmax.max(1.0) && co <= tol_r {
                if self.unscaled_violation(&self.c) > self.set.constr_viol_tol {
                    return Err(Status::Infeasible);
                }
                // Feasible, but not acceptable to the filter: start over.
                self.filter.clear();
                break;
            }
            if du_prox <= 0.1 * du {
                // Held back by the proximal term only: move its anchor.
                self.wr.copy_from_slice(&self.w);
                du_prox = du;
            }
            self.update_restoration_barrier(du_prox);
            let tau_r = TAU_MIN.max(1.0 - self.mu_resto);
            self.restoration_direction()?;
            let (alpha, alpha_d) = self.restoration_line_search(tau_r)?;
            self.accept_restoration_step(alpha, alpha_d)?;
            let theta = self.theta(&self.c);
            let phi = self.barrier(&self.w, self.f, self.mu);
            if theta <= KAPPA_RESTO * theta_start
                && !self.in_filter(theta, phi)
                && theta <= self.theta_max
            {
                break;
            }
        }
        self.leave_restoration()
    }

    /// Enters the restoration phase at the current point: adds it to the
    /// filter, sets the phase's barrier parameter, proximal weight and
    /// anchor, and its bound multipliers `mu_R / s`; returns the violation
    /// `theta` there.
    fn start_restoration(&mut self) -> f64 {
        let nw = self.n + self.m;
        let theta_start = self.theta(&self.c);
        let phi_start = self.barrier(&self.w, self.f, self.mu);
        self.filter.push((
            (1.0 - GAMMA_THETA) * theta_start,
            phi_start - GAMMA_PHI * theta_start,
        ));
        self.mu_resto = self.mu.max(max_abs(&self.c)).min(1e2);
        self.zeta_r = self.mu.sqrt();
        self.wr.copy_from_slice(&self.w);
        for i in 0..nw {
            self.dr[i] = (1.0 / self.w[i].abs().max(1e-300)).min(1.0);
            self.zlr[i] = if self.hl[i] {
                self.mu_resto / self.sl(&self.w, i)
            } else {
                0.0
            };
            self.zur[i] = if self.hu[i] {
                self.mu_resto / self.su(&self.w, i)
            } else {
                0.0
            };
        }
        theta_start
    }

    /// The optimality errors of the restoration problem at the current
    /// point: the dual infeasibility of `1/2 |c|^2` alone, the same with the
    /// proximal term, and the complementarity (largest `s z`).
    fn restoration_optimality(&mut self) -> (f64, f64, f64) {
        let n = self.n;
        // Stationarity of 1/2 |c|^2 (bg = its gradient).
        self.compute_jty(true);
        let mut du: f64 = 0.0;
        let mut du_prox: f64 = 0.0;
        let mut co: f64 = 0.0;
        for i in 0..n + self.m {
            if self.fixed[i] {
                continue;
            }
            let gi = if i < n { self.jty[i] } else { -self.c[i - n] };
            let r = gi - self.zlr[i] + self.zur[i];
            du = du.max(r.abs());
            let prox = self.zeta_r * self.dr[i] * self.dr[i] * (self.w[i] - self.wr[i]);
            du_prox = du_prox.max((r + prox).abs());
            if self.hl[i] {
                co = co.max(self.sl(&self.w, i) * self.zlr[i]);
            }
            if self.hu[i] {
                co = co.max(self.su(&self.w, i) * self.zur[i]);
            }
        }
        (du, du_prox, co)
    }

    /// The monotone barrier update of the restoration problem, with the
    /// dual infeasibility `du_prox`: while its barrier problem is solved to
    /// `KAPPA_EPS mu_R`, lower `mu_R` (Ipopt's rule, down to `MU_MIN`).
    fn update_restoration_barrier(&mut self, du_prox: f64) {
        loop {
            let mut e: f64 = du_prox;
            for i in 0..self.n + self.m {
                if self.hl[i] {
                    e = e.max((self.sl(&self.w, i) * self.zlr[i] - self.mu_resto).abs());
                }
                if self.hu[i] {
                    e = e.max((self.su(&self.w, i) * self.zur[i] - self.mu_resto).abs());
                }
            }
            if e > KAPPA_EPS * self.mu_resto || self.mu_resto <= MU_MIN {
                break;
            }
            self.mu_resto =
                MU_MIN.max((KAPPA_MU * self.mu_resto).min(self.mu_resto.powf(THETA_MU)));
        }
    }

    /// The restoration step `dw`, `dz`: the KKT system of the restoration
    /// problem (the Hessian `sum_k c_k H_k` of `|c|^2 / 2` without `J^T
    /// J`, which the KKT's constraint rows carry), factorized with inertia
    /// correction.
    fn restoration_direction(&mut self) -> Result<(), Status> {
        let n = self.n;
        let c_copy = std::mem::take(&mut self.c);
        let ok = self.nlp.hess(&self.w[..n], 0.0, &c_copy, &mut self.hess);
        self.c = c_copy;
        if !ok {
            return Err(self.stop_for_failure());
        }
        self.compute_sigma(Some(()));
        if self.factorize_with_correction(true).is_err() || !self.newton_step(self.mu_resto, true) {
            return Err(Status::RestorationFailed);
        }
        Ok(())
    }

    /// Backtracking (Armijo) on the merit `1/2 |c|^2` + proximal term +
    /// barrier from the fraction to the boundary `tau_r`; the trial point
    /// is left in `wt`. Returns the primal and the dual step lengths.
    fn restoration_line_search(&mut self, tau_r: f64) -> Result<(f64, f64), Status> {
        let n = self.n;
        // The merit's slope along the step.
        self.barrier_gradient(self.mu_resto, false);
        self.add_prox_gradient();
        self.compute_jty(true);
        let mut dpsi = 0.0;
        for i in 0..n + self.m {
            if self.fixed[i] {
                continue;
            }
            let gi = if i < n { self.jty[i] } else { -self.c[i - n] };
            dpsi += (gi + self.bg[i]) * self.dw[i];
        }
        let psi0 = self.resto_merit(&self.c, &self.w);
        let alpha_d = self.max_dual_step_of(tau_r, &self.zlr, &self.zur);
        let mut alpha = self.max_primal_step(tau_r);
        loop {
            if alpha < 1e-14 {
                return Err(Status::RestorationFailed);
            }
            self.set_trial(alpha);
            if self.evaluate_trial() {
                let psi = self.resto_merit(&self.ct, &self.wt);
                if psi - psi0 <= 1e-4 * alpha * dpsi + 10.0 * f64::EPSILON * psi0.abs() {
                    return Ok((alpha, alpha_d));
                }
            } else if self.nlp.fatal.is_some() {
                return Err(Status::Panicked);
            }
            alpha *= 0.5;
        }
    }

    /// Moves to the trial point (primal step `alpha`, the restoration's
    /// bound multipliers by `alpha_d`), evaluates the Jacobian there and
    /// reports the iteration.
    fn accept_restoration_step(&mut self, alpha: f64, alpha_d: f64) -> Result<(), Status> {
        let n = self.n;
        self.w.copy_from_slice(&self.wt);
        self.g.copy_from_slice(&self.gt);
        self.update_c();
        self.f = self.ft;
        for i in 0..n + self.m {
            self.zlr[i] += alpha_d * self.dzl[i];
            self.zur[i] += alpha_d * self.dzu[i];
        }
        self.safeguard_z(true);
        self.last_alpha = alpha;
        if !self.nlp.jac(&self.w[..n], &mut self.jac) {
            return Err(self.stop_for_failure());
        }
        self.iter += 1;
        self.last_dual_inf = f64::NAN;
        if !self.report(true) {
            return Err(self.stopped_by_callback());
        }
        Ok(())
    }

    /// Back to the main problem at the restoration's point: its bound
    /// multipliers (reset to 1 when they are too large), the gradient and
    /// least-squares constraint multipliers there.
    fn leave_restoration(&mut self) -> Result<(), Status> {
        let nw = self.n + self.m;
        for i in 0..nw {
            self.zl[i] = self.zlr[i];
            self.zu[i] = self.zur[i];
        }
        if max_abs(&self.zl).max(max_abs(&self.zu)) > BOUND_MULT_RESET {
            for i in 0..nw {
                self.zl[i] = if self.hl[i] { 1.0 } else { 0.0 };
                self.zu[i] = if self.hu[i] { 1.0 } else { 0.0 };
            }
        }
        if !self.nlp.grad(&self.w[..self.n], &mut self.grad) {
            return Err(self.stop_for_failure());
        }
        self.least_squares_multipliers();
        self.set_auxiliary_multipliers();
        self.iter_after_restoration();
        Ok(())
    }

    fn iter_after_restoration(&mut self) {
        self.acceptable_count = 0;
        self.kkt_refs.clear();
    }

    /// `1/2 |c|^2` plus the restoration barrier at `w`.
    fn resto_merit(&self, c: &[f64], w: &[f64]) -> f64 {
        let half: f64 = 0.5 * c.iter().map(|v| v * v).sum::<f64>();
        let mut phi = half;
        for i in 0..self.n + self.m {
            if !self.fixed[i] {
                phi += 0.5 * self.zeta_r * (self.dr[i] * (w[i] - self.wr[i])).powi(2);
            }
            if self.hl[i] {
                phi -= self.mu_resto * self.sl(w, i).ln();
            }
            if self.hu[i] {
                phi -= self.mu_resto * self.su(w, i).ln();
            }
        }
        if phi.is_nan() { f64::INFINITY } else { phi }
    }

    // ----- reporting ------------------------------------------------------

    /// Why [`Ipm::report`] stopped the solve: the user's callback panicked
    /// or asked to stop.
    fn stopped_by_callback(&self) -> Status {
        if self.nlp.fatal.is_some() {
            Status::Panicked
        } else {
            Status::UserStop
        }
    }

    /// Logs the iteration and calls the user's callback; false to stop.
    fn report(&mut self, restoration: bool) -> bool {
        let info = IterationInfo {
            iteration: self.iter,
            objective: self.f / self.nlp.obj_scale,
            primal_infeasibility: self.unscaled_violation(&self.c),
            dual_infeasibility: self.last_dual_inf,
            mu: if restoration { self.mu_resto } else { self.mu },
            alpha_primal: self.last_alpha,
            restoration,
            elapsed: self.started.elapsed(),
        };
        self.log.push(info);
        if self.set.print_level >= 1 {
            if self.iter == 0 {
                say!("iter    objective      inf_pr    inf_du  lg(mu)  lg(rg)  alpha_pr");
            }
            say!(
                "{:4}{} {:14.7e} {:9.2e} {:9.2e} {:7.2} {:>7} {:9.2e}",
                info.iteration,
                if restoration { 'r' } else { ' ' },
                info.objective,
                info.primal_infeasibility,
                info.dual_infeasibility,
                info.mu.log10(),
                if self.delta_w > 0.0 {
                    format!("{:.1}", self.delta_w.log10())
                } else {
                    "-".to_owned()
                },
                info.alpha_primal
            );
        }
        let cb = &mut *self.callback;
        match catch_unwind(AssertUnwindSafe(|| cb(&info))) {
            Ok(go) => go,
            Err(payload) => {
                self.nlp.record(EvalFailure {
                    binding: "<intermediate callback>".into(),
                    stage: EvalStage::CostValue,
                    kind: EvalFailureKind::Panic(crate::assembly::panic_message(payload.as_ref())),
                });
                false
            }
        }
    }

    fn output(mut self, status: Status) -> Output {
        let n = self.n;
        let so = self.nlp.obj_scale;
        let mut x = self.w[..n].to_vec();
        for i in 0..n {
            x[i] = x[i].max(self.x_lower[i]).min(self.x_upper[i]);
        }
        let mut y = vec![0.0; self.m];
        for k in 0..self.m {
            y[k] = self.y[k] * self.nlp.row_scale[k] / so;
        }
        self.compute_jty(false);
        let mut zl = vec![0.0; n];
        let mut zu = vec![0.0; n];
        for i in 0..n {
            if self.fixed[i] {
                let r = (self.grad[i] + self.jty[i]) / so;
                if r.is_finite() {
                    zl[i] = r.max(0.0);
                    zu[i] = (-r).max(0.0);
                }
            } else {
                zl[i] = self.zl[i] / so;
                zu[i] = self.zu[i] / so;
            }
        }
        Output {
            status,
            x,
            y,
            zl,
            zu,
            log: self.log,
            dual_inf: self.last_dual_inf,
            failures: self.nlp.failures,
            fatal: self.nlp.fatal,
            factorizations: self.kkt.factorizations,
            paired: self.kkt.paired,
            factor_nnz: self.kkt.factor_nnz(),
        }
    }
}
