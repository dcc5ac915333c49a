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
//! poses near the current ones: differentiating it (exactly, in closed form
//! by the implicit function theorem; checked against num-dual on
//! [`alpha_active`]) gives the gradient and Hessian of `phi` with respect
//! to the 12 pose coordinates `q = (q_i, q_j)`, each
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
    /// `d^2 phi / d q^2` (when asked for).
    pub hessian: Option<SMatrix<f64, 12, 12>>,
}

/// One constraint row `a_w . x - alpha bt <= a_w . p` in terms of pose coordinates.
pub(crate) fn row<T: RealField + Copy + From<f64>>(
    poly: &Polytope,
    k: usize,
    q: &[T],
) -> (Vector3<T>, T, T) {
    let r = rpy_rotation(q[3], q[4], q[5]);
    let a = poly.normals()[k];
    let c = poly.interior_point().coords;
    let bt = poly.offsets()[k] - a.dot(&c);
    let aw: Vector3<T> = r * a.map(|v| T::from(v));
    let p: Vector3<T> = r * c.map(|v| T::from(v)) + Vector3::new(q[0], q[1], q[2]);
    (aw, T::from(bt), aw.dot(&p))
}

/// `alpha` from an active set (`(body, facet)` of four rows) at pose
/// coordinates `q`, generic over the scalar: the function whose derivatives
/// [`min_scaling`] returns (differentiate it with num-dual to check, or to
/// embed it in other generic code).
pub fn alpha_active<T: RealField + Copy + From<f64>>(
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
    for (k, v) in q_i.iter().chain(q_j.iter()).enumerate() {
        crate::error::check_finite(|| format!("minimum scaling: pose coordinate {k}"), *v)?;
    }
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
    let (grad, hess) =
        implicit_derivatives(poly_i, poly_j, &active, &q, with_hessian).ok_or_else(|| {
            GeometryError::NoConvergence {
                solver: "minimum scaling derivative",
                reason: "singular active set".into(),
            }
        })?;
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
    if !pose_i.is_finite() || !pose_j.is_finite() {
        return Err(GeometryError::NonFinite {
            what: "minimum scaling: a pose".into(),
            value: f64::NAN,
        });
    }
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

/// `d alpha / d q` (and the Hessian) of the active-set solution by the
/// implicit function theorem, in closed form: with `f_r(z, q) =
/// a_w . (x - t) - alpha bt - a . c` for the four active rows (`a_w = R a`),
/// `M z_q = -F_q` and `M z_qq = -(F_qq + z_q^T G + G^T z_q)` row by row
/// (`G = d M / d q`; `f` is linear in `z`). The same as differentiating
/// [`alpha_active`] with dual numbers (tested), 20 times faster.
fn implicit_derivatives(
    poly_i: &Polytope,
    poly_j: &Polytope,
    active: &[(usize, usize); 4],
    q: &SVector<f64, 12>,
    with_hessian: bool,
) -> Option<(SVector<f64, 12>, Option<SMatrix<f64, 12, 12>>)> {
    let derivs = [
        rot_derivatives(q[3], q[4], q[5]),
        rot_derivatives(q[9], q[10], q[11]),
    ];
    let rots = [
        rpy_rotation(q[3], q[4], q[5]),
        rpy_rotation(q[9], q[10], q[11]),
    ];
    let trans = [
        Vector3::new(q[0], q[1], q[2]),
        Vector3::new(q[6], q[7], q[8]),
    ];
    let mut m = Matrix4::zeros();
    let mut rhs = Vector4::zeros();
    let mut normals = [Vector3::zeros(); 4];
    for (r, &(b, k)) in active.iter().enumerate() {
        let poly = if b == 0 { poly_i } else { poly_j };
        let a = poly.normals()[k];
        let c = poly.interior_point().coords;
        let bt = poly.offsets()[k] - a.dot(&c);
        let aw = rots[b] * a;
        for col in 0..3 {
            m[(r, col)] = aw[col];
        }
        m[(r, 3)] = -bt;
        rhs[r] = aw.dot(&trans[b]) + a.dot(&c);
        normals[r] = a;
    }
    let minv = m.try_inverse()?;
    let z = minv * rhs;
    let x = z.xyz();
    // F_q (4 x 12)
    let mut fq = SMatrix::<f64, 4, 12>::zeros();
    for (r, &(b, _)) in active.iter().enumerate() {
        let o = 6 * b;
        let aw = rots[b] * normals[r];
        let d = x - trans[b];
        for n in 0..3 {
            fq[(r, o + n)] = -aw[n];
            fq[(r, o + 3 + n)] = (derivs[b].0[n] * normals[r]).dot(&d);
        }
    }
    let zq = -minv * fq;
    let grad: SVector<f64, 12> = zq.row(3).transpose();
    if !with_hessian {
        return Some((grad, None));
    }
    let mut hess = SMatrix::<f64, 12, 12>::zeros();
    for (r, &(b, _)) in active.iter().enumerate() {
        let w = minv[(3, r)];
        if w == 0.0 {
            continue;
        }
        let o = 6 * b;
        let a = normals[r];
        let d = x - trans[b];
        let mut t = SMatrix::<f64, 12, 12>::zeros();
        // F_qq: theta-theta and theta-t blocks of body b
        for mm in 0..3 {
            let dam = derivs[b].0[mm] * a;
            for nn in 0..3 {
                t[(o + 3 + mm, o + 3 + nn)] = (derivs[b].1[mm][nn] * a).dot(&d);
                t[(o + 3 + mm, o + nn)] = -dam[nn];
                t[(o + nn, o + 3 + mm)] = -dam[nn];
            }
        }
        // z_q^T G + G^T z_q, G column o+3+m = (d a_w / d theta_m, 0)
        for mm in 0..3 {
            let dam = derivs[b].0[mm] * a;
            for col in 0..12 {
                let v = dam.x * zq[(0, col)] + dam.y * zq[(1, col)] + dam.z * zq[(2, col)];
                t[(o + 3 + mm, col)] += v;
                t[(col, o + 3 + mm)] += v;
            }
        }
        hess -= t * w;
    }
    Some((grad, Some(hess)))
}

/// First and second derivatives of `Rz(yaw) Ry(pitch) Rx(roll)` with
/// respect to `(roll, pitch, yaw)`.
fn rot_derivatives(roll: f64, pitch: f64, yaw: f64) -> ([Matrix3<f64>; 3], [[Matrix3<f64>; 3]; 3]) {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    let drx = Matrix3::new(0.0, 0.0, 0.0, 0.0, -sr, -cr, 0.0, cr, -sr);
    let dry = Matrix3::new(-sp, 0.0, cp, 0.0, 0.0, 0.0, -cp, 0.0, -sp);
    let drz = Matrix3::new(-sy, -cy, 0.0, cy, -sy, 0.0, 0.0, 0.0, 0.0);
    let ddrx = Matrix3::new(0.0, 0.0, 0.0, 0.0, -cr, sr, 0.0, -sr, -cr);
    let ddry = Matrix3::new(-cp, 0.0, -sp, 0.0, 0.0, 0.0, sp, 0.0, -cp);
    let ddrz = Matrix3::new(-cy, sy, 0.0, -sy, -cy, 0.0, 0.0, 0.0, 0.0);
    let d = [rz * ry * drx, rz * dry * rx, drz * ry * rx];
    let dd = [
        [rz * ry * ddrx, rz * dry * drx, drz * ry * drx],
        [rz * dry * drx, rz * ddry * rx, drz * dry * rx],
        [drz * ry * drx, drz * dry * rx, ddrz * ry * rx],
    ];
    (d, dd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_derivatives_match_dual_numbers() {
        let pi = Polytope::cuboid_at(
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(0.2, 0.1, 0.15),
        )
        .unwrap();
        let pj = Polytope::cuboid(Vector3::new(0.1, 0.3, 0.2)).unwrap();
        let qi = [0.1, -0.2, 0.05, 0.3, -0.5, 1.1];
        let qj = [0.7, 0.3, -0.2, -0.8, 0.4, 0.2];
        let r = min_scaling(&pi, &qi, &pj, &qj).unwrap();
        let mut q = SVector::<f64, 12>::zeros();
        for k in 0..6 {
            q[k] = qi[k];
            q[6 + k] = qj[k];
        }
        let (a, g, h) = num_dual::hessian(|qq| alpha_active(&pi, &pj, &r.active, &qq), &q);
        assert!((a - r.alpha).abs() < 1e-10);
        assert!(
            (g - r.gradient).norm() < 1e-10 * (1.0 + g.norm()),
            "{g} vs {}",
            r.gradient
        );
        let hc = r.hessian.unwrap();
        assert!((h - hc).norm() < 1e-9 * (1.0 + h.norm()), "{h} vs {hc}");
    }
}
