//! The DCOL-style minimum-scaling query for two polytopes (the paper's
//! bi-level baseline) and its derivatives with respect to both poses.
//!
//! Body `k` scaled by `alpha` about its centre `c_k` (the polytope's
//! interior point in its body frame; the origin for a centred box) is
//! `{x : A_k R_k^T (x - p_k) <= alpha btilde_k}` with `p_k = R_k c_k + t_k`
//! and `btilde_k = b_k - A_k c_k > 0`. The smallest `alpha` at which the
//! two scaled bodies share a point is the LP
//!
//! ```text
//!     min alpha  over (x, alpha)  s.t.  A_k R_k^T (x - p_k) - alpha btilde_k <= 0,  k = i, j
//! ```
//!
//! and `phi = alpha - 1` (positive apart, negative overlapping). At a
//! non-degenerate vertex solution four constraints are active and
//! `(x, alpha)` solves their 4 x 4 linear system, a smooth function of the
//! poses near the current ones: differentiating it (exactly, with num-dual
//! second-order dual numbers) gives the gradient and Hessian of `phi` with
//! respect to the 12 pose coordinates `q = (q_i, q_j)`, each
//! `[x, y, z, roll, pitch, yaw]` with `R = Rz Ry Rx` (scenes.md).
//!
//! ```
//! use mott_geometry::{Polytope, Pose, min_scaling::min_scaling};
//! use nalgebra::Vector3;
//! let cube = Polytope::cuboid(Vector3::new(0.5, 0.5, 0.5))?;
//! let q_i = [0.0; 6];
//! let q_j = [3.0, 0.0, 0.0, 0.0, 0.0, 0.0];
//! let r = min_scaling(&cube, &q_i, &cube, &q_j)?;
//! assert!((r.alpha - 3.0).abs() < 1e-9); // each cube grows to half-width 1.5
//! assert!((r.gradient[6] - 1.0).abs() < 1e-6); // d phi / d x_j
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::error::{GeometryError, Result};
use crate::lp::solve_lp;
use crate::polytope::Polytope;
use crate::pose::{Pose, rpy_rotation};
use nalgebra::{Matrix3, Matrix4, RealField, SMatrix, SVector, Vector3, Vector4};

/// The result of the minimum-scaling query.
#[derive(Debug, Clone, PartialEq)]
pub struct MinScaling {
    /// The smallest common scaling.
    pub alpha: f64,
    /// `phi = alpha - 1`.
    pub phi: f64,
    /// The common point at the scaling (world).
    pub point: Vector3<f64>,
    /// The four active constraints: `(body, facet)` with body 0 = `i`, 1 = `j`.
    pub active: [(usize, usize); 4],
    /// `d phi / d q`, `q = (x_i, y_i, z_i, roll_i, pitch_i, yaw_i, x_j, ..., yaw_j)`.
    pub gradient: SVector<f64, 12>,
    /// `d^2 phi / d q^2` (when asked for: it costs about 20 times the gradient).
    pub hessian: Option<SMatrix<f64, 12, 12>>,
}

/// One constraint row `a_w . x - alpha bt <= a_w . p` in terms of pose coordinates.
fn row<T: RealField + Copy + From<f64>>(poly: &Polytope, k: usize, q: &[T]) -> (Vector3<T>, T, T) {
    let r = rpy_rotation(q[3], q[4], q[5]);
    let a = poly.normals()[k];
    let c = poly.interior_point().coords;
    let bt = poly.offsets()[k] - a.dot(&c);
    let aw: Vector3<T> = r * a.map(|v| T::from(v));
    let p: Vector3<T> = r * c.map(|v| T::from(v)) + Vector3::new(q[0], q[1], q[2]);
    (aw, T::from(bt), aw.dot(&p))
}

/// `alpha` from the active set, generic over the scalar (for num-dual).
fn alpha_active<T: RealField + Copy + From<f64>>(
    pi: &Polytope,
    pj: &Polytope,
    active: &[(usize, usize); 4],
    q: &SVector<T, 12>,
) -> T {
    let qi: Vec<T> = (0..6).map(|k| q[k]).collect();
    let qj: Vec<T> = (6..12).map(|k| q[k]).collect();
    let mut m = Matrix4::<T>::zeros();
    let mut rhs = Vector4::<T>::zeros();
    for (r, &(body, k)) in active.iter().enumerate() {
        let (aw, bt, ap) = if body == 0 {
            row(pi, k, &qi)
        } else {
            row(pj, k, &qj)
        };
        for c in 0..3 {
            m[(r, c)] = aw[c];
        }
        m[(r, 3)] = -bt;
        rhs[r] = ap;
    }
    match m.lu().solve(&rhs) {
        Some(s) => s[3],
        None => T::from(f64::NAN),
    }
}

/// The minimum-scaling query for `poly_i` at pose coordinates `q_i` and
/// `poly_j` at `q_j`, with its gradient and Hessian. The LP is solved by
/// the dedicated simplex method ([`crate::small_lp`]), else by clarabel.
///
/// Errors: [`GeometryError::Lp`] if the LP fails, [`GeometryError::NoConvergence`]
/// if the solution is degenerate (fewer than 4 independent active constraints).
pub fn min_scaling(
    poly_i: &Polytope,
    q_i: &[f64; 6],
    poly_j: &Polytope,
    q_j: &[f64; 6],
) -> Result<MinScaling> {
    min_scaling_with(poly_i, q_i, poly_j, q_j, true)
}

/// [`min_scaling`], with the Hessian only if `with_hessian`.
pub fn min_scaling_with(
    poly_i: &Polytope,
    q_i: &[f64; 6],
    poly_j: &Polytope,
    q_j: &[f64; 6],
    with_hessian: bool,
) -> Result<MinScaling> {
    let (pose_i, pose_j) = (Pose::from_coordinates(q_i), Pose::from_coordinates(q_j));
    let (g, h, who) = lp_rows(poly_i, &pose_i, poly_j, &pose_j);
    let small = crate::small_lp::solve_small_lp(&Vector4::new(0.0, 0.0, 0.0, 1.0), &g, &h);
    let (alpha, point) = match &small {
        Some(s) => (s.z[3], Vector3::new(s.z[0], s.z[1], s.z[2])),
        None => min_scaling_clarabel(poly_i, &pose_i, poly_j, &pose_j)?,
    };
    let mut q = SVector::<f64, 12>::zeros();
    for k in 0..6 {
        q[k] = q_i[k];
        q[6 + k] = q_j[k];
    }
    // active set: the four rows with the smallest slack, independent
    let mut slacks: Vec<(f64, (usize, usize))> = Vec::new();
    for (body, poly, qq) in [(0usize, poly_i, &q_i[..]), (1, poly_j, &q_j[..])] {
        for k in 0..poly.num_facets() {
            let (aw, bt, ap) = row::<f64>(poly, k, qq);
            let s = (ap + alpha * bt - aw.dot(&point)) / bt.max(1e-300);
            slacks.push((s, (body, k)));
        }
    }
    slacks.sort_by(|a, b| a.0.total_cmp(&b.0));
    if small.is_some() {
        slacks.clear(); // the simplex basis is the active set
    }
    let mut active = Vec::with_capacity(4);
    let mut rows: Vec<Vector4<f64>> = Vec::new();
    for &(s, (body, k)) in &slacks {
        if s > 1e-6 {
            break;
        }
        let (aw, bt, _) = if body == 0 {
            row::<f64>(poly_i, k, q_i)
        } else {
            row::<f64>(poly_j, k, q_j)
        };
        let v = Vector4::new(aw.x, aw.y, aw.z, -bt);
        let mut m = SMatrix::<f64, 4, 4>::zeros();
        for (r, w) in rows.iter().chain(std::iter::once(&v)).enumerate() {
            m.set_row(r, &w.transpose());
        }
        let rank = m
            .svd(false, false)
            .singular_values
            .iter()
            .filter(|&&x| x > 1e-9)
            .count();
        if rank == rows.len() + 1 {
            rows.push(v);
            active.push((body, k));
            if active.len() == 4 {
                break;
            }
        }
    }
    if let Some(s) = &small {
        active = s.active.iter().map(|&r| who[r]).collect();
    }
    let _ = &g;
    if active.len() < 4 {
        return Err(GeometryError::NoConvergence {
            solver: "minimum scaling derivative",
            reason: format!(
                "degenerate LP solution: only {} independent active constraints",
                active.len()
            ),
        });
    }
    let active = [active[0], active[1], active[2], active[3]];
    let (grad, hess) = if with_hessian {
        let (_, g, h) = num_dual::hessian(|qq| alpha_active(poly_i, poly_j, &active, &qq), &q);
        (g, Some(h))
    } else {
        let (_, g) = num_dual::gradient(|qq| alpha_active(poly_i, poly_j, &active, &qq), &q);
        (g, None)
    };
    Ok(MinScaling {
        alpha,
        phi: alpha - 1.0,
        point,
        active,
        gradient: grad,
        hessian: hess,
    })
}

/// Rows, right-hand sides and (body, facet) of each row.
type LpRows = (Vec<Vector4<f64>>, Vec<f64>, Vec<(usize, usize)>);

/// The LP rows `g_k . (x, alpha) <= h_k` of both bodies and which body
/// and facet each row is.
fn lp_rows(poly_i: &Polytope, pose_i: &Pose, poly_j: &Polytope, pose_j: &Pose) -> LpRows {
    let mut g = Vec::with_capacity(poly_i.num_facets() + poly_j.num_facets());
    let mut h = Vec::with_capacity(g.capacity());
    let mut who = Vec::with_capacity(g.capacity());
    for (body, (poly, pose)) in [(poly_i, pose_i), (poly_j, pose_j)].into_iter().enumerate() {
        let r: &Matrix3<f64> = pose.rotation_matrix();
        let c = poly.interior_point().coords;
        let p = r * c + pose.translation;
        for (k, (a, b)) in poly.normals().iter().zip(poly.offsets()).enumerate() {
            let aw = r * a;
            let bt = b - a.dot(&c);
            g.push(Vector4::new(aw.x, aw.y, aw.z, -bt));
            h.push(aw.dot(&p));
            who.push((body, k));
        }
    }
    (g, h, who)
}

/// Only the LP: `(alpha, common point)`, poses given as [`Pose`]s. Solved
/// by the dedicated simplex method of [`crate::small_lp`] (certified),
/// else by clarabel.
pub fn min_scaling_lp(
    poly_i: &Polytope,
    pose_i: &Pose,
    poly_j: &Polytope,
    pose_j: &Pose,
) -> Result<(f64, Vector3<f64>)> {
    let (g, h, _) = lp_rows(poly_i, pose_i, poly_j, pose_j);
    if let Some(s) = crate::small_lp::solve_small_lp(&Vector4::new(0.0, 0.0, 0.0, 1.0), &g, &h) {
        return Ok((s.z[3], Vector3::new(s.z[0], s.z[1], s.z[2])));
    }
    min_scaling_clarabel(poly_i, pose_i, poly_j, pose_j)
}

/// The LP by clarabel (the reference for [`min_scaling_lp`]).
pub fn min_scaling_clarabel(
    poly_i: &Polytope,
    pose_i: &Pose,
    poly_j: &Polytope,
    pose_j: &Pose,
) -> Result<(f64, Vector3<f64>)> {
    let (g, h, _) = lp_rows(poly_i, pose_i, poly_j, pose_j);
    let g: Vec<Vec<f64>> = g.iter().map(|v| v.iter().copied().collect()).collect();
    let lp = solve_lp(&[0.0, 0.0, 0.0, 1.0], &g, &h, &[], &[], "minimum scaling")?;
    Ok((lp.x[3], Vector3::new(lp.x[0], lp.x[1], lp.x[2])))
}
