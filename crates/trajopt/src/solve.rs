//! Solving a scene: build the program, solve it, verify on the exact
//! polytopes, and in safe mode repair until the exact clearance is
//! certified non-negative at the knots and between them.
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
//! 1. solve (round 0 from the straight line with elastic offsets; later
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
//! 4. stop when every knot is clear and every segment certified.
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
//! **Outer sets** ([`SolveOptions::sets`], [`Sets::Auto`] by default): for
//! `mott` with the auxiliary unknowns in safe mode, the smoothed sets
//! contain the polytopes when every pair's outer sets are at least
//! [`SafeSettings::initial_margin`] apart at the start and the goal. Step 3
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
//! user's start (the initial guess or the straight line).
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

use crate::bodies::CollisionBody;
use crate::error::TrajoptError;
use crate::problem::{Method, ProgramSpec, SubKnot, TrajectoryProgram, collision_bodies};
use crate::report::{BodyJson, BodyKindJson, IterationJson, PairJson, PoseJson, SolveReport};
use crate::scene::{BodyKind, Scene};
use crate::verify::{Verification, verify};
use mott_geometry::Smoothing;
use mott_program::{
    InteriorPointSettings, InteriorPointSolver, IpoptSettings, IpoptSolver, IterationInfo,
    MathematicalProgram, MathematicalProgramResult, MuStrategy, OptionValue, SolveError, WarmStart,
};
use nalgebra::Vector3;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Settings of the safe mode.
#[derive(Debug, Clone, PartialEq)]
pub struct SafeSettings {
    /// Exact clearance the repair aims for (m).
    pub target: f64,
    /// Added to a margin on every repair, on top of the deficit (m).
    pub step: f64,
    /// The margin every offset starts with (m).
    pub initial_margin: f64,
    /// Most solves (rounds) before giving up.
    pub max_rounds: usize,
    /// The active set: which pairs get a collision constraint at which
    /// knots ([`ActiveSet`]; by default [`ActiveSet::Auto`]). The
    /// verification checks every pair at every knot and segment whatever
    /// this is, so the certificate is unchanged; what changes is the size
    /// of the program.
    pub active_set: ActiveSet,
    /// With an active set that has a distance: a pair is also constrained
    /// where it comes closer than the distance on the straight line at
    /// its fastest timing ([`Scene::fastest_straight_line`]), not only at
    /// the start's knots (on by default; `--active-start-only` turns it
    /// off). The cost pulls the trajectory towards that timing: on the
    /// drone scene the elastic first solve meets the pillar, the rock,
    /// the wall and the wedge about twice as early as on the straight
    /// line, where the start's active set has no constraint for them, so
    /// that solve was done again with them (`docs/trajectory.md`, "The
    /// active set").
    pub active_fastest_timing: bool,
    /// The iteration limit of a hard repair round (a round after the
    /// elastic first solve, with the offsets' slacks fixed at zero) when
    /// the MOTT unknowns are auxiliary unknowns
    /// ([`SolveOptions::auxiliary_unknowns`]: `mott` with the
    /// interior-point backend); `None` for the solver's own limit. Such a
    /// round that runs this long is failing: over the sweep's 120 variants
    /// the longest that solved took 183 iterations, while those that
    /// failed ran to the solver's limit of 1000, and the failed round is
    /// then solved again elastic from the last solved trajectory either
    /// way (measured on drone variant 28 of the sweep: 1220 iterations
    /// with the solver's limit, 520 with 300; `docs/trajectory.md`, "The
    /// safe mode"). The other methods keep the solver's limit: their
    /// repair rounds take longer (`dcol` on the bookshelf: 4286
    /// iterations in 10 solves).
    pub hard_round_max_iter: Option<usize>,
    /// With outer sets, a pair of two free bodies gets a sub-knot at the
    /// middle of every segment where the two overlap on the straight line
    /// at its fastest timing ([`Scene::fastest_straight_line`]), from the
    /// first solve on (on by default; `--no-crossing-subknots` turns it
    /// off). Two free bodies that swap places cross where both move at
    /// their limits, up to twice a limit apart per step, and the first
    /// solve keeps only the knots apart: on the freebody scene it took 31
    /// iterations and left the segments of the crossing 5 cm deep, and a
    /// repair round added 9 sub-knots there (16 more iterations); with
    /// these 3 sub-knots the first solve is certified (32 iterations, one
    /// solve). A body against a static one, or a robot's links, pass where
    /// the optimizer goes round the obstacle, not where the straight line
    /// crosses it: there such sub-knots made the program larger without
    /// saving the repair round (drone, dual_arm: `docs/trajectory.md`,
    /// "Crossing sub-knots").
    pub crossing_subknots: bool,
}

/// Which pairs the safe mode constrains at which knots
/// ([`SafeSettings::active_set`]).
///
/// With a distance `d`, a pair gets a collision constraint at a knot only
/// where its exact distance at the start (the initial guess or the
/// straight line) is below `d`; the repair adds it at a knot (a
/// [`SubKnot`] at `s = 0`) once a round brings it closer than `d` (if the
/// elastic first solve drove such pairs into overlap, that solve is done
/// again from the start with them). On dual_arm 39 of its 450
/// pair-knots are within 5 cm at the solution; each of the others still
/// costs the program 12 MOTT unknowns, 12 rows and a Newton solve per trial
/// point.
///
/// ```
/// use mott_trajopt::solve::ActiveSet;
/// assert_eq!("auto".parse::<ActiveSet>(), Ok(ActiveSet::Auto));
/// assert_eq!("all".parse::<ActiveSet>(), Ok(ActiveSet::All));
/// assert_eq!("0.05".parse::<ActiveSet>(), Ok(ActiveSet::Within(0.05)));
/// assert!("-1".parse::<ActiveSet>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ActiveSet {
    /// Every pair at every knot.
    All,
    /// The pairs closer than this distance (m, positive and finite).
    Within(f64),
    /// [`ActiveSet::Within`] [`ActiveSet::AUTO_DISTANCE`] in safe mode,
    /// [`ActiveSet::All`] without it (the default). Measured: it halved
    /// dual_arm's time and cut the drone sweep's total time by 58 %; until
    /// the thirteenth session only scenes with at least 100 interior
    /// pair-knots got it, because it cost freebody and bookshelf
    /// iterations (62 against 40, 321 against 253). With the fastest
    /// timing and the crossing sub-knots freebody takes its 32 iterations
    /// either way and bookshelf 265 against 257, on 9 and 59 of their 18
    /// and 69 pair-knots, in 28 % and 11 % less time
    /// (`docs/trajectory.md`, "The active set").
    #[default]
    Auto,
}

impl ActiveSet {
    /// The distance of [`ActiveSet::Auto`] (m).
    pub const AUTO_DISTANCE: f64 = 0.1;

    /// The distance this active set uses, in safe mode or not (`None`:
    /// every pair at every knot).
    pub fn distance(self, safe: bool) -> Option<f64> {
        match self {
            ActiveSet::All => None,
            ActiveSet::Within(d) => Some(d),
            ActiveSet::Auto => safe.then_some(Self::AUTO_DISTANCE),
        }
    }
}

impl std::str::FromStr for ActiveSet {
    type Err = String;

    /// `all`, `auto`, or a positive distance in metres.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "all" => Ok(ActiveSet::All),
            "auto" => Ok(ActiveSet::Auto),
            _ => match text.parse::<f64>() {
                Ok(d) if d > 0.0 && d.is_finite() => Ok(ActiveSet::Within(d)),
                _ => Err(format!(
                    "expected `all`, `auto` or a positive distance in metres, got `{text}`"
                )),
            },
        }
    }
}

impl Default for SafeSettings {
    fn default() -> Self {
        Self {
            target: 1e-4,
            step: 5e-4,
            initial_margin: 1e-3,
            max_rounds: 15,
            active_set: ActiveSet::Auto,
            active_fastest_timing: true,
            hard_round_max_iter: Some(300),
            crossing_subknots: true,
        }
    }
}

/// Which side of each polytope its smoothed set lies on
/// ([`SolveOptions::sets`], [`crate::bodies::BodyShape`]).
///
/// Inner sets (the paper's smoothing) let the polytopes overlap by up to
/// the insets where `phi >= 0`, and the safe mode's margins make up for it
/// round by round; the optimizer moves the bodies to where the insets are
/// largest (an edge, a corner), so the margins chase it (dual_arm: 154-205
/// sub-knots). Outer sets contain the polytope: `phi >= 0` keeps the exact
/// polytopes apart at the knots whatever the configuration, and only the
/// segments need repairs (dual_arm: 22-31 sub-knots), at the price of
/// thicker bodies, which can close a narrow passage (the bookshelf's slot,
/// 2 cm each side of the book: `Sets::Outer` does not solve it, and
/// `Sets::Auto` keeps inner sets there because the book's and the shelf's
/// outer sets overlap at the goal).
///
/// ```
/// use mott_trajopt::solve::Sets;
/// assert_eq!("auto".parse::<Sets>(), Ok(Sets::Auto));
/// assert_eq!("outer".parse::<Sets>(), Ok(Sets::Outer));
/// assert!("both".parse::<Sets>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Sets {
    /// Inside the polytopes.
    Inner,
    /// Containing the polytopes.
    Outer,
    /// Outer for `mott` with the auxiliary unknowns
    /// ([`SolveOptions::auxiliary_unknowns`]) in safe mode when every
    /// pair's outer sets are at least [`SafeSettings::initial_margin`]
    /// apart at the start and at the goal; inner otherwise, and for the
    /// other methods and configurations (the default). If the solve with
    /// outer sets fails, it is solved again with inner ones. Measured
    /// (2026-12-15): `mott` takes 101 iterations in 3 solves on dual_arm
    /// against 128 in 4, the sweep's dual-arm family half the time;
    /// `mott-bilevel` and `dcol` were slower with outer sets on drone, and
    /// `mott` without the auxiliary solve failed freebody's first attempt
    /// (`docs/trajectory.md`, "Outer sets").
    #[default]
    Auto,
}

impl Sets {
    /// Whether the solve of `scene` with `options` uses outer sets.
    pub fn outer(self, scene: &Scene, options: &SolveOptions) -> Result<bool, TrajoptError> {
        self.choose(scene, options).map(|(outer, _)| outer)
    }

    /// [`Sets::outer`], and the scene's outer bodies when `Auto` built them
    /// for its check and chose them (the first attempt uses them).
    fn choose(
        self,
        scene: &Scene,
        options: &SolveOptions,
    ) -> Result<(bool, Option<SceneBodies>), TrajoptError> {
        match self {
            Sets::Inner => Ok((false, None)),
            Sets::Outer => Ok((true, None)),
            Sets::Auto if !(options.safe && options.auxiliary_unknowns()) => Ok((false, None)),
            Sets::Auto => {
                let bodies = collision_bodies(scene, options.curvature_floor, true)?;
                let need = options.safe_settings.initial_margin;
                let outer = [&scene.start, &scene.goal]
                    .into_iter()
                    .all(|q| outer_offsets_at_least(scene, &bodies, q, need));
                Ok((outer, outer.then(|| Arc::new(bodies))))
            }
        }
    }
}

impl std::str::FromStr for Sets {
    type Err = String;

    /// `inner`, `outer` or `auto`.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "inner" => Ok(Sets::Inner),
            "outer" => Ok(Sets::Outer),
            "auto" => Ok(Sets::Auto),
            _ => Err(format!("expected `inner`, `outer` or `auto`, got `{text}`")),
        }
    }
}

/// A scene's smoothed bodies, shared by the programs built on them.
type SceneBodies = Arc<Vec<CollisionBody>>;

/// True when every pair's smoothed sets (`bodies`) are at least `need`
/// apart at configuration `q` ([`pair_offsets`]); false when a query
/// fails.
fn outer_offsets_at_least(scene: &Scene, bodies: &[CollisionBody], q: &[f64], need: f64) -> bool {
    let Ok(poses) = scene.body_poses(q) else {
        return false;
    };
    (0..scene.pairs.len())
        .all(|p| pair_offsets(scene, bodies, &poses, p).is_some_and(|(phi, _)| phi >= need))
}

/// Pair `p`'s offset between its smoothed sets (`bodies`) and its exact
/// distance, at the bodies' `poses`: the static MOTT query started from
/// the exact polytopes' witness normal; `None` when either query fails.
fn pair_offsets(
    scene: &Scene,
    bodies: &[CollisionBody],
    poses: &[mott_geometry::Pose],
    p: usize,
) -> Option<(f64, f64)> {
    let &(a, b) = scene.pairs.get(p)?;
    let (ba, bb) = (&bodies[a], &bodies[b]);
    let exact =
        mott_geometry::polytope_distance(ba.polytope(), &poses[a], bb.polytope(), &poses[b])
            .ok()?;
    let solver = mott_geometry::MottSolver::default();
    let m =
        crate::bodies::cold_mott_query(&solver, ba, &poses[a], bb, &poses[b], Some(&exact)).ok()?;
    Some((m.phi, exact.phi))
}

/// The NLP solver of the trajectory program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Backend {
    /// The crate's own sparse interior-point method (pure Rust; 13-15 times
    /// cheaper per iteration than Debian's Ipopt + MUMPS on this machine).
    #[default]
    InteriorPoint,
    /// The system Ipopt.
    Ipopt,
}

impl Backend {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Backend::InteriorPoint => "interior-point",
            Backend::Ipopt => "ipopt",
        }
    }

    /// The backend called `name`.
    pub fn from_name(name: &str) -> Option<Backend> {
        [Backend::InteriorPoint, Backend::Ipopt]
            .into_iter()
            .find(|b| b.name() == name)
    }
}

/// One continuation stage: the bodies' smoothing, `rho` and curvature floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    /// The smoothing (`None`: the scene's).
    pub smoothing: Option<Smoothing>,
    /// `rho` (`None`: the scene's).
    pub rho: Option<u32>,
    /// The curvature floor ([`crate::bodies::BodyShape`]).
    pub curvature_floor: f64,
}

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

/// The default initial barrier parameter of the cold solves of `mott` and
/// `mott-bilevel` ([`SolveOptions::cold_mu`]). At 0.1 the first solve of
/// the drone spent 34 of its 52 iterations at that barrier parameter,
/// with inertia corrections up to `delta_w = 100`; at 0.3 it takes 49
/// iterations in all.
pub const MOTT_COLD_MU: f64 = 0.3;

/// The fewest pair-knots that the active set adds after the elastic first
/// solve, overlapping there, for which that solve is done again from the
/// start (the restart of [`ActiveSet`]). A single one is repaired by the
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

/// Options of [`solve`].
#[derive(Debug, Clone)]
pub struct SolveOptions {
    /// The NLP solver.
    pub backend: Backend,
    /// How non-penetration is stated.
    pub method: Method,
    /// Guarantee exact clearance at and between knots (see the module docs).
    pub safe: bool,
    /// Safe-mode settings.
    pub safe_settings: SafeSettings,
    /// The curvature floor of the smoothed bodies
    /// ([`crate::bodies::BodyShape`]).
    pub curvature_floor: f64,
    /// Which side of each polytope its smoothed set lies on ([`Sets`];
    /// by default [`Sets::Auto`]).
    pub sets: Sets,
    /// Elastic mode: the price of a unit of violated offset in the first
    /// round (see [`crate::problem`]); `None` for hard bounds.
    pub elastic: Option<f64>,
    /// The start: one configuration per knot (`None`: the straight line
    /// from start to goal, the paper's convention).
    pub initial_guess: Option<Vec<Vec<f64>>>,
    /// Continuation stages solved before the scene's own bodies (`None`:
    /// [`default_continuation`] of the method).
    pub continuation: Option<Vec<Stage>>,
    /// Settings of the interior-point backend.
    pub interior_point: InteriorPointSettings,
    /// Ipopt's settings (with `backend: Ipopt`).
    pub ipopt: IpoptSettings,
    /// Further Ipopt options by name, applied last.
    pub ipopt_options: Vec<(String, OptionValue)>,
    /// Let the solvers evaluate the constraints on two threads when the
    /// evaluations are long enough (default `true`; the iterates are the
    /// same either way: `MathematicalProgram::set_parallel_evaluation`).
    pub parallel_evaluation: bool,
    /// In safe mode, when the solve fails, solve it again: with inner sets
    /// if [`Sets::Auto`] chose outer ones, then from the other start,
    /// without the continuation stages if it had them, through the
    /// curvature stage if it had none by default (default `true`; see the
    /// module docs). The name is that of its first use.
    pub retry_without_continuation: bool,
    /// The MOTT evaluators (`mott` and `mott-bilevel`, interior-point
    /// backend) offer the backend their Hessian convexification: on an
    /// iteration whose exact Hessian has the wrong inertia, the negative
    /// curvature of each pair's reduced Hessian is removed instead of
    /// regularizing every direction by `delta_w`
    /// ([`mott_program::Evaluator::hessian_convexification`],
    /// [`SolveOptions::convexification`]). Default `false`: measured in
    /// docs/trajectory.md, "Convexified Hessians".
    pub convexify: bool,
    /// The initial barrier parameter of the cold solves with the
    /// interior-point backend: the first solve, its restart, the elastic
    /// retries of failed repair rounds, the continuation stages (the warm
    /// starts have their own). `None` (the default): 0.3 for `mott` and
    /// `mott-bilevel` ([`SolveOptions::cold_start_mu`]), the backend's
    /// [`InteriorPointSettings::mu_init`] for the other methods. Measured
    /// (tenth session) against 0.1, Ipopt's and the backend's default:
    /// the sweep's drone family 10773 -> 9515 iterations, its dual-arm
    /// family 2311 -> 2180, `mott` on the four scenes 47 / 253 / 85 / 81 ->
    /// 47 / 257 / 82 / 65, `mott-bilevel` 38 / 279 / 179 / 199 -> 36 / 266
    /// / 171 / 146; `dcol` with 0.3 fails the bookshelf, so it keeps 0.1
    /// (docs/trajectory.md, "The first barrier parameter").
    pub cold_mu: Option<f64>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            backend: Backend::default(),
            method: Method::Mott,
            safe: true,
            safe_settings: SafeSettings::default(),
            curvature_floor: crate::problem::CURVATURE_FLOOR,
            sets: Sets::Auto,
            elastic: Some(1e3),
            initial_guess: None,
            continuation: None,
            // Stop at an acceptable point after 15 iterations without
            // progress to `tol`: the minimum-scaling baseline is not
            // differentiable where its LP's active set changes, and never
            // reaches a tight tolerance (measured: the iteration limit with
            // the optimal cost on a one-pair scene).
            interior_point: InteriorPointSettings {
                tol: 1e-6,
                acceptable_tol: 1e-2,
                constr_viol_tol: 1e-8,
                max_iter: 1000,
                ..Default::default()
            },
            ipopt: IpoptSettings {
                tol: 1e-6,
                constr_viol_tol: 1e-8,
                max_iter: 1000,
                mu_strategy: Some(MuStrategy::Adaptive),
                ..IpoptSettings::default()
            },
            // Zero initial constraint multipliers: the least-squares
            // estimate gives the MOTT rows large multipliers whose curvature
            // terms then force large Hessian regularization (measured:
            // 36 -> 20 iterations on a collision-free freebody variant).
            ipopt_options: vec![
                ("constr_mult_init_max".into(), 0.0.into()),
                ("acceptable_tol".into(), 1e-2.into()),
            ],
            parallel_evaluation: true,
            retry_without_continuation: true,
            convexify: false,
            cold_mu: None,
        }
    }
}

impl SolveOptions {
    /// True when the MOTT unknowns are solved at every trial point of the
    /// solver (`mott` with the interior-point backend and its
    /// [`InteriorPointSettings::solve_auxiliary`], the default; see
    /// [`crate::problem`]).
    pub fn auxiliary_unknowns(&self) -> bool {
        self.method == Method::Mott
            && self.backend == Backend::InteriorPoint
            && self.interior_point.solve_auxiliary
    }

    /// True when the program's MOTT evaluators offer their Hessian
    /// convexification ([`SolveOptions::convexify`], with `mott` or
    /// `mott-bilevel` and the interior-point backend, which uses it when
    /// its [`InteriorPointSettings::convexify`] is on).
    pub fn convexification(&self) -> bool {
        self.convexify
            && self.backend == Backend::InteriorPoint
            && matches!(self.method, Method::Mott | Method::MottBilevel)
    }

    /// The initial barrier parameter of the cold solves
    /// ([`SolveOptions::cold_mu`]): its value, or by default
    /// [`MOTT_COLD_MU`] for `mott` and `mott-bilevel` and
    /// `interior_point.mu_init` for the other methods.
    pub fn cold_start_mu(&self) -> f64 {
        match (self.cold_mu, self.method) {
            (Some(mu), _) => mu,
            (None, Method::Mott | Method::MottBilevel) => MOTT_COLD_MU,
            (None, _) => self.interior_point.mu_init,
        }
    }

    /// Checks every option; the error names the bad one.
    pub fn validate(&self) -> Result<(), TrajoptError> {
        let bad = |name, message: String| Err(TrajoptError::InvalidOption { name, message });
        let ss = &self.safe_settings;
        if let Some(mu) = self.cold_mu {
            if !(mu > 0.0 && mu.is_finite()) {
                return bad("cold_mu", format!("must be positive and finite, got {mu}"));
            }
        }
        if ss.hard_round_max_iter == Some(0) {
            return bad(
                "safe_settings",
                "hard_round_max_iter must be at least 1 (or None for the solver's limit)".into(),
            );
        }
        if !(ss.target >= 0.0 && ss.step > 0.0 && ss.initial_margin >= 0.0 && ss.max_rounds >= 1) {
            return bad(
                "safe_settings",
                format!("target >= 0, step > 0, initial_margin >= 0, max_rounds >= 1 (got {ss:?})"),
            );
        }
        if let ActiveSet::Within(d) = ss.active_set {
            if !(d > 0.0 && d.is_finite()) {
                return bad(
                    "safe_settings",
                    format!("the active set's distance must be positive and finite, got {d}"),
                );
            }
            if !self.safe {
                return bad(
                    "safe_settings",
                    "an active set needs the safe mode (its verification adds the pairs left out)"
                        .into(),
                );
            }
        }
        if !(self.curvature_floor >= 0.0 && self.curvature_floor.is_finite()) {
            return bad(
                "curvature_floor",
                format!("must be >= 0, got {}", self.curvature_floor),
            );
        }
        if let Some(w) = self.elastic {
            if !(w > 0.0 && w.is_finite()) {
                return bad("elastic", format!("must be positive, got {w}"));
            }
        }
        if let Some(g) = &self.initial_guess {
            if g.iter().flatten().any(|v| !v.is_finite()) {
                return bad("initial_guess", "has a NaN or an infinity".into());
            }
        }
        for st in self.continuation.iter().flatten() {
            if !(st.curvature_floor >= 0.0 && st.curvature_floor.is_finite()) || st.rho == Some(0) {
                return bad("continuation", format!("bad stage {st:?}"));
            }
        }
        Ok(())
    }
}

/// An initial guess must have one configuration per knot, each with the
/// scene's number of variables.
fn check_guess(scene: &Scene, guess: &[Vec<f64>]) -> Result<(), TrajoptError> {
    let bad = |message| {
        Err(TrajoptError::InvalidOption {
            name: "initial_guess",
            message,
        })
    };
    if guess.len() != scene.knots {
        return bad(format!(
            "has {} configurations, the scene has {} knots",
            guess.len(),
            scene.knots
        ));
    }
    let nq = scene.num_variables();
    if let Some((t, q)) = guess.iter().enumerate().find(|(_, q)| q.len() != nq) {
        return bad(format!(
            "knot {t} has {} values, the scene has {nq} variables",
            q.len()
        ));
    }
    Ok(())
}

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

/// The continuation a solve uses by default. The single-level MOTT forms
/// stepped as a general NLP first solve with a strong curvature floor
/// ([`curvature_stage`]; measured: without it the drone does not converge
/// from the straight line, with it drone and dual_arm do). `mott` with the
/// auxiliary solve ([`SolveOptions::auxiliary_unknowns`]) and the bi-level
/// methods need none (measured with the auxiliary solve: 40 / 253 / 150 /
/// 196 iterations on the four scenes without it, 42 / 406 / 166 / 519
/// with it); for them the stage is the retry's other start instead.
pub fn default_continuation(options: &SolveOptions) -> Vec<Stage> {
    match options.method {
        Method::Mott if options.auxiliary_unknowns() => Vec::new(),
        Method::Mott | Method::MottLiteral => vec![curvature_stage()],
        Method::Dcol | Method::MottBilevel => Vec::new(),
    }
}

/// The continuation stage of the single-level forms: the scene's bodies
/// with curvature floor 1 (rounder, better conditioned).
pub fn curvature_stage() -> Stage {
    Stage {
        smoothing: None,
        rho: None,
        curvature_floor: 1.0,
    }
}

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
    let stages = options
        .continuation
        .clone()
        .unwrap_or_else(|| default_continuation(options));
    let (outer, outer_bodies) = options.sets.choose(scene, options)?;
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

/// One attempt of [`solve`]: the continuation `stages`, then the scene's
/// bodies (`bodies`, if the caller built them with these sets already) and
/// the safe mode's rounds.
fn attempt(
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

/// `active[p][t]`: pair `p` is constrained at knot `t` from the first
/// build. `None` (every pair everywhere) unless the active set has a
/// distance `d` on this scene ([`ActiveSet::distance`]): then the pairs
/// closer than `d` at the start's knots (the initial guess or the straight
/// line) or, with [`SafeSettings::active_fastest_timing`], at the knots of
/// the straight line at its fastest timing
/// ([`Scene::fastest_straight_line`]).
fn active_pairs(
    scene: &Scene,
    options: &SolveOptions,
    distance: Option<f64>,
) -> Result<Option<Vec<Vec<bool>>>, TrajoptError> {
    let Some(d) = distance else {
        return Ok(None);
    };
    let straight;
    let start: &[Vec<f64>] = match &options.initial_guess {
        Some(g) => g,
        None => {
            straight = scene.straight_line();
            &straight
        }
    };
    // The scene's exact clearances, per knot; transposed to [pair][knot].
    let mut clearance = start
        .iter()
        .map(|q| scene.exact_clearances(q))
        .collect::<Result<Vec<_>, _>>()?;
    if options.safe_settings.active_fastest_timing {
        for (c, q) in clearance.iter_mut().zip(scene.fastest_straight_line()) {
            for (c, fast) in c.iter_mut().zip(scene.exact_clearances(&q)?) {
                *c = c.min(fast);
            }
        }
    }
    Ok(Some(
        (0..scene.pairs.len())
            .map(|p| clearance.iter().map(|c| c[p] < d).collect())
            .collect(),
    ))
}

/// The sub-knots of [`SafeSettings::crossing_subknots`]: for every pair of
/// two free bodies, one at the middle (`s = 0.5`) of each segment where the
/// pair overlaps at either end on the straight line at its fastest timing,
/// with margin `margin`.
fn crossing_subknots(scene: &Scene, margin: f64) -> Result<Vec<SubKnot>, TrajoptError> {
    let free = |b: usize| scene.bodies[b].kind == BodyKind::Free;
    let crossing: Vec<usize> = (0..scene.pairs.len())
        .filter(|&p| free(scene.pairs[p].0) && free(scene.pairs[p].1))
        .collect();
    if crossing.is_empty() {
        return Ok(Vec::new());
    }
    let overlap = scene
        .fastest_straight_line()
        .iter()
        .map(|q| {
            let c = scene.exact_clearances(q)?;
            Ok(crossing.iter().map(|&p| c[p] < 0.0).collect::<Vec<bool>>())
        })
        .collect::<Result<Vec<_>, TrajoptError>>()?;
    let mut subknots = Vec::new();
    for (k, &pair) in crossing.iter().enumerate() {
        for (segment, ends) in overlap.windows(2).enumerate() {
            if ends[0][k] || ends[1][k] {
                subknots.push(SubKnot {
                    segment,
                    s: 0.5,
                    pair,
                    margin,
                });
            }
        }
    }
    Ok(subknots)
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

/// How much the smoothed sets of pair `p` overstate its clearance at
/// fraction `s` of segment `t` of `trajectory`: the offset of the static
/// MOTT query minus the exact distance there, at least 0 (0 when either
/// query fails).
fn local_inset(
    scene: &Scene,
    bodies: &[CollisionBody],
    trajectory: &[Vec<f64>],
    p: usize,
    t: usize,
    s: f64,
) -> f64 {
    let (Some(q0), Some(q1)) = (trajectory.get(t), trajectory.get(t + 1)) else {
        return 0.0;
    };
    let Ok(poses) = scene.body_poses(&crate::scene::interpolate(q0, q1, s)) else {
        return 0.0;
    };
    match pair_offsets(scene, bodies, &poses, p) {
        Some((phi, exact)) if (phi - exact).is_finite() => (phi - exact).max(0.0),
        _ => 0.0,
    }
}

/// How far (in segments) a passage that overlapped is looked for in later
/// rounds: a new sub-knot gets at least the largest local inset met in an
/// earlier round on a segment this close (measured on the bookshelf: the
/// book's corner slid one or two segments earlier every round; 2 gave 11
/// rounds, 4 gave 7, a pair-wide maximum 8 but made hard rounds of
/// cluttered drone variants infeasible, up to 17 rounds).
const SLIDE_SEGMENTS: usize = 4;

/// Where a segment gets sub-knots besides its sampled minimum: spread over
/// it, so that one round covers it.
const SPREAD: [f64; 3] = [0.25, 0.5, 0.75];

/// With outer sets, a certified segment next to an uncertified one of the
/// same pair gets sub-knots ([`SPREAD`]) when the pair comes closer than
/// this on it (m). Measured on the sweep (seed 1, with the sub-knot at the
/// deepest point of a covered segment), drone iterations and solves, and
/// the drone scene's iterations:
/// - no neighbour sub-knots: 18356 in 273; 142;
/// - 0.1 m: 16163 in 254; 143;
/// - 0.15 m: 15419 in 246; 125 (2 solves);
/// - 0.2 m and without the condition: 14794 in 241 and 14808 in 242; 191:
///   its round 1 entered an obstacle at knots the active set had left out.
///
/// dual_arm took 2163 iterations in 57 solves at every distance (3383 in
/// 97 without). With inner sets, whose margins grow at the knots too,
/// every variant that has them took more iterations (dual_arm `--sets
/// inner` 267 against 128), the bookshelf fewer (198 against 253): inner
/// sets keep the rules before.
const NEIGHBOUR_DISTANCE: f64 = 0.15;

/// The repair of the safe mode (module docs, step 3). Returns true when a
/// sub-knot was added (the program must be rebuilt). `inset(p, t, s)`
/// is the [`local_inset`] of pair `p` at fraction `s` of segment `t`;
/// `seen[p][t]` is the largest local inset of pair `p` met where segment
/// `t` was not certified, over the earlier rounds (updated here);
/// `active` is the active set of the first build and its distance
/// ([`ActiveSet::distance`]), if any.
#[allow(clippy::too_many_arguments)] // the repair's whole state, each used
fn repair(
    margins: &mut [Vec<f64>],
    subknots: &mut Vec<SubKnot>,
    v: &Verification,
    s: &SafeSettings,
    outer: bool,
    inset: &dyn Fn(usize, usize, f64) -> f64,
    seen: &mut [Vec<f64>],
    active: Option<(&[Vec<bool>], f64)>,
) -> bool {
    let last = v.clearance.first().map_or(0, |c| c.len().saturating_sub(1));
    // The least margin at fraction `f` of segment `t` of pair `p`: the
    // local inset there plus the target and the step.
    let floor = |p: usize, t: usize, f: f64| inset(p, t, f) + s.target + s.step;
    let mut added = false;
    for (p, m) in margins.iter_mut().enumerate() {
        // `seen[p][t]`: the largest local inset met where segment `t`
        // overlapped in an earlier round; the rows of this round are
        // recorded after the sub-knots are placed.
        let before = seen[p].clone();
        for (t, st) in seen[p].iter_mut().enumerate().take(last) {
            if !v.certified[p][t] {
                *st = st.max(inset(p, t, v.segment_argmin[p][t]));
            }
        }
        let seen_near = |t: usize| -> f64 {
            let lo = t.saturating_sub(SLIDE_SEGMENTS);
            let hi = (t + SLIDE_SEGMENTS + 1).min(before.len());
            before
                .get(lo..hi)
                .map_or(0.0, |b| b.iter().copied().fold(0.0, f64::max))
        };
        if !outer {
            for (t, (mt, &c)) in m
                .iter_mut()
                .zip(&v.clearance[p])
                .enumerate()
                .take(last)
                .skip(1)
            {
                if c < s.target {
                    let grown = *mt + s.target - c + s.step + 0.5 * *mt;
                    *mt = grown.max(floor(p, t, 0.0));
                }
            }
        }
        // A new sub-knot at fraction `f` of segment `t`: the larger of its
        // floor and the insets met nearby in earlier rounds.
        let new_subknot = |t: usize, f: f64| SubKnot {
            segment: t,
            s: f,
            pair: p,
            margin: floor(p, t, f).max(seen_near(t) + s.target + s.step),
        };
        // The pair's sub-knots between the knots of segment `t`.
        let on_segment = |k: &SubKnot, t: usize| k.pair == p && k.segment == t && k.s != 0.0;
        let has_subknots = |ks: &[SubKnot], t: usize| ks.iter().any(|k| on_segment(k, t));
        // With outer sets, certified segments next to an uncertified one,
        // where the pair comes within `NEIGHBOUR_DISTANCE`, get sub-knots
        // too: the round after a repair tends to move the overlap there.
        let uncertified = |t: usize| t < last && !v.certified[p][t];
        if outer {
            for t in 0..last {
                let beside = (t > 0 && uncertified(t - 1)) || uncertified(t + 1);
                if uncertified(t)
                    || !beside
                    || v.segment_min[p][t] > NEIGHBOUR_DISTANCE
                    || has_subknots(subknots, t)
                {
                    continue;
                }
                subknots.extend(SPREAD.iter().map(|&f| new_subknot(t, f)));
                added = true;
            }
        }
        for t in 0..last {
            if v.certified[p][t] {
                continue;
            }
            let seg = v.segment_min[p][t];
            let raise = (s.target - seg).max(0.0) + s.step;
            let deepest = v.segment_argmin[p][t].clamp(0.05, 0.95);
            let near_deepest = |f: f64| (f - deepest).abs() < 0.1;
            if !has_subknots(subknots, t) {
                // Sub-knots at the sampled minimum and spread over the
                // segment, so that one round covers it.
                subknots.push(new_subknot(t, deepest));
                for &f in SPREAD.iter().filter(|&&f| !near_deepest(f)) {
                    subknots.push(new_subknot(t, f));
                }
                added = true;
            } else {
                for k in subknots.iter_mut().filter(|k| on_segment(k, t)) {
                    let grown = k.margin + raise + 0.5 * k.margin;
                    k.margin = grown.max(floor(p, t, k.s));
                }
                // With outer sets, every fraction of the segment that no
                // sub-knot covers (none within 0.1) gets one, its deepest
                // point first:
                // - raising margins elsewhere on the segment does not lift
                //   the deepest point (measured on drone with neighbour
                //   sub-knots: a segment whose one sub-knot was at 0.5
                //   touched at 0.27 for five rounds);
                // - a segment whose sub-knots do not spread over it (a
                //   crossing sub-knot alone at its middle) gets the spread,
                //   as a segment repaired for the first time does (measured
                //   on a variant of freebody with a third box: with its one
                //   sub-knot at 0.5 the segment stayed 8 mm deep for two
                //   more rounds).
                if outer {
                    for f in std::iter::once(deepest).chain(SPREAD) {
                        let near = |k: &SubKnot| on_segment(k, t) && (k.s - f).abs() < 0.1;
                        if !subknots.iter().any(near) {
                            subknots.push(new_subknot(t, f));
                            added = true;
                        }
                    }
                }
            }
        }
    }
    // The active set: a pair left out at a knot gets its constraint there
    // (a sub-knot at `s = 0`) once it comes closer than the distance; one
    // that has it keeps the knot's margin.
    if let Some((active, distance)) = active {
        for (p, m) in margins.iter().enumerate() {
            for t in 1..last {
                if active[p][t] {
                    continue;
                }
                let at_knot = |k: &&mut SubKnot| k.s == 0.0 && k.pair == p && k.segment == t;
                match subknots.iter_mut().find(at_knot) {
                    Some(k) => k.margin = m[t],
                    None if v.clearance[p][t] < distance => {
                        subknots.push(SubKnot {
                            segment: t,
                            s: 0.0,
                            pair: p,
                            margin: m[t],
                        });
                        added = true;
                    }
                    None => {}
                }
            }
        }
    }
    added
}

/// The configuration at every knot.
fn trajectory_of(tp: &TrajectoryProgram, r: &MathematicalProgramResult) -> Vec<Vec<f64>> {
    (0..tp.q.rows())
        .map(|t| r.get_solution(&tp.q.row(t)).as_slice().to_vec())
        .collect()
}

/// The solver's offset of every pair at every knot (`phi` of MOTT, or
/// `l (alpha - 1)` of minimum scaling), `np` pairs; NaN at the fixed end
/// knots and where the active set left a pair out.
fn offsets(
    tp: &TrajectoryProgram,
    r: &MathematicalProgramResult,
    np: usize,
) -> Result<Vec<Vec<f64>>, TrajoptError> {
    let mut phi = vec![vec![f64::NAN; tp.q.rows()]; np];
    // The knots' constraints, and the pairs the active set added at knots.
    let at_knots = tp.knots.iter().chain(
        tp.between
            .iter()
            .zip(&tp.subknots)
            .filter(|(_, sk)| sk.s == 0.0)
            .map(|(k, _)| k),
    );
    for k in at_knots {
        let values: Vec<f64> = if k.z.is_empty() {
            let mut v = tp
                .prog
                .evaluate_binding(&k.constraint, r.x())
                .map_err(|e| TrajoptError::Evaluation {
                    context: format!("collision offsets at knot {}", k.knot),
                    message: e.to_string(),
                })?;
            // Remove the elastic slack: report the offset itself.
            for (i, vi) in v.iter_mut().enumerate() {
                if let Some(s) = k.slacks.get(i) {
                    *vi -= r.get_solution_var(s);
                }
            }
            v
        } else {
            k.z.iter()
                .map(|z| r.get_solution_var(z[crate::mott_constraint::MottForm::PHI]))
                .collect()
        };
        for (&p, v) in k.pairs.iter().zip(values) {
            if let Some(row) = phi.get_mut(p) {
                row[k.knot] = v;
            }
        }
    }
    Ok(phi)
}

fn pose_json(p: &mott_geometry::Pose) -> PoseJson {
    let r = p.rotation_matrix();
    PoseJson {
        translation: [p.translation.x, p.translation.y, p.translation.z],
        rotation: [
            [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
            [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
            [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
        ],
    }
}

/// Facet vertex indices ordered counter-clockwise seen from outside.
fn ordered_face(poly: &mott_geometry::Polytope, facet: usize) -> Vec<usize> {
    let n = poly.normals()[facet];
    let idx = &poly.facet_vertices()[facet];
    let verts = poly.vertices();
    let c: Vector3<f64> =
        idx.iter().map(|&i| verts[i].coords).sum::<Vector3<f64>>() / idx.len().max(1) as f64;
    let e1 = (verts[idx[0]].coords - c).normalize();
    let e2 = n.cross(&e1);
    let mut with_angle: Vec<(f64, usize)> = idx
        .iter()
        .map(|&i| {
            let d = verts[i].coords - c;
            (d.dot(&e2).atan2(d.dot(&e1)), i)
        })
        .collect();
    with_angle.sort_by(|a, b| a.0.total_cmp(&b.0));
    with_angle.into_iter().map(|(_, i)| i).collect()
}

fn body_reports(
    scene: &Scene,
    bodies: &[CollisionBody],
    trajectory: &[Vec<f64>],
) -> Result<Vec<BodyJson>, TrajoptError> {
    let poses: Vec<Vec<mott_geometry::Pose>> = trajectory
        .iter()
        .map(|q| scene.body_poses(q))
        .collect::<Result<_, _>>()?;
    Ok(scene
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let poly = &body.polytope;
            BodyJson {
                name: body.name.clone(),
                kind: match body.kind {
                    BodyKind::Free => BodyKindJson::Free,
                    BodyKind::Static => BodyKindJson::Static,
                    BodyKind::RobotLink => BodyKindJson::RobotLink,
                },
                vertices: poly.vertices().iter().map(|v| [v.x, v.y, v.z]).collect(),
                faces: (0..poly.num_facets())
                    .filter(|&f| poly.facet_vertices()[f].len() >= 3)
                    .map(|f| ordered_face(poly, f))
                    .collect(),
                poses: poses.iter().map(|p| pose_json(&p[b])).collect(),
                inset: bodies[b].inset,
            }
        })
        .collect())
}

fn pair_reports(scene: &Scene, v: &Verification, phi: &[Vec<f64>]) -> Vec<PairJson> {
    scene
        .pairs
        .iter()
        .enumerate()
        .map(|(p, &(a, b))| PairJson {
            name: scene.pair_name(p).unwrap_or_default(),
            body_a: a,
            body_b: b,
            clearance: v.clearance[p].clone(),
            phi: phi
                .get(p)
                .cloned()
                .unwrap_or_else(|| vec![f64::NAN; scene.knots]),
            segment_min: v.segment_min[p].clone(),
            certified: v.certified[p].iter().all(|&c| c),
        })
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

    /// One pair, 8 knots (7 segments): segment 3 overlaps (its deepest
    /// point at 0.45), every other segment is certified; the pair is 0.05 m
    /// away on segment 2 and 0.3 m on the others.
    fn one_overlapping_segment() -> Verification {
        let mut segment_min = vec![vec![0.3; 7]];
        segment_min[0][2] = 0.05;
        segment_min[0][3] = -0.01;
        let mut certified = vec![vec![true; 7]];
        certified[0][3] = false;
        let mut segment_argmin = vec![vec![0.0; 7]];
        segment_argmin[0][3] = 0.45;
        Verification {
            clearance: vec![vec![0.3; 8]],
            segment_min,
            certified,
            segment_argmin,
        }
    }

    fn repaired(outer: bool, subknots: &mut Vec<SubKnot>) -> bool {
        let v = one_overlapping_segment();
        let mut margins = vec![vec![1e-3; 8]];
        let mut seen = vec![vec![0.0; 8]];
        let inset = |_: usize, _: usize, _: f64| 0.0;
        let s = SafeSettings::default();
        repair(
            &mut margins,
            subknots,
            &v,
            &s,
            outer,
            &inset,
            &mut seen,
            None,
        )
    }

    fn fractions(subknots: &[SubKnot], segment: usize) -> Vec<f64> {
        let mut f: Vec<f64> = subknots
            .iter()
            .filter(|k| k.segment == segment)
            .map(|k| k.s)
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    #[test]
    fn outer_sets_give_near_neighbour_segments_sub_knots() {
        let mut subknots = Vec::new();
        assert!(repaired(true, &mut subknots));
        // The overlapping segment: its deepest point and the spread,
        // without 0.5 (within 0.1 of 0.45).
        assert_eq!(fractions(&subknots, 3), vec![0.25, 0.45, 0.75]);
        // Its neighbour within NEIGHBOUR_DISTANCE: the spread; the one
        // beyond it: none.
        assert_eq!(fractions(&subknots, 2), SPREAD.to_vec());
        assert!(fractions(&subknots, 4).is_empty());
        assert_eq!(subknots.len(), 6);
        // Inner sets: the overlapping segment only.
        let mut inner = Vec::new();
        assert!(repaired(false, &mut inner));
        assert_eq!(fractions(&inner, 3), vec![0.25, 0.45, 0.75]);
        assert_eq!(inner.len(), 3);
    }

    #[test]
    fn outer_sets_add_a_sub_knot_at_an_uncovered_deepest_point() {
        // The overlapping segment has one sub-knot, at 0.8: with outer
        // sets its margin grows, the deepest point (0.45) gets one, and so
        // does the one fraction of the spread that neither covers (0.25);
        // with inner sets only the margin grows.
        let old = SubKnot {
            segment: 3,
            s: 0.8,
            pair: 0,
            margin: 1e-3,
        };
        for outer in [true, false] {
            let mut subknots = vec![old];
            repaired(outer, &mut subknots);
            let on_3 = fractions(&subknots, 3);
            let expected = if outer {
                vec![0.25, 0.45, 0.8]
            } else {
                vec![0.8]
            };
            assert_eq!(on_3, expected);
            let grown = subknots.iter().find(|k| k.segment == 3 && k.s == 0.8);
            assert!(grown.is_some_and(|k| k.margin > old.margin));
        }
        // A sub-knot within 0.1 of the deepest point covers it.
        let mut subknots = vec![SubKnot { s: 0.45, ..old }];
        repaired(true, &mut subknots);
        assert_eq!(fractions(&subknots, 3), vec![0.25, 0.45, 0.75]);
    }

    #[test]
    fn a_crossing_sub_knot_alone_gets_the_spread_with_outer_sets() {
        // A crossing sub-knot at the middle of the overlapping segment:
        // it covers the deepest point (0.45), so the segment gets the rest
        // of the spread; a segment that has it already gets nothing more.
        let crossing = SubKnot {
            segment: 3,
            s: 0.5,
            pair: 0,
            margin: 1e-3,
        };
        let mut subknots = vec![crossing];
        assert!(repaired(true, &mut subknots));
        assert_eq!(fractions(&subknots, 3), SPREAD.to_vec());
        let spread: Vec<SubKnot> = SPREAD.iter().map(|&s| SubKnot { s, ..crossing }).collect();
        let mut subknots = spread.clone();
        repaired(true, &mut subknots);
        assert_eq!(fractions(&subknots, 3), SPREAD.to_vec());
        // Inner sets: only the margin grows.
        let mut subknots = vec![crossing];
        repaired(false, &mut subknots);
        assert_eq!(fractions(&subknots, 3), vec![0.5]);
        assert!(subknots[0].margin > crossing.margin);
    }

    #[test]
    fn crossing_sub_knots_are_for_pairs_of_free_bodies_only() {
        // Two boxes swap places along x (they overlap mid-way on the
        // straight line at its fastest timing); `a` also passes through
        // a static slab, which gets none.
        let text = r#"{
          "format": 1, "name": "crossing", "knots": 11, "rho": 3,
          "limits": {"dlin": 0.25, "dang": 0.2},
          "bodies": [
            {"name": "a", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
             "start": [-1, 0, 0, 0, 0, 0], "goal": [1, 0, 0, 0, 0, 0]},
            {"name": "b", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
             "start": [1, 0.05, 0, 0, 0, 0], "goal": [-1, 0.05, 0, 0, 0, 0]},
            {"name": "slab", "kind": "static", "shape": {"box": [0.05, 0.5, 0.5]},
             "pose": [0.5, 0, 0.2, 0, 0, 0]}
          ],
          "pairs": [["a", "b"], ["a", "slab"]]
        }"#;
        let scene = crate::scene::SceneLoader::new()
            .load_str(text, "<string>", None)
            .unwrap();
        let fast = scene.fastest_straight_line();
        // 2 m in 8 steps: the boxes overlap at knot 4 only (both at x = 0).
        let overlapping: Vec<usize> = (0..scene.knots)
            .filter(|&t| scene.exact_clearances(&fast[t]).unwrap()[0] < 0.0)
            .collect();
        assert_eq!(overlapping, vec![4]);
        assert!(scene.exact_clearances(&fast[6]).unwrap()[1] < 0.0);
        let subknots = crossing_subknots(&scene, 2e-3).unwrap();
        let segments: Vec<usize> = subknots.iter().map(|k| k.segment).collect();
        assert_eq!(segments, vec![3, 4]);
        for k in &subknots {
            assert_eq!((k.pair, k.s, k.margin), (0, 0.5, 2e-3));
        }
    }
}
