//! One attempt of [`super::solve`]: the continuation stages, then the
//! safe mode's rounds on the scene's bodies (solve, verify, repair), each
//! round warm-started from the one before it.

use super::outcome::{body_reports, offsets, pair_reports};
use super::placement::{active_pairs, crossing_subknots};
use super::repair::{local_inset, repair};
use super::{Backend, ProgressEvent, SceneBodies, SolveOptions, SolveOutcome, Stage, Tally};
use crate::error::TrajoptError;
use crate::problem::{ProgramSpec, SubKnot, TrajectoryProgram, collision_bodies};
use crate::report::{IterationJson, SolveReport};
use crate::scene::Scene;
use crate::verify::{Verification, verify};
use mott_program::{
    InteriorPointSolver, IpoptSolver, IterationInfo, MathematicalProgram,
    MathematicalProgramResult, SolveError, WarmStart,
};
use std::sync::Arc;
use std::time::Instant;

/// The configured solver of one solve.
enum Nlp {
    Ip(InteriorPointSolver),
    Ipopt(IpoptSolver),
}

impl Nlp {
    /// Solves from the program's initial guess and, for the interior-point
    /// backend, the multipliers of `previous` (a solve of the same program
    /// with other margins) with a small initial barrier parameter.
    fn solve(
        &self,
        prog: &MathematicalProgram,
        cb: &mut dyn FnMut(&IterationInfo) -> bool,
        previous: Option<&(WarmStart, f64)>,
    ) -> Result<MathematicalProgramResult, SolveError> {
        match (self, previous) {
            (Nlp::Ip(s), Some((prev, mu))) => {
                let mut warm = s.clone().with_warm_start(prev.clone());
                warm.settings_mut().mu_init = *mu;
                warm.solve_with_callback(prog, cb)
            }
            (Nlp::Ip(s), None) => s.solve_with_callback(prog, cb),
            (Nlp::Ipopt(s), _) => s.solve_with_callback(prog, cb),
        }
    }
}

/// The fewest pair-knots that the active set adds after the elastic first
/// solve, overlapping there, for which that solve is done again from the
/// start (the restart of [`ActiveSet`](super::ActiveSet)). A single one is repaired by the
/// hard rounds like any other constraint: on the drone scene the first
/// solve left one (the wedge at knot 19, 3.3 cm deep), and going on took
/// 35 iterations where the restart took 62; over the sweep's drone family
/// 10773 iterations against 12560 (median 85 against 90.5, 90th
/// percentile 164 against 235), the dual-arm family unchanged. With 3 or
/// 5: 12827 and 12974 (variant 78 at 1647): the tail moves with the
/// count, the median (85) and the 90th percentile (161-164) do not
/// (`docs/trajectory.md`, "The active set").
const RESTART_MIN_OVERLAPS: usize = 2;

/// The initial barrier parameter of a solve warm-started from the
/// multipliers of a solve of the same program (other margins, or the
/// continuation's bodies).
const WARM_MU: f64 = 1e-4;

/// The initial barrier parameter of a solve warm-started from the
/// multipliers of a smaller program (before sub-knots were added): the new
/// sub-knots start violated, and a small barrier parameter then made the
/// solver fail (measured on the bookshelf: 1e-4 hit the iteration limit,
/// 1e-1 solved in 713 iterations).
const REBUILD_MU: f64 = 1e-1;

/// Runs the solver on `prog` as round `round`, logging iterations.
fn run_round(
    solver: &Nlp,
    prog: &MathematicalProgram,
    round: usize,
    started: Instant,
    previous: Option<&(WarmStart, f64)>,
    progress: &mut dyn FnMut(&ProgressEvent),
    convergence: &mut Vec<IterationJson>,
) -> Result<MathematicalProgramResult, TrajoptError> {
    progress(&ProgressEvent::Round { round });
    let r = solver.solve(
        prog,
        &mut |info| {
            progress(&ProgressEvent::Iteration {
                round,
                iteration: info.iteration,
                objective: info.objective,
                primal_infeasibility: info.primal_infeasibility,
                elapsed: started.elapsed(),
            });
            true
        },
        previous,
    )?;
    convergence.extend(r.details().iteration_log.iter().map(|i| IterationJson {
        iteration: i.iteration,
        objective: i.objective,
        primal_infeasibility: i.primal_infeasibility,
        dual_infeasibility: i.dual_infeasibility,
        round,
    }));
    Ok(r)
}

/// One attempt of [`solve`](super::solve): the continuation `stages`, then the scene's
/// bodies (`bodies`, if the caller built them with these sets already) and
/// the safe mode's rounds.
pub(super) fn attempt(
    scene: &Scene,
    options: &SolveOptions,
    outer: bool,
    bodies: Option<SceneBodies>,
    stages: &[Stage],
    tally: Tally,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<SolveOutcome, TrajoptError> {
    let started = tally.started;
    let ss = &options.safe_settings;
    let model = Arc::new(scene.model.clone());
    let (np, t_len) = (scene.pairs.len(), scene.knots);
    let base = if options.safe { ss.initial_margin } else { 0.0 };
    let mut margins = vec![vec![base; t_len]; np];
    // The pairs constrained at each knot from the start (all, unless the
    // active set has a distance here); the repair adds the others.
    let active_distance = ss.active_set.distance(options.safe);
    let active = active_pairs(scene, options, active_distance)?;
    let solver = match options.backend {
        Backend::InteriorPoint => {
            let mut settings = options.interior_point.clone();
            settings.mu_init = options.cold_start_mu();
            Nlp::Ip(InteriorPointSolver::new().with_settings(settings))
        }
        Backend::Ipopt => {
            let mut s = IpoptSolver::new().with_settings(options.ipopt.clone());
            for (name, value) in &options.ipopt_options {
                s = s.with_option(name, value.clone());
            }
            Nlp::Ipopt(s)
        }
    };
    let first_round = tally.rounds;
    let mut convergence = tally.convergence;
    let mut iterations = tally.iterations;
    let mut rounds = first_round;

    // Continuation stages.
    let mut guess: Option<Vec<Vec<f64>>> = options.initial_guess.clone();
    let mut stage_result: Option<MathematicalProgramResult> = None;
    for stage in stages {
        let mut sc = scene.clone();
        if let Some(sm) = stage.smoothing {
            sc = sc.with_smoothing(sm);
        }
        if let Some(rho) = stage.rho {
            sc = sc.with_rho(rho)?;
        }
        let b = Arc::new(collision_bodies(&sc, stage.curvature_floor, outer)?);
        let tp = TrajectoryProgram::build(
            &sc,
            &model,
            &b,
            &ProgramSpec {
                method: options.method,
                margins: &margins,
                elastic: options.elastic,
                guess: guess.as_deref(),
                subknots: &[],
                parallel_evaluation: options.parallel_evaluation,
                auxiliary: options.auxiliary_unknowns(),
                convexify: options.convexification(),
                active: active.as_deref(),
            },
        )?;
        let r = run_round(
            &solver,
            &tp.prog,
            rounds,
            started,
            None,
            progress,
            &mut convergence,
        )?;
        rounds += 1;
        iterations += r.details().iterations;
        guess = Some(trajectory_of(&tp, &r));
        stage_result = Some(r);
    }

    let bodies = match bodies {
        Some(b) => b,
        None => Arc::new(collision_bodies(scene, options.curvature_floor, outer)?),
    };
    // The program on the scene's bodies with these margins, start and
    // sub-knots (the first solve, a retry, a round with new sub-knots).
    let build = |margins: &[Vec<f64>], guess: Option<&[Vec<f64>]>, subknots: &[SubKnot]| {
        TrajectoryProgram::build(
            scene,
            &model,
            &bodies,
            &ProgramSpec {
                method: options.method,
                margins,
                elastic: options.elastic,
                guess,
                subknots,
                parallel_evaluation: options.parallel_evaluation,
                auxiliary: options.auxiliary_unknowns(),
                convexify: options.convexification(),
                active: active.as_deref(),
            },
        )
    };
    let mut subknots: Vec<SubKnot> = if outer && options.safe && ss.crossing_subknots {
        crossing_subknots(scene, base)?
    } else {
        Vec::new()
    };
    let mut seen = vec![vec![0.0; t_len.saturating_sub(1)]; np];
    let mut tp = build(&margins, guess.as_deref(), &subknots)?;
    // The first solve with the scene's bodies has the continuation's
    // structure: it starts from the continuation's multipliers too.
    // Measured: dual_arm's failed after 1000 iterations from the
    // continuation's trajectory alone (and was redone from the straight
    // line); with its multipliers it solves in 133.
    let mut previous: Option<(WarmStart, f64)> = match stage_result {
        Some(r) if r.is_success() => extended_warm_start(&tp.prog, &r)?.map(|w| (w, WARM_MU)),
        _ => None,
    };
    // The last round that solved, with its verification and sub-knots.
    let mut best: Option<Best> = None;
    // Only elastic first solves so far (the active set's restarts, below).
    let mut only_first_solves = true;
    let mut last_failure: Option<MathematicalProgramResult> = None;
    // The solver of the hard repair rounds, with their iteration limit.
    let hard_solver = match (&solver, ss.hard_round_max_iter) {
        (Nlp::Ip(s), Some(limit)) if options.auxiliary_unknowns() => {
            let mut hard = s.clone();
            let settings = hard.settings_mut();
            settings.max_iter = settings.max_iter.min(limit);
            Some(Nlp::Ip(hard))
        }
        _ => None,
    };
    loop {
        let round = rounds;
        rounds += 1;
        let round_solver = match &hard_solver {
            Some(hard) if tp.is_hard() => hard,
            _ => &solver,
        };
        let result = run_round(
            round_solver,
            &tp.prog,
            round,
            started,
            previous.as_ref(),
            progress,
            &mut convergence,
        )?;
        iterations += result.details().iterations;
        // A failed solve gets one more try from another start:
        // - a hard repair round: elastic, from the last solved trajectory;
        // - the first solve with the scene's bodies, started from the
        //   continuation's trajectory: from the user's start (the initial
        //   guess or the straight line), as without continuation.
        let retry_from: Option<Option<&[Vec<f64>]>> = if result.is_success() {
            None
        } else {
            match &best {
                Some(last) if options.safe && options.elastic.is_some() => {
                    Some(Some(&last.trajectory))
                }
                None if !stages.is_empty() && round == first_round + stages.len() => {
                    Some(options.initial_guess.as_deref())
                }
                _ => None,
            }
        };
        let (round, result) = match retry_from {
            Some(start) => {
                tp = build(&margins, start, &subknots)?;
                let round = rounds;
                rounds += 1;
                let retry = run_round(
                    &solver,
                    &tp.prog,
                    round,
                    started,
                    None,
                    progress,
                    &mut convergence,
                )?;
                iterations += retry.details().iterations;
                (round, retry)
            }
            None => (round, result),
        };
        if !result.is_success() {
            last_failure = Some(result);
            break;
        }
        let trajectory = trajectory_of(&tp, &result);
        let verification = verify(scene, &trajectory)?;
        let safe_now = verification.is_safe();
        progress(&ProgressEvent::Verified {
            round,
            min_clearance: verification.min_overall(),
            safe: safe_now,
            subknots: subknots.len(),
        });
        let phi = offsets(&tp, &result, np)?;
        let violation = elastic_violation(&tp, &result);
        let done = if options.safe {
            safe_now || rounds - first_round >= ss.max_rounds + stages.len()
        } else {
            // Without the safe mode the program's own condition decides:
            // an elastic solution with offsets still below their margins
            // gets one more round with the slacks fixed at zero.
            violation <= SLACK_TOLERANCE || tp.is_hard()
        };
        best = Some(Best {
            result,
            verification,
            phi,
            subknots: subknots.clone(),
            trajectory: trajectory.clone(),
            violation,
        });
        if done {
            break;
        }
        let Best {
            result,
            verification,
            ..
        } = best.as_ref().expect("just set");
        let inset = |p: usize, t: usize, f: f64| local_inset(scene, &bodies, &trajectory, p, t, f);
        let before = subknots.len();
        let added = options.safe
            && repair(
                &mut margins,
                &mut subknots,
                verification,
                ss,
                outer,
                &inset,
                &mut seen,
                active.as_deref().zip(active_distance),
            );
        let mut x = result.x().to_vec();
        for k in tp.knots.iter().chain(&tp.between) {
            for s in k.slacks.iter() {
                x[s.index()] = 0.0;
            }
        }
        // The active set added pairs that the elastic first solve, not
        // seeing them, drove into overlap: its path says little, so the
        // first solve is done again from the user's start with them
        // (measured on dual_arm variant 19 of the sweep: 26 of 53 added
        // pairs overlapped, and the hard rounds after it took 1373
        // iterations; with the restart 155). One such pair-knot is
        // repaired like any other ([`RESTART_MIN_OVERLAPS`]).
        let overlapping_added = subknots[before..]
            .iter()
            .filter(|k| k.s == 0.0 && verification.clearance[k.pair][k.segment] < 0.0)
            .count()
            >= RESTART_MIN_OVERLAPS;
        if only_first_solves && overlapping_added && !tp.is_hard() {
            tp = build(&margins, options.initial_guess.as_deref(), &subknots)?;
            previous = None;
        } else if added {
            only_first_solves = false;
            // New constraints: a new program, started at this trajectory
            // (its MOTT unknowns re-solved there), hard from the start.
            tp = build(&margins, Some(&trajectory), &subknots)?;
            tp.set_hard(true)?;
            // The old program is a prefix of the new one: start the old
            // variables and multipliers where the last round left them.
            previous = extended_warm_start(&tp.prog, result)?.map(|w| (w, REBUILD_MU));
            if previous.is_some() {
                let mut x0 = tp.prog.initial_guess().to_vec();
                x0[..x.len()].copy_from_slice(&x);
                let all = tp.prog.decision_variables();
                tp.prog.set_initial_guess(&all, &x0)?;
            }
        } else {
            only_first_solves = false;
            tp.subknots.clone_from(&subknots);
            tp.set_margins(&margins)?;
            tp.set_hard(true)?;
            let all = tp.prog.decision_variables();
            tp.prog.set_initial_guess(&all, &x)?;
            previous = Some((WarmStart::from_result(result), WARM_MU));
        }
    }

    let Best {
        result,
        verification,
        phi,
        subknots,
        trajectory,
        violation,
    } = match best {
        Some(b) => b,
        None => {
            // Not even the first round solved: report its last iterate.
            let result = last_failure.clone().expect("a round ran");
            let trajectory = trajectory_of(&tp, &result);
            let verification = verify(scene, &trajectory)?;
            let phi = offsets(&tp, &result, np)?;
            let violation = elastic_violation(&tp, &result);
            Best {
                result,
                verification,
                phi,
                subknots,
                trajectory,
                violation,
            }
        }
    };
    // Safe mode: the exact verification decides. Otherwise the program's
    // own condition `phi >= margin` must hold (no elastic slack left).
    let safe_ok = if options.safe {
        verification.is_safe()
    } else {
        violation <= SLACK_TOLERANCE
    };
    let success = result.is_success() && safe_ok;
    let failure = if !result.is_success() {
        result.failure_reason()
    } else if !options.safe && !safe_ok {
        Some(match &last_failure {
            Some(f) => format!(
                "the elastic solution leaves offsets below their margins by up to {violation:.3e} m, and the round with the slacks fixed at zero failed ({})",
                f.failure_reason().unwrap_or_default()
            ),
            None => format!(
                "the offsets stay below their margins by up to {violation:.3e} m (elastic slack)"
            ),
        })
    } else if !safe_ok {
        Some(match &last_failure {
            Some(f) => format!(
                "a repair round failed ({}); the last solved round is not certified: minimum exact clearance {:.3e} m",
                f.failure_reason().unwrap_or_default(),
                verification.min_overall()
            ),
            None => format!(
                "the exact clearance is not certified non-negative after {rounds} round(s): minimum {:.3e} m",
                verification.min_overall()
            ),
        })
    } else {
        None
    };
    let report = SolveReport {
        scene: scene.name.clone(),
        method: options.method.name().into(),
        rho: scene.rho,
        smoothing: scene.smoothing.name().into(),
        safe: options.safe,
        outer_sets: outer,
        active_distance,
        success,
        status: result.solution_result().to_string(),
        failure,
        solve_ms: started.elapsed().as_secs_f64() * 1e3,
        iterations,
        rounds,
        cost: result.optimal_cost(),
        min_exact_clearance: verification.min_overall(),
        min_knot_clearance: verification.min_knot(),
        variables: scene.variable_names(),
        trajectory: trajectory.clone(),
        bodies: body_reports(scene, &bodies, &trajectory)?,
        pairs: pair_reports(scene, &verification, &phi),
        convergence,
        first_attempt_failure: None,
    };
    Ok(SolveOutcome {
        report,
        verification,
        result,
        subknots,
    })
}

/// A round that solved, with what the report needs of it.
struct Best {
    result: MathematicalProgramResult,
    verification: Verification,
    phi: Vec<Vec<f64>>,
    subknots: Vec<SubKnot>,
    trajectory: Vec<Vec<f64>>,
    /// The largest elastic slack (m): how far an offset is below its margin.
    violation: f64,
}

/// Elastic slacks up to this are zero (m): the solver's own feasibility
/// tolerance.
const SLACK_TOLERANCE: f64 = 1e-6;

/// The multipliers of `result` as a warm start of `prog`, a program that
/// extends the one `result` solved (the same variables and bindings first,
/// then new ones: sub-knots are appended), with zeros for the new bindings
/// and bounds; `None` when `prog` does not extend that program.
fn extended_warm_start(
    prog: &MathematicalProgram,
    result: &MathematicalProgramResult,
) -> Result<Option<WarmStart>, TrajoptError> {
    let mut ws = WarmStart::from_result(result);
    let (n, bindings) = (prog.num_vars(), prog.constraints());
    let old_n = result.x().len();
    if old_n > n
        || ws.bound_lower_duals.len() != old_n
        || ws.bound_upper_duals.len() != old_n
        || ws.constraint_duals.len() > bindings.len()
    {
        return Ok(None);
    }
    let mut rows = Vec::with_capacity(bindings.len());
    for b in &bindings {
        rows.push(prog.constraint_bounds(b)?.0.len());
    }
    if ws
        .constraint_duals
        .iter()
        .zip(&rows)
        .any(|(d, &r)| d.len() != r)
    {
        return Ok(None);
    }
    ws.bound_lower_duals.resize(n, 0.0);
    ws.bound_upper_duals.resize(n, 0.0);
    for &r in &rows[ws.constraint_duals.len()..] {
        ws.constraint_duals.push(vec![0.0; r]);
    }
    Ok(Some(ws))
}

/// The largest elastic slack of a solution (0 for hard programs).
fn elastic_violation(tp: &TrajectoryProgram, result: &MathematicalProgramResult) -> f64 {
    tp.knots
        .iter()
        .chain(&tp.between)
        .flat_map(|k| k.slacks.iter())
        .map(|s| result.x()[s.index()])
        .fold(0.0, f64::max)
}

/// The configuration at every knot.
fn trajectory_of(tp: &TrajectoryProgram, r: &MathematicalProgramResult) -> Vec<Vec<f64>> {
    (0..tp.q.rows())
        .map(|t| r.get_solution(&tp.q.row(t)).as_slice().to_vec())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mott_program::{Solver, SparseMatrix};
    use nalgebra::DMatrix;
    /// `min (x0 - 1)^2 + (x1 - 2)^2` subject to `x0 + x1 <= 2` and
    /// `x >= 0`; with `extra`, one more variable and one more row appended
    /// (as sub-knots extend a trajectory program).
    fn program(extra: bool) -> MathematicalProgram {
        let mut prog = MathematicalProgram::new();
        let x = prog.new_continuous_variables(2, "x");
        let q = SparseMatrix::from_dense(&DMatrix::from_diagonal_element(2, 2, 2.0)).unwrap();
        prog.add_quadratic_cost(&q, &[-2.0, -4.0], 5.0, &x).unwrap();
        let a = SparseMatrix::from_dense(&DMatrix::from_row_slice(1, 2, &[1.0, 1.0])).unwrap();
        prog.add_linear_constraint(&a, f64::NEG_INFINITY, 2.0, &x)
            .unwrap();
        prog.add_bounding_box_constraint(0.0, f64::INFINITY, &x)
            .unwrap();
        if extra {
            let y = prog.new_continuous_variables(1, "y");
            let b = SparseMatrix::from_dense(&DMatrix::from_row_slice(1, 1, &[1.0])).unwrap();
            prog.add_linear_constraint(&b, 0.5, f64::INFINITY, &y)
                .unwrap();
        }
        prog
    }

    #[test]
    fn warm_start_of_an_extended_program_keeps_the_old_multipliers() {
        let small = program(false);
        let r = InteriorPointSolver::new().solve(&small).unwrap();
        assert!(r.is_success());
        let old = WarmStart::from_result(&r);
        // The constraint x0 + x1 <= 2 is active (the unconstrained
        // minimizer (1, 2) is outside): its multiplier is not zero.
        assert!(old.constraint_duals.iter().flatten().any(|d| d.abs() > 0.1));

        let big = program(true);
        let w = extended_warm_start(&big, &r).unwrap().expect("a prefix");
        assert_eq!(w.bound_lower_duals.len(), big.num_vars());
        assert_eq!(w.bound_upper_duals.len(), big.num_vars());
        assert_eq!(w.constraint_duals.len(), big.constraints().len());
        assert_eq!(
            &w.constraint_duals[..old.constraint_duals.len()],
            &old.constraint_duals[..]
        );
        assert_eq!(&w.bound_lower_duals[..2], &old.bound_lower_duals[..]);
        assert_eq!(w.bound_lower_duals[2], 0.0);
        assert!(
            w.constraint_duals[old.constraint_duals.len()..]
                .iter()
                .flatten()
                .all(|&d| d == 0.0)
        );
        // The warm start is usable: the extended program solves from it.
        let solved = InteriorPointSolver::new()
            .with_warm_start(w)
            .solve(&big)
            .unwrap();
        assert!(solved.is_success());
        assert!((solved.x()[0] - 0.5).abs() < 1e-6 && (solved.x()[1] - 1.5).abs() < 1e-6);
    }

    #[test]
    fn warm_start_of_a_smaller_program_is_refused() {
        let r = InteriorPointSolver::new().solve(&program(true)).unwrap();
        assert!(r.is_success());
        assert!(extended_warm_start(&program(false), &r).unwrap().is_none());
    }
}
