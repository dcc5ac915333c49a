//! Per-call cost of the 12 x 12 solves of the MOTT conditions: the one-pass
//! elimination of [`mott_geometry::dense`] against nalgebra's `lu().solve()`
//! (which it reproduces bitwise), on the Jacobians `J_z` of the static
//! scene's pairs at their MOTT solutions (rho 3, one-sided smoothing).
//!
//! `cargo bench -p mott-geometry --bench dense` prints, for `J_z x = b` and
//! `J_z^T y = b`, the median over `BATCHES` batches of the time per solve
//! over all the pairs' matrices (`--quick`: fewer batches).

use mott_geometry::dense::{lu_solve, lu_solve_transpose};
use mott_geometry::mott::full_residual_jacobian;
use mott_geometry::scene::StaticScene;
use mott_geometry::{MottSolver, SmoothPolytope, Smoothing};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;
use std::time::Instant;

type Jacobian = SMatrix<f64, 12, 12>;
type Rhs = SVector<f64, 12>;

/// Median over `batches` of the time per call (ns) of `f` over `systems`.
fn per_call_ns(
    systems: &[(Jacobian, Rhs)],
    batches: usize,
    f: impl Fn(&Jacobian, &Rhs) -> Option<Rhs>,
) -> f64 {
    let mut v: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for (a, b) in systems {
                black_box(f(black_box(a), black_box(b)));
            }
            t.elapsed().as_secs_f64() * 1e9 / systems.len() as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let scene = StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))
    .expect("scene");
    let quick = std::env::args().any(|a| a == "--quick");
    let batches = if quick { 5 } else { 51 };
    let solver = MottSolver::default();
    let mut systems = Vec::new();
    for [a, b] in &scene.pairs {
        let (Ok(sa), Ok(sb)) = (
            SmoothPolytope::new(&a.polytope, 3, Smoothing::OneSided),
            SmoothPolytope::new(&b.polytope, 3, Smoothing::OneSided),
        ) else {
            continue;
        };
        let Ok(sol) = solver.query(&sa, &a.pose, &sb, &b.pose) else {
            continue;
        };
        let (r, jz) = full_residual_jacobian(&sa, &a.pose, &sb, &b.pose, &sol.unknowns);
        // a right-hand side of the Newton steps' size
        let b = r + Rhs::from_fn(|i, _| 1e-3 * (i as f64 + 1.0));
        systems.push((jz, b));
    }
    println!(
        "12 x 12 MOTT Jacobians of {} static pairs, ns per solve (median of {batches} batches):",
        systems.len()
    );
    let rows = [
        (
            "J_z x = b, nalgebra lu().solve()",
            per_call_ns(&systems, batches, |a, b| a.lu().solve(b)),
        ),
        (
            "J_z x = b, dense::lu_solve",
            per_call_ns(&systems, batches, lu_solve),
        ),
        (
            "J_z^T y = b, nalgebra transpose().lu().solve()",
            per_call_ns(&systems, batches, |a, b| a.transpose().lu().solve(b)),
        ),
        (
            "J_z^T y = b, dense::lu_solve_transpose",
            per_call_ns(&systems, batches, lu_solve_transpose),
        ),
    ];
    for (name, ns) in rows {
        println!("  {name:<48} {ns:>8.1} ns");
    }
}
