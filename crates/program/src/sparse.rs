//! A small sparse matrix in triplet form, the input format of the linear and
//! quadratic terms.
//!
//! Entries with the same `(row, col)` are summed; explicit zeros are kept out.

use crate::error::ProgramError;
use nalgebra::DMatrix;

/// A sparse matrix given by `(row, col, value)` triplets.
///
/// ```
/// use mott_program::SparseMatrix;
/// let a = SparseMatrix::from_triplets(2, 3, &[(0, 0, 1.0), (1, 2, -2.0), (0, 0, 1.0)]).unwrap();
/// assert_eq!(a.nnz(), 2); // duplicates are summed
/// assert_eq!(a.to_dense()[(0, 0)], 2.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SparseMatrix {
    rows: usize,
    cols: usize,
    /// Sorted by (row, col), no duplicates, no zeros.
    entries: Vec<(usize, usize, f64)>,
}

impl SparseMatrix {
    /// Builds a matrix from triplets; duplicates are summed, zeros dropped.
    ///
    /// Fails when an entry is out of range or not finite.
    pub fn from_triplets(
        rows: usize,
        cols: usize,
        triplets: &[(usize, usize, f64)],
    ) -> Result<Self, ProgramError> {
        let mut entries = Vec::with_capacity(triplets.len());
        for (k, &(r, c, v)) in triplets.iter().enumerate() {
            if r >= rows || c >= cols {
                return Err(ProgramError::InvalidData {
                    binding: "sparse matrix".into(),
                    reason: format!("entry {k} at ({r}, {c}) is outside the {rows}x{cols} matrix"),
                });
            }
            if !v.is_finite() {
                return Err(ProgramError::NonFinite {
                    binding: "sparse matrix".into(),
                    what: "matrix entry",
                    index: k,
                });
            }
            entries.push((r, c, v));
        }
        entries.sort_by_key(|&(r, c, _)| (r, c));
        let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(entries.len());
        for (r, c, v) in entries {
            match merged.last_mut() {
                Some(last) if last.0 == r && last.1 == c => last.2 += v,
                _ => merged.push((r, c, v)),
            }
        }
        merged.retain(|e| e.2 != 0.0);
        Ok(Self {
            rows,
            cols,
            entries: merged,
        })
    }

    /// The nonzeros of a dense matrix.
    pub fn from_dense(m: &DMatrix<f64>) -> Result<Self, ProgramError> {
        let mut t = Vec::new();
        for r in 0..m.nrows() {
            for c in 0..m.ncols() {
                if m[(r, c)] != 0.0 {
                    t.push((r, c, m[(r, c)]));
                }
            }
        }
        Self::from_triplets(m.nrows(), m.ncols(), &t)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of stored nonzeros.
    pub fn nnz(&self) -> usize {
        self.entries.len()
    }

    /// The nonzeros, sorted by `(row, col)`.
    pub fn entries(&self) -> &[(usize, usize, f64)] {
        &self.entries
    }

    /// A dense copy.
    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.rows, self.cols);
        for &(r, c, v) in &self.entries {
            m[(r, c)] = v;
        }
        m
    }

    /// The lower triangle of `(A + A^T) / 2` (A square), sorted.
    pub(crate) fn symmetric_lower(&self) -> Vec<(usize, usize, f64)> {
        let mut t: Vec<(usize, usize, f64)> = Vec::with_capacity(self.entries.len());
        for &(r, c, v) in &self.entries {
            let (i, j) = if r >= c { (r, c) } else { (c, r) };
            let w = if r == c { v } else { 0.5 * v };
            t.push((i, j, w));
        }
        let m = SparseMatrix::from_triplets(self.rows, self.cols, &t)
            .expect("entries already validated");
        m.entries
    }
}

/// The indices of `entries` in their lexicographic order (ties in index
/// order): a counting sort by the first index, then each bucket (a few
/// entries: the rows of one column of a sparse pattern) by the second.
/// `O(len + max)` plus the short sorts, against `O(len log len)`
/// comparisons.
pub(crate) fn sorted_order(entries: &[(usize, usize)]) -> Vec<usize> {
    let n = entries.iter().map(|e| e.0 + 1).max().unwrap_or(0);
    let mut start = vec![0usize; n + 1];
    for &(c, _) in entries {
        start[c + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut next = start.clone();
    let mut order = vec![0; entries.len()];
    for (i, e) in entries.iter().enumerate() {
        order[next[e.0]] = i;
        next[e.0] += 1;
    }
    for k in 0..n {
        order[start[k]..start[k + 1]].sort_by_key(|&i| entries[i].1);
    }
    order
}

/// Sorts index pairs lexicographically, as `sort_unstable` does, by
/// [`sorted_order`].
pub(crate) fn sort_pairs(entries: &mut Vec<(usize, usize)>) {
    *entries = sorted_order(entries).iter().map(|&i| entries[i]).collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counting sorts order pairs as a comparison sort does, with
    /// duplicates, empty columns and an empty list.
    #[test]
    fn sort_pairs_is_the_lexicographic_order() {
        let mut state = 12345u64;
        let mut rnd = |m: usize| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            ((state >> 33) as usize) % m
        };
        for (n, len) in [(1, 0), (1, 5), (7, 40), (50, 300), (300, 50)] {
            let mut v: Vec<(usize, usize)> = (0..len).map(|_| (rnd(n), rnd(n))).collect();
            let mut want = v.clone();
            want.sort_unstable();
            let order = sorted_order(&v);
            let by_order: Vec<(usize, usize)> = order.iter().map(|&i| v[i]).collect();
            assert_eq!(by_order, want, "order: n = {n}, {len} entries");
            assert!(
                order.windows(2).all(|w| v[w[0]] != v[w[1]] || w[0] < w[1]),
                "ties in index order"
            );
            sort_pairs(&mut v);
            assert_eq!(v, want, "n = {n}, {len} entries");
        }
    }
}
