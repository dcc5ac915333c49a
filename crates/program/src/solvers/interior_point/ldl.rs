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
    /// Upper triangle of `P A P^T` by columns (rows `<=` column).
    ap: Vec<usize>,
    ai: Vec<usize>,
    /// Values of the upper triangle, in the order of `ai`; the caller
    /// writes them through the slots returned by [`Ldl::new`].
    pub values: Vec<f64>,
    /// Expected sign of each pivot (permuted order): +1 or -1.
    sign: Vec<f64>,
    /// Strictly lower `L` by columns, rows increasing.
    lp: Vec<usize>,
    li: Vec<usize>,
    lx: Vec<f64>,
    /// Row `k` of `L`: entries `rs[k]..rs[k+1]` of `(rcol, rpos)`, in
    /// topological order of the elimination tree.
    rs: Vec<usize>,
    rcol: Vec<usize>,
    rpos: Vec<usize>,
    d: Vec<f64>,
    work: Vec<f64>,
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
        all.sort_unstable();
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
        upper.sort_unstable();
        let mut ap = vec![0; n + 1];
        for &(col, _) in &upper {
            ap[col + 1] += 1;
        }
        for k in 0..n {
            ap[k + 1] += ap[k];
        }
        let ai: Vec<usize> = upper.iter().map(|&(_, row)| row).collect();
        let slot_of = |r: usize, c: usize| -> usize {
            let (pr, pc) = (iperm[r], iperm[c]);
            let (col, row) = (pr.max(pc), pr.min(pc));
            let rows = &ai[ap[col]..ap[col + 1]];
            ap[col] + rows.binary_search(&row).expect("entry is in the pattern")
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
                let mut i = row;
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
        let mut li = vec![0; nnz];
        let mut rs = vec![0; n + 1];
        let mut rcol = Vec::with_capacity(nnz);
        let mut rpos = Vec::with_capacity(nnz);
        let mut next = lp[..n].to_vec();
        let mut stack = vec![0; n];
        let mut path = vec![0; n];
        flag.iter_mut().for_each(|f| *f = NONE);
        for k in 0..n {
            flag[k] = k;
            let mut top = n;
            for &row in &ai[ap[k]..ap[k + 1]] {
                let mut i = row;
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
                li[p] = k;
                rcol.push(j);
                rpos.push(p);
            }
            rs[k + 1] = rcol.len();
        }
        let sign = perm
            .iter()
            .map(|&old| if primal[old] { 1.0 } else { -1.0 })
            .collect();
        let ldl = Self {
            n,
            perm,
            values: vec![0.0; ai.len()],
            ap,
            ai,
            sign,
            lp,
            li,
            lx: vec![0.0; nnz],
            rs,
            rcol,
            rpos,
            d: vec![0.0; n],
            work: vec![0.0; n],
        };
        (ldl, slots, diag_slots)
    }

    /// Nonzeros of `L` (strict lower triangle).
    pub(crate) fn factor_nnz(&self) -> usize {
        self.lx.len()
    }

    /// Factorizes `values` plus `static_reg` times the expected sign on the
    /// diagonal. Pivots below `tiny` in magnitude are replaced by
    /// `replacement` times the expected sign.
    pub(crate) fn factorize(&mut self, static_reg: f64, tiny: f64, replacement: f64) -> Inertia {
        let y = &mut self.work;
        let mut inertia = Inertia::default();
        for k in 0..self.n {
            let mut diag = 0.0;
            for p in self.ap[k]..self.ap[k + 1] {
                let i = self.ai[p];
                if i == k {
                    diag += self.values[p];
                } else {
                    y[i] += self.values[p];
                }
            }
            let mut d = diag + self.sign[k] * static_reg;
            for t in self.rs[k]..self.rs[k + 1] {
                let j = self.rcol[t];
                let pos = self.rpos[t];
                let yj = y[j];
                y[j] = 0.0;
                let start = self.lp[j];
                for (&i, &l) in self.li[start..pos].iter().zip(&self.lx[start..pos]) {
                    y[i] -= l * yj;
                }
                let l = yj / self.d[j];
                d -= l * yj;
                self.lx[pos] = l;
            }
            if d.is_nan() || d.abs() <= tiny {
                // Also catches NaN.
                d = self.sign[k] * replacement;
                inertia.replaced += 1;
            }
            if d > 0.0 {
                inertia.positive += 1;
            } else {
                inertia.negative += 1;
            }
            self.d[k] = d;
        }
        inertia
    }

    /// Solves with the factorization, in place (`b` in the original order).
    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        let t = &mut self.work;
        for (k, &old) in self.perm.iter().enumerate() {
            t[k] = b[old];
        }
        for j in 0..self.n {
            let tj = t[j];
            if tj != 0.0 {
                for p in self.lp[j]..self.lp[j + 1] {
                    t[self.li[p]] -= self.lx[p] * tj;
                }
            }
        }
        for (tk, &dk) in t.iter_mut().zip(&self.d) {
            *tk /= dk;
        }
        for j in (0..self.n).rev() {
            let mut tj = t[j];
            for p in self.lp[j]..self.lp[j + 1] {
                tj -= self.lx[p] * t[self.li[p]];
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
            for p in self.ap[k]..self.ap[k + 1] {
                let (i, v) = (self.ai[p], self.values[p]);
                if i == k {
                    acc += v * xk;
                } else {
                    yp[i] += v * xk;
                    acc += v * xp[i];
                }
            }
            yp[k] += acc;
        }
        for (k, &old) in self.perm.iter().enumerate() {
            out[old] = yp[k];
        }
    }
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
}
