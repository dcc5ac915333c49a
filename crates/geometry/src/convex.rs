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
}
