//! Smooth convex sets `{x : g(x) <= 0}` in a body frame.
//!
//! The MOTT conditions (paper, Lemma 2) need, for each body, a scalar,
//! convex, twice continuously differentiable `g` whose zero set is the
//! body's surface, with a non-zero gradient there (the outward normal is
//! `grad g / |grad g|`) and a strictly convex set (no flat pieces: the
//! touching point is unique). [`SmoothConvex`] is that interface; every
//! call is in the body frame and allocates nothing.
//!
//! ```
//! use mott_geometry::{SmoothConvex, Sphere};
//! use nalgebra::{Point3, Vector3};
//! let s = Sphere::new(Point3::origin(), 2.0)?;
//! let x = Vector3::new(2.0, 0.0, 0.0);
//! let (g, grad, _hess) = s.evaluate(&x);
//! assert!(g.abs() < 1e-15);                 // on the surface
//! assert!((grad - Vector3::x()).norm() < 1e-15); // unit outward normal
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use nalgebra::{Matrix3, Point3, Vector3};
use num_dual::HyperDual64;

/// `(g, grad g, Hessian of g)` at a point.
pub type Evaluation = (f64, Vector3<f64>, Matrix3<f64>);

/// A smooth convex body `{x : g(x) <= 0}` in its own frame.
pub trait SmoothConvex {
    /// `g(x)`, negative inside, zero on the surface.
    fn value(&self, x: &Vector3<f64>) -> f64 {
        self.evaluate(x).0
    }

    /// `grad g(x)`.
    fn gradient(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.evaluate(x).1
    }

    /// The Hessian of `g` at `x`.
    fn hessian(&self, x: &Vector3<f64>) -> Matrix3<f64> {
        self.evaluate(x).2
    }

    /// Value, gradient and Hessian in one call (the cheap way).
    fn evaluate(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>);

    /// A point well inside the body (`g` clearly negative).
    fn interior_point(&self) -> Point3<f64>;

    /// A length scale of the body (its radius about [`SmoothConvex::interior_point`],
    /// or a bound of it), used for tolerances and initial guesses.
    fn size(&self) -> f64;

    /// A point near the support point in unit direction `n` (a start for
    /// support-point searches; need not be in the body). Default: the
    /// interior point moved by `size` along `n`.
    fn support_hint(&self, n: &Vector3<f64>) -> Point3<f64> {
        self.interior_point() + n * self.size()
    }
}

impl<T: SmoothConvex + ?Sized> SmoothConvex for &T {
    fn value(&self, x: &Vector3<f64>) -> f64 {
        (**self).value(x)
    }
    fn gradient(&self, x: &Vector3<f64>) -> Vector3<f64> {
        (**self).gradient(x)
    }
    fn hessian(&self, x: &Vector3<f64>) -> Matrix3<f64> {
        (**self).hessian(x)
    }
    fn evaluate(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        (**self).evaluate(x)
    }
    fn interior_point(&self) -> Point3<f64> {
        (**self).interior_point()
    }
    fn size(&self) -> f64 {
        (**self).size()
    }
    fn support_hint(&self, n: &Vector3<f64>) -> Point3<f64> {
        (**self).support_hint(n)
    }
}

/// `g` and its gradient over any real field, for automatic differentiation
/// (num-dual) of expressions that contain them, for example the MOTT
/// constraints of [`crate::program`] whose Hessian needs third derivatives
/// of `g`.
pub trait GenericShape: SmoothConvex {
    /// `g(x)` over `T`.
    fn value_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> T;
    /// `grad g(x)` over `T`.
    fn gradient_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> Vector3<T>;

    /// The third derivative of `g` at `x` contracted with `v`, the
    /// symmetric 3 x 3 matrix
    ///
    /// ```text
    ///     T(v)_ac = sum_b v_b d^3 g / dx_a dx_b dx_c   (the derivative of the Hessian along v)
    /// ```
    ///
    /// Default: [`third_contraction_ad`] (hyper-dual numbers through
    /// [`GenericShape::gradient_t`]); shapes with a closed form override it
    /// ([`crate::SmoothPolytope`]).
    fn third_contraction(&self, x: &Vector3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
        third_contraction_ad(self, x, v)
    }
}

/// [`GenericShape::third_contraction`] by automatic differentiation: one
/// hyper-dual evaluation of `grad g` per lower-triangle entry `(a, c)`
/// (`x + eps1 e_a + eps2 e_c`), whose `eps1 eps2` parts are
/// `d^2 grad g / dx_a dx_c`, contracted with `v`. The generic path of every
/// shape, and the reference of the closed forms in the tests.
pub fn third_contraction_ad<S: GenericShape + ?Sized>(
    shape: &S,
    x: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Matrix3<f64> {
    let mut c = Matrix3::zeros();
    for a in 0..3 {
        for b in 0..=a {
            let mut y: Vector3<HyperDual64> = x.map(HyperDual64::from);
            y[a].eps1 = 1.0;
            y[b].eps2 = 1.0;
            let d = shape.gradient_t(&y);
            let t = v[0] * d[0].eps1eps2 + v[1] * d[1].eps1eps2 + v[2] * d[2].eps1eps2;
            c[(a, b)] = t;
            c[(b, a)] = t;
        }
    }
    c
}
