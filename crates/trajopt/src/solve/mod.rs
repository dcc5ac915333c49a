//! Solving a scene: build the program, solve it, verify on the exact
//! polytopes, and in safe mode repair until the exact clearance is
//! certified non-negative at the knots and between them.
//!
//! The files follow the data flow of a solve: [`SolveOptions`] and the
//! settings it holds (`options.rs`) are validated first; `placement.rs`
//! chooses where the first program has collision constraints (the active
//! set, the crossing sub-knots); `attempt.rs` runs the rounds (solve,
//! verify, repair) with `repair.rs` placing margins and sub-knots after
//! each verification; `outcome.rs` turns the last round into the
//! [`SolveReport`]; [`solve`] here retries a failed attempt from another
//! start.
//!
//! **Continuation** ([`SolveOptions::continuation`], optional): the program
//! is first solved with rounder bodies (another smoothing, `rho` or
//! curvature floor), each stage starting from the previous stage's
//! trajectory with the MOTT unknowns re-solved there.
//!
//! **Safe mode.** Inner smoothed sets (the paper's) let the true
//! polytopes overlap by up to the insets where `phi >= 0`, and nothing is
//! said between knots; outer sets ([`Sets`]; by default for `mott` when
//! the start and goal allow them) keep the polytopes apart at the knots,
//! and then only the segments need repairs. The safe mode keeps a margin
//! `m[p][t]` on the offset of every pair at every knot and iterates:
//!
//! 1. solve (round 0 from the start, [`Start`], with elastic offsets; later
//!    rounds with the offsets hard, warm-started from the previous round:
//!    its variables and its multipliers, also when sub-knots were added,
//!    since the old program is a prefix of the new one);
//! 2. verify on the exact polytopes ([`crate::verify`]): exact distances at
//!    the knots, conservative advancement on the segments;
//! 3. where a knot has clearance below [`SafeSettings::target`], raise its
//!    margin by the deficit plus [`SafeSettings::step`] and half of the
//!    margin it already has (so that stubborn corners converge in a few
//!    rounds), and at least to the *local inset* there plus the target and
//!    the step: how much the smoothed offset overstates the exact distance
//!    at that configuration (`phi - d`, from a static MOTT query and the
//!    exact distance), so that `phi >= margin` reads `d >= target` where the
//!    constraint sits; where a segment is not certified, add a *sub-knot*:
//!    the pair's collision constraint at the configuration between the two
//!    knots where the distance was smallest ([`crate::interpolated`]) and at
//!    a quarter, half and three quarters of the segment, or, if those
//!    sub-knots exist, raise their margins in the same way. A new
//!    sub-knot's margin is the larger of its local inset and the largest
//!    local inset met in an earlier round where a segment of the pair at
//!    most four segments away overlapped, plus the target and the step:
//!    the optimizer moves a passage that got margins to a nearby segment,
//!    where an edge or a corner is nearest again (measured on the
//!    bookshelf: the book's corner slid one or two segments earlier every
//!    round). A margin copied from the
//!    neighbouring knots is too small at an edge and too large on a face,
//!    where it can make a narrow slot infeasible. With outer sets, a
//!    segment whose sub-knots are all away from its smallest distance also
//!    gets one there, and a certified segment next to an uncertified one
//!    of the same pair, where the pair comes within 0.15 m,
//!    gets sub-knots too (*neighbour sub-knots*: the next round tends to
//!    move the overlap there);
//! 4. stop when every knot is clear and every segment certified, or, as a
//!    failure, after [`SafeSettings::max_rounds`] rounds or when the rounds
//!    stall (a failed hard round's elastic retry comes back to the last
//!    solved round's smallest exact clearance, with no sub-knot added).
//!
//! **Active set** ([`SafeSettings::active_set`], a distance `d`; by
//! default 0.1 m in safe mode, [`ActiveSet::Auto`]):
//! the first build constrains a pair at a knot only where its exact
//! distance at the start is below `d`; step 3 adds the pair's constraint at
//! a knot (a sub-knot at `s = 0`) once a round brings it closer than `d`.
//! When pairs added after the elastic first solve overlap there, that
//! solve is done again from the start with them. The verification is the
//! same, so is the certificate.
//!
//! **The start** ([`SolveOptions::start`], [`Start::Auto`] by default):
//! the straight line from start to goal, or, at a *narrow endpoint* (some
//! pair's outer sets closer than [`SafeSettings::initial_margin`] at the
//! start or the goal), the same line at its fastest timing
//! ([`crate::scene::Scene::fastest_straight_line`]).
//!
//! **Outer sets** ([`SolveOptions::sets`], [`Sets::Auto`] by default): for
//! `mott` with the auxiliary unknowns in safe mode, the smoothed sets
//! contain the polytopes when every pair's outer sets are at least
//! [`SafeSettings::initial_margin`] apart at the start and the goal, or
//! when the first solve starts at the fastest timing. Step 3
//! then raises no knot margins (a knot with `phi >= margin` is clear), and
//! adds sub-knots where segments are not certified.
//!
//! The verification samples a segment that advancement does not certify
//! ([`crate::verify::UNCERTIFIED_SAMPLES`]), so that the deficit the repair
//! sees is the depth of the overlap, not the first contact.
//!
//! The result is declared safe only when the verification certifies it:
//! "success" in safe mode is a proof (conservative advancement) of exact
//! clearance at and between the knots. If a hard repair round fails to
//! solve, it is solved once more with elastic offsets from the last
//! solved trajectory (the rounds after it are hard again); if that fails
//! too, the last round that solved is returned with its verification. The
//! first solve with the scene's bodies starts from the continuation's
//! trajectory and multipliers; if it fails, it is solved once more from the
//! user's start (the initial guess or the [`Start`]).
//!
//! **Retries** (safe mode, [`SolveOptions::retry_without_continuation`]),
//! each only when every attempt before it failed:
//! 1. when [`Sets::Auto`] chose outer sets, with inner ones (the outer sets
//!    can close a passage that the polytopes leave open);
//! 2. from the other start: when the attempt went through continuation
//!    stages, without them; when `mott` with the auxiliary solve (whose
//!    default has no stage) failed, through the curvature stage
//!    ([`curvature_stage`]). The continuation is a convergence aid and can
//!    set the path that fails, and so can its absence (measured: drone
//!    variant 49 of `mott sweep` with inner sets and every pair: with the
//!    auxiliary solve, not certified without `g1.0`, certified through it;
//!    dual_arm with inner sets, 4 rounds and the unknowns stepped linearly:
//!    not certified through `g1.0`, certified without it).
//!
//! The report's [`SolveReport::first_attempt_failure`] says why the first
//! attempt failed; its counts and time cover every attempt.

mod attempt;
mod options;
mod outcome;
mod placement;
mod repair;

pub use options::{
    AcceptableStop, ActiveSet, Backend, MOTT_ACCEPTABLE_STOP, MOTT_COLD_MU, SafeSettings, Sets,
    SolveOptions, Stage, Start, curvature_stage, default_continuation,
};

use crate::bodies::CollisionBody;
use crate::error::TrajoptError;
use crate::problem::SubKnot;
use crate::report::{IterationJson, SolveReport};
use crate::scene::Scene;
use crate::verify::Verification;
use attempt::attempt;
use mott_program::MathematicalProgramResult;
use options::check_guess;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What [`solve`] reports while it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProgressEvent {
    /// A round (a solve) starts.
    Round {
        /// Its number, from 0.
        round: usize,
    },
    /// The solver finished an iteration.
    Iteration {
        /// The round.
        round: usize,
        /// The iteration within the round.
        iteration: usize,
        /// The objective.
        objective: f64,
        /// The primal infeasibility.
        primal_infeasibility: f64,
        /// Time since the solve started.
        elapsed: Duration,
    },
    /// The exact verification of a round is done.
    Verified {
        /// The round.
        round: usize,
        /// The smallest exact clearance found (m).
        min_clearance: f64,
        /// Whether every knot is clear and every segment certified.
        safe: bool,
        /// Sub-knots in the program of this round.
        subknots: usize,
    },
}

/// The outcome of [`solve`].
#[derive(Debug, Clone)]
pub struct SolveOutcome {
    /// The report (what `--json` prints).
    pub report: SolveReport,
    /// The exact verification of the returned trajectory.
    pub verification: Verification,
    /// The last solver result.
    pub result: MathematicalProgramResult,
    /// The sub-knots the safe mode added.
    pub subknots: Vec<SubKnot>,
}

/// Solves `scene`. See the module docs for the continuation, the safe
/// mode and the retry without continuation.
pub fn solve(
    scene: &Scene,
    options: &SolveOptions,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<SolveOutcome, TrajoptError> {
    let started = Instant::now();
    options.validate()?;
    if let Some(g) = &options.initial_guess {
        check_guess(scene, g)?;
    }
    let plan = options::plan(scene, options)?;
    let start = match (&options.initial_guess, plan.start) {
        (Some(_), _) => "guess",
        (None, s) => s.name(),
    };
    // The start as an initial guess, so that every attempt and retry of
    // this solve starts there.
    let with_start;
    let options = if options.initial_guess.is_none() && plan.start == Start::FastestTiming {
        with_start = SolveOptions {
            initial_guess: Some(scene.fastest_straight_line()),
            ..options.clone()
        };
        &with_start
    } else {
        options
    };
    let mut outcome = solve_planned(scene, options, plan, started, progress)?;
    outcome.report.start = start.into();
    Ok(outcome)
}

/// [`solve`] with the first attempt's sets and start chosen (the start
/// already in `options.initial_guess`).
fn solve_planned(
    scene: &Scene,
    options: &SolveOptions,
    plan: options::Plan,
    started: Instant,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<SolveOutcome, TrajoptError> {
    let stages = options
        .continuation
        .clone()
        .unwrap_or_else(|| default_continuation(options));
    let (outer, outer_bodies) = (plan.outer, plan.outer_bodies);
    let mut first = attempt(
        scene,
        options,
        outer,
        outer_bodies,
        &stages,
        Tally::new(started),
        progress,
    )?;
    if first.report.success || !(options.safe && options.retry_without_continuation) {
        return Ok(first);
    }
    // The retries, in order: with inner sets when `Sets::Auto` chose outer
    // ones; then the other start (of the inner sets, if so): without the
    // stages, or, for `mott` with the auxiliary solve and its default of
    // none, through the curvature stage. Each runs only when all before it
    // failed.
    let mut retries: Vec<(bool, Vec<Stage>, &str)> = Vec::new();
    let mut sets = outer;
    if outer && options.sets == Sets::Auto {
        sets = false;
        retries.push((sets, stages.clone(), "solved again with inner sets"));
    }
    if !stages.is_empty() {
        retries.push((sets, Vec::new(), "solved again without the continuation"));
    } else if options.continuation.is_none() && options.auxiliary_unknowns() {
        retries.push((
            sets,
            vec![curvature_stage()],
            "solved again through the continuation",
        ));
    }
    if retries.is_empty() {
        return Ok(first);
    }
    // Each retry continues the counts and log of the attempts before it;
    // whichever result is returned carries the totals of all.
    let first_failure = first.report.failure.clone().unwrap_or_default();
    let mut failures = first_failure.clone();
    let mut tally = Tally::after(started, &mut first.report);
    for (outer, stages, again) in retries {
        let mut next = attempt(scene, options, outer, None, &stages, tally, progress)?;
        if next.report.success {
            next.report.first_attempt_failure = Some(failures);
            return Ok(next);
        }
        failures = format!(
            "{failures}; {again}: {}",
            next.report.failure.as_deref().unwrap_or_default()
        );
        first.report.solve_ms = next.report.solve_ms;
        tally = Tally::after(started, &mut next.report);
    }
    // Every attempt failed: the first attempt's result, with the failures
    // and totals of all.
    let r = &mut first.report;
    r.failure = Some(failures);
    r.first_attempt_failure = Some(first_failure);
    r.rounds = tally.rounds;
    r.iterations = tally.iterations;
    r.convergence = tally.convergence;
    Ok(first)
}

/// When the solve started, and the rounds, iterations and convergence log
/// of its earlier attempts, which an attempt continues.
struct Tally {
    started: Instant,
    rounds: usize,
    iterations: usize,
    convergence: Vec<IterationJson>,
}

impl Tally {
    /// Nothing counted yet.
    fn new(started: Instant) -> Self {
        Self {
            started,
            rounds: 0,
            iterations: 0,
            convergence: Vec::new(),
        }
    }

    /// The counts of `report`'s attempt (its log moved out).
    fn after(started: Instant, report: &mut SolveReport) -> Self {
        Self {
            started,
            rounds: report.rounds,
            iterations: report.iterations,
            convergence: std::mem::take(&mut report.convergence),
        }
    }
}

/// A scene's smoothed bodies, shared by the programs built on them.
type SceneBodies = Arc<Vec<CollisionBody>>;
