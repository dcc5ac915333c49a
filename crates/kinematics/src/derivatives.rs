//! The fast `f64` path: a preallocated [`Workspace`] with every link's world
//! pose and every joint's world axis and origin, and from them, in closed
//! form, Jacobians and second derivatives.
//!
//! # The formulas
//!
//! Let the moving joints between a link and its root be `1..K` (root first),
//! joint `k` with value `theta_k = m_k q[v_k] + c_k`, world unit axis `w_k`
//! and world origin `o_k` (both depend on the joints upstream of `k`). For a
//! body-fixed point with world position `X` and a body-fixed direction with
//! world value `D = R d`, define the column `J_k`:
//!
//! ```text
//!            revolute k      prismatic k
//! point:     w_k x (X - o_k)  w_k
//! direction: w_k x D          0
//! ```
//!
//! Then `dX/dtheta_k = J_k`, and for `m` upstream of or equal to `k`
//!
//! ```text
//! d2X / dtheta_m dtheta_k = w_m x J_k   if m is revolute,   0 if m is prismatic.
//! ```
//!
//! (Rotating about joint `m` turns `w_k`, `o_k`, `X` and `D` rigidly about
//! `(w_m, o_m)`: `dw_k/dtheta_m = w_m x w_k` and `d(X - o_k)/dtheta_m = w_m x
//! (X - o_k)`, and by the Jacobi identity `(w_m x w_k) x r + w_k x (w_m x r) =
//! w_m x (w_k x r)`. A prismatic joint translates everything downstream,
//! which changes neither axes nor differences of points nor directions.) The
//! matrix is symmetric; entries with `m` downstream of `k` follow by
//! symmetry. Since `theta` is affine in `q`,
//!
//! ```text
//! dX/dq_a          = sum_{k: v_k = a} m_k J_k
//! d2X/dq_a dq_b    = sum_{m: v_m = a} sum_{k: v_k = b} m_m m_k d2X/dtheta_m dtheta_k
//! ```
//!
//! and the contraction with a world vector `lambda` that the Hessian of a
//! Lagrangian needs is `S_ab = sum_c lambda_c d2X_c/dq_a dq_b`, where each term
//! is `lambda . (w_m x J_k) = J_k . (lambda x w_m)`.
//!
//! The frame Jacobian of a link is `6 x n`: rows 0-2 the angular velocity
//! (`w_k` per revolute joint), rows 3-5 the velocity of the link origin
//! (the point `J_k` at `X` = link origin), both in world coordinates.

use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Point3, Vector3};

use crate::Transform;
use crate::error::{KinematicsError, Result};
use crate::model::{AxisClass, JointId, JointKind, LinkId, Model};

/// Preallocated results of [`Model::update`]: link poses, joint axes and
/// origins at one `q`. Make one per model (and per thread).
#[derive(Clone, Debug)]
pub struct Workspace {
    poses: Vec<Transform<f64>>,
    axes: Vec<Vector3<f64>>,
    origins: Vec<Vector3<f64>>,
}

/// One moving joint on the chain of a link, at the workspace's `q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainJoint {
    /// The joint.
    pub joint: JointId,
    /// Its kind (never fixed).
    pub kind: JointKind,
    /// The index in `q` of the variable that drives it.
    pub variable: usize,
    /// `d theta / d q[variable]` (1, or the mimic multiplier).
    pub multiplier: f64,
    /// The world unit axis.
    pub axis: Vector3<f64>,
    /// The world origin of the joint frame.
    pub origin: Vector3<f64>,
}

impl Workspace {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        Workspace {
            poses: vec![Transform::identity(); model.num_links()],
            axes: vec![Vector3::zeros(); model.joints().len()],
            origins: vec![Vector3::zeros(); model.joints().len()],
        }
    }
    /// The world pose of `link` at the last update.
    #[inline]
    pub fn pose(&self, link: LinkId) -> &Transform<f64> {
        &self.poses[link]
    }
    /// The world poses of all links at the last update.
    pub fn poses(&self) -> &[Transform<f64>] {
        &self.poses
    }
    /// The world unit axis of `joint` at the last update.
    #[inline]
    pub fn joint_axis(&self, joint: JointId) -> &Vector3<f64> {
        &self.axes[joint]
    }
    /// The world origin of the frame of `joint` at the last update.
    #[inline]
    pub fn joint_origin(&self, joint: JointId) -> &Vector3<f64> {
        &self.origins[joint]
    }
}

fn shape_error(
    what: &'static str,
    expected: (usize, usize),
    got: (usize, usize),
) -> KinematicsError {
    KinematicsError::Dimension {
        what,
        expected: format!("{}x{}", expected.0, expected.1),
        got: format!("{}x{}", got.0, got.1),
    }
}

impl Model {
    /// Runs forward kinematics at `q` into `ws`: every link's world pose,
    /// every joint's world axis and origin. No allocation.
    pub fn update(&self, ws: &mut Workspace, q: &[f64]) -> Result<()> {
        self.check_q_len(q.len())?;
        if ws.poses.len() != self.links.len() || ws.axes.len() != self.joints.len() {
            return Err(KinematicsError::Dimension {
                what: "workspace (links, joints)",
                expected: format!("({}, {})", self.links.len(), self.joints.len()),
                got: format!("({}, {})", ws.poses.len(), ws.axes.len()),
            });
        }
        let Workspace {
            poses,
            axes,
            origins,
        } = ws;
        let joints = &self.joints;
        let classes = &self.axis_class;
        self.fk_core(q, poses, |j, frame| {
            if joints[j].drive.is_none() {
                return;
            }
            origins[j] = frame.translation;
            axes[j] = match classes[j] {
                AxisClass::Canonical(i, sign) => frame.rotation.column(i) * sign,
                AxisClass::General => frame.rotation * joints[j].axis,
            };
        });
        Ok(())
    }

    /// Checks that `ws` was made for this model and `link` exists.
    fn check_ws_link(&self, ws: &Workspace, link: LinkId) -> Result<()> {
        if ws.poses.len() != self.links.len() || ws.axes.len() != self.joints.len() {
            return Err(KinematicsError::Dimension {
                what: "workspace (links, joints)",
                expected: format!("({}, {})", self.links.len(), self.joints.len()),
                got: format!("({}, {})", ws.poses.len(), ws.axes.len()),
            });
        }
        if link >= self.links.len() {
            return Err(KinematicsError::Dimension {
                what: "link id",
                expected: format!("< {}", self.links.len()),
                got: link.to_string(),
            });
        }
        Ok(())
    }

    /// The moving joints between `link` and its root (root first), with
    /// their world axes and origins from `ws`. Panics if `link` is out of
    /// range or `ws` belongs to another model (like slice indexing).
    pub fn chain_joints<'a>(
        &'a self,
        ws: &'a Workspace,
        link: LinkId,
    ) -> impl Iterator<Item = ChainJoint> + 'a {
        self.chain(link).iter().map(move |&j| {
            let joint = &self.joints[j];
            let d = joint.drive.expect("chain joints are moving");
            ChainJoint {
                joint: j,
                kind: joint.kind,
                variable: d.variable,
                multiplier: d.multiplier,
                axis: ws.axes[j],
                origin: ws.origins[j],
            }
        })
    }

    /// The `6 x n` geometric Jacobian of `link` (rows 0-2 angular velocity,
    /// rows 3-5 velocity of the link origin, world coordinates) into `out`.
    pub fn frame_jacobian(
        &self,
        ws: &Workspace,
        link: LinkId,
        out: &mut Matrix6xX<f64>,
    ) -> Result<()> {
        self.check_ws_link(ws, link)?;
        let n = self.num_variables();
        if out.ncols() != n {
            return Err(shape_error("frame Jacobian", (6, n), (6, out.ncols())));
        }
        // Column-major 6 x n: column v is data[6 v .. 6 v + 6].
        let data = out.as_mut_slice();
        data.fill(0.0);
        let p = ws.poses[link].translation;
        for &j in self.chain(link) {
            let joint = &self.joints[j];
            let Some(d) = joint.drive else { continue };
            let w = ws.axes[j] * d.multiplier;
            let col = &mut data[6 * d.variable..6 * d.variable + 6];
            if joint.kind == JointKind::Prismatic {
                col[3] += w.x;
                col[4] += w.y;
                col[5] += w.z;
            } else {
                let v = w.cross(&(p - ws.origins[j]));
                col[0] += w.x;
                col[1] += w.y;
                col[2] += w.z;
                col[3] += v.x;
                col[4] += v.y;
                col[5] += v.z;
            }
        }
        Ok(())
    }

    /// The `3 x n` Jacobian of the body-fixed point `point` (link
    /// coordinates) of `link`: `d X / d q`.
    pub fn point_jacobian(
        &self,
        ws: &Workspace,
        link: LinkId,
        point: &Point3<f64>,
        out: &mut Matrix3xX<f64>,
    ) -> Result<()> {
        self.check_ws_link(ws, link)?;
        let x = ws.poses[link].transform_point(point).coords;
        self.column_jacobian(ws, link, out, |kind, w, o| {
            if kind == JointKind::Prismatic {
                *w
            } else {
                w.cross(&(x - o))
            }
        })
    }

    /// The `3 x n` Jacobian of the body-fixed direction `dir` (link
    /// coordinates) of `link`: `d (R d) / d q`.
    pub fn direction_jacobian(
        &self,
        ws: &Workspace,
        link: LinkId,
        dir: &Vector3<f64>,
        out: &mut Matrix3xX<f64>,
    ) -> Result<()> {
        self.check_ws_link(ws, link)?;
        let dw = ws.poses[link].rotation * dir;
        self.column_jacobian(ws, link, out, |kind, w, _| {
            if kind == JointKind::Prismatic {
                Vector3::zeros()
            } else {
                w.cross(&dw)
            }
        })
    }

    #[inline(always)]
    fn column_jacobian(
        &self,
        ws: &Workspace,
        link: LinkId,
        out: &mut Matrix3xX<f64>,
        column: impl Fn(JointKind, &Vector3<f64>, &Vector3<f64>) -> Vector3<f64>,
    ) -> Result<()> {
        let n = self.num_variables();
        if out.ncols() != n {
            return Err(shape_error("point Jacobian", (3, n), (3, out.ncols())));
        }
        let data = out.as_mut_slice();
        data.fill(0.0);
        for &j in self.chain(link) {
            let joint = &self.joints[j];
            let Some(d) = joint.drive else { continue };
            let c = column(joint.kind, &ws.axes[j], &ws.origins[j]) * d.multiplier;
            let col = &mut data[3 * d.variable..3 * d.variable + 3];
            col[0] += c.x;
            col[1] += c.y;
            col[2] += c.z;
        }
        Ok(())
    }

    /// `S = sum_c lambda_c d2X_c / dq dq` (`n x n`, symmetric) for the
    /// body-fixed point `point` of `link`, into `out` (overwritten).
    pub fn point_hessian_contraction(
        &self,
        ws: &Workspace,
        link: LinkId,
        point: &Point3<f64>,
        lambda: &Vector3<f64>,
        out: &mut DMatrix<f64>,
    ) -> Result<()> {
        self.check_ws_link(ws, link)?;
        let x = ws.poses[link].transform_point(point).coords;
        self.hessian_contraction(ws, link, lambda, out, |kind, w, o| {
            if kind == JointKind::Prismatic {
                *w
            } else {
                w.cross(&(x - o))
            }
        })
    }

    /// `S = sum_c lambda_c d2D_c / dq dq` (`n x n`, symmetric) for the
    /// body-fixed direction `dir` of `link` (`D = R dir`), into `out`.
    pub fn direction_hessian_contraction(
        &self,
        ws: &Workspace,
        link: LinkId,
        dir: &Vector3<f64>,
        lambda: &Vector3<f64>,
        out: &mut DMatrix<f64>,
    ) -> Result<()> {
        self.check_ws_link(ws, link)?;
        let dw = ws.poses[link].rotation * dir;
        self.hessian_contraction(ws, link, lambda, out, |kind, w, _| {
            if kind == JointKind::Prismatic {
                Vector3::zeros()
            } else {
                w.cross(&dw)
            }
        })
    }

    #[inline(always)]
    fn hessian_contraction(
        &self,
        ws: &Workspace,
        link: LinkId,
        lambda: &Vector3<f64>,
        out: &mut DMatrix<f64>,
        column: impl Fn(JointKind, &Vector3<f64>, &Vector3<f64>) -> Vector3<f64>,
    ) -> Result<()> {
        let n = self.num_variables();
        if out.nrows() != n || out.ncols() != n {
            return Err(shape_error("Hessian contraction", (n, n), out.shape()));
        }
        out.as_mut_slice().fill(0.0);
        let chain = self.chain(link);
        for (ik, &k) in chain.iter().enumerate() {
            let jk = &self.joints[k];
            let Some(dk) = jk.drive else { continue };
            let col_k = column(jk.kind, &ws.axes[k], &ws.origins[k]);
            for &m in &chain[..=ik] {
                let jm = &self.joints[m];
                if !jm.kind.is_rotational() {
                    continue;
                }
                let Some(dm) = jm.drive else { continue };
                // lambda . (w_m x J_k) = J_k . (lambda x w_m)
                let h = col_k.dot(&lambda.cross(&ws.axes[m])) * dm.multiplier * dk.multiplier;
                out[(dm.variable, dk.variable)] += h;
                if m != k {
                    out[(dk.variable, dm.variable)] += h;
                }
            }
        }
        Ok(())
    }
}
