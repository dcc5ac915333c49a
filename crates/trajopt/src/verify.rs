//! Verification of a trajectory on the exact polytopes, at the knots and
//! between them.
//!
//! At each knot the exact signed distance of every pair is computed
//! (`mott_geometry::polytope_distance`, GJK/EPA). Between knots the
//! configuration moves on the straight segment `q(s) = q^t + s (q^{t+1} -
//! q^t)`, `s in [0, 1]`, and every pair is checked by *conservative
//! advancement*: if no point of either body moves faster than `L_a`, `L_b`
//! (metres per unit `s`), their distance cannot drop faster than
//! `L = L_a + L_b`, so from a distance `d > 0` at `s` the segment is free up
//! to `s + d / L`. Stepping so from `s = 0` to `s = 1` certifies the whole
//! segment; the distances met on the way are the segment's samples.
//!
//! The speed bound of a body comes from its chain: walking from its link to
//! the root, a revolute joint turning by `|m dq|` moves the body's points by
//! at most `|m dq| r`, with `r` the largest distance from the joint's origin
//! to the body (the body's radius about its link origin plus the joint
//! offsets below that joint, plus prismatic travel); a prismatic joint by
//! `|m dq|`. The bound holds for every `s`.

use crate::error::TrajoptError;
use crate::scene::Scene;
use mott_geometry::{Pose, polytope_distance};
use mott_kinematics::{JointKind, Model};

/// Distances below this are treated as contact (m).
pub const CONTACT_TOLERANCE: f64 = 1e-7;
/// Conservative-advancement steps per segment and pair before giving up.
pub const MAX_ADVANCEMENT_STEPS: usize = 2000;

/// A segment that advancement does not certify is also sampled at this
/// many equal steps, so that its minimum reads the depth of the overlap,
/// not just the first contact.
pub const UNCERTIFIED_SAMPLES: usize = 16;

/// Exact clearances of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// `clearance[p][t]`: exact signed distance of pair `p` at knot `t`.
    pub clearance: Vec<Vec<f64>>,
    /// `segment_min[p][t]`: the smallest distance sampled on segment
    /// `t -> t + 1` (the conservative-advancement samples and, on a segment
    /// not certified, [`UNCERTIFIED_SAMPLES`] equally spaced ones).
    pub segment_min: Vec<Vec<f64>>,
    /// `certified[p][t]`: segment `t -> t + 1` is proven free for pair `p`.
    pub certified: Vec<Vec<bool>>,
    /// `segment_argmin[p][t]`: the fraction `s` of segment `t -> t + 1` at
    /// which the smallest distance was sampled.
    pub segment_argmin: Vec<Vec<f64>>,
}

impl Verification {
    /// The smallest clearance at the knots.
    pub fn min_knot(&self) -> f64 {
        self.clearance
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// The smallest clearance at the knots and on the segments.
    pub fn min_overall(&self) -> f64 {
        self.segment_min
            .iter()
            .flatten()
            .copied()
            .fold(self.min_knot(), f64::min)
    }

    /// True when every knot is clear and every segment certified.
    pub fn is_safe(&self) -> bool {
        self.min_knot() > 0.0 && self.certified.iter().flatten().all(|&c| c)
    }
}

/// How far from its link's origin the body reaches (m).
fn body_radius(scene: &Scene, b: usize) -> f64 {
    scene.bodies[b]
        .polytope
        .vertices()
        .iter()
        .map(|v| v.coords.norm())
        .fold(0.0, f64::max)
}

/// A bound on the speed (m per unit `s`) of every point of body `b` while
/// the configuration moves from `q0` to `q1`.
fn speed_bound(model: &Model, scene: &Scene, b: usize, radius: f64, q0: &[f64], q1: &[f64]) -> f64 {
    let mut r = radius;
    let mut bound = 0.0;
    let mut link = scene.bodies[b].link;
    while let Some(j) = model.links()[link].parent_joint {
        let joint = &model.joints()[j];
        if let Some(d) = joint.drive {
            let dq = (d.multiplier * (q1[d.variable] - q0[d.variable])).abs();
            match joint.kind {
                JointKind::Prismatic => {
                    bound += dq;
                    let travel = |q: &[f64]| (d.multiplier * q[d.variable] + d.offset).abs();
                    r += travel(q0).max(travel(q1));
                }
                JointKind::Fixed => {}
                _ => bound += dq * r,
            }
        }
        r += joint.origin.translation.norm();
        link = joint.parent;
    }
    bound
}

/// Verifies `trajectory` (one configuration per knot) on `scene`'s exact
/// polytopes.
pub fn verify(scene: &Scene, trajectory: &[Vec<f64>]) -> Result<Verification, TrajoptError> {
    let np = scene.pairs.len();
    let knots = trajectory.len();
    let fail = |context: String, e: &dyn std::fmt::Display| TrajoptError::Evaluation {
        context,
        message: e.to_string(),
    };
    let poses: Vec<Vec<Pose>> = trajectory
        .iter()
        .map(|q| scene.body_poses(q))
        .collect::<Result<_, _>>()?;
    let radii: Vec<f64> = (0..scene.bodies.len())
        .map(|b| body_radius(scene, b))
        .collect();
    let mut v = Verification {
        clearance: vec![vec![0.0; knots]; np],
        segment_min: vec![vec![f64::INFINITY; knots.saturating_sub(1)]; np],
        certified: vec![vec![false; knots.saturating_sub(1)]; np],
        segment_argmin: vec![vec![0.0; knots.saturating_sub(1)]; np],
    };
    let dist = |a: usize, b: usize, pa: &Pose, pb: &Pose| -> Result<f64, TrajoptError> {
        polytope_distance(&scene.bodies[a].polytope, pa, &scene.bodies[b].polytope, pb)
            .map(|d| d.phi)
            .map_err(|e| {
                fail(
                    format!(
                        "exact distance of `{}`-`{}`",
                        scene.bodies[a].name, scene.bodies[b].name
                    ),
                    &e,
                )
            })
    };
    for (p, &(a, b)) in scene.pairs.iter().enumerate() {
        for (t, pt) in poses.iter().enumerate() {
            v.clearance[p][t] = dist(a, b, &pt[a], &pt[b])?;
        }
    }
    let mut q = vec![0.0; scene.num_variables()];
    for t in 0..knots.saturating_sub(1) {
        let (q0, q1) = (&trajectory[t], &trajectory[t + 1]);
        for (p, &(a, b)) in scene.pairs.iter().enumerate() {
            let speed = speed_bound(&scene.model, scene, a, radii[a], q0, q1)
                + speed_bound(&scene.model, scene, b, radii[b], q0, q1);
            let (mut s, mut d) = (0.0, v.clearance[p][t]);
            let mut min = d.min(v.clearance[p][t + 1]);
            let mut argmin = if d <= v.clearance[p][t + 1] { 0.0 } else { 1.0 };
            let mut certified = false;
            // The exact distance at fraction `s` of the segment.
            let mut dist_at = |s: f64| -> Result<f64, TrajoptError> {
                for (k, qk) in q.iter_mut().enumerate() {
                    *qk = q0[k] + s * (q1[k] - q0[k]);
                }
                let ps = scene.body_poses(&q)?;
                dist(a, b, &ps[a], &ps[b])
            };
            for _ in 0..MAX_ADVANCEMENT_STEPS {
                if d <= CONTACT_TOLERANCE {
                    break;
                }
                if speed == 0.0 {
                    certified = true;
                    break;
                }
                s += d / speed;
                if s >= 1.0 {
                    certified = v.clearance[p][t + 1] > CONTACT_TOLERANCE;
                    break;
                }
                d = dist_at(s)?;
                if d < min {
                    min = d;
                    argmin = s;
                }
            }
            if !certified {
                // Advancement stops at the first contact and says nothing of
                // how deep the bodies go after it: sample the segment so that
                // `segment_min` is the deficit the repair needs (measured:
                // the first contact alone read ~1e-7 m where the bodies
                // overlapped by centimetres, and the margins grew by the
                // step only).
                for i in 1..UNCERTIFIED_SAMPLES {
                    let si = i as f64 / UNCERTIFIED_SAMPLES as f64;
                    let di = dist_at(si)?;
                    if di < min {
                        min = di;
                        argmin = si;
                    }
                }
            }
            v.segment_min[p][t] = min;
            v.segment_argmin[p][t] = argmin;
            v.certified[p][t] = certified;
        }
    }
    Ok(v)
}
