//! What an attempt returns: its last round verified on the exact polytopes
//! ([`VerifiedRound`]), whether that is a success, the failure's text, and
//! the [`SolveReport`] with the offsets `phi` per pair and knot, the exact
//! clearance per pair and the bodies' poses and faces for the viewer.
//!
//! Success in safe mode is the verification's certificate (exact clearance
//! `>= 0` at every knot and on every segment); without it, the program's
//! own condition `phi >= m[p][t]` with every elastic slack at zero (up to
//! [`SLACK_TOLERANCE`]).

use super::attempt::Builder;
use super::{SolveOutcome, Tally};
use crate::bodies::CollisionBody;
use crate::error::TrajoptError;
use crate::problem::{SubKnot, TrajectoryProgram};
use crate::report::{BodyJson, BodyKindJson, PairJson, PoseJson, SolveReport};
use crate::scene::{BodyKind, Scene};
use crate::verify::{Verification, verify};
use mott_program::MathematicalProgramResult;
use nalgebra::Vector3;

/// The solver's offset of every pair at every knot (`phi` of MOTT, or
/// `l (alpha - 1)` of minimum scaling), `np` pairs; NaN at the fixed end
/// knots and where the active set left a pair out.
pub(super) fn offsets(
    tp: &TrajectoryProgram,
    r: &MathematicalProgramResult,
    np: usize,
) -> Result<Vec<Vec<f64>>, TrajoptError> {
    let mut phi = vec![vec![f64::NAN; tp.q.rows()]; np];
    // The knots' constraints, and the pairs the active set added at knots.
    let at_knots = tp.knots.iter().chain(
        tp.between
            .iter()
            .zip(&tp.subknots)
            .filter(|(_, sk)| sk.s == 0.0)
            .map(|(k, _)| k),
    );
    for k in at_knots {
        let values: Vec<f64> = if k.z.is_empty() {
            let mut v = tp
                .prog
                .evaluate_binding(&k.constraint, r.x())
                .map_err(|e| TrajoptError::Evaluation {
                    context: format!("collision offsets at knot {}", k.knot),
                    message: e.to_string(),
                })?;
            // Remove the elastic slack: report the offset itself.
            for (i, vi) in v.iter_mut().enumerate() {
                if let Some(s) = k.slacks.get(i) {
                    *vi -= r.get_solution_var(s);
                }
            }
            v
        } else {
            k.z.iter()
                .map(|z| r.get_solution_var(z[crate::mott_constraint::MottForm::PHI]))
                .collect()
        };
        for (&p, v) in k.pairs.iter().zip(values) {
            if let Some(row) = phi.get_mut(p) {
                row[k.knot] = v;
            }
        }
    }
    Ok(phi)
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
                poses: poses.iter().map(|p| PoseJson::from(&p[b])).collect(),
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

/// Elastic slacks up to this are zero (m): the solver's own feasibility
/// tolerance.
pub(super) const SLACK_TOLERANCE: f64 = 1e-6;

/// A round's solution with its exact verification and what the report
/// needs of it.
pub(super) struct VerifiedRound {
    pub(super) result: MathematicalProgramResult,
    pub(super) verification: Verification,
    /// The solver's offsets, per pair and knot ([`offsets`]).
    pub(super) phi: Vec<Vec<f64>>,
    /// The sub-knots of the round's program.
    pub(super) subknots: Vec<SubKnot>,
    pub(super) trajectory: Vec<Vec<f64>>,
    /// The largest elastic slack (m): how far an offset is below its margin.
    pub(super) violation: f64,
}

impl VerifiedRound {
    /// Verifies the trajectory of `result`, a solve of `tp` (whose
    /// sub-knots are `subknots`), on the exact polytopes.
    pub(super) fn new(
        scene: &Scene,
        tp: &TrajectoryProgram,
        result: MathematicalProgramResult,
        subknots: &[SubKnot],
    ) -> Result<Self, TrajoptError> {
        let trajectory = trajectory_of(tp, &result);
        let verification = verify(scene, &trajectory)?;
        let phi = offsets(tp, &result, scene.pairs.len())?;
        let violation = elastic_violation(tp, &result);
        Ok(Self {
            result,
            verification,
            phi,
            subknots: subknots.to_vec(),
            trajectory,
            violation,
        })
    }
}

/// The largest elastic slack of a solution (0 for hard programs).
fn elastic_violation(tp: &TrajectoryProgram, result: &MathematicalProgramResult) -> f64 {
    tp.knots
        .iter()
        .chain(&tp.between)
        .flat_map(|k| k.slacks.iter())
        .map(|s| result.x()[s.index()])
        .fold(0.0, f64::max)
}

/// The configuration at every knot.
pub(super) fn trajectory_of(
    tp: &TrajectoryProgram,
    r: &MathematicalProgramResult,
) -> Vec<Vec<f64>> {
    (0..tp.q.rows())
        .map(|t| r.get_solution(&tp.q.row(t)).as_slice().to_vec())
        .collect()
}

/// Why an attempt's rounds ended.
pub(super) enum RoundsEnd {
    /// Certified, out of rounds, or, without the safe mode, the program's
    /// own condition decided.
    Done,
    /// This round failed to solve, also from its other start.
    Failed(Box<MathematicalProgramResult>),
    /// A failed hard round's elastic retry came back to the last solved
    /// round.
    Stalled,
}

/// The outcome of an attempt (its scene, bodies and options in `builder`,
/// on `outer` sets, with the active set's distance) that returns `round`
/// (the last round that solved, or the failed first one) and ended as
/// `end` says; `tally` holds the counts of the attempt and of those
/// before it.
///
/// Success in safe mode is the exact verification's certificate; without
/// it, the program's own condition `phi >= margin` with no elastic slack
/// left.
pub(super) fn outcome(
    builder: &Builder,
    outer: bool,
    active_distance: Option<f64>,
    round: VerifiedRound,
    end: &RoundsEnd,
    tally: Tally,
) -> Result<SolveOutcome, TrajoptError> {
    let (scene, options, bodies) = (builder.scene, builder.options, &builder.bodies[..]);
    let VerifiedRound {
        result,
        verification,
        phi,
        subknots,
        trajectory,
        violation,
    } = round;
    let safe_ok = if options.safe {
        verification.is_safe()
    } else {
        violation <= SLACK_TOLERANCE
    };
    let success = result.is_success() && safe_ok;
    let reason = |f: &MathematicalProgramResult| f.failure_reason().unwrap_or_default();
    let failure = if !result.is_success() {
        result.failure_reason()
    } else if !options.safe && !safe_ok {
        Some(match end {
            RoundsEnd::Failed(f) => format!(
                "the elastic solution leaves offsets below their margins by up to {violation:.3e} m, and the round with the slacks fixed at zero failed ({})",
                reason(f)
            ),
            RoundsEnd::Done | RoundsEnd::Stalled => format!(
                "the offsets stay below their margins by up to {violation:.3e} m (elastic slack)"
            ),
        })
    } else if !safe_ok {
        Some(match end {
            RoundsEnd::Failed(f) => format!(
                "a repair round failed ({}); the last solved round is not certified: minimum exact clearance {:.3e} m",
                reason(f),
                verification.min_overall()
            ),
            RoundsEnd::Stalled => format!(
                "the repair stalled after {} round(s): a failed hard round's elastic retry came back to the last solved round (minimum exact clearance {:.3e} m, no new sub-knot)",
                tally.rounds,
                verification.min_overall()
            ),
            RoundsEnd::Done => format!(
                "the exact clearance is not certified non-negative after {} round(s): minimum {:.3e} m",
                tally.rounds,
                verification.min_overall()
            ),
        })
    } else {
        None
    };
    let report = SolveReport {
        scene: scene.name.clone(),
        method: options.method.name().into(),
        rho: scene.rho,
        smoothing: scene.smoothing.name().into(),
        safe: options.safe,
        outer_sets: outer,
        start: String::new(),
        active_distance,
        success,
        status: result.solution_result().to_string(),
        failure,
        solve_ms: tally.started.elapsed().as_secs_f64() * 1e3,
        iterations: tally.iterations,
        rounds: tally.rounds,
        cost: result.optimal_cost(),
        min_exact_clearance: verification.min_overall(),
        min_knot_clearance: verification.min_knot(),
        variables: scene.variable_names(),
        bodies: body_reports(scene, bodies, &trajectory)?,
        trajectory,
        pairs: pair_reports(scene, &verification, &phi),
        convergence: tally.convergence,
        first_attempt_failure: None,
    };
    Ok(SolveOutcome {
        report,
        verification,
        result,
        subknots,
    })
}
