//! `mott sweep`: robustness under variation, a seeded sweep of scene
//! variants solved in safe mode with the default method.
//!
//! ```text
//! mott sweep [--freebody K] [--bookshelf B] [--drone N] [--dual-arm M] [--seed S]
//!            [--radius R] [--shift F] [--book-shift F] [--book-yaw Y] [--joint-spread D]
//!            [--json] [--quiet] [--save-failures DIR] [--sequential]
//!            [--active-distance D|all|auto] [--active-start-only]
//!            [--no-crossing-subknots]
//!            [--sets inner|outer|auto] [--convexify] [--start auto|line|fastest]
//! ```
//!
//! - `--freebody K` (default 20): variants of the bundled freebody scene,
//!   the start and the goal of each of its two boxes moved by a random
//!   vector of length at most `F` (default 0.15 m, uniform in the ball):
//!   two free bodies crossing, where the safe mode's crossing sub-knots
//!   apply (`SafeSettings::crossing_subknots`).
//! - `--bookshelf B` (default 20): variants of the bundled bookshelf
//!   scene, the book's start position moved by a random vector of length
//!   at most `--book-shift` (default 0.1 m, uniform in the ball) and its
//!   start yaw by a random amount in `[-Y, Y]` (`--book-yaw`, default 0.3
//!   rad): the book still goes into the slot between the bookends, whose
//!   goal is a narrow endpoint (`mott_trajopt::Start::Auto`).
//! - `--drone N` (default 100): variants of the bundled drone scene, each
//!   obstacle moved by a random vector of length at most `R` (default
//!   0.3 m, uniform in the ball).
//! - `--dual-arm M` (default 20): variants of the bundled dual-arm scene,
//!   each goal joint value moved by a random amount in `[-D, D]` (default
//!   0.15 rad).
//!
//! A draw is kept only if the scene loader accepts it: start and goal free
//! of collision (exact distance `> 0`), inside the joint limits, the goal
//! reachable under the velocity limits. Refused draws are counted by
//! reason and drawn again (at most 100 times per variant; a variant with
//! no valid draw is reported as a failure). Variant `k` of a family
//! depends only on the seed and `k`, so `--drone 10` solves the first ten
//! variants of `--drone 100`.
//!
//! Every kept variant is solved with `SolveOptions::default()` (safe
//! mode, MOTT; with `--sequential`, its evaluations on one thread; with
//! `--active-distance` and `--sets`, the safe mode's active set and the
//! smoothed sets, both `auto` by default). The
//! table gives the success rate (success: the solver
//! converged and the exact clearance is certified non-negative at and
//! between the knots), the distribution of the exact clearance, the spread
//! of the solve times, and every failure with its status and reason; an
//! error of the solve itself is a failure too, never skipped. `--json`
//! prints all of it, per variant, as one JSON object; `--save-failures
//! DIR` writes the scene file of every failed variant, so that `mott solve
//! DIR/drone-K.json --verbose` reproduces it. The exit status is 0 when
//! the sweep ran, whatever the success rate.

use super::CmdResult;
use super::progress::BatchProgress;
use mott_trajopt::scene::{JointValues, SceneError, SceneFile};
use mott_trajopt::{ActiveSet, Sets, SolveOptions, Start, solve};
use serde::Serialize;

/// Arguments of `mott sweep`.
#[derive(clap::Args)]
pub struct Args {
    /// Number of freebody-scene variants (starts and goals moved).
    #[arg(long, default_value_t = 20)]
    pub freebody: usize,
    /// Number of bookshelf-scene variants (the book's start moved and
    /// turned).
    #[arg(long, default_value_t = 20)]
    pub bookshelf: usize,
    /// Number of drone-scene variants (obstacles moved).
    #[arg(long, default_value_t = 100)]
    pub drone: usize,
    /// Number of dual-arm variants (goal joint values moved).
    #[arg(long = "dual-arm", default_value_t = 20)]
    pub dual_arm: usize,
    /// Seed of the variants.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Largest obstacle displacement of a drone variant (m).
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    pub radius: f64,
    /// Largest displacement of a start or a goal of a freebody variant (m).
    #[arg(long, default_value_t = 0.15, allow_hyphen_values = true)]
    pub shift: f64,
    /// Largest displacement of the book's start position in a bookshelf
    /// variant (m).
    #[arg(long = "book-shift", default_value_t = 0.1, allow_hyphen_values = true)]
    pub book_shift: f64,
    /// Largest change of the book's start yaw in a bookshelf variant (rad).
    #[arg(long = "book-yaw", default_value_t = 0.3, allow_hyphen_values = true)]
    pub book_yaw: f64,
    /// Largest change of a goal joint value of a dual-arm variant (rad).
    #[arg(
        long = "joint-spread",
        default_value_t = 0.15,
        allow_hyphen_values = true
    )]
    pub joint_spread: f64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Write the scene file of every failed variant into this directory
    /// (`drone-K.json`, `dual_arm-K.json`), to reproduce it with `mott solve`.
    #[arg(long = "save-failures", value_name = "DIR")]
    pub save_failures: Option<std::path::PathBuf>,
    /// Evaluate the constraints on the calling thread only (as `mott solve
    /// --sequential`; the results are the same, the times change).
    #[arg(long)]
    pub sequential: bool,
    /// The safe mode's active set, as `mott solve --active-distance`: a
    /// distance D (m), `all` or `auto` (the default).
    #[arg(long, value_name = "D|all|auto", default_value = "auto")]
    pub active_distance: ActiveSet,
    /// The active set from the start's knots only, as `mott solve
    /// --active-start-only`.
    #[arg(long)]
    pub active_start_only: bool,
    /// No crossing sub-knots, as `mott solve --no-crossing-subknots`.
    #[arg(long)]
    pub no_crossing_subknots: bool,
    /// The smoothed sets, as `mott solve --sets`: `inner`, `outer` or
    /// `auto` (the default).
    #[arg(long, value_name = "inner|outer|auto", default_value = "auto")]
    pub sets: Sets,
    /// Convexified Hessians, as `mott solve --convexify`.
    #[arg(long)]
    pub convexify: bool,
    /// The start of the first solve, as `mott solve --start`: `auto` (the
    /// default), `line` or `fastest`.
    #[arg(long, value_name = "auto|line|fastest", default_value = "auto")]
    pub start: Start,
}

/// Draws per variant before giving up.
const MAX_DRAWS: usize = 100;

/// SplitMix64: small, seeded, the same on every platform.
struct Rng(u64);

impl Rng {
    /// The generator of variant `index` of the family `salt`.
    fn for_variant(seed: u64, salt: u64, index: usize) -> Rng {
        let mut r = Rng(seed ^ salt.wrapping_mul(0xA076_1D64_78BD_642F));
        for _ in 0..=index % 7 {
            r.next();
        }
        Rng(r.next() ^ (index as u64).wrapping_mul(0xE703_7ED1_A0B4_28DB))
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[-1, 1)`.
    fn symmetric(&mut self) -> f64 {
        ((self.next() >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// One solved (or failed) variant.
#[derive(Debug, Clone, Serialize)]
pub struct VariantResult {
    /// `freebody`, `bookshelf`, `drone` or `dual_arm`.
    pub family: &'static str,
    /// Index in the family.
    pub index: usize,
    /// Draws refused by the loader before this one.
    pub refused_draws: usize,
    /// What was changed: start and goal or obstacle displacements (m), or
    /// goal changes (rad).
    pub perturbation: Vec<(String, Vec<f64>)>,
    /// Whether the straight line from start to goal collides at a knot
    /// (false: the variant is easy).
    pub straight_line_collides: Option<bool>,
    /// Solved and certified.
    pub success: bool,
    /// The solver's status, or `error` / `no valid draw`.
    pub status: String,
    /// Why it failed.
    pub failure: Option<String>,
    /// Solve time (ms).
    pub solve_ms: f64,
    /// Solver iterations, all rounds.
    pub iterations: usize,
    /// Solves run (continuation stages, the scene's bodies, repairs).
    pub rounds: usize,
    /// Exact clearance at and between the knots (m).
    pub min_exact_clearance: f64,
}

/// A family's figures.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// `freebody`, `bookshelf`, `drone` or `dual_arm`.
    pub family: &'static str,
    /// Variants asked for.
    pub variants: usize,
    /// Solved and certified.
    pub solved: usize,
    /// `solved / variants`.
    pub success_rate: f64,
    /// Variants whose straight line collides (the non-trivial ones).
    pub straight_line_collides: usize,
    /// Variants with exact clearance >= 0.
    pub clearance_nonnegative: usize,
    /// Exact clearance (m): min, 5th percentile, median, max.
    pub clearance_m: [f64; 4],
    /// Solve time (ms): min, median, 90th percentile, max.
    pub time_ms: [f64; 4],
    /// Draws refused by the loader, by reason.
    pub refused: Vec<(String, usize)>,
}

/// Nearest-rank percentile of sorted data (NaN if empty).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

fn refusal_reason(e: &SceneError) -> String {
    match e {
        SceneError::Collision { which, .. } => format!("{which} in collision"),
        SceneError::Unreachable { .. } => "goal unreachable".into(),
        SceneError::OutsideLimits { which, .. } => format!("{which} outside the joint limits"),
        other => format!("other: {other}"),
    }
}

/// Makes variant `index` of `family` from the bundled scene: the scene
/// and its file, what was changed, and the draws refused on the way (with
/// reasons).
type Draw = (
    Option<(mott_trajopt::scene::Scene, SceneFile)>,
    Vec<(String, Vec<f64>)>,
    Vec<String>,
);

/// Moves the position (the first three entries) of `q` by a random vector
/// uniform in the ball of radius `r`; returns the vector.
fn shift(rng: &mut Rng, q: &mut [f64], r: f64) -> Vec<f64> {
    let d = loop {
        let d = [rng.symmetric(), rng.symmetric(), rng.symmetric()];
        if d.iter().map(|v| v * v).sum::<f64>() <= 1.0 {
            break d.map(|v| v * r);
        }
    };
    for (q, d) in q.iter_mut().zip(d) {
        *q += d;
    }
    d.to_vec()
}

fn draw_variant(family: &'static str, index: usize, args: &Args) -> Result<Draw, String> {
    let text = mott::bundled::scene(family).ok_or_else(|| format!("no bundled {family}"))?;
    let base = SceneFile::parse(text, family).map_err(|e| e.to_string())?;
    let salt = match family {
        "drone" => 1,
        "dual_arm" => 2,
        "bookshelf" => 4,
        _ => 3,
    };
    let mut rng = Rng::for_variant(args.seed, salt, index);
    let loader = super::scenes::loader();
    let mut refused = Vec::new();
    for _ in 0..MAX_DRAWS {
        let mut file = base.clone();
        let mut changes = Vec::new();
        if family == "freebody" {
            for body in &mut file.bodies {
                let name = body.name.clone();
                for (end, q) in [("start", &mut body.start), ("goal", &mut body.goal)] {
                    let Some(q) = q.as_mut() else {
                        continue;
                    };
                    let d = shift(&mut rng, q, args.shift);
                    changes.push((format!("{name}.{end}"), d));
                }
            }
        } else if family == "bookshelf" {
            for body in &mut file.bodies {
                let Some(q) = body.start.as_mut() else {
                    continue;
                };
                let d = shift(&mut rng, q, args.book_shift);
                let yaw = rng.symmetric() * args.book_yaw;
                q[5] += yaw;
                changes.push((format!("{}.start", body.name), d));
                changes.push((format!("{}.start.yaw", body.name), vec![yaw]));
            }
        } else if family == "drone" {
            for body in &mut file.bodies {
                let Some(pose) = body.pose.as_mut() else {
                    continue;
                };
                let d = shift(&mut rng, pose, args.radius);
                changes.push((body.name.clone(), d));
            }
        } else {
            for robot in &mut file.robots {
                match &mut robot.goal {
                    JointValues::Named(values) => {
                        for (name, v) in values {
                            let d = rng.symmetric() * args.joint_spread;
                            *v += d;
                            changes.push((name.clone(), vec![d]));
                        }
                    }
                    JointValues::Ordered(values) => {
                        for (k, v) in values.iter_mut().enumerate() {
                            let d = rng.symmetric() * args.joint_spread;
                            *v += d;
                            changes.push((format!("{}[{k}]", robot.name), vec![d]));
                        }
                    }
                }
            }
        }
        let origin = format!("<{family} variant {index}>");
        match loader.build(&file, &origin, None) {
            Ok(scene) => return Ok((Some((scene, file)), changes, refused)),
            Err(e) => refused.push(refusal_reason(&e)),
        }
    }
    Ok((None, Vec::new(), refused))
}

fn run_variant(
    family: &'static str,
    index: usize,
    args: &Args,
    refusals: &mut Vec<String>,
) -> VariantResult {
    let mut r = VariantResult {
        family,
        index,
        refused_draws: 0,
        perturbation: Vec::new(),
        straight_line_collides: None,
        success: false,
        status: String::new(),
        failure: None,
        solve_ms: f64::NAN,
        iterations: 0,
        rounds: 0,
        min_exact_clearance: f64::NAN,
    };
    let (scene, changes, refused) = match draw_variant(family, index, args) {
        Ok(d) => d,
        Err(e) => {
            r.status = "error".into();
            r.failure = Some(e);
            return r;
        }
    };
    r.refused_draws = refused.len();
    refusals.extend(refused);
    r.perturbation = changes;
    let Some((scene, file)) = scene else {
        r.status = "no valid draw".into();
        r.failure = Some(format!(
            "{MAX_DRAWS} draws in a row were refused by the scene loader"
        ));
        return r;
    };
    r.straight_line_collides = scene
        .straight_line()
        .iter()
        .map(|q| scene.exact_clearances(q))
        .collect::<Result<Vec<_>, _>>()
        .ok()
        .map(|c| c.iter().flatten().any(|&d| d <= 0.0));
    let started = std::time::Instant::now();
    let mut options = SolveOptions {
        parallel_evaluation: !args.sequential,
        ..SolveOptions::default()
    };
    options.safe_settings.active_set = args.active_distance;
    options.safe_settings.active_fastest_timing = !args.active_start_only;
    options.safe_settings.crossing_subknots = !args.no_crossing_subknots;
    options.sets = args.sets;
    options.convexify = args.convexify;
    options.start = args.start;
    match solve(&scene, &options, &mut |_| {}) {
        Ok(o) => {
            let rep = o.report;
            r.success = rep.success;
            r.status = rep.status;
            r.failure = rep.failure;
            r.solve_ms = rep.solve_ms;
            r.iterations = rep.iterations;
            r.rounds = rep.rounds;
            r.min_exact_clearance = rep.min_exact_clearance;
        }
        Err(e) => {
            r.status = "error".into();
            r.failure = Some(e.to_string());
            r.solve_ms = started.elapsed().as_secs_f64() * 1e3;
        }
    }
    if let (false, Some(dir)) = (r.success, &args.save_failures) {
        let path = dir.join(format!("{family}-{index}.json"));
        let written = std::fs::create_dir_all(dir)
            .map_err(|e| e.to_string())
            .and_then(|()| serde_json::to_string_pretty(&file).map_err(|e| e.to_string()))
            .and_then(|text| std::fs::write(&path, text + "\n").map_err(|e| e.to_string()));
        if let Err(e) = written {
            // The sweep goes on; the failure line says the file is missing.
            let reason = r.failure.take().unwrap_or_default();
            r.failure = Some(format!("{reason} (not saved to {}: {e})", path.display()));
        }
    }
    r
}

fn summarize(family: &'static str, rs: &[VariantResult], refusals: &[String]) -> Summary {
    let solved = rs.iter().filter(|r| r.success).count();
    let mut clear: Vec<f64> = rs
        .iter()
        .map(|r| r.min_exact_clearance)
        .filter(|c| !c.is_nan())
        .collect();
    clear.sort_by(f64::total_cmp);
    let mut times: Vec<f64> = rs
        .iter()
        .map(|r| r.solve_ms)
        .filter(|t| t.is_finite())
        .collect();
    times.sort_by(f64::total_cmp);
    let mut refused: Vec<(String, usize)> = Vec::new();
    for reason in refusals {
        match refused.iter_mut().find(|(r, _)| r == reason) {
            Some((_, n)) => *n += 1,
            None => refused.push((reason.clone(), 1)),
        }
    }
    refused.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    Summary {
        family,
        variants: rs.len(),
        solved,
        success_rate: if rs.is_empty() {
            f64::NAN
        } else {
            solved as f64 / rs.len() as f64
        },
        straight_line_collides: rs
            .iter()
            .filter(|r| r.straight_line_collides == Some(true))
            .count(),
        clearance_nonnegative: rs.iter().filter(|r| r.min_exact_clearance >= 0.0).count(),
        clearance_m: [
            clear.first().copied().unwrap_or(f64::NAN),
            percentile(&clear, 5.0),
            percentile(&clear, 50.0),
            clear.last().copied().unwrap_or(f64::NAN),
        ],
        time_ms: [
            times.first().copied().unwrap_or(f64::NAN),
            percentile(&times, 50.0),
            percentile(&times, 90.0),
            times.last().copied().unwrap_or(f64::NAN),
        ],
        refused,
    }
}

/// Runs `mott sweep`.
pub fn run(args: Args) -> CmdResult {
    if !(args.radius.is_finite() && args.radius >= 0.0) {
        return Err(format!("--radius must be >= 0, got {}", args.radius).into());
    }
    if !(args.shift.is_finite() && args.shift >= 0.0) {
        return Err(format!("--shift must be >= 0, got {}", args.shift).into());
    }
    if !(args.book_shift.is_finite() && args.book_shift >= 0.0) {
        return Err(format!("--book-shift must be >= 0, got {}", args.book_shift).into());
    }
    if !(args.book_yaw.is_finite() && args.book_yaw >= 0.0) {
        return Err(format!("--book-yaw must be >= 0, got {}", args.book_yaw).into());
    }
    if !(args.joint_spread.is_finite() && args.joint_spread >= 0.0) {
        return Err(format!("--joint-spread must be >= 0, got {}", args.joint_spread).into());
    }
    let families: [(&'static str, usize); 4] = [
        ("freebody", args.freebody),
        ("bookshelf", args.bookshelf),
        ("drone", args.drone),
        ("dual_arm", args.dual_arm),
    ];
    let total: usize = families.iter().map(|f| f.1).sum();
    let bar = BatchProgress::new(total as u64, "sweep", args.quiet || args.json);
    let mut all = Vec::new();
    let mut summaries = Vec::new();
    for (family, n) in families {
        if n == 0 {
            continue;
        }
        let mut refusals = Vec::new();
        let mut results = Vec::new();
        for index in 0..n {
            bar.set_message(&format!("{family} variant {index}"));
            let r = run_variant(family, index, &args, &mut refusals);
            if !r.success && !args.json {
                bar.println(&format!(
                    "  {family} variant {index}: FAILED ({}){}",
                    r.status,
                    r.failure
                        .as_deref()
                        .map(|f| format!(": {f}"))
                        .unwrap_or_default()
                ));
            }
            bar.inc(&format!("{family} variant {index}"));
            results.push(r);
        }
        summaries.push(summarize(family, &results, &refusals));
        all.extend(results);
    }
    bar.finish();
    if args.json {
        let out = serde_json::json!({
            "seed": args.seed,
            "radius_m": args.radius,
            "shift_m": args.shift,
            "book_shift_m": args.book_shift,
            "book_yaw_rad": args.book_yaw,
            "joint_spread_rad": args.joint_spread,
            "summaries": summaries,
            "variants": all,
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    outln!(
        "mott sweep: seed {}, freebody starts and goals moved <= {} m, the book's start moved <= {} m and turned <= {} rad, drone obstacles moved <= {} m, dual-arm goal joints moved <= {} rad; safe mode, method mott",
        args.seed,
        args.shift,
        args.book_shift,
        args.book_yaw,
        args.radius,
        args.joint_spread
    );
    for s in &summaries {
        outln!(
            "\n{}: {}/{} solved ({:.1} %), {} with a colliding straight line",
            s.family,
            s.solved,
            s.variants,
            100.0 * s.success_rate,
            s.straight_line_collides
        );
        outln!(
            "  exact clearance (m): min {:.4}  p5 {:.4}  median {:.4}  max {:.4}  ({} of {} >= 0)",
            s.clearance_m[0],
            s.clearance_m[1],
            s.clearance_m[2],
            s.clearance_m[3],
            s.clearance_nonnegative,
            s.variants
        );
        outln!(
            "  solve time (ms):     min {:.0}  median {:.0}  p90 {:.0}  max {:.0}",
            s.time_ms[0],
            s.time_ms[1],
            s.time_ms[2],
            s.time_ms[3]
        );
        if !s.refused.is_empty() {
            let list: Vec<String> = s.refused.iter().map(|(r, n)| format!("{n} {r}")).collect();
            outln!("  refused draws: {}", list.join(", "));
        }
        let failures: Vec<&VariantResult> = all
            .iter()
            .filter(|r| r.family == s.family && !r.success)
            .collect();
        if failures.is_empty() {
            outln!("  failures: none");
        } else {
            outln!("  failures:");
            for f in failures {
                outln!(
                    "    variant {:>3}: {}  clearance {:.4} m  {:.0} ms  {}",
                    f.index,
                    f.status,
                    f.min_exact_clearance,
                    f.solve_ms,
                    f.failure.as_deref().unwrap_or("")
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_and_rng_are_stable() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert_eq!(percentile(&v, 50.0), 5.0);
        assert_eq!(percentile(&v, 90.0), 9.0);
        assert_eq!(percentile(&v, 5.0), 1.0);
        assert!(percentile(&[], 50.0).is_nan());
        let a: Vec<f64> = (0..4)
            .map(|_| Rng::for_variant(7, 1, 3).symmetric())
            .collect();
        assert!(a.iter().all(|&x| x == a[0] && (-1.0..1.0).contains(&x)));
        assert_ne!(
            Rng::for_variant(7, 1, 3).next(),
            Rng::for_variant(7, 1, 4).next()
        );
    }

    fn args(seed: u64) -> Args {
        Args {
            freebody: 0,
            bookshelf: 0,
            drone: 0,
            dual_arm: 0,
            seed,
            radius: 0.3,
            shift: 0.15,
            book_shift: 0.1,
            book_yaw: 0.3,
            joint_spread: 0.15,
            json: false,
            quiet: true,
            save_failures: None,
            sequential: false,
            active_distance: ActiveSet::Auto,
            active_start_only: false,
            no_crossing_subknots: false,
            sets: Sets::Auto,
            convexify: false,
            start: Start::Auto,
        }
    }

    /// What `--save-failures` writes loads again as the same scene.
    #[test]
    fn a_saved_variant_loads_as_the_same_scene() {
        for family in ["freebody", "bookshelf", "drone", "dual_arm"] {
            let (drawn, _, _) = draw_variant(family, 3, &args(5)).unwrap();
            let (scene, file) = drawn.expect("a valid draw");
            let text = serde_json::to_string_pretty(&file).unwrap();
            let again = SceneFile::parse(&text, "saved").unwrap();
            let loaded = crate::commands::scenes::loader()
                .build(&again, "saved", None)
                .unwrap();
            assert_eq!(loaded.start, scene.start, "{family}");
            assert_eq!(loaded.goal, scene.goal, "{family}");
            // The moved obstacles are where they were.
            let clear = |s: &mott_trajopt::scene::Scene| s.exact_clearances(&s.start).unwrap();
            assert_eq!(clear(&loaded), clear(&scene), "{family}");
            for (a, b) in loaded.bodies.iter().zip(&scene.bodies) {
                assert_eq!(a.name, b.name);
                assert_eq!(
                    a.polytope.vertices(),
                    b.polytope.vertices(),
                    "{family}: {}",
                    a.name
                );
            }
        }
    }

    /// Variants are reproducible from the seed, within the bounds, and
    /// valid scenes (the loader checked start and goal); no solve here.
    #[test]
    fn variants_are_seeded_bounded_and_valid() {
        for family in ["freebody", "bookshelf", "drone", "dual_arm"] {
            for index in 0..4 {
                let (a, changes, _) = draw_variant(family, index, &args(5)).unwrap();
                let (b, again, _) = draw_variant(family, index, &args(5)).unwrap();
                let (a, b) = (a.expect("a valid draw").0, b.unwrap().0);
                assert_eq!(changes, again, "{family} {index}: not reproducible");
                assert_eq!(a.start, b.start);
                assert_eq!(a.goal, b.goal);
                let (_, other, _) = draw_variant(family, index, &args(6)).unwrap();
                assert_ne!(changes, other, "{family} {index}: the seed does not matter");
                for (name, d) in &changes {
                    let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
                    let bound = match (family, name.ends_with(".yaw")) {
                        ("drone", _) | ("bookshelf", true) => 0.3,
                        ("bookshelf", false) => 0.1,
                        _ => 0.15,
                    };
                    assert!(norm > 0.0, "{family} {index}: {name} not moved");
                    assert!(
                        norm <= bound + 1e-12,
                        "{family} {index}: {name} moved {norm}"
                    );
                }
                let moved = match family {
                    "freebody" => 4,
                    "bookshelf" => 2,
                    "drone" => 5,
                    _ => 14,
                };
                assert_eq!(changes.len(), moved, "{family} {index}");
                for q in [&a.start, &a.goal] {
                    assert!(a.exact_clearances(q).unwrap().iter().all(|&c| c > 0.0));
                }
            }
        }
    }
}
