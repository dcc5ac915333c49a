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

use crate::distance::{SignedDistance, polytope_distance};
use crate::error::Result;
use crate::min_scaling::min_scaling_lp;
use crate::reference::smooth_distance;
use crate::scene::{SceneBody, StaticScene};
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

/// The median of three runs of `f`: the last result and the median time
/// (s), one pair's time without the noise of a cold cache or a preemption.
fn median_of_three<T>(mut f: impl FnMut() -> T) -> (T, f64) {
    let mut times = [0.0f64; 3];
    let mut result = None;
    for t_k in &mut times {
        let t = Instant::now();
        result = Some(f());
        *t_k = t.elapsed().as_secs_f64();
    }
    times.sort_by(f64::total_cmp);
    (result.expect("three runs"), times[1])
}

/// What the pairs of one `rho` add up to, for its [`RhoSummary`]. Index
/// 0 of the arrays is the paper's smoothing, 1 the one-sided one.
#[derive(Default)]
struct RhoTally {
    /// Per smoothing: (reference minus exact, exact) of the pairs apart.
    errs: [Vec<(f64, f64)>; 2],
    /// Per smoothing: pairs smoothed, pairs with an empty smoothed set.
    counts: [(usize, usize); 2],
    /// Per smoothing: the largest inset of the bodies sampled.
    insets: [f64; 2],
    /// The dedicated solver on the paper's smoothing: time (s), solves,
    /// fallbacks, and the largest error against the reference.
    fast_time: f64,
    fast_n: usize,
    fast_fallbacks: usize,
    fast_error: f64,
    /// The dedicated solver's failures (errors, or more than 1e-6 from
    /// the reference), both smoothings.
    fast_failures: usize,
    /// The Ipopt solve: time (s), solves, failures, largest error.
    ip_time: f64,
    ip_n: usize,
    ip_failures: usize,
    ip_error: f64,
}

impl RhoTally {
    /// The summary of `rho`, with the minimum-scaling LP's time and
    /// failures (the same for every `rho`).
    fn summary(&self, rho: u32, dcol_us: f64, dcol_failures: usize) -> RhoSummary {
        let paper = stats(
            &self.errs[0],
            self.counts[0].0,
            self.counts[0].1,
            self.insets[0],
        );
        let one = stats(
            &self.errs[1],
            self.counts[1].0,
            self.counts[1].1,
            self.insets[1],
        );
        let idx = (rho as usize).checked_sub(1).filter(|&i| i < 9);
        RhoSummary {
            rho,
            pairs: self.counts[0].0,
            empty: self.counts[0].1,
            failures: self.fast_failures + self.ip_failures + dcol_failures,
            fast_failures: self.fast_failures,
            fast_fallbacks: self.fast_fallbacks,
            ipopt_failures: self.ip_failures,
            ipopt_ms: (self.ip_n > 0).then(|| self.ip_time * 1e3 / self.ip_n as f64),
            fast_us: self.fast_time * 1e6 / self.fast_n.max(1) as f64,
            dcol_us,
            solver_error_max: self.fast_error,
            ipopt_error_max: (self.ip_n > 0).then_some(self.ip_error),
            error_pct: paper.mean_pct,
            error_median_pct: paper.median_pct,
            error_mean_mm: paper.mean_mm,
            paper,
            one_sided: one,
            paper_table_ms: idx.map(|i| PAPER_TABLE_I[i].0),
            paper_table_pct: idx.map(|i| PAPER_TABLE_I[i].1),
            spec_median_pct: idx.map(|i| SPEC_MEDIAN_PCT[i]),
        }
    }
}

/// Body-frame vertices of `body` in the world.
fn world_vertices(body: &SceneBody) -> Vec<[f64; 3]> {
    body.polytope
        .vertices()
        .iter()
        .map(|v| body.pose.transform_point(v).coords.into())
        .collect()
}

/// The minimum-scaling LP on every pair (it does not depend on `rho`):
/// its offsets (`scale - 1`) and the mean over pairs of one pair's median
/// time (us).
fn timed_min_scaling(pairs: &[&[SceneBody; 2]]) -> (Vec<Result<f64>>, f64) {
    let mut dcol = Vec::with_capacity(pairs.len());
    let mut dcol_time = 0.0;
    for [a, b] in pairs {
        let (r, dt) = median_of_three(|| {
            min_scaling_lp(&a.polytope, &a.pose, &b.polytope, &b.pose).map(|r| r.0 - 1.0)
        });
        dcol_time += dt;
        dcol.push(r);
    }
    (dcol, dcol_time * 1e6 / pairs.len().max(1) as f64)
}

/// Per pair: the exact distance, and both bodies' facet widths `ybar`.
type Prepared = (Vec<SignedDistance>, Vec<[Vec<f64>; 2]>);

/// The exact distance and the facets' `ybar` of each pair (they do not
/// depend on `rho`), each error naming its pair (and body).
fn prepare(pairs: &[&[SceneBody; 2]]) -> Result<Prepared> {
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
    Ok((exact, ybars))
}

/// Runs the static scene.
pub fn run_static(scene: &StaticScene, opts: &StaticOptions) -> Result<StaticReport> {
    let pairs: Vec<_> = scene
        .pairs
        .iter()
        .take(opts.limit.unwrap_or(usize::MAX))
        .collect();
    let (exact, ybars) = prepare(&pairs)?;
    let (dcol, dcol_us) = timed_min_scaling(&pairs);
    let dcol_failures = dcol.iter().filter(|r| r.is_err()).count();
    let solver = MottSolver::default();
    let mut summaries = Vec::new();
    let mut records = Vec::new();
    for &rho in &opts.rho {
        let mut tally = RhoTally::default();
        for (p, [a, b]) in pairs.iter().enumerate() {
            let mut rec = PairRecord {
                pair: p,
                rho,
                vertices_i: world_vertices(a),
                vertices_j: world_vertices(b),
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
                            tally.counts[s].1 += 1;
                            continue;
                        }
                        return Err(
                            e.context(format!("pair {p}, {} smoothing at rho {rho}", sm.name()))
                        );
                    }
                };
                tally.counts[s].0 += 1;
                if opts.records || p < 4 {
                    // the inset is costly: a sample of bodies unless records are asked
                    tally.insets[s] = tally.insets[s].max(si.inset()?).max(sj.inset()?);
                }
                let r = smooth_distance(&si, &a.pose, &sj, &b.pose, &[exact[p].normal])
                    .map_err(|e| e.context(format!("pair {p}, reference distance")))?;
                let (fast, dt) = median_of_three(|| solver.query(&si, &a.pose, &sj, &b.pose));
                let fast_phi = fast.as_ref().ok().map(|f| f.phi);
                if sm == Smoothing::Paper {
                    tally.fast_time += dt;
                    tally.fast_n += 1;
                    match &fast {
                        Ok(f) => {
                            if f.fallback {
                                tally.fast_fallbacks += 1;
                            }
                            let e = (f.phi - r.phi).abs();
                            tally.fast_error = tally.fast_error.max(e);
                            if e > 1e-6 {
                                tally.fast_failures += 1;
                            }
                        }
                        Err(_) => tally.fast_failures += 1,
                    }
                    rec.phi_reference = Some(r.phi);
                    rec.phi_fast = fast_phi;
                    if opts.ipopt {
                        rec.phi_ipopt = ipopt_query(&mut tally, &si, &a.pose, &sj, &b.pose, r.phi);
                    }
                } else {
                    rec.phi_one_sided = Some(r.phi);
                    rec.phi_fast_one_sided = fast_phi;
                    if fast_phi.is_none_or(|f| (f - r.phi).abs() > 1e-6) {
                        tally.fast_failures += 1;
                    }
                }
                if exact[p].phi > 0.0 {
                    tally.errs[s].push((r.phi - exact[p].phi, exact[p].phi));
                }
            }
            if opts.records {
                records.push(rec);
            }
        }
        summaries.push(tally.summary(rho, dcol_us, dcol_failures));
    }
    Ok(StaticReport { summaries, records })
}

/// The Ipopt MOTT solve of one pair, timed once and counted in `tally`
/// against the reference offset `reference`; its offset if it solved.
fn ipopt_query(
    tally: &mut RhoTally,
    si: &SmoothPolytope,
    pose_i: &crate::Pose,
    sj: &SmoothPolytope,
    pose_j: &crate::Pose,
    reference: f64,
) -> Option<f64> {
    let t = Instant::now();
    let ip = crate::program::ipopt_query(si, pose_i, sj, pose_j, false);
    tally.ip_time += t.elapsed().as_secs_f64();
    tally.ip_n += 1;
    match ip {
        Ok(s) => {
            let e = (s.phi - reference).abs();
            tally.ip_error = tally.ip_error.max(e);
            if e > 1e-6 {
                tally.ip_failures += 1;
            }
            Some(s.phi)
        }
        Err(_) => {
            tally.ip_failures += 1;
            None
        }
    }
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
