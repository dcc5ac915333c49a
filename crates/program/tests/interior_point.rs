//! The conformance suite on the pure-Rust interior-point backend, with
//! both barrier updates, and its multipliers against Ipopt's.

mod conformance;

use mott_program::{InteriorPointSettings, InteriorPointSolver, IpoptSolver, MuStrategy, Solver};

fn monotone() -> InteriorPointSolver {
    InteriorPointSolver::new()
}

fn adaptive() -> InteriorPointSolver {
    InteriorPointSolver::new().with_settings(InteriorPointSettings {
        mu_strategy: MuStrategy::Adaptive,
        ..Default::default()
    })
}

macro_rules! suite {
    ($($name:ident),* $(,)?) => {
        mod monotone_mu {
            use super::*;
            $(#[test] fn $name() {
                let p = conformance::$name();
                let r = monotone().solve(&p.prog).unwrap();
                conformance::check(&p, &r, 1e-6, 1e-7);
                assert!(r.details().exact_hessian);
            })*
        }
        mod adaptive_mu {
            use super::*;
            $(#[test] fn $name() {
                let p = conformance::$name();
                let r = adaptive().solve(&p.prog).unwrap();
                conformance::check(&p, &r, 1e-6, 1e-7);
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

/// Every problem of the suite, in one place, so that a new problem of the
/// suite cannot be forgotten here.
#[test]
fn all_conformance_problems() {
    for p in conformance::all() {
        let r = monotone().solve(&p.prog).unwrap();
        conformance::check(&p, &r, 1e-6, 1e-7);
    }
}

/// Iteration counts comparable with Ipopt's, and the same multipliers
/// (sign convention included).
#[test]
fn iterations_and_multipliers_match_ipopt() {
    for p in conformance::all() {
        let ours = monotone().solve(&p.prog).unwrap();
        let ipopt = IpoptSolver::new().solve(&p.prog).unwrap();
        let (a, b) = (ours.details().iterations, ipopt.details().iterations);
        assert!(a <= 2 * b + 10, "{}: {a} iterations, Ipopt {b}", p.name);
        for (binding, (c, d)) in p.prog.constraints().iter().zip(
            ours.constraint_reports()
                .iter()
                .zip(ipopt.constraint_reports()),
        ) {
            let _ = binding;
            for (u, v) in c.duals.iter().zip(&d.duals) {
                assert!(
                    (u - v).abs() <= 1e-4 * v.abs().max(1.0),
                    "{}: {} duals {:?}, Ipopt {:?}",
                    p.name,
                    c.name,
                    c.duals,
                    d.duals
                );
            }
        }
        for (u, v) in ours
            .bound_lower_duals()
            .iter()
            .zip(ipopt.bound_lower_duals())
        {
            assert!(
                (u - v).abs() <= 1e-4 * v.abs().max(1.0),
                "{}: z_L {u} vs {v}",
                p.name
            );
        }
        for (u, v) in ours
            .bound_upper_duals()
            .iter()
            .zip(ipopt.bound_upper_duals())
        {
            assert!(
                (u - v).abs() <= 1e-4 * v.abs().max(1.0),
                "{}: z_U {u} vs {v}",
                p.name
            );
        }
    }
}
