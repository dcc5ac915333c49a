//! Rigid transforms `x -> R x + p`, generic over the scalar.
//!
//! A [`Transform`] holds a rotation matrix and a translation. Composition is
//! `(a * b)(x) = a(b(x))`: `R = Ra Rb`, `p = Ra pb + pa`. URDF origins are
//! `(xyz, rpy)` with `R = Rz(yaw) Ry(pitch) Rx(roll)`, the same convention as
//! the free bodies of the scene files.

use nalgebra::{Matrix3, Point3, RealField, Vector3};

/// A rigid transform: rotation matrix and translation.
///
/// ```
/// use mott_kinematics::Transform;
/// let t = Transform::from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// let p = t.transform_point(&nalgebra::Point3::new(1.0, 0.0, 0.0));
/// assert!((p - nalgebra::Point3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T: RealField + Copy = f64> {
    /// The rotation matrix (columns: the frame's axes in the outer frame).
    pub rotation: Matrix3<T>,
    /// The frame's origin in the outer frame.
    pub translation: Vector3<T>,
}

impl<T: RealField + Copy> Default for Transform<T> {
    fn default() -> Self {
        Self::identity()
    }
}

impl<T: RealField + Copy> Transform<T> {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A transform from its parts (the rotation is not checked).
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<T>) -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation,
        }
    }

    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` and the translation `xyz`.
    pub fn from_xyz_rpy(xyz: [T; 3], rpy: [T; 3]) -> Self {
        Self {
            rotation: rpy_matrix(rpy[0], rpy[1], rpy[2]),
            translation: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// The composition `self * other` (apply `other` first).
    #[inline]
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// `R x + p`.
    #[inline]
    pub fn transform_point(&self, x: &Point3<T>) -> Point3<T> {
        Point3::from(self.rotation * x.coords + self.translation)
    }

    /// `R d`.
    #[inline]
    pub fn transform_vector(&self, d: &Vector3<T>) -> Vector3<T> {
        self.rotation * d
    }
}

impl Transform<f64> {
    /// Into another scalar type (used to lift the model's constants into the
    /// scalar of a forward kinematics evaluation).
    #[inline]
    pub fn lift<U: RealField + Copy>(&self) -> Transform<U> {
        Transform {
            rotation: self.rotation.map(nalgebra::convert::<f64, U>),
            translation: self.translation.map(nalgebra::convert::<f64, U>),
        }
    }

    /// Roll, pitch, yaw of the rotation (`R = Rz(yaw) Ry(pitch) Rx(roll)`),
    /// with pitch in `[-pi/2, pi/2]`.
    pub fn rpy(&self) -> [f64; 3] {
        let r = &self.rotation;
        let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        if r[(2, 0)].abs() < 1.0 - 1e-12 {
            [
                r[(2, 1)].atan2(r[(2, 2)]),
                pitch,
                r[(1, 0)].atan2(r[(0, 0)]),
            ]
        } else {
            // Gimbal lock: put everything into yaw.
            [0.0, pitch, (-r[(0, 1)]).atan2(r[(1, 1)])]
        }
    }

    /// Conversion to the geometry crate's pose (the rotation is
    /// re-orthonormalized only if it drifted by more than 1e-9).
    pub fn to_pose(&self) -> mott_geometry::Pose {
        let r = self.rotation;
        let ortho = (r.transpose() * r - Matrix3::identity()).amax() < 1e-9;
        let rot = if ortho {
            nalgebra::Rotation3::from_matrix_unchecked(r)
        } else {
            nalgebra::Rotation3::from_matrix(&r)
        };
        mott_geometry::Pose::new(rot, self.translation)
    }

    /// From the geometry crate's pose.
    pub fn from_pose(pose: &mott_geometry::Pose) -> Self {
        Transform::new(*pose.rotation.matrix(), pose.translation)
    }

    /// Conversion to nalgebra's isometry (quaternion rotation).
    pub fn to_isometry(&self) -> nalgebra::Isometry3<f64> {
        let rot = nalgebra::Rotation3::from_matrix(&self.rotation);
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::from(self.translation),
            nalgebra::UnitQuaternion::from_rotation_matrix(&rot),
        )
    }
}

impl<T: RealField + Copy> std::ops::Mul for Transform<T> {
    type Output = Transform<T>;
    fn mul(self, rhs: Self) -> Self {
        self.compose(&rhs)
    }
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_matrix<T: RealField + Copy>(roll: T, pitch: T, yaw: T) -> Matrix3<T> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The rotation by `angle` about the unit `axis` (Rodrigues' formula,
/// `I + sin K + (1 - cos) K^2` with `K = [axis]x`).
pub fn axis_angle_matrix<T: RealField + Copy>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
    let k = axis.cross_matrix();
    Matrix3::identity() + k * s + k * k * (T::one() - c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rpy_round_trip_and_order() {
        let t = Transform::from_xyz_rpy([0.0, 0.0, 0.0], [0.3, -0.4, 1.2]);
        let [r, p, y] = t.rpy();
        assert_relative_eq!(r, 0.3, epsilon = 1e-12);
        assert_relative_eq!(p, -0.4, epsilon = 1e-12);
        assert_relative_eq!(y, 1.2, epsilon = 1e-12);
        let rz = axis_angle_matrix(&Vector3::z(), 1.2);
        let ry = axis_angle_matrix(&Vector3::y(), -0.4);
        let rx = axis_angle_matrix(&Vector3::x(), 0.3);
        assert_relative_eq!(t.rotation, rz * ry * rx, epsilon = 1e-12);
    }

    #[test]
    fn inverse_composes_to_identity() {
        let t = Transform::from_xyz_rpy([0.1, -2.0, 0.5], [0.3, -0.4, 1.2]);
        let i = t.compose(&t.inverse());
        assert_relative_eq!(i.rotation, Matrix3::identity(), epsilon = 1e-12);
        assert_relative_eq!(i.translation, Vector3::zeros(), epsilon = 1e-12);
    }
}
