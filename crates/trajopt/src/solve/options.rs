//! The options of [`super::solve`]: the backend, the method's settings,
//! the safe mode's settings, the active set, the sets and the
//! continuation stages, each validated before a solve starts.

use super::SceneBodies;
use super::repair::pair_offsets;
use crate::bodies::CollisionBody;
use crate::error::TrajoptError;
use crate::problem::{Method, collision_bodies};
use crate::scene::Scene;
use mott_geometry::Smoothing;
use mott_program::{InteriorPointSettings, IpoptSettings, MuStrategy, OptionValue};
use std::sync::Arc;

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
/// [`SubKnot`](crate::problem::SubKnot) at `s = 0`) once a round brings it
/// closer than `d` (if the elastic first solve drove such pairs into
/// overlap, that solve is done again from the start with them). On dual_arm 39 of its 450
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
/// // `auto`: the scene's own distance, else 0.1 m, in safe mode only.
/// assert_eq!(ActiveSet::Auto.distance(true, None), Some(0.1));
/// assert_eq!(ActiveSet::Auto.distance(true, Some(0.05)), Some(0.05));
/// assert_eq!(ActiveSet::Auto.distance(false, Some(0.05)), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ActiveSet {
    /// Every pair at every knot.
    All,
    /// The pairs closer than this distance (m, positive and finite).
    Within(f64),
    /// [`ActiveSet::Within`] the scene's distance
    /// ([`Scene::active_distance`](crate::scene::Scene::active_distance),
    /// else [`ActiveSet::AUTO_DISTANCE`]) in safe mode, [`ActiveSet::All`]
    /// without it (the default). Measured: it halved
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
    /// The distance of [`ActiveSet::Auto`] for a scene that names none
    /// (m).
    pub const AUTO_DISTANCE: f64 = 0.1;

    /// The distance this active set uses, in safe mode or not, for a scene
    /// whose own distance is `scene` (`None`: every pair at every knot).
    pub fn distance(self, safe: bool, scene: Option<f64>) -> Option<f64> {
        match self {
            ActiveSet::All => None,
            ActiveSet::Within(d) => Some(d),
            ActiveSet::Auto => safe.then_some(scene.unwrap_or(Self::AUTO_DISTANCE)),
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
/// thicker bodies, which can close a narrow passage. At the bookshelf's
/// goal (2 cm each side of the book) the book's and the shelf's outer sets
/// overlap, and from the straight line `Sets::Outer` does not solve it;
/// from the fastest timing ([`Start`]) it does, in one solve.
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
    /// apart at the start and at the goal, or, where they are not (a narrow
    /// endpoint), when the first solve starts at the fastest timing
    /// ([`Start`]); inner otherwise, and for the other methods and
    /// configurations (the default). If the solve with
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
    /// Whether the solve of `scene` with `options` uses outer sets (in its
    /// first attempt).
    pub fn outer(self, scene: &Scene, options: &SolveOptions) -> Result<bool, TrajoptError> {
        let options = SolveOptions {
            sets: self,
            ..options.clone()
        };
        Ok(plan(scene, &options)?.outer)
    }
}

/// What a solve's first attempt starts with: the sets, the start, and the
/// outer bodies when the choice built them (the attempt uses them).
pub(super) struct Plan {
    /// Outer sets.
    pub(super) outer: bool,
    /// The scene's outer bodies, when `outer` and the check built them.
    pub(super) outer_bodies: Option<SceneBodies>,
    /// The start when the options give no initial guess (never `Auto`).
    pub(super) start: Start,
}

/// [`Sets`] and [`Start`] of the first attempt, which depend on each other
/// at a narrow endpoint ([`Start::Auto`]): there `Sets::Auto` chooses outer
/// sets only from the fastest timing (from the straight line the
/// bookshelf's outer sets are not certified in 15 rounds, inner ones in
/// 8), and `Start::Auto` chooses the fastest timing.
pub(super) fn plan(scene: &Scene, options: &SolveOptions) -> Result<Plan, TrajoptError> {
    let auto_outer = options.sets == Sets::Auto && options.safe && options.auxiliary_unknowns();
    // The outer bodies and the endpoints' check, only where a choice needs
    // them.
    let narrow = if auto_outer || options.start == Start::Auto {
        let bodies = collision_bodies(scene, options.curvature_floor, true)?;
        let need = options.safe_settings.initial_margin;
        let narrow = ![&scene.start, &scene.goal]
            .into_iter()
            .all(|q| outer_offsets_at_least(scene, &bodies, q, need));
        Some((narrow, bodies))
    } else {
        None
    };
    let is_narrow = narrow.as_ref().is_some_and(|(n, _)| *n);
    let start = match options.start {
        Start::Auto if is_narrow => Start::FastestTiming,
        Start::Auto => Start::StraightLine,
        s => s,
    };
    let fastest = options.initial_guess.is_none() && start == Start::FastestTiming;
    let outer = match options.sets {
        Sets::Inner => false,
        Sets::Outer => true,
        Sets::Auto => auto_outer && (!is_narrow || fastest),
    };
    // The check's bodies are the attempt's when it takes outer sets.
    let outer_bodies = match narrow {
        Some((_, bodies)) if outer => Some(Arc::new(bodies)),
        _ => None,
    };
    Ok(Plan {
        outer,
        outer_bodies,
        start,
    })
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

/// Where the first solve starts when [`SolveOptions::initial_guess`] is
/// not given: the straight line from start to goal at one of two timings.
///
/// ```
/// use mott_trajopt::solve::Start;
/// assert_eq!("fastest".parse::<Start>(), Ok(Start::FastestTiming));
/// assert_eq!("line".parse::<Start>(), Ok(Start::StraightLine));
/// assert_eq!("auto".parse::<Start>(), Ok(Start::Auto));
/// assert!("curve".parse::<Start>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Start {
    /// [`Start::FastestTiming`] when an endpoint is *narrow*, some pair's
    /// outer sets closer than [`SafeSettings::initial_margin`] at the start
    /// or at the goal (the bodies are there within the smoothing's
    /// inflation of each other, as the book in the bookshelf's slot);
    /// [`Start::StraightLine`] otherwise (the default). Measured on the
    /// bookshelf (`docs/trajectory.md`, "The start"): the straight line's
    /// timing reaches the slot in its last knots, and every method's first
    /// solve lifts the book over the bookend too late; from the fastest
    /// timing `mott` with outer sets is certified by its first solve at
    /// every knot count from 20 to 35 (39-57 iterations, against 181-2651
    /// in 5-21 solves from the line), `mott-bilevel` in 116 iterations
    /// against 268 and `dcol` in 305 against 2643. On the scenes without a
    /// narrow endpoint the line stays: from the fastest timing the drone
    /// takes 241 iterations in 4 solves against 82 in 2.
    #[default]
    Auto,
    /// The paper's: knot `t` at fraction `t / (T - 1)` of the line
    /// ([`Scene::straight_line`]).
    StraightLine,
    /// The same line at the fastest timing the velocity limits allow, the
    /// goal held once reached ([`Scene::fastest_straight_line`]).
    FastestTiming,
}

impl Start {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Start::Auto => "auto",
            Start::StraightLine => "line",
            Start::FastestTiming => "fastest",
        }
    }

    /// The start of a solve of `scene` with `options` (never `Auto`).
    pub fn resolve(self, scene: &Scene, options: &SolveOptions) -> Result<Start, TrajoptError> {
        let options = SolveOptions {
            start: self,
            ..options.clone()
        };
        Ok(plan(scene, &options)?.start)
    }
}

impl std::str::FromStr for Start {
    type Err = String;

    /// `auto`, `line` or `fastest`.
    fn from_str(text: &str) -> Result<Self, String> {
        [Start::Auto, Start::StraightLine, Start::FastestTiming]
            .into_iter()
            .find(|s| s.name() == text)
            .ok_or_else(|| format!("unknown start `{text}` (expected auto, line or fastest)"))
    }
}

/// The default initial barrier parameter of the cold solves of `mott` and
/// `mott-bilevel` ([`SolveOptions::cold_mu`]). At 0.1 the first solve of
/// the drone spent 34 of its 52 iterations at that barrier parameter,
/// with inertia corrections up to `delta_w = 100`; at 0.3 it takes 49
/// iterations in all.
pub const MOTT_COLD_MU: f64 = 0.3;

/// When a solve of the interior-point backend that does not reach its
/// tolerance stops as acceptable ([`SolveOptions::acceptable_stop`]): after
/// `iterations` consecutive iterates within `acceptable_tol`, each of which
/// changed the objective by at most `objective_change` relative to
/// `max(1, |f|)` (the backend's `acceptable_iter` and
/// `acceptable_obj_change_tol`).
///
/// ```
/// use mott_trajopt::{AcceptableStop, Method, SolveOptions};
/// let stop: AcceptableStop = "3:1e-5".parse().unwrap();
/// assert_eq!(stop, AcceptableStop { iterations: 3, objective_change: 1e-5 });
/// assert_eq!("ipopt".parse::<AcceptableStop>().unwrap().iterations, 15);
/// assert!("5:-1".parse::<AcceptableStop>().is_err());
/// // The default: the MOTT methods' stop, Ipopt's for the others.
/// let mut options = SolveOptions::default();
/// assert_eq!(options.acceptable_stop(), stop);
/// options.method = Method::Dcol;
/// assert_eq!(options.acceptable_stop().iterations, 15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceptableStop {
    /// Consecutive acceptable iterates (`acceptable_iter`).
    pub iterations: usize,
    /// Largest relative change of the objective from one acceptable
    /// iterate to the next (`acceptable_obj_change_tol`; 1e20: no test).
    pub objective_change: f64,
}

impl AcceptableStop {
    /// The stop that interior-point settings state (`acceptable_iter`,
    /// `acceptable_obj_change_tol`); with the defaults, Ipopt's.
    pub fn of(settings: &InteriorPointSettings) -> Self {
        AcceptableStop {
            iterations: settings.acceptable_iter,
            objective_change: settings.acceptable_obj_change_tol,
        }
    }
}

impl std::str::FromStr for AcceptableStop {
    type Err = String;

    /// `ITERATIONS:CHANGE`, e.g. `5:1e-5`, or `ipopt` for Ipopt's
    /// default (`15:1e20`, no objective test).
    fn from_str(text: &str) -> Result<Self, String> {
        if text == "ipopt" {
            return Ok(AcceptableStop::of(&InteriorPointSettings::default()));
        }
        let parsed = text.split_once(':').and_then(|(n, c)| {
            let stop = AcceptableStop {
                iterations: n.parse().ok()?,
                objective_change: c.parse().ok()?,
            };
            (stop.objective_change >= 0.0).then_some(stop)
        });
        parsed.ok_or_else(|| {
            format!(
                "expected `ITERATIONS:CHANGE` (a count and a non-negative relative change, e.g. `5:1e-5`) or `ipopt`, got `{text}`"
            )
        })
    }
}

/// The acceptable stop of `mott` and `mott-bilevel` with the
/// interior-point backend ([`SolveOptions::acceptable_stop`]): 3
/// iterates whose objective changed by at most 1e-5 (relative). Ipopt's
/// default, 15 iterates and no objective test, left the bookshelf's one
/// solve 14 iterations at the barrier parameter's floor, the objective
/// settled to 7 digits, the dual infeasibility falling by a few per cent
/// an iteration under inertia corrections. 5 iterates until the
/// nineteenth session; 3 keep every variant of the sweep certified with
/// 2.4 % fewer iterations (docs/trajectory.md, "The acceptable stop").
pub const MOTT_ACCEPTABLE_STOP: AcceptableStop = AcceptableStop {
    iterations: 3,
    objective_change: 1e-5,
};

/// Options of [`solve`](super::solve).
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
    /// from start to goal, the paper's convention, at the timing `start`
    /// chooses).
    pub initial_guess: Option<Vec<Vec<f64>>>,
    /// The start when `initial_guess` is `None` ([`Start`]).
    pub start: Start,
    /// Continuation stages solved before the scene's own bodies (`None`:
    /// [`default_continuation`] of the method).
    pub continuation: Option<Vec<Stage>>,
    /// Settings of the interior-point backend (by default `tol` 1e-6,
    /// `acceptable_tol` 1e-2, `constr_viol_tol` 1e-8, `max_iter` 1000 and
    /// Ipopt's refinement target `residual_ratio_max` 1e-10; the rest as
    /// [`InteriorPointSettings::default`]).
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
    /// When a solve of the interior-point backend that does not reach its
    /// tolerance stops as acceptable. `None` (the default):
    /// [`MOTT_ACCEPTABLE_STOP`] for `mott` and `mott-bilevel`, the
    /// backend's own settings in [`SolveOptions::interior_point`]
    /// (`acceptable_iter`, `acceptable_obj_change_tol`: Ipopt's 15 and no
    /// objective test) for the other methods
    /// ([`SolveOptions::acceptable_stop`]). Measured: the bookshelf 42 ->
    /// 36 iterations, the sweep's bookshelf family (seeds 1-6) 5086 -> 4597,
    /// the other families within 1 %, all 960 variants certified; with it
    /// `mott-literal` no longer solves freebody (3640 iterations, not
    /// certified, against 3255 certified), hence not for it.
    pub acceptable: Option<AcceptableStop>,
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
            start: Start::default(),
            continuation: None,
            // Stop at an acceptable point after 15 iterations without
            // progress to `tol`: the minimum-scaling baseline is not
            // differentiable where its LP's active set changes, and never
            // reaches a tight tolerance (measured: the iteration limit with
            // the optimal cost on a one-pair scene).
            //
            // Refinement of the KKT solves to Ipopt's residual ratio (1e-10)
            // instead of the backend's 1e-12: the same iterations on the
            // four scenes (bookshelf 253 against 255) and 1.8-6.4 % fewer
            // instructions (docs/benchmarks.md, "Refinement to Ipopt's
            // residual ratio").
            interior_point: InteriorPointSettings {
                tol: 1e-6,
                acceptable_tol: 1e-2,
                constr_viol_tol: 1e-8,
                max_iter: 1000,
                residual_ratio_max: 1e-10,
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
            acceptable: None,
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

    /// The acceptable stop of the interior-point backend's solves
    /// ([`SolveOptions::acceptable`]).
    pub fn acceptable_stop(&self) -> AcceptableStop {
        match (self.acceptable, self.method) {
            (Some(stop), _) => stop,
            (None, Method::Mott | Method::MottBilevel) => MOTT_ACCEPTABLE_STOP,
            (None, _) => AcceptableStop::of(&self.interior_point),
        }
    }

    /// Checks every option; the error names the bad one.
    pub fn validate(&self) -> Result<(), TrajoptError> {
        let bad = |name, message: String| Err(TrajoptError::InvalidOption { name, message });
        let ss = &self.safe_settings;
        if let Some(stop) = self.acceptable {
            if stop.objective_change.is_nan() || stop.objective_change < 0.0 {
                return bad(
                    "acceptable",
                    format!(
                        "the objective change must be non-negative, got {}",
                        stop.objective_change
                    ),
                );
            }
        }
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
pub(super) fn check_guess(scene: &Scene, guess: &[Vec<f64>]) -> Result<(), TrajoptError> {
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
