//! A sparse symmetric `L D L^T` factorization without pivoting, for the
//! quasi-definite KKT matrices of the interior-point method.
//!
//! - Symbolic analysis, once per solve: an approximate minimum degree
//!   ordering (the `amd` crate), the elimination tree, the pattern of `L`
//!   and, for every row of `L`, the list of its entries in topological
//!   order. The numeric factorization is then pure arithmetic on fixed
//!   index arrays (an up-looking, row-by-row factorization).
//! - Numeric factorization, once per iteration (or per inertia-correction
//!   trial): every pivot gets a tiny static regularization of its expected
//!   sign (positive for primal rows, negative for dual rows); a pivot that
//!   is still tiny is replaced by a small one of the expected sign. The
//!   signs of `D` give the inertia (Sylvester's law), which the caller
//!   compares with the expected one.
//! - Solves apply `P^T L^{-T} D^{-1} L^{-1} P`; the caller refines against
//!   the unregularized matrix ([`Ldl::multiply`]).
//!
//! # Why up-looking, and its layout
//!
//! The trajectory KKT matrices are very sparse after AMD: on `dual_arm`
//! (order 14,190) `L` has 126k entries, about 1.2 times the matrix, and
//! the fundamental supernodes average fewer than two columns (only 525 of
//! 7,681 have four or more), so a supernodal or multifrontal
//! factorization would have nothing to give its dense kernels; the cost is
//! index traffic and the dependency chain of each row's sparse triangular
//! solve. The numeric factorization therefore stays up-looking and keeps
//! the memory it streams small: one 12-byte record per entry of `L` in row
//! order (column, start of that column, own position: [`RowEntry`]), row
//! indices of `L` and of the matrix as `u32`, and the diagonal read from
//! its fixed place (last) in each column of the upper triangle (also in
//! [`Ldl::multiply`], the refinement's product). The arithmetic and its
//! order are those of the textbook up-looking algorithm, so the results
//! are bitwise those of the earlier version of this file (which matters:
//! the interior-point iterates of the scenes react to rounding changes).

use crate::eval_thread::{SetOnDrop, wait_for};
use std::sync::atomic::AtomicBool;

/// The inertia of a factorized matrix, read from the signs of `D`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Inertia {
    /// Positive pivots.
    pub positive: usize,
    /// Negative pivots.
    pub negative: usize,
    /// Pivots so small that they were replaced (numerically singular).
    pub replaced: usize,
}

/// Symbolic and numeric data of the factorization.
pub(crate) struct Ldl {
    n: usize,
    /// `perm[new] = old`.
    perm: Vec<usize>,
    /// The index arrays of the numeric factorization.
    sym: Symbolic,
    /// Values of the upper triangle, in the order of `sym.ai`; the caller
    /// writes them through the slots returned by [`Ldl::new`].
    pub values: Vec<f64>,
    /// Strictly lower `L` by columns, rows `sym.li` increasing.
    lp: Vec<usize>,
    lx: Vec<f64>,
    d: Vec<f64>,
    work: Vec<f64>,
    /// A second matrix and factor of the same pattern (empty until
    /// [`Ldl::factorize_pair`] first needs it).
    spare: Spare,
}

/// The numeric arrays of a second factorization: the values of the upper
/// triangle, `L`, `D` and the work vector, as in [`Ldl`].
#[derive(Default)]
struct Spare {
    values: Vec<f64>,
    lx: Vec<f64>,
    d: Vec<f64>,
    work: Vec<f64>,
}

/// The fixed index arrays that the numeric factorization reads.
struct Symbolic {
    /// Upper triangle of `P A P^T` by columns (rows `<=` column).
    ap: Vec<usize>,
    ai: Vec<u32>,
    /// Expected sign of each pivot (permuted order): +1 or -1.
    sign: Vec<f64>,
    /// Rows of the strictly lower `L`, by columns (`Ldl::lp`).
    li: Vec<u32>,
    /// Row `k` of `L`: entries `rs[k]..rs[k+1]` of `rows`, in
    /// topological order of the elimination tree.
    rs: Vec<usize>,
    /// One record per entry of `L`, by rows: see [`RowEntry`].
    rows: Vec<RowEntry>,
}

impl Ldl {
    /// Analyses the pattern of a symmetric matrix of order `n` given by the
    /// `(row, col)` entries of its lower triangle (`row >= col`, duplicates
    /// allowed; every diagonal entry is added). `primal[i]` is true for the
    /// rows whose pivot is expected positive. Returns the factorization and,
    /// per given entry, its slot in [`Ldl::values`] (entries with the same
    /// position share a slot), then the slot of each diagonal entry.
    pub(crate) fn new(
        n: usize,
        entries: &[(usize, usize)],
        primal: &[bool],
    ) -> (Self, Vec<usize>, Vec<usize>) {
        // Lower-triangle pattern by columns, sorted and deduplicated, with
        // the full diagonal.
        let mut all: Vec<(usize, usize)> = Vec::with_capacity(entries.len() + n);
        all.extend(entries.iter().map(|&(r, c)| (c, r)));
        all.extend((0..n).map(|i| (i, i)));
        crate::sparse::sort_pairs(&mut all);
        all.dedup();
        let perm = amd_order(n, &all);
        let mut iperm = vec![0; n];
        for (new, &old) in perm.iter().enumerate() {
            iperm[old] = new;
        }
        // Permuted upper triangle: column max(p_r, p_c), row min.
        let mut upper: Vec<(usize, usize)> = all
            .iter()
            .map(|&(c, r)| {
                let (pr, pc) = (iperm[r], iperm[c]);
                (pr.max(pc), pr.min(pc))
            })
            .collect();
        crate::sparse::sort_pairs(&mut upper);
        let mut ap = vec![0; n + 1];
        for &(col, _) in &upper {
            ap[col + 1] += 1;
        }
        for k in 0..n {
            ap[k + 1] += ap[k];
        }
        let index = |i: usize| u32::try_from(i).expect("the factor has fewer than 2^32 entries");
        let ai: Vec<u32> = upper.iter().map(|&(_, row)| index(row)).collect();
        let slot_of = |r: usize, c: usize| -> usize {
            let (pr, pc) = (iperm[r], iperm[c]);
            let (col, row) = (pr.max(pc), pr.min(pc));
            let rows = &ai[ap[col]..ap[col + 1]];
            ap[col]
                + rows
                    .binary_search(&index(row))
                    .expect("entry is in the pattern")
        };
        let slots = entries.iter().map(|&(r, c)| slot_of(r, c)).collect();
        let diag_slots = (0..n).map(|i| slot_of(i, i)).collect();

        // Elimination tree and column counts (up-looking).
        const NONE: usize = usize::MAX;
        let mut parent = vec![NONE; n];
        let mut flag = vec![NONE; n];
        let mut count = vec![0usize; n];
        for k in 0..n {
            flag[k] = k;
            for &row in &ai[ap[k]..ap[k + 1]] {
                let mut i = row as usize;
                while i < k && flag[i] != k {
                    if parent[i] == NONE {
                        parent[i] = k;
                    }
                    count[i] += 1;
                    flag[i] = k;
                    i = parent[i];
                }
            }
        }
        let mut lp = vec![0; n + 1];
        for k in 0..n {
            lp[k + 1] = lp[k] + count[k];
        }
        let nnz = lp[n];
        let mut li = vec![0u32; nnz];
        let mut rs = vec![0; n + 1];
        let mut rows = Vec::with_capacity(nnz);
        let mut next = lp[..n].to_vec();
        let mut stack = vec![0; n];
        let mut path = vec![0; n];
        flag.iter_mut().for_each(|f| *f = NONE);
        for k in 0..n {
            flag[k] = k;
            let mut top = n;
            for &row in &ai[ap[k]..ap[k + 1]] {
                let mut i = row as usize;
                let mut len = 0;
                while i < k && flag[i] != k {
                    path[len] = i;
                    len += 1;
                    flag[i] = k;
                    i = parent[i];
                }
                while len > 0 {
                    len -= 1;
                    top -= 1;
                    stack[top] = path[len];
                }
            }
            for &j in &stack[top..n] {
                let p = next[j];
                next[j] += 1;
                li[p] = index(k);
                rows.push(RowEntry {
                    col: index(j),
                    start: index(lp[j]),
                    pos: index(p),
                });
            }
            rs[k + 1] = rows.len();
        }
        let sign = perm
            .iter()
            .map(|&old| if primal[old] { 1.0 } else { -1.0 })
            .collect();
        let ldl = Self {
            n,
            perm,
            values: vec![0.0; ai.len()],
            sym: Symbolic {
                ap,
                ai,
                sign,
                li,
                rs,
                rows,
            },
            lp,
            lx: vec![0.0; nnz],
            d: vec![0.0; n],
            work: vec![0.0; n],
            spare: Spare::default(),
        };
        (ldl, slots, diag_slots)
    }

    /// Nonzeros of `L` (strict lower triangle).
    pub(crate) fn factor_nnz(&self) -> usize {
        self.lx.len()
    }

    /// Factorizes `values` plus `static_reg` times the expected sign on the
    /// diagonal. Pivots below `tiny` in magnitude are replaced by
    /// `replacement` times the expected sign ([`Symbolic::factorize`]).
    pub(crate) fn factorize(&mut self, static_reg: f64, tiny: f64, replacement: f64) -> Inertia {
        let factor = (&mut self.lx[..], &mut self.d[..], &mut self.work[..]);
        self.sym
            .factorize(&self.values, factor, (static_reg, tiny, replacement))
    }

    /// Two factorizations at once, each as [`Ldl::factorize`]: of
    /// `values` on the calling thread, and on `pool`'s thread of a copy of
    /// `values` that `rewrite` changes (an inertia-correction trial
    /// rewrites the diagonal), into the spare arrays that
    /// [`Ldl::adopt_spare`] makes current. Returns both inertias and what
    /// `rewrite` returned. Each factorization is bitwise the one
    /// [`Ldl::factorize`] makes of its matrix.
    pub(crate) fn factorize_pair<R: Send>(
        &mut self,
        (static_reg, tiny, replacement): (f64, f64, f64),
        pool: &rayon::ThreadPool,
        rewrite: impl FnOnce(&mut [f64]) -> R + Send,
    ) -> (Inertia, Inertia, R) {
        let spare = &mut self.spare;
        if spare.values.len() != self.values.len() {
            *spare = Spare {
                values: vec![0.0; self.values.len()],
                lx: vec![0.0; self.lx.len()],
                d: vec![0.0; self.n],
                work: vec![0.0; self.n],
            };
        }
        let sym = &self.sym;
        let values = &self.values[..];
        let factor = (&mut self.lx[..], &mut self.d[..], &mut self.work[..]);
        let settings = (static_reg, tiny, replacement);
        let (mut first, mut second) = (Inertia::default(), None);
        let done = AtomicBool::new(false);
        crate::eval_thread::handing_over(pool);
        pool.in_place_scope(|scope| {
            scope.spawn(|_| {
                // Set even if this unwinds (the scope re-raises the panic).
                let _done = SetOnDrop(&done);
                spare.values.copy_from_slice(values);
                let r = rewrite(&mut spare.values);
                let factor = (&mut spare.lx[..], &mut spare.d[..], &mut spare.work[..]);
                second = Some((sym.factorize(&spare.values, factor, settings), r));
            });
            first = sym.factorize(values, factor, settings);
            // Not asleep in the scope's latch: waking up from it takes as
            // long as half a factorization here.
            wait_for(&done);
        });
        // The scope returns once the spawned job has run (it re-raises a
        // panic of it), so `second` is set.
        let (second, r) = second.unwrap_or_else(|| unreachable!("the scope ran its job"));
        (first, second, r)
    }

    /// Makes the spare matrix and factor of the last
    /// [`Ldl::factorize_pair`] the current ones (the current ones become
    /// the spare).
    pub(crate) fn adopt_spare(&mut self) {
        let spare = &mut self.spare;
        std::mem::swap(&mut self.values, &mut spare.values);
        std::mem::swap(&mut self.lx, &mut spare.lx);
        std::mem::swap(&mut self.d, &mut spare.d);
        std::mem::swap(&mut self.work, &mut spare.work);
    }

    /// Solves with the factorization, in place (`b` in the original order).
    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        let t = &mut self.work;
        for (k, &old) in self.perm.iter().enumerate() {
            t[k] = b[old];
        }
        // Column j of L: rows li[lp[j]..lp[j + 1]], values likewise.
        let column = |j: usize| {
            let range = self.lp[j]..self.lp[j + 1];
            self.sym.li[range.clone()].iter().zip(&self.lx[range])
        };
        for j in 0..self.n {
            let tj = t[j];
            if tj != 0.0 {
                for (&i, &l) in column(j) {
                    t[i as usize] -= l * tj;
                }
            }
        }
        for (tk, &dk) in t.iter_mut().zip(&self.d) {
            *tk /= dk;
        }
        for j in (0..self.n).rev() {
            let mut tj = t[j];
            for (&i, &l) in column(j) {
                tj -= l * t[i as usize];
            }
            t[j] = tj;
        }
        for (k, &old) in self.perm.iter().enumerate() {
            b[old] = t[k];
            t[k] = 0.0;
        }
    }

    /// `out = A x` with the unregularized values (original order). Uses
    /// `scratch` (length `2n`).
    pub(crate) fn multiply(&self, x: &[f64], out: &mut [f64], scratch: &mut [f64]) {
        let (xp, yp) = scratch.split_at_mut(self.n);
        for (k, &old) in self.perm.iter().enumerate() {
            xp[k] = x[old];
            yp[k] = 0.0;
        }
        for k in 0..self.n {
            let xk = xp[k];
            let mut acc = 0.0;
            // Off-diagonal entries first, the diagonal (stored last) after.
            let (start, diag) = (self.sym.ap[k], self.sym.ap[k + 1] - 1);
            for (&i, &v) in self.sym.ai[start..diag]
                .iter()
                .zip(&self.values[start..diag])
            {
                let i = i as usize;
                yp[i] += v * xk;
                acc += v * xp[i];
            }
            acc += self.values[diag] * xk;
            yp[k] += acc;
        }
        for (k, &old) in self.perm.iter().enumerate() {
            out[old] = yp[k];
        }
    }
}

impl Symbolic {
    /// Factorizes `values` (of this pattern) into `L` (`lx`), `D` (`dd`),
    /// with the zero work vector `y`: `values` plus `static_reg` times the expected sign on the
    /// diagonal. Pivots below `tiny` in magnitude are replaced by
    /// `replacement` times the expected sign.
    ///
    /// Row `k` of `L` solves `L_{0..k,0..k} D l = a_k` by a sparse
    /// triangular solve over the precomputed row pattern: the column of
    /// `A` is scattered into the dense work vector `y`, then for every
    /// entry `j` of the row (topological order) the finished part of
    /// column `j` is subtracted, `l_kj = y_j / d_j`, and `d_k -= l_kj y_j`.
    /// The records of the row pattern carry the start of column `j`, so
    /// the inner loop is one contiguous pass over `L`'s column with no
    /// further lookup; the diagonal, stored last in each column of the
    /// upper triangle, is read without a test per entry.
    fn factorize(
        &self,
        values: &[f64],
        (lx, dd, y): (&mut [f64], &mut [f64], &mut [f64]),
        (static_reg, tiny, replacement): (f64, f64, f64),
    ) -> Inertia {
        let Self {
            ap,
            ai,
            sign,
            li,
            rs,
            rows,
        } = self;
        let mut inertia = Inertia::default();
        for k in 0..dd.len() {
            // Column k of the upper triangle: rows increasing, the
            // diagonal (always in the pattern) last.
            let (a_start, a_diag) = (ap[k], ap[k + 1] - 1);
            for (&i, &v) in ai[a_start..a_diag].iter().zip(&values[a_start..a_diag]) {
                y[i as usize] = v;
            }
            let mut d = values[a_diag] + sign[k] * static_reg;
            for e in &rows[rs[k]..rs[k + 1]] {
                let (j, start, pos) = (e.col as usize, e.start as usize, e.pos as usize);
                let yj = y[j];
                y[j] = 0.0;
                let (col_rows, col_vals) = (&li[start..pos], &lx[start..pos]);
                for (&i, &l) in col_rows.iter().zip(col_vals) {
                    y[i as usize] -= l * yj;
                }
                let l = yj / dd[j];
                d -= l * yj;
                lx[pos] = l;
            }
            if d.is_nan() || d.abs() <= tiny {
                d = sign[k] * replacement;
                inertia.replaced += 1;
            }
            if d > 0.0 {
                inertia.positive += 1;
            } else {
                inertia.negative += 1;
            }
            dd[k] = d;
        }
        inertia
    }
}

/// One entry `l_kj` of row `k` of `L`, for the up-looking factorization.
#[derive(Debug, Clone, Copy)]
struct RowEntry {
    /// Its column `j`.
    col: u32,
    /// Where column `j` starts in `li`/`lx` (`lp[j]`).
    start: u32,
    /// Its own position in `li`/`lx`; the entries of column `j` before it
    /// are the rows `< k`.
    pos: u32,
}

/// The AMD ordering of the pattern `(col, row)` (lower triangle, sorted by
/// column then row, with the diagonal): `perm[new] = old`.
fn amd_order(n: usize, lower: &[(usize, usize)]) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let mut ap = vec![0usize; n + 1];
    for &(c, _) in lower {
        ap[c + 1] += 1;
    }
    for k in 0..n {
        ap[k + 1] += ap[k];
    }
    let ai: Vec<usize> = lower.iter().map(|&(_, r)| r).collect();
    match amd::order(n, &ap, &ai, &amd::Control::default()) {
        Ok((p, _, _)) if p.len() == n => p,
        // Cannot happen for a valid pattern; the natural order still works.
        _ => (0..n).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small quasi-definite matrix: factorize, check inertia and solve.
    #[test]
    fn quasi_definite_solve_and_inertia() {
        // [4 1 0 1; 1 3 0 0; 0 0 2 1; 1 0 1 -1]
        let entries = [(0, 0), (1, 0), (1, 1), (2, 2), (3, 0), (3, 2), (3, 3)];
        let vals = [4.0, 1.0, 3.0, 2.0, 1.0, 1.0, -1.0];
        let primal = [true, true, true, false];
        let (mut ldl, slots, _) = Ldl::new(4, &entries, &primal);
        for (&s, &v) in slots.iter().zip(&vals) {
            ldl.values[s] += v;
        }
        let inertia = ldl.factorize(0.0, 1e-300, 1e-8);
        assert_eq!((inertia.positive, inertia.negative), (3, 1));
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut b = [0.0; 4];
        let mut scratch = [0.0; 8];
        ldl.multiply(&x, &mut b, &mut scratch);
        ldl.solve(&mut b);
        for (a, e) in b.iter().zip(&x) {
            assert!((a - e).abs() < 1e-12, "{b:?}");
        }
    }

    /// An indefinite primal block is seen in the inertia.
    #[test]
    fn wrong_inertia_is_detected() {
        let entries = [(0, 0), (1, 1), (2, 0), (2, 1), (2, 2)];
        let vals = [-1.0, 1.0, 1.0, 1.0, -0.5];
        let (mut ldl, slots, _) = Ldl::new(3, &entries, &[true, true, false]);
        for (&s, &v) in slots.iter().zip(&vals) {
            ldl.values[s] += v;
        }
        // [-1 0 1; 0 1 1; 1 1 -0.5]: one positive, two negative eigenvalues.
        let inertia = ldl.factorize(0.0, 1e-300, 1e-8);
        assert_eq!(inertia.negative, 2, "{inertia:?}");
    }

    /// Random sparse symmetric indefinite matrices: the inertia matches the
    /// eigenvalues and the solve matches a dense one.
    #[test]
    fn random_matrices_match_dense_linear_algebra() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for trial in 0..20 {
            let (np, nd) = (30 + trial, 10 + trial / 2);
            let n = np + nd;
            let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut entries = Vec::new();
            let mut vals = Vec::new();
            for i in 0..n {
                let d = if i < np { 0.5 + rand() } else { -1e-3 * rand() };
                entries.push((i, i));
                vals.push(d);
                dense[(i, i)] += d;
            }
            for _ in 0..3 * n {
                let (r, c) = ((rand() * n as f64) as usize, (rand() * n as f64) as usize);
                let (r, c) = (r.max(c), r.min(c));
                if r == c || (r >= np && c >= np) {
                    continue;
                }
                let v = rand() - 0.5;
                entries.push((r, c));
                vals.push(v);
                dense[(r, c)] += v;
                dense[(c, r)] += v;
            }
            let primal: Vec<bool> = (0..n).map(|i| i < np).collect();
            let (mut ldl, slots, _) = Ldl::new(n, &entries, &primal);
            for (&s, &v) in slots.iter().zip(&vals) {
                ldl.values[s] += v;
            }
            let inertia = ldl.factorize(0.0, 1e-300, 1e-8);
            let eig = dense.clone().symmetric_eigen().eigenvalues;
            let pos = eig.iter().filter(|&&e| e > 0.0).count();
            assert_eq!(inertia.positive, pos, "trial {trial}");
            let b: Vec<f64> = (0..n).map(|_| rand() - 0.5).collect();
            let mut x = b.clone();
            ldl.solve(&mut x);
            let expected = dense.lu().solve(&nalgebra::DVector::from_vec(b)).unwrap();
            for (a, e) in x.iter().zip(expected.iter()) {
                assert!(
                    (a - e).abs() <= 1e-8 * e.abs().max(1.0),
                    "trial {trial}: {a} vs {e}"
                );
            }
        }
    }

    /// A xorshift generator in `[0, 1)`.
    fn rng(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random sparse KKT-like matrix `[H, J^T; J, -D]` of `np` primal and
    /// `nd` dual rows as lower-triangle entries and values. `H` is banded
    /// and diagonally dominant with diagonal `h_diag + U(0, 1)` (so a very
    /// negative `h_diag` makes it indefinite), `J` has three entries per
    /// row and `D` is small and positive.
    fn random_kkt(
        rand: &mut impl FnMut() -> f64,
        np: usize,
        nd: usize,
        h_diag: f64,
    ) -> (Vec<(usize, usize)>, Vec<f64>) {
        let mut entries = Vec::new();
        let mut vals = Vec::new();
        for i in 0..np {
            entries.push((i, i));
            vals.push(h_diag + rand());
            for off in 1..4 {
                if i >= off && rand() < 0.5 {
                    entries.push((i, i - off));
                    vals.push(0.2 * (rand() - 0.5));
                }
            }
        }
        for k in 0..nd {
            let r = np + k;
            entries.push((r, r));
            vals.push(-1e-4 * rand());
            for _ in 0..3 {
                entries.push((r, (rand() * np as f64) as usize));
                vals.push(rand() - 0.5);
            }
        }
        (entries, vals)
    }

    /// Builds and numerically loads the factorization of `entries` (the
    /// first `np` rows primal); also returns the slots of the entries.
    fn load_with_slots(
        n: usize,
        np: usize,
        entries: &[(usize, usize)],
        vals: &[f64],
    ) -> (Ldl, Vec<usize>) {
        let primal: Vec<bool> = (0..n).map(|i| i < np).collect();
        let (mut ldl, slots, _) = Ldl::new(n, entries, &primal);
        for (&s, &v) in slots.iter().zip(vals) {
            ldl.values[s] += v;
        }
        (ldl, slots)
    }

    /// [`load_with_slots`] without the slots.
    fn load(n: usize, np: usize, entries: &[(usize, usize)], vals: &[f64]) -> Ldl {
        load_with_slots(n, np, entries, vals).0
    }

    /// The permuted matrix `P A P^T` of a loaded factorization, dense.
    fn permuted_dense(ldl: &Ldl) -> nalgebra::DMatrix<f64> {
        let mut a = nalgebra::DMatrix::<f64>::zeros(ldl.n, ldl.n);
        for k in 0..ldl.n {
            for p in ldl.sym.ap[k]..ldl.sym.ap[k + 1] {
                let i = ldl.sym.ai[p] as usize;
                a[(i, k)] = ldl.values[p];
                a[(k, i)] = ldl.values[p];
            }
        }
        a
    }

    /// A dense `L D L^T` without pivoting with the semantics of
    /// [`Ldl::factorize`]: static regularization of the expected sign,
    /// tiny (or NaN) pivots replaced. Returns unit-lower `L`, `D` and the
    /// number of replaced pivots.
    fn dense_ldl(
        a: &nalgebra::DMatrix<f64>,
        sign: &[f64],
        static_reg: f64,
        tiny: f64,
        replacement: f64,
    ) -> (nalgebra::DMatrix<f64>, Vec<f64>, usize) {
        let n = a.nrows();
        let mut l = nalgebra::DMatrix::<f64>::identity(n, n);
        let mut d = vec![0.0; n];
        let mut replaced = 0;
        for j in 0..n {
            let mut dj = a[(j, j)] + sign[j] * static_reg;
            for p in 0..j {
                dj -= l[(j, p)] * l[(j, p)] * d[p];
            }
            if dj.is_nan() || dj.abs() <= tiny {
                dj = sign[j] * replacement;
                replaced += 1;
            }
            d[j] = dj;
            for i in j + 1..n {
                let mut v = a[(i, j)];
                for p in 0..j {
                    v -= l[(i, p)] * l[(j, p)] * d[p];
                }
                l[(i, j)] = v / dj;
            }
        }
        (l, d, replaced)
    }

    /// The sparse factor as a dense unit-lower matrix.
    fn sparse_l(ldl: &Ldl) -> nalgebra::DMatrix<f64> {
        let mut l = nalgebra::DMatrix::<f64>::identity(ldl.n, ldl.n);
        for j in 0..ldl.n {
            for p in ldl.lp[j]..ldl.lp[j + 1] {
                l[(ldl.sym.li[p] as usize, j)] = ldl.lx[p];
            }
        }
        l
    }

    /// Inertia of `D` as [`Ldl::factorize`] counts it.
    fn inertia_of(d: &[f64], replaced: usize) -> Inertia {
        Inertia {
            positive: d.iter().filter(|&&v| v > 0.0).count(),
            negative: d.iter().filter(|&&v| v <= 0.0).count(),
            replaced,
        }
    }

    /// Random quasi-definite and indefinite KKT matrices: `L` and `D`
    /// equal those of a dense `L D L^T` of the permuted matrix (same
    /// regularization and replacement), `L D L^T` reproduces the
    /// regularized matrix, the inertia is that of the eigenvalues (right
    /// for positive definite `H`, wrong for indefinite `H`) and solves
    /// have small residuals.
    #[test]
    fn factor_matches_dense_ldl_and_inertia() {
        let mut rand = rng(0x9e37_79b9_7f4a_7c15);
        let (reg, tiny, repl) = (1e-10, 1e-13, 1e-8);
        let mut wrong_seen = 0;
        for trial in 0..24 {
            let (np, nd) = (20 + 3 * trial, 5 + trial);
            let n = np + nd;
            // Every third trial: an indefinite Hessian block.
            let h_diag = if trial % 3 == 2 { -0.9 } else { 0.6 };
            let (entries, vals) = random_kkt(&mut rand, np, nd, h_diag);
            let mut ldl = load(n, np, &entries, &vals);
            let inertia = ldl.factorize(reg, tiny, repl);

            let a = permuted_dense(&ldl);
            let (l_ref, d_ref, replaced) = dense_ldl(&a, &ldl.sym.sign, reg, tiny, repl);
            assert_eq!(inertia, inertia_of(&d_ref, replaced), "trial {trial}");
            let l = sparse_l(&ldl);
            let scale = l_ref.amax().max(1.0);
            assert!(
                (&l - &l_ref).amax() <= 1e-9 * scale,
                "trial {trial}: L differs"
            );
            for (k, (&dk, &dr)) in ldl.d.iter().zip(&d_ref).enumerate() {
                assert!(
                    (dk - dr).abs() <= 1e-9 * dr.abs().max(1.0),
                    "trial {trial}: d[{k}] = {dk} vs {dr}"
                );
            }
            // L D L^T = P A P^T + static regularization.
            let dmat =
                nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(ldl.d.clone()));
            let mut a_reg = a.clone();
            for k in 0..n {
                a_reg[(k, k)] += ldl.sym.sign[k] * reg;
            }
            let rebuilt = &l * dmat * l.transpose();
            assert!(
                (&rebuilt - &a_reg).amax() <= 1e-10 * a_reg.amax(),
                "trial {trial}: L D L^T differs from the matrix"
            );

            let eig = a.symmetric_eigen().eigenvalues;
            let pos = eig.iter().filter(|&&e| e > 0.0).count();
            assert_eq!(inertia.positive, pos, "trial {trial}");
            let right = inertia.positive == np && inertia.negative == nd;
            if h_diag > 0.0 {
                assert!(right, "trial {trial}: quasi-definite, {inertia:?}");
            } else if !right {
                wrong_seen += 1;
            }

            let b: Vec<f64> = (0..n).map(|_| rand() - 0.5).collect();
            let mut x = b.clone();
            ldl.solve(&mut x);
            let mut ax = vec![0.0; n];
            let mut scratch = vec![0.0; 2 * n];
            ldl.multiply(&x, &mut ax, &mut scratch);
            let resid = ax
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            let xn = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                resid <= 1e-8 * (1.0 + xn),
                "trial {trial}: residual {resid}"
            );
        }
        assert_eq!(
            wrong_seen, 8,
            "every indefinite Hessian gives a wrong inertia"
        );
    }

    /// A singular matrix (two equal dual rows, no dual diagonal): the
    /// tiny pivot is replaced with its expected sign, as in the dense
    /// reference, and the count is reported.
    #[test]
    fn tiny_pivots_are_replaced() {
        // [2 0 1 1; 0 2 1 1; 1 1 0 0; 1 1 0 0]
        let entries = [(0, 0), (1, 1), (2, 0), (2, 1), (3, 0), (3, 1)];
        let vals = [2.0, 2.0, 1.0, 1.0, 1.0, 1.0];
        let mut ldl = load(4, 2, &entries, &vals);
        let (tiny, repl) = (1e-13, 1e-8);
        let inertia = ldl.factorize(0.0, tiny, repl);
        assert_eq!(inertia.replaced, 1, "{inertia:?}");
        assert_eq!((inertia.positive, inertia.negative), (2, 2));
        let a = permuted_dense(&ldl);
        let (_, d_ref, replaced) = dense_ldl(&a, &ldl.sym.sign, 0.0, tiny, repl);
        assert_eq!(replaced, 1);
        // After a replaced pivot the updates are of order 1 / replacement,
        // so the two orders of summation agree to about 1e8 ulps.
        for (&dk, &dr) in ldl.d.iter().zip(&d_ref) {
            assert!((dk - dr).abs() <= 1e-6 * dr.abs().max(1.0), "{dk} vs {dr}");
        }
        let k = ldl
            .d
            .iter()
            .position(|&v| v.abs() == repl)
            .expect("a replaced pivot");
        assert_eq!(ldl.d[k].signum(), ldl.sym.sign[k]);
    }

    /// Refactorizing with new values (the work vector is reused) gives
    /// exactly what a fresh factorization of those values gives.
    #[test]
    fn refactorization_equals_fresh_factorization() {
        let mut rand = rng(0x1234_5678_9abc_def1);
        let (np, nd) = (60, 25);
        let (entries, vals) = random_kkt(&mut rand, np, nd, -0.9);
        let vals2: Vec<f64> = vals.iter().map(|v| v * (0.5 + rand())).collect();
        let (mut reused, slots) = load_with_slots(np + nd, np, &entries, &vals);
        reused.factorize(1e-10, 1e-13, 1e-8);
        reused.values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in slots.iter().zip(&vals2) {
            reused.values[s] += v;
        }
        let i1 = reused.factorize(1e-10, 1e-13, 1e-8);
        let mut fresh = load(np + nd, np, &entries, &vals2);
        let i2 = fresh.factorize(1e-10, 1e-13, 1e-8);
        assert_eq!(i1, i2);
        assert_eq!(reused.d, fresh.d);
        assert_eq!(reused.lx, fresh.lx);
    }

    /// Two factorizations at once: the first is that of the values, the
    /// second (adopted) that of the rewritten values, bitwise, and solves
    /// with it; the pair's spare arrays are reused by the next pair.
    #[test]
    fn a_pair_factorizes_both_matrices_bitwise() {
        let Some(pool) = crate::eval_thread::pool() else {
            return;
        };
        let mut rand = rng(0x0bad_cafe_1234_5678);
        let (np, nd) = (70, 30);
        let (entries, vals) = random_kkt(&mut rand, np, nd, -0.6);
        let n = np + nd;
        let mut paired = load(n, np, &entries, &vals);
        for shift in [0.3, 1.7] {
            // The rewrite adds `shift` to the primal diagonal.
            let diag_slots: Vec<usize> = (0..n)
                .filter(|&k| paired.perm[k] < np)
                .map(|k| paired.sym.ap[k + 1] - 1)
                .collect();
            let mut shifted = paired.values.clone();
            for &s in &diag_slots {
                shifted[s] += shift;
            }
            let settings = (1e-10, 1e-13, 1e-8);
            let (first, second, r) = paired.factorize_pair(settings, pool, |v| {
                for &s in &diag_slots {
                    v[s] += shift;
                }
                7
            });
            assert_eq!(r, 7);
            let mut alone = load(n, np, &entries, &vals);
            alone.values.clone_from(&paired.values);
            assert_eq!(first, alone.factorize(1e-10, 1e-13, 1e-8));
            assert_eq!((&paired.d, &paired.lx), (&alone.d, &alone.lx));
            alone.values.clone_from(&shifted);
            let expected = alone.factorize(1e-10, 1e-13, 1e-8);
            paired.adopt_spare();
            assert_eq!(second, expected);
            assert_eq!(paired.values, shifted);
            assert_eq!((&paired.d, &paired.lx), (&alone.d, &alone.lx));
            let mut x: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
            let mut y = x.clone();
            paired.solve(&mut x);
            alone.solve(&mut y);
            assert_eq!(x, y);
        }
    }
}
