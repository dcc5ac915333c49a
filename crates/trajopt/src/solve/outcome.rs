//! What a solve reports: the offsets the solver reached, the bodies'
//! poses and faces for the viewer, and the exact clearance per pair.

use crate::bodies::CollisionBody;
use crate::error::TrajoptError;
use crate::problem::TrajectoryProgram;
use crate::report::{BodyJson, BodyKindJson, PairJson, PoseJson};
use crate::scene::{BodyKind, Scene};
use crate::verify::Verification;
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

pub(super) fn body_reports(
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

pub(super) fn pair_reports(scene: &Scene, v: &Verification, phi: &[Vec<f64>]) -> Vec<PairJson> {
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
