//! An orthographic camera looking at the scene from azimuth and elevation
//! (z up), and the automatic choice of a view from the scene.

use crate::scene::{Bounds, Scene};
use nalgebra::{Vector2, Vector3};

/// An orthographic view direction. The camera sits at azimuth `azimuth`
/// (radians, from +x towards +y) and elevation `elevation` (radians above
/// the xy plane), looking at the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Azimuth of the camera position (rad).
    pub azimuth: f64,
    /// Elevation of the camera position (rad).
    pub elevation: f64,
}

impl Camera {
    /// Unit vector from the scene towards the camera.
    pub fn toward(&self) -> Vector3<f64> {
        let (se, ce) = self.elevation.sin_cos();
        let (sa, ca) = self.azimuth.sin_cos();
        Vector3::new(ce * ca, ce * sa, se)
    }

    /// Unit vector pointing right on the screen.
    pub fn right(&self) -> Vector3<f64> {
        let (sa, ca) = self.azimuth.sin_cos();
        Vector3::new(-sa, ca, 0.0)
    }

    /// Unit vector pointing up on the screen.
    pub fn up(&self) -> Vector3<f64> {
        let (se, ce) = self.elevation.sin_cos();
        let (sa, ca) = self.azimuth.sin_cos();
        Vector3::new(-se * ca, -se * sa, ce)
    }

    /// Screen coordinates (right, up) and depth (larger is nearer the
    /// camera) of a world point.
    pub fn project(&self, p: &Vector3<f64>) -> (f64, f64, f64) {
        (
            p.dot(&self.right()),
            p.dot(&self.up()),
            p.dot(&self.toward()),
        )
    }

    /// Choose a view of the scene: the elevation is fixed at 25 degrees
    /// and the azimuth is the best of 16 candidates, none closer than 20
    /// degrees to an axis (views straight along an axis hide one
    /// dimension), by a score that rewards a wide on-screen spread of the
    /// moving bodies' path (the snapshots overlap less) and penalizes
    /// moving bodies hidden behind static ones, with a slight preference
    /// for the conventional front-left view (azimuth -60 degrees).
    pub fn auto(scene: &Scene) -> Camera {
        let elevation = 25f64.to_radians();
        let front = (-60f64).to_radians();
        // sample points of the moving bodies: their centres at every knot
        let mut moving: Vec<Vector3<f64>> = Vec::new();
        for b in scene.bodies.iter().filter(|b| b.is_moving()) {
            let c = b.centroid();
            for k in 0..scene.knots {
                moving.push(b.pose(k).apply(&c));
            }
        }
        let statics: Vec<Vec<Vector3<f64>>> = scene
            .bodies
            .iter()
            .filter(|b| !b.is_moving())
            .map(|b| b.world_vertices(0))
            .collect();
        let bounds = scene.bounds();
        let mut best = (
            f64::NEG_INFINITY,
            Camera {
                azimuth: front,
                elevation,
            },
        );
        if moving.is_empty() {
            return best.1;
        }
        for quadrant in 0..4 {
            for offset in [25.0, 38.0, 52.0, 65.0] {
                let deg: f64 = quadrant as f64 * 90.0 + offset - 180.0;
                let azimuth = deg.to_radians();
                let cam = Camera { azimuth, elevation };
                let score = cam.score(&moving, &statics, &bounds) + 0.04 * (azimuth - front).cos();
                if score > best.0 + 1e-12 {
                    best = (score, cam);
                }
            }
        }
        best.1
    }

    fn score(
        &self,
        moving: &[Vector3<f64>],
        statics: &[Vec<Vector3<f64>>],
        bounds: &Bounds,
    ) -> f64 {
        let proj = |p: &Vector3<f64>| {
            let (x, y, d) = self.project(p);
            (Vector2::new(x, y), d)
        };
        // on-screen size of the whole scene, for normalization
        let corners: Vec<Vector2<f64>> = bounds.corners().iter().map(|c| proj(c).0).collect();
        let extent = |pts: &[Vector2<f64>]| {
            let (mut lo, mut hi) = (
                Vector2::repeat(f64::INFINITY),
                Vector2::repeat(f64::NEG_INFINITY),
            );
            for p in pts {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            hi - lo
        };
        let scene_extent = extent(&corners);
        let scene_area = (scene_extent.x * scene_extent.y).max(1e-12);
        let scene_diag = scene_extent.norm().max(1e-12);
        // spread: root-mean-square distance of the path points from their mean
        let pts: Vec<(Vector2<f64>, f64)> = moving.iter().map(proj).collect();
        let mean = pts.iter().fold(Vector2::zeros(), |s, p| s + p.0) / pts.len() as f64;
        let rms = (pts.iter().map(|p| (p.0 - mean).norm_squared()).sum::<f64>() / pts.len() as f64)
            .sqrt();
        // hidden: path points inside a nearer static body's silhouette
        let hulls: Vec<(Vec<Vector2<f64>>, f64)> = statics
            .iter()
            .map(|vs| {
                let p: Vec<(Vector2<f64>, f64)> = vs.iter().map(proj).collect();
                let depth = p.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max);
                (convex_hull(p.iter().map(|q| q.0).collect()), depth)
            })
            .collect();
        let hidden = pts
            .iter()
            .filter(|(q, d)| hulls.iter().any(|(h, hd)| *hd > *d && inside(h, q)))
            .count() as f64
            / pts.len() as f64;
        // a scene that fills the picture is better used: prefer compact silhouettes
        let fill = scene_area / (scene_diag * scene_diag);
        rms / scene_diag - 0.5 * hidden + 0.1 * fill
    }
}

/// The convex hull of 2D points, counter-clockwise (Andrew's monotone chain).
pub(crate) fn convex_hull(mut pts: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * pts.len());
    for p in &pts {
        while hull.len() >= 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(*p);
    }
    let lower = hull.len() + 1;
    for p in pts.iter().rev().skip(1) {
        while hull.len() >= lower && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(*p);
    }
    hull.pop();
    hull
}

/// Whether `q` is inside a counter-clockwise convex polygon.
pub(crate) fn inside(hull: &[Vector2<f64>], q: &Vector2<f64>) -> bool {
    hull.len() >= 3
        && (0..hull.len()).all(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
            (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x) >= 0.0
        })
}
