//! Smooth convex bodies, superquadric smoothing of polytopes, exact
//! distances and the Minimum-Offset-To-Touch (MOTT) pair query.
//!
//! The crate follows the paper "Analytic Conditions for Differentiable
//! Collision Detection in Trajectory Optimization" (Jaitly et al., IROS
//! 2025): two convex bodies `{g_i <= 0}`, `{g_j <= 0}` touch after an
//! offset `phi a` (`|a| = 1`) at points `x_i`, `x_j` with opposite normals
//! and `x_j - x_i = phi a`; the smallest such `phi` (the Minimum Offset To
//! Touch) is the signed distance. Polytopes are made smooth by a
//! superquadric in the slacks `y = A x - b` scaled by the widths `ybar`
//! with exponent `2 rho`. One module per object or query:
//!
//! - [`pose`]: rigid poses, roll-pitch-yaw.
//! - [`polytope`]: validated H-representations with vertices.
//! - [`convex`]: the smooth convex body interface `g(x) <= 0`.
//! - [`ellipsoid`]: spheres and ellipsoids (MOTT is exact on them).
//! - [`smooth`]: the paper's superquadric smoothing and the one-sided one,
//!   `ybar` by LP, the known error (insets).
//! - [`distance`]: exact signed distance of two polytopes (ground truth, parry).
//! - [`mott`]: the MOTT equations (literal and full-rank), uniqueness;
//!   [`dense`]: their small dense solves.
//! - [`solver`]: the dedicated MOTT solver (Newton, warm-startable).
//! - [`program`]: the MOTT equations as `mott-program` constraints; the Ipopt query.
//! - [`reference`](mod@reference): a slow but certain distance of two smooth bodies.
//! - [`barrier`]: certain support points and projections on one body.
//! - [`min_scaling`], [`small_lp`], [`lp`]: the DCOL-style baseline and its LPs;
//!   [`central_scaling`]: its smooth form (the LP's central point, implicit derivatives).
//! - [`scene`], [`static_run`]: the static scene file and its runner.
//!
//! ```
//! use mott_geometry::{MottSolver, Polytope, Pose, SmoothPolytope, Smoothing, polytope_distance};
//! use nalgebra::Vector3;
//! let boxy = Polytope::cuboid(Vector3::new(0.2, 0.1, 0.1))?;
//! let (pi, pj) = (Pose::identity(), Pose::from_xyz_rpy(0.6, 0.05, 0.0, 0.0, 0.0, 0.4));
//! let exact = polytope_distance(&boxy, &pi, &boxy, &pj)?;
//! let s = SmoothPolytope::new(&boxy, 3, Smoothing::OneSided)?;
//! let mott = MottSolver::default().query(&s, &pi, &s, &pj)?;
//! // an inner approximation: MOTT overestimates, by at most the two insets
//! let h = s.inset()?;
//! assert!(mott.phi >= exact.phi && mott.phi - exact.phi <= 2.0 * h + 1e-9);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

#![forbid(unsafe_code)]

pub mod barrier;
pub mod central_scaling;
pub mod convex;
pub mod dense;
pub mod distance;
pub mod ellipsoid;
pub mod error;
pub mod icosphere;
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

/// The largest coordinate (and plane distance from the origin) a polytope
/// may have, in metres: 1000 km. The vertex enumeration and the hull use
/// tolerances relative to the body's size, which stop resolving a
/// 1 m body placed beyond this, and squared lengths of larger numbers
/// overflow.
pub const MAX_COORDINATE: f64 = 1e6;

pub use convex::{Evaluation, GenericShape, SmoothConvex};
pub use distance::{SignedDistance, polytope_distance};
pub use ellipsoid::{Ellipsoid, Sphere};
pub use error::{GeometryError, Result};
pub use polytope::Polytope;
pub use pose::{Pose, rpy_rotation};
pub use smooth::{SmoothPolytope, Smoothing};
pub use solver::{MottOptions, MottSolution, MottSolver};
