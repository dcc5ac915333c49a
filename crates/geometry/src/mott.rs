//! The MOTT conditions of a pair, for fixed poses, with analytic derivatives.
//!
//! Bodies `i`, `j` are `{u : g(u) <= 0}` in their frames, posed by
//! `x = R u + t`. At the Minimum-Offset-To-Touch solution (paper, Lemma 2)
//! the touching points `x_i`, `x_j`, the unit direction `a` (from `i`
//! toward `j`) and the signed offset `phi` satisfy
//!
//! **Literal form** (paper eqs. c1_boundary..c1_offset, as in the
//! trajectory program): unknowns `w = (x_i, x_j, a, phi)` (10, world frame)
//!
//! ```text
//!   g_i(x_i) = 0, g_j(x_j) = 0,  a = n_i(x_i),  a = -n_j(x_j),  x_j - x_i = phi a
//! ```
//!
//! with unit normals `n = grad g / |grad g|`: 11 equations. `|a| = 1` is
//! imposed twice, so the Jacobian has rank 10 at every solution (LICQ
//! fails): [`literal_residual`], [`literal_residual_jacobian`].
//!
//! **Full-rank form**: unknowns `z = (u_i, u_j, a, phi, l_i, l_j)` (12;
//! contact points in body frames, `a` in the world)
//!
//! ```text
//!   R_i grad g_i(u_i) - l_i a = 0          (3)
//!   R_j grad g_j(u_j) + l_j a = 0          (3)
//!   (|a|^2 - 1) / 2 = 0                    (1)
//!   x_j(u_j) - x_i(u_i) - phi a = 0        (3)
//!   g_i(u_i) = 0,  g_j(u_j) = 0            (2)
//! ```
//!
//! square and non-singular at a solution of strictly convex bodies; the
//! multipliers `l_i, l_j > 0` fix the sign of `a` ([`full_residual`],
//! [`full_jacobian`]). The spurious maximum-offset solution (paper,
//! "Non-uniqueness") satisfies both forms; the uniqueness condition
//! `(c_j - c_i) . R_i grad g_i(u_i) >= 0` ([`uniqueness`]), with `c` the
//! bodies' interior points, excludes it.
//!
//! ```
//! use mott_geometry::{Pose, Sphere, mott};
//! use nalgebra::{Point3, Vector3};
//! let s = Sphere::new(Point3::origin(), 1.0)?;
//! let (pi, pj) = (Pose::identity(), Pose::from_xyz_rpy(3.0, 0.0, 0.0, 0.0, 0.0, 0.0));
//! // the exact solution: u_i = (1,0,0), u_j = (-1,0,0), a = x, phi = 1, l = 1
//! let z = mott::FullUnknowns {
//!     u_i: Vector3::x(), u_j: -Vector3::x(), a: Vector3::x(), phi: 1.0, l_i: 1.0, l_j: 1.0,
//! };
//! let r = mott::full_residual(&s, &pi, &s, &pj, &z);
//! assert!(r.norm() < 1e-14);
//! assert!(mott::full_jacobian(&s, &pi, &s, &pj, &z).determinant().abs() > 1e-6);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::convex::SmoothConvex;
use crate::pose::Pose;
use nalgebra::{Matrix3, Point3, SMatrix, SVector, Vector3};

/// The 12 unknowns of the full-rank form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullUnknowns {
    /// Contact point of `i` in its body frame.
    pub u_i: Vector3<f64>,
    /// Contact point of `j` in its body frame.
    pub u_j: Vector3<f64>,
    /// Unit direction from `i` toward `j` (world).
    pub a: Vector3<f64>,
    /// Signed offset.
    pub phi: f64,
    /// Multiplier: `R_i grad g_i = l_i a`.
    pub l_i: f64,
    /// Multiplier: `R_j grad g_j = -l_j a`.
    pub l_j: f64,
}

impl FullUnknowns {
    /// As a 12-vector `(u_i, u_j, a, phi, l_i, l_j)`.
    pub fn to_vector(&self) -> SVector<f64, 12> {
        let mut v = SVector::<f64, 12>::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&self.u_i);
        v.fixed_rows_mut::<3>(3).copy_from(&self.u_j);
        v.fixed_rows_mut::<3>(6).copy_from(&self.a);
        v[9] = self.phi;
        v[10] = self.l_i;
        v[11] = self.l_j;
        v
    }

    /// From a 12-vector `(u_i, u_j, a, phi, l_i, l_j)`.
    pub fn from_vector(v: &SVector<f64, 12>) -> Self {
        FullUnknowns {
            u_i: v.fixed_rows::<3>(0).into(),
            u_j: v.fixed_rows::<3>(3).into(),
            a: v.fixed_rows::<3>(6).into(),
            phi: v[9],
            l_i: v[10],
            l_j: v[11],
        }
    }
}

/// The full-rank residual (12).
pub fn full_residual<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    z: &FullUnknowns,
) -> SVector<f64, 12>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let (gi, dgi, _) = bi.evaluate(&z.u_i);
    let (gj, dgj, _) = bj.evaluate(&z.u_j);
    residual_from(pi, pj, z, gi, &dgi, gj, &dgj)
}

fn residual_from(
    pi: &Pose,
    pj: &Pose,
    z: &FullUnknowns,
    gi: f64,
    dgi: &Vector3<f64>,
    gj: f64,
    dgj: &Vector3<f64>,
) -> SVector<f64, 12> {
    let mut r = SVector::<f64, 12>::zeros();
    let r1 = pi.transform_vector(dgi) - z.a * z.l_i;
    let r2 = pj.transform_vector(dgj) + z.a * z.l_j;
    let xi = pi.transform_point(&Point3::from(z.u_i));
    let xj = pj.transform_point(&Point3::from(z.u_j));
    let r4 = xj - xi - z.a * z.phi;
    r.fixed_rows_mut::<3>(0).copy_from(&r1);
    r.fixed_rows_mut::<3>(3).copy_from(&r2);
    r[6] = 0.5 * (z.a.norm_squared() - 1.0);
    r.fixed_rows_mut::<3>(7).copy_from(&r4);
    r[10] = gi;
    r[11] = gj;
    r
}

/// Residual and Jacobian of the full-rank form in one pass (the fast path).
pub fn full_residual_jacobian<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    z: &FullUnknowns,
) -> (SVector<f64, 12>, SMatrix<f64, 12, 12>)
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let (gi, dgi, hi) = bi.evaluate(&z.u_i);
    let (gj, dgj, hj) = bj.evaluate(&z.u_j);
    let r = residual_from(pi, pj, z, gi, &dgi, gj, &dgj);
    let ri = pi.rotation_matrix();
    let rj = pj.rotation_matrix();
    let mut jac = SMatrix::<f64, 12, 12>::zeros();
    let id = Matrix3::<f64>::identity();
    // r1 = R_i grad g_i(u_i) - l_i a
    jac.fixed_view_mut::<3, 3>(0, 0).copy_from(&(ri * hi));
    jac.fixed_view_mut::<3, 3>(0, 6).copy_from(&(-id * z.l_i));
    jac.fixed_view_mut::<3, 1>(0, 10).copy_from(&(-z.a));
    // r2 = R_j grad g_j(u_j) + l_j a
    jac.fixed_view_mut::<3, 3>(3, 3).copy_from(&(rj * hj));
    jac.fixed_view_mut::<3, 3>(3, 6).copy_from(&(id * z.l_j));
    jac.fixed_view_mut::<3, 1>(3, 11).copy_from(&z.a);
    // r3 = (|a|^2 - 1)/2
    jac.fixed_view_mut::<1, 3>(6, 6).copy_from(&z.a.transpose());
    // r4 = x_j - x_i - phi a
    jac.fixed_view_mut::<3, 3>(7, 0).copy_from(&(-ri));
    jac.fixed_view_mut::<3, 3>(7, 3).copy_from(rj);
    jac.fixed_view_mut::<3, 3>(7, 6).copy_from(&(-id * z.phi));
    jac.fixed_view_mut::<3, 1>(7, 9).copy_from(&(-z.a));
    // r5, r6
    jac.fixed_view_mut::<1, 3>(10, 0)
        .copy_from(&dgi.transpose());
    jac.fixed_view_mut::<1, 3>(11, 3)
        .copy_from(&dgj.transpose());
    (r, jac)
}

/// The Jacobian of [`full_residual`] (12 x 12, columns `u_i, u_j, a, phi, l_i, l_j`).
pub fn full_jacobian<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    z: &FullUnknowns,
) -> SMatrix<f64, 12, 12>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    full_residual_jacobian(bi, pi, bj, pj, z).1
}

/// The 10 unknowns of the literal form (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiteralUnknowns {
    /// Touching point of `i` (world).
    pub x_i: Vector3<f64>,
    /// Touching point of `j` (world).
    pub x_j: Vector3<f64>,
    /// Unit direction.
    pub a: Vector3<f64>,
    /// Signed offset.
    pub phi: f64,
}

/// World-frame `g`, unit normal and the normal's Jacobian at a world point.
fn world_normal<A: SmoothConvex + ?Sized>(
    b: &A,
    p: &Pose,
    x: &Vector3<f64>,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let u = p.inverse_transform_point(&Point3::from(*x)).coords;
    let (g, dg, h) = b.evaluate(&u);
    let r = p.rotation_matrix();
    let gw = r * dg;
    let hw = r * h * r.transpose();
    let nrm = gw.norm().max(1e-300);
    let n = gw / nrm;
    let dn = (Matrix3::identity() - n * n.transpose()) * hw / nrm;
    (g, n, dn)
}

/// The literal residual (11): `g_i, g_j, a - n_i, a + n_j, x_j - x_i - phi a`.
pub fn literal_residual<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    w: &LiteralUnknowns,
) -> SVector<f64, 11>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    literal_residual_jacobian(bi, pi, bj, pj, w).0
}

/// The literal residual and its 11 x 10 Jacobian (columns `x_i, x_j, a, phi`).
pub fn literal_residual_jacobian<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    w: &LiteralUnknowns,
) -> (SVector<f64, 11>, SMatrix<f64, 11, 10>)
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let (gi, ni, dni) = world_normal(bi, pi, &w.x_i);
    let (gj, nj, dnj) = world_normal(bj, pj, &w.x_j);
    let ui = pi.inverse_transform_point(&Point3::from(w.x_i)).coords;
    let uj = pj.inverse_transform_point(&Point3::from(w.x_j)).coords;
    let dgi = pi.transform_vector(&bi.gradient(&ui));
    let dgj = pj.transform_vector(&bj.gradient(&uj));
    let mut r = SVector::<f64, 11>::zeros();
    r[0] = gi;
    r[1] = gj;
    r.fixed_rows_mut::<3>(2).copy_from(&(w.a - ni));
    r.fixed_rows_mut::<3>(5).copy_from(&(w.a + nj));
    r.fixed_rows_mut::<3>(8)
        .copy_from(&(w.x_j - w.x_i - w.a * w.phi));
    let mut jac = SMatrix::<f64, 11, 10>::zeros();
    let id = Matrix3::<f64>::identity();
    jac.fixed_view_mut::<1, 3>(0, 0).copy_from(&dgi.transpose());
    jac.fixed_view_mut::<1, 3>(1, 3).copy_from(&dgj.transpose());
    jac.fixed_view_mut::<3, 3>(2, 0).copy_from(&(-dni));
    jac.fixed_view_mut::<3, 3>(2, 6).copy_from(&id);
    jac.fixed_view_mut::<3, 3>(5, 3).copy_from(&dnj);
    jac.fixed_view_mut::<3, 3>(5, 6).copy_from(&id);
    jac.fixed_view_mut::<3, 3>(8, 0).copy_from(&(-id));
    jac.fixed_view_mut::<3, 3>(8, 3).copy_from(&id);
    jac.fixed_view_mut::<3, 3>(8, 6).copy_from(&(-id * w.phi));
    jac.fixed_view_mut::<3, 1>(8, 9).copy_from(&(-w.a));
    (r, jac)
}

/// The uniqueness condition's value `(c_j - c_i) . R_i grad g_i(u_i)`
/// (must be `>= 0`; `c` the bodies' interior points in the world).
pub fn uniqueness<A, B>(bi: &A, pi: &Pose, bj: &B, pj: &Pose, u_i: &Vector3<f64>) -> f64
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let ci = pi.transform_point(&bi.interior_point());
    let cj = pj.transform_point(&bj.interior_point());
    (cj - ci).dot(&pi.transform_vector(&bi.gradient(u_i)))
}
