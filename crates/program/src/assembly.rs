//! Assembly of the global sparse derivatives from the per-binding ones.
//!
//! Solvers see one problem `min f(x)  s.t.  g_L <= g(x) <= g_U,
//! x_L <= x <= x_U` with `f` the sum of the costs and `g` the stacked rows
//! of every non-box constraint. [`Assembly::new`] builds, once per solve:
//!
//! - the global Jacobian pattern of `g`: the union of every binding's local
//!   pattern mapped to global `(row, variable)`, sorted and with duplicates
//!   merged (a binding that lists a variable twice contributes one entry);
//! - the lower triangle of the Hessian of the Lagrangian
//!   `sigma * f + sum_k lambda_k g_k`, likewise;
//! - per binding, the map from each local entry to its global slot, and the
//!   scratch buffers the evaluations write into.
//!
//! The evaluations ([`Assembly::objective`], [`Assembly::constraints`],
//! [`Assembly::jacobian_values`], [`Assembly::hessian_values`], ...) then
//! gather each binding's variables, call its evaluator, check the output is
//! finite and scatter-add into the global arrays, without allocating
//! (but for rayon's job of an evaluation on two threads, below). A
//! panic in an evaluator is caught here and reported with the binding's
//! name, so it never reaches a solver's C code.
//!
//! # Evaluation on two threads
//!
//! A constraint evaluation (values, Jacobian, Hessian, and the auxiliary
//! passes below) may be shared by the calling thread and a second one:
//! the bindings are cut into chunks of about equal work (local Jacobian
//! and Hessian entries), each thread takes the next chunk nobody has taken
//! until none is left, and evaluates each binding into its own buffers;
//! then the buffers are added into the global arrays in binding order, as
//! a sequential evaluation adds them, so the sums, and the solver's
//! iterates, are bitwise the same, and a failure is that of the first
//! failing binding in binding order. An evaluation is shared when the
//! program allows it ([`MathematicalProgram::set_parallel_evaluation`]),
//! the machine has two cores (`RAYON_NUM_THREADS=1` says no), and the last
//! evaluation of the same kind took, sequentially, at least
//! [`PARALLEL_MIN_TIME`] (for a shared one: the sum of its chunks'
//! times). The second thread is kept awake between evaluations
//! (`crates/program/src/eval_thread.rs`): woken from sleep it would
//! start tens of microseconds late. Costs are evaluated sequentially (a
//! trajectory's are few and linear or quadratic).
//!
//! # Auxiliary unknowns
//!
//! A generic constraint may declare some of its inputs auxiliary unknowns
//! ([`crate::Evaluator::auxiliary_inputs`]): [`Assembly::solve_auxiliary`]
//! asks every such binding to solve them for its other inputs, and
//! [`Assembly::auxiliary_multipliers`] for the multipliers of its rows
//! that make the Lagrangian stationary in them; both are constraint passes
//! like the evaluations (split between two threads when long, the
//! results in binding order). An unknown that two bindings declare
//! belongs to the first.

use crate::evaluator::EvalError;
use crate::program::{ConstraintTerm, CostTerm, MathematicalProgram};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Which evaluation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalStage {
    /// The value of a cost.
    CostValue,
    /// The gradient of a cost.
    CostGradient,
    /// The Hessian of a cost.
    CostHessian,
    /// The rows of a constraint.
    ConstraintValue,
    /// The Jacobian of a constraint.
    ConstraintJacobian,
    /// The Hessian of `lambda^T g` of a constraint.
    ConstraintHessian,
    /// The solve of a constraint's auxiliary unknowns
    /// ([`crate::Evaluator::solve_auxiliary`]).
    AuxiliarySolve,
    /// The multipliers of a constraint with auxiliary unknowns
    /// ([`crate::Evaluator::auxiliary_multipliers`]).
    AuxiliaryMultipliers,
}

impl std::fmt::Display for EvalStage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EvalStage::CostValue => "cost value",
            EvalStage::CostGradient => "cost gradient",
            EvalStage::CostHessian => "cost Hessian",
            EvalStage::ConstraintValue => "constraint value",
            EvalStage::ConstraintJacobian => "constraint Jacobian",
            EvalStage::ConstraintHessian => "constraint Hessian",
            EvalStage::AuxiliarySolve => "solve of the auxiliary unknowns",
            EvalStage::AuxiliaryMultipliers => "auxiliary multipliers",
        })
    }
}

/// What went wrong in an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalFailureKind {
    /// The evaluator returned a NaN or an infinity at this output position.
    NonFinite {
        /// Position in the evaluator's output (row, or pattern entry).
        position: usize,
    },
    /// The evaluator returned an [`EvalError`].
    Error(String),
    /// The evaluator panicked.
    Panic(String),
}

/// A failed evaluation of one binding.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalFailure {
    /// The binding's name.
    pub binding: String,
    /// Which evaluation.
    pub stage: EvalStage,
    /// What happened.
    pub kind: EvalFailureKind,
}

impl std::fmt::Display for EvalFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.kind {
            EvalFailureKind::NonFinite { position } => {
                write!(
                    f,
                    "{}: {} is not finite at position {position}",
                    self.binding, self.stage
                )
            }
            EvalFailureKind::Error(m) => write!(f, "{}: {} failed: {m}", self.binding, self.stage),
            EvalFailureKind::Panic(m) => {
                write!(f, "{}: {} panicked: {m}", self.binding, self.stage)
            }
        }
    }
}

/// The message of a caught panic.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_owned()
    }
}

/// Calls user code, turning a panic, an error or a non-finite output into an
/// [`EvalFailure`].
pub(crate) fn guarded(
    name: &str,
    stage: EvalStage,
    out: &mut [f64],
    call: impl FnOnce(&mut [f64]) -> Result<(), EvalError>,
) -> Result<(), EvalFailure> {
    let fail = |kind| EvalFailure {
        binding: name.to_owned(),
        stage,
        kind,
    };
    match catch_unwind(AssertUnwindSafe(|| call(&mut *out))) {
        Err(payload) => Err(fail(EvalFailureKind::Panic(panic_message(
            payload.as_ref(),
        )))),
        Ok(Err(e)) => Err(fail(EvalFailureKind::Error(e.message().to_owned()))),
        Ok(Ok(())) => match out.iter().position(|v| !v.is_finite()) {
            Some(position) => Err(fail(EvalFailureKind::NonFinite { position })),
            None => Ok(()),
        },
    }
}

struct CostSlot {
    binding: usize,
    /// Global slot of each local Hessian entry, with its multiplicity.
    hess_map: Vec<(usize, f64)>,
    /// For generic costs: local gradient pattern columns.
    grad_cols: Vec<usize>,
}

struct ConstraintSlot {
    binding: usize,
    row_offset: usize,
    rows: usize,
    jac_map: Vec<usize>,
    hess_map: Vec<(usize, f64)>,
    /// The binding's auxiliary inputs (local indices,
    /// [`crate::Evaluator::auxiliary_inputs`]).
    auxiliary: Vec<usize>,
}

/// A constraint binding's buffers: its own in an evaluation on two threads
/// (module docs), or the one shared by every binding in a sequential one.
struct Scratch {
    /// The binding's inputs, gathered from `x`.
    x: Vec<f64>,
    /// Its multipliers (Hessian evaluations), or its share of the
    /// Lagrangian's gradient ([`Assembly::auxiliary_multipliers`]).
    lambda: Vec<f64>,
    /// Its local values: rows, Jacobian or Hessian entries.
    out: Vec<f64>,
    /// The Hessian was evaluated (it is skipped when all the binding's
    /// multipliers are zero).
    evaluated: bool,
    /// The failure of the last evaluation, if any.
    failure: Option<EvalFailure>,
}

impl Scratch {
    /// Zeroed buffers of the given lengths (inputs, multipliers, local
    /// values).
    fn new((x, lambda, out): (usize, usize, usize)) -> Self {
        Self {
            x: vec![0.0; x],
            lambda: vec![0.0; lambda],
            out: vec![0.0; out],
            evaluated: false,
            failure: None,
        }
    }
}

/// Sequential duration of an evaluation from which the next one of the
/// same kind is shared by two threads (module docs). With the second
/// thread awake a hand-over costs a few microseconds; on freebody, whose
/// evaluations take 10-60 us, every threshold from 0 to 100 us gave the
/// same evaluation time (docs/benchmarks.md, "Evaluation on two threads").
pub const PARALLEL_MIN_TIME: Duration = Duration::from_micros(20);

/// Runs `each` on every constraint slot with its scratch, on the calling
/// thread and the evaluations' second one ([`crate::eval_thread`]): the
/// slots are cut into chunks of about equal work at `bounds` (the first
/// slot of each chunk, then the number of slots), and each thread takes
/// the next chunk nobody has taken until none is left, so a chunk that
/// takes longer than its work suggests, or a thread that starts late, does
/// not leave the other waiting. Returns the sequential duration (the sum
/// of the chunks' times).
fn for_each_slot(
    bounds: &[usize],
    slots: &[ConstraintSlot],
    scratch: &mut [Scratch],
    each: impl Fn(&ConstraintSlot, &mut Scratch) + Sync,
) -> Duration {
    let started = Instant::now();
    // (on the pool's own thread, a nested solve, a chunk handed over could
    // never start)
    let Some(pool) = crate::eval_thread::shareable_pool() else {
        for (slot, sc) in slots.iter().zip(scratch) {
            each(slot, sc);
        }
        return started.elapsed();
    };
    // Each chunk behind a lock that the thread claiming it takes once.
    let mut chunks = Vec::with_capacity(bounds.len().saturating_sub(1));
    let (mut rest, mut rest_sc) = (slots, scratch);
    for w in bounds.windows(2) {
        let (chunk, tail) = rest.split_at(w[1] - w[0]);
        let (chunk_sc, tail_sc) = std::mem::take(&mut rest_sc).split_at_mut(w[1] - w[0]);
        chunks.push(Mutex::new(Some((chunk, chunk_sc))));
        (rest, rest_sc) = (tail, tail_sc);
    }
    let (next, finished, busy) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicU64::new(0));
    let work = || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(chunk) = chunks.get(i) else {
                break;
            };
            // Counted as finished even if `each` unwinds (the evaluators'
            // panics are caught inside it, but a bug here must not leave
            // the other thread waiting forever: the scope re-raises it).
            let _finished = Finished(&finished);
            let t = Instant::now();
            let taken = chunk.lock().unwrap_or_else(|e| e.into_inner()).take();
            if let Some((chunk, chunk_sc)) = taken {
                for (slot, sc) in chunk.iter().zip(chunk_sc) {
                    each(slot, sc);
                }
            }
            let dt = u64::try_from(t.elapsed().as_nanos()).unwrap_or(u64::MAX);
            busy.fetch_add(dt, Ordering::Relaxed);
        }
    };
    crate::eval_thread::handing_over(pool);
    pool.in_place_scope(|scope| {
        let work = &work;
        scope.spawn(move |_| work());
        work();
        // A chunk may still be running on the other thread: wait for it
        // here rather than asleep in the scope's latch, whose wake-up is
        // what the polling thread avoids.
        while finished.load(Ordering::Acquire) < chunks.len() {
            std::hint::spin_loop();
        }
    });
    Duration::from_nanos(busy.load(Ordering::Relaxed))
}

/// Adds one to a count of finished chunks when dropped.
struct Finished<'a>(&'a AtomicUsize);

impl Drop for Finished<'_> {
    fn drop(&mut self) {
        self.0.fetch_add(1, Ordering::Release);
    }
}

/// The evaluator of a constraint slot with auxiliary unknowns.
fn auxiliary_evaluator<'a>(
    prog: &'a MathematicalProgram,
    slot: &ConstraintSlot,
) -> Option<&'a dyn crate::Evaluator> {
    match &prog.constraints[slot.binding].term {
        ConstraintTerm::Generic(f) if !slot.auxiliary.is_empty() => Some(f.as_ref()),
        _ => None,
    }
}

/// The first failure, in binding order, of the slots' last evaluation.
fn first_failure(scratch: &mut [Scratch]) -> Result<(), EvalFailure> {
    match scratch.iter_mut().find_map(|sc| sc.failure.take()) {
        Some(f) => Err(f),
        None => Ok(()),
    }
}

/// Time and number of calls spent in evaluations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EvalStats {
    /// Calls of each kind: objective, gradient, constraints, Jacobian,
    /// Hessian, the solves of the auxiliary unknowns
    /// ([`Assembly::solve_auxiliary`]) and their multipliers
    /// ([`Assembly::auxiliary_multipliers`]).
    pub calls: [u64; 7],
    /// Total time spent in evaluations (user code and assembly).
    pub time: Duration,
    /// Time per kind, in the order of `calls`.
    pub times: [Duration; 7],
}

/// The kinds of evaluation, in the order of [`EvalStats::calls`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Objective,
    Gradient,
    Constraints,
    Jacobian,
    Hessian,
    Auxiliary,
    AuxiliaryMultipliers,
}

impl Kind {
    /// Its index in [`EvalStats::calls`], [`EvalStats::times`] and
    /// `Assembly::last`.
    fn index(self) -> usize {
        self as usize
    }
}

/// The global view of a program that solvers use. See the module docs.
pub struct Assembly<'p> {
    prog: &'p MathematicalProgram,
    /// Number of variables.
    pub n: usize,
    /// Number of constraint rows (bounding boxes excluded).
    pub m: usize,
    /// Variable lower bounds (intersection of every bounding box).
    pub x_lower: Vec<f64>,
    /// Variable upper bounds.
    pub x_upper: Vec<f64>,
    /// Row lower bounds.
    pub g_lower: Vec<f64>,
    /// Row upper bounds.
    pub g_upper: Vec<f64>,
    /// Global Jacobian pattern: row of each entry.
    pub jac_rows: Vec<usize>,
    /// Global Jacobian pattern: column of each entry.
    pub jac_cols: Vec<usize>,
    /// Global Hessian pattern (lower triangle): row of each entry.
    pub hess_rows: Vec<usize>,
    /// Global Hessian pattern: column of each entry.
    pub hess_cols: Vec<usize>,
    /// False when some generic binding has no second derivatives.
    pub hessian_available: bool,
    /// Name of the first binding without second derivatives, if any.
    pub missing_hessian: Option<String>,
    /// Some constraint offers a Hessian convexification
    /// ([`crate::Evaluator::has_hessian_convexification`]).
    pub convexifiable: bool,
    /// The program allows a second thread
    /// ([`MathematicalProgram::set_parallel_evaluation`]) and the machine
    /// has one: the solver may share work of its own with it.
    pub parallel: bool,
    costs: Vec<CostSlot>,
    constraints: Vec<ConstraintSlot>,
    /// One per entry of `constraints`, for the evaluations split between
    /// two threads (empty when `chunks` is `None`).
    scratch: Vec<Scratch>,
    /// The one scratch of the sequential evaluations, as large as the
    /// largest slot's.
    shared: Scratch,
    /// Where the chunks of `constraints` that two threads share start
    /// ([`work_chunks`]; `None`: always sequential).
    chunks: Option<Vec<usize>>,
    /// Per kind of evaluation ([`Kind::index`]; the constraint passes set
    /// theirs, the costs' stay zero): the sequential duration of the last
    /// one (module docs).
    last: [Duration; 7],
    /// The sequential duration from which an evaluation is split.
    threshold: Duration,
    /// The costs' gathered inputs and local values.
    x_local: Vec<f64>,
    y_local: Vec<f64>,
    /// Per variable: an auxiliary unknown of some constraint
    /// ([`Assembly::solve_auxiliary`]).
    pub auxiliary_variables: Vec<bool>,
    /// Per row: a row of a constraint with auxiliary unknowns.
    pub auxiliary_rows: Vec<bool>,
    /// Statistics of the evaluations done so far.
    pub stats: EvalStats,
}

/// Chunks in which two threads share the constraint passes
/// ([`for_each_slot`]).
const CHUNKS: usize = 4;

/// Where the constraint slots are cut for the evaluations on two threads:
/// the first slot of each of up to [`CHUNKS`] chunks of about equal work
/// (local Jacobian and Hessian entries of the generic bindings), then the
/// number of slots; `None` when the evaluations are always sequential
/// (module docs).
fn work_chunks(prog: &MathematicalProgram, slots: &[ConstraintSlot]) -> Option<Vec<usize>> {
    let work = |slot: &ConstraintSlot| match prog.constraints[slot.binding].term {
        ConstraintTerm::Generic(_) => slot.jac_map.len() + slot.hess_map.len(),
        _ => 0,
    };
    let total: usize = slots.iter().map(work).sum();
    if !prog.parallel_evaluation() || total == 0 || !crate::eval_thread::two_cores() {
        return None;
    }
    let mut bounds = vec![0];
    let mut done = 0;
    for (k, slot) in slots.iter().enumerate() {
        done += work(slot);
        // a chunk ends where the work passes the next multiple of total/CHUNKS
        if done * CHUNKS >= bounds.len() * total && k + 1 < slots.len() {
            bounds.push(k + 1);
        }
    }
    bounds.push(slots.len());
    (bounds.len() > 2).then_some(bounds)
}

/// Sorted, deduplicated pattern and the slot of each requested entry.
fn merge_pattern(entries: &[(usize, usize)]) -> (Vec<(usize, usize)>, Vec<usize>) {
    let mut unique: Vec<(usize, usize)> = Vec::with_capacity(entries.len());
    let mut slots = vec![0; entries.len()];
    for i in crate::sparse::sorted_order(entries) {
        if unique.last() != Some(&entries[i]) {
            unique.push(entries[i]);
        }
        slots[i] = unique.len() - 1;
    }
    (unique, slots)
}

/// The global lower-triangle entry of a local Hessian entry, and how often
/// the local entry counts in it: an off-diagonal local entry whose two
/// variables are the same global variable stands for both `(r, c)` and
/// `(c, r)`, so it counts twice.
fn global_lower(vars: &[usize], r: usize, c: usize) -> ((usize, usize), f64) {
    let (gi, gj) = (vars[r], vars[c]);
    let mult = if r != c && gi == gj { 2.0 } else { 1.0 };
    (if gi >= gj { (gi, gj) } else { (gj, gi) }, mult)
}

/// The variables' bounds: on each, the intersection of the bounding-box
/// constraints on it (unbounded without one).
fn variable_bounds(prog: &MathematicalProgram) -> (Vec<f64>, Vec<f64>) {
    let n = prog.num_vars();
    let mut x_lower = vec![f64::NEG_INFINITY; n];
    let mut x_upper = vec![f64::INFINITY; n];
    for con in &prog.constraints {
        if let ConstraintTerm::BoundingBox = con.term {
            for (k, &v) in con.vars.iter().enumerate() {
                x_lower[v] = x_lower[v].max(con.lower[k]);
                x_upper[v] = x_upper[v].min(con.upper[k]);
            }
        }
    }
    (x_lower, x_upper)
}

/// The Jacobian and Hessian entries the bindings ask for, in binding order,
/// before they are merged into the global patterns ([`merge_pattern`]).
#[derive(Default)]
struct Requested {
    /// Jacobian entries (global row and column).
    jac: Vec<(usize, usize)>,
    /// Hessian entries (global, lower triangle).
    hess: Vec<(usize, usize)>,
    /// How often each Hessian entry counts ([`global_lower`]).
    hess_mults: Vec<f64>,
    /// The name of the first binding without second derivatives.
    missing_hessian: Option<String>,
}

/// A cost binding and where its entries are in [`Requested`].
struct PendingCost {
    binding: usize,
    hess: std::ops::Range<usize>,
    /// For generic costs: local gradient pattern columns.
    grad_cols: Vec<usize>,
}

/// A constraint binding (not a bounding box: those are variable bounds),
/// its rows and where its entries are in [`Requested`].
struct PendingConstraint {
    binding: usize,
    row_offset: usize,
    rows: usize,
    jac: std::ops::Range<usize>,
    hess: std::ops::Range<usize>,
}

impl Requested {
    /// Adds the local Hessian entries `local` of a binding on `vars` or,
    /// when it has no second derivatives (`None`), notes its `name`;
    /// returns where its entries are.
    fn hessian(
        &mut self,
        vars: &[usize],
        local: Option<impl IntoIterator<Item = (usize, usize)>>,
        name: &str,
    ) -> std::ops::Range<usize> {
        let start = self.hess.len();
        match local {
            Some(local) => {
                for (r, c) in local {
                    let (e, mult) = global_lower(vars, r, c);
                    self.hess.push(e);
                    self.hess_mults.push(mult);
                }
            }
            None => {
                self.missing_hessian.get_or_insert_with(|| name.to_owned());
            }
        }
        start..self.hess.len()
    }

    /// The costs' Hessian entries (a gradient goes straight to the
    /// variables).
    fn costs(&mut self, prog: &MathematicalProgram) -> Vec<PendingCost> {
        let mut pending = Vec::with_capacity(prog.costs.len());
        for (binding, cost) in prog.costs.iter().enumerate() {
            let (hess, grad_cols) = match &cost.term {
                CostTerm::Linear { .. } => (self.hess.len()..self.hess.len(), Vec::new()),
                CostTerm::Quadratic { q_lower, .. } => {
                    let local = q_lower.iter().map(|&(r, c, _)| (r, c));
                    (
                        self.hessian(&cost.vars, Some(local), &cost.name),
                        Vec::new(),
                    )
                }
                CostTerm::Generic(f) => {
                    let grad_cols = f.jacobian_sparsity().iter().map(|&(_, c)| c).collect();
                    let hess = self.hessian(&cost.vars, f.hessian_sparsity(), &cost.name);
                    (hess, grad_cols)
                }
            };
            pending.push(PendingCost {
                binding,
                hess,
                grad_cols,
            });
        }
        pending
    }

    /// The constraints' Jacobian and Hessian entries, their rows numbered
    /// in binding order, and the rows' bounds (lower, upper).
    fn constraints(
        &mut self,
        prog: &MathematicalProgram,
    ) -> (Vec<PendingConstraint>, Vec<f64>, Vec<f64>) {
        let mut pending = Vec::new();
        let (mut g_lower, mut g_upper) = (Vec::new(), Vec::new());
        for (binding, con) in prog.constraints.iter().enumerate() {
            let row = g_lower.len();
            let jac_start = self.jac.len();
            let hess = match &con.term {
                ConstraintTerm::BoundingBox => continue,
                ConstraintTerm::Linear { a } => {
                    let entries = a.entries().iter().map(|&(r, c, _)| (row + r, con.vars[c]));
                    self.jac.extend(entries);
                    self.hess.len()..self.hess.len()
                }
                ConstraintTerm::Generic(f) => {
                    let entries = f.jacobian_sparsity();
                    self.jac
                        .extend(entries.iter().map(|&(r, c)| (row + r, con.vars[c])));
                    self.hessian(&con.vars, f.hessian_sparsity(), &con.name)
                }
            };
            pending.push(PendingConstraint {
                binding,
                row_offset: row,
                rows: con.rows(),
                jac: jac_start..self.jac.len(),
                hess,
            });
            g_lower.extend_from_slice(&con.lower);
            g_upper.extend_from_slice(&con.upper);
        }
        (pending, g_lower, g_upper)
    }
}

/// The auxiliary inputs a constraint binding declares
/// ([`crate::Evaluator::auxiliary_inputs`]; local indices, sorted, each
/// once).
fn auxiliary_inputs(prog: &MathematicalProgram, binding: usize) -> Vec<usize> {
    let con = &prog.constraints[binding];
    let ConstraintTerm::Generic(f) = &con.term else {
        return Vec::new();
    };
    let mut a = f.auxiliary_inputs();
    a.retain(|&k| k < con.vars.len());
    a.sort_unstable();
    a.dedup();
    a
}

/// Per variable, whether it is an auxiliary unknown, and per row, whether
/// it is a row of a constraint with auxiliary unknowns. An auxiliary
/// unknown belongs to the first binding that declares it: a later one
/// does not write it (its slot's list loses it).
fn mark_auxiliary(
    prog: &MathematicalProgram,
    constraints: &mut [ConstraintSlot],
    m: usize,
) -> (Vec<bool>, Vec<bool>) {
    let mut auxiliary_variables = vec![false; prog.num_vars()];
    let mut auxiliary_rows = vec![false; m];
    for slot in constraints {
        let vars = &prog.constraints[slot.binding].vars;
        slot.auxiliary.retain(|&k| !auxiliary_variables[vars[k]]);
        for &k in &slot.auxiliary {
            auxiliary_variables[vars[k]] = true;
        }
        if !slot.auxiliary.is_empty() {
            auxiliary_rows[slot.row_offset..slot.row_offset + slot.rows].fill(true);
        }
    }
    (auxiliary_variables, auxiliary_rows)
}

/// A constraint binding's buffer lengths ([`Scratch::new`]): inputs,
/// multipliers, local values.
fn buffer_lengths(prog: &MathematicalProgram, slot: &ConstraintSlot) -> (usize, usize, usize) {
    let con = &prog.constraints[slot.binding];
    let multipliers = match con.term {
        ConstraintTerm::Generic(_) => slot.rows.max(slot.auxiliary.len()),
        _ => 0,
    };
    let values = slot.rows.max(slot.jac_map.len()).max(slot.hess_map.len());
    (con.vars.len(), multipliers, values)
}

impl<'p> Assembly<'p> {
    /// Builds the global patterns of `prog`.
    pub fn new(prog: &'p MathematicalProgram) -> Self {
        let n = prog.num_vars();
        let (x_lower, x_upper) = variable_bounds(prog);
        let mut requested = Requested::default();
        let pending_costs = requested.costs(prog);
        let (pending, g_lower, g_upper) = requested.constraints(prog);
        let m = g_lower.len();

        let (jac_pattern, jac_slots) = merge_pattern(&requested.jac);
        let (hess_pattern, hess_slots) = merge_pattern(&requested.hess);
        let hess_map = |r: &std::ops::Range<usize>| {
            r.clone()
                .map(|k| (hess_slots[k], requested.hess_mults[k]))
                .collect::<Vec<_>>()
        };
        // The costs' gather and output buffers: the largest any cost needs
        // (the constraints have their own, see `Scratch`).
        let max_in = prog.costs.iter().map(|c| c.vars.len()).max().unwrap_or(0);
        let max_local = pending_costs
            .iter()
            .map(|p| p.grad_cols.len().max(p.hess.len()))
            .fold(1, usize::max);
        let costs = pending_costs
            .into_iter()
            .map(|p| CostSlot {
                binding: p.binding,
                hess_map: hess_map(&p.hess),
                grad_cols: p.grad_cols,
            })
            .collect();
        let mut constraints = pending
            .into_iter()
            .map(|p| ConstraintSlot {
                binding: p.binding,
                row_offset: p.row_offset,
                rows: p.rows,
                jac_map: jac_slots[p.jac.clone()].to_vec(),
                hess_map: hess_map(&p.hess),
                auxiliary: auxiliary_inputs(prog, p.binding),
            })
            .collect::<Vec<_>>();
        let (auxiliary_variables, auxiliary_rows) = mark_auxiliary(prog, &mut constraints, m);

        let largest = constraints
            .iter()
            .map(|slot| buffer_lengths(prog, slot))
            .fold((0, 0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1), a.2.max(b.2)));
        let chunks = work_chunks(prog, &constraints);
        // Buffers of their own only where the evaluations can split.
        let scratch: Vec<Scratch> = match chunks {
            Some(_) => constraints
                .iter()
                .map(|slot| Scratch::new(buffer_lengths(prog, slot)))
                .collect(),
            None => Vec::new(),
        };
        let shared = Scratch::new(largest);
        let convexifiable = prog.constraints.iter().any(|c| match &c.term {
            ConstraintTerm::Generic(f) => f.has_hessian_convexification(),
            _ => false,
        });
        Self {
            prog,
            n,
            m,
            x_lower,
            x_upper,
            g_lower,
            g_upper,
            jac_rows: jac_pattern.iter().map(|e| e.0).collect(),
            jac_cols: jac_pattern.iter().map(|e| e.1).collect(),
            hess_rows: hess_pattern.iter().map(|e| e.0).collect(),
            hess_cols: hess_pattern.iter().map(|e| e.1).collect(),
            hessian_available: requested.missing_hessian.is_none(),
            missing_hessian: requested.missing_hessian,
            convexifiable,
            parallel: prog.parallel_evaluation() && crate::eval_thread::two_cores(),
            costs,
            constraints,
            scratch,
            shared,
            chunks,
            last: [Duration::ZERO; 7],
            threshold: PARALLEL_MIN_TIME,
            x_local: vec![0.0; max_in],
            y_local: vec![0.0; max_local],
            auxiliary_variables,
            auxiliary_rows,
            stats: EvalStats::default(),
        }
    }

    /// The program assembled.
    pub fn program(&self) -> &'p MathematicalProgram {
        self.prog
    }

    /// True when the constraint evaluations may be split between two
    /// threads (module docs, "Evaluation on two threads"); they are when
    /// they take long enough.
    pub fn evaluates_on_two_threads(&self) -> bool {
        self.chunks.is_some()
    }

    /// Sets the sequential duration from which a constraint evaluation is
    /// split between two threads (default [`PARALLEL_MIN_TIME`]; zero
    /// splits every one, as the tests do). Without effect when
    /// [`Assembly::evaluates_on_two_threads`] is false.
    pub fn with_parallel_threshold(mut self, threshold: Duration) -> Self {
        self.threshold = threshold;
        self
    }

    /// Number of Jacobian nonzeros.
    pub fn jac_nnz(&self) -> usize {
        self.jac_rows.len()
    }

    /// Number of Hessian (lower triangle) nonzeros.
    pub fn hess_nnz(&self) -> usize {
        self.hess_rows.len()
    }

    /// The starting point: the program's initial guess, with unset entries
    /// at zero, moved into the variable bounds.
    pub fn initial_point(&self) -> Vec<f64> {
        self.prog
            .initial_guess()
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let v = if v.is_nan() { 0.0 } else { v };
                v.max(self.x_lower[i]).min(self.x_upper[i])
            })
            .collect()
    }

    /// True when some constraint has auxiliary unknowns.
    pub fn has_auxiliary(&self) -> bool {
        self.constraints.iter().any(|s| !s.auxiliary.is_empty())
    }

    /// Solves every constraint's auxiliary unknowns for the other variables
    /// of `x` ([`crate::Evaluator::solve_auxiliary`]) and writes them into
    /// `solved` (its other entries are left alone; an unknown that two
    /// bindings declare is written by the first). A constraint pass like
    /// the others: long ones are split between two threads. Returns true
    /// when some binding moved its unknowns; a failure (an error, a panic,
    /// a non-finite value) is that of the first failing binding in binding
    /// order.
    pub fn solve_auxiliary(&mut self, x: &[f64], solved: &mut [f64]) -> Result<bool, EvalFailure> {
        self.timed(Kind::Auxiliary, |s| {
            let prog = s.prog;
            let mut changed = false;
            s.constraint_pass(
                Kind::Auxiliary,
                |slot, sc| {
                    sc.evaluated = false;
                    let Some(f) = auxiliary_evaluator(prog, slot) else {
                        return Ok(());
                    };
                    let con = &prog.constraints[slot.binding];
                    let nv = con.vars.len();
                    Self::gather(&mut sc.x[..nv], &con.vars, x);
                    let mut moved = false;
                    guarded(
                        &con.name,
                        EvalStage::AuxiliarySolve,
                        &mut sc.x[..nv],
                        |xl| {
                            moved = f.solve_auxiliary(xl)?;
                            Ok(())
                        },
                    )?;
                    sc.evaluated = moved;
                    Ok(())
                },
                |slot, sc| {
                    if sc.evaluated {
                        let vars = &prog.constraints[slot.binding].vars;
                        for &k in &slot.auxiliary {
                            solved[vars[k]] = sc.x[k];
                        }
                        changed = true;
                    }
                },
            )?;
            Ok(changed)
        })
    }

    /// The multipliers of the rows of the constraints with auxiliary
    /// unknowns ([`crate::Evaluator::auxiliary_multipliers`]) at `x`: `r`
    /// is, per variable, the gradient of the Lagrangian without those rows;
    /// the multipliers are written into their rows of `y` (rows of a
    /// binding that has none are left alone).
    pub fn auxiliary_multipliers(
        &mut self,
        x: &[f64],
        r: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalFailure> {
        self.timed(Kind::AuxiliaryMultipliers, |s| {
            let prog = s.prog;
            s.constraint_pass(
                Kind::AuxiliaryMultipliers,
                |slot, sc| {
                    sc.evaluated = false;
                    let Some(f) = auxiliary_evaluator(prog, slot) else {
                        return Ok(());
                    };
                    let con = &prog.constraints[slot.binding];
                    let nv = con.vars.len();
                    Self::gather(&mut sc.x[..nv], &con.vars, x);
                    let na = slot.auxiliary.len();
                    for (v, &k) in sc.lambda[..na].iter_mut().zip(&slot.auxiliary) {
                        *v = r[con.vars[k]];
                    }
                    let (xl, rz) = (&sc.x[..nv], &sc.lambda[..na]);
                    let mut set = false;
                    let out = &mut sc.out[..slot.rows];
                    guarded(&con.name, EvalStage::AuxiliaryMultipliers, out, |o| {
                        o.fill(0.0);
                        set = f.auxiliary_multipliers(xl, rz, o)?;
                        Ok(())
                    })?;
                    sc.evaluated = set;
                    Ok(())
                },
                |slot, sc| {
                    if sc.evaluated {
                        y[slot.row_offset..slot.row_offset + slot.rows]
                            .copy_from_slice(&sc.out[..slot.rows]);
                    }
                },
            )
        })
    }

    fn gather(x_local: &mut [f64], vars: &[usize], x: &[f64]) {
        for (xl, &v) in x_local.iter_mut().zip(vars) {
            *xl = x[v];
        }
    }

    fn timed<R>(&mut self, kind: Kind, body: impl FnOnce(&mut Self) -> R) -> R {
        let t = Instant::now();
        let r = body(self);
        let dt = t.elapsed();
        self.stats.calls[kind.index()] += 1;
        self.stats.time += dt;
        self.stats.times[kind.index()] += dt;
        r
    }

    /// `f(x)`, the sum of all costs.
    pub fn objective(&mut self, x: &[f64]) -> Result<f64, EvalFailure> {
        self.timed(Kind::Objective, |s| {
            let mut total = 0.0;
            for cost in &s.prog.costs {
                let nv = cost.vars.len();
                Self::gather(&mut s.x_local[..nv], &cost.vars, x);
                let xl = &s.x_local[..nv];
                let mut out = [0.0];
                guarded(&cost.name, EvalStage::CostValue, &mut out, |o| {
                    o[0] = crate::program::eval_cost_term(&cost.term, xl)?;
                    Ok(())
                })?;
                total += out[0];
            }
            Ok(total)
        })
    }

    /// The gradient of `f` at `x`, written into `grad` (length `n`).
    pub fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalFailure> {
        self.timed(Kind::Gradient, |s| {
            grad.iter_mut().for_each(|g| *g = 0.0);
            for slot in &s.costs {
                let cost = &s.prog.costs[slot.binding];
                let nv = cost.vars.len();
                Self::gather(&mut s.x_local[..nv], &cost.vars, x);
                let xl = &s.x_local[..nv];
                match &cost.term {
                    CostTerm::Linear { a, .. } => {
                        for (&v, &ai) in cost.vars.iter().zip(a) {
                            grad[v] += ai;
                        }
                    }
                    CostTerm::Quadratic { q_lower, b, .. } => {
                        for (&v, &bi) in cost.vars.iter().zip(b) {
                            grad[v] += bi;
                        }
                        for &(i, j, q) in q_lower {
                            grad[cost.vars[i]] += q * xl[j];
                            if i != j {
                                grad[cost.vars[j]] += q * xl[i];
                            }
                        }
                    }
                    CostTerm::Generic(f) => {
                        let nnz = slot.grad_cols.len();
                        let out = &mut s.y_local[..nnz];
                        guarded(&cost.name, EvalStage::CostGradient, out, |o| {
                            f.jacobian(xl, o)
                        })?;
                        for (&c, &g) in slot.grad_cols.iter().zip(out.iter()) {
                            grad[cost.vars[c]] += g;
                        }
                    }
                }
            }
            Ok(())
        })
    }

    /// One constraint evaluation of `kind` (values, Jacobian or Hessian):
    /// `eval` fills a slot's scratch (its local values, and
    /// `evaluated`) or fails, `add` adds a filled scratch into the global
    /// arrays. Sequentially, each slot is evaluated into one shared scratch
    /// and added at once; split between two threads (module docs), every
    /// slot first fills its own scratch, then all are added in binding
    /// order. Either way the additions, and the failure reported, are the
    /// same.
    fn constraint_pass(
        &mut self,
        kind: Kind,
        eval: impl Fn(&ConstraintSlot, &mut Scratch) -> Result<(), EvalFailure> + Sync,
        mut add: impl FnMut(&ConstraintSlot, &Scratch),
    ) -> Result<(), EvalFailure> {
        // Shared by two threads when the last one of its kind took long
        // enough (module docs).
        let long = self.last[kind.index()] >= self.threshold;
        match self.chunks.as_deref().filter(|_| long) {
            None => {
                let started = Instant::now();
                for slot in &self.constraints {
                    eval(slot, &mut self.shared)?;
                    add(slot, &self.shared);
                }
                self.last[kind.index()] = started.elapsed();
            }
            Some(bounds) => {
                self.last[kind.index()] =
                    for_each_slot(bounds, &self.constraints, &mut self.scratch, |slot, sc| {
                        sc.failure = eval(slot, sc).err();
                    });
                first_failure(&mut self.scratch)?;
                for (slot, sc) in self.constraints.iter().zip(&self.scratch) {
                    add(slot, sc);
                }
            }
        }
        Ok(())
    }

    /// `g(x)`, every constraint row, written into `g` (length `m`).
    pub fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalFailure> {
        self.timed(Kind::Constraints, |s| {
            let prog = s.prog;
            s.constraint_pass(
                Kind::Constraints,
                |slot, sc| {
                    let con = &prog.constraints[slot.binding];
                    let nv = con.vars.len();
                    Self::gather(&mut sc.x[..nv], &con.vars, x);
                    let (xl, out) = (&sc.x[..nv], &mut sc.out[..slot.rows]);
                    guarded(&con.name, EvalStage::ConstraintValue, out, |o| {
                        crate::program::eval_constraint_term(&con.term, xl, o)
                    })
                },
                |slot, sc| {
                    g[slot.row_offset..slot.row_offset + slot.rows]
                        .copy_from_slice(&sc.out[..slot.rows]);
                },
            )
        })
    }

    /// The values of the global Jacobian (in the order of `jac_rows`,
    /// `jac_cols`).
    pub fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalFailure> {
        self.timed(Kind::Jacobian, |s| {
            let prog = s.prog;
            values.iter_mut().for_each(|v| *v = 0.0);
            s.constraint_pass(
                Kind::Jacobian,
                |slot, sc| {
                    let con = &prog.constraints[slot.binding];
                    if let ConstraintTerm::Generic(f) = &con.term {
                        let nv = con.vars.len();
                        Self::gather(&mut sc.x[..nv], &con.vars, x);
                        let (xl, out) = (&sc.x[..nv], &mut sc.out[..slot.jac_map.len()]);
                        guarded(&con.name, EvalStage::ConstraintJacobian, out, |o| {
                            f.jacobian(xl, o)
                        })?;
                    }
                    Ok(())
                },
                |slot, sc| match &prog.constraints[slot.binding].term {
                    ConstraintTerm::BoundingBox => {}
                    ConstraintTerm::Linear { a } => {
                        for (&k, &(_, _, v)) in slot.jac_map.iter().zip(a.entries()) {
                            values[k] += v;
                        }
                    }
                    ConstraintTerm::Generic(_) => {
                        for (&k, &v) in slot.jac_map.iter().zip(&sc.out) {
                            values[k] += v;
                        }
                    }
                },
            )
        })
    }

    /// The values of the lower triangle of the Hessian of the Lagrangian
    /// `sigma * f + lambda^T g` (in the order of `hess_rows`, `hess_cols`).
    pub fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalFailure> {
        self.hessian_pass(x, sigma, lambda, values, false)
    }

    /// The sum of the constraints' Hessian convexifications
    /// ([`crate::Evaluator::hessian_convexification`]) at `x` with
    /// multipliers `lambda`, in the order of `hess_rows`, `hess_cols`: a
    /// positive semidefinite term to add to [`Assembly::hessian_values`].
    /// It counts as a Hessian evaluation in [`Assembly::stats`] (and may be
    /// split between two threads like one).
    pub fn convexification_values(
        &mut self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalFailure> {
        self.hessian_pass(x, 0.0, lambda, values, true)
    }

    /// The Hessian of the Lagrangian, or with `convexify` the
    /// constraints' convexification terms alone (no costs).
    fn hessian_pass(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
        convexify: bool,
    ) -> Result<(), EvalFailure> {
        self.timed(Kind::Hessian, |s| {
            values.iter_mut().for_each(|v| *v = 0.0);
            let costs = if convexify {
                &s.costs[..0]
            } else {
                &s.costs[..]
            };
            for slot in costs {
                let cost = &s.prog.costs[slot.binding];
                match &cost.term {
                    CostTerm::Linear { .. } => {}
                    CostTerm::Quadratic { q_lower, .. } => {
                        for (&(k, mult), &(_, _, q)) in slot.hess_map.iter().zip(q_lower) {
                            values[k] += sigma * mult * q;
                        }
                    }
                    CostTerm::Generic(f) => {
                        if sigma == 0.0 {
                            continue;
                        }
                        let nv = cost.vars.len();
                        Self::gather(&mut s.x_local[..nv], &cost.vars, x);
                        let xl = &s.x_local[..nv];
                        let out = &mut s.y_local[..slot.hess_map.len()];
                        let one = [sigma];
                        guarded(&cost.name, EvalStage::CostHessian, out, |o| {
                            f.hessian(xl, &one, o)
                        })?;
                        for (&(k, mult), &v) in slot.hess_map.iter().zip(out.iter()) {
                            values[k] += mult * v;
                        }
                    }
                }
            }
            let prog = s.prog;
            s.constraint_pass(
                Kind::Hessian,
                |slot, sc| {
                    let con = &prog.constraints[slot.binding];
                    sc.evaluated = false;
                    let ConstraintTerm::Generic(f) = &con.term else {
                        return Ok(());
                    };
                    if convexify && !f.has_hessian_convexification() {
                        return Ok(());
                    }
                    let lam = &lambda[slot.row_offset..slot.row_offset + slot.rows];
                    if lam.iter().all(|&l| l == 0.0) {
                        return Ok(());
                    }
                    let nv = con.vars.len();
                    Self::gather(&mut sc.x[..nv], &con.vars, x);
                    sc.lambda[..slot.rows].copy_from_slice(lam);
                    let (xl, ll) = (&sc.x[..nv], &sc.lambda[..slot.rows]);
                    let out = &mut sc.out[..slot.hess_map.len()];
                    guarded(&con.name, EvalStage::ConstraintHessian, out, |o| {
                        if convexify {
                            f.hessian_convexification(xl, ll, o)
                        } else {
                            f.hessian(xl, ll, o)
                        }
                    })?;
                    sc.evaluated = true;
                    Ok(())
                },
                |slot, sc| {
                    if sc.evaluated {
                        for (&(k, mult), &v) in slot.hess_map.iter().zip(&sc.out) {
                            values[k] += mult * v;
                        }
                    }
                },
            )
        })
    }

    /// The rows of constraint binding `index` within `g` (`None` for a
    /// bounding box, which has no rows in `g`).
    pub fn constraint_rows(&self, index: usize) -> Option<std::ops::Range<usize>> {
        self.constraints
            .iter()
            .find(|s| s.binding == index)
            .map(|s| s.row_offset..s.row_offset + s.rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slots(n: usize) -> (Vec<ConstraintSlot>, Vec<Scratch>) {
        let slots = (0..n)
            .map(|k| ConstraintSlot {
                binding: k,
                row_offset: k,
                rows: 1,
                jac_map: Vec::new(),
                hess_map: Vec::new(),
                auxiliary: Vec::new(),
            })
            .collect();
        (slots, (0..n).map(|_| Scratch::new((1, 1, 1))).collect())
    }

    /// Every slot is visited once, whichever thread takes its chunk.
    #[test]
    fn every_slot_is_evaluated_once() {
        let (slots, mut scratch) = slots(37);
        let bounds = [0, 5, 17, 30, 37];
        for _ in 0..50 {
            for_each_slot(&bounds, &slots, &mut scratch, |slot, sc| {
                sc.out[0] += slot.binding as f64 + 1.0;
            });
        }
        for (k, sc) in scratch.iter().enumerate() {
            assert_eq!(sc.out[0], 50.0 * (k as f64 + 1.0));
        }
    }

    /// A panic that escapes the closure on the second thread (the
    /// evaluators' own are caught inside it) reaches the caller instead of
    /// leaving it waiting for the chunk that never finished.
    #[test]
    fn a_panic_on_the_second_thread_reaches_the_caller() {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let (slots, mut scratch) = slots(8);
            let bounds = [0, 2, 4, 6, 8];
            // Slow chunks, so that the second thread takes some; until it
            // has once.
            for _ in 0..20 {
                let r = catch_unwind(AssertUnwindSafe(|| {
                    for_each_slot(&bounds, &slots, &mut scratch, |_, _| {
                        std::thread::sleep(Duration::from_millis(2));
                        assert!(rayon::current_thread_index().is_none(), "a bug");
                    })
                }));
                if r.is_err() {
                    let _ = tx.send(true);
                    return;
                }
            }
            let _ = tx.send(false);
        });
        let seen = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("the caller still waits for a chunk that panicked");
        assert!(seen, "the second thread took no chunk in 20 evaluations");
    }
}
