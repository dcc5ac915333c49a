//! Ground truth: the exact signed distance between two posed polytopes.
//!
//! `phi` is the distance when the polytopes are apart and minus the
//! penetration depth (the shortest translation that separates them) when
//! they overlap. It is computed by parry's GJK (apart) and EPA (overlap)
//! on the exact polytopes, and comes with witness points `x_i`, `x_j` (in
//! the world frame, on each boundary) and the unit normal `a` from body
//! `i` toward body `j`, so that `x_j - x_i = phi a` as in the MOTT
//! conditions. The crate's tests check it against an independent QP
//! (apart) and the separating-axis theorem (overlap).
//!
//! ```
//! use mott_geometry::{Polytope, Pose, polytope_distance};
//! use nalgebra::Vector3;
//! let cube = Polytope::cuboid(Vector3::new(0.5, 0.5, 0.5))?;
//! let apart = polytope_distance(&cube, &Pose::identity(), &cube,
//!     &Pose::from_xyz_rpy(1.5, 0.0, 0.0, 0.0, 0.0, 0.0))?;
//! assert!((apart.phi - 0.5).abs() < 1e-9);
//! assert!((apart.normal - Vector3::x()).norm() < 1e-9);
//! let overlap = polytope_distance(&cube, &Pose::identity(), &cube,
//!     &Pose::from_xyz_rpy(0.8, 0.1, 0.0, 0.0, 0.0, 0.0))?;
//! assert!((overlap.phi + 0.2).abs() < 1e-9);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::error::{GeometryError, Result};
use crate::polytope::Polytope;
use crate::pose::Pose;
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// The exact signed distance between two polytopes and its witnesses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedDistance {
    /// Distance (positive, apart) or minus the penetration depth.
    pub phi: f64,
    /// Witness point on body `i` (world frame).
    pub point_i: Point3<f64>,
    /// Witness point on body `j` (world frame).
    pub point_j: Point3<f64>,
    /// Unit normal from `i` toward `j` (world frame).
    pub normal: Vector3<f64>,
}

/// Converts a pose to parry's (glam) pose.
pub fn to_parry_pose(pose: &Pose) -> parry3d_f64::math::Pose {
    let q = UnitQuaternion::from_rotation_matrix(&pose.rotation);
    let c = q.coords; // (i, j, k, w)
    let rot = parry3d_f64::math::Rot3::from_xyzw(c[0], c[1], c[2], c[3]);
    let t = pose.translation;
    parry3d_f64::math::Pose::from_parts(parry3d_f64::math::Vector::new(t.x, t.y, t.z), rot)
}

/// The exact signed distance between `poly_i` at `pose_i` and `poly_j` at
/// `pose_j` (body-frame polytopes, world poses).
pub fn polytope_distance(
    poly_i: &Polytope,
    pose_i: &Pose,
    poly_j: &Polytope,
    pose_j: &Pose,
) -> Result<SignedDistance> {
    if !pose_i.is_finite() || !pose_j.is_finite() {
        return Err(GeometryError::NonFinite {
            what: "pose of a body in the exact distance query".into(),
            value: f64::NAN,
        });
    }
    let pi = to_parry_pose(pose_i);
    let pj = to_parry_pose(pose_j);
    let c = parry3d_f64::query::contact(
        &pi,
        poly_i.parry_shape(),
        &pj,
        poly_j.parry_shape(),
        f64::MAX,
    )
    .map_err(|e| GeometryError::ExactDistance(format!("{e:?}")))?
    .ok_or_else(|| {
        GeometryError::ExactDistance("no contact returned with infinite prediction".into())
    })?;
    let p = |v: parry3d_f64::math::Vector| Point3::new(v.x, v.y, v.z);
    let n = Vector3::new(c.normal1.x, c.normal1.y, c.normal1.z);
    Ok(SignedDistance {
        phi: c.dist,
        point_i: p(c.point1),
        point_j: p(c.point2),
        normal: n,
    })
}
