//! The reduced KKT matrix of the interior-point method,
//!
//! ```text
//!   [ W + D_x    J^T  ]
//!   [ J         -D_y  ]
//! ```
//!
//! of order `n + m`: `W` the lower triangle of the Hessian of the
//! Lagrangian (global pattern of the assembly), `J` the constraint
//! Jacobian, `D_x` the primal diagonal (barrier `Sigma` plus
//! regularization), `D_y` the dual diagonal (regularization, plus the
//! eliminated slacks of the inequality rows). Fixed variables and free rows
//! are decoupled (their rows become `+1` and `-1` on the diagonal). The
//! pattern, hence the symbolic factorization, is fixed for the whole solve.

use super::ldl::{Inertia, Ldl};

/// Slot value of a structural entry that is not stored (it touches a fixed
/// variable or a free row).
const DROPPED: usize = usize::MAX;

/// Static regularization of every pivot (removed again by refinement).
const STATIC_REG: f64 = 1e-10;
/// Pivots smaller than this are replaced.
const TINY_PIVOT: f64 = 1e-13;
/// What a tiny pivot is replaced by (with its expected sign).
const PIVOT_REPLACEMENT: f64 = 1e-8;
/// Most refinement steps per solve.
const MAX_REFINE: usize = 8;

/// The KKT matrix, its factorization and the scratch of its solves.
pub(crate) struct Kkt {
    n: usize,
    m: usize,
    ldl: Ldl,
    hess_slot: Vec<usize>,
    jac_slot: Vec<usize>,
    diag: Diagonal,
    norm: f64,
    /// The norm of the spare matrix of the last [`Kkt::factorize_pair`].
    spare_norm: f64,
    /// Iterative refinement stops at this residual ratio
    /// ([`InteriorPointSettings::residual_ratio_max`]).
    ///
    /// [`InteriorPointSettings::residual_ratio_max`]: super::InteriorPointSettings::residual_ratio_max
    refine_target: f64,
    scratch: Vec<f64>,
    resid: Vec<f64>,
    corr: Vec<f64>,
    /// Numeric factorizations done.
    pub factorizations: usize,
    /// Of those, the ones made beside another on the second thread
    /// ([`Kkt::factorize_pair`], [`Kkt::adopt_spare`]).
    pub paired: usize,
    /// Solves done (refinement steps included).
    pub solves: usize,
}

impl Kkt {
    /// The symbolic analysis: the KKT pattern from the Hessian pattern
    /// `(hess_rows, hess_cols)` (lower triangle) and the Jacobian pattern;
    /// the solves refine until the residual ratio is `refine_target`.
    pub(crate) fn new(
        n: usize,
        m: usize,
        hess: (&[usize], &[usize]),
        jac: (&[usize], &[usize]),
        fixed: &[bool],
        free_row: &[bool],
        refine_target: f64,
    ) -> Self {
        let mut entries = Vec::with_capacity(hess.0.len() + jac.0.len());
        let mut kept_h = Vec::with_capacity(hess.0.len());
        for (&r, &c) in hess.0.iter().zip(hess.1) {
            let keep = !fixed[r] && !fixed[c];
            kept_h.push(keep);
            if keep {
                entries.push((r, c));
            }
        }
        let mut kept_j = Vec::with_capacity(jac.0.len());
        for (&r, &c) in jac.0.iter().zip(jac.1) {
            let keep = !fixed[c] && !free_row[r];
            kept_j.push(keep);
            if keep {
                entries.push((n + r, c));
            }
        }
        let primal: Vec<bool> = (0..n + m).map(|i| i < n).collect();
        let (ldl, slots, diag_slot) = Ldl::new(n + m, &entries, &primal);
        let mut it = slots.into_iter();
        let hess_slot = kept_h
            .iter()
            .map(|&k| {
                if k {
                    it.next().unwrap_or(DROPPED)
                } else {
                    DROPPED
                }
            })
            .collect();
        let jac_slot = kept_j
            .iter()
            .map(|&k| {
                if k {
                    it.next().unwrap_or(DROPPED)
                } else {
                    DROPPED
                }
            })
            .collect();
        Self {
            n,
            m,
            ldl,
            hess_slot,
            jac_slot,
            diag: Diagonal {
                n,
                slot: diag_slot,
                fixed: fixed.to_vec(),
                free_row: free_row.to_vec(),
                base: vec![0.0; n + m],
                offdiag_norm: 0.0,
            },
            norm: 1.0,
            spare_norm: 1.0,
            refine_target,
            scratch: vec![0.0; 2 * (n + m)],
            resid: vec![0.0; n + m],
            corr: vec![0.0; n + m],
            factorizations: 0,
            paired: 0,
            solves: 0,
        }
    }

    /// Nonzeros of the factor `L`.
    pub(crate) fn factor_nnz(&self) -> usize {
        self.ldl.factor_nnz()
    }

    /// Writes the matrix: `hess` the Hessian values (`None`: zero), `jac`
    /// the Jacobian values, `diag_x` (length `n`) and `diag_y` (length `m`,
    /// the dual block is `-diag_y`).
    pub(crate) fn assemble(
        &mut self,
        hess: Option<&[f64]>,
        jac: &[f64],
        diag_x: &[f64],
        diag_y: &[f64],
    ) {
        let v = &mut self.ldl.values;
        v.iter_mut().for_each(|x| *x = 0.0);
        if let Some(h) = hess {
            for (&s, &h) in self.hess_slot.iter().zip(h) {
                if s != DROPPED {
                    v[s] += h;
                }
            }
        }
        for (&s, &j) in self.jac_slot.iter().zip(jac) {
            if s != DROPPED {
                v[s] += j;
            }
        }
        for (b, &s) in self.diag.base.iter_mut().zip(&self.diag.slot) {
            *b = std::mem::take(&mut v[s]);
        }
        self.diag.offdiag_norm = max_abs(v);
        self.set_diagonal(diag_x, diag_y);
    }

    /// Rewrites only the diagonal of the last assembly, with new `diag_x`
    /// and `diag_y`: an inertia-correction trial changes nothing else. The
    /// values and the norm are bitwise those of a full [`Kkt::assemble`]
    /// (each diagonal entry is its Hessian part plus the new term, as
    /// there, and a maximum does not depend on the order of its terms).
    pub(crate) fn set_diagonal(&mut self, diag_x: &[f64], diag_y: &[f64]) {
        self.norm = self.diag.write(&mut self.ldl.values, diag_x, diag_y);
    }

    /// Factorizes the assembled matrix; the inertia is `(n, m)` when right.
    pub(crate) fn factorize(&mut self) -> Inertia {
        self.factorizations += 1;
        self.ldl
            .factorize(STATIC_REG, TINY_PIVOT, PIVOT_REPLACEMENT)
    }

    /// Factorizes the assembled matrix, as [`Kkt::factorize`], and at the
    /// same time, on the evaluations' second thread, the same matrix with
    /// the diagonal `diag_x`, `diag_y` (the next trial of an inertia
    /// correction) into a spare factorization that [`Kkt::adopt_spare`]
    /// makes current. Returns both inertias; `None`, with nothing
    /// factorized, when that thread is not awake (a job handed to it
    /// would start late). The spare is bitwise the factorization that
    /// [`Kkt::set_diagonal`] and [`Kkt::factorize`] would make.
    pub(crate) fn factorize_pair(
        &mut self,
        diag_x: &[f64],
        diag_y: &[f64],
    ) -> Option<(Inertia, Inertia)> {
        let pool = crate::eval_thread::awake_pool()?;
        self.factorizations += 1;
        let diag = &self.diag;
        let (first, second, norm) =
            self.ldl
                .factorize_pair((STATIC_REG, TINY_PIVOT, PIVOT_REPLACEMENT), pool, |v| {
                    diag.write(v, diag_x, diag_y)
                });
        self.spare_norm = norm;
        Some((first, second))
    }

    /// Makes the spare factorization of the last [`Kkt::factorize_pair`]
    /// current (it counts as one more factorization).
    pub(crate) fn adopt_spare(&mut self) {
        self.ldl.adopt_spare();
        std::mem::swap(&mut self.norm, &mut self.spare_norm);
        self.factorizations += 1;
        self.paired += 1;
    }

    /// True when `inertia` is that of a KKT matrix whose primal block is
    /// positive definite on the null space of `J`.
    pub(crate) fn inertia_is_right(&self, inertia: Inertia) -> bool {
        inertia.positive == self.n && inertia.negative == self.m
    }

    /// Solves `K sol = rhs` with iterative refinement against the assembled
    /// (unregularized) matrix. Returns the final residual ratio
    /// `|r| / (|rhs| + |K| |sol|)` (max norms).
    pub(crate) fn solve(&mut self, rhs: &[f64], sol: &mut [f64]) -> f64 {
        sol.copy_from_slice(rhs);
        self.ldl.solve(sol);
        self.solves += 1;
        let rhs_norm = max_abs(rhs);
        let mut ratio = self.residual(rhs, sol, rhs_norm);
        for _ in 0..MAX_REFINE {
            if ratio <= self.refine_target || !ratio.is_finite() {
                break;
            }
            self.corr.copy_from_slice(&self.resid);
            self.ldl.solve(&mut self.corr);
            self.solves += 1;
            for (s, &c) in sol.iter_mut().zip(&self.corr) {
                *s += c;
            }
            let new_ratio = self.residual(rhs, sol, rhs_norm);
            if new_ratio.is_nan() || new_ratio >= ratio {
                // Refinement made it worse: keep the previous solution.
                for (s, &c) in sol.iter_mut().zip(&self.corr) {
                    *s -= c;
                }
                break;
            }
            let stagnates = new_ratio > 0.5 * ratio;
            ratio = new_ratio;
            if stagnates {
                break;
            }
        }
        ratio
    }

    /// Writes `rhs - K sol` into `resid` and returns the residual ratio.
    fn residual(&mut self, rhs: &[f64], sol: &[f64], rhs_norm: f64) -> f64 {
        self.ldl.multiply(sol, &mut self.resid, &mut self.scratch);
        for (r, &b) in self.resid.iter_mut().zip(rhs) {
            *r = b - *r;
        }
        let ratio = max_abs(&self.resid) / (rhs_norm + self.norm * max_abs(sol) + 1e-300);
        if ratio.is_nan() { f64::INFINITY } else { ratio }
    }
}

/// Where the diagonal of the KKT matrix is, and what the last full
/// assembly put there before the diagonal terms.
struct Diagonal {
    n: usize,
    /// The slot of each diagonal entry (primal rows, then dual rows).
    slot: Vec<usize>,
    fixed: Vec<bool>,
    free_row: Vec<bool>,
    /// Each diagonal slot's value before `diag_x` / `diag_y` were added
    /// (the Hessian's diagonal; zero on the dual rows).
    base: Vec<f64>,
    /// The largest off-diagonal magnitude of the last full assembly.
    offdiag_norm: f64,
}

impl Diagonal {
    /// Writes the diagonal with the terms `diag_x`, `diag_y` into the
    /// values `v` of the last full assembly and returns the matrix norm:
    /// bitwise what a full assembly writes (each entry is its Hessian part
    /// plus the new term, as there, and a maximum does not depend on the
    /// order of its terms).
    fn write(&self, v: &mut [f64], diag_x: &[f64], diag_y: &[f64]) -> f64 {
        let (base_x, base_y) = self.base.split_at(self.n);
        let (slot_x, slot_y) = self.slot.split_at(self.n);
        let mut norm = self.offdiag_norm;
        let primal = base_x.iter().zip(slot_x).zip(&self.fixed).zip(diag_x);
        for (((&b, &s), &fixed), &dx) in primal {
            v[s] = b + if fixed { 1.0 } else { dx };
            norm = norm.max(v[s].abs());
        }
        let dual = base_y.iter().zip(slot_y).zip(&self.free_row).zip(diag_y);
        for (((&b, &s), &free), &dy) in dual {
            v[s] = b - if free { 1.0 } else { dy };
            norm = norm.max(v[s].abs());
        }
        norm.max(1e-300)
    }
}

/// Largest magnitude of a vector (0 for an empty one; NaN entries are
/// ignored, as by `f64::max`).
pub(crate) fn max_abs(v: &[f64]) -> f64 {
    // Four running maxima instead of one chain of dependent `max`es: the
    // same result (`max` is exact and ignores NaN in any order), in a
    // quarter of the latency.
    let mut m = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (mk, x) in m.iter_mut().zip(c) {
            *mk = mk.max(x.abs());
        }
    }
    for x in rest {
        m[0] = m[0].max(x.abs());
    }
    m[0].max(m[1]).max(m[2].max(m[3]))
}

#[cfg(test)]
mod tests {
    use super::{Kkt, max_abs};

    /// The KKT matrix of a small test pattern: `fixed.len()` variables,
    /// `free.len()` rows, the Hessian and Jacobian patterns `(rows, cols)`.
    fn small(
        hess: &(Vec<usize>, Vec<usize>),
        jac: &(Vec<usize>, Vec<usize>),
        fixed: &[bool],
        free: &[bool],
    ) -> Kkt {
        let (n, m) = (fixed.len(), free.len());
        Kkt::new(
            n,
            m,
            (&hess.0, &hess.1),
            (&jac.0, &jac.1),
            fixed,
            free,
            1e-10,
        )
    }

    /// Rewriting only the diagonal gives bitwise the values and the norm
    /// of a full assembly with the new diagonal: a Hessian with a
    /// duplicated diagonal entry and an off-diagonal one, a fixed
    /// variable, a free row, and diagonals whose terms dominate the norm
    /// or not.
    #[test]
    fn set_diagonal_is_a_full_assembly() {
        // n = 3 (variable 1 fixed), m = 2 (row 1 free).
        let hess = (vec![0, 0, 2, 2, 1], vec![0, 0, 0, 2, 1]);
        let jac = (vec![0, 0, 1, 1], vec![0, 2, 1, 2]);
        let (fixed, free) = ([false, true, false], [false, true]);
        let h = [0.1, 0.2 + 1e-17, -3.0, 0.7, 5.0];
        let j = [1.5, -2.5, 4.0, 0.3];
        let kkt = || small(&hess, &jac, &fixed, &free);
        let diags = [
            ([1e-3, 2.0, 0.3], [1e-8, 0.0]),
            ([7.0, 0.0, 1e3], [0.5, 2.0]),
            ([1e-20, 1.0, 0.0], [0.0, 0.0]),
        ];
        let mut rewritten = kkt();
        rewritten.assemble(Some(&h), &j, &diags[0].0, &diags[0].1);
        for (dx, dy) in &diags {
            let mut full = kkt();
            full.assemble(Some(&h), &j, dx, dy);
            rewritten.set_diagonal(dx, dy);
            let bits = |k: &Kkt| k.ldl.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&rewritten), bits(&full), "values for {dx:?}, {dy:?}");
            assert_eq!(
                rewritten.norm.to_bits(),
                full.norm.to_bits(),
                "norm for {dx:?}"
            );
        }
    }

    /// A pair of trials on two threads gives bitwise the factorizations,
    /// norms and solves of the two trials one after the other.
    #[test]
    fn a_pair_of_trials_is_the_two_trials_in_turn() {
        let Some(pool) = crate::eval_thread::pool() else {
            return;
        };
        let hess = (vec![0, 1, 1, 2, 3, 3], vec![0, 0, 1, 2, 1, 3]);
        let jac = (vec![0, 0, 1, 1, 1], vec![0, 2, 1, 2, 3]);
        let (fixed, free) = ([false; 4], [false; 2]);
        let h = [-2.0, 0.5, 1.0, -0.3, 0.2, 4.0];
        let j = [1.0, -1.0, 2.0, 0.5, 1.5];
        let kkt = || small(&hess, &jac, &fixed, &free);
        let dy = [1e-8, 1e-8];
        let (a, b) = ([1e-4; 4], [3.0; 4]);
        let mut turns = kkt();
        turns.assemble(Some(&h), &j, &a, &dy);
        let first = turns.factorize();
        turns.set_diagonal(&b, &dy);
        let second = turns.factorize();
        let mut paired = kkt();
        paired.assemble(Some(&h), &j, &a, &dy);
        crate::eval_thread::handing_over(pool);
        let Some((p1, p2)) = paired.factorize_pair(&b, &dy) else {
            // The thread fell asleep before the pair (a very slow machine).
            return;
        };
        assert_eq!((p1, p2), (first, second));
        assert!(
            !paired.inertia_is_right(p1),
            "the first trial has the wrong inertia"
        );
        paired.adopt_spare();
        assert_eq!(paired.norm.to_bits(), turns.norm.to_bits());
        assert_eq!(paired.factorizations, turns.factorizations);
        let rhs = [1.0, -2.0, 0.5, 3.0, 0.25, -1.0];
        let (mut x, mut y) = ([0.0; 6], [0.0; 6]);
        paired.solve(&rhs, &mut x);
        turns.solve(&rhs, &mut y);
        assert_eq!(x, y);
    }

    /// The four-lane maximum is bitwise the one-chain fold, NaN, signed
    /// zeros and every remainder length included.
    #[test]
    fn max_abs_is_the_plain_fold() {
        let plain = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let pool = [
            0.0,
            -0.0,
            1.5,
            -3.25,
            f64::NAN,
            1e-300,
            -7e10,
            f64::INFINITY,
            2.0,
        ];
        for len in 0..=pool.len() {
            for shift in 0..pool.len() {
                let v: Vec<f64> = (0..len).map(|k| pool[(k + shift) % pool.len()]).collect();
                assert_eq!(max_abs(&v).to_bits(), plain(&v).to_bits(), "{v:?}");
            }
        }
        assert_eq!(max_abs(&[f64::NAN; 5]), 0.0);
    }
}
