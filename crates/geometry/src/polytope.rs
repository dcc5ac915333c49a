//! Convex polytopes: a validated H-representation `A x <= b` and its vertices.
//!
//! A [`Polytope`] is a bounded, non-empty, full-dimensional set
//! `{x : a_k . x <= b_k, k = 1..m}` in its body frame. On construction the
//! rows are normalized (`|a_k| = 1`, so `b_k - a_k . x` is the distance of
//! `x` to the plane of facet `k`), rows that carry no facet are dropped
//! (redundant), and the vertices are computed; every check that fails is an
//! error that says which ([`GeometryError`]).
//!
//! Three ways to build one:
//!
//! ```
//! use mott_geometry::Polytope;
//! use nalgebra::{Point3, Vector3};
//!
//! // a box -h <= x <= h
//! let cube = Polytope::cuboid(Vector3::new(0.2, 0.1, 0.1))?;
//! assert_eq!(cube.num_facets(), 6);
//! assert_eq!(cube.vertices().len(), 8);
//!
//! // half-spaces; the last row is redundant and is dropped
//! let normals = [
//!     Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0),
//!     Vector3::new(0.0, 0.0, 1.0), Vector3::new(-1.0, -1.0, -1.0),
//!     Vector3::new(1.0, 1.0, 1.0),
//! ];
//! let tet = Polytope::from_halfspaces(&normals, &[1.0, 1.0, 1.0, 1.0, 10.0])?;
//! assert_eq!(tet.num_facets(), 4);
//!
//! // the convex hull of points (interior points are ignored)
//! let pts = [
//!     Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0),
//!     Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0),
//!     Point3::new(0.1, 0.1, 0.1),
//! ];
//! let hull = Polytope::from_vertices(&pts)?;
//! assert_eq!(hull.vertices().len(), 4);
//! assert!(hull.contains(&Point3::new(0.2, 0.2, 0.2), 0.0));
//!
//! // bad input is an error that names the failed check
//! let err = Polytope::from_halfspaces(&normals[..3], &[1.0, 1.0, 1.0]).unwrap_err();
//! assert!(err.to_string().contains("unbounded"));
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::error::{GeometryError, Result, check_finite, check_range};
use crate::pose::Pose;
use nalgebra::{Matrix3, Point3, Vector3};
use parry3d_f64::shape::ConvexPolyhedron;

/// Relative tolerance of the geometric predicates (times the polytope's size).
const REL_TOL: f64 = 1e-9;
/// Two unit normals closer than this are the same direction.
const NORMAL_TOL: f64 = 1e-9;

/// A bounded, full-dimensional convex polytope `{x : A x <= b}` with unit
/// rows and no redundant rows, plus its vertices. Immutable once built.
#[derive(Debug, Clone)]
pub struct Polytope {
    normals: Vec<Vector3<f64>>,
    offsets: Vec<f64>,
    vertices: Vec<Point3<f64>>,
    facet_vertices: Vec<Vec<usize>>,
    interior: Point3<f64>,
    shape: ConvexPolyhedron,
}

fn to_glam(v: &Vector3<f64>) -> parry3d_f64::math::Vector {
    parry3d_f64::math::Vector::new(v.x, v.y, v.z)
}

/// Affine dimension of a point set and a scale (largest singular value).
fn affine_dimension(points: &[Point3<f64>], tol: f64) -> usize {
    if points.is_empty() {
        return 0;
    }
    let n = points.len() as f64;
    let c = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p.coords - c;
        cov += d * d.transpose();
    }
    let sv = cov.symmetric_eigenvalues();
    // eigenvalues of the scatter matrix are squared lengths
    sv.iter().filter(|&&s| s.max(0.0).sqrt() > tol).count()
}

impl Polytope {
    /// The polytope `{x : n_k . x <= b_k}`. Rows are normalized; rows that
    /// support no facet are dropped.
    ///
    /// Errors: [`GeometryError::SizeMismatch`], [`GeometryError::NonFinite`],
    /// [`GeometryError::OutOfRange`], [`GeometryError::ZeroRow`], [`GeometryError::DuplicateRow`],
    /// [`GeometryError::Unbounded`], [`GeometryError::Empty`],
    /// [`GeometryError::Flat`].
    pub fn from_halfspaces(normals: &[Vector3<f64>], offsets: &[f64]) -> Result<Polytope> {
        if normals.len() != offsets.len() {
            return Err(GeometryError::SizeMismatch {
                what: format!(
                    "{} normals (rows of A) but {} offsets (entries of b)",
                    normals.len(),
                    offsets.len()
                ),
            });
        }
        if normals.len() < 4 {
            // fewer than 4 half-spaces never bound a 3-d set
            if normals.is_empty() {
                return Err(GeometryError::Unbounded {
                    direction: [1.0, 0.0, 0.0],
                });
            }
        }
        let mut n = Vec::with_capacity(normals.len());
        let mut b = Vec::with_capacity(normals.len());
        for (k, (a, &bk)) in normals.iter().zip(offsets).enumerate() {
            for (c, v) in a.iter().enumerate() {
                check_finite(|| format!("A[{k}][{c}]"), *v)?;
            }
            check_finite(|| format!("b[{k}]"), bk)?;
            // |a| without overflow or underflow of the squares.
            let amax = a.amax();
            let norm = if amax > 0.0 {
                amax * (a / amax).norm()
            } else {
                0.0
            };
            if norm < 1e-12 {
                return Err(GeometryError::ZeroRow { row: k, norm });
            }
            n.push(a / norm);
            b.push(bk / norm);
            check_range(
                || format!("b[{k}] / |A[{k}]| (the distance of plane {k} from the origin)"),
                bk / norm,
            )?;
        }
        let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
        let tol = REL_TOL * scale;
        for i in 0..n.len() {
            for j in i + 1..n.len() {
                if (n[i] - n[j]).norm() < NORMAL_TOL && (b[i] - b[j]).abs() <= tol {
                    return Err(GeometryError::DuplicateRow {
                        first: i,
                        second: j,
                    });
                }
            }
        }
        check_bounded(&n)?;
        // vertex enumeration: every feasible intersection of three planes
        let m = n.len();
        let mut verts: Vec<Point3<f64>> = Vec::new();
        for i in 0..m {
            for j in i + 1..m {
                for k in j + 1..m {
                    let mat =
                        Matrix3::from_rows(&[n[i].transpose(), n[j].transpose(), n[k].transpose()]);
                    if mat.determinant().abs() < 1e-10 {
                        continue;
                    }
                    let Some(inv) = mat.try_inverse() else {
                        continue;
                    };
                    let v = Point3::from(inv * Vector3::new(b[i], b[j], b[k]));
                    if n.iter()
                        .zip(&b)
                        .all(|(a, &bb)| a.dot(&v.coords) <= bb + tol)
                        && !verts.iter().any(|w| (w - v).norm() <= 10.0 * tol)
                    {
                        verts.push(v);
                    }
                }
            }
        }
        if verts.is_empty() {
            return Err(GeometryError::Empty);
        }
        Self::assemble(n, b, verts, tol)
    }

    /// [`Polytope::from_halfspaces`] from rows `[a_x, a_y, a_z]`.
    pub fn from_rows(a: &[[f64; 3]], b: &[f64]) -> Result<Polytope> {
        let normals: Vec<Vector3<f64>> = a.iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
        Self::from_halfspaces(&normals, b)
    }

    /// The convex hull of `points` (points inside the hull are ignored;
    /// coplanar hull triangles are merged into one facet).
    ///
    /// Errors: [`GeometryError::TooFewPoints`], [`GeometryError::NonFinite`],
    /// [`GeometryError::OutOfRange`], [`GeometryError::Flat`].
    pub fn from_vertices(points: &[Point3<f64>]) -> Result<Polytope> {
        if points.len() < 4 {
            return Err(GeometryError::TooFewPoints {
                count: points.len(),
            });
        }
        for (i, p) in points.iter().enumerate() {
            for c in 0..3 {
                check_finite(|| format!("point {i} coordinate {c}"), p[c])?;
                check_range(|| format!("point {i} coordinate {c}"), p[c])?;
            }
        }
        let scale = points
            .iter()
            .fold(0.0f64, |m, p| m.max(p.coords.amax()))
            .max(1e-12);
        let extent = {
            let c = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / points.len() as f64;
            points
                .iter()
                .fold(0.0f64, |m, p| m.max((p.coords - c).norm()))
        };
        let tol = REL_TOL * scale.max(extent);
        let dim = affine_dimension(points, 1e-7 * extent.max(1e-300));
        if dim < 3 {
            return Err(GeometryError::Flat { dimension: dim });
        }
        let glam_points: Vec<_> = points.iter().map(|p| to_glam(&p.coords)).collect();
        let (hv, tris) =
            parry3d_f64::transformation::try_convex_hull(&glam_points).map_err(|e| {
                GeometryError::Flat { dimension: 2 }.context(format!("convex hull: {e:?}"))
            })?;
        let hv: Vec<Point3<f64>> = hv.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect();
        // group triangles into facets
        let mut n: Vec<Vector3<f64>> = Vec::new();
        let mut b: Vec<f64> = Vec::new();
        let mut area: Vec<f64> = Vec::new();
        for t in &tris {
            let (p0, p1, p2) = (hv[t[0] as usize], hv[t[1] as usize], hv[t[2] as usize]);
            let c = (p1 - p0).cross(&(p2 - p0));
            let a2 = c.norm();
            if a2 <= tol * extent.max(1e-300) {
                continue;
            }
            let nn = c / a2;
            let off = nn.dot(&p0.coords);
            if let Some(g) =
                (0..n.len()).find(|&g| (n[g] - nn).norm() < 1e-7 && (b[g] - off).abs() < 1e3 * tol)
            {
                let w = area[g] + a2;
                n[g] = ((n[g] * area[g] + nn * a2) / w).normalize();
                area[g] = w;
            } else {
                n.push(nn);
                b.push(off);
                area.push(a2);
            }
        }
        // offsets: tight over the hull vertices
        for g in 0..n.len() {
            b[g] = hv
                .iter()
                .fold(f64::NEG_INFINITY, |m, v| m.max(n[g].dot(&v.coords)));
        }
        Self::assemble(n, b, hv, 1e3 * tol)
    }

    /// The box `-h <= x <= h` (`A = [I; -I]`, `b = [h; h]`).
    ///
    /// Errors: [`GeometryError::InvalidParameter`] if a half-extent is not
    /// positive and finite.
    pub fn cuboid(half_extents: Vector3<f64>) -> Result<Polytope> {
        Self::cuboid_at(Vector3::zeros(), half_extents)
    }

    /// The box `c - h <= x <= c + h`.
    ///
    /// Errors: [`GeometryError::InvalidParameter`], [`GeometryError::NonFinite`].
    pub fn cuboid_at(center: Vector3<f64>, half_extents: Vector3<f64>) -> Result<Polytope> {
        for c in 0..3 {
            check_finite(|| format!("box center coordinate {c}"), center[c])?;
            let h = half_extents[c];
            if !(h.is_finite() && h > 0.0) {
                return Err(GeometryError::InvalidParameter {
                    what: format!("box half-extent {c} is {h}, must be positive and finite"),
                });
            }
        }
        let e = [Vector3::x(), Vector3::y(), Vector3::z()];
        let mut normals = Vec::with_capacity(6);
        let mut offsets = Vec::with_capacity(6);
        for (sign, _) in [(1.0, 0), (-1.0, 1)] {
            for (c, ax) in e.iter().enumerate() {
                normals.push(ax * sign);
                offsets.push(half_extents[c] + sign * center[c]);
            }
        }
        Self::from_halfspaces(&normals, &offsets)
    }

    /// Keeps the facet rows, computes incidences, the interior point and the
    /// parry shape.
    fn assemble(
        n: Vec<Vector3<f64>>,
        b: Vec<f64>,
        verts: Vec<Point3<f64>>,
        tol: f64,
    ) -> Result<Polytope> {
        let extent = {
            let c = verts.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / verts.len() as f64;
            verts
                .iter()
                .fold(0.0f64, |m, p| m.max((p.coords - c).norm()))
        };
        let dim = affine_dimension(&verts, 1e-7 * extent.max(1e-300).max(tol));
        if dim < 3 {
            return Err(GeometryError::Flat { dimension: dim });
        }
        let mut normals = Vec::new();
        let mut offsets = Vec::new();
        let mut facet_vertices: Vec<Vec<usize>> = Vec::new();
        let on = |k: usize, v: &Point3<f64>| (n[k].dot(&v.coords) - b[k]).abs() <= tol;
        for k in 0..n.len() {
            let idx: Vec<usize> = (0..verts.len()).filter(|&i| on(k, &verts[i])).collect();
            let pts: Vec<Point3<f64>> = idx.iter().map(|&i| verts[i]).collect();
            if affine_dimension(&pts, 1e-7 * extent) == 2 {
                normals.push(n[k]);
                offsets.push(b[k]);
                facet_vertices.push(idx);
            }
        }
        // keep only true vertices: on at least 3 facets with independent normals
        let mut keep = vec![false; verts.len()];
        for (i, v) in verts.iter().enumerate() {
            let inc: Vec<Vector3<f64>> = (0..normals.len())
                .filter(|&k| (normals[k].dot(&v.coords) - offsets[k]).abs() <= tol)
                .map(|k| normals[k])
                .collect();
            let mut m = Matrix3::zeros();
            for a in &inc {
                m += a * a.transpose();
            }
            keep[i] = m.symmetric_eigenvalues().min() > 1e-8;
        }
        let mut remap = vec![usize::MAX; verts.len()];
        let mut vertices = Vec::new();
        for (i, v) in verts.iter().enumerate() {
            if keep[i] {
                remap[i] = vertices.len();
                vertices.push(*v);
            }
        }
        for f in &mut facet_vertices {
            *f = f.iter().filter(|&&i| keep[i]).map(|&i| remap[i]).collect();
        }
        let interior = Point3::from(
            vertices.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / vertices.len() as f64,
        );
        let glam_points: Vec<_> = vertices.iter().map(|p| to_glam(&p.coords)).collect();
        let shape = ConvexPolyhedron::from_convex_hull(&glam_points).ok_or_else(|| {
            GeometryError::ExactDistance("parry could not build the convex polyhedron".into())
        })?;
        Ok(Polytope {
            normals,
            offsets,
            vertices,
            facet_vertices,
            interior,
            shape,
        })
    }

    /// The unit facet normals `a_k` (rows of `A`).
    pub fn normals(&self) -> &[Vector3<f64>] {
        &self.normals
    }

    /// The offsets `b_k`.
    pub fn offsets(&self) -> &[f64] {
        &self.offsets
    }

    /// `(A, b)` as a dense `m x 3` matrix and an `m`-vector.
    pub fn to_matrices(&self) -> (nalgebra::DMatrix<f64>, nalgebra::DVector<f64>) {
        let m = self.normals.len();
        let a = nalgebra::DMatrix::from_fn(m, 3, |r, c| self.normals[r][c]);
        (a, nalgebra::DVector::from_column_slice(&self.offsets))
    }

    /// The number of facets `m`.
    pub fn num_facets(&self) -> usize {
        self.normals.len()
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// For each facet, the indices of its vertices.
    pub fn facet_vertices(&self) -> &[Vec<usize>] {
        &self.facet_vertices
    }

    /// A point well inside (the mean of the vertices).
    pub fn interior_point(&self) -> Point3<f64> {
        self.interior
    }

    /// The slacks `y = A x - b` (non-positive inside).
    pub fn slacks(&self, x: &Point3<f64>) -> Vec<f64> {
        self.normals
            .iter()
            .zip(&self.offsets)
            .map(|(a, b)| a.dot(&x.coords) - b)
            .collect()
    }

    /// Whether `A x <= b + tol`.
    pub fn contains(&self, x: &Point3<f64>, tol: f64) -> bool {
        self.normals
            .iter()
            .zip(&self.offsets)
            .all(|(a, b)| a.dot(&x.coords) <= b + tol)
    }

    /// The support point (a vertex maximizing `d . x`) and value.
    pub fn support(&self, d: &Vector3<f64>) -> (Point3<f64>, f64) {
        let mut best = (self.vertices[0], f64::NEG_INFINITY);
        for v in &self.vertices {
            let s = d.dot(&v.coords);
            if s > best.1 {
                best = (*v, s);
            }
        }
        best
    }

    /// The radius of the smallest ball about the interior point that holds
    /// the polytope.
    pub fn radius(&self) -> f64 {
        self.vertices
            .iter()
            .fold(0.0f64, |m, v| m.max((v - self.interior).norm()))
    }

    /// The same polytope expressed in another frame: `{pose * x : x in self}`.
    pub fn transformed(&self, pose: &Pose) -> Polytope {
        let normals: Vec<Vector3<f64>> = self
            .normals
            .iter()
            .map(|a| pose.transform_vector(a))
            .collect();
        let offsets = normals
            .iter()
            .zip(&self.offsets)
            .map(|(a, b)| b + a.dot(&pose.translation))
            .collect();
        let vertices: Vec<Point3<f64>> = self
            .vertices
            .iter()
            .map(|v| pose.transform_point(v))
            .collect();
        let glam_points: Vec<_> = vertices.iter().map(|p| to_glam(&p.coords)).collect();
        let shape =
            ConvexPolyhedron::from_convex_hull(&glam_points).unwrap_or_else(|| self.shape.clone());
        Polytope {
            normals,
            offsets,
            vertices,
            facet_vertices: self.facet_vertices.clone(),
            interior: pose.transform_point(&self.interior),
            shape,
        }
    }

    /// The parry shape (body frame) used by the exact distance queries.
    pub fn parry_shape(&self) -> &ConvexPolyhedron {
        &self.shape
    }
}

/// Errors unless the cone `{d : n_k . d <= 0}` is `{0}`.
fn check_bounded(n: &[Vector3<f64>]) -> Result<()> {
    let mut m = Matrix3::zeros();
    for a in n {
        m += a * a.transpose();
    }
    let eig = m.symmetric_eigen();
    let (imin, &emin) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("3 eigenvalues");
    if emin < 1e-12 {
        // a line lies in the cone
        let d = eig.eigenvectors.column(imin);
        return Err(GeometryError::Unbounded {
            direction: [d[0], d[1], d[2]],
        });
    }
    // rank 3: a non-trivial cone is pointed; its extreme rays are cross
    // products of pairs of normals (or a single normal's neighbours)
    for i in 0..n.len() {
        for j in i + 1..n.len() {
            let c = n[i].cross(&n[j]);
            let cn = c.norm();
            if cn < 1e-12 {
                continue;
            }
            for d in [c / cn, -c / cn] {
                if n.iter().all(|a| a.dot(&d) <= 1e-12) {
                    return Err(GeometryError::Unbounded {
                        direction: [d.x, d.y, d.z],
                    });
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_at_has_offset_vertices() {
        let p =
            Polytope::cuboid_at(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.2, 0.3)).unwrap();
        assert_eq!(p.vertices().len(), 8);
        assert!((p.interior_point() - Point3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
        let (a, b) = p.to_matrices();
        assert_eq!((a.nrows(), a.ncols(), b.len()), (6, 3, 6));
        let x = nalgebra::DVector::from_column_slice(&[1.0, 2.0, 3.0]);
        assert!((&a * &x - &b).iter().all(|v| *v < 0.0));
        for f in p.facet_vertices() {
            assert_eq!(f.len(), 4);
        }
    }

    #[test]
    fn hull_of_box_vertices_merges_triangles() {
        let mut pts = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    pts.push(Point3::new(0.3 * sx, 0.2 * sy, 0.1 * sz));
                }
            }
        }
        pts.push(Point3::new(0.3, 0.0, 0.0)); // on a face: not a vertex
        let p = Polytope::from_vertices(&pts).unwrap();
        assert_eq!(p.num_facets(), 6);
        assert_eq!(p.vertices().len(), 8);
    }

    #[test]
    fn errors() {
        let e = [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::x(),
            -Vector3::y(),
            -Vector3::z(),
        ];
        assert!(matches!(
            Polytope::from_halfspaces(&e, &[1.0; 5]),
            Err(GeometryError::SizeMismatch { .. })
        ));
        assert!(matches!(
            Polytope::from_halfspaces(&e, &[1.0, 1.0, 1.0, -2.0, 1.0, 1.0]),
            Err(GeometryError::Empty)
        ));
        assert!(matches!(
            Polytope::from_halfspaces(&e, &[1.0, 1.0, 0.0, 1.0, 1.0, 0.0]),
            Err(GeometryError::Flat { dimension: 2 })
        ));
        assert!(matches!(
            Polytope::from_halfspaces(&e[..5], &[1.0; 5]),
            Err(GeometryError::Unbounded { .. })
        ));
        let mut z = e.to_vec();
        z[2] = Vector3::zeros();
        assert!(matches!(
            Polytope::from_halfspaces(&z, &[1.0; 6]),
            Err(GeometryError::ZeroRow { row: 2, .. })
        ));
        let mut d = e.to_vec();
        d.push(Vector3::x() * 2.0);
        assert!(matches!(
            Polytope::from_halfspaces(&d, &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0]),
            Err(GeometryError::DuplicateRow {
                first: 0,
                second: 6
            })
        ));
        assert!(matches!(
            Polytope::from_halfspaces(&e, &[1.0, f64::NAN, 1.0, 1.0, 1.0, 1.0]),
            Err(GeometryError::NonFinite { .. })
        ));
        let flat = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        ];
        assert!(matches!(
            Polytope::from_vertices(&flat),
            Err(GeometryError::Flat { dimension: 2 })
        ));
        assert!(matches!(
            Polytope::from_vertices(&flat[..3]),
            Err(GeometryError::TooFewPoints { count: 3 })
        ));
        assert!(matches!(
            Polytope::cuboid(Vector3::new(1.0, 0.0, 1.0)),
            Err(GeometryError::InvalidParameter { .. })
        ));
    }
}
