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

    /// A scene loader that knows the bundled URDF models (and looks for
    /// other models beside the bundled ones in the source tree).
    pub fn scene_loader() -> mott_trajopt::scene::SceneLoader {
        let mut loader = mott_trajopt::scene::SceneLoader::new().model_dir(MODELS_DIR);
        for (name, text) in MODELS {
            loader = loader.bundled_model(*name, *text);
        }
        loader
    }

    /// Loads a bundled scene by name (`"freebody"`, `"bookshelf"`, `"drone"`,
    /// `"dual_arm"`).
    ///
    /// ```
    /// let scene = mott::bundled::load_scene("freebody").unwrap();
    /// assert_eq!(scene.pairs.len(), 1);
    /// assert!(mott::bundled::load_scene("nowhere").is_err());
    /// ```
    pub fn load_scene(
        name: &str,
    ) -> Result<mott_trajopt::scene::Scene, mott_trajopt::scene::SceneError> {
        let text = scene(name).ok_or_else(|| mott_trajopt::scene::SceneError::Invalid {
            origin: format!("<bundled:{name}>"),
            path: ".".into(),
            message: format!(
                "no bundled scene `{name}` (bundled: {})",
                SCENES
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })?;
        scene_loader().load_str(text, &format!("<bundled:{name}>"), None)
    }
}

/// Solves a bundled scene with the default options (safe mode, `mott`),
/// prints a summary and, with an output directory, writes `result.json`
/// and the pictures there. The examples `freebody`, `bookshelf`, `drone`
/// and `dual_arm` are this function.
pub fn run_example(
    name: &str,
    out: Option<&std::path::Path>,
) -> Result<trajopt::SolveReport, Box<dyn std::error::Error>> {
    let scene = bundled::load_scene(name)?;
    let options = trajopt::SolveOptions::default();
    let outcome = trajopt::solve(&scene, &options, &mut |_| {})?;
    let r = outcome.report;
    println!(
        "{}: {} with {} (safe mode): {} in {:.1} ms, {} iterations, {} round(s); cost {:.4}; min exact clearance {:.4} m",
        r.scene,
        if r.success { "solved" } else { "NOT solved" },
        r.method,
        r.status,
        r.solve_ms,
        r.iterations,
        r.rounds,
        r.cost,
        r.min_exact_clearance
    );
    if let Some(f) = &r.failure {
        println!("  {f}");
    }
    if let Some(dir) = out {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("result.json"), serde_json::to_string_pretty(&r)?)?;
        let written = viz::write_all(&r, dir, &viz::RenderOptions::default())?;
        for p in written.paths() {
            println!("  wrote {}", p.display());
        }
    }
    Ok(r)
}

/// The code blocks of `README.md`, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
