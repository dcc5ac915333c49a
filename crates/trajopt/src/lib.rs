//! Collision-aware trajectory optimization with Minimum-Offset-To-Touch
//! (MOTT) constraints, on the `program`, `geometry` and `kinematics` crates.
//!
//! A [`scene::Scene`] (bodies on the links of a kinematic model, collision
//! pairs, start, goal, step limits) becomes one
//! [`mott_program::MathematicalProgram`] over the knots `q^0 .. q^{T-1}`
//! ([`problem`]). For every collision pair at every interior knot the
//! non-penetration condition is one of four [`Method`]s:
//!
//! | method | unknowns per pair | condition | module |
//! |---|---|---|---|
//! | `mott` | `u_a, u_b, a, phi, l_a, l_b` | full-rank MOTT equations, `phi >= margin` | [`mott_constraint`] |
//! | `mott-literal` | `u_a, u_b, a, phi` | the paper's equations (unit normals), `phi >= margin` | [`mott_constraint`] |
//! | `mott-bilevel` | none | `phi(q)` from the MOTT query, implicit derivatives | [`reduced_constraint`] |
//! | `dcol` | none | minimum scaling `l (alpha(q) - 1) >= margin` (the LP's central point, implicit derivatives) | [`dcol_constraint`] |
//!
//! Here `phi` is the minimum offset to touch: the signed distance by which
//! body `b` must move along the unit direction `a` to touch body `a`, with
//! both bodies smoothed by the superquadric smoothing of order `rho`
//! ([`mott_geometry::SmoothPolytope`]). The smoothed set lies inside the
//! polytope, so `phi >= 0` alone would let the true polytopes overlap by
//! up to the insets; [`solve()`] therefore verifies every result on the
//! exact polytopes ([`verify`]: distances at the knots, conservative
//! advancement between them) and, in *safe mode* (the default), raises
//! margins and adds sub-knots ([`interpolated`]) until the clearance is
//! certified, or says why it could not.
//!
//! ```
//! use mott_trajopt::scene::SceneLoader;
//! use mott_trajopt::{SolveOptions, solve};
//!
//! // Two boxes swapping places (the `freebody` scene of the paper).
//! let text = include_str!("../../../scenes/freebody.json");
//! let scene = SceneLoader::new().load_str(text, "freebody.json", None)?;
//! let outcome = solve(&scene, &SolveOptions::default(), &mut |_| {})?;
//! assert!(outcome.report.success, "{:?}", outcome.report.failure);
//! // Certified: exact clearance at the knots and along every segment.
//! assert!(outcome.verification.is_safe());
//! assert!(outcome.report.min_exact_clearance >= 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! See `docs/trajectory.md` for the methods, the safe mode and the
//! measured behaviour on the paper's scenes.

pub mod bodies;
pub mod dcol_constraint;
mod error;
pub mod interpolated;
pub mod mott_constraint;
pub mod problem;
pub mod reduced_constraint;
pub mod report;
pub mod scene;
pub mod solve;
pub mod verify;

pub use bodies::{CollisionBody, DirectionField};
pub use dcol_constraint::KnotDcol;
pub use error::TrajoptError;
pub use mott_constraint::{KnotMott, MottForm};
pub use problem::Method;
pub use problem::SubKnot;
pub use reduced_constraint::KnotMottReduced;
pub use report::SolveReport;
pub use solve::{
    AcceptableStop, ActiveSet, Backend, ProgressEvent, SafeSettings, Sets, SolveOptions,
    SolveOutcome, Stage, Start, curvature_stage, default_continuation, solve,
};
pub use verify::Verification;
