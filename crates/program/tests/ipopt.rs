//! The conformance suite on the Ipopt backend, with the exact Hessian and
//! with the limited-memory one.

mod conformance;

use mott_program::{HessianApproximation, IpoptSettings, IpoptSolver, Solver};

fn exact() -> IpoptSolver {
    IpoptSolver::new()
}

fn limited_memory() -> IpoptSolver {
    IpoptSolver::new().with_settings(IpoptSettings {
        hessian: HessianApproximation::LimitedMemory,
        ..Default::default()
    })
}

macro_rules! suite {
    ($($name:ident),* $(,)?) => {
        mod exact_hessian {
            use super::*;
            $(#[test] fn $name() {
                let p = conformance::$name();
                let r = exact().solve(&p.prog).unwrap();
                conformance::check(&p, &r, 1e-6, 1e-7);
                assert!(r.details().exact_hessian);
            })*
        }
        mod limited_memory_hessian {
            use super::*;
            $(#[test] fn $name() {
                let p = conformance::$name();
                let r = limited_memory().solve(&p.prog).unwrap();
                conformance::check(&p, &r, 1e-5, 1e-6);
                assert!(!r.details().exact_hessian);
            })*
        }
    };
}

suite!(
    hs071,
    hs071_handwritten,
    rosenbrock,
    rosenbrock_disk,
    sparse_qp,
    hs006,
    hs007,
    hs028,
    hs035,
    hs040,
    hs076,
    hs100
);

/// The exact Hessian takes few iterations on HS071 (Ipopt's own example
/// reports 8).
#[test]
fn hs071_iterations_and_multipliers() {
    let p = conformance::hs071();
    let r = exact().solve(&p.prog).unwrap();
    assert!(
        r.details().iterations <= 10,
        "{} iterations",
        r.details().iterations
    );
    // The product constraint is active at its lower bound: lambda <= 0;
    // the sphere constraint is an equality.
    let duals = r.get_dual_solution(&p.prog.constraints()[0]).unwrap();
    assert!(duals[0] < -1e-3, "{duals}");
    // x0 = 1 is on its lower bound: z_L > 0.
    assert!(r.bound_lower_duals()[0] > 1e-3);
    assert_eq!(r.details().iteration_log.len(), r.details().iterations + 1);
}
