//! A dedicated simplex method for the minimum-scaling LP (4 unknowns).
//!
//! The LP `min c . z  s.t.  G z <= h` with `z = (x, alpha)` in `R^4` and
//! `m` rows (`m` = facets of both bodies, 8..40 here) has the dual
//!
//! ```text
//!     min  h . y   s.t.  G^T y = -c,  y >= 0     (4 equality rows)
//! ```
//!
//! a standard-form LP whose bases are 4 x 4. This module runs the
//! two-phase revised simplex method on it (artificial start basis,
//! Dantzig pricing with Bland's rule after a few iterations against
//! cycling, a fresh 4 x 4 LU per iteration: no drift). The simplex
//! multipliers `pi` of the optimal basis are the primal solution
//! (`B^T pi = c_B` says the four basic rows are active); the result is
//! accepted only with a certificate, primal feasibility `G z <= h + tol`
//! (dual feasibility and equal objectives hold by construction), and the
//! four active rows are returned for the derivative. `None` means "no
//! certificate" and the caller uses clarabel.

use nalgebra::{Matrix4, Vector4};

/// The optimal primal `z` and the four active (basic) rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmallLpSolution {
    /// The primal solution `z`.
    pub z: Vector4<f64>,
    /// The optimal value `c . z`.
    pub value: f64,
    /// The basic rows of `G` (active constraints).
    pub active: [usize; 4],
}

/// Solves `min c . z s.t. g_k . z <= h_k` (rows `g`), see the module docs.
pub fn solve_small_lp(c: &Vector4<f64>, g: &[Vector4<f64>], h: &[f64]) -> Option<SmallLpSolution> {
    let m = g.len();
    if h.len() != m || m < 4 {
        return None;
    }
    // dual standard form: columns col_k = g_k, rhs d = -c (rows with negative
    // rhs are negated so that the artificial start is feasible)
    let mut sign = Vector4::repeat(1.0);
    for r in 0..4 {
        if -c[r] < 0.0 {
            sign[r] = -1.0;
        }
    }
    let d = (-c).component_mul(&sign);
    let col = |k: usize| -> Vector4<f64> {
        if k < m {
            g[k].component_mul(&sign)
        } else {
            let mut e = Vector4::zeros();
            e[k - m] = 1.0;
            e
        }
    };
    let mut basis = [m, m + 1, m + 2, m + 3];
    let scale = g.iter().fold(0.0f64, |s, v| s.max(v.amax())).max(1e-300);
    let tol = 1e-12 * scale;
    for phase in 0..2 {
        let cost = |k: usize| -> f64 {
            match (phase, k < m) {
                (0, true) => 0.0,
                (0, false) => 1.0,
                (_, true) => h[k],
                (_, false) => 0.0,
            }
        };
        let mut it = 0;
        loop {
            it += 1;
            if it > 50 * (m + 4) {
                return None;
            }
            let mut b = Matrix4::zeros();
            for (i, &k) in basis.iter().enumerate() {
                b.set_column(i, &col(k));
            }
            let lu = b.lu();
            let yb = lu.solve(&d)?;
            let cb = Vector4::new(
                cost(basis[0]),
                cost(basis[1]),
                cost(basis[2]),
                cost(basis[3]),
            );
            let pi = b.transpose().lu().solve(&cb)?;
            // pricing (artificials never re-enter)
            let bland = it > 20;
            let mut enter = None;
            let mut best = -tol;
            for k in 0..m {
                if basis.contains(&k) {
                    continue;
                }
                let rc = cost(k) - pi.dot(&col(k));
                if rc < best {
                    enter = Some(k);
                    if bland {
                        break;
                    }
                    best = rc;
                }
            }
            let Some(e) = enter else {
                if phase == 0 {
                    let infeas: f64 = (0..4).filter(|&i| basis[i] >= m).map(|i| yb[i]).sum();
                    if infeas > 1e-9 * d.amax().max(1.0) {
                        return None;
                    }
                    // drive zero-level artificials out where possible
                    for i in 0..4 {
                        if basis[i] < m {
                            continue;
                        }
                        for k in 0..m {
                            if basis.contains(&k) {
                                continue;
                            }
                            let w = lu.solve(&col(k))?;
                            if w[i].abs() > 1e-9 {
                                basis[i] = k;
                                break;
                            }
                        }
                    }
                    if basis.iter().any(|&k| k >= m) {
                        return None; // degenerate rank: let clarabel decide
                    }
                } else {
                    let z = Vector4::new(pi[0], pi[1], pi[2], pi[3]).component_mul(&sign);
                    // certificate: primal feasibility (pi here solves B^T pi = h_B in
                    // the sign-flipped frame, so z = -sign * pi ... see below)
                    return finish(c, g, h, &basis, z);
                }
                break;
            };
            let w = lu.solve(&col(e))?;
            let mut leave = None;
            let mut ratio = f64::INFINITY;
            for i in 0..4 {
                if w[i] > 1e-12 {
                    let r = yb[i].max(0.0) / w[i];
                    if r < ratio - 1e-15
                        || (bland
                            && (r - ratio).abs() <= 1e-15
                            && leave.is_some_and(|l: usize| basis[i] < basis[l]))
                    {
                        ratio = r;
                        leave = Some(i);
                    }
                }
            }
            let l = leave?; // unbounded dual: primal infeasible
            basis[l] = e;
        }
    }
    None
}

/// Recovers the primal from the optimal basis and checks it.
fn finish(
    c: &Vector4<f64>,
    g: &[Vector4<f64>],
    h: &[f64],
    basis: &[usize; 4],
    _pi: Vector4<f64>,
) -> Option<SmallLpSolution> {
    // the four basic rows are active: g_k . z = h_k
    let mut a = Matrix4::zeros();
    let mut r = Vector4::zeros();
    for (i, &k) in basis.iter().enumerate() {
        a.set_row(i, &g[k].transpose());
        r[i] = h[k];
    }
    let z = a.lu().solve(&r)?;
    let scale = h.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    for (gk, hk) in g.iter().zip(h) {
        if gk.dot(&z) > hk + 1e-9 * scale {
            return None;
        }
    }
    Some(SmallLpSolution {
        z,
        value: c.dot(&z),
        active: *basis,
    })
}
