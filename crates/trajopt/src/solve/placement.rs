//! Where the first program puts its collision constraints, before any
//! solve: the active set (the pairs near each other at the start or on the
//! straight line at its fastest timing) and the crossing sub-knots of two
//! free bodies.

use super::SolveOptions;
use crate::error::TrajoptError;
use crate::problem::SubKnot;
use crate::scene::{BodyKind, Scene};

/// The exact clearances of every pair at every knot of the straight line
/// at its fastest timing ([`Scene::fastest_straight_line`]), computed on
/// first use: the active set and the crossing sub-knots both read them.
pub(super) struct FastestLine<'s> {
    scene: &'s Scene,
    clearances: Option<Vec<Vec<f64>>>,
}

impl<'s> FastestLine<'s> {
    /// Nothing computed yet.
    pub(super) fn new(scene: &'s Scene) -> Self {
        Self {
            scene,
            clearances: None,
        }
    }

    /// `clearances()[t][p]`: pair `p` at knot `t`.
    fn clearances(&mut self) -> Result<&[Vec<f64>], TrajoptError> {
        let clearances = match self.clearances.take() {
            Some(c) => c,
            None => self
                .scene
                .fastest_straight_line()
                .iter()
                .map(|q| self.scene.exact_clearances(q))
                .collect::<Result<Vec<_>, _>>()?,
        };
        Ok(self.clearances.insert(clearances))
    }
}

/// `active[p][t]`: pair `p` is constrained at knot `t` from the first
/// build. `None` (every pair everywhere) unless the active set has a
/// distance `d` on this scene
/// ([`ActiveSet::distance`](super::ActiveSet::distance)): then the pairs
/// closer than `d` at the start's knots (the initial guess or the
/// straight line) or, with
/// [`SafeSettings::active_fastest_timing`](super::SafeSettings::active_fastest_timing),
/// at the knots of the straight line at its fastest timing (`fastest`).
pub(super) fn active_pairs(
    scene: &Scene,
    options: &SolveOptions,
    distance: Option<f64>,
    fastest: &mut FastestLine,
) -> Result<Option<Vec<Vec<bool>>>, TrajoptError> {
    let Some(d) = distance else {
        return Ok(None);
    };
    let straight;
    let start: &[Vec<f64>] = match &options.initial_guess {
        Some(g) => g,
        None => {
            straight = scene.straight_line();
            &straight
        }
    };
    // The scene's exact clearances, per knot; transposed to [pair][knot].
    let mut clearance = start
        .iter()
        .map(|q| scene.exact_clearances(q))
        .collect::<Result<Vec<_>, _>>()?;
    if options.safe_settings.active_fastest_timing {
        for (c, fast) in clearance.iter_mut().zip(fastest.clearances()?) {
            for (c, &fast) in c.iter_mut().zip(fast) {
                *c = c.min(fast);
            }
        }
    }
    Ok(Some(
        (0..scene.pairs.len())
            .map(|p| clearance.iter().map(|c| c[p] < d).collect())
            .collect(),
    ))
}

/// The sub-knots of
/// [`SafeSettings::crossing_subknots`](super::SafeSettings::crossing_subknots):
/// for every pair of two free bodies, one at the middle (`s = 0.5`) of
/// each segment where the pair overlaps at either end on the straight line
/// at its fastest timing (`fastest`), with margin `margin`.
pub(super) fn crossing_subknots(
    scene: &Scene,
    margin: f64,
    fastest: &mut FastestLine,
) -> Result<Vec<SubKnot>, TrajoptError> {
    let free = |b: usize| scene.bodies[b].kind == BodyKind::Free;
    let crossing: Vec<usize> = (0..scene.pairs.len())
        .filter(|&p| free(scene.pairs[p].0) && free(scene.pairs[p].1))
        .collect();
    if crossing.is_empty() {
        return Ok(Vec::new());
    }
    let overlap: Vec<Vec<bool>> = fastest
        .clearances()?
        .iter()
        .map(|c| crossing.iter().map(|&p| c[p] < 0.0).collect())
        .collect();
    let mut subknots = Vec::new();
    for (k, &pair) in crossing.iter().enumerate() {
        for (segment, ends) in overlap.windows(2).enumerate() {
            if ends[0][k] || ends[1][k] {
                subknots.push(SubKnot {
                    segment,
                    s: 0.5,
                    pair,
                    margin,
                });
            }
        }
    }
    Ok(subknots)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_sub_knots_are_for_pairs_of_free_bodies_only() {
        // Two boxes swap places along x (they overlap mid-way on the
        // straight line at its fastest timing); `a` also passes through
        // a static slab, which gets none.
        let text = r#"{
          "format": 1, "name": "crossing", "knots": 11, "rho": 3,
          "limits": {"dlin": 0.25, "dang": 0.2},
          "bodies": [
            {"name": "a", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
             "start": [-1, 0, 0, 0, 0, 0], "goal": [1, 0, 0, 0, 0, 0]},
            {"name": "b", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
             "start": [1, 0.05, 0, 0, 0, 0], "goal": [-1, 0.05, 0, 0, 0, 0]},
            {"name": "slab", "kind": "static", "shape": {"box": [0.05, 0.5, 0.5]},
             "pose": [0.5, 0, 0.2, 0, 0, 0]}
          ],
          "pairs": [["a", "b"], ["a", "slab"]]
        }"#;
        let scene = crate::scene::SceneLoader::new()
            .load_str(text, "<string>", None)
            .unwrap();
        let fast = scene.fastest_straight_line();
        // 2 m in 8 steps: the boxes overlap at knot 4 only (both at x = 0).
        let overlapping: Vec<usize> = (0..scene.knots)
            .filter(|&t| scene.exact_clearances(&fast[t]).unwrap()[0] < 0.0)
            .collect();
        assert_eq!(overlapping, vec![4]);
        assert!(scene.exact_clearances(&fast[6]).unwrap()[1] < 0.0);
        let subknots = crossing_subknots(&scene, 2e-3, &mut FastestLine::new(&scene)).unwrap();
        let segments: Vec<usize> = subknots.iter().map(|k| k.segment).collect();
        assert_eq!(segments, vec![3, 4]);
        for k in &subknots {
            assert_eq!((k.pair, k.s, k.margin), (0, 0.5, 2e-3));
        }
    }
}
