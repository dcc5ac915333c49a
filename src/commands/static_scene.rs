//! `mott static`: the static scene (issue 3).
//!
//! Runs the MOTT queries of the static scene (`scenes/static.json`: 120
//! fixed pairs of polytopes) for each `rho` and prints one table row per
//! `rho`: mean time per pair of the Ipopt MOTT solve, of the dedicated
//! solver and of the minimum-scaling LP; failures; the solver error; the
//! approximation error of the paper's smoothing and of the one-sided one
//! against the exact polytope distance; the paper's Table I beside them.

use mott_geometry::scene::StaticScene;
use mott_geometry::static_run::{StaticOptions, format_table, run_static};
use std::path::PathBuf;

/// Arguments of `mott static`.
#[derive(clap::Args)]
pub struct Args {
    /// Print one JSON object: the scene, one summary per rho (and one record per pair and rho with --pairs).
    #[arg(long)]
    json: bool,
    /// Add one record per pair and rho to the JSON (only with --json).
    #[arg(long)]
    pairs: bool,
    /// The exponents to run (repeatable; default: the scene's list, 1..9).
    #[arg(long = "rho")]
    rho: Vec<u32>,
    /// The scene file.
    #[arg(long, default_value = "scenes/static.json")]
    scene: PathBuf,
    /// Skip the Ipopt MOTT solve (the slow column).
    #[arg(long)]
    no_ipopt: bool,
    /// Only the first N pairs.
    #[arg(long)]
    limit: Option<usize>,
}

/// Runs `mott static`.
pub fn run(args: Args) -> super::CmdResult {
    let path = if args.scene.exists() {
        args.scene.clone()
    } else {
        // fall back to the scene shipped with the sources
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(&args.scene)
    };
    let scene = StaticScene::load(&path)?;
    let opts = StaticOptions {
        rho: if args.rho.is_empty() {
            scene.rho.clone()
        } else {
            args.rho.clone()
        },
        ipopt: !args.no_ipopt,
        records: args.pairs,
        limit: args.limit,
    };
    let report = run_static(&scene, &opts)?;
    if args.json {
        let mut out = serde_json::Map::new();
        out.insert(
            "scene".into(),
            serde_json::Value::String(path.display().to_string()),
        );
        out.insert("summaries".into(), serde_json::to_value(&report.summaries)?);
        if args.pairs {
            out.insert("pairs".into(), serde_json::to_value(&report.records)?);
        }
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::Value::Object(out))?
        );
    } else {
        outln!(
            "static scene: {} pairs from {} (times: mean per pair; errors on non-penetrating pairs)",
            scene.pairs.len().min(args.limit.unwrap_or(usize::MAX)),
            path.display()
        );
        out!("{}", format_table(&report));
    }
    Ok(())
}
