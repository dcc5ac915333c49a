//! Collision bodies as the constraints see them: a smoothed polytope rigidly
//! attached to a link of the kinematic model, and what the derivatives of
//! the MOTT conditions need from it.
//!
//! A body `B` on link `L` is `{u : g(u) <= 0}` in the link frame; at joint
//! values `q` its points are `X(q, u) = R_L(q) u + p_L(q)`. The MOTT
//! conditions use a body-frame *direction field* `d(u)`: the gradient
//! `grad g(u)` (full-rank form) or the unit normal `grad g / |grad g|`
//! (the paper's literal form), seen in the world as `V = R_L(q) d(u)`.
//! Second derivatives of `V` with respect to `u` need the third derivatives
//! of `g`, as the contraction `C(w) = sum_b w_b d^2 d_b / du du` with a
//! body-frame weight `w`. They are in closed form
//! ([`SmoothPolytope::evaluate_third`], the curvature floor adds nothing
//! since it is quadratic): for `d = grad g`, `C(w) = T(w)`, the third
//! derivative of `g` contracted with `w`; for `d = n = G / nu`
//! (`G = grad g`, `H = Hess g`, `nu = |G|`, `beta = w . n`),
//!
//! ```text
//!     C(w) = T((w - beta n) / nu) - (H w (H n)^T + H n (H w)^T) / nu^2
//!            + 3 beta H n (H n)^T / nu^2 - beta H H / nu^2
//! ```
//!
//! (the second derivatives of `w . G / |G|`). The tests check both against
//! hyper-dual numbers through [`GenericShape::gradient_t`] (the generic
//! path, `field_contraction_ad`) and finite differences.

use mott_geometry::{
    GenericShape, MottSolution, MottSolver, Polytope, Pose, SignedDistance, SmoothConvex,
    SmoothPolytope, polytope_distance,
};
use mott_kinematics::LinkId;
use nalgebra::{Matrix3, Vector3};
#[cfg(test)]
use num_dual::HyperDual64;
use std::sync::Arc;

/// A smoothed polytope with a curvature floor:
/// `g~(u) = g(u) + k |u - c|^2`, `k = gamma L / R^2` (`L` the scale of
/// `g`, `c` the minimizer of `g`, `R` the polytope's radius about `c`).
/// Centred at the minimizer, the floor keeps it: `g~(c) = min g < 0`, so
/// a thin smoothed set stays non-empty with the same deepest point.
///
/// The superquadric smoothings are flat to high order at the middle of a
/// face (`(1 + y/ybar)^N` has no curvature there), and two flat faces in
/// contact make the MOTT conditions singular: the contact points can slide
/// together. The added term is non-negative (the set stays inside the
/// smoothed one, hence inside the polytope) and gives every point of the
/// surface a curvature of at least about `2 k / |grad g|`.
///
/// **Outer sets.** With `outer`, `g~` is lowered by its largest value over
/// the polytope's vertices, `g^(u) = g~(u) - max_v g~(v)`: the zero set then
/// passes through the outermost vertex and, `g~` being convex, contains the
/// whole polytope. Offsets between outer sets are lower bounds of the exact
/// polytope distance, so `phi >= 0` keeps the exact bodies apart at the
/// knots; the price is a slightly puffier body (a few millimetres on the
/// faces of the paper's boxes).
#[derive(Debug, Clone)]
pub struct BodyShape {
    inner: SmoothPolytope,
    center: Vector3<f64>,
    k: f64,
    offset: f64,
}

impl BodyShape {
    /// `inner` with curvature floor `gamma >= 0` (0: none); with `outer`,
    /// lowered so that the set contains the polytope (see above).
    pub fn new(inner: SmoothPolytope, gamma: f64, outer: bool) -> Self {
        let center = inner.interior_point().coords;
        let r = inner
            .polytope()
            .vertices()
            .iter()
            .map(|v| (v.coords - center).norm())
            .fold(0.0, f64::max);
        let k = if r > 0.0 {
            gamma * inner.scale() / (r * r)
        } else {
            0.0
        };
        let mut shape = Self {
            inner,
            center,
            k,
            offset: 0.0,
        };
        if outer {
            let worst = shape
                .inner
                .polytope()
                .vertices()
                .iter()
                .map(|v| shape.evaluate(&v.coords).0);
            shape.offset = worst.fold(0.0, f64::max);
        }
        shape
    }

    /// True when the set contains the polytope.
    pub fn is_outer(&self) -> bool {
        self.offset > 0.0
    }

    /// The curvature-floor coefficient `k`.
    pub fn floor(&self) -> f64 {
        self.k
    }

    /// The smoothed polytope without the curvature floor.
    pub fn smoothed(&self) -> &SmoothPolytope {
        &self.inner
    }

    /// The exact polytope.
    pub fn polytope(&self) -> &Polytope {
        self.inner.polytope()
    }
}

impl SmoothConvex for BodyShape {
    fn evaluate(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let (g, grad, hess) = self.inner.evaluate(x);
        let d = x - self.center;
        (
            g + self.k * d.norm_squared() - self.offset,
            grad + d * (2.0 * self.k),
            hess + Matrix3::identity() * (2.0 * self.k),
        )
    }
    fn interior_point(&self) -> nalgebra::Point3<f64> {
        self.inner.interior_point()
    }
    fn size(&self) -> f64 {
        self.inner.size()
    }
    fn support_hint(&self, n: &Vector3<f64>) -> nalgebra::Point3<f64> {
        self.inner.support_hint(n)
    }
}

impl GenericShape for BodyShape {
    fn value_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> T {
        let d = x - self.center.map(T::from);
        self.inner.value_t(x) + T::from(self.k) * d.norm_squared() - T::from(self.offset)
    }
    fn gradient_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> Vector3<T> {
        let d = x - self.center.map(T::from);
        self.inner.gradient_t(x) + d * T::from(2.0 * self.k)
    }
    /// The smoothed polytope's closed form (the floor is quadratic).
    fn third_contraction(&self, x: &Vector3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
        self.inner.third_contraction(x, v)
    }
}

impl BodyShape {
    /// `g(x)`, `grad g`, `Hess g` and the third derivative of `g`
    /// contracted with `v` ([`GenericShape::third_contraction`]), in one
    /// pass over the facets ([`SmoothPolytope::evaluate_third`]).
    pub fn evaluate_third(
        &self,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> (f64, Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let (g, grad, hess, third) = self.inner.evaluate_third(x, v);
        let d = x - self.center;
        (
            g + self.k * d.norm_squared() - self.offset,
            grad + d * (2.0 * self.k),
            hess + Matrix3::identity() * (2.0 * self.k),
            third,
        )
    }
}

/// A collision body of a trajectory problem.
#[derive(Debug, Clone)]
pub struct CollisionBody {
    /// The body's name.
    pub name: String,
    /// The link it is attached to.
    pub link: LinkId,
    /// Its smoothed set (with curvature floor), in the link frame.
    pub shape: Arc<BodyShape>,
    /// The largest distance from a point of the exact polytope to the
    /// smoothed set (m).
    pub inset: f64,
}

impl CollisionBody {
    /// The exact polytope, in the link frame.
    pub fn polytope(&self) -> &Polytope {
        self.shape.polytope()
    }
}

/// The MOTT query of two collision bodies at world poses `pa`, `pb`:
/// warm-started from `warm` when given, else started from the witness
/// normal of the exact polytopes (GJK/EPA), as
/// [`MottSolver::query`] does for bare smoothed polytopes.
///
/// The cold start matters: the centre line (the default start of
/// [`MottSolver::solve`]) can lead Newton to the spurious maximum-offset
/// solution `phi = -(gap + widths)`, the bodies touching "from the other
/// side". For bodies with nearly flat faces that solution is a local
/// maximum of the separating-axis function too, so the solver's
/// second-order check cannot reject it. Measured on the bookshelf scene:
/// from the centre line the book 2 cm from a bookend got `phi = -0.080`
/// (the exact distance is 0.020); from the witness normal, 0.020.
pub fn mott_query(
    solver: &MottSolver,
    a: &CollisionBody,
    pa: &Pose,
    b: &CollisionBody,
    pb: &Pose,
    warm: Option<&MottSolution>,
) -> mott_geometry::Result<MottSolution> {
    if warm.is_some() {
        let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
        return solver.solve(sa, pa, sb, pb, warm);
    }
    let exact = polytope_distance(a.polytope(), pa, b.polytope(), pb).ok();
    cold_mott_query(solver, a, pa, b, pb, exact.as_ref())
}

/// The cold [`mott_query`], for a caller that has the exact distance of
/// the two polytopes at these poses already: started from its witness
/// normal, or from the centre line without one.
pub fn cold_mott_query(
    solver: &MottSolver,
    a: &CollisionBody,
    pa: &Pose,
    b: &CollisionBody,
    pb: &Pose,
    exact: Option<&SignedDistance>,
) -> mott_geometry::Result<MottSolution> {
    let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
    match exact {
        Some(d) if d.normal.iter().all(|v| v.is_finite()) && d.normal.norm() > 0.0 => {
            solver.solve_from_direction(sa, pa, sb, pb, &d.normal)
        }
        _ => solver.solve(sa, pa, sb, pb, None),
    }
}

/// The MOTT evaluators' fallback when Newton's method from a prediction
/// fails: first the cold query's own start alone, Newton from the exact
/// polytopes' witness normal ([`MottSolver::solve_along`]; where it
/// converges it is the answer of [`cold_mott_query`]); where it does not,
/// the larger offset of the query warm-started from the unknowns `z0`
/// ([`MottSolver::solve_from_unknowns`]) and the whole cold query, the
/// warm one when the two agree to rounding (either alone when the other
/// fails; the warm one's error when both do).
///
/// The MOTT offset is the largest stationary value of the separating
/// function, and a warm-started query can end at a smaller one: the
/// spurious `phi = -(gap + widths)` of [`mott_query`]. The witness normal
/// is the start that avoids it, and it is the cheap one: the warm query
/// runs Newton with escapes from a start where Newton already failed.
/// Measured (callgrind, `mott solve SCENE --sequential`, the same code
/// without and with the witness normal first): bookshelf 271.5 M
/// instructions against 259.9 M, drone 1.080 G against 1.035 G, dual_arm
/// 3.812 G against 3.642 G, the same iterations.
pub(crate) fn fallback_query(
    solver: &MottSolver,
    ba: &CollisionBody,
    pa: &Pose,
    bb: &CollisionBody,
    pb: &Pose,
    z0: mott_geometry::mott::FullUnknowns,
) -> mott_geometry::Result<MottSolution> {
    let (sa, sb) = (ba.shape.as_ref(), bb.shape.as_ref());
    let exact = polytope_distance(ba.polytope(), pa, bb.polytope(), pb).ok();
    let along = exact
        .as_ref()
        .and_then(|d| solver.solve_along(sa, pa, sb, pb, &d.normal));
    if let Some(s) = along {
        return Ok(s);
    }
    let warm = solver.solve_from_unknowns(sa, pa, sb, pb, z0);
    let cold = cold_mott_query(solver, ba, pa, bb, pb, exact.as_ref());
    // The same stationary point from both starts differs by rounding: keep
    // the warm one unless the cold one is larger beyond that.
    let same = 1e-8 * (sa.size() + sb.size());
    match (warm, cold) {
        (Ok(w), Ok(c)) => Ok(if c.phi > w.phi + same { c } else { w }),
        (Ok(s), Err(_)) | (Err(_), Ok(s)) => Ok(s),
        (Err(e), Err(_)) => Err(e),
    }
}

/// Which direction field the constraints use (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DirectionField {
    /// `d = grad g` (full-rank form).
    Gradient,
    /// `d = grad g / |grad g|` (literal form).
    UnitNormal,
}

/// `g`, `grad g`, the direction field `d`, its Jacobian `D = dd/du`, at `u`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FieldAt {
    pub g: f64,
    pub grad: Vector3<f64>,
    pub hess: Matrix3<f64>,
    pub d: Vector3<f64>,
    pub dd: Matrix3<f64>,
}

pub(crate) fn field_at(shape: &BodyShape, field: DirectionField, u: &Vector3<f64>) -> FieldAt {
    field_from(shape.evaluate(u), field)
}

/// The field of an evaluation `(g, grad g, Hess g)` at some point
/// ([`field_at`] there).
pub(crate) fn field_from(
    (g, grad, hess): mott_geometry::Evaluation,
    field: DirectionField,
) -> FieldAt {
    let (d, dd) = match field {
        DirectionField::Gradient => (grad, hess),
        DirectionField::UnitNormal => {
            let norm = grad.norm();
            let n = grad / norm;
            (n, (Matrix3::identity() - n * n.transpose()) * hess / norm)
        }
    };
    FieldAt {
        g,
        grad,
        hess,
        d,
        dd,
    }
}

/// The field at `u` ([`field_at`]) and `C(w) = sum_b w_b d^2 d_b / du du`
/// (3 x 3, symmetric) in closed form (module docs): one pass over the
/// facets for `d = grad g`, two for the unit normal.
pub(crate) fn field_and_contraction(
    shape: &BodyShape,
    field: DirectionField,
    u: &Vector3<f64>,
    w: &Vector3<f64>,
) -> (FieldAt, Matrix3<f64>) {
    match field {
        DirectionField::Gradient => {
            let (g, grad, hess, third) = shape.evaluate_third(u, w);
            let at = FieldAt {
                g,
                grad,
                hess,
                d: grad,
                dd: hess,
            };
            (at, third)
        }
        DirectionField::UnitNormal => {
            let at = field_at(shape, field, u);
            let nu = at.grad.norm();
            let n = at.d;
            let beta = w.dot(&n);
            let inv2 = 1.0 / (nu * nu);
            let (hn, hw) = (at.hess * n, at.hess * w);
            let t = shape.third_contraction(u, &((w - n * beta) / nu));
            let cross = hw * hn.transpose();
            let c = t - (cross + cross.transpose()) * inv2
                + hn * hn.transpose() * (3.0 * beta * inv2)
                - at.hess * at.hess * (beta * inv2);
            (at, c)
        }
    }
}

/// `C(w)` of [`field_and_contraction`] by hyper-dual numbers (one
/// evaluation of `grad g` per lower-triangle entry): the generic path, the
/// reference of the tests.
#[cfg(test)]
pub(crate) fn field_contraction_ad(
    shape: &BodyShape,
    field: DirectionField,
    u: &Vector3<f64>,
    w: &Vector3<f64>,
) -> Matrix3<f64> {
    let mut c = Matrix3::zeros();
    for a in 0..3 {
        for b in 0..=a {
            let mut x: Vector3<HyperDual64> = u.map(HyperDual64::from);
            x[a].eps1 = 1.0;
            x[b].eps2 = 1.0;
            let mut d = shape.gradient_t(&x);
            if field == DirectionField::UnitNormal {
                let norm = d.norm();
                d /= norm;
            }
            let v = w[0] * d[0].eps1eps2 + w[1] * d[1].eps1eps2 + w[2] * d[2].eps1eps2;
            c[(a, b)] = v;
            c[(b, a)] = v;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use mott_geometry::Smoothing;
    use mott_geometry::barrier::support;
    use nalgebra::Point3;

    /// A deterministic generator of numbers in [-1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
        fn vec(&mut self) -> Vector3<f64> {
            Vector3::new(self.next(), self.next(), self.next())
        }
    }

    fn polytopes() -> Vec<Polytope> {
        let wedge = [
            [0.0, 0.0, 0.0],
            [0.4, 0.05, 0.0],
            [0.1, 0.3, 0.02],
            [0.05, 0.1, 0.25],
            [0.3, 0.25, 0.2],
            [0.2, -0.05, 0.15],
        ]
        .map(|p| Point3::new(p[0], p[1], p[2]));
        vec![
            Polytope::cuboid_at(Vector3::new(0.1, -0.2, 0.05), Vector3::new(0.2, 0.1, 0.05))
                .unwrap(),
            Polytope::from_vertices(&wedge).unwrap(),
        ]
    }

    /// `C(w)` by central differences of `w^T dd/du` (column `c` is the
    /// derivative along `e_c`).
    fn fd_contraction(
        shape: &BodyShape,
        field: DirectionField,
        u: &Vector3<f64>,
        w: &Vector3<f64>,
        h: f64,
    ) -> Matrix3<f64> {
        let mut c = Matrix3::zeros();
        for k in 0..3 {
            let e = Vector3::ith(k, h);
            let dp = field_at(shape, field, &(u + e)).dd.transpose() * w;
            let dm = field_at(shape, field, &(u - e)).dd.transpose() * w;
            c.set_column(k, &((dp - dm) / (2.0 * h)));
        }
        c
    }

    /// The closed-form contractions of both direction fields against the
    /// hyper-dual path and finite differences, at points inside, on and
    /// outside the bodies, with and without the curvature floor, inner and
    /// outer sets, several `rho`, both smoothings; the field is
    /// `field_at`'s.
    #[test]
    fn closed_form_contraction_matches_hyper_dual_and_fd() {
        let mut rng = Lcg(3);
        let mut checked = 0;
        for poly in polytopes() {
            for rho in [1u32, 2, 3, 6, 9] {
                for sm in [Smoothing::Paper, Smoothing::OneSided] {
                    let inner = SmoothPolytope::new(&poly, rho, sm).unwrap();
                    for (gamma, outer) in [(0.0, false), (0.1, false), (1.0, true)] {
                        let shape = BodyShape::new(inner.clone(), gamma, outer);
                        let c = shape.interior_point().coords;
                        let n = sm.exponent(rho) as f64;
                        let cmax = inner.ybar().iter().fold(0.0f64, |m, &y| m.max(2.0 / y));
                        for j in 0..9 {
                            let d = rng.vec().normalize();
                            let (xs, _) = support(&shape, &d).unwrap();
                            let (u, place) = match j % 3 {
                                0 => (c + (xs - c) * (0.6 + 0.35 * rng.next()), "inside"),
                                1 => (xs, "on"),
                                _ => (xs + d * (0.1 * shape.size()), "outside"),
                            };
                            let w = rng.vec();
                            for field in [DirectionField::Gradient, DirectionField::UnitNormal] {
                                let what = format!(
                                    "rho {rho} {} gamma {gamma} outer {outer} {place} {field:?}",
                                    sm.name()
                                );
                                let (at, cw) = field_and_contraction(&shape, field, &u, &w);
                                let at0 = field_at(&shape, field, &u);
                                assert!(
                                    at.g == at0.g
                                        && at.grad == at0.grad
                                        && at.hess == at0.hess
                                        && at.d == at0.d
                                        && at.dd == at0.dd,
                                    "{what}: field"
                                );
                                let ad = field_contraction_ad(&shape, field, &u, &w);
                                let scale = ad.norm().max(1e-12);
                                // Outside the smoothed set (the outer sets'
                                // surfaces are) Hess g is a difference of
                                // nearly equal terms, in both paths: rounding
                                // is relative to the size of the terms.
                                // (Sizes of the terms of Hess g and of C(w).)
                                let f = inner.value(&u) / inner.scale() + 1.0;
                                let hterms = inner.scale() * n * cmax * cmax / f;
                                let tterms = hterms * n * cmax * w.norm() / f;
                                let nu = at.grad.norm();
                                let (h_round, c_round) = match field {
                                    DirectionField::Gradient => (hterms * w.norm(), tterms),
                                    DirectionField::UnitNormal => (
                                        hterms * w.norm() / nu,
                                        tterms / nu + hterms * hterms * w.norm() / (nu * nu),
                                    ),
                                };
                                assert!(
                                    (cw - ad).norm() <= 1e-9 * scale + 1e-14 * c_round,
                                    "{what}: closed form\n{cw}\nvs hyper-dual\n{ad}"
                                );
                                assert!(
                                    (cw - cw.transpose()).norm() <= 1e-12 * scale,
                                    "{what}: not symmetric"
                                );
                                // a small part of the length scales of t^N
                                // and of the normal (the curvature radius)
                                let radius = at.grad.norm() / at.hess.norm();
                                let step = 1e-3 * (1.0 / (n * cmax)).min(radius);
                                // (Richardson extrapolation: O(step^4))
                                let fd = (fd_contraction(&shape, field, &u, &w, step / 2.0) * 4.0
                                    - fd_contraction(&shape, field, &u, &w, step))
                                    / 3.0;
                                assert!(
                                    (cw - fd).norm() <= 1e-5 * scale + 1e-13 * h_round / step,
                                    "{what}: closed form\n{cw}\nvs FD\n{fd}\n{:e}",
                                    (cw - fd).norm() / scale
                                );
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 2 * 5 * 2 * 3 * 9 * 2);
    }

    /// The auxiliary solve's fallback finds the true offset when the
    /// warm-started query sits on the spurious one: the book 2 cm from a
    /// bookend at the bookshelf's goal, warm-started from the solution of
    /// the centre-line start (the bodies touching "from the other side").
    #[test]
    fn the_fallback_avoids_the_spurious_offset() {
        let text = include_str!("../../../scenes/bookshelf.json");
        let scene = crate::scene::SceneLoader::new()
            .load_str(text, "bookshelf.json", None)
            .unwrap();
        let bodies = crate::problem::collision_bodies(&scene, 0.1, true).unwrap();
        let poses = scene.body_poses(&scene.goal).unwrap();
        let index = |name: &str| bodies.iter().position(|b| b.name == name).unwrap();
        let (a, b) = (index("book"), index("bookend_left"));
        let (ba, bb) = (&bodies[a], &bodies[b]);
        let solver = MottSolver::default();
        let spurious = solver
            .solve(
                ba.shape.as_ref(),
                &poses[a],
                bb.shape.as_ref(),
                &poses[b],
                None,
            )
            .unwrap();
        let exact = polytope_distance(ba.polytope(), &poses[a], bb.polytope(), &poses[b]).unwrap();
        assert!((exact.phi - 0.02).abs() < 1e-9, "{}", exact.phi);
        assert!(spurious.phi < -0.05, "{}", spurious.phi);
        // The warm-started query alone stays there.
        let warm = solver
            .solve_from_unknowns(
                ba.shape.as_ref(),
                &poses[a],
                bb.shape.as_ref(),
                &poses[b],
                spurious.unknowns,
            )
            .unwrap();
        assert!(warm.phi < -0.05, "{}", warm.phi);
        let kept =
            fallback_query(&solver, ba, &poses[a], bb, &poses[b], spurious.unknowns).unwrap();
        // Outer sets contain the polytopes: positive, at most the exact
        // distance.
        assert!(
            kept.phi > 0.0 && kept.phi <= exact.phi + 1e-9,
            "{}",
            kept.phi
        );
        // It is the cold query's answer, from the witness normal.
        let cold = cold_mott_query(&solver, ba, &poses[a], bb, &poses[b], Some(&exact)).unwrap();
        assert_eq!(kept.phi, cold.phi);
        let along = solver.solve_along(
            ba.shape.as_ref(),
            &poses[a],
            bb.shape.as_ref(),
            &poses[b],
            &exact.normal,
        );
        assert_eq!(along.map(|s| s.phi), Some(kept.phi));
    }
}
