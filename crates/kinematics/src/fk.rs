//! Forward kinematics, written once over the scalar type.
//!
//! For each link `l` with parent link `p` and parent joint `j`:
//!
//! ```text
//! X_world(l) = X_world(p) * origin(j) * motion(j, theta_j)
//! theta_j    = multiplier_j * q[variable_j] + offset_j
//! motion     = rotation by theta about the axis   (revolute, continuous)
//!            | translation by theta along the axis (prismatic)
//!            | identity                            (fixed)
//! ```
//!
//! Roots sit at their `root_pose`. With `T = f64` this is plain forward
//! kinematics; with a dual number type of `num-dual` (which implements
//! [`nalgebra::RealField`]) the same code carries exact first and second
//! derivatives.

use nalgebra::{Matrix3, RealField, Vector3};

use crate::Transform;
use crate::error::{KinematicsError, Result};
use crate::model::{AxisClass, JointId, JointKind, LinkId, Model};

/// `r * Rot(axis, theta)` for a canonical axis `sign * e_i`, by mixing the
/// columns of `r`; otherwise by Rodrigues' formula.
#[inline(always)]
fn rotate_by<T: RealField + Copy>(
    r: &Matrix3<T>,
    class: AxisClass,
    axis: &Vector3<f64>,
    theta: T,
) -> Matrix3<T> {
    match class {
        AxisClass::Canonical(i, sign) => {
            let (s, c) = theta.sin_cos();
            let s = if sign < 0.0 { -s } else { s };
            // Rotating about e_i mixes the other two columns (a, b) in their
            // plane: R e_a -> c a + s b, R e_b -> -s a + c b, with (a, b) =
            // (y, z), (z, x), (x, y) for the axes x, y, z. Each arm builds the
            // whole matrix (no copy-then-overwrite: that stalls on store
            // forwarding).
            let c0 = r.column(0).into_owned();
            let c1 = r.column(1).into_owned();
            let c2 = r.column(2).into_owned();
            match i {
                0 => Matrix3::from_columns(&[c0, c1 * c + c2 * s, c2 * c - c1 * s]),
                1 => Matrix3::from_columns(&[c0 * c - c2 * s, c1, c2 * c + c0 * s]),
                _ => Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2]),
            }
        }
        AxisClass::General => {
            let ax = axis.map(nalgebra::convert::<f64, T>);
            r * crate::transform::axis_angle_matrix(&ax, theta)
        }
    }
}

impl Model {
    /// The core pass: fills `poses` (one per link) and calls `on_joint(j,
    /// frame)` with the world frame of every joint `j` (parent pose times
    /// origin, before the joint's motion).
    #[inline(always)]
    pub(crate) fn fk_core<T: RealField + Copy>(
        &self,
        q: &[T],
        poses: &mut [Transform<T>],
        mut on_joint: impl FnMut(JointId, &Transform<T>),
    ) {
        // The pose of the previous link, kept in a local: in a chain the
        // parent is usually the previous link, and reading it back from
        // `poses` right after writing it stalls on store forwarding.
        let mut last = Transform::identity();
        for l in 0..self.links.len() {
            let link = &self.links[l];
            let Some(ji) = link.parent_joint else {
                last = link.root_pose.lift();
                poses[l] = last;
                continue;
            };
            let joint = &self.joints[ji];
            let parent = if joint.parent + 1 == l {
                last
            } else {
                poses[joint.parent]
            };
            let frame = parent.compose(&joint.origin.lift());
            on_joint(ji, &frame);
            last = match joint.drive {
                None => frame,
                Some(d) => {
                    let theta = q[d.variable] * nalgebra::convert::<f64, T>(d.multiplier)
                        + nalgebra::convert::<f64, T>(d.offset);
                    if joint.kind == JointKind::Prismatic {
                        let axis = joint.axis.map(nalgebra::convert::<f64, T>);
                        Transform {
                            rotation: frame.rotation,
                            translation: frame.translation + frame.rotation * (axis * theta),
                        }
                    } else {
                        Transform {
                            rotation: rotate_by(
                                &frame.rotation,
                                self.axis_class[ji],
                                &joint.axis,
                                theta,
                            ),
                            translation: frame.translation,
                        }
                    }
                }
            };
            poses[l] = last;
        }
    }

    /// The world pose of every link (indexed by [`LinkId`]) at `q`, for any
    /// scalar type (`f64`, or dual numbers for automatic derivatives).
    ///
    /// ```
    /// # use mott_kinematics::{ModelBuilder};
    /// let mut b = ModelBuilder::new();
    /// b.add_link("world");
    /// b.add_free_body("book", "world", vec![]);
    /// let m = b.build().unwrap();
    /// let q = [1.0, 2.0, 3.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2];
    /// let poses = m.forward_kinematics(&q).unwrap();
    /// let book = &poses[m.link_id("book").unwrap()];
    /// assert!((book.translation - nalgebra::Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
    /// assert!((book.rotation[(1, 0)] - 1.0).abs() < 1e-12); // x axis now along +y
    /// ```
    pub fn forward_kinematics<T: RealField + Copy>(&self, q: &[T]) -> Result<Vec<Transform<T>>> {
        let mut poses = vec![Transform::identity(); self.links.len()];
        self.forward_kinematics_into(q, &mut poses)?;
        Ok(poses)
    }

    /// [`Model::forward_kinematics`] into a slice of length
    /// [`Model::num_links`] (no allocation).
    pub fn forward_kinematics_into<T: RealField + Copy>(
        &self,
        q: &[T],
        poses: &mut [Transform<T>],
    ) -> Result<()> {
        self.check_q_len(q.len())?;
        if poses.len() != self.links.len() {
            return Err(KinematicsError::Dimension {
                what: "pose buffer",
                expected: self.links.len().to_string(),
                got: poses.len().to_string(),
            });
        }
        self.fk_core(q, poses, |_, _| {});
        Ok(())
    }

    /// The world pose of one link at `q`.
    pub fn link_pose<T: RealField + Copy>(&self, q: &[T], link: LinkId) -> Result<Transform<T>> {
        let poses = self.forward_kinematics(q)?;
        poses
            .get(link)
            .copied()
            .ok_or_else(|| KinematicsError::Dimension {
                what: "link id",
                expected: format!("< {}", self.links.len()),
                got: link.to_string(),
            })
    }
}
