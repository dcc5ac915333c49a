//! One attempt of [`super::solve`]: the continuation stages, then the
//! safe mode's rounds on the scene's bodies (solve, verify, repair), each
//! round warm-started from the one before it.

use super::outcome::{RoundsEnd, SLACK_TOLERANCE, VerifiedRound, outcome, trajectory_of};
use super::placement::{FastestLine, active_pairs, crossing_subknots};
use super::repair::{Repair, local_inset};
use super::{Backend, ProgressEvent, SceneBodies, SolveOptions, SolveOutcome, Stage, Tally};
use crate::error::TrajoptError;
use crate::problem::{ProgramSpec, SubKnot, TrajectoryProgram, collision_bodies};
use crate::report::IterationJson;
use crate::scene::Scene;
use mott_kinematics::Model;
use mott_program::{
    InteriorPointSolver, IpoptSolver, IterationInfo, MathematicalProgram,
    MathematicalProgramResult, SolveError, WarmStart,
};
use std::sync::Arc;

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
/// start (the restart of [`ActiveSet`](super::ActiveSet)). A single one is
/// repaired by the hard rounds like any other constraint: on the drone
/// scene the first
/// solve left one (the wedge at knot 19, 3.3 cm deep), and going on took
/// 35 iterations where the restart took 62; over the sweep's drone family
/// 10773 iterations against 12560 (median 85 against 90.5, 90th
/// percentile 164 against 235), the dual-arm family unchanged. With 3 or
/// 5: 12827 and 12974 (variant 78 at 1647): the tail moves with the
/// count, the median (85) and the 90th percentile (161-164) do not
/// (`docs/trajectory.md`, "The active set").
const RESTART_MIN_OVERLAPS: usize = 2;

/// How little the smallest exact clearance may move between two solved
/// rounds, around a failed hard round and its elastic retry, for the
/// attempt to have stalled (m). The repeats measured differ by 1e-11 m;
/// rounds that make progress move it by millimetres.
const STALL_TOLERANCE: f64 = 1e-6;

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

/// The cold solver of an attempt (the first solve, the elastic retries,
/// the continuation stages) and, when its repair rounds have their own
/// iteration limit ([`SafeSettings::hard_round_max_iter`]), the solver of
/// the hard rounds.
///
/// [`SafeSettings::hard_round_max_iter`]: super::SafeSettings::hard_round_max_iter
fn solvers(options: &SolveOptions) -> (Nlp, Option<Nlp>) {
    let solver = match options.backend {
        Backend::InteriorPoint => {
            let mut settings = options.interior_point.clone();
            settings.mu_init = options.cold_start_mu();
            let stop = options.acceptable_stop();
            settings.acceptable_iter = stop.iterations;
            settings.acceptable_obj_change_tol = stop.objective_change;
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
    let hard = match (&solver, options.safe_settings.hard_round_max_iter) {
        (Nlp::Ip(s), Some(limit)) if options.auxiliary_unknowns() => {
            let mut hard = s.clone();
            let settings = hard.settings_mut();
            settings.max_iter = settings.max_iter.min(limit);
            Some(Nlp::Ip(hard))
        }
        _ => None,
    };
    (solver, hard)
}

/// Runs the solver on `prog` as the next round of `tally`, which counts
/// the round and its iterations and logs them; returns the round's number
/// and the result.
fn run_round(
    solver: &Nlp,
    prog: &MathematicalProgram,
    previous: Option<&(WarmStart, f64)>,
    tally: &mut Tally,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<(usize, MathematicalProgramResult), TrajoptError> {
    let round = tally.rounds;
    tally.rounds += 1;
    progress(&ProgressEvent::Round { round });
    let started = tally.started;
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
    tally.iterations += r.details().iterations;
    let log = r.details().iteration_log.iter().map(|i| IterationJson {
        iteration: i.iteration,
        objective: i.objective,
        primal_infeasibility: i.primal_infeasibility,
        dual_infeasibility: i.dual_infeasibility,
        round,
    });
    tally.convergence.extend(log);
    Ok((round, r))
}

/// A program and how its solve starts: the multipliers of an earlier solve
/// and the initial barrier parameter (`None`: a cold start).
type Start = (TrajectoryProgram, Option<(WarmStart, f64)>);

/// What every program of an attempt shares: the scene, its kinematic
/// model, the smoothed bodies, the method's options and the active set.
pub(super) struct Builder<'a> {
    pub(super) scene: &'a Scene,
    model: &'a Arc<Model>,
    pub(super) bodies: &'a SceneBodies,
    pub(super) options: &'a SolveOptions,
    active: Option<&'a [Vec<bool>]>,
}

impl Builder<'_> {
    /// The program with these margins, start (`None`: the straight line)
    /// and sub-knots: the first solve, a restart, a retry.
    fn build(
        &self,
        margins: &[Vec<f64>],
        guess: Option<&[Vec<f64>]>,
        subknots: &[SubKnot],
    ) -> Result<TrajectoryProgram, TrajoptError> {
        let o = self.options;
        TrajectoryProgram::build(
            self.scene,
            self.model,
            self.bodies,
            &ProgramSpec {
                method: o.method,
                margins,
                elastic: o.elastic,
                guess,
                subknots,
                parallel_evaluation: o.parallel_evaluation,
                auxiliary: o.auxiliary_unknowns(),
                convexify: o.convexification(),
                active: self.active,
            },
        )
    }

    /// The program of a repair round that added sub-knots: hard, started
    /// at the last round's trajectory (the MOTT unknowns re-solved there)
    /// and, since the old program is a prefix of the new one, at its
    /// variables `x` (slacks at zero) and multipliers.
    fn rebuild(
        &self,
        margins: &[Vec<f64>],
        subknots: &[SubKnot],
        last: &VerifiedRound,
        x: &[f64],
    ) -> Result<Start, TrajoptError> {
        let mut tp = self.build(margins, Some(&last.trajectory), subknots)?;
        tp.set_hard(true)?;
        let previous = extended_warm_start(&tp.prog, &last.result)?.map(|w| (w, REBUILD_MU));
        if previous.is_some() {
            let mut x0 = tp.prog.initial_guess().to_vec();
            x0[..x.len()].copy_from_slice(x);
            let all = tp.prog.decision_variables();
            tp.prog.set_initial_guess(&all, &x0)?;
        }
        Ok((tp, previous))
    }
}

/// The same program with new margins, hard, started at the last round's
/// variables `x` (slacks at zero) and multipliers.
fn remargined(
    mut tp: TrajectoryProgram,
    margins: &[Vec<f64>],
    subknots: &[SubKnot],
    last: &MathematicalProgramResult,
    x: &[f64],
) -> Result<Start, TrajoptError> {
    tp.subknots = subknots.to_vec();
    tp.set_margins(margins)?;
    tp.set_hard(true)?;
    let all = tp.prog.decision_variables();
    tp.prog.set_initial_guess(&all, x)?;
    Ok((tp, Some((WarmStart::from_result(last), WARM_MU))))
}

/// Where the continuation leaves the first solve on the scene's bodies:
/// the last stage's trajectory (`None`: the user's start) and result.
type StagesEnd = (Option<Vec<Vec<f64>>>, Option<MathematicalProgramResult>);

/// The continuation `stages` in order, each on the programs of `base`
/// (the attempt's) with the stage's bodies, from the trajectory of the
/// stage before it (the first from the user's start), with the base
/// `margins` and no sub-knots; returns the last stage's trajectory and
/// result (none without stages).
fn solve_stages(
    base: &Builder,
    outer: bool,
    margins: &[Vec<f64>],
    stages: &[Stage],
    solver: &Nlp,
    tally: &mut Tally,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<StagesEnd, TrajoptError> {
    let mut guess: Option<Vec<Vec<f64>>> = base.options.initial_guess.clone();
    let mut stage_result = None;
    for stage in stages {
        let mut sc = base.scene.clone();
        if let Some(sm) = stage.smoothing {
            sc = sc.with_smoothing(sm);
        }
        if let Some(rho) = stage.rho {
            sc = sc.with_rho(rho)?;
        }
        let bodies = Arc::new(collision_bodies(&sc, stage.curvature_floor, outer)?);
        let builder = Builder {
            scene: &sc,
            bodies: &bodies,
            ..*base
        };
        let tp = builder.build(margins, guess.as_deref(), &[])?;
        let (_, r) = run_round(solver, &tp.prog, None, tally, progress)?;
        guess = Some(trajectory_of(&tp, &r));
        stage_result = Some(r);
    }
    Ok((guess, stage_result))
}

/// What the attempt does after a repair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Next {
    /// The elastic first solve again, from the user's start, with the
    /// pairs the active set added.
    Restart,
    /// A hard round on the program with the new sub-knots.
    Rebuild,
    /// A hard round on the same program with the new margins.
    Remargin,
}

/// One attempt of [`solve`](super::solve): the continuation `stages`, then
/// the scene's bodies (`bodies`, if the caller built them with these sets
/// already) and the safe mode's rounds.
pub(super) fn attempt(
    scene: &Scene,
    options: &SolveOptions,
    outer: bool,
    bodies: Option<SceneBodies>,
    stages: &[Stage],
    mut tally: Tally,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<SolveOutcome, TrajoptError> {
    let ss = &options.safe_settings;
    let model = Arc::new(scene.model.clone());
    let (np, t_len) = (scene.pairs.len(), scene.knots);
    let base = if options.safe { ss.initial_margin } else { 0.0 };
    let mut margins = vec![vec![base; t_len]; np];
    // The pairs constrained at each knot from the start (all, unless the
    // active set has a distance here); the repair adds the others.
    let active_distance = ss.active_set.distance(options.safe, scene.active_distance);
    let mut fastest = FastestLine::new(scene);
    let active = active_pairs(scene, options, active_distance, &mut fastest)?;
    let (solver, hard_solver) = solvers(options);
    let first_round = tally.rounds;
    let bodies = match bodies {
        Some(b) => b,
        None => Arc::new(collision_bodies(scene, options.curvature_floor, outer)?),
    };
    let builder = Builder {
        scene,
        model: &model,
        bodies: &bodies,
        options,
        active: active.as_deref(),
    };
    let (guess, stage_result) = solve_stages(
        &builder, outer, &margins, stages, &solver, &mut tally, progress,
    )?;
    let mut subknots: Vec<SubKnot> = if outer && options.safe && ss.crossing_subknots {
        crossing_subknots(scene, base, &mut fastest)?
    } else {
        Vec::new()
    };
    let mut seen = vec![vec![0.0; t_len.saturating_sub(1)]; np];
    let mut tp = builder.build(&margins, guess.as_deref(), &subknots)?;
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
    let mut last_solved: Option<VerifiedRound> = None;
    // Only elastic first solves so far (the active set's restarts, below).
    let mut only_first_solves = true;
    // The round returned and why the rounds ended.
    let (returned, end) = loop {
        let round_solver = match &hard_solver {
            Some(hard) if tp.is_hard() => hard,
            _ => &solver,
        };
        let (mut round, mut result) = run_round(
            round_solver,
            &tp.prog,
            previous.as_ref(),
            &mut tally,
            progress,
        )?;
        // A failed solve gets one more try from another start:
        // - a hard repair round: elastic, from the last solved trajectory;
        // - the first solve with the scene's bodies, started from the
        //   continuation's trajectory: from the user's start (the initial
        //   guess or the straight line), as without continuation.
        let mut elastic_retry = false;
        if !result.is_success() {
            let retry_from: Option<Option<&[Vec<f64>]>> = match &last_solved {
                Some(last) if options.safe && options.elastic.is_some() => {
                    Some(Some(&last.trajectory))
                }
                None if !stages.is_empty() && round == first_round + stages.len() => {
                    Some(options.initial_guess.as_deref())
                }
                _ => None,
            };
            if let Some(start) = retry_from {
                elastic_retry = last_solved.is_some();
                tp = builder.build(&margins, start, &subknots)?;
                (round, result) = run_round(&solver, &tp.prog, None, &mut tally, progress)?;
            }
        }
        if !result.is_success() {
            // The last round that solved is returned; if none did, the
            // last iterate of this one.
            let returned = match last_solved.take() {
                Some(last) => last,
                None => VerifiedRound::new(scene, &tp, result.clone(), &subknots)?,
            };
            break (returned, RoundsEnd::Failed(Box::new(result)));
        }
        let verified = VerifiedRound::new(scene, &tp, result, &subknots)?;
        let safe_now = verified.verification.is_safe();
        progress(&ProgressEvent::Verified {
            round,
            min_clearance: verified.verification.min_overall(),
            safe: safe_now,
            subknots: subknots.len(),
        });
        // An elastic retry of a failed hard round that lands where the last
        // solved round was, with no sub-knot added since, has stalled: the
        // repair would raise the same margins and the hard round fail again
        // (measured: drone variant 62 of `mott sweep --seed 2` came back to
        // -39.8 mm four times, 1348 iterations, until its rounds ran out,
        // and its retry through the curvature stage certified it).
        let stalled = elastic_retry
            && last_solved
                .as_ref()
                .is_some_and(|last| has_stalled(last, &verified, &subknots));
        let done = if options.safe {
            safe_now || stalled || tally.rounds - first_round >= ss.max_rounds + stages.len()
        } else {
            // Without the safe mode the program's own condition decides:
            // an elastic solution with offsets still below their margins
            // gets one more round with the slacks fixed at zero.
            verified.violation <= SLACK_TOLERANCE || tp.is_hard()
        };
        if done {
            let end = if stalled && !safe_now {
                RoundsEnd::Stalled
            } else {
                RoundsEnd::Done
            };
            break (verified, end);
        }
        let last = last_solved.insert(verified);
        let trajectory = &last.trajectory;
        let inset = |p: usize, t: usize, f: f64| local_inset(scene, &bodies, trajectory, p, t, f);
        let before = subknots.len();
        let repair = Repair {
            settings: ss,
            outer,
            inset: &inset,
            active: active.as_deref().zip(active_distance),
        };
        let added = options.safe
            && repair.apply(&mut margins, &mut subknots, &mut seen, &last.verification);
        let x = without_slacks(&tp, &last.result);
        // The active set added pairs that the elastic first solve, not
        // seeing them, drove into overlap: its path says little, so the
        // first solve is done again from the user's start with them
        // (measured on dual_arm variant 19 of the sweep: 26 of 53 added
        // pairs overlapped, and the hard rounds after it took 1373
        // iterations; with the restart 155). One such pair-knot is
        // repaired like any other ([`RESTART_MIN_OVERLAPS`]).
        let overlapping_added = overlap_where_added(&subknots[before..], &last.verification);
        let next = if only_first_solves && overlapping_added && !tp.is_hard() {
            Next::Restart
        } else if added {
            Next::Rebuild
        } else {
            Next::Remargin
        };
        only_first_solves = next == Next::Restart;
        (tp, previous) = match next {
            Next::Restart => {
                let restart =
                    builder.build(&margins, options.initial_guess.as_deref(), &subknots)?;
                (restart, None)
            }
            Next::Rebuild => builder.rebuild(&margins, &subknots, last, &x)?,
            Next::Remargin => remargined(tp, &margins, &subknots, &last.result, &x)?,
        };
    };
    outcome(&builder, outer, active_distance, returned, &end, tally)
}

/// An elastic retry's round `verified` has come back to `last`, the last
/// round that solved: its smallest exact clearance within
/// [`STALL_TOLERANCE`] of `last`'s, and no sub-knot added since
/// (`subknots` are the program's now).
fn has_stalled(last: &VerifiedRound, verified: &VerifiedRound, subknots: &[SubKnot]) -> bool {
    let moved = verified.verification.min_overall() - last.verification.min_overall();
    moved.abs() <= STALL_TOLERANCE && last.subknots.len() == subknots.len()
}

/// The variables of `result`, a solve of `tp`, with the elastic slacks at
/// zero: where the next round starts.
fn without_slacks(tp: &TrajectoryProgram, result: &MathematicalProgramResult) -> Vec<f64> {
    let mut x = result.x().to_vec();
    for k in tp.knots.iter().chain(&tp.between) {
        for s in k.slacks.iter() {
            x[s.index()] = 0.0;
        }
    }
    x
}

/// At least [`RESTART_MIN_OVERLAPS`] of the knot constraints the active set
/// just `added` (sub-knots at `s = 0`) are where `v` found the pair
/// overlapping.
fn overlap_where_added(added: &[SubKnot], v: &crate::verify::Verification) -> bool {
    added
        .iter()
        .filter(|k| k.s == 0.0 && v.clearance[k.pair][k.segment] < 0.0)
        .count()
        >= RESTART_MIN_OVERLAPS
}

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
