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

use mott_geometry::{GenericShape, Polytope, SmoothConvex, SmoothPolytope};
use mott_kinematics::LinkId;
use nalgebra::{Matrix3, Vector3};
use num_dual::HyperDual64;
use std::sync::Arc;

/// A collision body of a trajectory problem.
#[derive(Debug, Clone)]
pub struct CollisionBody {
    /// The body's name.
    pub name: String,
    /// The link it is attached to.
    pub link: LinkId,
    /// Its smoothed set, in the link frame.
    pub shape: Arc<SmoothPolytope>,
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

pub(crate) fn field_at(shape: &SmoothPolytope, field: DirectionField, u: &Vector3<f64>) -> FieldAt {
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
    shape: &SmoothPolytope,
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
