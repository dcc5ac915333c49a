//! `mott fk`: forward kinematics of a URDF, the world pose of every link.
//!
//! ```text
//! mott fk URDF [--q v1,v2,...] [--package-path DIR]... [--no-meshes] [--json]
//! ```
//!
//! `URDF` is a file, or the name of a bundled model (`dual_panda`). Joint
//! values are given in the order of the model's variables (printed with the
//! result); omitted trailing values are zero.

use mott_kinematics::{Model, UrdfLoader};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `mott fk`.
#[derive(clap::Args)]
pub struct Args {
    /// The URDF file, or the name of a bundled model (e.g. `dual_panda`).
    pub urdf: String,
    /// Joint values, comma-separated, in the model's variable order (zero
    /// where omitted).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q: Vec<f64>,
    /// A directory to search for `package://NAME/...` meshes (repeatable;
    /// searched before MOTT_PACKAGE_PATH).
    #[arg(long = "package-path")]
    pub package_path: Vec<PathBuf>,
    /// Do not read mesh files (mesh collision elements are dropped).
    #[arg(long)]
    pub no_meshes: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn load(args: &Args) -> Result<Model, Box<dyn std::error::Error>> {
    let mut loader = UrdfLoader::new().load_meshes(!args.no_meshes);
    for dir in &args.package_path {
        loader = loader.package_path(dir);
    }
    let path = PathBuf::from(&args.urdf);
    if !path.exists() {
        if let Some(text) = mott::bundled::model(&args.urdf) {
            let dir = PathBuf::from(mott::bundled::MODELS_DIR);
            return Ok(loader.load_str_named(
                text,
                Some(&dir),
                &format!("<bundled {}>", args.urdf),
            )?);
        }
    }
    Ok(loader.load_file(&path)?)
}

/// The joint vector: the given values, zero-padded.
fn joint_vector(model: &Model, given: &[f64]) -> Result<Vec<f64>, String> {
    let n = model.num_variables();
    if given.len() > n {
        return Err(format!(
            "{} joint values given, but {} has {n} variables: {}",
            given.len(),
            model.source(),
            model.variable_names().join(", ")
        ));
    }
    if let Some(i) = given.iter().position(|v| !v.is_finite()) {
        return Err(format!("joint value {i} is not finite"));
    }
    let mut q = given.to_vec();
    q.resize(n, 0.0);
    Ok(q)
}

/// The JSON document `mott fk --json` prints.
pub fn fk_json(model: &Model, q: &[f64]) -> Result<serde_json::Value, Box<dyn std::error::Error>> {
    let poses = model.forward_kinematics(q)?;
    let links: Vec<_> = model
        .links()
        .iter()
        .zip(&poses)
        .map(|(link, pose)| {
            let r = &pose.rotation;
            json!({
                "name": link.name,
                "parent": link.parent.map(|p| model.links()[p].name.clone()),
                "translation": [pose.translation.x, pose.translation.y, pose.translation.z],
                "rotation": [
                    [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                    [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                    [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
                ],
            })
        })
        .collect();
    Ok(json!({
        "source": model.source(),
        "joints": model.variable_names(),
        "q": q,
        "links": links,
    }))
}

/// Runs `mott fk`.
pub fn run(args: Args) -> super::CmdResult {
    let model = load(&args)?;
    let q = joint_vector(&model, &args.q)?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&fk_json(&model, &q)?)?);
        return Ok(());
    }
    outln!(
        "{}: {} links, {} joint variables",
        model.source(),
        model.num_links(),
        q.len()
    );
    outln!("joint order and values:");
    for (name, v) in model.variable_names().iter().zip(&q) {
        outln!("  {name:<28} {v:>10.6}");
    }
    let poses = model.forward_kinematics(&q)?;
    let width = model
        .links()
        .iter()
        .map(|l| l.name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    outln!(
        "{:<width$}  {:>10} {:>10} {:>10}  {:>10} {:>10} {:>10}",
        "link",
        "x",
        "y",
        "z",
        "roll",
        "pitch",
        "yaw"
    );
    for (link, pose) in model.links().iter().zip(&poses) {
        let t = pose.translation;
        let [r, p, y] = pose.rpy();
        outln!(
            "{:<width$}  {:>10.6} {:>10.6} {:>10.6}  {:>10.6} {:>10.6} {:>10.6}",
            link.name,
            t.x,
            t.y,
            t.z,
            r,
            p,
            y
        );
    }
    Ok(())
}
