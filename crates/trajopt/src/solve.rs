//! Solving a scene: build the program, run Ipopt, verify on the exact
//! polytopes, and in safe mode repair until the exact clearance is
//! non-negative everywhere.
//!
//! **Safe mode.** The smoothed sets are inner approximations, so
//! `phi >= 0` lets the true polytopes overlap by up to the insets (and
//! nothing is said between knots). The safe mode keeps a margin
//! `m[p][t]` on the offset of every pair at every knot and iterates:
//!
//! 1. solve with `phi_pt >= m[p][t]` (warm-started from the previous round);
//! 2. verify on the exact polytopes ([`crate::verify`]): exact distances at
//!    the knots, conservative advancement on the segments;
//! 3. where a knot has clearance below [`SafeSettings::target`], raise its
//!    margin by the deficit plus [`SafeSettings::step`]; where a segment is
//!    not certified, raise the margins of its interior end knots likewise;
//!    stop when every knot is clear and every segment certified.
//!
//! The result is declared safe only when the verification certifies it, so
//! "success" in safe mode is a proof of exact clearance at and between the
//! knots, not an estimate. The margins only grow, and only where the exact
//! bodies need them (flat faces of the one-sided smoothing barely move in,
//! corners more), which keeps the trajectory close to the unmodified one.

use crate::bodies::CollisionBody;
use crate::error::TrajoptError;
use crate::problem::{Method, TrajectoryProgram, collision_bodies};
use crate::report::{BodyJson, BodyKindJson, IterationJson, PairJson, PoseJson, SolveReport};
use crate::scene::{BodyKind, Scene};
use crate::verify::{Verification, verify};
use mott_program::{
    InteriorPointSettings, InteriorPointSolver, IpoptSettings, IpoptSolver, IterationInfo,
    MathematicalProgram, MathematicalProgramResult, MuStrategy, OptionValue, SolveError,
};
use nalgebra::Vector3;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Settings of the safe mode.
#[derive(Debug, Clone, PartialEq)]
pub struct SafeSettings {
    /// Exact clearance the repair aims for at a violated knot (m).
    pub target: f64,
    /// Added to a margin on every repair, on top of the deficit (m).
    pub step: f64,
    /// The margin every offset starts with (m).
    pub initial_margin: f64,
    /// Most solves (rounds) before giving up.
    pub max_rounds: usize,
}

impl Default for SafeSettings {
    fn default() -> Self {
        Self {
            target: 1e-4,
            step: 5e-4,
            initial_margin: 1e-3,
            max_rounds: 8,
        }
    }
}

/// The NLP solver of the trajectory program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Backend {
    /// The crate's own sparse interior-point method (pure Rust; 13-15 times
    /// cheaper per iteration than Debian's Ipopt + MUMPS here).
    #[default]
    InteriorPoint,
    /// The system Ipopt.
    Ipopt,
}

impl Backend {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Backend::InteriorPoint => "interior-point",
            Backend::Ipopt => "ipopt",
        }
    }

    /// The backend called `name`.
    pub fn from_name(name: &str) -> Option<Backend> {
        [Backend::InteriorPoint, Backend::Ipopt]
            .into_iter()
            .find(|b| b.name() == name)
    }
}

/// The configured solver of one solve.
enum Nlp {
    Ip(InteriorPointSolver),
    Ipopt(IpoptSolver),
}

impl Nlp {
    fn solve(
        &self,
        prog: &MathematicalProgram,
        cb: &mut dyn FnMut(&IterationInfo) -> bool,
    ) -> Result<MathematicalProgramResult, SolveError> {
        match self {
            Nlp::Ip(s) => s.solve_with_callback(prog, cb),
            Nlp::Ipopt(s) => s.solve_with_callback(prog, cb),
        }
    }
}

/// Options of [`solve`].
#[derive(Debug, Clone)]
pub struct SolveOptions {
    /// The NLP solver.
    pub backend: Backend,
    /// Settings of the interior-point backend.
    pub interior_point: InteriorPointSettings,
    /// How non-penetration is stated.
    pub method: Method,
    /// Guarantee exact clearance at and between knots (see the module docs).
    pub safe: bool,
    /// Safe-mode settings.
    pub safe_settings: SafeSettings,
    /// The curvature floor of the smoothed bodies
    /// ([`crate::bodies::BodyShape`]).
    pub curvature_floor: f64,
    /// Elastic mode: the price of a unit of violated offset (see
    /// [`crate::problem`]); `None` for hard bounds.
    pub elastic: Option<f64>,
    /// Ipopt's settings (with `backend: Ipopt`).
    pub ipopt: IpoptSettings,
    /// Further Ipopt options by name, applied last.
    pub ipopt_options: Vec<(String, OptionValue)>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            backend: Backend::default(),
            interior_point: InteriorPointSettings {
                tol: 1e-6,
                constr_viol_tol: 1e-8,
                max_iter: 1000,
                ..Default::default()
            },
            method: Method::Mott,
            safe: true,
            safe_settings: SafeSettings::default(),
            curvature_floor: crate::problem::CURVATURE_FLOOR,
            elastic: Some(1e2),
            ipopt: IpoptSettings {
                tol: 1e-6,
                constr_viol_tol: 1e-8,
                max_iter: 1000,
                mu_strategy: Some(MuStrategy::Adaptive),
                ..IpoptSettings::default()
            },
            // Zero initial constraint multipliers: the least-squares
            // estimate gives the MOTT rows large multipliers whose curvature
            // terms then force large Hessian regularization (measured:
            // 36 -> 20 iterations on a collision-free freebody variant).
            ipopt_options: vec![("constr_mult_init_max".into(), 0.0.into())],
        }
    }
}

/// What [`solve`] reports while it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProgressEvent {
    /// A safe-mode round (a solve) starts.
    Round {
        /// Its number, from 0.
        round: usize,
    },
    /// Ipopt finished an iteration.
    Iteration {
        /// The round.
        round: usize,
        /// The iteration within the round.
        iteration: usize,
        /// The objective.
        objective: f64,
        /// The primal infeasibility.
        primal_infeasibility: f64,
        /// Time since the solve started.
        elapsed: Duration,
    },
    /// The exact verification of a round is done.
    Verified {
        /// The round.
        round: usize,
        /// The smallest exact clearance found (m).
        min_clearance: f64,
        /// Whether every knot is clear and every segment certified.
        safe: bool,
    },
}

/// The outcome of [`solve`].
#[derive(Debug, Clone)]
pub struct SolveOutcome {
    /// The report (what `--json` prints).
    pub report: SolveReport,
    /// The exact verification of the returned trajectory.
    pub verification: Verification,
    /// The last solver result.
    pub result: MathematicalProgramResult,
}

/// Solves `scene`. See the module docs for the safe mode.
pub fn solve(
    scene: &Scene,
    options: &SolveOptions,
    progress: &mut dyn FnMut(&ProgressEvent),
) -> Result<SolveOutcome, TrajoptError> {
    let started = Instant::now();
    let mut options = options.clone();
    if let Ok(w) = std::env::var("MOTT_W") {
        options.elastic = Some(w.parse().unwrap_or(100.0));
    }
    if let Ok(b) = std::env::var("MOTT_BACKEND") {
        options.backend = Backend::from_name(&b).unwrap_or_default();
    }
    if let Ok(g) = std::env::var("MOTT_GAMMA") {
        options.curvature_floor = g.parse().unwrap_or(0.1);
    }
    let options = &options;
    let ss = &options.safe_settings;
    if !(ss.target >= 0.0 && ss.step > 0.0 && ss.initial_margin >= 0.0 && ss.max_rounds >= 1) {
        return Err(TrajoptError::InvalidOption {
            name: "safe_settings",
            message: format!(
                "target >= 0, step > 0, initial_margin >= 0, max_rounds >= 1 (got {ss:?})"
            ),
        });
    }
    let model = Arc::new(scene.model.clone());
    if !(options.curvature_floor >= 0.0 && options.curvature_floor.is_finite()) {
        return Err(TrajoptError::InvalidOption {
            name: "curvature_floor",
            message: format!("must be >= 0, got {}", options.curvature_floor),
        });
    }
    let outer = options.safe && std::env::var("MOTT_INNER").is_err();
    let (np, t_len) = (scene.pairs.len(), scene.knots);
    let base = if options.safe { ss.initial_margin } else { 0.0 };
    let mut margins = vec![vec![base; t_len]; np];
    if let Some(w) = options.elastic {
        if !(w > 0.0 && w.is_finite()) {
            return Err(TrajoptError::InvalidOption {
                name: "elastic",
                message: format!("must be positive, got {w}"),
            });
        }
    }
    let elastic = options.elastic;
    let solver = match options.backend {
        Backend::InteriorPoint => {
            Nlp::Ip(InteriorPointSolver::new().with_settings(options.interior_point.clone()))
        }
        Backend::Ipopt => {
            let mut s = IpoptSolver::new().with_settings(options.ipopt.clone());
            for (name, value) in &options.ipopt_options {
                s = s.with_option(name, value.clone());
            }
            Nlp::Ipopt(s)
        }
    };
    let mut convergence = Vec::new();
    let mut iterations = 0;
    let mut rounds = 0;

    // Continuation: solve with rounder bodies first, each stage started
    // from the previous stage's trajectory.
    let mut guess: Option<Vec<Vec<f64>>> = None;
    for (smoothing, rho) in continuation_stages() {
        let round = rounds;
        rounds += 1;
        progress(&ProgressEvent::Round { round });
        let sc = scene.clone().with_smoothing(smoothing).with_rho(rho)?;
        let b = Arc::new(collision_bodies(&sc, options.curvature_floor, outer)?);
        let tp_k = TrajectoryProgram::build(
            &sc,
            &model,
            &b,
            options.method,
            &margins,
            elastic,
            guess.as_deref(),
        )?;
        let r = solver.solve(&tp_k.prog, &mut |info| {
            progress(&ProgressEvent::Iteration {
                round,
                iteration: info.iteration,
                objective: info.objective,
                primal_infeasibility: info.primal_infeasibility,
                elapsed: started.elapsed(),
            });
            true
        })?;
        iterations += r.details().iterations;
        convergence.extend(r.details().iteration_log.iter().map(|i| IterationJson {
            iteration: i.iteration,
            objective: i.objective,
            primal_infeasibility: i.primal_infeasibility,
            dual_infeasibility: i.dual_infeasibility,
            round,
        }));
        if std::env::var("MOTT_DEBUG").is_ok() {
            eprintln!(
                "stage {smoothing:?} rho {rho}: {:?} {} it",
                r.solution_result(),
                r.details().iterations
            );
        }
        guess = Some(trajectory_of(&tp_k, &r));
    }
    let bodies = Arc::new(collision_bodies(scene, options.curvature_floor, outer)?);
    let mut tp = TrajectoryProgram::build(
        scene,
        &model,
        &bodies,
        options.method,
        &margins,
        elastic,
        guess.as_deref(),
    )?;
    let (result, verification) = loop {
        let round = rounds;
        rounds += 1;
        progress(&ProgressEvent::Round { round });
        let result = solver.solve(&tp.prog, &mut |info| {
            progress(&ProgressEvent::Iteration {
                round,
                iteration: info.iteration,
                objective: info.objective,
                primal_infeasibility: info.primal_infeasibility,
                elapsed: started.elapsed(),
            });
            true
        })?;
        iterations += result.details().iterations;
        convergence.extend(
            result
                .details()
                .iteration_log
                .iter()
                .map(|i| IterationJson {
                    iteration: i.iteration,
                    objective: i.objective,
                    primal_infeasibility: i.primal_infeasibility,
                    dual_infeasibility: i.dual_infeasibility,
                    round,
                }),
        );
        let trajectory = trajectory_of(&tp, &result);
        let verification = verify(scene, &trajectory)?;
        let safe_now = verification.is_safe();
        progress(&ProgressEvent::Verified {
            round,
            min_clearance: verification.min_overall(),
            safe: safe_now,
        });
        if !options.safe || !result.is_success() || safe_now || rounds >= ss.max_rounds {
            break (result, verification);
        }
        raise_margins(&mut margins, &verification, ss, outer);
        if std::env::var("MOTT_DEBUG").is_ok() {
            let bad_knots = verification
                .clearance
                .iter()
                .flatten()
                .filter(|&&c| c < ss.target)
                .count();
            let bad_segs = verification
                .certified
                .iter()
                .flatten()
                .filter(|&&c| !c)
                .count();
            let maxm = margins.iter().flatten().copied().fold(0.0, f64::max);
            eprintln!(
                "round {round}: {} it, min knot {:.3e}, min seg {:.3e}, {bad_knots} knots < target, {bad_segs} segments uncertified, max margin {maxm:.3e}",
                result.details().iterations,
                verification.min_knot(),
                verification.min_overall()
            );
        }
        tp.set_margins(&margins)?;
        tp.set_hard(true)?;
        let mut x = result.x().to_vec();
        for k in &tp.knots {
            for s in k.slacks.iter() {
                x[s.index()] = 0.0;
            }
        }
        let all = tp.prog.decision_variables();
        tp.prog.set_initial_guess(&all, &x)?;
    };

    let trajectory = trajectory_of(&tp, &result);
    let phi = offsets(&tp, &result)?;
    let safe_ok = !options.safe || verification.is_safe();
    let success = result.is_success() && safe_ok;
    let failure = if !result.is_success() {
        result.failure_reason()
    } else if !safe_ok {
        Some(format!(
            "the exact clearance is not certified non-negative after {rounds} round(s): minimum {:.3e} m",
            verification.min_overall()
        ))
    } else {
        None
    };
    let report = SolveReport {
        scene: scene.name.clone(),
        method: options.method.name().into(),
        rho: scene.rho,
        smoothing: scene.smoothing.name().into(),
        safe: options.safe,
        success,
        status: result.solution_result().to_string(),
        failure,
        solve_ms: started.elapsed().as_secs_f64() * 1e3,
        iterations,
        rounds,
        cost: result.optimal_cost(),
        min_exact_clearance: verification.min_overall(),
        min_knot_clearance: verification.min_knot(),
        variables: scene.variable_names(),
        trajectory: trajectory.clone(),
        bodies: body_reports(scene, &bodies, &trajectory)?,
        pairs: pair_reports(scene, &verification, &phi),
        convergence,
    };
    Ok(SolveOutcome {
        report,
        verification,
        result,
    })
}

/// The continuation stages before the scene's own smoothing and rho
/// (experimental: `MOTT_CONT=paper:1,one-sided:2`).
fn continuation_stages() -> Vec<(mott_geometry::Smoothing, u32)> {
    let Ok(spec) = std::env::var("MOTT_CONT") else {
        return Vec::new();
    };
    spec.split(',')
        .filter_map(|item| {
            let (sm, rho) = item.split_once(':')?;
            let sm = if sm == "paper" {
                mott_geometry::Smoothing::Paper
            } else {
                mott_geometry::Smoothing::OneSided
            };
            Some((sm, rho.parse().ok()?))
        })
        .collect()
}

/// Raises the margins where the exact verification found too little room.
///
/// With outer sets (`outer`) a knot cannot be too close once the offsets
/// are hard, so only the segments count; with inner sets a knot below
/// `target` has its margin raised by the deficit. A segment that is not
/// certified raises the margins of its interior end knots by its deficit
/// below `target` plus half its dip below the lower of its end knots: the
/// part of the clearance the motion between the knots eats.
fn raise_margins(margins: &mut [Vec<f64>], v: &Verification, s: &SafeSettings, outer: bool) {
    let last = v.clearance.first().map_or(0, |c| c.len().saturating_sub(1));
    let interior = |t: usize| t > 0 && t < last;
    for (p, m) in margins.iter_mut().enumerate() {
        if !outer {
            for t in 0..=last {
                let c = v.clearance[p][t];
                if interior(t) && c < s.target {
                    m[t] += s.target - c + s.step;
                }
            }
        }
        for t in 0..last {
            if !v.certified[p][t] {
                let seg = v.segment_min[p][t];
                let dip = (v.clearance[p][t].min(v.clearance[p][t + 1]) - seg).max(0.0);
                let raise = (s.target - seg).max(0.0) + 0.5 * dip + s.step;
                for k in [t, t + 1] {
                    if interior(k) {
                        m[k] += raise;
                    }
                }
            }
        }
    }
}

/// The configuration at every knot.
fn trajectory_of(tp: &TrajectoryProgram, r: &MathematicalProgramResult) -> Vec<Vec<f64>> {
    (0..tp.q.rows())
        .map(|t| r.get_solution(&tp.q.row(t)).as_slice().to_vec())
        .collect()
}

/// The solver's offset of every pair at every knot (`phi` of MOTT, `alpha
/// - 1` of minimum scaling); NaN at the fixed end knots.
fn offsets(
    tp: &TrajectoryProgram,
    r: &MathematicalProgramResult,
) -> Result<Vec<Vec<f64>>, TrajoptError> {
    let t_len = tp.q.rows();
    let np = tp
        .knots
        .first()
        .map_or(0, |k| if k.z.is_empty() { 0 } else { k.z.len() });
    let mut phi: Vec<Vec<f64>> = Vec::new();
    for k in &tp.knots {
        let values: Vec<f64> = if k.z.is_empty() {
            let mut v = tp
                .prog
                .evaluate_binding(&k.constraint, r.x())
                .map_err(|e| TrajoptError::Evaluation {
                    context: format!("collision offsets at knot {}", k.knot),
                    message: e.to_string(),
                })?;
            // Remove the elastic slack: report alpha - 1 itself.
            for (p, vp) in v.iter_mut().enumerate() {
                if let Some(s) = k.slacks.get(p) {
                    *vp -= r.get_solution_var(s);
                }
            }
            v
        } else {
            k.z.iter()
                .map(|z| r.get_solution_var(z[crate::mott_constraint::MottForm::PHI]))
                .collect()
        };
        if phi.is_empty() {
            phi = vec![vec![f64::NAN; t_len]; values.len().max(np)];
        }
        for (p, v) in values.into_iter().enumerate() {
            phi[p][k.knot] = v;
        }
    }
    Ok(phi)
}

fn pose_json(p: &mott_geometry::Pose) -> PoseJson {
    let r = p.rotation_matrix();
    PoseJson {
        translation: [p.translation.x, p.translation.y, p.translation.z],
        rotation: [
            [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
            [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
            [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
        ],
    }
}

/// Facet vertex indices ordered counter-clockwise seen from outside.
fn ordered_face(poly: &mott_geometry::Polytope, facet: usize) -> Vec<usize> {
    let n = poly.normals()[facet];
    let idx = &poly.facet_vertices()[facet];
    let verts = poly.vertices();
    let c: Vector3<f64> =
        idx.iter().map(|&i| verts[i].coords).sum::<Vector3<f64>>() / idx.len().max(1) as f64;
    let e1 = (verts[idx[0]].coords - c).normalize();
    let e2 = n.cross(&e1);
    let mut with_angle: Vec<(f64, usize)> = idx
        .iter()
        .map(|&i| {
            let d = verts[i].coords - c;
            (d.dot(&e2).atan2(d.dot(&e1)), i)
        })
        .collect();
    with_angle.sort_by(|a, b| a.0.total_cmp(&b.0));
    with_angle.into_iter().map(|(_, i)| i).collect()
}

fn body_reports(
    scene: &Scene,
    bodies: &[CollisionBody],
    trajectory: &[Vec<f64>],
) -> Result<Vec<BodyJson>, TrajoptError> {
    let poses: Vec<Vec<mott_geometry::Pose>> = trajectory
        .iter()
        .map(|q| scene.body_poses(q))
        .collect::<Result<_, _>>()?;
    Ok(scene
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let poly = &body.polytope;
            BodyJson {
                name: body.name.clone(),
                kind: match body.kind {
                    BodyKind::Free => BodyKindJson::Free,
                    BodyKind::Static => BodyKindJson::Static,
                    BodyKind::RobotLink => BodyKindJson::RobotLink,
                },
                vertices: poly.vertices().iter().map(|v| [v.x, v.y, v.z]).collect(),
                faces: (0..poly.num_facets())
                    .filter(|&f| poly.facet_vertices()[f].len() >= 3)
                    .map(|f| ordered_face(poly, f))
                    .collect(),
                poses: poses.iter().map(|p| pose_json(&p[b])).collect(),
                inset: bodies[b].inset,
            }
        })
        .collect())
}

fn pair_reports(scene: &Scene, v: &Verification, phi: &[Vec<f64>]) -> Vec<PairJson> {
    scene
        .pairs
        .iter()
        .enumerate()
        .map(|(p, &(a, b))| PairJson {
            name: scene.pair_name(p).unwrap_or_default(),
            body_a: a,
            body_b: b,
            clearance: v.clearance[p].clone(),
            phi: phi
                .get(p)
                .cloned()
                .unwrap_or_else(|| vec![f64::NAN; scene.knots]),
            segment_min: v.segment_min[p].clone(),
            certified: v.certified[p].iter().all(|&c| c),
        })
        .collect()
}
