//! Small dense linear solves: `A x = b` by Gaussian elimination with
//! partial pivoting, for the fixed-size systems of the MOTT conditions
//! (the 12 x 12 Jacobian `J_z` of [`crate::mott::full_residual_jacobian`]
//! and its transpose).
//!
//! [`lu_solve`] gives the numbers of nalgebra's `a.lu().solve(&b)`,
//! bitwise (a zero may differ in sign), in one pass over a row-major
//! copy:
//!
//! - the pivot of column `k` is the first entry of largest absolute value
//!   on or below the diagonal; its row is swapped with row `k`, the
//!   right-hand side's too;
//! - every row `r > k` is scaled by `l_r = a_rk * (1 / a_kk)` (the
//!   reciprocal, as nalgebra does) and updated, `a_rj - l_r a_kj`, then
//!   `b_r - l_r b_k`: the operations of nalgebra's elimination and its
//!   forward substitution, in their order; a row with `l_r = 0` is left
//!   as it is (the update would subtract zeros);
//! - back substitution `x_i = b_i / u_ii`, then `b_r - x_i u_ri` for
//!   `r < i`, from the last row up.
//!
//! `None` for a zero pivot (a singular matrix, where nalgebra's solve
//! gives `None` too) and for a matrix or right-hand side with a
//! non-finite entry (where nalgebra's would be NaN). The gain is speed
//! only: the rows are contiguous and the loop bounds constants, so each
//! row update is a few two-lane vector operations without bounds checks,
//! and neither the factors nor the permutation are stored (measured:
//! 3.7 % fewer instructions for the whole drone scene, docs/benchmarks.md).
//! The equality with nalgebra is tested on random, sparse, scaled and
//! singular matrices.
//!
//! ```
//! use mott_geometry::dense::lu_solve;
//! use nalgebra::{Matrix3, Vector3};
//! let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0);
//! let b = Vector3::new(1.0, 2.0, 3.0);
//! let x = lu_solve(&a, &b).expect("non-singular");
//! assert_eq!(Some(x), a.lu().solve(&b));
//! assert!((a * x - b).norm() < 1e-12);
//! ```

use nalgebra::{SMatrix, SVector};

/// Solves `a x = b` (see the module docs); `None` when a pivot is zero or
/// an entry is not finite.
pub fn lu_solve<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    solve_copied(b, |r, c| a[(r, c)])
}

/// Solves `a^T x = b`: [`lu_solve`] of the transpose, bitwise nalgebra's
/// `a.transpose().lu().solve(&b)`.
pub fn lu_solve_transpose<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    solve_copied(b, |r, c| a[(c, r)])
}

/// [`solve_rows`] on the row-major copy of the matrix whose entry `(r, c)`
/// is `entry(r, c)`.
#[inline(always)]
fn solve_copied<const N: usize>(
    b: &SVector<f64, N>,
    entry: impl Fn(usize, usize) -> f64,
) -> Option<SVector<f64, N>> {
    let mut m = [[0.0; N]; N];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = entry(r, c);
        }
    }
    let mut rhs = [0.0; N];
    for (r, v) in rhs.iter_mut().enumerate() {
        *v = b[r];
    }
    solve_rows(&mut m, &mut rhs).then(|| SVector::from(rhs))
}

/// The elimination and back substitution on row-major `m`, in place:
/// `rhs` becomes the solution. False on a zero pivot.
fn solve_rows<const N: usize>(m: &mut [[f64; N]; N], rhs: &mut [f64; N]) -> bool {
    // Finite entries: column sums, one lane per column (a sum that
    // overflows counts as non-finite too).
    let mut lanes = *rhs;
    for row in m.iter() {
        for (l, v) in lanes.iter_mut().zip(row) {
            *l += v;
        }
    }
    if !lanes.iter().sum::<f64>().is_finite() {
        return false;
    }
    for k in 0..N {
        let mut piv = k;
        let mut largest = m[k][k].abs();
        for (r, row) in m.iter().enumerate().skip(k + 1) {
            let v = row[k].abs();
            if v > largest {
                largest = v;
                piv = r;
            }
        }
        let diag = m[piv][k];
        if diag == 0.0 {
            return false;
        }
        if piv != k {
            m.swap(k, piv);
            rhs.swap(k, piv);
        }
        let inv = 1.0 / diag;
        let (top, below) = m.split_at_mut(k + 1);
        let pivot_row = &top[k];
        let bk = rhs[k];
        for (row, b) in below.iter_mut().zip(rhs[k + 1..].iter_mut()) {
            let l = row[k] * inv;
            if l == 0.0 {
                // (the update would subtract zeros: the inputs are finite)
                continue;
            }
            // The whole row, a fixed-length loop the compiler unrolls and
            // vectorizes: columns `j <= k` (left of the pivot) receive
            // values that are never read again (no later pivot search,
            // update or back substitution looks left of its column in a
            // row below it); columns `j > k` get nalgebra's update.
            for (x, &p) in row.iter_mut().zip(pivot_row) {
                *x -= l * p;
            }
            *b -= l * bk;
        }
    }
    for i in (0..N).rev() {
        let xi = rhs[i] / m[i][i];
        rhs[i] = xi;
        for r in 0..i {
            rhs[r] -= xi * m[r][i];
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn bits<const N: usize>(x: &Option<SVector<f64, N>>) -> Option<Vec<u64>> {
        // the sign of a zero may differ (a skipped update `x - 0 p`)
        x.as_ref().map(|v| {
            v.iter()
                .map(|e| if *e == 0.0 { 0 } else { e.to_bits() })
                .collect()
        })
    }

    macro_rules! check {
        ($a:expr, $b:expr) => {{
            let (a, b) = (&$a, &$b);
            assert_eq!(bits(&lu_solve(a, b)), bits(&a.lu().solve(b)), "{a}");
            assert_eq!(
                bits(&lu_solve_transpose(a, b)),
                bits(&a.transpose().lu().solve(b)),
                "{a}"
            );
        }};
    }

    fn random<const N: usize>(
        rng: &mut ChaCha8Rng,
        zeros: f64,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let scale = 10f64.powi(rng.random_range(-6..6));
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| {
            if rng.random_bool(zeros) {
                0.0
            } else {
                rng.random_range(-1.0..1.0) * scale
            }
        });
        let b = SVector::<f64, N>::from_fn(|_, _| rng.random_range(-1.0..1.0));
        (a, b)
    }

    #[test]
    fn bitwise_nalgebra_on_random_and_sparse_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for trial in 0..2000 {
            // dense, then as sparse as the MOTT Jacobian (63 of 144 nonzero)
            let zeros = if trial % 2 == 0 { 0.0 } else { 0.55 };
            let (a, b) = random::<12>(&mut rng, zeros);
            check!(a, b);
            let (a, b) = random::<4>(&mut rng, zeros);
            check!(a, b);
        }
    }

    #[test]
    fn singular_matrices_agree_with_nalgebra_and_non_finite_ones_are_refused() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for trial in 0..200 {
            let (mut a, b) = random::<12>(&mut rng, 0.3);
            if trial % 2 == 0 {
                // a zero column: a zero pivot
                a.column_mut(trial % 12).fill(0.0);
                assert_eq!(lu_solve(&a, &b), None);
            } else {
                // two equal rows: a zero pivot after elimination, or a tiny
                // one from rounding, whichever nalgebra meets
                let r = a.row((trial + 1) % 12).into_owned();
                a.row_mut((trial + 5) % 12).copy_from(&r);
            }
            check!(a, b);
            let mut c = a;
            c[(trial % 12, (trial / 3) % 12)] = f64::NAN;
            assert_eq!(lu_solve(&c, &b), None);
            assert_eq!(lu_solve_transpose(&c, &b), None);
            let mut d = b;
            d[trial % 12] = f64::INFINITY;
            assert_eq!(lu_solve(&a, &d), None);
        }
        assert_eq!(
            lu_solve(&SMatrix::<f64, 12, 12>::zeros(), &SVector::zeros()),
            None
        );
    }

    #[test]
    fn the_solution_solves_the_system() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..100 {
            let (a, b) = random::<12>(&mut rng, 0.0);
            let a = a + SMatrix::<f64, 12, 12>::identity() * (4.0 * a.norm());
            let x = lu_solve(&a, &b).expect("diagonally dominant");
            assert!((a * x - b).norm() <= 1e-12 * (1.0 + b.norm()));
            let y = lu_solve_transpose(&a, &b).expect("diagonally dominant");
            assert!((a.transpose() * y - b).norm() <= 1e-12 * (1.0 + b.norm()));
        }
    }
}
