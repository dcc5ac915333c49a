//! `mott bench`: repeated solves, medians, and the paper's Table II beside
//! them.
//!
//! ```text
//! mott bench [SCENE...] [--methods M1,M2,...] [--runs N] [--warmup-ms T] [--json] [--quiet]
//!            [solve options]
//! ```
//!
//! With no scene, the four paper scenes; with no `--methods`, the paper's
//! three: `mott`, `mott-literal`, `dcol` (`mott-bilevel` is accepted
//! too). The table has one row per scene and method: success, median and
//! spread of the solve time, iterations, rounds, the exact clearance, and
//! the paper's Table II time (its MOTT column for the MOTT forms, its DCOL
//! column for `dcol`). `--json` prints a list of solve reports, each with
//! `median_ms`, `runs`, `times_ms` and `warmup_solves` added.
//!
//! Before the first timed run the first scene is solved with the first
//! method, untimed, until `--warmup-ms` (default 300 ms) have passed: on
//! this project's machine the first solves of a process ran up to twice as
//! long as the later ones, whichever scene came first (measured; the
//! likely causes, not measured one by one: first-touch memory, the
//! evaluation thread's start, the guest's CPU).

use super::CmdResult;
use super::progress::BatchProgress;
use super::scenes::{PAPER_SCENES, PAPER_TABLE};
use super::solve::SolveArgs;
use mott_trajopt::{Method, solve};

/// Arguments of `mott bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene files or bundled names (default: the four paper scenes).
    pub scenes: Vec<String>,
    /// Comma-separated methods: mott, mott-literal, mott-bilevel, dcol
    /// (default: mott, mott-literal, dcol, the paper's three).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Solves per scene and method.
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Untimed solves of the first scene and method before the timed ones,
    /// until this many milliseconds have passed (at least one solve unless
    /// 0).
    #[arg(long = "warmup-ms", default_value_t = 300)]
    pub warmup_ms: u64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub common: SolveArgs,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Solves the first scene with the first method, untimed, until
/// `--warmup-ms` have passed; returns how many solves that took.
fn warm_up(
    args: &Args,
    scenes: &[String],
    methods: &[Method],
    bar: &BatchProgress,
) -> Result<usize, Box<dyn std::error::Error>> {
    let (Some(scene_arg), Some(&method)) = (scenes.first(), methods.first()) else {
        return Ok(0);
    };
    if args.warmup_ms == 0 {
        return Ok(0);
    }
    let (scene, options) = args.common.prepare(scene_arg, method)?;
    let started = std::time::Instant::now();
    let limit = std::time::Duration::from_millis(args.warmup_ms);
    let mut solves = 0;
    while solves == 0 || started.elapsed() < limit {
        bar.set_message(&format!("warm-up: {} {method}", scene.name));
        solve(&scene, &options, &mut |_| {})?;
        solves += 1;
    }
    Ok(solves)
}

/// Runs `mott bench`.
pub fn run(args: Args) -> CmdResult {
    if args.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    let scenes: Vec<String> = if args.scenes.is_empty() {
        PAPER_SCENES.iter().map(|s| s.to_string()).collect()
    } else {
        args.scenes.clone()
    };
    let methods: Vec<Method> = if args.methods.is_empty() {
        Method::PAPER.to_vec()
    } else {
        args.methods
            .iter()
            .map(|m| Method::from_name(m).ok_or_else(|| format!("unknown method `{m}`")))
            .collect::<Result<_, _>>()?
    };
    let jobs = scenes.len() * methods.len() * args.runs;
    let bar = BatchProgress::new(jobs as u64, "bench", args.quiet || args.json);
    let mut rows = Vec::new();
    let mut reports = Vec::new();
    let warmup_solves = warm_up(&args, &scenes, &methods, &bar)?;
    for scene_arg in &scenes {
        for &method in &methods {
            let (scene, options) = args.common.prepare(scene_arg, method)?;
            let mut times = Vec::new();
            let mut outcomes = Vec::new();
            for run in 0..args.runs {
                bar.set_message(&format!("{} {} run {}", scene.name, method, run + 1));
                let o = solve(&scene, &options, &mut |_| {})?;
                times.push(o.report.solve_ms);
                outcomes.push(o.report);
                bar.inc(&format!("{} {}", scene.name, method));
            }
            let mut sorted = times.clone();
            let med = median(&mut sorted);
            // The report of the run closest to the median.
            let pick = times
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - med).abs().total_cmp(&(b.1 - med).abs()))
                .map_or(0, |(i, _)| i);
            let r = outcomes.swap_remove(pick);
            let paper = PAPER_TABLE
                .iter()
                .find(|p| p.0 == r.scene)
                .map(|p| match method {
                    Method::Dcol => p.2,
                    _ => p.1,
                });
            rows.push(format!(
                "{:<10} {:<13} {:>8} {:>10.1} {:>10.1} {:>10.1} {:>6} {:>4} {:>10.4} {:>12}",
                r.scene,
                method.name(),
                if r.success { "yes" } else { "NO" },
                med,
                sorted.first().copied().unwrap_or(f64::NAN),
                sorted.last().copied().unwrap_or(f64::NAN),
                r.iterations,
                r.rounds,
                r.min_exact_clearance,
                paper.map_or("-".into(), |p| format!("{p:.1}")),
            ));
            let mut v = serde_json::to_value(&r)?;
            v["median_ms"] = serde_json::json!(med);
            v["runs"] = serde_json::json!(args.runs);
            v["times_ms"] = serde_json::json!(times);
            v["warmup_solves"] = serde_json::json!(warmup_solves);
            reports.push(v);
        }
    }
    bar.finish();
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        outln!(
            "{:<10} {:<13} {:>8} {:>10} {:>10} {:>10} {:>6} {:>4} {:>10} {:>12}",
            "scene",
            "method",
            "success",
            "median ms",
            "min ms",
            "max ms",
            "iter",
            "rnd",
            "clear m",
            "paper ms"
        );
        for r in rows {
            outln!("{r}");
        }
        outln!(
            "paper: Jaitly et al., IROS 2025, Table II (C++, Drake, SNOPT, i7-1185G7); ours: {} run(s) each, after {} untimed warm-up solve(s)",
            args.runs,
            warmup_solves
        );
    }
    Ok(())
}
