//! Triangle meshes of the smoothed sets `{g <= 0}`.
//!
//! The smoothed set of a polytope is star-shaped about its interior point
//! (it is convex), so every ray from that point leaves it exactly once.
//! The mesh casts one ray per vertex of a subdivided icosahedron and finds
//! the crossing `g = 0` by bisection; the icosahedron's triangles become
//! the mesh's triangles. Subdivision level `s` gives `10 * 4^s + 2`
//! vertices and `20 * 4^s` triangles (level 3: 642 and 1280).

use crate::error::{Result, VizError};
use crate::scene::Body;
use mott_geometry::{Polytope, SmoothConvex, SmoothPolytope, Smoothing};
use nalgebra::{Point3, Vector3};

/// A triangle mesh in a body frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mesh {
    /// Vertices (m, body frame).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[usize; 3]>,
}

/// The unit icosahedron subdivided `level` times, projected on the sphere
/// ([`mott_geometry::icosphere::icosphere`]) as a [`Mesh`].
pub fn icosphere(level: u32) -> Mesh {
    let (v, triangles) = mott_geometry::icosphere::icosphere(level);
    Mesh {
        vertices: v.iter().map(|p| [p.x, p.y, p.z]).collect(),
        triangles,
    }
}

/// Parse the report's smoothing name (`paper`, `one-sided`).
pub fn parse_smoothing(name: &str) -> Option<Smoothing> {
    match name {
        "paper" | "Paper" => Some(Smoothing::Paper),
        "one-sided" | "one_sided" | "OneSided" => Some(Smoothing::OneSided),
        _ => None,
    }
}

/// Mesh the smoothed set of a body's polytope at `rho` (`subdivisions`
/// as in [`icosphere`]).
///
/// Errors: [`VizError::Smoothing`] if the polytope or its smoothing cannot
/// be built (degenerate vertices, `rho = 0`).
pub fn smoothed_mesh(
    body: &Body,
    rho: u32,
    smoothing: Smoothing,
    subdivisions: u32,
) -> Result<Mesh> {
    let err = |m: String| VizError::Smoothing {
        body: body.name.clone(),
        message: m,
    };
    let points: Vec<Point3<f64>> = body.vertices.iter().map(|v| Point3::from(*v)).collect();
    let poly = Polytope::from_vertices(&points).map_err(|e| err(e.to_string()))?;
    let smooth = SmoothPolytope::new(&poly, rho, smoothing).map_err(|e| err(e.to_string()))?;
    let center = smooth.interior_point().coords;
    let g0 = smooth.value(&center);
    if g0.is_nan() || g0 >= 0.0 {
        return Err(err(format!(
            "the interior point is not inside the smoothed set (g = {g0})"
        )));
    }
    // every ray leaves the polytope, hence the smoothed set, within this
    let reach = body
        .vertices
        .iter()
        .fold(0.0f64, |m, v| m.max((v - center).norm()))
        * 1.01
        + 1e-12;
    let sphere = icosphere(subdivisions);
    let mut vertices = Vec::with_capacity(sphere.vertices.len());
    for d in &sphere.vertices {
        let d = Vector3::from(*d);
        let (mut lo, mut hi) = (0.0, reach);
        let g_far = smooth.value(&(center + d * hi));
        if g_far.is_nan() || g_far <= 0.0 {
            return Err(err("a ray did not leave the smoothed set".into()));
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if smooth.value(&(center + d * mid)) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
            if hi - lo < 1e-9 * reach {
                break;
            }
        }
        let p = center + d * (0.5 * (lo + hi));
        vertices.push([p.x, p.y, p.z]);
    }
    Ok(Mesh {
        vertices,
        triangles: sphere.triangles,
    })
}
