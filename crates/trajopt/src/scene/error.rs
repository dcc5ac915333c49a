//! The one error type of the scene module.

use std::path::PathBuf;

/// Everything that can be wrong with a scene file, or with a question asked
/// of a loaded [`crate::scene::Scene`].
///
/// Every message starts with the scene's origin (its file path,
/// `<bundled:NAME>` or `<string>`) and says where in the file the problem is:
/// a line and column for JSON errors, a field path such as
/// `bodies[2].shape.box[0]` for the checks made after parsing, and the
/// names of the bodies, pairs or coordinates concerned.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid JSON (or a number is out of the range of a
    /// 64-bit float, such as `1e400`).
    #[error("{origin}:{line}:{column}: invalid JSON: {message}")]
    Syntax {
        /// The scene's origin.
        origin: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// What serde_json said.
        message: String,
    },
    /// Valid JSON that does not fit the schema: a missing, unknown or
    /// duplicated field, a value of the wrong type or length.
    #[error("{origin}:{line}:{column}: {path}: {message}")]
    Schema {
        /// The scene's origin.
        origin: String,
        /// Field path, e.g. `bodies[2].shape` (`.` for the top level).
        path: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The file is the static scene (`"kind": "static"`), which is not a
    /// trajectory scene.
    #[error(
        "{origin}: this is the static scene (\"kind\": \"static\"), not a trajectory scene: run `mott static` on it"
    )]
    StaticScene {
        /// The scene's origin.
        origin: String,
    },
    /// The `format` field is missing or names a version this loader does
    /// not read.
    #[error("{origin}: format: {message}")]
    Format {
        /// The scene's origin.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// A number is NaN or infinite.
    #[error("{origin}: {path}: the number {value} is not finite")]
    NonFinite {
        /// The scene's origin.
        origin: String,
        /// Field path.
        path: String,
        /// The value.
        value: f64,
    },
    /// A value that fits the schema but makes no sense (a free body
    /// without a start, a non-positive step limit, an empty name...).
    #[error("{origin}: {path}: {message}")]
    Invalid {
        /// The scene's origin.
        origin: String,
        /// Field path.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A shape is not a valid polytope (non-positive box extents, a flat or
    /// degenerate hull, unbounded half-spaces...).
    #[error("{origin}: {path}: body `{body}`: invalid shape: {source}")]
    Shape {
        /// The scene's origin.
        origin: String,
        /// Field path of the shape.
        path: String,
        /// The body.
        body: String,
        /// What the geometry crate found.
        #[source]
        source: mott_geometry::GeometryError,
    },
    /// A name that refers to nothing: a body or group in a pair, a body in
    /// a group, a link in `collision_links`, a joint in a start or goal.
    #[error("{origin}: {path}: there is no {what} named `{name}` (known: {known})")]
    UnknownName {
        /// The scene's origin.
        origin: String,
        /// Field path.
        path: String,
        /// `body`, `body or group`, `link`, `joint`.
        what: &'static str,
        /// The name as written.
        name: String,
        /// The names that exist (possibly shortened).
        known: String,
    },
    /// A pair of a body with itself.
    #[error("{origin}: {path}: body `{body}` is paired with itself")]
    SelfPair {
        /// The scene's origin.
        origin: String,
        /// Field path of the pair.
        path: String,
        /// The body.
        body: String,
    },
    /// Two things of the same kind with the same name, or a pair listed
    /// twice.
    #[error("{origin}: {path}: {what} `{name}` {message}")]
    Duplicate {
        /// The scene's origin.
        origin: String,
        /// Field path of the second occurrence.
        path: String,
        /// `body`, `group`, `robot`, `pair`...
        what: &'static str,
        /// The name.
        name: String,
        /// Where the first one is.
        message: String,
    },
    /// Fewer than 3 knots (or absurdly many).
    #[error("{origin}: knots: {knots} knots; a trajectory needs 3 <= knots <= {max}")]
    Knots {
        /// The scene's origin.
        origin: String,
        /// The value given.
        knots: usize,
        /// The largest value accepted.
        max: usize,
    },
    /// `rho` outside `1..=1000`.
    #[error("{origin}: rho: {rho}; the smoothing exponent needs 1 <= rho <= {max}")]
    Rho {
        /// The scene's origin.
        origin: String,
        /// The value given.
        rho: u32,
        /// The largest value accepted.
        max: u32,
    },
    /// A start or goal (or a configuration passed to a method) of the wrong
    /// length.
    #[error("{origin}: {path}: {got} values, expected {expected}{hint}")]
    Length {
        /// The scene's origin.
        origin: String,
        /// Field path, or the name of the argument.
        path: String,
        /// The length expected.
        expected: usize,
        /// The length given.
        got: usize,
        /// The expected names, when useful.
        hint: String,
    },
    /// A start or goal coordinate outside its joint limits.
    #[error(
        "{origin}: {which}: coordinate `{variable}` = {value} is outside its limits [{lower}, {upper}]"
    )]
    OutsideLimits {
        /// The scene's origin.
        origin: String,
        /// `start` or `goal`.
        which: &'static str,
        /// The coordinate (variable name).
        variable: String,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The velocity limits cannot take a coordinate from start to goal in
    /// `knots - 1` steps.
    #[error(
        "{origin}: the goal is unreachable: coordinate `{variable}` moves {distance:.6} {unit}, which takes {steps_needed} steps at {limit} = {step} {unit} per step, but {knots} knots give only {} steps (use knots >= {})",
        knots.saturating_sub(1),
        steps_needed.saturating_add(1)
    )]
    Unreachable {
        /// The scene's origin.
        origin: String,
        /// The coordinate.
        variable: String,
        /// `|goal - start|`.
        distance: f64,
        /// `m` or `rad`.
        unit: &'static str,
        /// `dlin` or `dang`.
        limit: &'static str,
        /// The step limit.
        step: f64,
        /// `ceil(distance / step)`.
        steps_needed: usize,
        /// The scene's knots.
        knots: usize,
    },
    /// The start or the goal is in collision (exact distance `<= 0`).
    #[error(
        "{origin}: the {which} is in collision: bodies `{body_a}` and `{body_b}` {}{}",
        if *phi < 0.0 { format!("penetrate by {:.4} mm (exact distance {phi:.3e} m)", -phi * 1e3) } else { "touch (exact distance 0)".to_owned() },
        if *others > 0 { format!("; {others} more pair(s) collide") } else { String::new() }
    )]
    Collision {
        /// The scene's origin.
        origin: String,
        /// `start` or `goal`.
        which: &'static str,
        /// First body of the deepest pair.
        body_a: String,
        /// Second body.
        body_b: String,
        /// The exact signed distance (minus the penetration depth).
        phi: f64,
        /// How many other pairs collide too.
        others: usize,
    },
    /// A URDF named by a robot was not found.
    #[error(
        "{origin}: {path}: URDF `{urdf}` not found (tried: {}; bundled models: {})",
        display_paths(tried),
        if bundled.is_empty() { "none".to_owned() } else { bundled.join(", ") }
    )]
    UrdfNotFound {
        /// The scene's origin.
        origin: String,
        /// Field path.
        path: String,
        /// The value of the `urdf` field.
        urdf: String,
        /// The files tried.
        tried: Vec<PathBuf>,
        /// The names of the bundled models.
        bundled: Box<[String]>,
    },
    /// The kinematics crate refused a URDF or the scene's model.
    #[error("{origin}: {context}: {source}")]
    Kinematics {
        /// The scene's origin.
        origin: String,
        /// Which robot or step.
        context: String,
        /// What the kinematics crate said.
        #[source]
        source: Box<mott_kinematics::KinematicsError>,
    },
    /// An exact distance query failed (non-finite configuration...).
    #[error("{origin}: {context}: {source}")]
    Geometry {
        /// The scene's origin.
        origin: String,
        /// Which pair.
        context: String,
        /// What the geometry crate said.
        #[source]
        source: mott_geometry::GeometryError,
    },
}

fn display_paths(paths: &[PathBuf]) -> String {
    if paths.is_empty() {
        return "nothing".to_owned();
    }
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

impl SceneError {
    /// The scene's origin (file path, `<bundled:NAME>` or `<string>`), or
    /// the file for [`SceneError::Io`].
    pub fn origin(&self) -> String {
        match self {
            SceneError::Io { path, .. } => path.display().to_string(),
            SceneError::Syntax { origin, .. }
            | SceneError::Schema { origin, .. }
            | SceneError::StaticScene { origin }
            | SceneError::Format { origin, .. }
            | SceneError::NonFinite { origin, .. }
            | SceneError::Invalid { origin, .. }
            | SceneError::Shape { origin, .. }
            | SceneError::UnknownName { origin, .. }
            | SceneError::SelfPair { origin, .. }
            | SceneError::Duplicate { origin, .. }
            | SceneError::Knots { origin, .. }
            | SceneError::Rho { origin, .. }
            | SceneError::Length { origin, .. }
            | SceneError::OutsideLimits { origin, .. }
            | SceneError::Unreachable { origin, .. }
            | SceneError::Collision { origin, .. }
            | SceneError::UrdfNotFound { origin, .. }
            | SceneError::Kinematics { origin, .. }
            | SceneError::Geometry { origin, .. } => origin.clone(),
        }
    }
}
