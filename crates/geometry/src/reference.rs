//! A slow but certain signed distance between two smooth convex bodies,
//! the ground truth of the MOTT solvers.
//!
//! For convex sets `A_i`, `A_j` with support functions `h_i`, `h_j`, the
//! signed distance (distance apart, minus the penetration depth) is
//!
//! ```text
//!     phi = max over unit a of  F(a) = -h_i(a) - h_j(-a)
//! ```
//!
//! the largest gap along any direction (separating-axis form). `grad F(a) =
//! x_j(-a) - x_i(a)` (support points), so at the maximum `x_j - x_i = phi a`:
//! the MOTT conditions. This module evaluates `F` with the barrier-method
//! support points of [`crate::barrier`] (not with the MOTT equations),
//! samples 98 directions (a Fibonacci sphere, the centre line and any
//! hints such as the polytope witness normal), and refines the 4 best by
//! Newton's method on the sphere with a line search on `F` (saddle-free
//! where `F` is not concave: each curvature taken with its magnitude),
//! until the gradient vanishes or `F` stops rising. Apart, `F` has
//! one local maximum on the sphere (it is concave and positively
//! homogeneous), so the result is certain; overlapping, the sampling
//! guards against the other local maxima.
//!
//! ```
//! use mott_geometry::{Pose, Sphere, reference::smooth_distance};
//! use nalgebra::Point3;
//! let s = Sphere::new(Point3::origin(), 1.0)?;
//! let d = smooth_distance(&s, &Pose::identity(), &s,
//!     &Pose::from_xyz_rpy(0.0, 3.0, 0.0, 0.0, 0.0, 0.0), &[])?;
//! assert!((d.phi - 1.0).abs() < 1e-9);
//! let o = smooth_distance(&s, &Pose::identity(), &s,
//!     &Pose::from_xyz_rpy(0.0, 1.5, 0.0, 0.0, 0.0, 0.0), &[])?;
//! assert!((o.phi + 0.5).abs() < 1e-9);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::barrier;
use crate::convex::SmoothConvex;
use crate::error::Result;
use crate::pose::Pose;
use nalgebra::{Matrix3, Point3, Vector3};

/// The reference signed distance and its witnesses (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceDistance {
    /// Signed distance.
    pub phi: f64,
    /// Unit direction from `i` toward `j`.
    pub normal: Vector3<f64>,
    /// Support point of `i` along `normal`.
    pub point_i: Point3<f64>,
    /// Support point of `j` along `-normal`.
    pub point_j: Point3<f64>,
}

/// Near the maximum (`|grad F|` below `STALL_GRADIENT` times the size), an
/// accepted step that raises `F` by less than `STALL`, relative to
/// `max(|F|, size)`, ends an ascent: the barrier support points are not
/// more accurate, and the gradient stalls above the tolerance (measured:
/// up to 100 steps of no progress per ascent at `|grad F| ~ 1e-10`).
const STALL: f64 = 1e-15;
/// See [`STALL`].
const STALL_GRADIENT: f64 = 1e-8;

/// The step `sum_k v_k (v_k . g) / max(|lambda_k|, floor)` over the
/// eigenpairs of the symmetric 2 x 2 `h`, with the floor a thousandth of
/// the largest magnitude: Newton's step where `h` is positive definite,
/// an ascent step where it is not.
fn saddle_free_step(
    h: &nalgebra::Matrix2<f64>,
    g: &nalgebra::Vector2<f64>,
) -> nalgebra::Vector2<f64> {
    let eig = h.symmetric_eigen();
    let floor = 1e-3 * eig.eigenvalues.amax().max(1e-300);
    let mut step = nalgebra::Vector2::zeros();
    for k in 0..2 {
        let v = eig.eigenvectors.column(k);
        step += v * (v.dot(g) / eig.eigenvalues[k].abs().max(floor));
    }
    step
}

/// `F(a)`, both support points and the summed support sensitivities.
type Probe = (f64, Vector3<f64>, Vector3<f64>, Matrix3<f64>);

struct Side<'a, B: ?Sized> {
    body: &'a B,
    pose: &'a Pose,
}

impl<B: SmoothConvex + ?Sized> Side<'_, B> {
    /// World support point, value and `d x / d n` (world).
    fn support(
        &self,
        n: &Vector3<f64>,
        warm: Option<Vector3<f64>>,
    ) -> Result<(Vector3<f64>, f64, Matrix3<f64>)> {
        let m = self.pose.inverse_transform_vector(n);
        let warm = warm.map(|w| self.pose.inverse_transform_point(&Point3::from(w)).coords);
        let (s, _) = barrier::support_from(self.body, &m, warm)?;
        let x = self.pose.transform_point(&Point3::from(s)).coords;
        // sensitivity of the support point: grad g(s) = lam m, g(s) = 0, so
        // H ds - m dlam = lam dm and grad g . ds = 0 (a bordered system,
        // well posed even where H is singular along a gauge's rays)
        let (_, dg, h) = self.body.evaluate(&s);
        let mn = m.norm().max(1e-300);
        let lam = dg.norm() / mn;
        let mut k = nalgebra::Matrix4::zeros();
        k.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
        for i in 0..3 {
            k[(i, 3)] = -m[i];
            k[(3, i)] = dg[i];
        }
        let mut dm = Matrix3::zeros();
        if let Some(ki) = k.try_inverse() {
            dm = ki.fixed_view::<3, 3>(0, 0) * lam;
        }
        let r = self.pose.rotation_matrix();
        Ok((x, n.dot(&x), r * dm * r.transpose()))
    }
}

fn fibonacci(k: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..k)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / k as f64;
            let r = (1.0 - z * z).sqrt();
            let th = golden * i as f64;
            Vector3::new(r * th.cos(), r * th.sin(), z)
        })
        .collect()
}

/// The signed distance between `body_i` at `pose_i` and `body_j` at
/// `pose_j` (bodies in their frames), by the support-function method
/// described in the module docs. `hints` are extra candidate directions
/// (from `i` toward `j`, need not be unit).
pub fn smooth_distance<A, B>(
    body_i: &A,
    pose_i: &Pose,
    body_j: &B,
    pose_j: &Pose,
    hints: &[Vector3<f64>],
) -> Result<ReferenceDistance>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let ci = pose_i.transform_point(&body_i.interior_point());
    let cj = pose_j.transform_point(&body_j.interior_point());
    let mut cands: Vec<Vector3<f64>> = fibonacci(96);
    if (cj - ci).norm() > 0.0 {
        cands.push((cj - ci).normalize());
    }
    cands.extend_from_slice(hints);
    ascend_from(body_i, pose_i, body_j, pose_j, &cands, 4)
}

/// The best of `top` local maximizations of `F` on the sphere, started
/// from the `top` best of `cands` (directions from `i` toward `j`).
pub fn ascend_from<A, B>(
    body_i: &A,
    pose_i: &Pose,
    body_j: &B,
    pose_j: &Pose,
    cands: &[Vector3<f64>],
    top: usize,
) -> Result<ReferenceDistance>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let si = Side {
        body: body_i,
        pose: pose_i,
    };
    let sj = Side {
        body: body_j,
        pose: pose_j,
    };
    let eval_w =
        |n: &Vector3<f64>, wi: Option<Vector3<f64>>, wj: Option<Vector3<f64>>| -> Result<Probe> {
            let (xi, hi, mi) = si.support(n, wi)?;
            let (xj, hj, mj) = sj.support(&(-n), wj)?;
            Ok((-hi - hj, xi, xj, mi + mj))
        };
    let eval = |n: &Vector3<f64>| eval_w(n, None, None);
    let cands: Vec<Vector3<f64>> = cands
        .iter()
        .filter(|h| h.norm() > 0.0 && h.iter().all(|v| v.is_finite()))
        .map(|h| h.normalize())
        .collect();
    if cands.is_empty() {
        return Err(crate::error::GeometryError::InvalidParameter {
            what: "no finite non-zero candidate direction".into(),
        });
    }
    let mut scored = Vec::with_capacity(cands.len());
    for n in cands {
        let f = eval(&n)?.0;
        scored.push((f, n));
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best: Option<ReferenceDistance> = None;
    let size = body_i.size() + body_j.size();
    for &(_, n0) in scored.iter().take(top.max(1)) {
        let mut n = n0;
        let (mut f, mut xi, mut xj, mut m) = eval(&n)?;
        for _ in 0..100 {
            let d = xj - xi; // gradient of F
            let gt = d - n * d.dot(&n);
            if gt.norm() <= 1e-13 * size.max(1e-300) {
                break;
            }
            // Riemannian Newton step in the tangent plane
            let p = Matrix3::identity() - n * n.transpose();
            let hr = p * (-m) * p - p * d.dot(&n);
            // solve in a tangent basis
            let e1 = if n.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let e1 = (e1 - n * e1.dot(&n)).normalize();
            let e2 = n.cross(&e1);
            let h2 = nalgebra::Matrix2::new(
                e1.dot(&(hr * e1)),
                e1.dot(&(hr * e2)),
                e2.dot(&(hr * e1)),
                e2.dot(&(hr * e2)),
            );
            let g2 = nalgebra::Vector2::new(e1.dot(&gt), e2.dot(&gt));
            let s2 = match (-h2).cholesky() {
                Some(ch) => ch.solve(&g2),
                // `F` is not concave here (overlapping bodies): the
                // saddle-free Newton step, every curvature taken with its
                // magnitude, ascends along the negative curvature too
                // (measured: 4 ascents took 120-250 gradient-like steps
                // without it, 25-40 with it).
                None => saddle_free_step(&(-h2), &g2),
            };
            let mut step = e1 * s2.x + e2 * s2.y;
            if step.norm() > 0.5 {
                step *= 0.5 / step.norm();
            }
            let mut s = 1.0;
            let mut moved = false;
            let mut stalled = false;
            for _ in 0..40 {
                let nn = (n + step * s).normalize();
                let r = eval_w(&nn, Some(xi), Some(xj))?;
                if r.0 >= f + 1e-4 * s * gt.dot(&step) {
                    stalled =
                        gt.norm() <= STALL_GRADIENT * size && r.0 - f <= STALL * f.abs().max(size);
                    n = nn;
                    (f, xi, xj, m) = r;
                    moved = true;
                    break;
                }
                s *= 0.5;
            }
            if !moved {
                // try a plain gradient step before giving up
                let mut s = 1.0 / size.max(1e-300);
                let mut ok = false;
                for _ in 0..40 {
                    let nn = (n + gt * s).normalize();
                    let r = eval_w(&nn, Some(xi), Some(xj))?;
                    if r.0 > f {
                        n = nn;
                        (f, xi, xj, m) = r;
                        ok = true;
                        break;
                    }
                    s *= 0.5;
                }
                if !ok {
                    break;
                }
            }
            if stalled {
                break;
            }
        }
        if best.is_none_or(|b| f > b.phi) {
            best = Some(ReferenceDistance {
                phi: f,
                normal: n,
                point_i: Point3::from(xi),
                point_j: Point3::from(xj),
            });
        }
    }
    Ok(best.expect("at least one candidate direction"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MottSolver, Polytope, SmoothPolytope, Smoothing};
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn saddle_free_step_is_newton_where_definite_and_ascends_where_not() {
        let g = Vector2::new(0.3, -0.7);
        let h = Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let newton = h.cholesky().unwrap().solve(&g);
        assert!((saddle_free_step(&h, &g) - newton).norm() < 1e-14);
        // Indefinite: the negative curvature is taken with its magnitude.
        let h = Matrix2::new(2.0, 0.0, 0.0, -0.5);
        let s = saddle_free_step(&h, &g);
        assert!((s - Vector2::new(0.15, -1.4)).norm() < 1e-14);
        assert!(s.dot(&g) > 0.0);
        // A zero curvature is floored, not divided by.
        let s = saddle_free_step(&Matrix2::new(1.0, 0.0, 0.0, 0.0), &g);
        assert!(s.iter().all(|v| v.is_finite()));
        assert!(s.dot(&g) > 0.0);
    }

    #[test]
    fn overlapping_boxes_agree_with_the_mott_solver() {
        // Deep overlaps, where F is not concave on the sphere.
        let a = Polytope::cuboid(Vector3::new(0.3, 0.1, 0.2)).unwrap();
        let b = Polytope::cuboid(Vector3::new(0.15, 0.15, 0.04)).unwrap();
        let (sa, sb) = (
            SmoothPolytope::new(&a, 3, Smoothing::OneSided).unwrap(),
            SmoothPolytope::new(&b, 3, Smoothing::OneSided).unwrap(),
        );
        let solver = MottSolver::default();
        let pa = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.1, -0.2, 0.3);
        for q in [
            [0.1, 0.05, 0.0, 0.4, 0.2, -0.3],
            [0.2, -0.1, 0.1, 1.2, 0.0, 0.7],
            [0.0, 0.0, 0.05, 0.0, 0.9, 0.0],
        ] {
            let pb = Pose::from_coordinates(&q);
            let r = smooth_distance(&sa, &pa, &sb, &pb, &[]).unwrap();
            let s = solver.solve(&sa, &pa, &sb, &pb, None).unwrap();
            assert!(r.phi < 0.0, "the boxes overlap at {q:?}");
            assert!(
                (s.phi - r.phi).abs() < 1e-8,
                "{q:?}: solver {} reference {}",
                s.phi,
                r.phi
            );
        }
    }
}
