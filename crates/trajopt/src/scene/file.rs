//! The scene file as written: the serde types of format 1 (schema in
//! `docs/scene-format.md`).
//!
//! These types only describe the JSON; [`crate::scene::SceneLoader::build`]
//! checks their meaning (names, shapes, limits, reachability, collisions)
//! and makes a [`crate::scene::Scene`]. They are public so that a program can
//! make variants of a scene (move an obstacle, change a goal) and build
//! them with the same checks:
//!
//! ```
//! use mott_trajopt::scene::{SceneFile, SceneLoader};
//! let text = r#"{
//!   "format": 1, "name": "two", "knots": 10, "rho": 3,
//!   "limits": {"dlin": 0.5, "dang": 0.5},
//!   "bodies": [
//!     {"name": "a", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
//!      "start": [-1, 0, 0, 0, 0, 0], "goal": [1, 0, 0, 0, 0, 0]},
//!     {"name": "wall", "kind": "static", "shape": {"box": [0.1, 1, 1]},
//!      "pose": [0, 0, 0, 0, 0, 0]}
//!   ],
//!   "pairs": [["a", "wall"]]
//! }"#;
//! let mut file = SceneFile::parse(text, "<string>")?;
//! file.bodies[1].pose = Some([0.0, 2.0, 0.0, 0.0, 0.0, 0.0]); // move the wall away
//! let scene = SceneLoader::new().build(&file, "<variant>", None)?;
//! assert!(scene.exact_clearances(&scene.start)?[0] > 0.0);
//! # Ok::<(), mott_trajopt::scene::SceneError>(())
//! ```

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};
use std::fmt;

use super::error::SceneError;

/// The scene-file format version this loader reads.
pub const FORMAT_VERSION: u32 = 1;

/// A whole scene file (format 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Format version: must be [`FORMAT_VERSION`].
    pub format: u32,
    /// `"trajectory"` (the default); `"static"` marks the static scene,
    /// which this loader refuses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// The scene's name (non-empty).
    pub name: String,
    /// What the scene is, for people.
    #[serde(default)]
    pub description: String,
    /// Number of knots `T` (at least 3).
    pub knots: usize,
    /// Superquadric exponent parameter (1..=1000).
    pub rho: u32,
    /// The smoothing of the polytopes (default `"paper"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing: Option<SmoothingSpec>,
    /// Per-knot velocity limits.
    pub limits: LimitsSpec,
    /// The safe mode's active-set distance for this scene (m, positive):
    /// the distance of `--active-distance auto`
    /// (`ActiveSet::Auto`); absent: `ActiveSet::AUTO_DISTANCE`, 0.1 m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub active_distance: Option<f64>,
    /// Free and static bodies.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Robots loaded from URDF.
    #[serde(default)]
    pub robots: Vec<RobotSpec>,
    /// Named groups of bodies, for pairs.
    #[serde(default, skip_serializing_if = "Groups::is_empty")]
    pub groups: Groups,
    /// Collision pairs: each entry names two bodies or groups.
    #[serde(default)]
    pub pairs: Vec<[String; 2]>,
}

impl SceneFile {
    /// Parses scene-file text; `origin` names it in errors (a path,
    /// `<string>`...). Only the JSON and the schema are checked here; the
    /// meaning is checked by [`crate::scene::SceneLoader::build`].
    ///
    /// Errors: [`SceneError::Syntax`] (with line and column),
    /// [`SceneError::StaticScene`], [`SceneError::Format`],
    /// [`SceneError::Schema`] (with field path, line and column).
    pub fn parse(text: &str, origin: &str) -> Result<SceneFile, SceneError> {
        // Phase 1: syntax, and the fields that decide how to read the rest.
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| SceneError::Syntax {
                origin: origin.to_owned(),
                line: e.line(),
                column: e.column(),
                message: strip_position(&e),
            })?;
        let Some(object) = value.as_object() else {
            return Err(SceneError::Schema {
                origin: origin.to_owned(),
                path: ".".to_owned(),
                line: 1,
                column: 1,
                message: format!("a scene file is a JSON object, found {}", json_kind(&value)),
            });
        };
        if object.get("kind").and_then(|k| k.as_str()) == Some("static") {
            return Err(SceneError::StaticScene {
                origin: origin.to_owned(),
            });
        }
        match object.get("format") {
            None => {
                return Err(SceneError::Format {
                    origin: origin.to_owned(),
                    message: format!(
                        "missing field `format`: a scene file starts with \"format\": {FORMAT_VERSION}"
                    ),
                });
            }
            Some(f) if f.as_u64() != Some(u64::from(FORMAT_VERSION)) => {
                return Err(SceneError::Format {
                    origin: origin.to_owned(),
                    message: format!(
                        "format {f} is not supported: this loader reads format {FORMAT_VERSION}"
                    ),
                });
            }
            Some(_) => {}
        }
        // Phase 2: the typed reading, with field paths and positions.
        let mut de = serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize::<_, SceneFile>(&mut de).map_err(|e| {
            let inner = e.inner();
            let mut path = e.path().to_string();
            let message = strip_position(inner);
            // A missing field is reported at its object: name the field.
            if let Some(field) = message
                .strip_prefix("missing field `")
                .and_then(|r| r.strip_suffix('`'))
            {
                path = if path == "." {
                    field.to_owned()
                } else {
                    format!("{path}.{field}")
                };
            }
            SceneError::Schema {
                origin: origin.to_owned(),
                path,
                line: inner.line(),
                column: inner.column(),
                message,
            }
        })
    }

    /// The file as pretty-printed JSON (the format it was read in).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

/// serde_json's message without its " at line L column C" suffix.
fn strip_position(e: &serde_json::Error) -> String {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    full.strip_suffix(&suffix).unwrap_or(&full).to_owned()
}

/// The smoothing of the polytopes (see `mott_geometry::Smoothing`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SmoothingSpec {
    /// `"paper"`: the paper's superquadric (the default).
    Paper,
    /// `"one-sided"`: the geometry crate's one-sided superquadric.
    OneSided,
}

impl From<SmoothingSpec> for mott_geometry::Smoothing {
    fn from(s: SmoothingSpec) -> Self {
        match s {
            SmoothingSpec::Paper => mott_geometry::Smoothing::Paper,
            SmoothingSpec::OneSided => mott_geometry::Smoothing::OneSided,
        }
    }
}

/// Per-knot velocity limits: `|q^{t+1}_k - q^t_k| <= dlin` for translation
/// coordinates (free-body x, y, z; prismatic joints), `<= dang` for angles
/// (free-body roll, pitch, yaw; revolute and continuous joints). Each is
/// needed only if the scene has a coordinate of its kind.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest translation per step (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dlin: Option<f64>,
    /// Largest rotation per step (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dang: Option<f64>,
}

/// Whether a body of the `bodies` list moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKindSpec {
    /// Six coordinates `x y z roll pitch yaw`, with `start` and `goal`.
    Free,
    /// Fixed at `pose`.
    Static,
}

/// A free or static body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name (its coordinates are `NAME.x` .. `NAME.yaw`).
    pub name: String,
    /// `"free"` or `"static"`.
    pub kind: BodyKindSpec,
    /// The convex shape in the body frame.
    pub shape: ShapeSpec,
    /// Static bodies: the pose `[x, y, z, roll, pitch, yaw]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<[f64; 6]>,
    /// Free bodies: the start `[x, y, z, roll, pitch, yaw]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<[f64; 6]>,
    /// Free bodies: the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<[f64; 6]>,
}

/// A convex shape in its body frame (one key: `box`, `hull` or
/// `halfspaces`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// `{"box": [hx, hy, hz]}`: the box `-h <= p <= h` (half-extents).
    Box([f64; 3]),
    /// `{"hull": [[x, y, z], ...]}`: the convex hull of the vertices.
    Hull(Vec<[f64; 3]>),
    /// `{"halfspaces": {"A": [[ax, ay, az], ...], "b": [...]}}`: the
    /// polytope `A p <= b`.
    Halfspaces(HalfspacesSpec),
}

/// The rows of `A p <= b`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalfspacesSpec {
    /// Rows of `A` (need not be unit).
    #[serde(rename = "A")]
    pub a: Vec<[f64; 3]>,
    /// Offsets `b`.
    pub b: Vec<f64>,
}

/// A robot loaded from URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Unique name (for messages).
    pub name: String,
    /// A bundled model name (`"dual_panda"`) or a URDF path (relative to
    /// the scene file, then to the loader's model directories).
    pub urdf: String,
    /// Prefixed to every link and joint name of the URDF (default none).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub prefix: String,
    /// The world pose of the URDF's root frame (default identity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 6]>,
    /// The links whose collision elements are bodies (`"all"`, the
    /// default: every link that has collision geometry).
    #[serde(default, skip_serializing_if = "CollisionLinks::is_all")]
    pub collision_links: CollisionLinks,
    /// The start joint values.
    pub start: JointValues,
    /// The goal joint values.
    pub goal: JointValues,
}

/// Which links of a robot are collision bodies.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum CollisionLinks {
    /// `"all"`: every link with collision geometry.
    #[default]
    All,
    /// `["link", ...]`: these links (URDF names, or with the prefix).
    Only(Vec<String>),
}

impl CollisionLinks {
    /// True for [`CollisionLinks::All`].
    pub fn is_all(&self) -> bool {
        matches!(self, CollisionLinks::All)
    }
}

impl Serialize for CollisionLinks {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            CollisionLinks::All => s.serialize_str("all"),
            CollisionLinks::Only(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for CollisionLinks {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = CollisionLinks;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"all\" or an array of link names")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                if v == "all" {
                    Ok(CollisionLinks::All)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut v = Vec::new();
                while let Some(name) = seq.next_element::<String>()? {
                    v.push(name);
                }
                Ok(CollisionLinks::Only(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// Joint values of a robot's start or goal.
#[derive(Debug, Clone, PartialEq)]
pub enum JointValues {
    /// `[v, ...]`: one value per variable of the URDF, in its order.
    Ordered(Vec<f64>),
    /// `{"joint": v, ...}`: by joint name (URDF names, or with the
    /// prefix); every variable of the robot must be named.
    Named(Vec<(String, f64)>),
}

impl Serialize for JointValues {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            JointValues::Ordered(v) => {
                let mut seq = s.serialize_seq(Some(v.len()))?;
                for x in v {
                    seq.serialize_element(x)?;
                }
                seq.end()
            }
            JointValues::Named(v) => {
                let mut map = s.serialize_map(Some(v.len()))?;
                for (k, x) in v {
                    map.serialize_entry(k, x)?;
                }
                map.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for JointValues {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = JointValues;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "an array of joint values in the URDF's variable order, or an object from joint names to values",
                )
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(JointValues::Ordered(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut v: Vec<(String, f64)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if v.iter().any(|(k, _)| *k == key) {
                        return Err(de::Error::custom(format!("joint `{key}` is given twice")));
                    }
                    let x = map.next_value::<f64>()?;
                    v.push((key, x));
                }
                Ok(JointValues::Named(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// Named groups of bodies, in file order (`{"name": ["body", ...], ...}`);
/// a group name may not repeat.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Groups(pub Vec<(String, Vec<String>)>);

impl Groups {
    /// True if there is no group.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// The members of the group `name`, if it exists.
    pub fn get(&self, name: &str) -> Option<&[String]> {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, m)| m.as_slice())
    }
}

impl Serialize for Groups {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Groups {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Groups;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object from group names to arrays of body names")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut v: Vec<(String, Vec<String>)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if v.iter().any(|(k, _)| *k == key) {
                        return Err(de::Error::custom(format!("group `{key}` is defined twice")));
                    }
                    let members = map.next_value::<Vec<String>>()?;
                    v.push((key, members));
                }
                Ok(Groups(v))
            }
        }
        d.deserialize_map(V)
    }
}
