//! The static scene runner behind `mott static`.
//!
//! For each `rho` and each pair of [`crate::scene::StaticScene`]: smooth
//! both polytopes (paper and one-sided), compute the exact polytope
//! distance (GJK/EPA), the reference distance of the smoothed sets
//! ([`crate::reference`]), the dedicated MOTT solve ([`MottSolver::query`],
//! timed), the minimum-scaling LP ([`crate::min_scaling`], timed) and,
//! optionally, the Ipopt MOTT solve through `mott-program`
//! ([`crate::program`], timed). Pairs whose smoothed set is empty are
//! counted apart. Times are means over pairs of one pair's time (for the
//! dedicated solver and the LP the median of three solves; Ipopt one).
//! The approximation error is the paper's Table I metric
//! `(phi_mott - phi_exact) / phi_exact` over the non-penetrating pairs.

use crate::distance::polytope_distance;
use crate::error::Result;
use crate::min_scaling::min_scaling_lp;
use crate::reference::smooth_distance;
use crate::scene::StaticScene;
use crate::smooth::{SmoothPolytope, Smoothing, ybar};
use crate::solver::MottSolver;
use serde::Serialize;
use std::time::Instant;

/// The paper's Table I: mean solve time (ms) and mean % error, rho 1..9.
pub const PAPER_TABLE_I: [(f64, f64); 9] = [
    (24.30, 18.34),
    (98.37, 10.39),
    (58.48, 6.81),
    (76.24, 4.93),
    (29.30, 3.81),
    (65.31, 3.08),
    (32.25, 2.80),
    (53.45, 2.21),
    (54.85, 1.93),
];

/// Median % error of the paper's construction on these pairs (scenes.md).
pub const SPEC_MEDIAN_PCT: [f64; 9] = [74.4, 35.9, 24.8, 19.4, 15.6, 14.3, 12.1, 10.6, 8.3];

/// What to run.
#[derive(Debug, Clone)]
pub struct StaticOptions {
    /// Exponents.
    pub rho: Vec<u32>,
    /// Run the Ipopt MOTT solve too.
    pub ipopt: bool,
    /// Keep one record per pair and rho.
    pub records: bool,
    /// Only the first `n` pairs (all when `None`).
    pub limit: Option<usize>,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            rho: (1..=9).collect(),
            ipopt: true,
            records: false,
            limit: None,
        }
    }
}

/// Error statistics of one smoothing at one rho.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ErrorStats {
    /// Pairs whose smoothed sets exist.
    pub pairs: usize,
    /// Pairs with an empty smoothed set (counted apart).
    pub empty: usize,
    /// Non-penetrating pairs used for the error.
    pub apart: usize,
    /// Mean % error (Table I metric).
    pub mean_pct: f64,
    /// Median % error.
    pub median_pct: f64,
    /// Mean absolute error, mm.
    pub mean_mm: f64,
    /// Largest vertex inset `h` over the bodies, m.
    pub max_inset: f64,
}

/// The summary of one rho (the `--json` object).
#[derive(Debug, Clone, Serialize)]
pub struct RhoSummary {
    /// The exponent.
    pub rho: u32,
    /// Pairs run (smoothed sets exist).
    pub pairs: usize,
    /// Pairs with an empty paper smoothed set, counted apart.
    pub empty: usize,
    /// Failures of any method (error, or solver error above 1e-6 m).
    pub failures: usize,
    /// Failures of the dedicated solver.
    pub fast_failures: usize,
    /// Dedicated solves that needed the reference fallback.
    pub fast_fallbacks: usize,
    /// Failures of the Ipopt solve (when run).
    pub ipopt_failures: usize,
    /// Mean Ipopt MOTT solve time per pair, ms (when run).
    pub ipopt_ms: Option<f64>,
    /// Mean dedicated solve time per pair, us.
    pub fast_us: f64,
    /// Mean minimum-scaling LP time per pair, us.
    pub dcol_us: f64,
    /// Largest |phi_mott - phi_reference| of the dedicated solver, m.
    pub solver_error_max: f64,
    /// Largest |phi_ipopt - phi_reference|, m (when run).
    pub ipopt_error_max: Option<f64>,
    /// Mean % approximation error of the paper's smoothing.
    pub error_pct: f64,
    /// Median % error.
    pub error_median_pct: f64,
    /// Mean absolute error, mm.
    pub error_mean_mm: f64,
    /// The paper's smoothing in full.
    pub paper: ErrorStats,
    /// The one-sided smoothing.
    pub one_sided: ErrorStats,
    /// Table I of the paper: mean solve time, ms.
    pub paper_table_ms: Option<f64>,
    /// Table I of the paper: mean % error.
    pub paper_table_pct: Option<f64>,
    /// The spec's median % of the paper's construction.
    pub spec_median_pct: Option<f64>,
}

/// One pair at one rho (the `--pairs` records).
#[derive(Debug, Clone, Serialize)]
pub struct PairRecord {
    /// Pair index.
    pub pair: usize,
    /// Exponent.
    pub rho: u32,
    /// World vertices of body i.
    pub vertices_i: Vec<[f64; 3]>,
    /// World vertices of body j.
    pub vertices_j: Vec<[f64; 3]>,
    /// Exact polytope signed distance.
    pub phi_exact: f64,
    /// Reference distance of the paper's smoothed sets (None: empty set).
    pub phi_reference: Option<f64>,
    /// Dedicated MOTT solve, paper smoothing.
    pub phi_fast: Option<f64>,
    /// Ipopt MOTT solve, paper smoothing.
    pub phi_ipopt: Option<f64>,
    /// Minimum scaling `alpha - 1`.
    pub phi_dcol: Option<f64>,
    /// Reference distance of the one-sided smoothed sets.
    pub phi_one_sided: Option<f64>,
    /// Dedicated MOTT solve, one-sided smoothing.
    pub phi_fast_one_sided: Option<f64>,
}

/// The whole run.
#[derive(Debug, Clone, Serialize)]
pub struct StaticReport {
    /// One summary per rho.
    pub summaries: Vec<RhoSummary>,
    /// Per pair and rho (if asked).
    pub records: Vec<PairRecord>,
}

fn stats(errs: &[(f64, f64)], pairs: usize, empty: usize, max_inset: f64) -> ErrorStats {
    let mut pct: Vec<f64> = errs.iter().map(|e| 100.0 * e.0 / e.1).collect();
    let n = pct.len().max(1) as f64;
    let mean_pct = pct.iter().sum::<f64>() / n;
    let mean_mm = errs.iter().map(|e| e.0.abs() * 1e3).sum::<f64>() / n;
    pct.sort_by(f64::total_cmp);
    let median_pct = if pct.is_empty() {
        f64::NAN
    } else if pct.len() % 2 == 1 {
        pct[pct.len() / 2]
    } else {
        0.5 * (pct[pct.len() / 2 - 1] + pct[pct.len() / 2])
    };
    ErrorStats {
        pairs,
        empty,
        apart: errs.len(),
        mean_pct,
        median_pct,
        mean_mm,
        max_inset,
    }
}

/// Runs the static scene.
pub fn run_static(scene: &StaticScene, opts: &StaticOptions) -> Result<StaticReport> {
    let pairs: Vec<_> = scene
        .pairs
        .iter()
        .take(opts.limit.unwrap_or(usize::MAX))
        .collect();
    let exact = pairs
        .iter()
        .enumerate()
        .map(|(p, [a, b])| {
            polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose)
                .map_err(|e| e.context(format!("pair {p}")))
        })
        .collect::<Result<Vec<_>>>()?;
    let ybars = pairs
        .iter()
        .enumerate()
        .map(|(p, [a, b])| -> Result<[Vec<f64>; 2]> {
            Ok([
                ybar(&a.polytope).map_err(|e| e.context(format!("pair {p}, body i")))?,
                ybar(&b.polytope).map_err(|e| e.context(format!("pair {p}, body j")))?,
            ])
        })
        .collect::<Result<Vec<_>>>()?;
    // minimum scaling does not depend on rho: time it once per pair
    let mut dcol = Vec::with_capacity(pairs.len());
    let mut dcol_time = 0.0;
    for [a, b] in &pairs {
        let mut times = [0.0f64; 3];
        let mut r = Err(crate::GeometryError::Empty);
        for t_k in &mut times {
            let t = Instant::now();
            r = min_scaling_lp(&a.polytope, &a.pose, &b.polytope, &b.pose).map(|r| r.0 - 1.0);
            *t_k = t.elapsed().as_secs_f64();
        }
        times.sort_by(f64::total_cmp);
        dcol_time += times[1];
        dcol.push(r);
    }
    let dcol_us = dcol_time * 1e6 / pairs.len().max(1) as f64;
    let dcol_failures = dcol.iter().filter(|r| r.is_err()).count();
    let solver = MottSolver::default();
    let mut summaries = Vec::new();
    let mut records = Vec::new();
    for &rho in &opts.rho {
        let mut errs = [Vec::new(), Vec::new()];
        let mut counts = [(0usize, 0usize), (0, 0)];
        let mut insets = [0.0f64, 0.0];
        let (mut fast_time, mut fast_n, mut fast_fail, mut fast_fb, mut serr) =
            (0.0, 0usize, 0usize, 0usize, 0.0f64);
        let (mut ip_time, mut ip_n, mut ip_fail, mut ip_err) = (0.0, 0usize, 0usize, 0.0f64);
        for (p, [a, b]) in pairs.iter().enumerate() {
            let mut rec = PairRecord {
                pair: p,
                rho,
                vertices_i: a
                    .polytope
                    .vertices()
                    .iter()
                    .map(|v| a.pose.transform_point(v).coords.into())
                    .collect(),
                vertices_j: b
                    .polytope
                    .vertices()
                    .iter()
                    .map(|v| b.pose.transform_point(v).coords.into())
                    .collect(),
                phi_exact: exact[p].phi,
                phi_reference: None,
                phi_fast: None,
                phi_ipopt: None,
                phi_dcol: dcol[p].as_ref().ok().copied(),
                phi_one_sided: None,
                phi_fast_one_sided: None,
            };
            for (s, sm) in [Smoothing::Paper, Smoothing::OneSided]
                .into_iter()
                .enumerate()
            {
                let si = SmoothPolytope::with_ybar(&a.polytope, ybars[p][0].clone(), rho, sm);
                let sj = SmoothPolytope::with_ybar(&b.polytope, ybars[p][1].clone(), rho, sm);
                let (si, sj) = match (si, sj) {
                    (Ok(si), Ok(sj)) => (si, sj),
                    (Err(e), _) | (_, Err(e)) => {
                        if matches!(e, crate::GeometryError::EmptySmoothedSet { .. }) {
                            counts[s].1 += 1;
                            continue;
                        }
                        return Err(
                            e.context(format!("pair {p}, {} smoothing at rho {rho}", sm.name()))
                        );
                    }
                };
                counts[s].0 += 1;
                if opts.records || p < 4 {
                    // the inset is costly: a sample of bodies unless records are asked
                    insets[s] = insets[s].max(si.inset()?).max(sj.inset()?);
                }
                let r = smooth_distance(&si, &a.pose, &sj, &b.pose, &[exact[p].normal])
                    .map_err(|e| e.context(format!("pair {p}, reference distance")))?;
                // the median of three solves: one pair's time without the
                // noise of a cold cache or a preemption
                let mut times = [0.0f64; 3];
                let mut fast = Err(crate::GeometryError::Empty);
                for t_k in &mut times {
                    let t = Instant::now();
                    fast = solver.query(&si, &a.pose, &sj, &b.pose);
                    *t_k = t.elapsed().as_secs_f64();
                }
                times.sort_by(f64::total_cmp);
                let dt = times[1];
                let fast_phi = match &fast {
                    Ok(f) => Some(f.phi),
                    Err(_) => None,
                };
                if sm == Smoothing::Paper {
                    fast_time += dt;
                    fast_n += 1;
                    match &fast {
                        Ok(f) => {
                            if f.fallback {
                                fast_fb += 1;
                            }
                            let e = (f.phi - r.phi).abs();
                            serr = serr.max(e);
                            if e > 1e-6 {
                                fast_fail += 1;
                            }
                        }
                        Err(_) => fast_fail += 1,
                    }
                    rec.phi_reference = Some(r.phi);
                    rec.phi_fast = fast_phi;
                    if opts.ipopt {
                        let t = Instant::now();
                        let ip = crate::program::ipopt_query(&si, &a.pose, &sj, &b.pose, false);
                        ip_time += t.elapsed().as_secs_f64();
                        ip_n += 1;
                        match ip {
                            Ok(s) => {
                                let e = (s.phi - r.phi).abs();
                                ip_err = ip_err.max(e);
                                if e > 1e-6 {
                                    ip_fail += 1;
                                }
                                rec.phi_ipopt = Some(s.phi);
                            }
                            Err(_) => ip_fail += 1,
                        }
                    }
                } else {
                    rec.phi_one_sided = Some(r.phi);
                    rec.phi_fast_one_sided = fast_phi;
                    if fast_phi.is_none_or(|f| (f - r.phi).abs() > 1e-6) {
                        fast_fail += 1;
                    }
                }
                if exact[p].phi > 0.0 {
                    errs[s].push((r.phi - exact[p].phi, exact[p].phi));
                }
            }
            if opts.records {
                records.push(rec);
            }
        }
        let paper = stats(&errs[0], counts[0].0, counts[0].1, insets[0]);
        let one = stats(&errs[1], counts[1].0, counts[1].1, insets[1]);
        let idx = (rho as usize).checked_sub(1).filter(|&i| i < 9);
        summaries.push(RhoSummary {
            rho,
            pairs: counts[0].0,
            empty: counts[0].1,
            failures: fast_fail + ip_fail + dcol_failures,
            fast_failures: fast_fail,
            fast_fallbacks: fast_fb,
            ipopt_failures: ip_fail,
            ipopt_ms: (ip_n > 0).then(|| ip_time * 1e3 / ip_n as f64),
            fast_us: fast_time * 1e6 / fast_n.max(1) as f64,
            dcol_us,
            solver_error_max: serr,
            ipopt_error_max: (ip_n > 0).then_some(ip_err),
            error_pct: paper.mean_pct,
            error_median_pct: paper.median_pct,
            error_mean_mm: paper.mean_mm,
            paper,
            one_sided: one,
            paper_table_ms: idx.map(|i| PAPER_TABLE_I[i].0),
            paper_table_pct: idx.map(|i| PAPER_TABLE_I[i].1),
            spec_median_pct: idx.map(|i| SPEC_MEDIAN_PCT[i]),
        });
    }
    Ok(StaticReport { summaries, records })
}

/// The human-readable table of a report.
pub fn format_table(report: &StaticReport) -> String {
    let mut s = String::new();
    s += "rho | pairs empty fail fb | ipopt ms | fast us | dcol us | solver err | paper: mean% median% mm | one-sided: mean% median% mm | Table I ms  % | spec median%\n";
    for r in &report.summaries {
        s += &format!(
            "{:>3} | {:>5} {:>5} {:>4} {:>2} | {:>8} | {:>7.1} | {:>7.1} | {:>10.1e} | {:>11.2} {:>7.2} {:>5.2} | {:>15.2} {:>7.2} {:>5.2} | {:>8} {:>5} | {:>6}\n",
            r.rho,
            r.pairs,
            r.empty,
            r.failures,
            r.fast_fallbacks,
            r.ipopt_ms.map_or("-".to_string(), |v| format!("{v:.2}")),
            r.fast_us,
            r.dcol_us,
            r.solver_error_max,
            r.paper.mean_pct,
            r.paper.median_pct,
            r.paper.mean_mm,
            r.one_sided.mean_pct,
            r.one_sided.median_pct,
            r.one_sided.mean_mm,
            r.paper_table_ms
                .map_or("-".to_string(), |v| format!("{v:.2}")),
            r.paper_table_pct
                .map_or("-".to_string(), |v| format!("{v:.2}")),
            r.spec_median_pct
                .map_or("-".to_string(), |v| format!("{v:.1}")),
        );
    }
    s
}
