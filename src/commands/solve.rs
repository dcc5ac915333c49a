//! `mott solve`: one trajectory solve of a scene.
//!
//! ```text
//! mott solve SCENE [--method mott|mott-literal|mott-bilevel|dcol] [--rho N]
//!                  [--smoothing paper|one-sided] [--safe | --unsafe] [--knots N]
//!                  [--backend interior-point|ipopt] [--elastic W] [--curvature-floor F]
//!                  [--sets inner|outer|auto] [--outer] [--continuation STAGES]
//!                  [--active-distance D|all|auto] [--active-start-only]
//!                  [--cold-mu MU] [--start auto|line|fastest] [--convexify] [--verbose]
//!                  [--print-level N] [--json] [--out DIR] [--quiet]
//! ```
//!
//! `SCENE` is a scene file or a bundled scene name. The safe mode is on
//! unless `--unsafe` is given (see `mott_trajopt::solve`). Without
//! `--json` a summary is printed; with it, the report (schema in
//! `docs/cli.md`). `--out DIR` writes `result.json`, `filmstrip.png`,
//! `convergence.png` and `viewer.html`. The exit status is 0 only when the
//! solve succeeded (in safe mode: exact clearance certified non-negative).

use super::CmdResult;
use super::progress::Progress;
use mott_geometry::Smoothing;
use mott_trajopt::{
    AcceptableStop, ActiveSet, Backend, Method, ProgressEvent, Sets, SolveOptions, SolveReport,
    Stage, Start, solve,
};
use std::path::PathBuf;

/// Arguments of `mott solve`.
#[derive(clap::Args)]
pub struct Args {
    /// A scene file, or a bundled trajectory scene (freebody, bookshelf,
    /// drone, dual_arm).
    pub scene: String,
    /// How non-penetration is stated: `mott` (the MOTT conditions in
    /// full-rank form), `mott-literal` (the paper's equations),
    /// `mott-bilevel` (the MOTT query inside each evaluation, implicit
    /// derivatives), `dcol` (minimum scaling, an LP inside each evaluation).
    #[arg(long, default_value = "mott", value_parser = ["mott", "mott-literal", "mott-bilevel", "dcol"])]
    pub method: String,
    #[command(flatten)]
    pub common: SolveArgs,
    /// Print one line per round (rounds, sub-knots, clearance) on stderr.
    #[arg(long)]
    pub verbose: bool,
    /// The NLP solver's own log on stdout, one line per iteration of every
    /// solve, at this level (the solver's `print_level`: 0-3 for the
    /// interior-point backend, 2 and 3 adding its line-search and
    /// regularization events; 0-12 for Ipopt). It turns the progress line
    /// off; not with `--json`, whose report is on stdout too.
    #[arg(long, value_name = "N", conflicts_with = "json")]
    pub print_level: Option<u8>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write result.json and the pictures into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress line.
    #[arg(long)]
    pub quiet: bool,
}

/// The options shared by `solve` and `bench`.
#[derive(clap::Args, Clone)]
pub struct SolveArgs {
    /// The superquadric exponent parameter (default: the scene's).
    #[arg(long)]
    pub rho: Option<u32>,
    /// The smoothing of the polytopes (default: the scene's).
    #[arg(long, value_parser = ["paper", "one-sided"])]
    pub smoothing: Option<String>,
    /// Safe mode: guarantee exact clearance at and between knots (the
    /// default).
    #[arg(long, conflicts_with = "unsafe_mode")]
    pub safe: bool,
    /// Turn the safe mode off: only the smoothed sets are kept apart.
    #[arg(long = "unsafe")]
    pub unsafe_mode: bool,
    /// Number of knots (default: the scene's).
    #[arg(long)]
    pub knots: Option<usize>,
    /// The NLP solver.
    #[arg(long, default_value = "interior-point", value_parser = ["interior-point", "ipopt"])]
    pub backend: String,
    /// The Hessian of the Lagrangian with `--backend ipopt`: `exact` (the
    /// default) or `limited-memory` (Ipopt's L-BFGS, a quasi-Newton
    /// Hessian as SNOPT's in the paper). The interior-point backend has
    /// exact Hessians only.
    #[arg(long, value_parser = ["exact", "limited-memory"])]
    pub hessian: Option<String>,
    /// Price of a unit of violated offset in the first round (elastic
    /// mode; default 1000); 0 for hard offset bounds.
    #[arg(long, allow_hyphen_values = true)]
    pub elastic: Option<f64>,
    /// Curvature floor gamma of the smoothed bodies (default 0.1).
    #[arg(long, allow_hyphen_values = true)]
    pub curvature_floor: Option<f64>,
    /// Which side of the polytopes the smoothed sets lie on: `inner`,
    /// `outer` (containing them: `phi >= 0` keeps the exact bodies apart at
    /// the knots) or `auto` (the default: outer for `mott` with the
    /// auxiliary solve in safe mode when the start and the goal are clear
    /// under them, inner otherwise; solved again with inner sets if the
    /// outer ones fail).
    #[arg(long, value_name = "inner|outer|auto", default_value = "auto")]
    pub sets: Sets,
    /// Outer approximations of the polytopes (`--sets outer`).
    #[arg(long, conflicts_with = "sets")]
    pub outer: bool,
    /// Continuation stages before the scene's bodies, comma-separated: `gF`
    /// (the scene's bodies with curvature floor F) or `SMOOTHING:RHO[:F]`;
    /// `none` for no stage (default: none for mott with the interior-point
    /// backend and for the bi-level methods, `g1.0` for mott-literal and
    /// for mott with `--backend ipopt` or `--no-auxiliary-solve`).
    #[arg(long, value_delimiter = ',')]
    pub continuation: Vec<String>,
    /// Evaluate the constraints on the calling thread only (by default a
    /// long evaluation is split with a second thread; the iterates are the
    /// same).
    #[arg(long)]
    pub sequential: bool,
    /// In safe mode, do not solve again from the other start (without the
    /// continuation, or through it for `mott` with the auxiliary solve)
    /// when the solve fails.
    #[arg(long)]
    pub no_retry: bool,
    /// With `--method mott` and the interior-point backend, do not solve
    /// the MOTT unknowns at the solver's trial points: step them linearly
    /// like every other variable, inside their boxes (the single-level
    /// program solved as a general NLP, as before 2026-12-15).
    #[arg(long)]
    pub no_auxiliary_solve: bool,
    /// In safe mode, the active set: with a distance D (m), a pair gets a
    /// collision constraint at a knot only where it is closer than D at the
    /// start or on the straight line at its fastest timing, or once a round
    /// brings it closer than D; `all`: every pair at every knot; `auto`
    /// (the default): the scene's `active_distance` (else D = 0.1) in safe
    /// mode, `all` without it. The verification still checks every pair.
    #[arg(long, value_name = "D|all|auto", default_value = "auto")]
    pub active_distance: ActiveSet,
    /// The initial barrier parameter of the cold solves with the
    /// interior-point backend (the first solve, its restart, the elastic
    /// retries, the continuation stages; default: 0.3 for `mott` and
    /// `mott-bilevel`, 0.1 for the other methods)
    #[arg(long, value_name = "MU")]
    pub cold_mu: Option<f64>,
    /// When a solve of the interior-point backend that does not reach its
    /// tolerance stops as acceptable: `N:CHANGE`, after N consecutive
    /// acceptable iterates each changing the objective by at most CHANGE
    /// (relative), or `ipopt` (15 iterates, no objective test). Default:
    /// `3:1e-5` for `mott` and `mott-bilevel`, `ipopt` for the others
    #[arg(long, value_name = "N:CHANGE|ipopt")]
    pub acceptable_stop: Option<AcceptableStop>,
    /// The start of the first solve: `line` (the straight line from start
    /// to goal, knot t at t / (T - 1) of the way), `fastest` (the same line
    /// at the fastest timing the velocity limits allow, the goal held once
    /// reached) or `auto` (the default: `fastest` where some pair's outer
    /// sets overlap at the start or the goal, as in the bookshelf's slot,
    /// `line` otherwise).
    #[arg(long, value_name = "auto|line|fastest", default_value = "auto")]
    pub start: Start,
    /// With an active set that has a distance, choose it from the start's
    /// knots only, not also from the straight line at its fastest timing
    /// (the rule before 2026-12-16).
    #[arg(long)]
    pub active_start_only: bool,
    /// In safe mode with outer sets, do not give a pair of two free bodies
    /// sub-knots from the first solve on at the middle of the segments
    /// where the two overlap on the straight line at its fastest timing
    /// (the repair rounds then add sub-knots only where a solve needs them).
    #[arg(long)]
    pub no_crossing_subknots: bool,
    /// With `mott` or `mott-bilevel` and the interior-point backend: on an
    /// iteration whose exact Hessian has the wrong inertia, remove the
    /// negative curvature of each pair's reduced Hessian instead of
    /// regularizing every direction (off by default: fewer iterations, but
    /// not less time on every scene; docs/trajectory.md, "Convexified
    /// Hessians").
    #[arg(long)]
    pub convexify: bool,
}

/// A continuation stage from the command line: `gF` (curvature floor F
/// on the scene's bodies) or `SMOOTHING:RHO[:F]`.
fn parse_stage(text: &str, default_floor: f64) -> Result<Stage, String> {
    let bad = || format!("bad continuation stage `{text}` (expected gF or SMOOTHING:RHO[:F])");
    if let Some(f) = text.strip_prefix('g') {
        let f: f64 = f.parse().map_err(|_| bad())?;
        return Ok(Stage {
            smoothing: None,
            rho: None,
            curvature_floor: f,
        });
    }
    let parts: Vec<&str> = text.split(':').collect();
    let smoothing = match parts.first() {
        Some(&"paper") => Smoothing::Paper,
        Some(&"one-sided") => Smoothing::OneSided,
        _ => return Err(bad()),
    };
    let rho = parts.get(1).ok_or_else(bad)?.parse().map_err(|_| bad())?;
    let f = match parts.get(2) {
        Some(f) => f.parse().map_err(|_| bad())?,
        None => default_floor,
    };
    Ok(Stage {
        smoothing: Some(smoothing),
        rho: Some(rho),
        curvature_floor: f,
    })
}

impl SolveArgs {
    /// The scene with the overrides applied, and the options of a solve
    /// with `method`.
    pub fn prepare(
        &self,
        scene: &str,
        method: Method,
    ) -> Result<(mott_trajopt::scene::Scene, SolveOptions), Box<dyn std::error::Error>> {
        let mut scene = super::scenes::load(scene)?;
        if let Some(rho) = self.rho {
            scene = scene.with_rho(rho)?;
        }
        if let Some(knots) = self.knots {
            scene = scene.with_knots(knots)?;
        }
        if let Some(s) = &self.smoothing {
            scene = scene.with_smoothing(if s == "paper" {
                Smoothing::Paper
            } else {
                Smoothing::OneSided
            });
        }
        let backend = Backend::from_name(&self.backend)
            .ok_or_else(|| format!("unknown backend `{}`", self.backend))?;
        let mut options = SolveOptions {
            method,
            backend,
            safe: !self.unsafe_mode,
            ..SolveOptions::default()
        };
        match (self.hessian.as_deref(), backend) {
            (Some("limited-memory"), Backend::Ipopt) => {
                options.ipopt.hessian = mott_program::HessianApproximation::LimitedMemory;
            }
            (Some("limited-memory"), _) => {
                return Err(format!(
                    "--hessian limited-memory needs --backend ipopt (the {} backend has exact Hessians only)",
                    backend.name()
                )
                .into());
            }
            (Some(_), Backend::Ipopt) => {
                options.ipopt.hessian = mott_program::HessianApproximation::Exact;
            }
            _ => {}
        }
        if let Some(w) = self.elastic {
            options.elastic = if w == 0.0 { None } else { Some(w) };
        }
        if let Some(f) = self.curvature_floor {
            options.curvature_floor = f;
        }
        options.sets = if self.outer { Sets::Outer } else { self.sets };
        options.parallel_evaluation = !self.sequential;
        options.retry_without_continuation = !self.no_retry;
        options.convexify = self.convexify;
        options.interior_point.solve_auxiliary = !self.no_auxiliary_solve;
        options.safe_settings.active_set = self.active_distance;
        options.safe_settings.active_fastest_timing = !self.active_start_only;
        options.safe_settings.crossing_subknots = !self.no_crossing_subknots;
        options.cold_mu = self.cold_mu;
        options.acceptable = self.acceptable_stop;
        options.start = self.start;
        if !self.continuation.is_empty() {
            options.continuation = Some(if self.continuation == ["none"] {
                Vec::new()
            } else {
                self.continuation
                    .iter()
                    .map(|t| parse_stage(t, options.curvature_floor))
                    .collect::<Result<_, _>>()?
            });
        }
        options.validate()?;
        Ok((scene, options))
    }
}

/// Solves with a live progress line.
pub fn solve_with_progress(
    scene: &mott_trajopt::scene::Scene,
    options: &SolveOptions,
    progress: &Progress,
    verbose: bool,
) -> Result<mott_trajopt::SolveOutcome, Box<dyn std::error::Error>> {
    progress.set_label(&scene.name);
    let outcome = solve(scene, options, &mut |e| match *e {
        ProgressEvent::Iteration {
            round,
            iteration,
            objective,
            primal_infeasibility,
            elapsed,
        } => progress.on_iteration(round, iteration, objective, primal_infeasibility, elapsed),
        ProgressEvent::Verified {
            round,
            min_clearance,
            safe,
            subknots,
        } if verbose => {
            let line = format!(
                "round {round}: min exact clearance {min_clearance:.3e} m, {}, {subknots} sub-knot(s)",
                if safe { "certified" } else { "not certified" }
            );
            if progress.is_hidden() {
                eprintln!("{line}");
            } else {
                progress.println(&line);
            }
        }
        _ => {}
    })?;
    progress.finish();
    Ok(outcome)
}

/// A few lines for people.
pub fn summary(r: &SolveReport) -> String {
    let mut s = format!(
        "{}  method {}  rho {}  smoothing {}  safe {}  sets {}  start {}  active {}\n  {}  {:.1} ms  {} iterations  {} round(s)  cost {:.6}\n  min exact clearance {:.4} m (knots {:.4} m)",
        r.scene,
        r.method,
        r.rho,
        r.smoothing,
        if r.safe { "on" } else { "off" },
        if r.outer_sets { "outer" } else { "inner" },
        r.start,
        r.active_distance
            .map_or_else(|| "all".to_string(), |d| format!("{d} m")),
        if r.success {
            "solved".to_string()
        } else {
            format!("FAILED ({})", r.status)
        },
        r.solve_ms,
        r.iterations,
        r.rounds,
        r.cost,
        r.min_exact_clearance,
        r.min_knot_clearance
    );
    if let Some(f) = &r.failure {
        s.push_str(&format!("\n  {f}"));
    } else if let Some(f) = &r.first_attempt_failure {
        s.push_str(&format!("\n  solved again (retry); the first attempt: {f}"));
    }
    s
}

/// Runs `mott solve`.
pub fn run(args: Args) -> CmdResult {
    let method = Method::from_name(&args.method)
        .ok_or_else(|| format!("unknown method `{}`", args.method))?;
    let (scene, mut options) = args.common.prepare(&args.scene, method)?;
    if let Some(level) = args.print_level {
        options.interior_point.print_level = level;
        options.ipopt.print_level = level;
        match options.backend {
            Backend::InteriorPoint => options.interior_point.validate()?,
            Backend::Ipopt => options.ipopt.validate()?,
        }
    }
    let progress = Progress::new(args.quiet || args.json || args.print_level.is_some());
    let outcome = solve_with_progress(&scene, &options, &progress, args.verbose)?;
    let report = &outcome.report;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(report)?);
    } else {
        outln!("{}", summary(report));
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)?;
        std::fs::write(
            dir.join("result.json"),
            serde_json::to_string_pretty(report)?,
        )?;
        let written = mott_viz::write_all(report, dir, &mott_viz::RenderOptions::default())?;
        if !args.json {
            outln!(
                "  wrote {}/result.json and {}",
                dir.display(),
                written
                    .paths()
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    if report.success {
        Ok(())
    } else {
        Err(format!("{} was not solved", report.scene).into())
    }
}
