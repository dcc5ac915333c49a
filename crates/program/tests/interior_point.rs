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

/// With Ipopt's refinement target (`residual_ratio_max` 1e-10, the
/// trajectory solves' setting) every problem is solved too, and the
/// option reaches the solve: the less accurate steps change HS 7's
/// iterates (37 iterations against 32).
#[test]
fn ipopts_refinement_target_solves_the_suite() {
    let loose = InteriorPointSolver::new().with_option("residual_ratio_max", 1e-10);
    let mut differs = false;
    for p in conformance::all() {
        let r = loose.solve(&p.prog).unwrap();
        conformance::check(&p, &r, 1e-6, 1e-7);
        let tight = monotone().solve(&p.prog).unwrap();
        differs |= r.details().iterations != tight.details().iterations;
    }
    assert!(differs, "residual_ratio_max changed no iterate");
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

use mott_program::{MathematicalProgram, SolutionResult, SparseMatrix, WarmStart};

const INF: f64 = f64::INFINITY;

/// Degenerate and awkward programs: a linear program with free variables
/// (no curvature at all), a repeated equality (rank-deficient Jacobian),
/// fixed variables, free rows.
#[test]
fn degenerate_programs() {
    // LP: min x0 + 2 x1 s.t. x0 + x1 = 1, x0 - x1 free row, x1 >= 0, x0 <= 0.75.
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(3, "x");
    prog.add_linear_cost(&[1.0, 2.0, 0.0], 0.0, &x).unwrap();
    let a = SparseMatrix::from_triplets(1, 3, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
    let eq = prog.add_linear_equality_constraint(&a, 1.0, &x).unwrap();
    // The same equality again: the Jacobian loses rank.
    prog.add_linear_equality_constraint(&a, 1.0, &x).unwrap();
    let free = SparseMatrix::from_triplets(1, 3, &[(0, 0, 1.0), (0, 1, -1.0)]).unwrap();
    prog.add_linear_constraint(&free, -INF, INF, &x).unwrap();
    prog.add_bounding_box_constraint(0.0, INF, &x.slice(1..2))
        .unwrap();
    prog.add_bounding_box_constraint(-INF, 0.75, &x.slice(0..1))
        .unwrap();
    // x2 is fixed at 3.
    prog.add_bounding_box_constraint(3.0, 3.0, &x.slice(2..3))
        .unwrap();
    let r = InteriorPointSolver::new().solve(&prog).unwrap();
    assert!(r.is_success(), "{:?}", r.failure_reason());
    let s = r.get_solution(&x);
    assert!(
        (s[0] - 0.75).abs() < 1e-6 && (s[1] - 0.25).abs() < 1e-6 && s[2] == 3.0,
        "{s}"
    );
    assert!((r.optimal_cost() - 1.25).abs() < 1e-6);
    // The two equalities share the multiplier -2 between them.
    let y0 = r.get_dual_solution(&eq).unwrap()[0];
    let y1 = r.get_dual_solution(&prog.constraints()[1]).unwrap()[0];
    assert!((y0 + y1 + 2.0).abs() < 1e-5, "{y0} {y1}");
}

/// A second solve from the first one's primal and dual solution takes
/// fewer iterations.
#[test]
fn warm_start_takes_fewer_iterations() {
    let mut p = conformance::hs071();
    let cold = monotone().solve(&p.prog).unwrap();
    p.prog.set_initial_guess(&p.x, cold.x()).unwrap();
    let warm = InteriorPointSolver::new()
        .with_option("mu_init", 1e-6)
        .with_warm_start(WarmStart::from_result(&cold))
        .solve(&p.prog)
        .unwrap();
    assert!(warm.is_success(), "{:?}", warm.failure_reason());
    assert!(
        warm.details().iterations < cold.details().iterations,
        "warm {} vs cold {}",
        warm.details().iterations,
        cold.details().iterations
    );
    conformance::check(&p, &warm, 1e-6, 1e-7);
}

/// An unbounded objective is not reported as a solution.
#[test]
fn unbounded_program_is_not_a_solution() {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(1, "x");
    prog.add_linear_cost(&[1.0], 0.0, &x).unwrap();
    let r = InteriorPointSolver::new()
        .with_option("max_iter", 200)
        .solve(&prog)
        .unwrap();
    assert!(!r.is_success(), "{:?}", r.solution_result());
    assert!(matches!(
        r.solution_result(),
        SolutionResult::DivergingIterates
            | SolutionResult::IterationLimit
            | SolutionResult::SearchDirectionTooSmall
    ));
}

/// From random starting points around the published optima (both barrier
/// updates, 360 solves), the backend finds the published optimum at least
/// as often as Ipopt does, and never runs into the iteration limit.
#[test]
fn random_starts_are_as_robust_as_ipopt() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut ipopt_ok, mut ours_ok) = (0, 0);
    for mu in ["monotone", "adaptive"] {
        for _round in 0..15 {
            for mut p in conformance::all() {
                let x0: Vec<f64> = p
                    .x_star
                    .iter()
                    .map(|&xs| xs + 3.0 * (rand() - 0.5) * xs.abs().max(1.0))
                    .collect();
                p.prog.set_initial_guess(&p.x, &x0).unwrap();
                let good = |r: &mott_program::MathematicalProgramResult| {
                    r.is_success()
                        && (r.optimal_cost() - p.f_star).abs() <= 1e-5 * p.f_star.abs().max(1.0)
                };
                let a = IpoptSolver::new()
                    .with_option("mu_strategy", mu)
                    .solve(&p.prog)
                    .unwrap();
                let b = InteriorPointSolver::new()
                    .with_option("mu_strategy", mu)
                    .solve(&p.prog)
                    .unwrap();
                ipopt_ok += usize::from(good(&a));
                ours_ok += usize::from(good(&b));
                assert_ne!(
                    b.solution_result(),
                    SolutionResult::IterationLimit,
                    "{} ({mu}) from {x0:?}",
                    p.name
                );
            }
        }
    }
    assert!(
        ours_ok >= ipopt_ok,
        "{ours_ok} against Ipopt's {ipopt_ok} of 360"
    );
}

/// `acceptable_obj_change_tol`: with `tol` out of reach the solve stops
/// as acceptable after `acceptable_iter` acceptable iterations; with the
/// objective-change test those iterations must also leave the objective
/// (nearly) unchanged, so the stop comes no earlier, and at it the last
/// `acceptable_iter` changes are within the tolerance.
#[test]
fn acceptable_stop_can_require_a_settled_objective() {
    let p = conformance::hs071();
    let settings = InteriorPointSettings {
        tol: 1e-30,
        acceptable_tol: 1e-2,
        acceptable_iter: 3,
        ..Default::default()
    };
    let solve = |change: f64| {
        InteriorPointSolver::new()
            .with_settings(InteriorPointSettings {
                acceptable_obj_change_tol: change,
                ..settings.clone()
            })
            .solve(&p.prog)
            .unwrap()
    };
    let plain = solve(1e20);
    let settled = solve(1e-12);
    for r in [&plain, &settled] {
        assert_eq!(r.solution_result(), SolutionResult::SolvedToAcceptableLevel);
    }
    let (n_plain, n_settled) = (plain.details().iterations, settled.details().iterations);
    assert!(n_settled > n_plain, "{n_settled} against {n_plain}");
    let log = &settled.details().iteration_log;
    for w in log[log.len() - 4..].windows(2) {
        let change = (w[1].objective - w[0].objective).abs() / w[1].objective.abs().max(1.0);
        assert!(
            change <= 1e-12,
            "{change:e} at iteration {}",
            w[1].iteration
        );
    }
    // The default (Ipopt's 1e20) is no test: the same iterates.
    let default = InteriorPointSolver::new()
        .with_settings(settings)
        .solve(&p.prog)
        .unwrap();
    assert_eq!(default.x(), plain.x());
}
