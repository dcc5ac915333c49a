//! Smooth convex bodies, superquadric smoothing of polytopes, exact
//! distances and the Minimum-Offset-To-Touch (MOTT) pair query.
//!
//! The crate follows the paper "Analytic Conditions for Differentiable
//! Collision Detection in Trajectory Optimization" (Jaitly et al., IROS
//! 2025). One module per object or query:
//!
//! - [`pose`]: rigid poses, roll-pitch-yaw.
//! - [`polytope`]: validated H-representations with vertices.
//! - [`convex`]: the smooth convex body interface `g(x) <= 0`.
//! - [`ellipsoid`]: spheres and ellipsoids.
//! - [`distance`]: exact signed distance of two polytopes (ground truth).

#![forbid(unsafe_code)]

pub mod barrier;
pub mod convex;
pub mod distance;
pub mod ellipsoid;
pub mod error;
pub mod lp;
pub mod min_scaling;
pub mod mott;
pub mod polytope;
pub mod pose;
pub mod program;
pub mod reference;
pub mod scene;
pub mod small_lp;
pub mod smooth;
pub mod solver;
pub mod static_run;

pub use convex::{GenericShape, SmoothConvex};
pub use distance::{SignedDistance, polytope_distance};
pub use ellipsoid::{Ellipsoid, Sphere};
pub use error::{GeometryError, Result};
pub use polytope::Polytope;
pub use pose::{Pose, rpy_rotation};
pub use smooth::{SmoothPolytope, Smoothing};
pub use solver::{MottOptions, MottSolution, MottSolver};
