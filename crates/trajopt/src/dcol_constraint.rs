//! The bi-level baseline (DCOL-style minimum scaling): for every pair at
//! one knot, the smallest uniform scaling `alpha` of both exact polytopes
//! about their centres at which they touch, solved inside every
//! evaluation; the constraint is `phi = l (alpha - 1) >= margin` with the
//! smoothing and the length `l` below.
//!
//! With facet rows `A_k u <= b_k` in the link frame, centre `c` (the
//! polytope's interior point) and `bt_k = b_k - A_k c > 0`, body `B` scaled
//! by `alpha` is `{x : n_k . (x - p) <= alpha bt_k}` with world normals
//! `n_k = R A_k` and world centre `p = R c + t`. The minimum scaling is the
//! LP
//!
//! ```text
//!   min alpha   s.t.   n_k . x - alpha bt_k <= n_k . p_{B(k)}   (all facets of both bodies)
//! ```
//!
//! **Smoothing.** The LP's value is not differentiable where its active set
//! changes; two parallel faces in contact (boxes side by side, the common
//! situation at a solution) make it a kink in every rotation that tilts
//! one face, and the solvers oscillate there (measured: "restoration
//! failed" on all four scenes with the active-set derivatives). The
//! evaluator therefore uses a *central point* of the LP at the fixed
//! barrier parameter [`DCOL_MU`], an analytic function of the poses. The
//! default ([`DCOL_BARRIER`], relative) is
//! `z_mu = argmin (1 + m mu) ln alpha - mu sum_k ln s_k` (`s_k` the row
//! slacks, `m` rows; the central point of `max ln(1 / alpha)` in the
//! perspective variables `(x / alpha, 1 / alpha)`, where the LP's rows are
//! affine), and the constraint is
//!
//! ```text
//!   phi = l (alpha_mu exp(-m mu) - 1) >= margin,       alpha_mu exp(-m mu) <= alpha* <= alpha_mu
//! ```
//!
//! (`m mu` is the duality gap of `ln alpha` there): `phi >= 0` still proves
//! that the exact polytopes do not overlap at the knot. Its slacks are
//! about `mu alpha bt_k`, so its width in a rotation does not shrink as the
//! scaling grows; the absolute barrier `min alpha - mu sum ln s_k` (lower
//! bound `alpha_mu - m mu`, slacks about `mu bt_k`, width `mu / alpha`) is
//! kept as [`Barrier::Absolute`] (measured: it leaves the book in the
//! bookend in bookshelf's first round at every `mu` tried, the relative one
//! solves bookshelf at `mu = 3e-3`).
//!
//! **Units.** `l` is the pair's length, the sum of both bodies' inradii
//! about their centres: two bodies apart along a direction in which their
//! centre-to-surface distances are `r_a`, `r_b` have distance
//! `(alpha - 1)(r_a + r_b)`, and `r_a + r_b >= l`, so `phi` is a length
//! that never exceeds the distance along the separating direction. The
//! safe mode's margins (metres) and the elastic price (per metre) then
//! mean for `dcol` what they mean for the MOTT methods (measured against
//! the dimensionless `alpha - 1`: freebody 267 -> 126 iterations, drone
//! 751 -> 313 and 11 -> 4 rounds, dual_arm 656 -> 456).
//!
//! **Evaluation.** The query is solved inside every evaluation by Newton's
//! method from the dedicated simplex's vertex (the Hessian evaluation at
//! the same point restarts from the central point found there), see
//! [`mott_geometry::central_scaling`], which also gives the exact
//! derivatives with respect to `theta = (R e_1, R e_2, R e_3, p)` of both
//! bodies by the implicit function theorem. They are chained to the joint
//! values with the kinematic Jacobians and Hessian contractions:
//!
//! ```text
//!   d alpha / dq   = sum_B [ sum_j (d alpha / d r_j) J_dir(e_j) + (d alpha / d p) J_point(c) ]
//!   d2 alpha / dq2 = J_theta^T H_theta J_theta + sum_B [ sum_j S_dir(e_j, d alpha / d r_j) + S_point(c, d alpha / d p) ]
//! ```

use crate::bodies::CollisionBody;
use mott_geometry::central_scaling::{Barrier, CentralScaling, ScaledBody, central_scaling_with};
use mott_kinematics::{Model, Workspace};
use mott_program::{EvalError, Evaluator};
use nalgebra::{DMatrix, Matrix3xX, Point3, Vector3, Vector4};
use std::sync::{Arc, Mutex};

/// The barrier parameter of the minimum-scaling central point (see the
/// module docs). Chosen by measurement (docs/trajectory.md). With the
/// absolute barrier, 1e-2 to 3e-4 solve freebody, drone and dual_arm and
/// no value solves bookshelf; 1e-3 was its default. With the relative
/// barrier ([`DCOL_BARRIER`]), 3e-3 solves all four scenes (bookshelf in
/// 10 rounds); 3e-4, 1e-3, 2e-3, 4e-3, 5e-3 and 1e-2 do not solve
/// bookshelf, so that success is narrow. The lower bound is `exp(-m mu)`
/// of the central scaling: 3.5 % below it for two boxes.
pub const DCOL_MU: f64 = 3e-3;

/// The barrier problem of the central point: the relative barrier, whose
/// smoothing width in a rotation does not shrink as the scaling grows
/// (see the module docs).
pub const DCOL_BARRIER: Barrier = Barrier::Relative;

#[derive(Debug, Clone)]
struct PairLayout {
    a: usize,
    b: usize,
    q: Vec<usize>,
    hess: Vec<(usize, usize)>,
    hess_slots: Vec<usize>,
    /// The pair's length: the sum of both bodies' inradii about their centres.
    len: f64,
}

struct Scratch {
    ws: Workspace,
    q: Vec<f64>,
    fresh: bool,
    sol: Vec<Option<CentralScaling>>,
    jac3: Matrix3xX<f64>,
    jt: DMatrix<f64>,
    hess_n: DMatrix<f64>,
}

/// The minimum-scaling offsets `l (alpha - 1)` of some pairs at one knot
/// (`alpha` the smooth lower bound of the central point, `l` the pair's
/// length). See the module docs.
pub struct KnotDcol {
    model: Arc<Model>,
    bodies: Arc<Vec<CollisionBody>>,
    nq: usize,
    mu: f64,
    barrier: Barrier,
    /// With elastic slacks: inputs `[q, s]`, outputs `l (alpha - 1) + s`.
    elastic: bool,
    pairs: Vec<PairLayout>,
    jac_pattern: Vec<(usize, usize)>,
    hess_pattern: Vec<(usize, usize)>,
    scratch: Mutex<Scratch>,
}

impl KnotDcol {
    /// The evaluator for `pairs` (indices into `bodies`).
    pub fn new(
        model: Arc<Model>,
        bodies: Arc<Vec<CollisionBody>>,
        pairs: &[(usize, usize)],
    ) -> Self {
        Self::with_elastic(model, bodies, pairs, false)
    }

    /// Like [`KnotDcol::new`]; with `elastic`, one slack per pair follows
    /// `q` in the inputs and is added to the output (`l_p (alpha_p - 1) + s_p`),
    /// for the elastic mode of the trajectory program.
    pub fn with_elastic(
        model: Arc<Model>,
        bodies: Arc<Vec<CollisionBody>>,
        pairs: &[(usize, usize)],
        elastic: bool,
    ) -> Self {
        let nq = model.num_variables();
        let mut layouts = Vec::new();
        let mut jac_pattern = Vec::new();
        let mut hess_entries = Vec::new();
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let mut q = model.chain_variables(bodies[a].link);
            q.extend(model.chain_variables(bodies[b].link));
            q.sort_unstable();
            q.dedup();
            jac_pattern.extend(q.iter().map(|&v| (p, v)));
            if elastic {
                jac_pattern.push((p, nq + p));
            }
            let hess: Vec<(usize, usize)> = q
                .iter()
                .flat_map(|&r| q.iter().filter(move |&&c| c <= r).map(move |&c| (r, c)))
                .collect();
            hess_entries.extend(hess.iter().copied());
            let inradius = |bi: usize| {
                let poly = bodies[bi].polytope();
                let c = poly.interior_point().coords;
                poly.normals()
                    .iter()
                    .zip(poly.offsets())
                    .map(|(n, o)| o - n.dot(&c))
                    .fold(f64::INFINITY, f64::min)
            };
            layouts.push(PairLayout {
                a,
                b,
                q,
                hess,
                hess_slots: Vec::new(),
                len: inradius(a) + inradius(b),
            });
        }
        hess_entries.sort_unstable();
        hess_entries.dedup();
        for l in &mut layouts {
            l.hess_slots = l
                .hess
                .iter()
                .map(|e| hess_entries.binary_search(e).expect("in the pattern"))
                .collect();
        }
        let scratch = Scratch {
            ws: Workspace::new(&model),
            q: vec![f64::NAN; nq],
            fresh: false,
            sol: vec![None; pairs.len()],
            jac3: Matrix3xX::zeros(nq),
            jt: DMatrix::zeros(24, nq),
            hess_n: DMatrix::zeros(nq, nq),
        };
        Self {
            model,
            bodies,
            nq,
            mu: DCOL_MU,
            barrier: DCOL_BARRIER,
            elastic,
            pairs: layouts,
            jac_pattern,
            hess_pattern: hess_entries,
            scratch: Mutex::new(scratch),
        }
    }

    /// The same evaluator with barrier parameter `mu` instead of
    /// [`DCOL_MU`] (for measurements and tests).
    pub fn with_mu(mut self, mu: f64) -> Result<Self, EvalError> {
        if !(mu > 0.0 && mu.is_finite()) {
            return Err(EvalError::new(format!(
                "minimum scaling: the barrier parameter must be positive and finite, got {mu}"
            )));
        }
        self.mu = mu;
        self.lock().fresh = false;
        Ok(self)
    }

    /// The same evaluator with the barrier problem `barrier` instead of
    /// [`DCOL_BARRIER`] (for measurements and tests).
    pub fn with_barrier(mut self, barrier: Barrier) -> Self {
        self.barrier = barrier;
        self.lock().fresh = false;
        self
    }

    /// The barrier problem of the central point.
    pub fn barrier(&self) -> Barrier {
        self.barrier
    }

    /// The barrier parameter of the central point.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// The length `l_p` pair `p`'s output is measured in (`l_p (alpha - 1)`):
    /// the sum of both bodies' inradii about their centres.
    pub fn pair_length(&self, p: usize) -> Option<f64> {
        self.pairs.get(p).map(|l| l.len)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Scratch> {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Forward kinematics and every pair's central point at `q`, unless cached.
    fn update(&self, s: &mut Scratch, q: &[f64]) -> Result<(), EvalError> {
        if s.fresh && s.q.as_slice() == q {
            return Ok(());
        }
        s.fresh = false;
        self.model
            .update(&mut s.ws, q)
            .map_err(|e| EvalError::new(e.to_string()))?;
        for (p, layout) in self.pairs.iter().enumerate() {
            let sol = self.query(s, layout, None, false)?;
            s.sol[p] = Some(sol);
        }
        s.q.copy_from_slice(q);
        s.fresh = true;
        Ok(())
    }

    /// The central minimum scaling of one pair at the current kinematics.
    fn query(
        &self,
        s: &Scratch,
        layout: &PairLayout,
        warm: Option<&Vector4<f64>>,
        hessian: bool,
    ) -> Result<CentralScaling, EvalError> {
        let body = |bi: usize| {
            let b = &self.bodies[bi];
            let t = s.ws.pose(b.link);
            let poly = b.polytope();
            ScaledBody {
                polytope: poly,
                rotation: t.rotation,
                centre: t.rotation * poly.interior_point().coords + t.translation,
            }
        };
        let (ba, bb) = (body(layout.a), body(layout.b));
        central_scaling_with(&ba, &bb, self.mu, self.barrier, warm, hessian).map_err(|e| {
            EvalError::new(format!(
                "minimum scaling of `{}`-`{}`: {e}",
                self.bodies[layout.a].name, self.bodies[layout.b].name
            ))
        })
    }

    /// `J_theta` (24 x n) of the pair into `s.jt`: `R e_j` and the centre of
    /// body a, then of body b.
    fn theta_jacobian(&self, s: &mut Scratch, layout: &PairLayout) -> Result<(), EvalError> {
        s.jt.fill(0.0);
        for (i, &bi) in [layout.a, layout.b].iter().enumerate() {
            let b = &self.bodies[bi];
            for j in 0..3 {
                let dir = Vector3::ith(j, 1.0);
                self.model
                    .direction_jacobian(&s.ws, b.link, &dir, &mut s.jac3)
                    .map_err(kin)?;
                s.jt.rows_mut(12 * i + 3 * j, 3).copy_from(&s.jac3);
            }
            let c = b.polytope().interior_point();
            self.model
                .point_jacobian(&s.ws, b.link, &c, &mut s.jac3)
                .map_err(kin)?;
            s.jt.rows_mut(12 * i + 9, 3).copy_from(&s.jac3);
        }
        Ok(())
    }

    fn sol<'s>(&self, s: &'s Scratch, p: usize) -> Result<&'s CentralScaling, EvalError> {
        s.sol[p]
            .as_ref()
            .ok_or_else(|| EvalError::new("minimum scaling not solved"))
    }
}

fn kin(e: mott_kinematics::KinematicsError) -> EvalError {
    EvalError::new(e.to_string())
}

impl Evaluator for KnotDcol {
    fn num_inputs(&self) -> usize {
        self.nq + if self.elastic { self.pairs.len() } else { 0 }
    }

    fn num_outputs(&self) -> usize {
        self.pairs.len()
    }

    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        self.jac_pattern.clone()
    }

    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.hess_pattern.clone())
    }

    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        for (p, out) in y.iter_mut().enumerate() {
            let len = self.pairs[p].len;
            *out = len * (self.sol(s, p)?.alpha - 1.0)
                + if self.elastic { x[self.nq + p] } else { 0.0 };
        }
        Ok(())
    }

    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        let mut k = 0;
        for (p, layout) in self.pairs.iter().enumerate() {
            let g = layout.len * self.sol(s, p)?.gradient;
            self.theta_jacobian(s, layout)?;
            for &v in &layout.q {
                values[k] = (0..24).map(|r| g[r] * s.jt[(r, v)]).sum();
                k += 1;
            }
            if self.elastic {
                values[k] = 1.0;
                k += 1;
            }
        }
        Ok(())
    }

    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        values.fill(0.0);
        for (p, layout) in self.pairs.iter().enumerate() {
            if lambda[p] == 0.0 {
                continue;
            }
            let z = self.sol(s, p)?.z;
            let sol = self.query(s, layout, Some(&z), true)?;
            let (g, h) = match sol.hessian {
                Some(h) => (layout.len * sol.gradient, layout.len * h),
                None => return Err(EvalError::new("minimum scaling: no Hessian")),
            };
            self.theta_jacobian(s, layout)?;
            // J^T H J over the pair's variables.
            let q = &layout.q;
            let jq = DMatrix::from_fn(24, q.len(), |r, c| s.jt[(r, q[c])]);
            let mut hq = jq.transpose() * DMatrix::from_fn(24, 24, |r, c| h[(r, c)]) * &jq;
            // Second-order kinematic terms.
            for (i, &bi) in [layout.a, layout.b].iter().enumerate() {
                let b = &self.bodies[bi];
                for j in 0..3 {
                    let o = 12 * i + 3 * j;
                    let w = Vector3::new(g[o], g[o + 1], g[o + 2]);
                    let dir = Vector3::ith(j, 1.0);
                    self.model
                        .direction_hessian_contraction(&s.ws, b.link, &dir, &w, &mut s.hess_n)
                        .map_err(kin)?;
                    add_sub(&mut hq, &s.hess_n, q);
                }
                let o = 12 * i + 9;
                let w = Vector3::new(g[o], g[o + 1], g[o + 2]);
                let c: Point3<f64> = b.polytope().interior_point();
                self.model
                    .point_hessian_contraction(&s.ws, b.link, &c, &w, &mut s.hess_n)
                    .map_err(kin)?;
                add_sub(&mut hq, &s.hess_n, q);
            }
            let pos = |v: usize| q.binary_search(&v).expect("pair variable");
            for (&(r, c), &slot) in layout.hess.iter().zip(&layout.hess_slots) {
                values[slot] += lambda[p] * hq[(pos(r), pos(c))];
            }
        }
        Ok(())
    }
}

/// `hq += full[q, q]`.
fn add_sub(hq: &mut DMatrix<f64>, full: &DMatrix<f64>, q: &[usize]) {
    for (r, &v) in q.iter().enumerate() {
        for (c, &w) in q.iter().enumerate() {
            hq[(r, c)] += full[(v, w)];
        }
    }
}
