//! The JSON report of a trajectory solve: what `mott solve --json` prints,
//! what `mott solve --out DIR` saves as `result.json`, and what `mott
//! render` reads back. The schema is documented in `docs/cli.md`; fields
//! are only ever added.
//!
//! Everything needed to draw the result is inside: each body's exact
//! polytope (body-frame vertices and faces) and its world pose at every
//! knot, so a reader needs no scene file, URDF or kinematics.

use serde::{Deserialize, Deserializer, Serialize};

/// JSON has no NaN: serde_json writes NaN (an offset at a fixed end knot, a
/// dual infeasibility NLopt does not report) as `null`. These read `null`
/// back as NaN, so that a saved report round-trips.
mod nan {
    use super::*;

    /// An `f64` that may be `null`.
    pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }

    /// A list of `f64` that may contain `null`.
    pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?
            .into_iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect())
    }

    /// A list of lists of `f64` that may contain `null`.
    pub fn vec2<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
        Ok(Vec::<Vec<Option<f64>>>::deserialize(d)?
            .into_iter()
            .map(|row| row.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
            .collect())
    }
}

/// A world pose: translation and row-major 3x3 rotation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseJson {
    /// Translation (m).
    pub translation: [f64; 3],
    /// Rotation matrix, rows.
    pub rotation: [[f64; 3]; 3],
}

/// The pose's translation and rotation matrix.
impl From<&mott_geometry::Pose> for PoseJson {
    fn from(p: &mott_geometry::Pose) -> Self {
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
}

/// What a body is in the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKindJson {
    /// A free-flying body (6 coordinates).
    Free,
    /// A body that does not move.
    Static,
    /// A collision body of a robot link.
    RobotLink,
}

/// One collision body: its exact polytope and where it is at every knot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyJson {
    /// The body's name (`book`, `left_hand`, ...).
    pub name: String,
    /// Free, static or robot link.
    pub kind: BodyKindJson,
    /// Vertices of the exact polytope in the body frame (m).
    pub vertices: Vec<[f64; 3]>,
    /// Faces: vertex indices of each facet, counter-clockwise seen from
    /// outside.
    pub faces: Vec<Vec<usize>>,
    /// The world pose of the body frame at every knot.
    pub poses: Vec<PoseJson>,
    /// The largest distance from a point of the polytope to its smoothed
    /// set (m): the margin the safe mode adds per body.
    #[serde(deserialize_with = "nan::f64")]
    pub inset: f64,
}

/// Clearances of one collision pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairJson {
    /// `"a-b"`.
    pub name: String,
    /// First body (index into `bodies`).
    pub body_a: usize,
    /// Second body.
    pub body_b: usize,
    /// Exact signed distance of the polytopes at every knot (m; negative:
    /// penetration depth).
    #[serde(deserialize_with = "nan::vec")]
    pub clearance: Vec<f64>,
    /// The offset `phi` the solver found at every knot (smoothed sets; for
    /// `dcol` `l (alpha - 1)`, the minimum scaling times the pair's length,
    /// see [`crate::dcol_constraint`]).
    #[serde(deserialize_with = "nan::vec")]
    pub phi: Vec<f64>,
    /// Smallest exact signed distance along each segment between knots
    /// (`knots - 1` entries).
    #[serde(deserialize_with = "nan::vec")]
    pub segment_min: Vec<f64>,
    /// True when every segment of this pair is certified collision-free by
    /// conservative advancement (not only sampled).
    pub certified: bool,
}

/// One solver iteration, for convergence plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationJson {
    /// Iteration number.
    pub iteration: usize,
    /// Objective.
    #[serde(deserialize_with = "nan::f64")]
    pub objective: f64,
    /// Primal infeasibility.
    #[serde(deserialize_with = "nan::f64")]
    pub primal_infeasibility: f64,
    /// Dual infeasibility.
    #[serde(deserialize_with = "nan::f64")]
    pub dual_infeasibility: f64,
    /// Which solve of the sequence: the continuation stages first, then
    /// the scene's own bodies, then the repair rounds (0 = the first solve).
    pub round: usize,
}

impl SolveReport {
    /// Reads a report from JSON, `null` numbers as NaN.
    pub fn from_json(text: &str) -> Result<SolveReport, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// The report of one solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// The scene's name.
    pub scene: String,
    /// `mott`, `mott-literal`, `mott-bilevel` or `dcol`.
    pub method: String,
    /// The superquadric exponent.
    pub rho: u32,
    /// The smoothing (`paper` or `one-sided`).
    pub smoothing: String,
    /// Whether the safe mode was on.
    pub safe: bool,
    /// Whether the smoothed sets contained the polytopes (outer sets,
    /// [`crate::solve::Sets`]) rather than lying inside them.
    #[serde(default)]
    pub outer_sets: bool,
    /// Where the first solve started: `line` (the straight line),
    /// `fastest` (the straight line at its fastest timing) or `guess` (the
    /// caller's initial guess) ([`crate::solve::Start`]).
    #[serde(default)]
    pub start: String,
    /// The active set's distance on this scene (m), `null` when every
    /// pair was constrained at every knot
    /// ([`crate::solve::ActiveSet::distance`]).
    #[serde(default)]
    pub active_distance: Option<f64>,
    /// True when the solver converged and, in safe mode, the exact
    /// clearance is certified non-negative at and between the knots;
    /// without the safe mode, when every offset meets its margin (no
    /// elastic slack left).
    pub success: bool,
    /// The solver's status of the last solve.
    pub status: String,
    /// Why it failed, if it did.
    pub failure: Option<String>,
    /// Wall time of the whole solve (set-up, every safe-mode round,
    /// verification), ms.
    #[serde(deserialize_with = "nan::f64")]
    pub solve_ms: f64,
    /// Solver iterations, summed over rounds.
    pub iterations: usize,
    /// Solves run: the continuation stages, the solve with the scene's
    /// bodies and the repair rounds after it (default `mott` without any
    /// repair: 2, one `g1.0` stage and the scene's bodies).
    pub rounds: usize,
    /// The final objective.
    #[serde(deserialize_with = "nan::f64")]
    pub cost: f64,
    /// Smallest exact clearance over all pairs, knots and segments (m).
    #[serde(deserialize_with = "nan::f64")]
    pub min_exact_clearance: f64,
    /// Smallest exact clearance over the knots only (m).
    #[serde(deserialize_with = "nan::f64")]
    pub min_knot_clearance: f64,
    /// Names of the configuration coordinates (`book.x` .. `book.yaw`, URDF
    /// joint names).
    pub variables: Vec<String>,
    /// One list of values per knot, in the order of `variables`.
    #[serde(deserialize_with = "nan::vec2")]
    pub trajectory: Vec<Vec<f64>>,
    /// Every collision body.
    pub bodies: Vec<BodyJson>,
    /// Every collision pair with its clearances.
    pub pairs: Vec<PairJson>,
    /// The solver's iterations (all rounds).
    pub convergence: Vec<IterationJson>,
    /// Set when the first attempt failed and the scene was solved again
    /// (safe mode: with inner sets after outer ones, without the
    /// continuation stages or through them): why the first attempt failed,
    /// followed by each failed retry's reason (`; solved again ...: ...`)
    /// when the solve succeeded on a later one. `rounds`, `iterations`,
    /// `solve_ms` and `convergence` count every attempt.
    #[serde(default)]
    pub first_attempt_failure: Option<String>,
}
