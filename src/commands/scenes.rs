//! Finding scenes for the subcommands: a path to a scene file, or the name
//! of a scene bundled into the binary (`freebody`, `bookshelf`, `drone`,
//! `dual_arm`).

use mott::bundled;
use mott_trajopt::scene::{Scene, SceneLoader};
use std::path::Path;

/// The four trajectory scenes of the paper, in the order of its Table II.
pub const PAPER_SCENES: [&str; 4] = ["freebody", "bookshelf", "drone", "dual_arm"];

/// The paper's Table II (ms): (scene, MOTT, DCOL).
pub const PAPER_TABLE: [(&str, f64, f64); 4] = [
    ("freebody", 370.55, 107.52),
    ("bookshelf", 419.04, 111.94),
    ("drone", 2889.44, 12128.40),
    ("dual_arm", 30415.0, 355254.0),
];

/// A loader that knows the bundled URDF models.
pub fn loader() -> SceneLoader {
    bundled::scene_loader()
}

/// Loads `arg`: an existing file, else a bundled scene by name.
pub fn load(arg: &str) -> Result<Scene, Box<dyn std::error::Error>> {
    let path = Path::new(arg);
    if path.exists() {
        return Ok(loader().load_file(path)?);
    }
    match bundled::scene(arg) {
        Some(text) => Ok(loader().load_str(text, &format!("<bundled:{arg}>"), None)?),
        None => Err(format!(
            "no scene file `{arg}` and no bundled scene of that name (bundled: {})",
            bundled::SCENES
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        )
        .into()),
    }
}
