//! The conformance suite on the NLopt backend: SLSQP on every problem, MMA
//! and CCSAQ on those without equalities, the augmented Lagrangian (with
//! L-BFGS inside) on every problem.

mod conformance;

use mott_program::{LocalAlgorithm, NloptAlgorithm, NloptSolver, Solver};

macro_rules! suite {
    ($modname:ident, $alg:expr, $feas:expr, $xtol:expr, $ftol:expr, $($name:ident),* $(,)?) => {
        mod $modname {
            use super::*;
            $(#[test] fn $name() {
                let p = conformance::$name();
                let mut solver = NloptSolver::new($alg);
                solver.settings_mut().feasibility_tol = $feas;
                let r = solver.solve(&p.prog).unwrap();
                conformance::check_with(&p, &r, $xtol, $ftol, $feas);
            })*
        }
    };
}

suite!(
    slsqp,
    NloptAlgorithm::Slsqp,
    1e-6,
    1e-5,
    1e-7,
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
    hs076
);

// MMA and CCSAQ stop (XTOL_REACHED) a few 1e-6 outside the constraints on
// HS100: accept 1e-4 there, and 1e-4 relative on x.
suite!(
    mma,
    NloptAlgorithm::Mma,
    1e-4,
    1e-4,
    1e-6,
    rosenbrock_disk,
    hs035,
    hs076,
    hs100
);
suite!(
    ccsaq,
    NloptAlgorithm::Ccsaq,
    1e-4,
    1e-4,
    1e-6,
    rosenbrock_disk,
    hs035,
    hs076,
    hs100
);

suite!(
    auglag_lbfgs,
    NloptAlgorithm::AugLag(LocalAlgorithm::Lbfgs),
    1e-6,
    1e-4,
    1e-5,
    hs071,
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

/// NLopt's SLSQP stalls on HS100 from the published start (f = 690.6
/// instead of 680.63): the result must say so, not claim success.
#[test]
fn slsqp_hs100_reports_roundoff() {
    let p = conformance::hs100();
    let r = NloptSolver::new(NloptAlgorithm::Slsqp)
        .solve(&p.prog)
        .unwrap();
    if r.is_success() {
        // Should a future NLopt fix this, it must then find the optimum.
        conformance::check(&p, &r, 1e-5, 1e-7);
    } else {
        assert_eq!(
            r.solution_result(),
            mott_program::SolutionResult::RoundoffLimited
        );
        assert_eq!(r.details().status_name, "NLOPT_ROUNDOFF_LIMITED");
    }
}

/// MMA has no equality constraints: a clear error naming the binding.
#[test]
fn mma_rejects_equalities() {
    let p = conformance::hs071();
    let e = NloptSolver::new(NloptAlgorithm::Mma)
        .solve(&p.prog)
        .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("LD_MMA") && msg.contains("equality") && msg.contains("constraint #"),
        "{msg}"
    );
}
