//! Small linear programs through clarabel.
//!
//! `min c . x  s.t.  G x <= h` (and optionally `E x = f`), dense input.
//! Used for the superquadric bounds `ybar` (one LP per facet) and as the
//! reference solver of the minimum-scaling query.

use crate::error::{GeometryError, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// The solution of an LP.
#[derive(Debug, Clone)]
pub struct LpSolution {
    /// Primal solution.
    pub x: Vec<f64>,
    /// Multipliers of the inequalities (non-negative), then of the equalities.
    pub duals: Vec<f64>,
    /// Optimal value.
    pub value: f64,
}

/// Solves `min c . x s.t. G x <= h, E x = f` (rows of `G` then `E`, dense,
/// row-major). `what` names the LP in errors.
pub fn solve_lp(
    c: &[f64],
    g: &[Vec<f64>],
    h: &[f64],
    e: &[Vec<f64>],
    f: &[f64],
    what: &str,
) -> Result<LpSolution> {
    let n = c.len();
    let rows: Vec<&Vec<f64>> = e.iter().chain(g.iter()).collect();
    let m = rows.len();
    // column-major CSC of [E; G]
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for (i, r) in rows.iter().enumerate() {
            if r[j] != 0.0 {
                rowval.push(i);
                nzval.push(r[j]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, n, colptr, rowval, nzval);
    let p = CscMatrix::<f64>::zeros((n, n));
    let b: Vec<f64> = f.iter().chain(h.iter()).copied().collect();
    let mut cones = Vec::new();
    if !e.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(e.len()));
    }
    if !g.is_empty() {
        cones.push(SupportedConeT::NonnegativeConeT(g.len()));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .max_iter(200)
        .build()
        .map_err(|e| GeometryError::Lp {
            what: what.into(),
            status: format!("settings: {e:?}"),
        })?;
    let mut solver =
        DefaultSolver::new(&p, c, &a, &b, &cones, settings).map_err(|e| GeometryError::Lp {
            what: what.into(),
            status: format!("setup: {e:?}"),
        })?;
    solver.solve();
    let s = &solver.solution;
    match s.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let mut duals: Vec<f64> = s.z[e.len()..].to_vec();
            duals.extend_from_slice(&s.z[..e.len()]);
            Ok(LpSolution {
                x: s.x.clone(),
                duals,
                value: s.obj_val,
            })
        }
        st => Err(GeometryError::Lp {
            what: what.into(),
            status: format!("{st:?}"),
        }),
    }
}
