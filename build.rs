//! Build script of the `mott` facade.
//!
//! It bundles the project's data into the binary so that `mott solve
//! freebody` works from any directory: every `scenes/*.json` and
//! `models/*.urdf` becomes an entry of a generated table
//! (`$OUT_DIR/bundled.rs`), read through `mott::bundled`. Adding a scene file
//! is enough to make it available by name; no code changes.

use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

fn entries(dir: &Path, ext: &str) -> Vec<(String, PathBuf)> {
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut out = Vec::new();
    let Ok(read) = fs::read_dir(dir) else {
        return out;
    };
    for entry in read.flatten() {
        let path = entry.path();
        if path.extension().and_then(|e| e.to_str()) == Some(ext) {
            println!("cargo:rerun-if-changed={}", path.display());
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_default()
                .to_owned();
            out.push((stem, path));
        }
    }
    out.sort();
    out
}

fn table(name: &str, doc: &str, items: &[(String, PathBuf)]) -> String {
    let mut s = format!("/// {doc}\npub const {name}: &[(&str, &str)] = &[\n");
    for (stem, path) in items {
        let _ = writeln!(
            s,
            "    ({stem:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    s.push_str("];\n");
    s
}

fn main() {
    let root =
        PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let scenes = entries(&root.join("scenes"), "json");
    let models = entries(&root.join("models"), "urdf");
    let mut code = table("SCENES", "Bundled scene files: (name, JSON text).", &scenes);
    code.push_str(&table(
        "MODELS",
        "Bundled URDF models: (name, URDF text).",
        &models,
    ));
    let _ = writeln!(
        code,
        "/// Directory of the bundled models in the source tree (for mesh paths).\npub const MODELS_DIR: &str = {:?};",
        root.join("models").display().to_string()
    );
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::write(out.join("bundled.rs"), code).expect("write bundled.rs");
}
