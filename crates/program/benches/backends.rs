//! Benchmark: Ipopt 3.11 (MUMPS) against the pure-Rust interior-point
//! backend, on the unicycle trajectory problem of `chain.rs` (N = 100,
//! 500, 2000 steps, hand-written dynamics) and on every problem of the
//! conformance suite.
//!
//! For each problem and solver it prints the median over runs of the total
//! wall time, the iterations, the time per iteration, the time in
//! function and derivative evaluations (the same assembly code for both
//! solvers) and the solver's own time per iteration (the rest: linear
//! algebra, line search). Run: `cargo bench -p mott-program --bench
//! backends`; `MOTT_BENCH_RUNS` sets the number of runs (default 5),
//! `MOTT_BENCH_SIZES` the unicycle sizes (default `100,500,2000`).

#[allow(dead_code)]
#[path = "chain.rs"]
mod chain;
#[path = "../tests/conformance/mod.rs"]
mod conformance;

use mott_program::*;
use std::time::Duration;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

struct Row {
    iterations: usize,
    total: f64,
    eval: f64,
    status: SolutionResult,
    cost: f64,
}

fn run(solver: &dyn Solver, prog: &MathematicalProgram, runs: usize) -> Row {
    let (mut total, mut eval) = (vec![], vec![]);
    let mut last = None;
    for _ in 0..runs {
        let r = solver.solve(prog).expect("solve");
        let d = r.details();
        total.push(ms(d.wall_time));
        eval.push(ms(d.eval_time));
        last = Some((d.iterations, r.solution_result(), r.optimal_cost()));
    }
    let (iterations, status, cost) = last.expect("at least one run");
    Row {
        iterations,
        total: median(total),
        eval: median(eval),
        status,
        cost,
    }
}

fn print_pair(name: &str, prog: &MathematicalProgram, runs: usize) -> (f64, f64) {
    let ipopt = run(&IpoptSolver::new(), prog, runs);
    let ours = run(&InteriorPointSolver::new(), prog, runs);
    for (solver, r) in [("Ipopt", &ipopt), ("InteriorPoint", &ours)] {
        let it = r.iterations.max(1) as f64;
        println!(
            "{:<16} {:>6} {:>6} {:<14} {:>5} {:>9.2} {:>8.3} {:>8.2} {:>9.3} {:>14.7e} {:?}",
            name,
            prog.num_vars(),
            prog.num_constraint_rows(),
            solver,
            r.iterations,
            r.total,
            r.total / it,
            r.eval,
            (r.total - r.eval) / it,
            r.cost,
            r.status
        );
    }
    (
        ipopt.total / ipopt.iterations.max(1) as f64,
        ours.total / ours.iterations.max(1) as f64,
    )
}

fn main() {
    let runs: usize = std::env::var("MOTT_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let sizes: Vec<usize> = std::env::var("MOTT_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![100, 500, 2000]);
    println!(
        "Ipopt 3.11 + MUMPS vs the pure-Rust interior point, exact Hessians, {runs} runs, medians"
    );
    println!(
        "{:<16} {:>6} {:>6} {:<14} {:>5} {:>9} {:>8} {:>8} {:>9} {:>14} status",
        "problem",
        "vars",
        "rows",
        "solver",
        "iter",
        "total ms",
        "ms/iter",
        "eval ms",
        "own/iter",
        "cost"
    );
    let mut ratios = Vec::new();
    for &n in &sizes {
        let prog = chain::unicycle(n, true);
        let (a, b) = print_pair(&format!("unicycle N={n}"), &prog, runs);
        ratios.push((format!("unicycle N={n}"), a / b));
    }
    for p in conformance::all() {
        let (a, b) = print_pair(p.name, &p.prog, runs);
        ratios.push((p.name.to_owned(), a / b));
    }
    println!();
    println!("per-iteration speed-up (Ipopt ms/iter over InteriorPoint ms/iter):");
    for (name, r) in ratios {
        println!("  {name:<18} {r:>6.1}x");
    }
}
