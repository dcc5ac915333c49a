//! The repair of the safe mode (step 3 of [`super`]): after a round's
//! verification, raise the margins `m[p][t]` where the exact clearance is
//! short, and add sub-knots where a segment is not certified.
//!
//! With inner sets a knot whose exact clearance `c` is below the target
//! `c*` gets
//!
//! ```text
//! m <- max(m + (c* - c) + step + m / 2,  inset + c* + step),   inset = phi - d
//! ```
//!
//! where `inset` is how much the smoothed sets' offset `phi` overstates
//! the exact distance `d` at that configuration ([`local_inset`]), so
//! that `phi >= m` reads `d >= c*` where the constraint sits. A segment
//! that conservative advancement does not certify gets sub-knots (the
//! pair's constraint at configurations between its knots) at its deepest
//! sample and at 0.25, 0.5, 0.75 of it, or, if it has them, their margins
//! grow by the same rule. With outer sets the knots are safe and only the
//! segments are repaired, with neighbour sub-knots beside a repaired
//! segment ([`NEIGHBOUR_DISTANCE`]).

use super::SafeSettings;
use crate::bodies::CollisionBody;
use crate::problem::SubKnot;
use crate::scene::Scene;
use crate::verify::Verification;

/// Pair `p`'s offset between its smoothed sets (`bodies`) and its exact
/// distance, at the bodies' `poses`: the static MOTT query started from
/// the exact polytopes' witness normal; `None` when either query fails.
pub(super) fn pair_offsets(
    scene: &Scene,
    bodies: &[CollisionBody],
    poses: &[mott_geometry::Pose],
    p: usize,
) -> Option<(f64, f64)> {
    let &(a, b) = scene.pairs.get(p)?;
    let (ba, bb) = (&bodies[a], &bodies[b]);
    let exact =
        mott_geometry::polytope_distance(ba.polytope(), &poses[a], bb.polytope(), &poses[b])
            .ok()?;
    let solver = mott_geometry::MottSolver::default();
    let m =
        crate::bodies::cold_mott_query(&solver, ba, &poses[a], bb, &poses[b], Some(&exact)).ok()?;
    Some((m.phi, exact.phi))
}

/// How much the smoothed sets of pair `p` overstate its clearance at
/// fraction `s` of segment `t` of `trajectory`: the offset of the static
/// MOTT query minus the exact distance there, at least 0 (0 when either
/// query fails).
pub(super) fn local_inset(
    scene: &Scene,
    bodies: &[CollisionBody],
    trajectory: &[Vec<f64>],
    p: usize,
    t: usize,
    s: f64,
) -> f64 {
    let (Some(q0), Some(q1)) = (trajectory.get(t), trajectory.get(t + 1)) else {
        return 0.0;
    };
    let Ok(poses) = scene.body_poses(&crate::scene::interpolate(q0, q1, s)) else {
        return 0.0;
    };
    match pair_offsets(scene, bodies, &poses, p) {
        Some((phi, exact)) if (phi - exact).is_finite() => (phi - exact).max(0.0),
        _ => 0.0,
    }
}

/// How far (in segments) a passage that overlapped is looked for in later
/// rounds: a new sub-knot gets at least the largest local inset met in an
/// earlier round on a segment this close (measured on the bookshelf: the
/// book's corner slid one or two segments earlier every round; 2 gave 11
/// rounds, 4 gave 7, a pair-wide maximum 8 but made hard rounds of
/// cluttered drone variants infeasible, up to 17 rounds).
const SLIDE_SEGMENTS: usize = 4;

/// Where a segment gets sub-knots besides its sampled minimum: spread over
/// it, so that one round covers it.
const SPREAD: [f64; 3] = [0.25, 0.5, 0.75];

/// With outer sets, a certified segment next to an uncertified one of the
/// same pair gets sub-knots ([`SPREAD`]) when the pair comes closer than
/// this on it (m). Measured on the sweep (seed 1, with the sub-knot at the
/// deepest point of a covered segment), drone iterations and solves, and
/// the drone scene's iterations:
/// - no neighbour sub-knots: 18356 in 273; 142;
/// - 0.1 m: 16163 in 254; 143;
/// - 0.15 m: 15419 in 246; 125 (2 solves);
/// - 0.2 m and without the condition: 14794 in 241 and 14808 in 242; 191:
///   its round 1 entered an obstacle at knots the active set had left out.
///
/// dual_arm took 2163 iterations in 57 solves at every distance (3383 in
/// 97 without). With inner sets, whose margins grow at the knots too,
/// every variant that has them took more iterations (dual_arm `--sets
/// inner` 267 against 128), the bookshelf fewer (198 against 253): inner
/// sets keep the rules before.
const NEIGHBOUR_DISTANCE: f64 = 0.15;

/// What the repair of the safe mode (module docs, step 3) reads besides a
/// round's verification.
pub(super) struct Repair<'a> {
    /// The target, step and the other settings of the safe mode.
    pub settings: &'a SafeSettings,
    /// Outer sets (only the segments are repaired) or inner sets.
    pub outer: bool,
    /// `inset(p, t, s)`: the [`local_inset`] of pair `p` at fraction `s`
    /// of segment `t` of the round's trajectory.
    pub inset: &'a dyn Fn(usize, usize, f64) -> f64,
    /// The active set of the first build and its distance
    /// ([`ActiveSet::distance`](super::ActiveSet::distance)), if any.
    pub active: Option<(&'a [Vec<bool>], f64)>,
}

impl Repair<'_> {
    /// Raises `margins[p][t]` and adds `subknots` where `v` found the
    /// round short; returns true when a sub-knot was added (the program
    /// must be rebuilt). `seen[p][t]` is the largest local inset of pair
    /// `p` met where segment `t` was not certified, over the earlier
    /// rounds (updated here).
    pub fn apply(
        &self,
        margins: &mut [Vec<f64>],
        subknots: &mut Vec<SubKnot>,
        seen: &mut [Vec<f64>],
        v: &Verification,
    ) -> bool {
        let last = v.clearance.first().map_or(0, |c| c.len().saturating_sub(1));
        let mut added = false;
        for (p, m) in margins.iter_mut().enumerate() {
            // The rows of this round are recorded in `seen` before the
            // sub-knots are placed, which read the earlier rounds' only.
            let before = seen[p].clone();
            for (t, st) in seen[p].iter_mut().enumerate().take(last) {
                if !v.certified[p][t] {
                    *st = st.max((self.inset)(p, t, v.segment_argmin[p][t]));
                }
            }
            let pair = PairRepair {
                repair: self,
                p,
                v,
                last,
                before,
            };
            if self.outer {
                added |= pair.neighbour_subknots(subknots);
            } else {
                pair.raise_knot_margins(m);
            }
            added |= pair.repair_segments(subknots);
        }
        if let Some((active, distance)) = self.active {
            added |= activate_knots(margins, subknots, v, last, active, distance);
        }
        added
    }
}

/// The repair of one pair `p` after a round.
struct PairRepair<'r, 'a> {
    repair: &'r Repair<'a>,
    p: usize,
    v: &'r Verification,
    /// The last knot (the number of segments).
    last: usize,
    /// `seen[p]` of the earlier rounds.
    before: Vec<f64>,
}

impl PairRepair<'_, '_> {
    /// The least margin at fraction `f` of segment `t`: the local inset
    /// there plus the target and the step.
    fn floor(&self, t: usize, f: f64) -> f64 {
        let s = self.repair.settings;
        (self.repair.inset)(self.p, t, f) + s.target + s.step
    }

    /// The largest local inset met in an earlier round where a segment at
    /// most [`SLIDE_SEGMENTS`] from `t` overlapped.
    fn seen_near(&self, t: usize) -> f64 {
        let lo = t.saturating_sub(SLIDE_SEGMENTS);
        let hi = (t + SLIDE_SEGMENTS + 1).min(self.before.len());
        self.before
            .get(lo..hi)
            .map_or(0.0, |b| b.iter().copied().fold(0.0, f64::max))
    }

    /// A new sub-knot at fraction `f` of segment `t`: its margin the larger
    /// of its floor and the insets met nearby in earlier rounds.
    fn new_subknot(&self, t: usize, f: f64) -> SubKnot {
        let s = self.repair.settings;
        SubKnot {
            segment: t,
            s: f,
            pair: self.p,
            margin: self.floor(t, f).max(self.seen_near(t) + s.target + s.step),
        }
    }

    /// `k` is a sub-knot of this pair between the knots of segment `t`.
    fn on_segment(&self, k: &SubKnot, t: usize) -> bool {
        k.pair == self.p && k.segment == t && k.s != 0.0
    }

    /// Segment `t` has sub-knots of this pair.
    fn has_subknots(&self, subknots: &[SubKnot], t: usize) -> bool {
        subknots.iter().any(|k| self.on_segment(k, t))
    }

    /// Segment `t` exists and is not certified.
    fn uncertified(&self, t: usize) -> bool {
        t < self.last && !self.v.certified[self.p][t]
    }

    /// Inner sets: every interior knot whose clearance is below the target
    /// gets its margin raised by the deficit, the step and half of itself,
    /// and at least to its floor.
    fn raise_knot_margins(&self, m: &mut [f64]) {
        let s = self.repair.settings;
        let clearance = &self.v.clearance[self.p];
        for (t, (mt, &c)) in m
            .iter_mut()
            .zip(clearance)
            .enumerate()
            .take(self.last)
            .skip(1)
        {
            if c < s.target {
                let grown = *mt + s.target - c + s.step + 0.5 * *mt;
                *mt = grown.max(self.floor(t, 0.0));
            }
        }
    }

    /// Outer sets: certified segments next to an uncertified one, where the
    /// pair comes within [`NEIGHBOUR_DISTANCE`], get sub-knots too (the
    /// round after a repair tends to move the overlap there).
    fn neighbour_subknots(&self, subknots: &mut Vec<SubKnot>) -> bool {
        let mut added = false;
        for t in 0..self.last {
            let beside = (t > 0 && self.uncertified(t - 1)) || self.uncertified(t + 1);
            if self.uncertified(t)
                || !beside
                || self.v.segment_min[self.p][t] > NEIGHBOUR_DISTANCE
                || self.has_subknots(subknots, t)
            {
                continue;
            }
            subknots.extend(SPREAD.iter().map(|&f| self.new_subknot(t, f)));
            added = true;
        }
        added
    }

    /// Every uncertified segment: sub-knots at its sampled minimum and
    /// spread over it when it has none, else its sub-knots' margins grow
    /// (and, with outer sets, the fractions no sub-knot covers get one).
    fn repair_segments(&self, subknots: &mut Vec<SubKnot>) -> bool {
        let s = self.repair.settings;
        let mut added = false;
        for t in 0..self.last {
            if self.v.certified[self.p][t] {
                continue;
            }
            let seg = self.v.segment_min[self.p][t];
            let raise = (s.target - seg).max(0.0) + s.step;
            let deepest = self.v.segment_argmin[self.p][t].clamp(0.05, 0.95);
            let near_deepest = |f: f64| (f - deepest).abs() < 0.1;
            if !self.has_subknots(subknots, t) {
                // Sub-knots at the sampled minimum and spread over the
                // segment, so that one round covers it.
                subknots.push(self.new_subknot(t, deepest));
                for &f in SPREAD.iter().filter(|&&f| !near_deepest(f)) {
                    subknots.push(self.new_subknot(t, f));
                }
                added = true;
                continue;
            }
            for k in subknots.iter_mut().filter(|k| self.on_segment(k, t)) {
                let grown = k.margin + raise + 0.5 * k.margin;
                k.margin = grown.max(self.floor(t, k.s));
            }
            // With outer sets, every fraction of the segment that no
            // sub-knot covers (none within 0.1) gets one, its deepest
            // point first:
            // - raising margins elsewhere on the segment does not lift
            //   the deepest point (measured on drone with neighbour
            //   sub-knots: a segment whose one sub-knot was at 0.5
            //   touched at 0.27 for five rounds);
            // - a segment whose sub-knots do not spread over it (a
            //   crossing sub-knot alone at its middle) gets the spread,
            //   as a segment repaired for the first time does (measured
            //   on a variant of freebody with a third box: with its one
            //   sub-knot at 0.5 the segment stayed 8 mm deep for two
            //   more rounds).
            if self.repair.outer {
                for f in std::iter::once(deepest).chain(SPREAD) {
                    let near = |k: &SubKnot| self.on_segment(k, t) && (k.s - f).abs() < 0.1;
                    if !subknots.iter().any(near) {
                        subknots.push(self.new_subknot(t, f));
                        added = true;
                    }
                }
            }
        }
        added
    }
}

/// The active set: a pair left out at a knot gets its constraint there (a
/// sub-knot at `s = 0`) once it comes closer than `distance`; one that has
/// it keeps the knot's margin. True when a sub-knot was added.
fn activate_knots(
    margins: &[Vec<f64>],
    subknots: &mut Vec<SubKnot>,
    v: &Verification,
    last: usize,
    active: &[Vec<bool>],
    distance: f64,
) -> bool {
    let mut added = false;
    for (p, m) in margins.iter().enumerate() {
        for t in 1..last {
            if active[p][t] {
                continue;
            }
            let at_knot = |k: &&mut SubKnot| k.s == 0.0 && k.pair == p && k.segment == t;
            match subknots.iter_mut().find(at_knot) {
                Some(k) => k.margin = m[t],
                None if v.clearance[p][t] < distance => {
                    subknots.push(SubKnot {
                        segment: t,
                        s: 0.0,
                        pair: p,
                        margin: m[t],
                    });
                    added = true;
                }
                None => {}
            }
        }
    }
    added
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One pair, 8 knots (7 segments): segment 3 overlaps (its deepest
    /// point at 0.45), every other segment is certified; the pair is 0.05 m
    /// away on segment 2 and 0.3 m on the others.
    fn one_overlapping_segment() -> Verification {
        let mut segment_min = vec![vec![0.3; 7]];
        segment_min[0][2] = 0.05;
        segment_min[0][3] = -0.01;
        let mut certified = vec![vec![true; 7]];
        certified[0][3] = false;
        let mut segment_argmin = vec![vec![0.0; 7]];
        segment_argmin[0][3] = 0.45;
        Verification {
            clearance: vec![vec![0.3; 8]],
            segment_min,
            certified,
            segment_argmin,
        }
    }

    fn repaired(outer: bool, subknots: &mut Vec<SubKnot>) -> bool {
        let v = one_overlapping_segment();
        let mut margins = vec![vec![1e-3; 8]];
        let mut seen = vec![vec![0.0; 8]];
        let inset = |_: usize, _: usize, _: f64| 0.0;
        let settings = SafeSettings::default();
        let repair = Repair {
            settings: &settings,
            outer,
            inset: &inset,
            active: None,
        };
        repair.apply(&mut margins, subknots, &mut seen, &v)
    }

    fn fractions(subknots: &[SubKnot], segment: usize) -> Vec<f64> {
        let mut f: Vec<f64> = subknots
            .iter()
            .filter(|k| k.segment == segment)
            .map(|k| k.s)
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    #[test]
    fn outer_sets_give_near_neighbour_segments_sub_knots() {
        let mut subknots = Vec::new();
        assert!(repaired(true, &mut subknots));
        // The overlapping segment: its deepest point and the spread,
        // without 0.5 (within 0.1 of 0.45).
        assert_eq!(fractions(&subknots, 3), vec![0.25, 0.45, 0.75]);
        // Its neighbour within NEIGHBOUR_DISTANCE: the spread; the one
        // beyond it: none.
        assert_eq!(fractions(&subknots, 2), SPREAD.to_vec());
        assert!(fractions(&subknots, 4).is_empty());
        assert_eq!(subknots.len(), 6);
        // Inner sets: the overlapping segment only.
        let mut inner = Vec::new();
        assert!(repaired(false, &mut inner));
        assert_eq!(fractions(&inner, 3), vec![0.25, 0.45, 0.75]);
        assert_eq!(inner.len(), 3);
    }

    #[test]
    fn outer_sets_add_a_sub_knot_at_an_uncovered_deepest_point() {
        // The overlapping segment has one sub-knot, at 0.8: with outer
        // sets its margin grows, the deepest point (0.45) gets one, and so
        // does the one fraction of the spread that neither covers (0.25);
        // with inner sets only the margin grows.
        let old = SubKnot {
            segment: 3,
            s: 0.8,
            pair: 0,
            margin: 1e-3,
        };
        for outer in [true, false] {
            let mut subknots = vec![old];
            repaired(outer, &mut subknots);
            let on_3 = fractions(&subknots, 3);
            let expected = if outer {
                vec![0.25, 0.45, 0.8]
            } else {
                vec![0.8]
            };
            assert_eq!(on_3, expected);
            let grown = subknots.iter().find(|k| k.segment == 3 && k.s == 0.8);
            assert!(grown.is_some_and(|k| k.margin > old.margin));
        }
        // A sub-knot within 0.1 of the deepest point covers it.
        let mut subknots = vec![SubKnot { s: 0.45, ..old }];
        repaired(true, &mut subknots);
        assert_eq!(fractions(&subknots, 3), vec![0.25, 0.45, 0.75]);
    }

    #[test]
    fn a_crossing_sub_knot_alone_gets_the_spread_with_outer_sets() {
        // A crossing sub-knot at the middle of the overlapping segment:
        // it covers the deepest point (0.45), so the segment gets the rest
        // of the spread; a segment that has it already gets nothing more.
        let crossing = SubKnot {
            segment: 3,
            s: 0.5,
            pair: 0,
            margin: 1e-3,
        };
        let mut subknots = vec![crossing];
        assert!(repaired(true, &mut subknots));
        assert_eq!(fractions(&subknots, 3), SPREAD.to_vec());
        let spread: Vec<SubKnot> = SPREAD.iter().map(|&s| SubKnot { s, ..crossing }).collect();
        let mut subknots = spread.clone();
        repaired(true, &mut subknots);
        assert_eq!(fractions(&subknots, 3), SPREAD.to_vec());
        // Inner sets: only the margin grows.
        let mut subknots = vec![crossing];
        repaired(false, &mut subknots);
        assert_eq!(fractions(&subknots, 3), vec![0.5]);
        assert!(subknots[0].margin > crossing.margin);
    }
}
