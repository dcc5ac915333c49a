//! The trajectory program of a scene (paper section "Trajectory
//! Optimization"):
//!
//! ```text
//!   min  sum_t |q^t - q_goal|^2
//!   s.t. q^0 = start, q^{T-1} = goal, lower <= q^t <= upper,
//!        |q^{t+1}_k - q^t_k| <= step_k,
//!        for every pair and interior knot: non-penetration
//! ```
//!
//! with non-penetration stated by one of three [`Method`]s: the MOTT
//! conditions (full-rank or literal, [`crate::mott_constraint`]) with the
//! bound `phi >= margin` on each pair's offset variable, or the bi-level
//! minimum scaling `l (alpha - 1) >= margin` (smoothed, in units of the
//! pair's length `l`; [`crate::dcol_constraint`]).
//! Everything else is the same for the three methods, and so is the start:
//! the straight line from start to goal; for MOTT, every pair's unknowns at
//! every knot are initialized by the dedicated static MOTT query
//! ([`mott_geometry::MottSolver`]) at the straight-line configuration.
//! The end knots are fixed and checked free of collision when the scene is
//! loaded, so they carry no collision constraint. With the safe mode's
//! active set ([`crate::SafeSettings::active_set`])
//! a knot's constraint covers only the pairs active there; the pairs added
//! later are sub-knots at `s = 0`.
//!
//! **Elastic mode** (the default, as SNOPT's): each offset bound becomes
//! `phi + s >= margin` with a slack `s >= 0` priced `w s` in the cost. The
//! MOTT equations can always be satisfied (they define `phi` for any
//! configuration, penetration included), so with the slacks the program is
//! always feasible and Ipopt never has to give up on a locally infeasible
//! start; an exact penalty, it has the same solutions as the hard bound
//! whenever `w` exceeds the bound's multiplier and a feasible solution
//! exists. A positive slack at the end is visible in the verification.
//!
//! **Auxiliary unknowns** (`mott` with the interior-point backend, the
//! default; [`crate::SolveOptions::auxiliary_unknowns`]): each pair's
//! unknowns `z = (u_a, u_b, a, phi, l_a, l_b)` are declared auxiliary
//! unknowns of its MOTT conditions `F(q, z) = 0`
//! ([`KnotMott::with_auxiliary`]). The backend re-solves them at every
//! trial configuration of its line search and sets the conditions'
//! multipliers to the adjoint ones after every step, so `F = 0` holds at
//! every iterate and `phi` is the true offset of the trial configuration.
//! The unknowns then get no boxes: those only kept their linear steps
//! physical.

use crate::bodies::CollisionBody;
use crate::dcol_constraint::KnotDcol;
use crate::error::TrajoptError;
use crate::mott_constraint::{KnotMott, MottForm};
use crate::scene::Scene;
use mott_geometry::{MottSolution, MottSolver, SmoothPolytope};
use mott_program::{Binding, MathematicalProgram, MatrixVariables, SparseMatrix, Variables};
use std::sync::Arc;

/// How non-penetration is stated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The full-rank MOTT conditions (single level).
    Mott,
    /// The paper's literal MOTT equations (single level, rank deficient).
    MottLiteral,
    /// Minimum scaling solved inside every evaluation (bi-level, DCOL-style).
    Dcol,
    /// The MOTT offset of the smoothed bodies solved inside every evaluation
    /// by the dedicated solver, with exact implicit derivatives (bi-level,
    /// smooth; beyond the paper).
    MottBilevel,
}

impl Method {
    /// Every method, in the order the benchmarks list them.
    pub const ALL: [Method; 4] = [
        Method::Mott,
        Method::MottLiteral,
        Method::Dcol,
        Method::MottBilevel,
    ];

    /// The three methods of the paper's comparison.
    pub const PAPER: [Method; 3] = [Method::Mott, Method::MottLiteral, Method::Dcol];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Mott => "mott",
            Method::MottLiteral => "mott-literal",
            Method::Dcol => "dcol",
            Method::MottBilevel => "mott-bilevel",
        }
    }

    /// The method called `name`.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    pub(crate) fn form(self) -> Option<MottForm> {
        match self {
            Method::Mott => Some(MottForm::Full),
            Method::MottLiteral => Some(MottForm::Literal),
            Method::Dcol | Method::MottBilevel => None,
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where the margins of one knot live.
#[derive(Clone)]
pub(crate) enum MarginBinding {
    /// The bounding box on the knot's MOTT unknowns (`phi >= margin`).
    UnknownBounds(Binding),
    /// Rows `offset (+ slack) >= margin`: the elastic rows of MOTT, or the
    /// minimum-scaling constraint itself.
    Rows(Binding),
}

/// Where a collision constraint is stated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Site {
    /// At knot `t`.
    Knot(usize),
    /// At knot `t`, for a pair the active set added there after the first
    /// build (named apart from the knot's own constraint).
    Added(usize),
    /// At fraction `s` of the segment from knot `t` to `t + 1`.
    Between(usize, f64),
}

/// A collision constraint of one pair that the safe mode added after the
/// first build: between two knots, where the motion between them brings
/// the pair into contact, or (`s = 0`) at knot `segment` itself, where the
/// active set ([`crate::SafeSettings::active_set`]) had left the pair
/// out and a round brought it closer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubKnot {
    /// The segment (from knot `segment` to `segment + 1`).
    pub segment: usize,
    /// The fraction of the segment, in `[0, 1)`: 0 is knot `segment`.
    pub s: f64,
    /// The pair.
    pub pair: usize,
    /// Its margin.
    pub margin: f64,
}

/// The collision constraint of one interior knot (or of some pairs between
/// two knots).
pub(crate) struct KnotConstraint {
    /// The knot (for a constraint between knots: the segment's first knot).
    pub knot: usize,
    /// The scene pairs it covers.
    pub pairs: Vec<usize>,
    /// The MOTT unknowns of each pair (empty for `dcol`).
    pub z: Vec<Variables>,
    /// The collision constraint (MOTT conditions or minimum scaling).
    pub constraint: Binding,
    /// The margins.
    pub margins: MarginBinding,
    /// The elastic slacks (empty without elastic mode).
    pub slacks: Variables,
    /// The bounds `0 <= s` of the slacks (elastic mode only).
    pub slack_bounds: Option<Binding>,
}

/// What a trajectory program is built with, besides the scene and its
/// bodies.
#[derive(Clone, Copy)]
pub(crate) struct ProgramSpec<'a> {
    /// How non-penetration is stated.
    pub method: Method,
    /// `margins[p][t]`: the lower bound of pair `p`'s offset at knot `t`.
    pub margins: &'a [Vec<f64>],
    /// Elastic mode's price, or hard bounds.
    pub elastic: Option<f64>,
    /// The start (default: the straight line).
    pub guess: Option<&'a [Vec<f64>]>,
    /// Collision constraints between knots.
    pub subknots: &'a [SubKnot],
    /// Let the solvers evaluate the constraints on two threads
    /// ([`MathematicalProgram::set_parallel_evaluation`]).
    pub parallel_evaluation: bool,
    /// The MOTT unknowns are auxiliary unknowns of their evaluators
    /// (module docs; the full-rank form only).
    pub auxiliary: bool,
    /// The MOTT evaluators offer their Hessian convexification
    /// ([`KnotMott::with_convexification`]; `mott` and `mott-bilevel`).
    pub convexify: bool,
    /// `active[p][t]`: pair `p` has a collision constraint at knot `t`
    /// (`None`: every pair at every knot); the safe mode's active set.
    pub active: Option<&'a [Vec<bool>]>,
}

/// A built trajectory program.
pub(crate) struct TrajectoryProgram {
    pub prog: MathematicalProgram,
    /// The MOTT unknowns' boxes (empty for `dcol`).
    pub boxes: Vec<PairBox>,
    pub q: MatrixVariables,
    pub knots: Vec<KnotConstraint>,
    /// The collision constraints between knots, one per sub-knot.
    pub between: Vec<KnotConstraint>,
    /// The sub-knots, in the order of `between`.
    pub subknots: Vec<SubKnot>,
    pub method: Method,
    /// The elastic slacks are fixed at zero (or there are none).
    hard: bool,
}

/// The default curvature floor of the collision bodies
/// ([`crate::bodies::BodyShape`]): measured on the paper's scenes, without
/// it the flat face-to-face contacts of the bookshelf and the drone make
/// Ipopt stall (iteration limit); with 0.1 both solve.
pub const CURVATURE_FLOOR: f64 = 0.1;

/// The smoothed collision bodies of a scene, with curvature floor `gamma`,
/// inner or outer approximations ([`crate::bodies::BodyShape`]). Each
/// facet's `ybar_k = b_k - min_x a_k . x` comes from the polytope's
/// vertices (exact; the paper, and `mott static`, solve one LP per facet
/// for it, which took about 3 % of a freebody solve).
pub fn collision_bodies(
    scene: &Scene,
    gamma: f64,
    outer: bool,
) -> Result<Vec<CollisionBody>, TrajoptError> {
    scene
        .bodies
        .iter()
        .map(|b| {
            let err = |source| TrajoptError::Body {
                body: b.name.clone(),
                source,
            };
            let ybar = mott_geometry::smooth::ybar_by_vertices(&b.polytope);
            let shape = SmoothPolytope::with_ybar(&b.polytope, ybar, scene.rho, scene.smoothing)
                .map_err(err)?;
            let inset = shape.inset().map_err(err)?;
            let shape = crate::bodies::BodyShape::new(shape, gamma, outer);
            let inset = if outer { 0.0 } else { inset };
            Ok(CollisionBody {
                name: b.name.clone(),
                link: b.link,
                shape: Arc::new(shape),
                inset,
            })
        })
        .collect()
}

/// The cost `sum_t |q^t - goal|^2 = 0.5 x^T (2 I) x - 2 goal^T x + const`
/// over all knots `x = vec(q)`.
fn add_goal_cost(
    prog: &mut MathematicalProgram,
    scene: &Scene,
    q: &MatrixVariables,
) -> Result<(), TrajoptError> {
    let (t_len, nq) = (scene.knots, scene.num_variables());
    let all = q.as_vector();
    let n = all.len();
    let diag: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, 2.0)).collect();
    let b: Vec<f64> = (0..n).map(|i| -2.0 * scene.goal[i % nq]).collect();
    let c = t_len as f64 * scene.goal.iter().map(|g| g * g).sum::<f64>();
    let cost = prog.add_quadratic_cost(&SparseMatrix::from_triplets(n, n, &diag)?, &b, c, all)?;
    prog.set_description(&cost, "distance to the goal")?;
    Ok(())
}

/// The fixed start and goal, and the joint limits at the interior knots.
fn add_endpoints_and_limits(
    prog: &mut MathematicalProgram,
    scene: &Scene,
    q: &MatrixVariables,
) -> Result<(), TrajoptError> {
    let t_len = scene.knots;
    let start = prog.add_bounding_box_constraint(&scene.start, &scene.start, &q.row(0))?;
    prog.set_description(&start, "start")?;
    let goal = prog.add_bounding_box_constraint(&scene.goal, &scene.goal, &q.row(t_len - 1))?;
    prog.set_description(&goal, "goal")?;
    if t_len > 2 {
        let interior: Variables = (1..t_len - 1)
            .flat_map(|t| q.row(t).as_slice().to_vec())
            .collect();
        let lower: Vec<f64> = (1..t_len - 1)
            .flat_map(|_| scene.lower.iter().copied())
            .collect();
        let upper: Vec<f64> = (1..t_len - 1)
            .flat_map(|_| scene.upper.iter().copied())
            .collect();
        let limits = prog.add_bounding_box_constraint(&lower, &upper, &interior)?;
        prog.set_description(&limits, "joint limits")?;
    }
    Ok(())
}

/// The velocity limits `-step <= q^{t+1} - q^t <= step`, one row per
/// segment and coordinate.
fn add_velocity_limits(
    prog: &mut MathematicalProgram,
    scene: &Scene,
    q: &MatrixVariables,
) -> Result<(), TrajoptError> {
    let (t_len, nq) = (scene.knots, scene.num_variables());
    let all = q.as_vector();
    let n = all.len();
    let rows = (t_len - 1) * nq;
    let mut trip = Vec::with_capacity(2 * rows);
    for t in 0..t_len - 1 {
        for k in 0..nq {
            let r = t * nq + k;
            trip.push((r, t * nq + k, -1.0));
            trip.push((r, (t + 1) * nq + k, 1.0));
        }
    }
    let steps: Vec<f64> = (0..rows).map(|r| scene.step_limits[r % nq]).collect();
    let neg: Vec<f64> = steps.iter().map(|s| -s).collect();
    let vel = prog.add_linear_constraint(
        &SparseMatrix::from_triplets(rows, n, &trip)?,
        &neg,
        &steps,
        all,
    )?;
    prog.set_description(&vel, "velocity limits")?;
    Ok(())
}

impl TrajectoryProgram {
    /// Builds the program of `scene` with `margins[p][t]` (pair, knot) as
    /// the lower bound of the offsets, the start `guess` (default: the
    /// straight line), and, with `elastic = Some(w)`, slacks priced `w` (see
    /// the module docs).
    pub fn build(
        scene: &Scene,
        model: &Arc<mott_kinematics::Model>,
        bodies: &Arc<Vec<CollisionBody>>,
        spec: &ProgramSpec<'_>,
    ) -> Result<Self, TrajoptError> {
        let ProgramSpec {
            method,
            margins,
            elastic,
            guess,
            subknots,
            parallel_evaluation,
            auxiliary,
            convexify,
            active,
        } = *spec;
        let auxiliary = auxiliary && method.form() == Some(MottForm::Full);
        let (t_len, nq) = (scene.knots, scene.num_variables());
        let mut prog = MathematicalProgram::new();
        prog.set_parallel_evaluation(parallel_evaluation);
        let q = prog.new_continuous_variables_matrix(t_len, nq, "q");
        add_goal_cost(&mut prog, scene, &q)?;
        add_endpoints_and_limits(&mut prog, scene, &q)?;
        add_velocity_limits(&mut prog, scene, &q)?;

        // Collision constraints at the interior knots.
        let guess = match guess {
            Some(g) => g.to_vec(),
            None => scene.straight_line(),
        };
        let boxes = match method.form() {
            // Solved at every trial point, the unknowns need no boxes to
            // keep their steps physical.
            Some(f) if auxiliary => vec![PairBox::unbounded(f); scene.pairs.len()],
            Some(f) => pair_boxes(scene, bodies, f),
            None => Vec::new(),
        };
        let ctx = Ctx {
            scene,
            model,
            bodies,
            method,
            elastic,
            boxes: &boxes,
            nq,
            auxiliary,
            convexify,
        };
        // The sites: the interior knots' (their active pairs), then the
        // sub-knots'.
        let all_pairs: Vec<usize> = (0..scene.pairs.len()).collect();
        let mut sites = Vec::new();
        for t in 1..t_len.saturating_sub(1) {
            let pairs: Vec<usize> = match active {
                Some(a) => all_pairs.iter().copied().filter(|&p| a[p][t]).collect(),
                None => all_pairs.clone(),
            };
            if !pairs.is_empty() {
                let margins = pairs.iter().map(|&p| margins[p][t]).collect();
                sites.push(SitePlan {
                    site: Site::Knot(t),
                    pairs,
                    margins,
                    q: guess[t].clone(),
                });
            }
        }
        let knot_sites = sites.len();
        for sk in subknots {
            let (q, site) = if sk.s == 0.0 {
                (guess[sk.segment].clone(), Site::Added(sk.segment))
            } else {
                (
                    crate::scene::interpolate(&guess[sk.segment], &guess[sk.segment + 1], sk.s),
                    Site::Between(sk.segment, sk.s),
                )
            };
            sites.push(SitePlan {
                site,
                pairs: vec![sk.pair],
                margins: vec![sk.margin],
                q,
            });
        }
        // The sites' constraints, and the MOTT unknowns' initial queries
        // (the costly part of the build: each site's own, so the program
        // is the same), which the second thread starts on while this one
        // adds the constraints, then joins.
        let add_all = |prog: &mut MathematicalProgram| {
            let mut added = Vec::with_capacity(sites.len());
            for plan in &sites {
                match ctx.add(prog, &q, plan) {
                    Ok(c) => added.push(c),
                    Err(e) => return (added, Some(e)),
                }
            }
            (added, None)
        };
        let ((added, add_error), mut initial) = match method.form() {
            Some(_) => two_threads_after(
                &sites,
                parallel_evaluation,
                |s| ctx.initial_queries(s),
                || add_all(&mut prog),
            ),
            None => (add_all(&mut prog), Vec::new()),
        };
        // The first failure in site order, a site's query before its
        // constraint (as when each site was queried, then added).
        let failed_query = initial.iter().position(|r| r.is_err());
        if let Some(k) = failed_query.filter(|&k| add_error.is_none() || k <= added.len()) {
            initial.swap_remove(k)?;
        }
        if let Some(e) = add_error {
            return Err(e);
        }
        let mut knots = Vec::with_capacity(knot_sites);
        let mut between = Vec::with_capacity(sites.len() - knot_sites);
        let mut initial = initial.into_iter();
        for (k, (plan, c)) in sites.iter().zip(added).enumerate() {
            if let Some(form) = method.form() {
                let queries = initial.next().transpose()?.unwrap_or_default();
                initialize_unknowns(&mut prog, &c, form, &plan.margins, &queries)?;
            }
            if k < knot_sites {
                knots.push(c);
            } else {
                between.push(c);
            }
        }
        for (t, qt) in guess.iter().enumerate() {
            prog.set_initial_guess(&q.row(t), qt)?;
        }
        Ok(Self {
            prog,
            boxes,
            q,
            knots,
            between,
            subknots: subknots.to_vec(),
            method,
            hard: spec.elastic.is_none(),
        })
    }

    /// True when the offsets' bounds are hard: no elastic slack can be
    /// positive.
    pub fn is_hard(&self) -> bool {
        self.hard
    }

    /// Makes the elastic rows hard (slacks fixed at 0) or elastic again.
    pub fn set_hard(&mut self, hard: bool) -> Result<(), TrajoptError> {
        for k in self.knots.iter().chain(&self.between) {
            if let Some(b) = &k.slack_bounds {
                let upper = if hard { 0.0 } else { f64::INFINITY };
                self.prog.update_constraint_bounds(b, 0.0, upper)?;
            }
        }
        self.hard = hard;
        Ok(())
    }

    /// Sets new margins (pair, knot) on the offsets.
    pub fn set_margins(&mut self, margins: &[Vec<f64>]) -> Result<(), TrajoptError> {
        let mut updates: Vec<(MarginBinding, Vec<usize>, Vec<f64>)> = Vec::new();
        for k in &self.knots {
            let m: Vec<f64> = k.pairs.iter().map(|&p| margins[p][k.knot]).collect();
            updates.push((k.margins.clone(), k.pairs.clone(), m));
        }
        for (k, sk) in self.between.iter().zip(&self.subknots) {
            updates.push((k.margins.clone(), k.pairs.clone(), vec![sk.margin]));
        }
        for (binding, pairs, m) in updates {
            match (binding, self.method.form()) {
                (MarginBinding::UnknownBounds(b), Some(form)) => {
                    let boxes: Vec<PairBox> =
                        pairs.iter().map(|&p| self.boxes[p].clone()).collect();
                    let (lo, hi) = z_bounds(form, &boxes, &m, true);
                    self.prog.update_constraint_bounds(&b, &lo, &hi)?;
                }
                (MarginBinding::Rows(b), _) | (MarginBinding::UnknownBounds(b), None) => {
                    self.prog.update_constraint_bounds(&b, &m, f64::INFINITY)?
                }
            }
        }
        Ok(())
    }
}

/// What adding a collision constraint needs.
struct Ctx<'a> {
    scene: &'a Scene,
    model: &'a Arc<mott_kinematics::Model>,
    bodies: &'a Arc<Vec<CollisionBody>>,
    method: Method,
    elastic: Option<f64>,
    boxes: &'a [PairBox],
    nq: usize,
    auxiliary: bool,
    convexify: bool,
}

impl Ctx<'_> {
    /// Adds the collision constraint of a site (for MOTT, its unknowns'
    /// initial guess comes after: [`initialize_unknowns`]).
    fn add(
        &self,
        prog: &mut MathematicalProgram,
        q: &MatrixVariables,
        plan: &SitePlan,
    ) -> Result<KnotConstraint, TrajoptError> {
        let at = self.site(prog, q, plan.site, &plan.pairs)?;
        match self.method.form() {
            Some(form) => self.add_mott(prog, at, form, &plan.margins),
            None => self.add_offset(prog, at, &plan.margins, &plan.q),
        }
    }

    /// The static MOTT query of every pair of a site at its configuration:
    /// the initial guess of its MOTT unknowns.
    fn initial_queries(&self, plan: &SitePlan) -> Result<Vec<MottSolution>, TrajoptError> {
        let (scene, bodies) = (self.scene, self.bodies);
        let poses = scene.body_poses(&plan.q)?;
        let solver = MottSolver::default();
        plan.pairs
            .iter()
            .map(|&p| {
                let (a, b) = scene.pairs[p];
                crate::bodies::mott_query(
                    &solver, &bodies[a], &poses[a], &bodies[b], &poses[b], None,
                )
                .map_err(|e| TrajoptError::Evaluation {
                    context: format!(
                        "initial MOTT query of `{}`",
                        scene.pair_name(p).unwrap_or_default()
                    ),
                    message: e.to_string(),
                })
            })
            .collect()
    }

    /// The pairs, names, variables and (in elastic mode) the new slacks of
    /// a collision constraint at `site`.
    fn site<'s>(
        &self,
        prog: &mut MathematicalProgram,
        q: &MatrixVariables,
        site: Site,
        pair_idx: &'s [usize],
    ) -> Result<SiteParts<'s>, TrajoptError> {
        let scene = self.scene;
        let pairs = pair_idx.iter().map(|&p| scene.pairs[p]).collect();
        let names: Vec<String> = pair_idx
            .iter()
            .map(|&p| scene.pair_name(p).unwrap_or_default())
            .collect();
        let (label, knot, qvars, interp) = match site {
            Site::Knot(t) => (format!("knot {t}"), t, q.row(t), None),
            Site::Added(t) => (format!("knot {t} (added)"), t, q.row(t), None),
            Site::Between(t, s) => (
                format!("{s:.3} of segment {t}"),
                t,
                Variables::concat(&[&q.row(t), &q.row(t + 1)]),
                Some(s),
            ),
        };
        let tag = match site {
            Site::Knot(t) => format!("t{t}"),
            Site::Added(t) => format!("t{t}+"),
            Site::Between(t, s) => format!("t{t}+{s:.3}"),
        };
        let (slacks, slack_bounds) = match self.elastic {
            Some(w) => {
                let s = prog.new_continuous_variables(names.len(), &format!("{tag}.slack"));
                let cost = prog.add_linear_cost(&vec![w; s.len()], 0.0, &s)?;
                prog.set_description(&cost, format!("elastic penalty at {label}"))?;
                let b = prog.add_bounding_box_constraint(0.0, f64::INFINITY, &s)?;
                prog.set_description(&b, format!("slacks >= 0 at {label}"))?;
                (s, Some(b))
            }
            None => (Variables::default(), None),
        };
        Ok(SiteParts {
            pair_idx,
            pairs,
            names,
            label,
            tag,
            knot,
            qvars,
            interp,
            slacks,
            slack_bounds,
        })
    }

    /// `ev`, evaluated at fraction `interp` of a segment when the site is
    /// between two knots.
    fn at_fraction(
        &self,
        ev: Arc<dyn mott_program::Evaluator>,
        interp: Option<f64>,
    ) -> Arc<dyn mott_program::Evaluator> {
        match interp {
            Some(s) => Arc::new(crate::interpolated::Interpolated::new(ev, self.nq, s)),
            None => ev,
        }
    }

    /// The MOTT conditions of the site's pairs in `form`, with their
    /// unknowns (bounded by the pairs' boxes) and the margins: on `phi`'s
    /// bound when hard, as rows `phi + slack >= margin` when elastic.
    fn add_mott(
        &self,
        prog: &mut MathematicalProgram,
        at: SiteParts,
        form: MottForm,
        margins: &[f64],
    ) -> Result<KnotConstraint, TrajoptError> {
        let label = &at.label;
        let nz = form.unknowns();
        let z: Vec<Variables> = at
            .names
            .iter()
            .map(|name| prog.new_continuous_variables(nz, &format!("{}.{name}", at.tag)))
            .collect();
        let inputs = Variables::concat(
            &std::iter::once(&at.qvars)
                .chain(z.iter())
                .collect::<Vec<_>>(),
        );
        let ev = self.at_fraction(
            Arc::new(
                KnotMott::new(self.model.clone(), self.bodies.clone(), &at.pairs, form)
                    .with_auxiliary(self.auxiliary)
                    .with_convexification(self.convexify),
            ),
            at.interp,
        );
        let constraint = prog.add_constraint_shared(ev, 0.0, 0.0, &inputs)?;
        prog.set_description(&constraint, format!("MOTT conditions at {label}"))?;
        let zs = Variables::concat(&z.iter().collect::<Vec<_>>());
        let hard = self.elastic.is_none();
        let boxes: Vec<PairBox> = at.pair_idx.iter().map(|&p| self.boxes[p].clone()).collect();
        let (lo, hi) = z_bounds(form, &boxes, margins, hard);
        let zbox = prog.add_bounding_box_constraint(&lo, &hi, &zs)?;
        prog.set_description(&zbox, format!("MOTT unknown bounds at {label}"))?;
        let margin_binding = if hard {
            MarginBinding::UnknownBounds(zbox)
        } else {
            // phi_p + s_p >= margin_p.
            let np = z.len();
            let phis: Variables = z.iter().map(|zp| zp[MottForm::PHI]).collect();
            let trip: Vec<(usize, usize, f64)> = (0..np)
                .flat_map(|p| [(p, p, 1.0), (p, np + p, 1.0)])
                .collect();
            let a = SparseMatrix::from_triplets(np, 2 * np, &trip)?;
            let rows = prog.add_linear_constraint(
                &a,
                margins,
                f64::INFINITY,
                &Variables::concat(&[&phis, &at.slacks]),
            )?;
            prog.set_description(&rows, format!("phi + slack >= margin at {label}"))?;
            MarginBinding::Rows(rows)
        };
        Ok(KnotConstraint {
            knot: at.knot,
            pairs: at.pair_idx.to_vec(),
            z,
            constraint,
            margins: margin_binding,
            slacks: at.slacks,
            slack_bounds: at.slack_bounds,
        })
    }

    /// The site's offsets as one constraint `offset (+ slack) >= margin`,
    /// each evaluated by a query inside the evaluation: minimum scaling
    /// (`dcol`) or the MOTT query (`mott-bilevel`).
    fn add_offset(
        &self,
        prog: &mut MathematicalProgram,
        at: SiteParts,
        margins: &[f64],
        q_guess: &[f64],
    ) -> Result<KnotConstraint, TrajoptError> {
        let elastic_on = self.elastic.is_some();
        let (ev, what): (Arc<dyn mott_program::Evaluator>, &str) = if self.method == Method::Dcol {
            let ev = KnotDcol::with_elastic(
                self.model.clone(),
                self.bodies.clone(),
                &at.pairs,
                elastic_on,
            );
            (Arc::new(ev), "minimum scaling")
        } else {
            let ev = crate::reduced_constraint::KnotMottReduced::new(
                self.model.clone(),
                self.bodies.clone(),
                &at.pairs,
                elastic_on,
            )
            .with_convexification(self.convexify);
            (Arc::new(ev), "MOTT offset")
        };
        if !at.slacks.is_empty() {
            let mut y = vec![0.0; at.pairs.len()];
            let mut x = q_guess.to_vec();
            x.extend(std::iter::repeat_n(0.0, at.slacks.len()));
            ev.eval(&x, &mut y).map_err(|e| TrajoptError::Evaluation {
                context: format!("initial {what} at {}", at.label),
                message: e.to_string(),
            })?;
            initialize_slacks(prog, &at.slacks, &y, margins)?;
        }
        let inputs = Variables::concat(&[&at.qvars, &at.slacks]);
        let c = prog.add_constraint_shared(
            self.at_fraction(ev, at.interp),
            margins,
            f64::INFINITY,
            &inputs,
        )?;
        prog.set_description(&c, format!("{what} at {}", at.label))?;
        Ok(KnotConstraint {
            knot: at.knot,
            pairs: at.pair_idx.to_vec(),
            z: Vec::new(),
            constraint: c,
            margins: MarginBinding::Rows(c),
            slacks: at.slacks,
            slack_bounds: at.slack_bounds,
        })
    }
}

/// A collision constraint to build: its site, pairs, margins and the
/// configuration of the initial guess there.
struct SitePlan {
    site: Site,
    pairs: Vec<usize>,
    margins: Vec<f64>,
    q: Vec<f64>,
}

/// `f` of every item in order, shared with the constraint evaluations'
/// second thread when `parallel` allows it, after `first` on the calling
/// thread ([`mott_program::map_on_two_threads_after`]: the second thread
/// starts on the items at once; `RAYON_NUM_THREADS=1` says no).
fn two_threads_after<T: Sync, R: Send, B>(
    items: &[T],
    parallel: bool,
    f: impl Fn(&T) -> R + Sync,
    first: impl FnOnce() -> B,
) -> (B, Vec<R>) {
    if parallel {
        mott_program::map_on_two_threads_after(items, f, first)
    } else {
        let b = first();
        (b, items.iter().map(f).collect())
    }
}

/// What [`Ctx::site`] prepares for one collision constraint.
struct SiteParts<'s> {
    /// The scene's pair indices, and those pairs' bodies.
    pair_idx: &'s [usize],
    pairs: Vec<(usize, usize)>,
    /// The pairs' names (`a-b`), which name their MOTT unknowns.
    names: Vec<String>,
    /// The site in descriptions (`knot 3`, `0.500 of segment 7`) and in
    /// variable names (`t3`, `t7+0.500`).
    label: String,
    tag: String,
    /// The knot (a segment's first knot for a site between knots).
    knot: usize,
    /// The configuration variables (two knots' between knots).
    qvars: Variables,
    /// The fraction of the segment, between knots.
    interp: Option<f64>,
    /// The elastic slacks, one per pair, and their bounds (elastic mode).
    slacks: Variables,
    slack_bounds: Option<Binding>,
}

/// The box every pair's MOTT unknowns live in, whatever the configuration:
/// each contact point inside its polytope's bounding box (the smoothed set
/// is inside the polytope), `|a_k| <= 1.2` ([`A_MAX`]), `0 <= l <= L_MAX`, and
/// `phi >= -2 (r_a + r_b)` (no penetration is deeper; this also excludes
/// the spurious maximum-offset solution of separated bodies). None of these
/// changes the solutions; they keep the interior-point steps of the MOTT
/// unknowns physical (fraction to the boundary), which the straight-line
/// starts of the scenes need.
#[derive(Debug, Clone)]
pub(crate) struct PairBox {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl PairBox {
    /// No bounds (for unknowns solved at every trial point, where the
    /// box has nothing to keep physical).
    fn unbounded(form: MottForm) -> Self {
        let nz = form.unknowns();
        PairBox {
            lo: vec![f64::NEG_INFINITY; nz],
            hi: vec![f64::INFINITY; nz],
        }
    }
}

/// The bound on each component of the direction `a` (`|a| = 1` at a
/// solution). Not 1: an axis-aligned contact normal (a book on a shelf,
/// `a = (0, 0, 1)`) would sit on that bound, and the interior-point
/// start pushes every unknown into the interior of its bounds (Ipopt's
/// `bound_push`, 1e-2), which moved `a_z` to 0.99 and left the MOTT
/// equations of a consistent start violated by 1e-2 (measured on the
/// bookshelf scene, both backends). Measured iterations of the default
/// `mott` solve (freebody / drone / dual_arm) when it was chosen, before
/// the closed-form derivatives: bound 1.0: 1643 on dual_arm and an
/// iteration limit on bookshelf's first round; 1.05: 138 / 988 / 1669;
/// 1.2: 95 / 383 / 1446; 1.5: 120 / 793 / 2495. These counts move with
/// rounding-level changes (docs/benchmarks.md), so the choice is not
/// sharp; 1 is the value that fails.
const A_MAX: f64 = 1.2;

/// The largest `l = |grad g|` the bounds allow (the normalized `g` of the
/// smoothed polytopes has `|grad g|` of order one on the surface).
const L_MAX: f64 = 1e3;

pub(crate) fn pair_boxes(scene: &Scene, bodies: &[CollisionBody], form: MottForm) -> Vec<PairBox> {
    let bbox = |b: usize| {
        let v = bodies[b].polytope().vertices();
        let mut lo = nalgebra::Vector3::repeat(f64::INFINITY);
        let mut hi = nalgebra::Vector3::repeat(f64::NEG_INFINITY);
        for p in v {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        let pad = 0.05 * (hi - lo).amax();
        (
            lo.add_scalar(-pad),
            hi.add_scalar(pad),
            (hi - lo).norm() / 2.0,
        )
    };
    scene
        .pairs
        .iter()
        .map(|&(a, b)| {
            let (alo, ahi, ra) = bbox(a);
            let (blo, bhi, rb) = bbox(b);
            let nz = form.unknowns();
            let mut lo = vec![f64::NEG_INFINITY; nz];
            let mut hi = vec![f64::INFINITY; nz];
            for k in 0..3 {
                (lo[k], hi[k]) = (alo[k], ahi[k]);
                (lo[3 + k], hi[3 + k]) = (blo[k], bhi[k]);
                (lo[6 + k], hi[6 + k]) = (-A_MAX, A_MAX);
            }
            lo[MottForm::PHI] = -2.0 * (ra + rb);
            if form == MottForm::Full {
                (lo[10], hi[10]) = (0.0, L_MAX);
                (lo[11], hi[11]) = (0.0, L_MAX);
            }
            PairBox { lo, hi }
        })
        .collect()
}

/// Bounds of the MOTT unknowns of one knot: the pair boxes, and
/// `phi >= margin` when the bound is `hard` (not elastic).
fn z_bounds(
    form: MottForm,
    boxes: &[PairBox],
    margins: &[f64],
    hard: bool,
) -> (Vec<f64>, Vec<f64>) {
    let nz = form.unknowns();
    let mut lo = Vec::with_capacity(nz * margins.len());
    let mut hi = Vec::with_capacity(nz * margins.len());
    for (b, &m) in boxes.iter().zip(margins) {
        lo.extend_from_slice(&b.lo);
        hi.extend_from_slice(&b.hi);
        if hard {
            let k = lo.len() - nz + MottForm::PHI;
            lo[k] = lo[k].max(m);
        }
    }
    (lo, hi)
}

/// The static MOTT query of every pair of a site's constraint `c` as its
/// unknowns' initial guess, and the elastic slacks that the queries'
/// offsets need above `margins`.
fn initialize_unknowns(
    prog: &mut MathematicalProgram,
    c: &KnotConstraint,
    form: MottForm,
    margins: &[f64],
    queries: &[MottSolution],
) -> Result<(), TrajoptError> {
    for (zp, s) in c.z.iter().zip(queries) {
        let v = s.unknowns.to_vector();
        prog.set_initial_guess(zp, &v.as_slice()[..form.unknowns()])?;
    }
    let phi0: Vec<f64> = queries.iter().map(|s| s.phi).collect();
    initialize_slacks(prog, &c.slacks, &phi0, margins)
}

/// Elastic slacks that make the start feasible: `s = max(0, margin -
/// offset) + 1e-3`, strictly inside `s >= 0`.
fn initialize_slacks(
    prog: &mut MathematicalProgram,
    slacks: &Variables,
    offsets: &[f64],
    margins: &[f64],
) -> Result<(), TrajoptError> {
    if slacks.is_empty() {
        return Ok(());
    }
    let s: Vec<f64> = offsets
        .iter()
        .zip(margins)
        .map(|(o, m)| (m - o).max(0.0) + 1e-3)
        .collect();
    prog.set_initial_guess(slacks, &s)?;
    Ok(())
}
