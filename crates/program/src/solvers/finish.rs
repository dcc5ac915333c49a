//! What every backend does after its solver returns: evaluate the bindings
//! at the returned point and build the [`MathematicalProgramResult`].

use crate::assembly::{Assembly, EvalFailure, EvalStage, guarded};
use crate::program::{ConstraintTerm, eval_constraint_term};
use crate::result::{
    ConstraintReport, IterationInfo, MathematicalProgramResult, SolutionResult, SolverDetails,
};
use crate::solvers::SolverId;
use std::time::Instant;

/// At most this many failed evaluations are kept in the details.
pub(crate) const MAX_KEPT_FAILURES: usize = 100;

/// Failed evaluations seen during a solve.
#[derive(Default)]
pub(crate) struct FailureLog {
    pub kept: Vec<EvalFailure>,
    pub count: usize,
}

impl FailureLog {
    pub fn record(&mut self, f: EvalFailure) {
        self.count += 1;
        if self.kept.len() < MAX_KEPT_FAILURES {
            self.kept.push(f);
        }
    }
}

/// The raw outcome of a backend's solve.
pub(crate) struct RawOutcome {
    pub solver: SolverId,
    pub status: SolutionResult,
    pub status_code: i32,
    pub status_name: &'static str,
    pub x: Vec<f64>,
    /// Row multipliers (length m), if the solver has them.
    pub mult_g: Option<Vec<f64>>,
    pub mult_x_lower: Vec<f64>,
    pub mult_x_upper: Vec<f64>,
    pub iterations: usize,
    pub iteration_log: Vec<IterationInfo>,
    pub dual_infeasibility: f64,
    pub exact_hessian: bool,
    pub algorithm: String,
    pub failures: FailureLog,
    pub started: Instant,
}

/// Evaluates every constraint at the returned point and assembles the
/// result. Evaluations that fail here give NaN rows (reported as violated)
/// and are added to the failure log.
pub(crate) fn finish(asm: &mut Assembly<'_>, mut raw: RawOutcome) -> MathematicalProgramResult {
    let prog = asm.program();
    let x = &raw.x;
    let mut worst: f64 = 0.0;
    for (i, &xi) in x.iter().enumerate() {
        worst = worst.max(asm.x_lower[i] - xi).max(xi - asm.x_upper[i]);
    }
    let mut reports = Vec::with_capacity(prog.constraints.len());
    for (index, con) in prog.constraints.iter().enumerate() {
        let xl: Vec<f64> = con.vars.iter().map(|&v| x[v]).collect();
        let mut values = vec![f64::NAN; con.rows()];
        let evaluated = guarded(&con.name, EvalStage::ConstraintValue, &mut values, |y| {
            eval_constraint_term(&con.term, &xl, y)
        });
        if let Err(failure) = evaluated {
            raw.failures.record(failure);
            values.iter_mut().for_each(|v| *v = f64::NAN);
        }
        let duals = match &con.term {
            ConstraintTerm::BoundingBox => con
                .vars
                .iter()
                .map(|&v| raw.mult_x_upper[v] - raw.mult_x_lower[v])
                .collect(),
            _ => match (&raw.mult_g, asm.constraint_rows(index)) {
                (Some(mult), Some(rows)) => mult[rows].to_vec(),
                _ => vec![f64::NAN; con.rows()],
            },
        };
        let report = ConstraintReport {
            name: con.name.clone(),
            values,
            lower: con.lower.clone(),
            upper: con.upper.clone(),
            duals,
        };
        if !matches!(con.term, ConstraintTerm::BoundingBox) {
            worst = worst.max(report.violation());
        }
        reports.push(report);
    }
    let optimal_cost = asm.objective(x).unwrap_or(f64::NAN);
    let details = SolverDetails {
        solver: raw.solver,
        status_code: raw.status_code,
        status_name: raw.status_name,
        iterations: raw.iterations,
        wall_time: raw.started.elapsed(),
        eval_time: asm.stats.time,
        eval_calls: asm.stats.calls,
        eval_times: asm.stats.times,
        primal_infeasibility: worst,
        dual_infeasibility: raw.dual_infeasibility,
        exact_hessian: raw.exact_hessian,
        iteration_log: raw.iteration_log,
        evaluation_failures: raw.failures.kept,
        evaluation_failure_count: raw.failures.count,
        algorithm: raw.algorithm,
    };
    MathematicalProgramResult {
        program: prog.id(),
        solution_result: raw.status,
        x: raw.x,
        optimal_cost,
        constraints: reports,
        bound_lower_duals: raw.mult_x_lower,
        bound_upper_duals: raw.mult_x_upper,
        details,
    }
}
