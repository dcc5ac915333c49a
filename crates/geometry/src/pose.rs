//! Rigid poses: a rotation and a translation.
//!
//! A [`Pose`] maps body-frame points `p` to world points `R p + t`. Free
//! bodies use roll-pitch-yaw coordinates `q = [x, y, z, roll, pitch, yaw]`
//! with `R = Rz(yaw) * Ry(pitch) * Rx(roll)` (Drake's `RollPitchYaw`).
//! [`rpy_rotation`] is generic over [`nalgebra::RealField`] so that dual
//! numbers (num-dual) give exact derivatives of a pose.
//!
//! ```
//! use mott_geometry::Pose;
//! use nalgebra::{Point3, Vector3};
//! // a quarter turn about z, then a shift along x
//! let pose = Pose::from_xyz_rpy(1.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
//! let p = pose.transform_point(&Point3::new(1.0, 0.0, 0.0));
//! assert!((p - Point3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
//! let back = pose.inverse_transform_point(&p);
//! assert!((back - Point3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
//! assert!((pose.transform_vector(&Vector3::x()) - Vector3::y()).norm() < 1e-12);
//! ```

use nalgebra::{Matrix3, Point3, RealField, Rotation3, Vector3};

/// The rotation `Rz(yaw) * Ry(pitch) * Rx(roll)`, over any real field
/// (`f64`, or num-dual's dual numbers for exact derivatives).
pub fn rpy_rotation<T: RealField + Copy>(roll: T, pitch: T, yaw: T) -> Matrix3<T> {
    let (sr, cr) = (roll.sin(), roll.cos());
    let (sp, cp) = (pitch.sin(), pitch.cos());
    let (sy, cy) = (yaw.sin(), yaw.cos());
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

/// A rigid transform `p -> R p + t` from a body frame to the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// The rotation `R` (body axes in world coordinates, as columns).
    pub rotation: Rotation3<f64>,
    /// The translation `t` (body origin in world coordinates).
    pub translation: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::identity()
    }
}

impl Pose {
    /// The identity pose.
    pub fn identity() -> Self {
        Pose {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pose from its rotation and translation.
    pub fn new(rotation: Rotation3<f64>, translation: Vector3<f64>) -> Self {
        Pose {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Pose {
            rotation: Rotation3::identity(),
            translation,
        }
    }

    /// The pose with position `(x, y, z)` and rotation
    /// `Rz(yaw) * Ry(pitch) * Rx(roll)`.
    pub fn from_xyz_rpy(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Self {
        Pose {
            rotation: Rotation3::from_matrix_unchecked(rpy_rotation(roll, pitch, yaw)),
            translation: Vector3::new(x, y, z),
        }
    }

    /// [`Pose::from_xyz_rpy`] from the 6 coordinates `[x, y, z, roll, pitch, yaw]`.
    pub fn from_coordinates(q: &[f64; 6]) -> Self {
        Self::from_xyz_rpy(q[0], q[1], q[2], q[3], q[4], q[5])
    }

    /// The coordinates `[x, y, z, roll, pitch, yaw]` of this pose
    /// (pitch in `[-pi/2, pi/2]`).
    pub fn to_coordinates(&self) -> [f64; 6] {
        let (roll, pitch, yaw) = self.rotation.euler_angles();
        let t = self.translation;
        [t.x, t.y, t.z, roll, pitch, yaw]
    }

    /// The rotation matrix `R`.
    pub fn rotation_matrix(&self) -> &Matrix3<f64> {
        self.rotation.matrix()
    }

    /// `R p + t`.
    pub fn transform_point(&self, p: &Point3<f64>) -> Point3<f64> {
        self.rotation * p + self.translation
    }

    /// `R v`.
    pub fn transform_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v
    }

    /// `R^T (p - t)`: a world point in body coordinates.
    pub fn inverse_transform_point(&self, p: &Point3<f64>) -> Point3<f64> {
        self.rotation.inverse() * (p - self.translation)
    }

    /// `R^T v`: a world vector in body coordinates.
    pub fn inverse_transform_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse() * v
    }

    /// The inverse pose.
    pub fn inverse(&self) -> Pose {
        let r = self.rotation.inverse();
        Pose {
            rotation: r,
            translation: -(r * self.translation),
        }
    }

    /// `self * other`: first `other`, then `self`.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// As a nalgebra isometry.
    pub fn to_isometry(&self) -> nalgebra::Isometry3<f64> {
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::from(self.translation),
            nalgebra::UnitQuaternion::from_rotation_matrix(&self.rotation),
        )
    }

    /// From a nalgebra isometry.
    pub fn from_isometry(iso: &nalgebra::Isometry3<f64>) -> Pose {
        Pose {
            rotation: iso.rotation.to_rotation_matrix(),
            translation: iso.translation.vector,
        }
    }

    /// Whether all 12 numbers are finite.
    pub fn is_finite(&self) -> bool {
        self.translation.iter().all(|v| v.is_finite())
            && self.rotation.matrix().iter().all(|v| v.is_finite())
    }
}

impl std::ops::Mul for Pose {
    type Output = Pose;
    fn mul(self, rhs: Pose) -> Pose {
        self.compose(&rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_axis_products() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let m = rpy_rotation(r, p, y);
        let expect = Rotation3::from_axis_angle(&Vector3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r);
        assert!((m - expect.matrix()).norm() < 1e-14);
        let pose = Pose::from_xyz_rpy(1.0, 2.0, 3.0, r, p, y);
        let q = pose.to_coordinates();
        let back = Pose::from_coordinates(&q);
        assert!((back.rotation.matrix() - pose.rotation.matrix()).norm() < 1e-12);
        let iso = Pose::from_isometry(&pose.to_isometry());
        assert!((iso.rotation.matrix() - pose.rotation.matrix()).norm() < 1e-12);
        assert!((iso.translation - pose.translation).norm() < 1e-15);
        let id = pose.compose(&pose.inverse());
        assert!((id.rotation.matrix() - Matrix3::identity()).norm() < 1e-12);
        assert!(id.translation.norm() < 1e-12);
    }
}
