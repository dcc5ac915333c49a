//! Collision geometry of the links.
//!
//! Each link carries zero or more [`Collision`] elements: a [`Shape`] placed
//! in the link frame by an origin transform. Boxes and meshes become
//! polytopes exactly (a mesh becomes the convex hull of its vertices);
//! spheres, cylinders and capsules are kept as exact shapes and, where a
//! polytope is needed, replaced by an **outer** polyhedral approximation
//! (every point of the true shape is inside the polytope), see
//! [`Shape::outer_vertices`]:
//!
//! - sphere of radius `r`: the 42 vertices of a once-subdivided icosahedron,
//!   scaled by `r / d_min`, where `d_min` is the smallest distance from the
//!   centre to the plane of one of its 80 triangles; every ray from the
//!   centre leaves the hull past some triangle, so the hull contains the
//!   ball (`d_min` is 0.9342 of the circumradius, so the vertices sit at
//!   `1.0705 r`).
//! - cylinder (axis z, radius `r`, length `l`): a 16-gon prism whose polygon
//!   circumscribes the circle (vertices at radius `r / cos(pi/16)`).
//! - capsule: the sphere's points, shifted by `+-l/2` along z.

use mott_geometry::icosphere::icosphere;
use mott_geometry::{GeometryError, Polytope};
use nalgebra::{Point3, Vector3};
use std::path::{Path, PathBuf};

use crate::Transform;

/// A convex collision shape in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The box `-h <= p <= h`.
    Box {
        /// Half-extents.
        half_extents: Vector3<f64>,
    },
    /// A ball about the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A cylinder along z, centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// A capsule along z (a cylinder with hemispherical caps; `length` is
    /// the cylinder part), centred at the origin.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylinder part along z.
        length: f64,
    },
    /// The convex hull of mesh vertices (already scaled).
    ConvexMesh {
        /// The vertices (duplicates removed).
        vertices: Vec<Point3<f64>>,
        /// The file they came from.
        path: PathBuf,
    },
}

/// One collision element of a link: a shape placed in the link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// The element's name, if the URDF gives one.
    pub name: Option<String>,
    /// The shape's frame in the link frame.
    pub origin: Transform,
    /// The shape.
    pub shape: Shape,
}

impl Collision {
    /// A box given by its centre and half-extents in the link frame.
    pub fn cuboid_at(center: Vector3<f64>, half_extents: Vector3<f64>) -> Self {
        Self {
            name: None,
            origin: Transform::from_translation(center),
            shape: Shape::Box { half_extents },
        }
    }

    /// The vertices of the (outer) polytope of this element, in the link frame.
    pub fn link_vertices(&self) -> Vec<Point3<f64>> {
        self.shape
            .outer_vertices()
            .iter()
            .map(|p| self.origin.transform_point(p))
            .collect()
    }

    /// The polytope of this element in the link frame: exact for boxes and
    /// meshes (the convex hull of the vertices), the outer approximation of
    /// [`Shape::outer_vertices`] for spheres, cylinders and capsules.
    pub fn to_polytope(&self) -> Result<Polytope, GeometryError> {
        match &self.shape {
            Shape::Box { half_extents } => {
                Ok(Polytope::cuboid(*half_extents)?.transformed(&self.origin.to_pose()))
            }
            _ => Polytope::from_vertices(&self.link_vertices()),
        }
    }
}

impl Shape {
    /// True for the shapes whose polytope is exact (box, mesh hull).
    pub fn is_polyhedral(&self) -> bool {
        matches!(self, Shape::Box { .. } | Shape::ConvexMesh { .. })
    }

    /// Vertices whose convex hull is the shape (box, mesh) or contains it
    /// (sphere, cylinder, capsule: see the module documentation).
    pub fn outer_vertices(&self) -> Vec<Point3<f64>> {
        match self {
            Shape::Box { half_extents: h } => {
                let mut v = Vec::with_capacity(8);
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            v.push(Point3::new(sx * h.x, sy * h.y, sz * h.z));
                        }
                    }
                }
                v
            }
            Shape::Sphere { radius } => outer_sphere_points(*radius),
            Shape::Capsule { radius, length } => {
                let s = outer_sphere_points(*radius);
                let dz = Vector3::new(0.0, 0.0, 0.5 * length);
                s.iter()
                    .map(|p| p + dz)
                    .chain(s.iter().map(|p| p - dz))
                    .collect()
            }
            Shape::Cylinder { radius, length } => {
                const N: usize = 16;
                let rr = radius / (std::f64::consts::PI / N as f64).cos();
                let mut v = Vec::with_capacity(2 * N);
                for i in 0..N {
                    let a = 2.0 * std::f64::consts::PI * (i as f64) / (N as f64);
                    for z in [-0.5 * length, 0.5 * length] {
                        v.push(Point3::new(rr * a.cos(), rr * a.sin(), z));
                    }
                }
                v
            }
            Shape::ConvexMesh { vertices, .. } => vertices.clone(),
        }
    }
}

/// Points whose hull contains the ball of radius `r` about the origin: the
/// once-subdivided icosahedron (42 points), scaled out.
fn outer_sphere_points(r: f64) -> Vec<Point3<f64>> {
    let (v, tris) = icosphere(1);
    let d_min = tris
        .iter()
        .map(|&[a, b, c]| {
            let n = (v[b] - v[a]).cross(&(v[c] - v[a])).normalize();
            n.dot(&v[a]).abs()
        })
        .fold(f64::INFINITY, f64::min);
    let s = r / d_min;
    v.iter().map(|p| Point3::from(p * s)).collect()
}

/// Reads the vertices of an STL (binary or ASCII) or OBJ mesh, scaled
/// component-wise, duplicates removed. The error is a message for
/// [`crate::KinematicsError::BadMesh`].
pub fn read_mesh_vertices(path: &Path, scale: [f64; 3]) -> Result<Vec<Point3<f64>>, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let raw: Vec<[f64; 3]> = match ext.as_str() {
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(|e| e.to_string())?;
            let mesh = stl_io::read_stl(&mut file).map_err(|e| format!("STL: {e}"))?;
            mesh.vertices
                .iter()
                .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
                .collect()
        }
        "obj" => {
            let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
            let mut reader = std::io::BufReader::new(file);
            let options = tobj::LoadOptions {
                ignore_points: true,
                ignore_lines: true,
                ..Default::default()
            };
            // Materials do not matter for collision geometry.
            let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .map_err(|e| format!("OBJ: {e}"))?;
            models
                .iter()
                .flat_map(|m| {
                    m.mesh
                        .positions
                        .chunks_exact(3)
                        .map(|c| [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])])
                })
                .collect()
        }
        other => {
            return Err(format!(
                "unsupported mesh format `{other}` (supported: stl, obj)"
            ));
        }
    };
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for p in raw {
        if !p.iter().all(|c| c.is_finite()) {
            return Err("a vertex is not finite".to_owned());
        }
        if seen.insert(p.map(f64::to_bits)) {
            out.push(Point3::new(
                p[0] * scale[0],
                p[1] * scale[1],
                p[2] * scale[2],
            ));
        }
    }
    if out.len() < 4 {
        return Err(format!("{} distinct vertices, a solid needs 4", out.len()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_points_contain_the_ball() {
        let (v, tris) = icosphere(1);
        assert_eq!(v.len(), 42);
        assert_eq!(tris.len(), 80);
        let pts = outer_sphere_points(0.5);
        // Every triangle plane is at least 0.5 from the centre.
        for [a, b, c] in tris {
            let n = (pts[b] - pts[a]).cross(&(pts[c] - pts[a])).normalize();
            assert!(n.dot(&pts[a].coords).abs() >= 0.5 - 1e-12);
        }
        // And not wastefully far.
        assert!(pts[0].coords.norm() < 0.5 * 1.071);
    }

    #[test]
    fn cylinder_polygon_circumscribes() {
        let v = Shape::Cylinder {
            radius: 1.0,
            length: 2.0,
        }
        .outer_vertices();
        assert_eq!(v.len(), 32);
        // The midpoint of a polygon edge is at distance >= r.
        let m = (v[0].coords + v[2].coords) * 0.5;
        assert!((m.xy().norm() - 1.0).abs() < 1e-12);
    }
}
