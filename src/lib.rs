//! `mott`: collision-aware trajectory optimization with
//! Minimum-Offset-To-Touch (MOTT) conditions.
//!
//! This facade re-exports the workspace's crates, in the order the data
//! flows:
//!
//! - [`program`]: a Drake-like mathematical program over Ipopt and NLopt;
//! - [`geometry`]: smooth convex bodies, superquadric polytopes, exact
//!   distances, the MOTT pair query;
//! - [`kinematics`]: URDF kinematic trees and forward kinematics;
//! - [`trajopt`]: scenes, the trajectory problem, verification;
//! - [`viz`]: pictures and the offline viewer of a solve.

pub use mott_geometry as geometry;
pub use mott_kinematics as kinematics;
pub use mott_program as program;
pub use mott_trajopt as trajopt;
pub use mott_viz as viz;

/// Data bundled into the binary at build time (scene files, URDF models).
pub mod bundled {
    include!(concat!(env!("OUT_DIR"), "/bundled.rs"));

    /// The text of a bundled scene by name (`"freebody"`, ...).
    pub fn scene(name: &str) -> Option<&'static str> {
        SCENES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| *text)
    }

    /// The text of a bundled URDF model by name (`"dual_panda"`, ...).
    pub fn model(name: &str) -> Option<&'static str> {
        MODELS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| *text)
    }
}
