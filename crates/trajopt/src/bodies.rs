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
//! of `g`; they come from hyper-dual numbers through
//! [`GenericShape::gradient_t`].

use mott_geometry::{
    GenericShape, MottSolution, MottSolver, Polytope, Pose, SmoothConvex, SmoothPolytope,
    polytope_distance,
};
use mott_kinematics::LinkId;
use nalgebra::{Matrix3, Vector3};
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
    let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
    if warm.is_some() {
        return solver.solve(sa, pa, sb, pb, warm);
    }
    match polytope_distance(a.polytope(), pa, b.polytope(), pb) {
        Ok(d) if d.normal.iter().all(|v| v.is_finite()) && d.normal.norm() > 0.0 => {
            solver.solve_from_direction(sa, pa, sb, pb, &d.normal)
        }
        _ => solver.solve(sa, pa, sb, pb, None),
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
    let (g, grad, hess) = shape.evaluate(u);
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

/// `C(w) = sum_b w_b d^2 d_b / du du` (3 x 3, symmetric), by hyper-dual
/// numbers: one evaluation of `grad g` per lower-triangle entry.
pub(crate) fn field_contraction(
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
