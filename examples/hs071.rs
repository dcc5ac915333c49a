//! Hock-Schittkowski problem 71, the example that ships with Ipopt, solved
//! with the `program` crate by Ipopt and by NLopt (SLSQP and the augmented
//! Lagrangian). Run: `cargo run --release --example hs071`.
//!
//! ```text
//!   minimize   x0 x3 (x0 + x1 + x2) + x2
//!   subject to x0 x1 x2 x3 >= 25
//!              x0^2 + x1^2 + x2^2 + x3^2 = 40
//!              1 <= x <= 5,   start (1, 5, 5, 1)
//! ```
//!
//! Published optimum: f* = 17.0140173 at x* = (1, 4.7430, 3.8211, 1.3794).

use mott::program::*;

/// The objective, written once over a generic scalar.
struct Cost;
impl DifferentiableFunction for Cost {
    fn num_inputs(&self) -> usize {
        4
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
        y[0] = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    }
}

/// Both constraints as one vector function.
struct Constraints;
impl DifferentiableFunction for Constraints {
    fn num_inputs(&self) -> usize {
        4
    }
    fn num_outputs(&self) -> usize {
        2
    }
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
        y[0] = x[0] * x[1] * x[2] * x[3];
        y[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    let cost = prog.add_cost(AutoDiff::new(Cost), &x)?;
    prog.set_description(&cost, "hs071 objective")?;
    let cons = prog.add_constraint(
        AutoDiff::new(Constraints),
        [25.0, 40.0],
        [f64::INFINITY, 40.0],
        &x,
    )?;
    prog.set_description(&cons, "product >= 25, sphere = 40")?;
    prog.add_bounding_box_constraint(1.0, 5.0, &x)?;
    prog.set_initial_guess(&x, &[1.0, 5.0, 5.0, 1.0])?;

    println!("HS071, published optimum f* = 17.0140173\n");
    println!("{:<28} {:>14} {:>6} {:>9}  x", "solver", "f", "iter", "ms");
    let solvers: Vec<(&str, Box<dyn Solver>)> = vec![
        ("Ipopt (exact Hessian)", Box::new(IpoptSolver::new())),
        (
            "Ipopt (limited-memory)",
            Box::new(IpoptSolver::new().with_settings(IpoptSettings {
                hessian: HessianApproximation::LimitedMemory,
                ..Default::default()
            })),
        ),
        (
            "NLopt LD_SLSQP",
            Box::new(NloptSolver::new(NloptAlgorithm::Slsqp)),
        ),
        (
            "NLopt AUGLAG + LD_LBFGS",
            Box::new(NloptSolver::new(NloptAlgorithm::AugLag(
                LocalAlgorithm::Lbfgs,
            ))),
        ),
    ];
    for (name, solver) in solvers {
        let r = solver.solve(&prog)?;
        let xs = r.get_solution(&x);
        println!(
            "{name:<28} {:>14.7} {:>6} {:>9.3}  ({:.4}, {:.4}, {:.4}, {:.4})  {}",
            r.optimal_cost(),
            r.details().iterations,
            r.details().wall_time.as_secs_f64() * 1e3,
            xs[0],
            xs[1],
            xs[2],
            xs[3],
            r.solution_result()
        );
        if !r.is_success() {
            return Err(format!("{name}: {}", r.failure_reason().unwrap_or_default()).into());
        }
    }
    Ok(())
}
