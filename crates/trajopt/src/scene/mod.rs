//! Scenes: the bodies, robots, pairs, endpoints and limits of a trajectory
//! problem, read from a scene file (JSON, format 1, documented in
//! `docs/scene-format.md`) and checked before any solve.
//!
//! A [`Scene`] holds one kinematic forest ([`mott_kinematics::Model`]) for
//! everything: a root link `world`; each free body as six variables
//! `NAME.x, NAME.y, NAME.z, NAME.roll, NAME.pitch, NAME.yaw` (in this order,
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`); each static body as a link fixed to
//! `world` at its pose; each robot as the links and joints of its URDF
//! (names prefixed with the robot's `prefix`, its root placed at `base`; a
//! root link that is itself called `world` is the scene's `world`). The
//! variables are the free bodies' (in the order of `bodies`), then the
//! robots' joints (in the order of `robots`, each in its URDF's order).
//! Every collision body ([`SceneBody`]) is a polytope in the frame of the
//! link it is rigidly attached to; [`Scene::pairs`] index into
//! [`Scene::bodies`].
//!
//! [`SceneLoader`] reads a file in three steps: JSON syntax (errors with
//! line and column), the schema (unknown and missing fields, types, with
//! the field path), then the meaning ([`SceneLoader::build`]: names,
//! shapes, limits, `knots >= 3`, `rho >= 1`, lengths, joint limits,
//! reachability of the goal under the velocity limits, start and goal free
//! of collision). Each failure is a [`SceneError`] that says what and where.
//!
//! ```
//! use mott_trajopt::scene::SceneLoader;
//! let text = r#"{
//!   "format": 1, "name": "swap", "knots": 20, "rho": 3,
//!   "limits": {"dlin": 0.15, "dang": 0.2},
//!   "bodies": [
//!     {"name": "a", "kind": "free", "shape": {"box": [0.2, 0.1, 0.1]},
//!      "start": [-0.8, 0, 0, 0, 0, 0], "goal": [0.8, 0, 0, 0, 0, 0]},
//!     {"name": "b", "kind": "free", "shape": {"box": [0.2, 0.1, 0.1]},
//!      "start": [0.8, 0.05, 0, 0, 0, 0], "goal": [-0.8, 0.05, 0, 0, 0, 0]}
//!   ],
//!   "pairs": [["a", "b"]]
//! }"#;
//! let scene = SceneLoader::new().load_str(text, "<string>", None)?;
//! assert_eq!(scene.variable_names()[..3], ["a.x", "a.y", "a.z"]);
//! assert_eq!(scene.pairs, vec![(0, 1)]);
//! let gap = scene.exact_clearances(&scene.start)?[0];
//! assert!((gap - 1.2).abs() < 1e-9); // 1.6 m apart, boxes 0.4 m long
//! // halfway along the straight line, the boxes overlap
//! let middle = &scene.straight_line()[10];
//! assert!(scene.exact_clearances(middle)?[0] < 0.0);
//! # Ok::<(), mott_trajopt::scene::SceneError>(())
//! ```

mod error;
pub mod file;
mod loader;

pub use error::SceneError;
pub use file::{
    BodyKindSpec, BodySpec, CollisionLinks, FORMAT_VERSION, Groups, HalfspacesSpec, JointValues,
    LimitsSpec, RobotSpec, SceneFile, ShapeSpec, SmoothingSpec,
};
pub use loader::SceneLoader;

use mott_geometry::{Polytope, Pose, Smoothing, polytope_distance};
use mott_kinematics::{JointKind, LinkId, Model};

/// The name of the scene's root link.
pub const WORLD: &str = "world";
/// The largest number of knots a scene may ask for.
pub const MAX_KNOTS: usize = 100_000;
/// The largest `rho` (the geometry crate's limit).
pub const MAX_RHO: u32 = 1000;
/// Relative slack of the reachability check: a coordinate may need
/// `(knots - 1) * (1 + REACH_TOLERANCE)` steps (rounding of the figures in
/// a file).
pub const REACH_TOLERANCE: f64 = 1e-9;

/// What a collision body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyKind {
    /// A free-flying body with six coordinates.
    Free,
    /// A body fixed in the world.
    Static,
    /// A collision element of a robot link.
    RobotLink,
}

impl BodyKind {
    /// `free`, `static` or `robot_link` (as in the solve report).
    pub fn as_str(self) -> &'static str {
        match self {
            BodyKind::Free => "free",
            BodyKind::Static => "static",
            BodyKind::RobotLink => "robot_link",
        }
    }
}

/// One collision body: a polytope rigidly attached to a link of the model.
#[derive(Clone)]
pub struct SceneBody {
    /// Its name (`book`, `left_hand`, ...). A robot link with one collision
    /// element gives a body named like the (prefixed) link; with several,
    /// `LINK#0`, `LINK#1`, ...
    pub name: String,
    /// Free, static or robot link.
    pub kind: BodyKind,
    /// The model link the body is attached to.
    pub link: LinkId,
    /// The exact polytope, in that link's frame.
    pub polytope: Polytope,
}

/// What a coordinate measures, which decides its step limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CoordinateKind {
    /// A translation (m): free-body `x y z`, prismatic joints; limit `dlin`.
    Translation,
    /// An angle (rad): free-body `roll pitch yaw`, revolute and continuous
    /// joints; limit `dang`.
    Angle,
}

impl CoordinateKind {
    /// The unit: `m` or `rad`.
    pub fn unit(self) -> &'static str {
        match self {
            CoordinateKind::Translation => "m",
            CoordinateKind::Angle => "rad",
        }
    }
    /// The name of the step limit: `dlin` or `dang`.
    pub fn limit_name(self) -> &'static str {
        match self {
            CoordinateKind::Translation => "dlin",
            CoordinateKind::Angle => "dang",
        }
    }
}

/// A trajectory scene, checked: see the [module documentation](self).
#[derive(Clone)]
pub struct Scene {
    /// The scene's name.
    pub name: String,
    /// What it is, for people.
    pub description: String,
    /// Where it came from: the file path, `<bundled:NAME>` or `<string>`
    /// (the origin given to [`SceneLoader::load_str`]).
    pub source: String,
    /// Number of knots `T` (`3 <= T <= MAX_KNOTS`).
    pub knots: usize,
    /// Superquadric exponent parameter (`1 <= rho <= MAX_RHO`).
    pub rho: u32,
    /// The smoothing of the polytopes: [`Smoothing::Paper`] unless the file
    /// says `"smoothing": "one-sided"`.
    pub smoothing: Smoothing,
    /// The safe mode's active-set distance of `ActiveSet::Auto` for this
    /// scene (m; `None`: [`ActiveSet::AUTO_DISTANCE`]), from the file's
    /// `active_distance`.
    ///
    /// [`ActiveSet::AUTO_DISTANCE`]: crate::solve::ActiveSet::AUTO_DISTANCE
    pub active_distance: Option<f64>,
    /// One forest: free bodies, robots, static bodies as links fixed to the
    /// world.
    pub model: Model,
    /// Every collision body.
    pub bodies: Vec<SceneBody>,
    /// Collision pairs, indices into `bodies`, each unordered pair once,
    /// never `(k, k)`, never two bodies fixed to each other; in the order
    /// of the file's `pairs` (groups expanded first member first).
    pub pairs: Vec<(usize, usize)>,
    /// The start configuration (`model.num_variables()` values, model
    /// variable order).
    pub start: Vec<f64>,
    /// The goal configuration.
    pub goal: Vec<f64>,
    /// Per variable: `|q^{t+1}_k - q^t_k| <= step_limits[k]` (`dlin` for
    /// translations, `dang` for angles, see [`CoordinateKind`]).
    pub step_limits: Vec<f64>,
    /// Lower position limits per variable (from the URDF; `-inf` for free
    /// bodies and continuous joints).
    pub lower: Vec<f64>,
    /// Upper position limits per variable.
    pub upper: Vec<f64>,
}

impl std::fmt::Debug for SceneBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneBody")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .field("link", &self.link)
            .field(
                "polytope",
                &format_args!(
                    "Polytope({} facets, {} vertices)",
                    self.polytope.num_facets(),
                    self.polytope.vertices().len()
                ),
            )
            .finish()
    }
}

/// A summary: the model and the polytopes are shown by their sizes.
impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("name", &self.name)
            .field("source", &self.source)
            .field("knots", &self.knots)
            .field("rho", &self.rho)
            .field("smoothing", &self.smoothing)
            .field(
                "model",
                &format_args!(
                    "Model({} links, variables {:?})",
                    self.model.num_links(),
                    self.model.variable_names()
                ),
            )
            .field("bodies", &self.bodies)
            .field("pairs", &self.pairs)
            .field("start", &self.start)
            .field("goal", &self.goal)
            .field("step_limits", &self.step_limits)
            .field("lower", &self.lower)
            .field("upper", &self.upper)
            .finish_non_exhaustive()
    }
}

/// The configuration at fraction `s` of the straight line from `q0` to
/// `q1` (joint space, `q0 + s (q1 - q0)`; angles are not wrapped).
pub fn interpolate(q0: &[f64], q1: &[f64], s: f64) -> Vec<f64> {
    q0.iter().zip(q1).map(|(a, b)| a + s * (b - a)).collect()
}

impl Scene {
    /// The model's variable names: `book.x` .. `book.yaw`, URDF joint names
    /// (with the robot's prefix).
    pub fn variable_names(&self) -> Vec<String> {
        self.model
            .variable_names()
            .into_iter()
            .map(str::to_owned)
            .collect()
    }

    /// The number of configuration coordinates.
    pub fn num_variables(&self) -> usize {
        self.model.num_variables()
    }

    /// Translation or angle, per variable.
    pub fn coordinate_kinds(&self) -> Vec<CoordinateKind> {
        let joints = self.model.joints();
        self.model
            .variables()
            .iter()
            .map(|v| match joints.get(v.joint).map(|j| j.kind) {
                Some(JointKind::Prismatic) => CoordinateKind::Translation,
                _ => CoordinateKind::Angle,
            })
            .collect()
    }

    /// The index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The name of pair `p`: `"a-b"` (as in the solve report), or `None` if
    /// out of range.
    pub fn pair_name(&self, p: usize) -> Option<String> {
        let &(i, j) = self.pairs.get(p)?;
        Some(format!(
            "{}-{}",
            self.bodies.get(i)?.name,
            self.bodies.get(j)?.name
        ))
    }

    /// The names of all pairs, in order.
    pub fn pair_names(&self) -> Vec<String> {
        (0..self.pairs.len())
            .map(|p| self.pair_name(p).unwrap_or_default())
            .collect()
    }

    /// The world pose of every body's frame (its link's frame) at `q`.
    ///
    /// Errors: [`SceneError::Length`], [`SceneError::NonFinite`],
    /// [`SceneError::Kinematics`].
    pub fn body_poses(&self, q: &[f64]) -> Result<Vec<Pose>, SceneError> {
        self.check_configuration(q, "q")?;
        let links = self
            .model
            .forward_kinematics(q)
            .map_err(|source| SceneError::Kinematics {
                origin: self.source.clone(),
                context: "forward kinematics".to_owned(),
                source: Box::new(source),
            })?;
        self.bodies
            .iter()
            .map(|b| {
                links
                    .get(b.link)
                    .map(|t| t.to_pose())
                    .ok_or_else(|| SceneError::Invalid {
                        origin: self.source.clone(),
                        path: format!("body `{}`", b.name),
                        message: format!(
                            "link id {} is not a link of the model ({} links)",
                            b.link,
                            links.len()
                        ),
                    })
            })
            .collect()
    }

    /// The exact signed distance of every pair at `q` (the polytopes, not
    /// their smoothing): the distance if apart, minus the penetration
    /// depth if they overlap.
    ///
    /// Errors: those of [`Scene::body_poses`], [`SceneError::Geometry`].
    pub fn exact_clearances(&self, q: &[f64]) -> Result<Vec<f64>, SceneError> {
        let poses = self.body_poses(q)?;
        self.pairs
            .iter()
            .enumerate()
            .map(|(p, &(i, j))| {
                let (Some(bi), Some(bj)) = (self.bodies.get(i), self.bodies.get(j)) else {
                    return Err(SceneError::Invalid {
                        origin: self.source.clone(),
                        path: format!("pair {p}"),
                        message: format!(
                            "body index ({i}, {j}) out of range ({} bodies)",
                            self.bodies.len()
                        ),
                    });
                };
                let context = || format!("pair ({}, {})", bi.name, bj.name);
                let phi = polytope_distance(&bi.polytope, &poses[i], &bj.polytope, &poses[j])
                    .map_err(|source| SceneError::Geometry {
                        origin: self.source.clone(),
                        context: context(),
                        source,
                    })?
                    .phi;
                if phi.is_nan() {
                    return Err(SceneError::Geometry {
                        origin: self.source.clone(),
                        context: context(),
                        source: mott_geometry::GeometryError::NonFinite {
                            what: "the exact distance (are the coordinates absurdly large?)"
                                .to_owned(),
                            value: phi,
                        },
                    });
                }
                Ok(phi)
            })
            .collect()
    }

    /// The straight-line initial guess: `knots` configurations linearly
    /// interpolated from `start` to `goal` (joint space; angles are not
    /// wrapped).
    pub fn straight_line(&self) -> Vec<Vec<f64>> {
        let last = self.knots.saturating_sub(1).max(1) as f64;
        (0..self.knots)
            .map(|t| interpolate(&self.start, &self.goal, t as f64 / last))
            .collect()
    }

    /// The straight line at the fastest timing the velocity limits allow:
    /// knot `t` at fraction `min(1, t / n)` of the way from `start` to
    /// `goal`, where `n` is the largest entry of [`Scene::steps_needed`]
    /// (the goal is reached after `ceil(n)` steps and held). The cost
    /// `sum_t ||q^t - q_goal||^2` pulls a trajectory towards this timing,
    /// so the obstacles along the line are met earlier than on
    /// [`Scene::straight_line`]; the active set looks at both.
    ///
    /// ```
    /// use mott_trajopt::scene::SceneLoader;
    /// let text = r#"{
    ///   "format": 1, "name": "slide", "knots": 10, "rho": 3,
    ///   "limits": {"dlin": 0.25, "dang": 0.2},
    ///   "bodies": [
    ///     {"name": "box", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
    ///      "start": [0, 0, 0, 0, 0, 0], "goal": [1, 0, 0, 0, 0, 0]},
    ///     {"name": "wall", "kind": "static", "shape": {"box": [0.1, 1, 1]},
    ///      "pose": [0.5, 0, 2, 0, 0, 0]}
    ///   ],
    ///   "pairs": [["box", "wall"]]
    /// }"#;
    /// let scene = SceneLoader::new().load_str(text, "<string>", None)?;
    /// let fast = scene.fastest_straight_line();
    /// // 1 m in x at 0.25 m per step: halfway at knot 2, there at knot 4.
    /// assert!((fast[2][0] - 0.5).abs() < 1e-12);
    /// assert_eq!(fast[4], scene.goal);
    /// assert_eq!(fast[9], scene.goal);
    /// // the straight line of the initial guess is halfway at knot 4.5
    /// assert!(scene.straight_line()[4][0] < 0.5);
    /// # Ok::<(), mott_trajopt::scene::SceneError>(())
    /// ```
    pub fn fastest_straight_line(&self) -> Vec<Vec<f64>> {
        let n = self.steps_needed().into_iter().fold(0.0, f64::max);
        (0..self.knots)
            .map(|t| {
                if t as f64 >= n {
                    self.goal.clone()
                } else {
                    interpolate(&self.start, &self.goal, t as f64 / n)
                }
            })
            .collect()
    }

    /// Per variable, `|goal - start| / step_limit`: the number of steps the
    /// coordinate needs at its velocity limit (fractional). The goal is
    /// reachable when every entry is at most `knots - 1`.
    pub fn steps_needed(&self) -> Vec<f64> {
        self.start
            .iter()
            .zip(&self.goal)
            .zip(&self.step_limits)
            .map(|((a, b), s)| (b - a).abs() / s)
            .collect()
    }

    /// A copy with `knots` knots, checked again (fewer knots may make the
    /// goal unreachable).
    pub fn with_knots(mut self, knots: usize) -> Result<Scene, SceneError> {
        self.knots = knots;
        self.validate()?;
        Ok(self)
    }

    /// A copy with exponent parameter `rho`, checked again.
    pub fn with_rho(mut self, rho: u32) -> Result<Scene, SceneError> {
        self.rho = rho;
        self.validate()?;
        Ok(self)
    }

    /// A copy with another smoothing.
    pub fn with_smoothing(mut self, smoothing: Smoothing) -> Scene {
        self.smoothing = smoothing;
        self
    }

    /// A copy with other endpoints, checked again (lengths, limits,
    /// reachability, collisions).
    pub fn with_endpoints(mut self, start: Vec<f64>, goal: Vec<f64>) -> Result<Scene, SceneError> {
        self.start = start;
        self.goal = goal;
        self.validate()?;
        Ok(self)
    }

    /// Checks everything that does not depend on the file: `knots`, `rho`,
    /// lengths and finiteness of `start`, `goal`, `step_limits`, `lower`,
    /// `upper`; the pairs; start and goal inside the limits; the goal
    /// reachable in `knots - 1` steps; start and goal free of collision
    /// (exact distance `> 0` for every pair). The loader calls it last.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.check_sizes()?;
        self.check_coordinates()?;
        self.check_reachable()?;
        self.check_pairs()?;
        self.check_endpoints_free()
    }

    /// `knots` and `rho` in range, something moves, and every per-variable
    /// list has one value per variable.
    fn check_sizes(&self) -> Result<(), SceneError> {
        let origin = || self.source.clone();
        if !(3..=MAX_KNOTS).contains(&self.knots) {
            return Err(SceneError::Knots {
                origin: origin(),
                knots: self.knots,
                max: MAX_KNOTS,
            });
        }
        if !(1..=MAX_RHO).contains(&self.rho) {
            return Err(SceneError::Rho {
                origin: origin(),
                rho: self.rho,
                max: MAX_RHO,
            });
        }
        let n = self.num_variables();
        if n == 0 {
            return Err(SceneError::Invalid {
                origin: origin(),
                path: ".".to_owned(),
                message: "nothing moves: the scene has no free body and no robot joint".to_owned(),
            });
        }
        for (what, v) in [
            ("start", &self.start),
            ("goal", &self.goal),
            ("step_limits", &self.step_limits),
            ("lower", &self.lower),
            ("upper", &self.upper),
        ] {
            if v.len() != n {
                return Err(SceneError::Length {
                    origin: origin(),
                    path: what.to_owned(),
                    expected: n,
                    got: v.len(),
                    hint: String::new(),
                });
            }
        }
        Ok(())
    }

    /// Per coordinate: start and goal finite and within the limits, the
    /// step limit positive and finite, the limits ordered (after
    /// [`Scene::check_sizes`], as every check after it: one value per
    /// variable in each list).
    fn check_coordinates(&self) -> Result<(), SceneError> {
        let origin = || self.source.clone();
        let n = self.num_variables();
        let names = self.variable_names();
        let kinds = self.coordinate_kinds();
        for k in 0..n {
            for (what, v) in [("start", self.start[k]), ("goal", self.goal[k])] {
                if !v.is_finite() {
                    return Err(SceneError::NonFinite {
                        origin: origin(),
                        path: format!("{what}.{}", names[k]),
                        value: v,
                    });
                }
            }
            let s = self.step_limits[k];
            if !(s.is_finite() && s > 0.0) {
                return Err(SceneError::Invalid {
                    origin: origin(),
                    path: format!("limits.{}", kinds[k].limit_name()),
                    message: format!(
                        "the step limit of `{}` is {s}, must be positive and finite",
                        names[k]
                    ),
                });
            }
            let (lo, up) = (self.lower[k], self.upper[k]);
            if lo.is_nan() || up.is_nan() || lo > up {
                return Err(SceneError::Invalid {
                    origin: origin(),
                    path: format!("limits of `{}`", names[k]),
                    message: format!("lower limit {lo} is not below upper limit {up}"),
                });
            }
            for (which, v) in [("start", self.start[k]), ("goal", self.goal[k])] {
                if v < lo || v > up {
                    return Err(SceneError::OutsideLimits {
                        origin: origin(),
                        which,
                        variable: names[k].clone(),
                        value: v,
                        lower: lo,
                        upper: up,
                    });
                }
            }
        }
        Ok(())
    }

    /// The goal reachable from the start in `knots - 1` steps: the largest
    /// `|goal - start| / step` against `knots - 1`.
    fn check_reachable(&self) -> Result<(), SceneError> {
        let origin = || self.source.clone();
        let (names, kinds) = (self.variable_names(), self.coordinate_kinds());
        let available = (self.knots - 1) as f64;
        for (k, ratio) in self.steps_needed().into_iter().enumerate() {
            if ratio > available * (1.0 + REACH_TOLERANCE) {
                // Whole steps, forgiving the same rounding as the test above.
                let needed = if ratio < 1e15 {
                    (ratio * (1.0 - REACH_TOLERANCE)).ceil() as usize
                } else {
                    usize::MAX / 2
                };
                return Err(SceneError::Unreachable {
                    origin: origin(),
                    variable: names[k].clone(),
                    distance: (self.goal[k] - self.start[k]).abs(),
                    unit: kinds[k].unit(),
                    limit: kinds[k].limit_name(),
                    step: self.step_limits[k],
                    steps_needed: needed,
                    knots: self.knots,
                });
            }
        }
        Ok(())
    }

    /// Every pair of two distinct bodies, listed once; every body on a link
    /// of the model.
    fn check_pairs(&self) -> Result<(), SceneError> {
        let origin = || self.source.clone();
        let mut seen = std::collections::HashSet::new();
        for (p, &(i, j)) in self.pairs.iter().enumerate() {
            if i >= self.bodies.len() || j >= self.bodies.len() || i == j {
                return Err(SceneError::Invalid {
                    origin: origin(),
                    path: format!("pair {p}"),
                    message: format!(
                        "({i}, {j}) is not a pair of two bodies among {}",
                        self.bodies.len()
                    ),
                });
            }
            if !seen.insert((i.min(j), i.max(j))) {
                return Err(SceneError::Duplicate {
                    origin: origin(),
                    path: format!("pair {p}"),
                    what: "pair",
                    name: format!("{}-{}", self.bodies[i].name, self.bodies[j].name),
                    message: "is listed twice".to_owned(),
                });
            }
        }
        for b in &self.bodies {
            if b.link >= self.model.num_links() {
                return Err(SceneError::Invalid {
                    origin: origin(),
                    path: format!("body `{}`", b.name),
                    message: format!("link id {} is not a link of the model", b.link),
                });
            }
        }
        Ok(())
    }

    /// Start and goal free of collision (exact distance `> 0` for every
    /// pair); the error names the deepest pair.
    fn check_endpoints_free(&self) -> Result<(), SceneError> {
        let origin = || self.source.clone();
        for (which, q) in [("start", &self.start), ("goal", &self.goal)] {
            let phi = self.exact_clearances(q)?;
            let colliding: Vec<usize> = (0..phi.len()).filter(|&p| phi[p] <= 0.0).collect();
            if let Some(&worst) = colliding
                .iter()
                .min_by(|&&a, &&b| phi[a].total_cmp(&phi[b]))
            {
                let (i, j) = self.pairs[worst];
                return Err(SceneError::Collision {
                    origin: origin(),
                    which,
                    body_a: self.bodies[i].name.clone(),
                    body_b: self.bodies[j].name.clone(),
                    phi: phi[worst],
                    others: colliding.len() - 1,
                });
            }
        }
        Ok(())
    }

    fn check_configuration(&self, q: &[f64], what: &str) -> Result<(), SceneError> {
        let n = self.num_variables();
        if q.len() != n {
            return Err(SceneError::Length {
                origin: self.source.clone(),
                path: what.to_owned(),
                expected: n,
                got: q.len(),
                hint: " (one value per scene variable)".to_owned(),
            });
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            let name = self
                .model
                .variables()
                .get(k)
                .map(|v| v.name.clone())
                .unwrap_or_default();
            return Err(SceneError::NonFinite {
                origin: self.source.clone(),
                path: format!("{what}.{name}"),
                value: q[k],
            });
        }
        Ok(())
    }
}
