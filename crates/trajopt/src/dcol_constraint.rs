//! The bi-level baseline (DCOL-style minimum scaling): for every pair at
//! one knot, the smallest uniform scaling `alpha` of both exact polytopes
//! about their centres at which they touch, solved as an LP inside every
//! evaluation, `phi = alpha - 1`.
//!
//! With facet rows `A_k u <= b_k` in the link frame, centre `c` (the
//! polytope's interior point) and `bt_k = b_k - A_k c > 0`, body `B` scaled
//! by `alpha` is `{x : n_k . (x - p) <= alpha bt_k}` with world normals
//! `n_k = R A_k` and world centre `p = R c + t`. The LP
//!
//! ```text
//!   min alpha   s.t.   n_k . x - alpha bt_k <= n_k . p_{B(k)}   (all facets of both bodies)
//! ```
//!
//! is solved by `mott_geometry`'s dedicated simplex (clarabel as the
//! fallback). At its vertex solution four rows are active and `(x, alpha)`
//! solves their 4 x 4 system `M(n) w = r(n, p)`: `alpha` is then a smooth
//! function of the 18 world quantities `zeta = (n_1..n_4, p_a, p_b)`,
//! differentiated exactly by dual numbers (`num-dual`), and chained to the
//! joint values with the kinematic Jacobians and Hessian contractions:
//!
//! ```text
//!   d alpha / dq   = sum_k (d alpha / d n_k) J_dir(A_k) + sum_B (d alpha / d p_B) J_point(c_B)
//!   d2 alpha / dq2 = J_zeta^T H_zeta J_zeta + sum_k S_dir(A_k, d alpha / d n_k) + sum_B S_point(c_B, d alpha / d p_B)
//! ```
//!
//! These derivatives are those of the active-set piece: exact where the LP
//! solution is non-degenerate, one-sided where the active set changes.

use crate::bodies::CollisionBody;
use mott_geometry::small_lp::solve_small_lp;
use mott_geometry::{Polytope, Pose};
use mott_kinematics::{LinkId, Model, Workspace};
use mott_program::{EvalError, Evaluator};
use nalgebra::{
    DMatrix, Matrix3xX, Matrix4, Point3, RealField, SMatrix, SVector, Vector3, Vector4,
};
use num_dual::{Dual2SVec64, DualSVec64};
use std::sync::{Arc, Mutex};

/// The active rows of a pair's LP: `(body 0 = a / 1 = b, facet)`.
type Active = [(usize, usize); 4];

#[derive(Debug, Clone)]
struct PairLayout {
    a: usize,
    b: usize,
    q: Vec<usize>,
    hess: Vec<(usize, usize)>,
    hess_slots: Vec<usize>,
}

#[derive(Debug, Clone, Copy)]
struct PairLp {
    alpha: f64,
    active: Active,
}

struct Scratch {
    ws: Workspace,
    q: Vec<f64>,
    fresh: bool,
    lp: Vec<Option<PairLp>>,
    jac3: Matrix3xX<f64>,
    jz: DMatrix<f64>,
    hess_n: DMatrix<f64>,
    rows: Vec<Vector4<f64>>,
    rhs: Vec<f64>,
    who: Vec<(usize, usize)>,
}

/// The minimum-scaling offsets `alpha - 1` of some pairs at one knot. See
/// the module docs.
pub struct KnotDcol {
    model: Arc<Model>,
    bodies: Arc<Vec<CollisionBody>>,
    nq: usize,
    /// With elastic slacks: inputs `[q, s]`, outputs `alpha - 1 + s`.
    elastic: bool,
    pairs: Vec<PairLayout>,
    jac_pattern: Vec<(usize, usize)>,
    hess_pattern: Vec<(usize, usize)>,
    scratch: Mutex<Scratch>,
}

/// `alpha` from the active rows: `normals` (world), `centres` (world, the
/// centre of the body each row belongs to), `bt`.
fn alpha_of<T: RealField + Copy + From<f64>>(
    zeta: &SVector<T, 18>,
    active: &Active,
    bt: &[f64; 4],
) -> T {
    let pa = Vector3::new(zeta[12], zeta[13], zeta[14]);
    let pb = Vector3::new(zeta[15], zeta[16], zeta[17]);
    let mut m = Matrix4::<T>::zeros();
    let mut rhs = Vector4::<T>::zeros();
    for (r, &(body, _)) in active.iter().enumerate() {
        let n = Vector3::new(zeta[3 * r], zeta[3 * r + 1], zeta[3 * r + 2]);
        for c in 0..3 {
            m[(r, c)] = n[c];
        }
        m[(r, 3)] = T::from(-bt[r]);
        rhs[r] = n.dot(if body == 0 { &pa } else { &pb });
    }
    match m.lu().solve(&rhs) {
        Some(w) => w[3],
        None => T::from(f64::NAN),
    }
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
    /// `q` in the inputs and is added to the output (`alpha_p - 1 + s_p`),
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
            layouts.push(PairLayout {
                a,
                b,
                q,
                hess,
                hess_slots: Vec::new(),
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
            lp: vec![None; pairs.len()],
            jac3: Matrix3xX::zeros(nq),
            jz: DMatrix::zeros(18, nq),
            hess_n: DMatrix::zeros(nq, nq),
            rows: Vec::new(),
            rhs: Vec::new(),
            who: Vec::new(),
        };
        Self {
            model,
            bodies,
            nq,
            elastic,
            pairs: layouts,
            jac_pattern,
            hess_pattern: hess_entries,
            scratch: Mutex::new(scratch),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Scratch> {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Forward kinematics and every pair's LP at `q`, unless cached.
    fn update(&self, s: &mut Scratch, q: &[f64]) -> Result<(), EvalError> {
        if s.fresh && s.q.as_slice() == q {
            return Ok(());
        }
        s.fresh = false;
        self.model
            .update(&mut s.ws, q)
            .map_err(|e| EvalError::new(e.to_string()))?;
        for (p, layout) in self.pairs.iter().enumerate() {
            s.lp[p] = Some(self.solve_lp(s, layout)?);
        }
        s.q.copy_from_slice(q);
        s.fresh = true;
        Ok(())
    }

    fn solve_lp(&self, s: &mut Scratch, layout: &PairLayout) -> Result<PairLp, EvalError> {
        s.rows.clear();
        s.rhs.clear();
        s.who.clear();
        for (body, &bi) in [layout.a, layout.b].iter().enumerate() {
            let b = &self.bodies[bi];
            let t = s.ws.pose(b.link);
            let poly = b.polytope();
            let c = poly.interior_point().coords;
            let centre = t.rotation * c + t.translation;
            for (k, (a, off)) in poly.normals().iter().zip(poly.offsets()).enumerate() {
                let n = t.rotation * a;
                s.rows.push(Vector4::new(n.x, n.y, n.z, -(off - a.dot(&c))));
                s.rhs.push(n.dot(&centre));
                s.who.push((body, k));
            }
        }
        let sol = solve_small_lp(&Vector4::new(0.0, 0.0, 0.0, 1.0), &s.rows, &s.rhs);
        let active = match sol {
            Some(sol) => sol.active.map(|r| s.who[r]),
            None => self.clarabel_active(s, layout)?,
        };
        let alpha = self.alpha(s, layout, &active);
        if !alpha.is_finite() {
            return Err(EvalError::new(format!(
                "minimum-scaling LP of `{}`-`{}`: degenerate active set",
                self.bodies[layout.a].name, self.bodies[layout.b].name
            )));
        }
        Ok(PairLp { alpha, active })
    }

    /// Fallback: solve with clarabel and take the four rows of least slack.
    fn clarabel_active(&self, s: &Scratch, layout: &PairLayout) -> Result<Active, EvalError> {
        let (ba, bb) = (&self.bodies[layout.a], &self.bodies[layout.b]);
        let pose = |link: LinkId| {
            let t = s.ws.pose(link);
            Pose::new(
                nalgebra::Rotation3::from_matrix_unchecked(t.rotation),
                t.translation,
            )
        };
        let (alpha, x) = mott_geometry::min_scaling::min_scaling_clarabel(
            ba.polytope(),
            &pose(ba.link),
            bb.polytope(),
            &pose(bb.link),
        )
        .map_err(|e| {
            EvalError::new(format!(
                "minimum-scaling LP of `{}`-`{}`: {e}",
                ba.name, bb.name
            ))
        })?;
        let w = Vector4::new(x.x, x.y, x.z, alpha);
        let mut slack: Vec<(f64, usize)> = s
            .rows
            .iter()
            .zip(&s.rhs)
            .enumerate()
            .map(|(k, (g, h))| ((h - g.dot(&w)).abs(), k))
            .collect();
        slack.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok([
            s.who[slack[0].1],
            s.who[slack[1].1],
            s.who[slack[2].1],
            s.who[slack[3].1],
        ])
    }

    /// The 18 world quantities of the active set, and `bt`.
    fn zeta(
        &self,
        s: &Scratch,
        layout: &PairLayout,
        active: &Active,
    ) -> (SVector<f64, 18>, [f64; 4]) {
        let mut z = SVector::<f64, 18>::zeros();
        let mut bt = [0.0; 4];
        let bodies = [layout.a, layout.b];
        for (r, &(body, k)) in active.iter().enumerate() {
            let b = &self.bodies[bodies[body]];
            let poly: &Polytope = b.polytope();
            let n = s.ws.pose(b.link).rotation * poly.normals()[k];
            z.fixed_rows_mut::<3>(3 * r).copy_from(&n);
            bt[r] = poly.offsets()[k] - poly.normals()[k].dot(&poly.interior_point().coords);
        }
        for (i, &bi) in bodies.iter().enumerate() {
            let b = &self.bodies[bi];
            let t = s.ws.pose(b.link);
            let centre = t.rotation * b.polytope().interior_point().coords + t.translation;
            z.fixed_rows_mut::<3>(12 + 3 * i).copy_from(&centre);
        }
        (z, bt)
    }

    fn alpha(&self, s: &Scratch, layout: &PairLayout, active: &Active) -> f64 {
        let (z, bt) = self.zeta(s, layout, active);
        alpha_of(&z, active, &bt)
    }

    /// `J_zeta` (18 x n) of the active set into `s.jz`.
    fn zeta_jacobian(
        &self,
        s: &mut Scratch,
        layout: &PairLayout,
        active: &Active,
    ) -> Result<(), EvalError> {
        let bodies = [layout.a, layout.b];
        s.jz.fill(0.0);
        for (r, &(body, k)) in active.iter().enumerate() {
            let b = &self.bodies[bodies[body]];
            let dir = b.polytope().normals()[k];
            self.model
                .direction_jacobian(&s.ws, b.link, &dir, &mut s.jac3)
                .map_err(kin)?;
            s.jz.rows_mut(3 * r, 3).copy_from(&s.jac3);
        }
        for (i, &bi) in bodies.iter().enumerate() {
            let b = &self.bodies[bi];
            let c = b.polytope().interior_point();
            self.model
                .point_jacobian(&s.ws, b.link, &c, &mut s.jac3)
                .map_err(kin)?;
            s.jz.rows_mut(12 + 3 * i, 3).copy_from(&s.jac3);
        }
        Ok(())
    }

    /// The LP solution of pair `p` at the last update (for reports).
    fn lp(&self, s: &Scratch, p: usize) -> Result<PairLp, EvalError> {
        s.lp[p].ok_or_else(|| EvalError::new("minimum-scaling LP not solved"))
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
            *out = self.lp(s, p)?.alpha - 1.0 + if self.elastic { x[self.nq + p] } else { 0.0 };
        }
        Ok(())
    }

    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        let mut k = 0;
        for (p, layout) in self.pairs.iter().enumerate() {
            let lp = self.lp(s, p)?;
            let (z, bt) = self.zeta(s, layout, &lp.active);
            let (_, g) = num_dual::gradient(
                |z: SVector<DualSVec64<18>, 18>| alpha_of(&z, &lp.active, &bt),
                &z,
            );
            self.zeta_jacobian(s, layout, &lp.active)?;
            for &v in &layout.q {
                values[k] = (0..18).map(|r| g[r] * s.jz[(r, v)]).sum();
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
        let bodies_of = |layout: &PairLayout| [layout.a, layout.b];
        for (p, layout) in self.pairs.iter().enumerate() {
            if lambda[p] == 0.0 {
                continue;
            }
            let lp = self.lp(s, p)?;
            let (z, bt) = self.zeta(s, layout, &lp.active);
            let (_, g, h): (f64, SVector<f64, 18>, SMatrix<f64, 18, 18>) = num_dual::hessian(
                |z: SVector<Dual2SVec64<18>, 18>| alpha_of(&z, &lp.active, &bt),
                &z,
            );
            self.zeta_jacobian(s, layout, &lp.active)?;
            // J^T H J over the pair's variables.
            let q = &layout.q;
            let jq = DMatrix::from_fn(18, q.len(), |r, c| s.jz[(r, q[c])]);
            let mut hq = jq.transpose() * DMatrix::from_fn(18, 18, |r, c| h[(r, c)]) * &jq;
            // Second-order kinematic terms.
            let bodies = bodies_of(layout);
            for (r, &(body, k)) in lp.active.iter().enumerate() {
                let b = &self.bodies[bodies[body]];
                let w = Vector3::new(g[3 * r], g[3 * r + 1], g[3 * r + 2]);
                let dir = b.polytope().normals()[k];
                self.model
                    .direction_hessian_contraction(&s.ws, b.link, &dir, &w, &mut s.hess_n)
                    .map_err(kin)?;
                add_sub(&mut hq, &s.hess_n, q);
            }
            for (i, &bi) in bodies.iter().enumerate() {
                let b = &self.bodies[bi];
                let w = Vector3::new(g[12 + 3 * i], g[13 + 3 * i], g[14 + 3 * i]);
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
