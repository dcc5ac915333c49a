//! A checked, drawing-ready view of a [`SolveReport`]: every body's
//! body-frame polytope and its world pose at every knot, with the checks a
//! renderer needs done once (indices in range, finite numbers, one pose
//! per knot).

use crate::error::{Result, VizError};
use mott_trajopt::report::{BodyKindJson, PoseJson, SolveReport};
use nalgebra::{Matrix3, Vector3};

/// A rigid pose: `world = rotation * body + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation matrix.
    pub rotation: Matrix3<f64>,
    /// Translation (m).
    pub translation: Vector3<f64>,
}

impl Pose {
    /// The identity pose.
    pub fn identity() -> Self {
        Pose {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A body-frame point in the world frame.
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    fn from_json(p: &PoseJson) -> Self {
        let r = p.rotation;
        Pose {
            rotation: Matrix3::new(
                r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
            ),
            translation: Vector3::from(p.translation),
        }
    }
}

/// One body, ready to draw.
#[derive(Debug, Clone)]
pub struct Body {
    /// The body's name.
    pub name: String,
    /// Free, static or robot link.
    pub kind: BodyKindJson,
    /// Body-frame vertices (m).
    pub vertices: Vec<Vector3<f64>>,
    /// Faces as vertex indices (at least 3 each, all in range).
    pub faces: Vec<Vec<usize>>,
    /// The world pose at every knot (`knots` entries).
    pub poses: Vec<Pose>,
    /// The body's inset (m).
    pub inset: f64,
}

impl Body {
    /// True for a body that moves (free bodies and robot links, or any
    /// body whose pose changes between knots).
    pub fn is_moving(&self) -> bool {
        self.kind != BodyKindJson::Static
    }

    /// The world vertices at a knot.
    pub fn world_vertices(&self, knot: usize) -> Vec<Vector3<f64>> {
        let pose = self.pose(knot);
        self.vertices.iter().map(|v| pose.apply(v)).collect()
    }

    /// The pose at a knot (the last one past the end).
    pub fn pose(&self, knot: usize) -> Pose {
        self.poses
            .get(knot)
            .or(self.poses.last())
            .copied()
            .unwrap_or_else(Pose::identity)
    }

    /// The mean of the vertices (body frame).
    pub fn centroid(&self) -> Vector3<f64> {
        let n = self.vertices.len().max(1) as f64;
        self.vertices.iter().fold(Vector3::zeros(), |s, v| s + v) / n
    }
}

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub lo: Vector3<f64>,
    /// Largest corner.
    pub hi: Vector3<f64>,
}

impl Bounds {
    /// The empty box (adding a point makes it that point).
    pub fn empty() -> Self {
        Bounds {
            lo: Vector3::repeat(f64::INFINITY),
            hi: Vector3::repeat(f64::NEG_INFINITY),
        }
    }

    /// Grow to contain `p`.
    pub fn add(&mut self, p: &Vector3<f64>) {
        self.lo = self.lo.inf(p);
        self.hi = self.hi.sup(p);
    }

    /// True when nothing was added.
    pub fn is_empty(&self) -> bool {
        (0..3).any(|i| self.lo[i] > self.hi[i])
    }

    /// Centre of the box.
    pub fn center(&self) -> Vector3<f64> {
        (self.lo + self.hi) / 2.0
    }

    /// Edge lengths.
    pub fn size(&self) -> Vector3<f64> {
        self.hi - self.lo
    }

    /// The 8 corners.
    pub fn corners(&self) -> [Vector3<f64>; 8] {
        let (l, h) = (self.lo, self.hi);
        std::array::from_fn(|i| {
            Vector3::new(
                if i & 1 == 0 { l.x } else { h.x },
                if i & 2 == 0 { l.y } else { h.y },
                if i & 4 == 0 { l.z } else { h.z },
            )
        })
    }
}

/// A collision pair's clearances.
#[derive(Debug, Clone)]
pub struct Pair {
    /// `"a-b"`.
    pub name: String,
    /// First body index.
    pub body_a: usize,
    /// Second body index.
    pub body_b: usize,
    /// Exact clearance per knot (m; NaN when missing).
    pub clearance: Vec<f64>,
}

/// The checked scene of a report.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Every body.
    pub bodies: Vec<Body>,
    /// Every pair.
    pub pairs: Vec<Pair>,
    /// Number of knots (at least 1).
    pub knots: usize,
}

impl Scene {
    /// Check a report and build the scene.
    ///
    /// The number of knots is the longest pose list; every body must have
    /// either that many poses or exactly one (a static body may be given
    /// once). Errors: [`VizError::InvalidReport`] naming the first problem.
    pub fn from_report(report: &SolveReport) -> Result<Scene> {
        let bad = |m: String| Err(VizError::InvalidReport(m));
        if report.bodies.is_empty() {
            return bad("the report has no bodies".into());
        }
        let knots = report
            .bodies
            .iter()
            .map(|b| b.poses.len())
            .max()
            .unwrap_or(0);
        if knots == 0 {
            return bad("no body has a pose".into());
        }
        let mut bodies = Vec::with_capacity(report.bodies.len());
        for b in &report.bodies {
            let name = &b.name;
            if b.vertices.len() < 4 {
                return bad(format!(
                    "body '{name}' has {} vertices (a polytope needs at least 4)",
                    b.vertices.len()
                ));
            }
            if let Some(i) = b
                .vertices
                .iter()
                .position(|v| v.iter().any(|c| !c.is_finite()))
            {
                return bad(format!("body '{name}': vertex {i} is not finite"));
            }
            if b.faces.is_empty() {
                return bad(format!("body '{name}' has no faces"));
            }
            for (f, face) in b.faces.iter().enumerate() {
                if face.len() < 3 {
                    return bad(format!(
                        "body '{name}': face {f} has {} vertices (at least 3)",
                        face.len()
                    ));
                }
                if let Some(&i) = face.iter().find(|&&i| i >= b.vertices.len()) {
                    return bad(format!(
                        "body '{name}': face {f} uses vertex {i} of {}",
                        b.vertices.len()
                    ));
                }
            }
            if b.poses.len() != knots && b.poses.len() != 1 {
                return bad(format!(
                    "body '{name}' has {} poses, expected {knots} (one per knot) or 1",
                    b.poses.len()
                ));
            }
            for (k, p) in b.poses.iter().enumerate() {
                let finite = p.translation.iter().all(|c| c.is_finite())
                    && p.rotation.iter().flatten().all(|c| c.is_finite());
                if !finite {
                    return bad(format!("body '{name}': pose at knot {k} is not finite"));
                }
            }
            let vertices: Vec<Vector3<f64>> =
                b.vertices.iter().map(|v| Vector3::from(*v)).collect();
            let mut poses: Vec<Pose> = b.poses.iter().map(Pose::from_json).collect();
            while poses.len() < knots {
                poses.push(poses[0]);
            }
            bodies.push(Body {
                name: name.clone(),
                kind: b.kind,
                faces: b.faces.iter().map(|f| order_face(&vertices, f)).collect(),
                vertices,
                poses,
                inset: if b.inset.is_finite() { b.inset } else { 0.0 },
            });
        }
        let mut pairs = Vec::with_capacity(report.pairs.len());
        for p in &report.pairs {
            for idx in [p.body_a, p.body_b] {
                if idx >= bodies.len() {
                    return bad(format!(
                        "pair '{}' names body {idx} of {}",
                        p.name,
                        bodies.len()
                    ));
                }
            }
            let mut clearance = p.clearance.clone();
            clearance.resize(knots, f64::NAN);
            pairs.push(Pair {
                name: p.name.clone(),
                body_a: p.body_a,
                body_b: p.body_b,
                clearance,
            });
        }
        Ok(Scene {
            bodies,
            pairs,
            knots,
        })
    }

    /// The bounding box of every body at every knot.
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::empty();
        for body in &self.bodies {
            for k in 0..self.knots {
                for v in body.world_vertices(k) {
                    b.add(&v);
                }
            }
        }
        b
    }

    /// True when some body is a robot link (the arms: side-by-side panels).
    pub fn has_robot(&self) -> bool {
        self.bodies
            .iter()
            .any(|b| b.kind == BodyKindJson::RobotLink)
    }

    /// The smallest exact clearance over all pairs at each knot (NaN where
    /// no pair has a number, or when there are no pairs).
    pub fn min_clearance_per_knot(&self) -> Vec<f64> {
        (0..self.knots)
            .map(|k| {
                self.pairs
                    .iter()
                    .map(|p| p.clearance[k])
                    .filter(|c| !c.is_nan())
                    .fold(f64::NAN, f64::min)
            })
            .collect()
    }
}

/// A face's vertex indices in counter-clockwise order seen from outside the
/// body (the report promises this order; sorting again costs little and
/// makes drawing robust to any order). The face's plane is fitted through
/// its vertices and oriented away from the body's centroid.
pub fn order_face(vertices: &[Vector3<f64>], face: &[usize]) -> Vec<usize> {
    let pts: Vec<Vector3<f64>> = face.iter().map(|&i| vertices[i]).collect();
    let n = pts.len() as f64;
    let c = pts.iter().fold(Vector3::zeros(), |s, p| s + p) / n;
    let body = vertices.iter().fold(Vector3::zeros(), |s, p| s + p) / vertices.len().max(1) as f64;
    let mut cov = Matrix3::zeros();
    for p in &pts {
        let d = p - c;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let k = eig.eigenvalues.imin();
    let mut normal: Vector3<f64> = eig.eigenvectors.column(k).into_owned();
    if normal.dot(&(c - body)) < 0.0 {
        normal = -normal;
    }
    // an in-plane basis (u, v) with u x v = normal
    let u = (pts[0] - c)
        .try_normalize(1e-300)
        .unwrap_or_else(|| normal.cross(&Vector3::x()).normalize());
    let v = normal.cross(&u);
    let mut keyed: Vec<(f64, usize)> = face
        .iter()
        .zip(&pts)
        .map(|(&i, p)| {
            let d = p - c;
            (d.dot(&v).atan2(d.dot(&u)), i)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.into_iter().map(|(_, i)| i).collect()
}
