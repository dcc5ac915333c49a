//! Kinematic trees loaded from URDF, forward kinematics generic over the
//! scalar type, closed-form Jacobians and second derivatives, collision
//! geometry of the links, joint limits.
//!
//! - [`UrdfLoader`] reads a URDF (urdf-rs) into a [`Model`]; mesh paths are
//!   resolved relative to the file or through a package search path
//!   (`MOTT_PACKAGE_PATH`).
//! - [`ModelBuilder`] makes a [`Model`] in code, including free bodies
//!   (six variables `x y z roll pitch yaw`) and whole robots under a name
//!   prefix, so that robots and free bodies share one forest and one joint
//!   vector `q`.
//! - [`Model::forward_kinematics`] is written once for any
//!   `T: nalgebra::RealField + Copy`: with the dual numbers of `num-dual`
//!   it yields exact first and second derivatives.
//! - [`Model::update`] is the allocation-free `f64` path: it fills a
//!   [`Workspace`] with every link's pose and every joint's world axis and
//!   origin; [`Model::frame_jacobian`], [`Model::point_jacobian`],
//!   [`Model::direction_jacobian`], [`Model::point_hessian_contraction`]
//!   and [`Model::direction_hessian_contraction`] follow from it in closed
//!   form (formulas in [`derivatives`]).
//!
//! ```
//! use mott_kinematics::{ModelBuilder, Workspace};
//! use nalgebra::{Matrix6xX, Point3};
//! let mut b = ModelBuilder::new();
//! b.add_link("world");
//! b.add_free_body("box", "world", vec![]);
//! let model = b.build().unwrap();
//! let mut ws = Workspace::new(&model);
//! model.update(&mut ws, &[0.1, 0.2, 0.3, 0.0, 0.0, 0.0]).unwrap();
//! let link = model.link_id("box").unwrap();
//! let mut jac = Matrix6xX::zeros(model.num_variables());
//! model.frame_jacobian(&ws, link, &mut jac).unwrap();
//! assert_eq!(jac[(3, 0)], 1.0); // d x / d q[0]
//! assert_eq!(jac[(2, 5)], 1.0); // yaw turns about world z
//! ```

pub mod derivatives;
mod error;
mod fk;
mod model;
pub mod shapes;
mod transform;
mod urdf;

pub use derivatives::{ChainJoint, Workspace};
pub use error::{KinematicsError, Result};
pub use model::{
    Actuation, Drive, Joint, JointId, JointKind, JointSpec, Limits, Link, LinkId, Model,
    ModelBuilder, Variable,
};
pub use shapes::{Collision, Shape};
pub use transform::{Transform, axis_angle_matrix, rpy_matrix};
pub use urdf::{PACKAGE_PATH_ENV, UrdfLoader, load_urdf};
