//! The static scene file: pairs of posed polytopes.
//!
//! `scenes/static.json` is a JSON object with `"kind": "static"` and a list
//! `"pairs"`; each pair is `[body, body]` and each body has
//! `"kind"` (`"box"` or `"hull"`), `"verts"` (body-frame vertices),
//! `"A"`, `"b"` (the H-representation `A p <= b`, unit rows) and `"pose"`
//! (`[x, y, z, roll, pitch, yaw]`, `R = Rz(yaw) Ry(pitch) Rx(roll)`). The
//! H-representation is authoritative (it fixes the smoothing); the
//! vertices are checked against it when the scene is loaded. An optional
//! `"rho"` lists the exponents to run. See `docs/geometry.md`.
//!
//! ```
//! let text = r#"{"kind": "static", "pairs": [[
//!   {"kind": "box", "verts": [], "A": [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]],
//!    "b": [0.1,0.1,0.1,0.1,0.1,0.1], "pose": [0,0,0,0,0,0]},
//!   {"kind": "box", "verts": [], "A": [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]],
//!    "b": [0.1,0.1,0.1,0.1,0.1,0.1], "pose": [0.5,0,0,0,0,0]}]]}"#;
//! let scene = mott_geometry::scene::StaticScene::from_json(text)?;
//! assert_eq!(scene.pairs.len(), 1);
//! assert!((scene.pairs[0][1].pose.translation.x - 0.5).abs() < 1e-15);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::error::{GeometryError, Result};
use crate::polytope::Polytope;
use crate::pose::Pose;
use nalgebra::Point3;
use serde::Deserialize;

#[derive(Deserialize)]
struct RawBody {
    kind: String,
    #[serde(default)]
    verts: Vec<[f64; 3]>,
    #[serde(rename = "A")]
    a: Vec<[f64; 3]>,
    b: Vec<f64>,
    pose: [f64; 6],
}

#[derive(Deserialize)]
struct RawScene {
    kind: String,
    pairs: Vec<[RawBody; 2]>,
    #[serde(default)]
    rho: Vec<u32>,
}

/// One posed body of the static scene.
#[derive(Debug, Clone)]
pub struct SceneBody {
    /// `"box"` or `"hull"`.
    pub kind: String,
    /// The polytope in its body frame (from `A`, `b`).
    pub polytope: Polytope,
    /// Its pose in the world.
    pub pose: Pose,
    /// The pose coordinates `[x, y, z, roll, pitch, yaw]`.
    pub coordinates: [f64; 6],
}

/// The static scene: pairs of posed polytopes.
#[derive(Debug, Clone)]
pub struct StaticScene {
    /// The pairs `[i, j]`.
    pub pairs: Vec<[SceneBody; 2]>,
    /// The exponents to run (default `1..=9`).
    pub rho: Vec<u32>,
}

impl StaticScene {
    /// Parses a scene from JSON text.
    pub fn from_json(text: &str) -> Result<StaticScene> {
        let raw: RawScene = serde_json::from_str(text)
            .map_err(|e| GeometryError::Scene(format!("parse error: {e}")))?;
        if raw.kind != "static" {
            return Err(GeometryError::Scene(format!(
                "\"kind\" is \"{}\", expected \"static\"",
                raw.kind
            )));
        }
        let mut pairs = Vec::with_capacity(raw.pairs.len());
        for (p, pair) in raw.pairs.into_iter().enumerate() {
            let [bi, bj] = pair;
            let conv = |b: RawBody, which: &str| -> Result<SceneBody> {
                let loc = || format!("pair {p}, body {which}");
                let poly = Polytope::from_rows(&b.a, &b.b).map_err(|e| e.context(loc()))?;
                for (k, v) in b.verts.iter().enumerate() {
                    let v = Point3::new(v[0], v[1], v[2]);
                    if !poly.contains(&v, 1e-7) {
                        return Err(GeometryError::Scene(format!(
                            "{}: vertex {k} lies outside its own H-representation",
                            loc()
                        )));
                    }
                }
                if !b.pose.iter().all(|v| v.is_finite()) {
                    return Err(GeometryError::NonFinite {
                        what: "pose".into(),
                        value: f64::NAN,
                    }
                    .context(loc()));
                }
                Ok(SceneBody {
                    kind: b.kind,
                    polytope: poly,
                    pose: Pose::from_coordinates(&b.pose),
                    coordinates: b.pose,
                })
            };
            pairs.push([conv(bi, "i")?, conv(bj, "j")?]);
        }
        let rho = if raw.rho.is_empty() {
            (1..=9).collect()
        } else {
            raw.rho
        };
        Ok(StaticScene { pairs, rho })
    }

    /// Reads a scene file.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<StaticScene> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| GeometryError::Scene(format!("cannot read {}: {e}", path.display())))?;
        Self::from_json(&text).map_err(|e| e.context(path.display().to_string()))
    }
}
