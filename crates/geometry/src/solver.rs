//! The dedicated MOTT pair solver: damped Newton on the full-rank system.
//!
//! Method ([`MottSolver::query`], [`MottSolver::solve`]):
//!
//! 1. Start: a previous solution (warm start: its 12 unknowns); else the
//!    exact polytope witness points of GJK/EPA ([`crate::polytope_distance`])
//!    pulled onto the smoothed surfaces by monotone Newton along the ray
//!    from the interior point, `a` the witness normal, `l = |grad g|`,
//!    `phi = a . (x_j - x_i)` (for two [`SmoothPolytope`]s); then, if
//!    needed, the support points along the witness normal and along the
//!    centre line.
//! 2. Newton on the 12 full-rank equations of [`crate::mott`] with a
//!    backtracking line search on `|r|^2` (the Jacobian is square and
//!    non-singular at a solution), until `|r| <= tol * size`.
//! 3. Acceptance: `l_i, l_j > 0` and a local maximum of the
//!    separating-axis function `F(a) = -h_i(a) - h_j(-a)` (its tangent
//!    Hessian `-(K_i^-1 + K_j^-1) - phi I` negative definite, `K` the
//!    surface curvatures: always so when apart), which excludes the
//!    spurious maximum-offset solution; with [`MottOptions::uniqueness`]
//!    also the paper's uniqueness condition. A saddle of `F` (overlapping
//!    pairs only) is left along its ascent direction.
//! 4. Otherwise the slow but certain [`crate::reference::smooth_distance`]
//!    answers, polished by Newton ([`MottSolution::fallback`]; never needed
//!    on the static scene).
//!
//! Apart, the answer is the distance (unique). Overlapping, it is the
//! local maximum of `F` the start leads to: the global one (minus the
//! penetration depth) from the GJK/EPA start on every static pair, while a
//! warm start follows its own branch (continuity, for optimizers).
//!
//! ```
//! use mott_geometry::{MottSolver, Polytope, Pose, SmoothPolytope, Smoothing};
//! use nalgebra::Vector3;
//! let cube = SmoothPolytope::new(&Polytope::cuboid(Vector3::new(0.5, 0.5, 0.5))?, 3, Smoothing::OneSided)?;
//! let (pi, pj) = (Pose::identity(), Pose::from_xyz_rpy(1.5, 0.2, 0.0, 0.0, 0.0, 0.3));
//! let solver = MottSolver::default();
//! let sol = solver.query(&cube, &pi, &cube, &pj)?;
//! assert!(sol.phi > 0.0 && sol.phi < 0.5 + 1e-9);
//! // warm start from the previous solution
//! let again = solver.solve(&cube, &pi, &cube, &pj, Some(&sol))?;
//! assert!((again.phi - sol.phi).abs() < 1e-12 && again.iterations <= 1);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::barrier;
use crate::convex::SmoothConvex;
use crate::dense::lu_solve;
use crate::distance::polytope_distance;
use crate::error::{GeometryError, Result};
use crate::mott::{FullUnknowns, full_residual, full_residual_jacobian, uniqueness};
use crate::pose::Pose;
use crate::reference::smooth_distance;
use crate::smooth::SmoothPolytope;
use nalgebra::{Point3, SMatrix, Vector3};

/// Options of the dedicated solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MottOptions {
    /// Residual tolerance (relative to the bodies' size).
    pub tol: f64,
    /// Newton iterations at most.
    pub max_iterations: usize,
    /// Also require the paper's uniqueness condition.
    pub uniqueness: bool,
    /// Fall back to the reference method when Newton fails (else error).
    pub fallback: bool,
}

impl Default for MottOptions {
    fn default() -> Self {
        MottOptions {
            tol: 1e-12,
            max_iterations: 60,
            uniqueness: false,
            fallback: true,
        }
    }
}

/// A MOTT solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MottSolution {
    /// The signed offset `phi`.
    pub phi: f64,
    /// Unit direction `a` from `i` toward `j` (world).
    pub normal: Vector3<f64>,
    /// Touching point of `i` (world).
    pub point_i: Point3<f64>,
    /// Touching point of `j` (world).
    pub point_j: Point3<f64>,
    /// All 12 unknowns of the full-rank form.
    pub unknowns: FullUnknowns,
    /// Newton iterations.
    pub iterations: usize,
    /// Final residual norm.
    pub residual: f64,
    /// Whether the reference method answered instead of Newton.
    pub fallback: bool,
}

/// The dedicated MOTT solver.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MottSolver {
    /// Options.
    pub options: MottOptions,
}

impl MottSolver {
    /// A solver with the given options.
    pub fn new(options: MottOptions) -> Self {
        MottSolver { options }
    }

    /// The MOTT query for two smoothed polytopes, initialized from the exact
    /// polytope witness normal (GJK/EPA).
    pub fn query(
        &self,
        si: &SmoothPolytope,
        pi: &Pose,
        sj: &SmoothPolytope,
        pj: &Pose,
    ) -> Result<MottSolution> {
        let d = polytope_distance(si.polytope(), pi, sj.polytope(), pj)?;
        // cheapest start: the polytope witness points pulled onto the smoothed surfaces
        let ui =
            barrier::surface_toward_steps(si, &pi.inverse_transform_point(&d.point_i).coords, 3);
        let uj =
            barrier::surface_toward_steps(sj, &pj.inverse_transform_point(&d.point_j).coords, 3);
        let a = d.normal;
        let xi = pi.transform_point(&Point3::from(ui));
        let xj = pj.transform_point(&Point3::from(uj));
        let z = FullUnknowns {
            u_i: ui,
            u_j: uj,
            a,
            phi: a.dot(&(xj - xi)),
            l_i: si.gradient(&ui).norm(),
            l_j: sj.gradient(&uj).norm(),
        };
        if let Some(s) = self.newton(si, pi, sj, pj, z) {
            return Ok(s);
        }
        self.solve_from_direction(si, pi, sj, pj, &d.normal)
    }

    /// Solves warm-started from `warm` (or from the centre line).
    pub fn solve<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        warm: Option<&MottSolution>,
    ) -> Result<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        match warm {
            Some(w) => self.warm_solve(bi, pi, bj, pj, w.unknowns, &w.normal),
            None => {
                let ci = pi.transform_point(&bi.interior_point());
                let cj = pj.transform_point(&bj.interior_point());
                let d = cj - ci;
                let d = if d.norm() > 0.0 { d } else { Vector3::x() };
                self.solve_from_direction(bi, pi, bj, pj, &d)
            }
        }
    }

    /// Solves warm-started from the unknowns `z` (as [`MottSolver::solve`]
    /// with a warm start: Newton from `z`, then from the support points
    /// along `z`'s direction).
    pub fn solve_from_unknowns<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        z: FullUnknowns,
    ) -> Result<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        let norm = z.a.norm();
        let a = if norm > 0.0 && norm.is_finite() {
            z.a / norm
        } else {
            z.a
        };
        self.warm_solve(bi, pi, bj, pj, z, &a)
    }

    /// Newton from `z`, else from the support points along `a`.
    fn warm_solve<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        z: FullUnknowns,
        a: &Vector3<f64>,
    ) -> Result<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        if let Some(s) = self.newton(bi, pi, bj, pj, z) {
            return Ok(s);
        }
        self.solve_from_direction(bi, pi, bj, pj, a)
    }

    /// Solves from an initial direction `a0` (from `i` toward `j`).
    pub fn solve_from_direction<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        a0: &Vector3<f64>,
    ) -> Result<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        if !usable_start(pi, pj, a0) {
            return Err(GeometryError::InvalidParameter {
                what: "MOTT query: non-finite pose or zero/non-finite initial direction".into(),
            });
        }
        if let Some(s) = self.solve_along(bi, pi, bj, pj, a0) {
            return Ok(s);
        }
        let a = a0.normalize();
        // a second cheap start: the centre line
        let ci = pi.transform_point(&bi.interior_point());
        let cj = pj.transform_point(&bj.interior_point());
        if (cj - ci).norm() > 0.0 {
            if let Ok(z) = initial_guess(bi, pi, bj, pj, &(cj - ci).normalize()) {
                if let Some(s) = self.newton(bi, pi, bj, pj, z) {
                    return Ok(s);
                }
            }
        }
        if !self.options.fallback {
            return Err(GeometryError::NoConvergence {
                solver: "MOTT Newton",
                reason: "no accepted solution and fallback disabled".into(),
            });
        }
        let r = smooth_distance(bi, pi, bj, pj, &[a])?;
        let ui = pi.inverse_transform_point(&r.point_i).coords;
        let uj = pj.inverse_transform_point(&r.point_j).coords;
        let z = FullUnknowns {
            u_i: ui,
            u_j: uj,
            a: r.normal,
            phi: r.phi,
            l_i: pi.transform_vector(&bi.gradient(&ui)).dot(&r.normal),
            l_j: -pj.transform_vector(&bj.gradient(&uj)).dot(&r.normal),
        };
        // polish with Newton from the reference answer when possible
        if let Some(mut s) = self.newton(bi, pi, bj, pj, z) {
            s.fallback = true;
            return Ok(s);
        }
        let res = full_residual(bi, pi, bj, pj, &z).norm();
        Ok(MottSolution {
            phi: r.phi,
            normal: r.normal,
            point_i: r.point_i,
            point_j: r.point_j,
            unknowns: z,
            iterations: 0,
            residual: res,
            fallback: true,
        })
    }

    /// The first start of [`MottSolver::solve_from_direction`] alone:
    /// Newton from the support points along `a0` (toward `j`), `None` when
    /// it does not converge or an input is not finite (no centre-line
    /// start, no reference fallback). For callers that trust the
    /// direction, such as the exact polytopes' witness normal, and have a
    /// fallback of their own; where it converges it is bitwise the answer
    /// of [`MottSolver::solve_from_direction`].
    pub fn solve_along<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        a0: &Vector3<f64>,
    ) -> Option<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        if !usable_start(pi, pj, a0) {
            return None;
        }
        let z = initial_guess(bi, pi, bj, pj, &a0.normalize()).ok()?;
        self.newton(bi, pi, bj, pj, z)
    }

    /// Newton's method on the full-rank conditions from `z` alone (no
    /// other start, no escape from a saddle): `Some` when it converges to a
    /// local maximum of the separating function with `l_i, l_j > 0`. For
    /// callers that keep a nearby solution and only want it moved, such as
    /// a trajectory program's MOTT unknowns at a trial point of its solver.
    ///
    /// ```
    /// use mott_geometry::{MottSolver, Polytope, Pose, SmoothPolytope, Smoothing};
    /// use nalgebra::Vector3;
    /// let cube = Polytope::cuboid(Vector3::new(0.5, 0.5, 0.5))?;
    /// let s = SmoothPolytope::new(&cube, 3, Smoothing::OneSided)?;
    /// let (pa, pb) = (Pose::identity(), Pose::from_xyz_rpy(2.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    /// let solver = MottSolver::default();
    /// let first = solver.solve(&s, &pa, &s, &pb, None)?;
    /// // Body b moved by 1 cm: Newton from the old unknowns finds the new ones.
    /// let moved = Pose::from_xyz_rpy(2.01, 0.0, 0.0, 0.0, 0.0, 0.0);
    /// let next = solver.refine(&s, &pa, &s, &moved, first.unknowns).expect("converges");
    /// assert!((next.phi - first.phi - 0.01).abs() < 1e-9);
    /// # Ok::<(), mott_geometry::GeometryError>(())
    /// ```
    pub fn refine<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        z: FullUnknowns,
    ) -> Option<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        self.refine_with_jacobian(bi, pi, bj, pj, z).map(|(s, _)| s)
    }

    /// [`MottSolver::refine`], with the Jacobian of the full-rank equations
    /// at the solution's unknowns and the same poses (bitwise
    /// [`crate::mott::full_residual_jacobian`] there: the last one Newton
    /// computed), for callers that need it next, such as the adjoint
    /// multipliers of a trajectory optimizer.
    pub fn refine_with_jacobian<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        z: FullUnknowns,
    ) -> Option<(MottSolution, SMatrix<f64, 12, 12>)>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        self.newton_inner(bi, pi, bj, pj, z, false)
    }

    fn newton<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        z: FullUnknowns,
    ) -> Option<MottSolution>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        self.newton_inner(bi, pi, bj, pj, z, true).map(|(s, _)| s)
    }

    fn newton_inner<A, B>(
        &self,
        bi: &A,
        pi: &Pose,
        bj: &B,
        pj: &Pose,
        mut z: FullUnknowns,
        escape: bool,
    ) -> Option<(MottSolution, SMatrix<f64, 12, 12>)>
    where
        A: SmoothConvex + ?Sized,
        B: SmoothConvex + ?Sized,
    {
        let scale = bi.size() + bj.size();
        let tol = self.options.tol * scale.max(1e-300);
        let (mut r, mut jac) = full_residual_jacobian(bi, pi, bj, pj, &z);
        let mut m = r.norm_squared();
        let mut it = 0;
        let max_it = if escape {
            self.options.max_iterations
        } else {
            self.options.max_iterations.min(25)
        };
        while r.norm() > tol && it < max_it {
            it += 1;
            let dz = lu_solve(&jac, &(-r))?;
            let z0 = z.to_vector();
            let mut s = 1.0;
            let mut moved = false;
            for _ in 0..30 {
                let zn = FullUnknowns::from_vector(&(z0 + dz * s));
                let (rn, jn) = full_residual_jacobian(bi, pi, bj, pj, &zn);
                let mn = rn.norm_squared();
                if mn.is_finite() && mn <= (1.0 - 1e-4 * s) * m {
                    z = zn;
                    r = rn;
                    jac = jn;
                    m = mn;
                    moved = true;
                    break;
                }
                s *= 0.5;
            }
            if !moved {
                return None;
            }
        }

        if r.norm() > tol * 1e3 || !(z.l_i > 0.0 && z.l_j > 0.0) {
            return None;
        }
        if !is_maximum(bi, pi, bj, pj, &z) {
            // a saddle or minimum of F (overlap only): escape by a local
            // ascent of F from nearby directions, then polish
            if !escape {
                return None;
            }
            let a = z.a / z.a.norm();
            let e1 = if a.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let e1 = (e1 - a * e1.dot(&a)).normalize();
            let e2 = a.cross(&e1);
            let c = [a + e1 * 0.3, a - e1 * 0.3, a + e2 * 0.3, a - e2 * 0.3];
            // cheap first: Newton from the support points of directions
            // turned away along the ascent (positive curvature) direction
            let v = ascent_direction(bi, pi, bj, pj, &z, &e1, &e2).unwrap_or(e1);
            for th in [0.3, 0.7, 1.2] {
                for sg in [1.0, -1.0] {
                    let d = a * f64::cos(th) + v * (sg * f64::sin(th));
                    if let Ok(z1) = initial_guess(bi, pi, bj, pj, &d) {
                        if let Some(s) = self.newton_inner(bi, pi, bj, pj, z1, false) {
                            return Some(s);
                        }
                    }
                }
            }
            let r = crate::reference::ascend_from(bi, pi, bj, pj, &c, 2).ok()?;
            let ui = pi.inverse_transform_point(&r.point_i).coords;
            let uj = pj.inverse_transform_point(&r.point_j).coords;
            let z2 = FullUnknowns {
                u_i: ui,
                u_j: uj,
                a: r.normal,
                phi: r.phi,
                l_i: bi.gradient(&ui).norm(),
                l_j: bj.gradient(&uj).norm(),
            };
            return self.newton_inner(bi, pi, bj, pj, z2, false);
        }
        if self.options.uniqueness && uniqueness(bi, pi, bj, pj, &z.u_i) < 0.0 {
            return None;
        }
        let a = z.a / z.a.norm();
        // `jac` is the Jacobian at `z`: the start's, or that of the
        // accepted trial point.
        Some((
            MottSolution {
                phi: z.phi,
                normal: a,
                point_i: pi.transform_point(&Point3::from(z.u_i)),
                point_j: pj.transform_point(&Point3::from(z.u_j)),
                unknowns: z,
                iterations: it,
                residual: r.norm(),
                fallback: false,
            },
            jac,
        ))
    }
}

/// Finite poses and a finite, non-zero initial direction: what a start
/// from a direction needs ([`MottSolver::solve_from_direction`],
/// [`MottSolver::solve_along`]).
fn usable_start(pi: &Pose, pj: &Pose, a0: &Vector3<f64>) -> bool {
    pi.is_finite() && pj.is_finite() && a0.iter().all(|v| v.is_finite()) && a0.norm() != 0.0
}

/// Support points along `a` (and `-a`) as the Newton start.
pub(crate) fn initial_guess<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    a: &Vector3<f64>,
) -> Result<FullUnknowns>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let (ui, _) = barrier::support(bi, &pi.inverse_transform_vector(a))?;
    let (uj, _) = barrier::support(bj, &pj.inverse_transform_vector(&(-a)))?;
    let xi = pi.transform_point(&Point3::from(ui));
    let xj = pj.transform_point(&Point3::from(uj));
    Ok(FullUnknowns {
        u_i: ui,
        u_j: uj,
        a: *a,
        phi: a.dot(&(xj - xi)),
        l_i: bi.gradient(&ui).norm(),
        l_j: bj.gradient(&uj).norm(),
    })
}

/// Second-order check: the solution is a local maximum of the
/// separating-axis function `F(a) = -h_i(a) - h_j(-a)` on the sphere.
///
/// The Riemannian Hessian of `F` on the tangent plane of `a` is
/// `-(K_i^-1 + K_j^-1) - phi I`, with `K = E^T H E / |grad g|` the
/// curvature (second fundamental form) of each surface at its contact
/// point in a tangent basis `E`; strictly convex surfaces have `K > 0`, so
/// it is negative definite whenever `phi >= 0` (apart, the maximum is
/// unique) and, overlapping, unless the offset exceeds the radii of
/// curvature: that is the spurious maximum-offset solution.
pub(crate) fn is_maximum<A, B>(bi: &A, pi: &Pose, bj: &B, pj: &Pose, z: &FullUnknowns) -> bool
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    if z.phi >= 0.0 {
        return true;
    }
    let a = z.a / z.a.norm();
    let e1 = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (e1 - a * e1.dot(&a)).normalize();
    let e2 = a.cross(&e1);
    let radii = |h: &nalgebra::Matrix3<f64>,
                 dg: &Vector3<f64>,
                 p: &Pose|
     -> Option<nalgebra::Matrix2<f64>> {
        let b1 = p.inverse_transform_vector(&e1);
        let b2 = p.inverse_transform_vector(&e2);
        let lam = dg.norm();
        let k = nalgebra::Matrix2::new(
            b1.dot(&(h * b1)),
            b1.dot(&(h * b2)),
            b2.dot(&(h * b1)),
            b2.dot(&(h * b2)),
        ) / lam;
        let k = (k + k.transpose()) * 0.5;
        let eig = k.symmetric_eigenvalues();
        if eig.min() <= 1e-12 * eig.max().abs().max(1e-300) {
            // (numerically) flat: infinite radius of curvature
            return Some(nalgebra::Matrix2::identity() * 1e300);
        }
        k.try_inverse()
    };
    let (_, dgi, hi) = bi.evaluate(&z.u_i);
    let (_, dgj, hj) = bj.evaluate(&z.u_j);
    let (Some(ri), Some(rj)) = (radii(&hi, &dgi, pi), radii(&hj, &dgj, pj)) else {
        return false;
    };
    (ri + rj + nalgebra::Matrix2::identity() * z.phi)
        .cholesky()
        .is_some()
}

/// At a saddle of `F` on the sphere: the unit tangent direction of
/// largest curvature of `F` (where `F` increases both ways).
fn ascent_direction<A, B>(
    bi: &A,
    pi: &Pose,
    bj: &B,
    pj: &Pose,
    z: &FullUnknowns,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
) -> Option<Vector3<f64>>
where
    A: SmoothConvex + ?Sized,
    B: SmoothConvex + ?Sized,
{
    let radii =
        |b: &dyn Fn(&Vector3<f64>) -> crate::convex::Evaluation, u: &Vector3<f64>, p: &Pose| {
            let (_, dg, h) = b(u);
            let b1 = p.inverse_transform_vector(e1);
            let b2 = p.inverse_transform_vector(e2);
            let k = nalgebra::Matrix2::new(
                b1.dot(&(h * b1)),
                b1.dot(&(h * b2)),
                b2.dot(&(h * b1)),
                b2.dot(&(h * b2)),
            ) / dg.norm();
            ((k + k.transpose()) * 0.5).try_inverse()
        };
    let ri = radii(&|u| bi.evaluate(u), &z.u_i, pi)?;
    let rj = radii(&|u| bj.evaluate(u), &z.u_j, pj)?;
    let h = -(ri + rj) - nalgebra::Matrix2::identity() * z.phi;
    let eig = h.symmetric_eigen();
    let k = if eig.eigenvalues[0] > eig.eigenvalues[1] {
        0
    } else {
        1
    };
    let w = eig.eigenvectors.column(k);
    Some((e1 * w[0] + e2 * w[1]).normalize())
}
