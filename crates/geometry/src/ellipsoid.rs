//! Spheres and ellipsoids: smooth bodies for which MOTT is exact.
//!
//! A [`Sphere`] of centre `c` and radius `r` has
//! `g(x) = (|x - c|^2 - r^2) / (2 r)`, whose gradient on the surface is the
//! unit outward normal. An [`Ellipsoid`] with centre `c`, body-frame axes
//! rotated by `Q` and semi-axes `r` has `g(x) = (|D^-1 Q^T (x - c)|^2 - 1) r_min / 2`
//! with `D = diag(r)`: the same zero set, scaled so that `g` is about a
//! length near the surface. Both are quadratics, so the Hessian is constant
//! and positive definite (strictly convex).
//!
//! ```
//! use mott_geometry::{Ellipsoid, SmoothConvex};
//! use nalgebra::{Point3, Rotation3, Vector3};
//! let e = Ellipsoid::new(Point3::origin(), Rotation3::identity(), Vector3::new(3.0, 2.0, 1.0))?;
//! assert!(e.value(&Vector3::new(3.0, 0.0, 0.0)).abs() < 1e-14);
//! assert!(e.value(&Vector3::new(0.0, 0.0, 0.5)) < 0.0);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::convex::{GenericShape, SmoothConvex};
use crate::error::{GeometryError, Result, check_finite};
use nalgebra::{Matrix3, Point3, Rotation3, Vector3};

/// A ball `|x - c| <= r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    center: Point3<f64>,
    radius: f64,
}

impl Sphere {
    /// A ball of centre `center` and radius `radius > 0`.
    pub fn new(center: Point3<f64>, radius: f64) -> Result<Sphere> {
        for c in 0..3 {
            check_finite(|| format!("sphere center coordinate {c}"), center[c])?;
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(GeometryError::InvalidParameter {
                what: format!("sphere radius is {radius}, must be positive and finite"),
            });
        }
        Ok(Sphere { center, radius })
    }

    /// The centre.
    pub fn center(&self) -> Point3<f64> {
        self.center
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl SmoothConvex for Sphere {
    fn evaluate(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let d = x - self.center.coords;
        let r = self.radius;
        (
            (d.norm_squared() - r * r) / (2.0 * r),
            d / r,
            Matrix3::identity() / r,
        )
    }
    fn interior_point(&self) -> Point3<f64> {
        self.center
    }
    fn size(&self) -> f64 {
        self.radius
    }
}

/// An ellipsoid `|D^-1 Q^T (x - c)| <= 1`, `D = diag(semi_axes)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    center: Point3<f64>,
    rotation: Rotation3<f64>,
    semi_axes: Vector3<f64>,
    /// `Q D^-2 Q^T r_min`: the (constant) Hessian.
    hess: Matrix3<f64>,
    rmin: f64,
}

impl Ellipsoid {
    /// An ellipsoid with centre `center`, axes the columns of `rotation`
    /// and semi-axes `semi_axes > 0`.
    pub fn new(
        center: Point3<f64>,
        rotation: Rotation3<f64>,
        semi_axes: Vector3<f64>,
    ) -> Result<Ellipsoid> {
        for c in 0..3 {
            check_finite(|| format!("ellipsoid center coordinate {c}"), center[c])?;
            let r = semi_axes[c];
            if !(r.is_finite() && r > 0.0) {
                return Err(GeometryError::InvalidParameter {
                    what: format!("ellipsoid semi-axis {c} is {r}, must be positive and finite"),
                });
            }
        }
        if !rotation.matrix().iter().all(|v| v.is_finite()) {
            return Err(GeometryError::NonFinite {
                what: "ellipsoid rotation".into(),
                value: f64::NAN,
            });
        }
        let rmin = semi_axes.min();
        let dinv2 = Matrix3::from_diagonal(&semi_axes.map(|r| 1.0 / (r * r)));
        let q = rotation.matrix();
        let hess = q * dinv2 * q.transpose() * rmin;
        Ok(Ellipsoid {
            center,
            rotation,
            semi_axes,
            hess,
            rmin,
        })
    }

    /// The centre.
    pub fn center(&self) -> Point3<f64> {
        self.center
    }

    /// The semi-axes.
    pub fn semi_axes(&self) -> Vector3<f64> {
        self.semi_axes
    }

    /// The axes' rotation.
    pub fn rotation(&self) -> Rotation3<f64> {
        self.rotation
    }
}

impl SmoothConvex for Ellipsoid {
    fn evaluate(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let d = x - self.center.coords;
        let hd = self.hess * d;
        (0.5 * (d.dot(&hd) - self.rmin), hd, self.hess)
    }
    fn interior_point(&self) -> Point3<f64> {
        self.center
    }
    fn size(&self) -> f64 {
        self.semi_axes.max()
    }
}

impl GenericShape for Sphere {
    fn value_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> T {
        let d = x - self.center.coords.map(|v| T::from(v));
        let r = T::from(self.radius);
        (d.norm_squared() - r * r) / (r + r)
    }
    fn gradient_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> Vector3<T> {
        (x - self.center.coords.map(|v| T::from(v))) / T::from(self.radius)
    }
}

impl GenericShape for Ellipsoid {
    fn value_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> T {
        let d = x - self.center.coords.map(|v| T::from(v));
        let hd = self.hess.map(|v| T::from(v)) * d;
        (d.dot(&hd) - T::from(self.rmin)) * T::from(0.5)
    }
    fn gradient_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> Vector3<T> {
        let d = x - self.center.coords.map(|v| T::from(v));
        self.hess.map(|v| T::from(v)) * d
    }
}
