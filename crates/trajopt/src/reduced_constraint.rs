//! The MOTT conditions as a differentiable distance query (bi-level, smooth):
//! for every pair at one knot, `phi(q)` is found by the dedicated MOTT solver
//! ([`mott_geometry::MottSolver`], warm-started from the previous
//! evaluation, moved to first order by `dz/dq` when the solver's last
//! Jacobian was taken there), and its derivatives follow from the implicit
//! function theorem on the full-rank conditions `F(q, z) = 0`:
//!
//! ```text
//!   nu = -J_z^{-T} e_phi
//!   d phi / dq   = nu^T J_q
//!   d2 phi / dq2 = Z^T (d2 (nu . F)) Z,    Z = [I; -J_z^{-1} J_q]
//! ```
//!
//! with `J_q`, `J_z` and the Hessian of `nu . F` from the single-level
//! evaluator ([`crate::mott_constraint::KnotMott`]). Unlike the
//! minimum-scaling baseline ([`crate::dcol_constraint`]), `phi` is a smooth
//! (C2) function of the configuration, because the bodies are smooth. The
//! outer program has only the configurations (and slacks) as unknowns.

use crate::bodies::CollisionBody;
use crate::mott_constraint::{KnotMott, MottForm, negative_part};
use mott_geometry::{MottSolution, MottSolver};
use mott_kinematics::Model;
use mott_program::{EvalError, Evaluator};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use std::sync::{Arc, Mutex};

/// First-order facts of one pair at one configuration.
struct FirstOrder {
    /// The pair's variables.
    vars: Vec<usize>,
    /// `d phi / dq` over `vars`.
    grad: DVector<f64>,
    /// `nu = -J_z^{-T} e_phi`.
    nu: DVector<f64>,
    /// `dz / dq` (12 x vars).
    dz: DMatrix<f64>,
}

struct Cache {
    q: Vec<f64>,
    fresh: bool,
    solutions: Vec<Option<MottSolution>>,
    /// Each pair's first-order facts at `q`, once computed: the solver asks
    /// for the Jacobian and then the Hessian at the same point, and both
    /// need them.
    first: Vec<Option<FirstOrder>>,
}

/// The smooth MOTT offsets `phi_p(q)` of some pairs at one knot. See the
/// module docs.
pub struct KnotMottReduced {
    mott: KnotMott,
    pairs: Vec<(usize, usize)>,
    nq: usize,
    elastic: bool,
    jac_pattern: Vec<(usize, usize)>,
    hess_pattern: Vec<(usize, usize)>,
    /// For each pair, its variables and, for each lower entry of its
    /// `q x q` block, the slot in `hess_pattern`.
    hess_slots: Vec<Vec<(usize, usize, usize)>>,
    solver: MottSolver,
    /// It offers a Hessian convexification
    /// ([`KnotMottReduced::with_convexification`]).
    convexify: bool,
    cache: Mutex<Cache>,
}

impl KnotMottReduced {
    /// The evaluator for `pairs`; with `elastic`, one slack per pair follows
    /// `q` in the inputs and is added to the output.
    pub fn new(
        model: Arc<Model>,
        bodies: Arc<Vec<CollisionBody>>,
        pairs: &[(usize, usize)],
        elastic: bool,
    ) -> Self {
        let nq = model.num_variables();
        let mut jac_pattern = Vec::new();
        let mut entries: Vec<Vec<(usize, usize)>> = Vec::new();
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let mut q = model.chain_variables(bodies[a].link);
            q.extend(model.chain_variables(bodies[b].link));
            q.sort_unstable();
            q.dedup();
            jac_pattern.extend(q.iter().map(|&v| (p, v)));
            if elastic {
                jac_pattern.push((p, nq + p));
            }
            entries.push(
                q.iter()
                    .flat_map(|&r| q.iter().filter(move |&&c| c <= r).map(move |&c| (r, c)))
                    .collect(),
            );
        }
        let mut hess_pattern: Vec<(usize, usize)> = entries.iter().flatten().copied().collect();
        hess_pattern.sort_unstable();
        hess_pattern.dedup();
        let hess_slots = entries
            .iter()
            .map(|e| {
                e.iter()
                    .map(|&(r, c)| {
                        (
                            r,
                            c,
                            hess_pattern.binary_search(&(r, c)).expect("in pattern"),
                        )
                    })
                    .collect()
            })
            .collect();
        let mott = KnotMott::new(model, bodies, pairs, MottForm::Full);
        Self {
            mott,
            pairs: pairs.to_vec(),
            nq,
            elastic,
            jac_pattern,
            hess_pattern,
            hess_slots,
            solver: MottSolver::default(),
            convexify: false,
            cache: Mutex::new(Cache {
                q: vec![f64::NAN; nq],
                fresh: false,
                solutions: vec![None; pairs.len()],
                first: (0..pairs.len()).map(|_| None).collect(),
            }),
        }
    }

    /// With `on`, the evaluator offers a Hessian convexification
    /// ([`Evaluator::hessian_convexification`]): per pair, the term that
    /// makes `lambda_p` times the Hessian of `phi_p(q)` positive
    /// semidefinite.
    pub fn with_convexification(mut self, on: bool) -> Self {
        self.convexify = on;
        self
    }

    /// Solves every pair's MOTT conditions at `q` (warm-started), unless
    /// cached; returns the unknowns of every pair.
    fn solve(&self, q: &[f64]) -> Result<Vec<mott_geometry::mott::FullUnknowns>, EvalError> {
        let mut c = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if !(c.fresh && c.q.as_slice() == q) {
            let fresh = c.fresh;
            c.fresh = false;
            let facts: Vec<Option<FirstOrder>> = c.first.iter_mut().map(Option::take).collect();
            for (p, facts) in facts.iter().enumerate() {
                let (pa, pb) = self.mott.pair_poses(q, p)?;
                let (a, b) = self.pairs[p];
                let bodies = self.mott.bodies();
                // The last solution, moved to first order when its facts
                // were computed there (at the solver's iterate, whose
                // Jacobian it asked for; the line search's first trial
                // point lies along a step from there). Keeping the
                // iterate's facts for the backtracking trial points too
                // measured the same (bookshelf with `mott-bilevel`: 2.965 G
                // instructions against 2.938 G).
                let mut warm = c.solutions[p];
                if let (true, Some(w), Some(f)) = (fresh, warm.as_mut(), facts) {
                    *w = predicted(w, f, &c.q, q);
                }
                let s = crate::bodies::mott_query(
                    &self.solver,
                    &bodies[a],
                    &pa,
                    &bodies[b],
                    &pb,
                    warm.as_ref(),
                )
                .map_err(|e| {
                    EvalError::new(format!(
                        "MOTT query of `{}`-`{}`: {e}",
                        bodies[a].name, bodies[b].name
                    ))
                })?;
                c.solutions[p] = Some(s);
            }
            c.q.copy_from_slice(q);
            c.fresh = true;
        }
        Ok(c.solutions
            .iter()
            .map(|s| s.expect("solved").unknowns)
            .collect())
    }

    /// Calls `f` with pair `p`'s first-order facts at `q` (where its
    /// unknowns are `z`, the solution of [`Self::solve`] at `q`), computed
    /// once per configuration.
    fn with_first_order<T>(
        &self,
        q: &[f64],
        p: usize,
        z: &mott_geometry::mott::FullUnknowns,
        f: impl FnOnce(&FirstOrder) -> T,
    ) -> Result<T, EvalError> {
        let mut c = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if !(c.fresh && c.q.as_slice() == q) {
            // Not the cached configuration: nothing to keep.
            drop(c);
            return Ok(f(&self.first_order(q, p, z)?));
        }
        if c.first[p].is_none() {
            c.first[p] = Some(self.first_order(q, p, z)?);
        }
        Ok(f(c.first[p].as_ref().expect("just computed")))
    }

    /// `phi_p`'s gradient over the pair's variables, `nu` and `dz/dq`.
    fn first_order(
        &self,
        q: &[f64],
        p: usize,
        z: &mott_geometry::mott::FullUnknowns,
    ) -> Result<FirstOrder, EvalError> {
        let zp = z.to_vector();
        // J_q, and J_z as a fixed-size matrix (the same LU arithmetic as a
        // dynamic one, without its allocations and index arithmetic).
        let (vars, jq, jz) = self
            .mott
            .with_pair_jacobian(q, p, zp.as_slice(), |vars, jac| {
                let nqc = vars.len();
                let jq = DMatrix::from_fn(jac.nrows(), nqc, |r, c| jac[(r, c)]);
                let jz = SMatrix::<f64, 12, 12>::from_fn(|r, c| jac[(r, nqc + c)]);
                (vars.to_vec(), jq, jz)
            })?;
        let mut e = SVector::<f64, 12>::zeros();
        e[MottForm::PHI] = 1.0;
        let lambda = mott_geometry::dense::lu_solve_transpose(&jz, &e)
            .ok_or_else(|| EvalError::new("singular MOTT conditions (flat contact?)"))?;
        let nu = DVector::from_column_slice((-lambda).as_slice());
        let grad = jq.transpose() * &nu;
        // dz/dq = -J_z^{-1} J_q
        let dz = -jz
            .lu()
            .solve(&jq)
            .ok_or_else(|| EvalError::new("singular MOTT conditions"))?;
        Ok(FirstOrder { vars, grad, nu, dz })
    }
}

/// The warm start at `q` predicted from the solution `s` at `q0` to first
/// order: `z + (dz/dq) (q - q0)`, with `dz/dq` from `f`, the first-order
/// facts at `q0`. The prediction is only a start: the MOTT solver's Newton
/// iterations (and its fallbacks) decide the solution. A prediction that
/// is not finite, or whose direction vanishes, is `s` itself.
fn predicted(s: &MottSolution, f: &FirstOrder, q0: &[f64], q: &[f64]) -> MottSolution {
    let dq = DVector::from_iterator(f.vars.len(), f.vars.iter().map(|&v| q[v] - q0[v]));
    let step = &f.dz * dq;
    let mut z = s.unknowns.to_vector();
    for (zi, si) in z.iter_mut().zip(step.iter()) {
        *zi += si;
    }
    let u = mott_geometry::mott::FullUnknowns::from_vector(&z);
    let norm = u.a.norm();
    let mut w = *s;
    if norm > 0.0 && z.iter().all(|v| v.is_finite()) {
        w.unknowns = u;
        w.normal = u.a / norm;
    }
    w
}

impl Evaluator for KnotMottReduced {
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
        let q = &x[..self.nq];
        let zs = self.solve(q)?;
        for (p, z) in zs.iter().enumerate() {
            y[p] = z.phi + if self.elastic { x[self.nq + p] } else { 0.0 };
        }
        Ok(())
    }

    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let q = &x[..self.nq];
        let zs = self.solve(q)?;
        let mut k = 0;
        for (p, z) in zs.iter().enumerate() {
            self.with_first_order(q, p, z, |fo| {
                for g in fo.grad.iter() {
                    values[k] = *g;
                    k += 1;
                }
            })?;
            if self.elastic {
                values[k] = 1.0;
                k += 1;
            }
        }
        Ok(())
    }

    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.hessian_values(x, lambda, values, false)
    }

    fn has_hessian_convexification(&self) -> bool {
        self.convexify
    }

    /// Per pair, the term that makes `lambda_p` times the Hessian of
    /// `phi_p(q)` positive semidefinite: `V diag(max(-d, 0)) V^T` for
    /// that Hessian `V diag(d) V^T`.
    fn hessian_convexification(
        &self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.hessian_values(x, lambda, values, true)
    }
}

impl KnotMottReduced {
    /// The Hessian of `lambda . phi(q)`; with `convexify`, the terms that
    /// make each pair's block positive semidefinite instead.
    fn hessian_values(
        &self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
        convexify: bool,
    ) -> Result<(), EvalError> {
        let q = &x[..self.nq];
        let zs = self.solve(q)?;
        values.fill(0.0);
        let nr = MottForm::Full.rows();
        for (p, z) in zs.iter().enumerate() {
            if lambda[p] == 0.0 {
                continue;
            }
            // The cached first-order facts are used in place (under the
            // cache's lock; the single-level evaluator has its own).
            self.with_first_order(q, p, z, |fo| -> Result<(), EvalError> {
                let nqc = fo.vars.len();
                // Hessian of (lambda_p nu) . F over (q_p, z_p).
                let mut l = vec![0.0; nr];
                for (r, lr) in l.iter_mut().enumerate() {
                    *lr = lambda[p] * fo.nu[r];
                }
                let zp = z.to_vector();
                let h = self
                    .mott
                    .with_pair_hessian(q, p, zp.as_slice(), &l, |lower| {
                        DMatrix::from_fn(lower.nrows(), lower.ncols(), |r, c| {
                            if r >= c { lower[(r, c)] } else { lower[(c, r)] }
                        })
                    })?;
                // Z = [I; dz]
                let mut zmat = DMatrix::zeros(nqc + 12, nqc);
                for i in 0..nqc {
                    zmat[(i, i)] = 1.0;
                }
                zmat.rows_mut(nqc, 12).copy_from(&fo.dz);
                let red = zmat.transpose() * h * &zmat;
                let red = if convexify { negative_part(&red) } else { red };
                let pos = |v: usize| fo.vars.binary_search(&v).expect("pair variable");
                for &(r, c, slot) in &self.hess_slots[p] {
                    values[slot] += red[(pos(r), pos(c))];
                }
                Ok(())
            })??;
        }
        Ok(())
    }
}
