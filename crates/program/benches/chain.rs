//! Benchmark: a discretized trajectory problem large enough to measure what
//! the assembly costs against Ipopt's own linear algebra.
//!
//! A unicycle `s = (px, py, theta, v)`, `u = (a, omega)` drives from
//! (0, 0) to (10, 0) in 10 s around a disk of radius 1 at (5, 0.1), with
//! explicit Euler dynamics on N steps:
//!
//! ```text
//!   min  sum_k h (a_k^2 + omega_k^2)
//!   s.t. s_{k+1} = s_k + h f(s_k, u_k)            (4 rows per step)
//!        (px_k - 5)^2 + (py_k - 0.1)^2 >= 1        (1 row per knot)
//!        |a_k| <= 2, |omega_k| <= 2, s_0 and s_N fixed
//! ```
//!
//! With N = 2000: 12,004 variables and 10,001 constraint rows. Start: the
//! straight line at 1 m/s (through the disk).
//!
//! For each way of writing the dynamics (automatic derivatives, and
//! hand-written with sparse Jacobian and Hessian) it prints the median over
//! runs of the time per Ipopt iteration, split into function evaluations
//! (f, g), derivative evaluations (gradient, Jacobian, Hessian of the
//! Lagrangian) and Ipopt's own time (MUMPS, line search). Run: `cargo bench
//! -p mott-program --bench chain` (or `make bench`); `MOTT_BENCH_RUNS`
//! sets the number of runs (default 5).

use mott_program::*;
use std::time::Duration;

/// The Euler defect `s_{k+1} - s_k - h f(s_k, u_k)`, inputs
/// `(s_k, u_k, s_{k+1})`, written once over a generic scalar.
struct DynamicsAd(f64);
impl DifferentiableFunction for DynamicsAd {
    fn num_inputs(&self) -> usize {
        10
    }
    fn num_outputs(&self) -> usize {
        4
    }
    fn eval<T: Scalar>(&self, z: &[T], y: &mut [T]) {
        let h = self.0;
        let (px, py, th, v, a, om) = (z[0], z[1], z[2], z[3], z[4], z[5]);
        y[0] = z[6] - px - v * th.cos() * h;
        y[1] = z[7] - py - v * th.sin() * h;
        y[2] = z[8] - th - om * h;
        y[3] = z[9] - v - a * h;
    }
}

/// The same defect with hand-written sparse derivatives.
struct DynamicsHand(f64);
impl Evaluator for DynamicsHand {
    fn num_inputs(&self) -> usize {
        10
    }
    fn num_outputs(&self) -> usize {
        4
    }
    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        vec![
            (0, 0),
            (0, 2),
            (0, 3),
            (0, 6),
            (1, 1),
            (1, 2),
            (1, 3),
            (1, 7),
            (2, 2),
            (2, 5),
            (2, 8),
            (3, 3),
            (3, 4),
            (3, 9),
        ]
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(2, 2), (3, 2)])
    }
    fn eval(&self, z: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let h = self.0;
        let (c, s) = (z[2].cos(), z[2].sin());
        y[0] = z[6] - z[0] - z[3] * c * h;
        y[1] = z[7] - z[1] - z[3] * s * h;
        y[2] = z[8] - z[2] - z[5] * h;
        y[3] = z[9] - z[3] - z[4] * h;
        Ok(())
    }
    fn jacobian(&self, z: &[f64], j: &mut [f64]) -> Result<(), EvalError> {
        let h = self.0;
        let (c, s, v) = (z[2].cos(), z[2].sin(), z[3]);
        j.copy_from_slice(&[
            -1.0,
            v * s * h,
            -c * h,
            1.0,
            -1.0,
            -v * c * h,
            -s * h,
            1.0,
            -1.0,
            -h,
            1.0,
            -1.0,
            -h,
            1.0,
        ]);
        Ok(())
    }
    fn hessian(&self, z: &[f64], l: &[f64], out: &mut [f64]) -> Result<(), EvalError> {
        let h = self.0;
        let (c, s, v) = (z[2].cos(), z[2].sin(), z[3]);
        // d2/dth2: l0 v c h + l1 v s h; d2/dth dv: l0 s h - l1 c h.
        out[0] = l[0] * v * c * h + l[1] * v * s * h;
        out[1] = l[0] * s * h - l[1] * c * h;
        Ok(())
    }
}

struct Disk;
impl DifferentiableFunction for Disk {
    fn num_inputs(&self) -> usize {
        2
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, p: &[T], y: &mut [T]) {
        let (dx, dy) = (p[0] - 5.0, p[1] - 0.1);
        y[0] = dx * dx + dy * dy;
    }
}

/// The unicycle problem with `n` steps.
pub fn unicycle(n: usize, hand: bool) -> MathematicalProgram {
    let h = 10.0 / n as f64;
    let mut prog = MathematicalProgram::new();
    let s = prog.new_continuous_variables_matrix(n + 1, 4, "s");
    let u = prog.new_continuous_variables_matrix(n, 2, "u");
    let controls = u.as_vector().clone();
    let q = SparseMatrix::from_triplets(
        controls.len(),
        controls.len(),
        &(0..controls.len())
            .map(|i| (i, i, 2.0 * h))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    prog.add_quadratic_cost(&q, &vec![0.0; controls.len()], 0.0, &controls)
        .unwrap();
    for k in 0..n {
        let vars = Variables::concat(&[&s.row(k), &u.row(k), &s.row(k + 1)]);
        if hand {
            prog.add_constraint(DynamicsHand(h), 0.0, 0.0, &vars)
                .unwrap();
        } else {
            prog.add_constraint(AutoDiff::new(DynamicsAd(h)), 0.0, 0.0, &vars)
                .unwrap();
        }
    }
    for k in 0..=n {
        prog.add_constraint(AutoDiff::new(Disk), 1.0, f64::INFINITY, &s.row(k).head(2))
            .unwrap();
    }
    prog.add_bounding_box_constraint(-2.0, 2.0, &controls)
        .unwrap();
    prog.add_bounding_box_constraint(0.0, 0.0, &s.row(0))
        .unwrap();
    prog.add_bounding_box_constraint([10.0, 0.0, 0.0, 0.0], [10.0, 0.0, 0.0, 0.0], &s.row(n))
        .unwrap();
    for k in 0..=n {
        let px = 10.0 * k as f64 / n as f64;
        prog.set_initial_guess(&s.row(k), &[px, 0.0, 0.0, 1.0])
            .unwrap();
    }
    prog
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() {
    let runs: usize = std::env::var("MOTT_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let n = 2000;
    println!(
        "unicycle trajectory, N = {n} steps, {runs} runs, medians (Ipopt 3.11 + MUMPS, exact Hessian)"
    );
    println!(
        "{:<13} {:>6} {:>6} {:>5} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7}",
        "dynamics",
        "vars",
        "rows",
        "iter",
        "total ms",
        "ms/iter",
        "f,g",
        "derivs",
        "Ipopt",
        "eval %"
    );
    for hand in [false, true] {
        let prog = unicycle(n, hand);
        let (mut total, mut per_iter, mut fun, mut der, mut own, mut share) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let mut iters = 0;
        for _ in 0..runs {
            let r = IpoptSolver::new().solve(&prog).expect("solve");
            assert!(r.is_success(), "{:?}", r.failure_reason());
            let d = r.details();
            iters = d.iterations.max(1);
            let it = iters as f64;
            let f_g = ms(d.eval_times[0] + d.eval_times[2]);
            let derivs = ms(d.eval_times[1] + d.eval_times[3] + d.eval_times[4]);
            let wall = ms(d.wall_time);
            total.push(wall);
            per_iter.push(wall / it);
            fun.push(f_g / it);
            der.push(derivs / it);
            own.push((wall - f_g - derivs) / it);
            share.push(100.0 * (f_g + derivs) / wall);
        }
        println!(
            "{:<13} {:>6} {:>6} {:>5} {:>9.1} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>6.1}%",
            if hand { "hand-written" } else { "AutoDiff" },
            prog.num_vars(),
            prog.num_constraint_rows(),
            iters,
            median(total),
            median(per_iter),
            median(fun),
            median(der),
            median(own),
            median(share)
        );
    }
}
