//! The MOTT query: exactness on spheres and ellipsoids, convergence to the
//! polytope distance, the spurious solution, the dedicated solver and Ipopt
//! on the static pairs, the static runner.

mod common;

use common::scene;
use mott_geometry::mott::{self, FullUnknowns};
use mott_geometry::reference::smooth_distance;
use mott_geometry::static_run::{StaticOptions, run_static};
use mott_geometry::{
    Ellipsoid, MottOptions, MottSolver, Pose, SmoothPolytope, Smoothing, Sphere, polytope_distance,
    program,
};
use nalgebra::{Point3, Rotation3, Vector3};

#[test]
fn spheres_are_exact_separated_and_penetrating() {
    let a = Sphere::new(Point3::new(0.1, 0.0, 0.0), 0.3).unwrap();
    let b = Sphere::new(Point3::new(0.0, -0.05, 0.0), 0.2).unwrap();
    let solver = MottSolver::default();
    for (q, _) in [
        ([0.9, 0.4, -0.2, 0.3, 0.1, -0.5], 0),
        ([0.35, 0.1, 0.05, 1.0, 0.0, 0.2], 1),
    ] {
        let pi = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.2, -0.1, 0.7);
        let pj = Pose::from_coordinates(&q);
        let ci = pi.transform_point(&a.center());
        let cj = pj.transform_point(&b.center());
        let exact = (cj - ci).norm() - 0.5;
        let s = solver.solve(&a, &pi, &b, &pj, None).unwrap();
        assert!((s.phi - exact).abs() < 1e-8, "phi {} exact {exact}", s.phi);
        assert!((s.normal - (cj - ci).normalize()).norm() < 1e-8);
        assert!(!s.fallback);
    }
}

#[test]
fn ellipsoids_are_exact_separated_and_penetrating() {
    // coaxial ellipsoids along x: the distance is the gap along x
    let a = Ellipsoid::new(
        Point3::origin(),
        Rotation3::identity(),
        Vector3::new(0.4, 0.2, 0.1),
    )
    .unwrap();
    let b = Ellipsoid::new(
        Point3::origin(),
        Rotation3::identity(),
        Vector3::new(0.3, 0.25, 0.15),
    )
    .unwrap();
    let solver = MottSolver::default();
    for dx in [1.2, 0.9, 0.65] {
        let pj = Pose::from_xyz_rpy(dx, 0.0, 0.0, 0.0, 0.0, 0.0);
        let s = solver.solve(&a, &Pose::identity(), &b, &pj, None).unwrap();
        let exact = dx - 0.7;
        assert!(
            (s.phi - exact).abs() < 1e-8,
            "dx {dx}: phi {} exact {exact}",
            s.phi
        );
    }
    // general poses: against the reference (support-function) distance
    let e = Ellipsoid::new(
        Point3::new(0.02, 0.0, 0.01),
        Rotation3::from_euler_angles(0.3, 0.2, 0.1),
        Vector3::new(0.3, 0.15, 0.1),
    )
    .unwrap();
    for q in [
        [0.5, 0.2, 0.1, 0.4, -0.3, 1.0],
        [0.2, 0.1, 0.0, -0.6, 0.9, 0.3],
    ] {
        let pi = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.1, 0.2, 0.3);
        let pj = Pose::from_coordinates(&q);
        let s = solver.solve(&e, &pi, &a, &pj, None).unwrap();
        let r = smooth_distance(&e, &pi, &a, &pj, &[]).unwrap();
        assert!(
            (s.phi - r.phi).abs() < 1e-8,
            "phi {} reference {}",
            s.phi,
            r.phi
        );
        // the MOTT conditions hold
        assert!(mott::full_residual(&e, &pi, &a, &pj, &s.unknowns).norm() < 1e-10);
    }
}

#[test]
fn mott_converges_to_the_polytope_distance_as_rho_grows() {
    let sc = scene();
    let solver = MottSolver::default();
    for p in [0usize, 12, 65, 99] {
        let [a, b] = &sc.pairs[p];
        let exact = polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
        for sm in [Smoothing::Paper, Smoothing::OneSided] {
            let mut prev = f64::INFINITY;
            let mut first = None;
            for rho in [2u32, 4, 8, 16, 32] {
                let si = SmoothPolytope::new(&a.polytope, rho, sm).unwrap();
                let sj = SmoothPolytope::new(&b.polytope, rho, sm).unwrap();
                let s = solver.query(&si, &a.pose, &sj, &b.pose).unwrap();
                let err = s.phi - exact.phi;
                assert!(
                    err >= -1e-9,
                    "inner approximation: phi {} below exact {}",
                    s.phi,
                    exact.phi
                );
                assert!(
                    err < prev,
                    "pair {p} {} rho {rho}: error {err} not below {prev}",
                    sm.name()
                );
                prev = err;
                first.get_or_insert(err);
            }
            // the error falls like 1/rho: 16 times rho, at least 8 times smaller
            assert!(
                prev < first.unwrap() / 8.0,
                "pair {p}: error {prev} at rho 32, {first:?} at rho 2"
            );
        }
    }
}

#[test]
fn uniqueness_excludes_the_maximum_offset_solution() {
    // two unit spheres 3 apart: the far points also satisfy the MOTT
    // equations, with a = -x and phi = -5
    let s = Sphere::new(Point3::origin(), 1.0).unwrap();
    let (pi, pj) = (
        Pose::identity(),
        Pose::from_xyz_rpy(3.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    );
    let spurious = FullUnknowns {
        u_i: -Vector3::x(),
        u_j: Vector3::x(),
        a: -Vector3::x(),
        phi: -5.0,
        l_i: 1.0,
        l_j: 1.0,
    };
    assert!(mott::full_residual(&s, &pi, &s, &pj, &spurious).norm() < 1e-14);
    assert!(
        mott::uniqueness(&s, &pi, &s, &pj, &spurious.u_i) < 0.0,
        "uniqueness rejects it"
    );
    let good = FullUnknowns {
        u_i: Vector3::x(),
        u_j: -Vector3::x(),
        a: Vector3::x(),
        phi: 1.0,
        l_i: 1.0,
        l_j: 1.0,
    };
    assert!(mott::uniqueness(&s, &pi, &s, &pj, &good.u_i) > 0.0);
    // started on the spurious solution, the solver with the uniqueness
    // option does not return it
    let solver = MottSolver::new(MottOptions {
        uniqueness: true,
        ..MottOptions::default()
    });
    let warm = mott_geometry::MottSolution {
        phi: -5.0,
        normal: -Vector3::x(),
        point_i: Point3::new(-1.0, 0.0, 0.0),
        point_j: Point3::new(4.0, 0.0, 0.0),
        unknowns: spurious,
        iterations: 0,
        residual: 0.0,
        fallback: false,
    };
    let sol = solver.solve(&s, &pi, &s, &pj, Some(&warm)).unwrap();
    assert!((sol.phi - 1.0).abs() < 1e-9, "phi {}", sol.phi);
    // through Ipopt, started next to the spurious solution: without the
    // uniqueness condition it converges to it, with it it does not
    let start = {
        let mut v = spurious.to_vector();
        v[1] += 0.3;
        v[4] -= 0.2;
        v[7] += 0.1;
        v.as_slice().to_vec()
    };
    for uniq in [false, true] {
        let mut prog = mott_program::MathematicalProgram::new();
        let z = prog.new_continuous_variables(12, "z");
        program::add_mott_constraints(&mut prog, &z, s, pi, s, pj, uniq).unwrap();
        prog.set_initial_guess(&z, &start).unwrap();
        let r = mott_program::Solver::solve(&mott_program::IpoptSolver::new(), &prog).unwrap();
        let phi = r.get_solution(&z)[9];
        if uniq {
            assert!(
                !(r.is_success() && (phi + 5.0).abs() < 1e-6),
                "uniqueness let Ipopt return the spurious solution"
            );
        } else {
            assert!(
                r.is_success() && (phi + 5.0).abs() < 1e-6,
                "without uniqueness Ipopt finds phi {phi}"
            );
        }
    }
}

#[test]
fn dedicated_solver_on_all_static_pairs() {
    let sc = scene();
    let solver = MottSolver::new(MottOptions {
        fallback: false,
        ..MottOptions::default()
    });
    for rho in [1u32, 4, 9] {
        for sm in [Smoothing::Paper, Smoothing::OneSided] {
            for (p, [a, b]) in sc.pairs.iter().enumerate() {
                let (Ok(si), Ok(sj)) = (
                    SmoothPolytope::new(&a.polytope, rho, sm),
                    SmoothPolytope::new(&b.polytope, rho, sm),
                ) else {
                    assert!(
                        rho == 1 && sm == Smoothing::Paper,
                        "empty set only for the paper at rho 1"
                    );
                    continue;
                };
                let s = solver
                    .query(&si, &a.pose, &sj, &b.pose)
                    .unwrap_or_else(|e| panic!("pair {p} rho {rho} {}: {e}", sm.name()));
                let exact = polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
                let r = smooth_distance(&si, &a.pose, &sj, &b.pose, &[exact.normal]).unwrap();
                assert!(
                    (s.phi - r.phi).abs() < 1e-6,
                    "pair {p} rho {rho}: {} vs reference {}",
                    s.phi,
                    r.phi
                );
                assert!(s.phi >= exact.phi - 1e-9);
            }
        }
    }
}

#[test]
fn ipopt_query_on_some_pairs() {
    let sc = scene();
    for p in [0usize, 33, 70, 110] {
        let [a, b] = &sc.pairs[p];
        let si = SmoothPolytope::new(&a.polytope, 3, Smoothing::Paper).unwrap();
        let sj = SmoothPolytope::new(&b.polytope, 3, Smoothing::Paper).unwrap();
        let fast = MottSolver::default()
            .query(&si, &a.pose, &sj, &b.pose)
            .unwrap();
        let ip = program::ipopt_query(&si, &a.pose, &sj, &b.pose, false).unwrap();
        assert!(
            (ip.phi - fast.phi).abs() < 1e-6,
            "pair {p}: Ipopt {} fast {}",
            ip.phi,
            fast.phi
        );
        let lit = program::ipopt_query(&si, &a.pose, &sj, &b.pose, true);
        if let Ok(l) = lit {
            assert!(
                (l.phi - fast.phi).abs() < 1e-5,
                "pair {p}: literal {} fast {}",
                l.phi,
                fast.phi
            );
        }
    }
}

#[test]
fn static_runner_subset() {
    let sc = scene();
    let opts = StaticOptions {
        rho: vec![1, 3],
        ipopt: true,
        records: true,
        limit: Some(8),
    };
    let rep = run_static(&sc, &opts).unwrap();
    assert_eq!(rep.summaries.len(), 2);
    assert_eq!(rep.records.len(), 16);
    for s in &rep.summaries {
        assert_eq!(s.fast_failures, 0, "rho {}", s.rho);
        assert!(s.solver_error_max < 1e-6);
        assert!(
            s.one_sided.median_pct <= 0.5 * s.paper.median_pct,
            "rho {}",
            s.rho
        );
        let v = serde_json::to_value(s).unwrap();
        for k in [
            "rho",
            "ipopt_ms",
            "fast_us",
            "dcol_us",
            "solver_error_max",
            "error_pct",
            "error_median_pct",
            "error_mean_mm",
            "pairs",
            "failures",
        ] {
            assert!(v.get(k).is_some(), "key {k}");
        }
    }
}

#[test]
fn posed_mott_constraints_have_exact_derivatives() {
    use mott_program::derivative_check::check_derivatives;
    let sc = scene();
    let [a, b] = &sc.pairs[5];
    let si = SmoothPolytope::new(&a.polytope, 3, Smoothing::OneSided).unwrap();
    let sj = SmoothPolytope::new(&b.polytope, 3, Smoothing::Paper).unwrap();
    let sol = MottSolver::default()
        .query(&si, &a.pose, &sj, &b.pose)
        .unwrap();
    let (qi, qj) = (a.pose.to_coordinates(), b.pose.to_coordinates());
    let z = sol.unknowns.to_vector();
    let mut w: Vec<f64> = qi.iter().chain(qj.iter()).copied().collect();
    w.extend(z.iter());
    let f = mott_program::AutoDiff::new(program::PosedFullRankMott {
        body_i: si.clone(),
        body_j: sj.clone(),
        fixed_j: None,
    });
    // at the solution the equations hold with the poses as variables
    let mut y = vec![0.0; 12];
    mott_program::Evaluator::eval(&f, &w, &mut y).unwrap();
    assert!(y.iter().all(|v| v.abs() < 1e-10), "{y:?}");
    let lambda: Vec<f64> = (0..12).map(|k| 0.3 + 0.1 * k as f64).collect();
    let rep = check_derivatives(&f, &w, &lambda).unwrap();
    assert!(
        rep.passes(1e-5),
        "{:?} {:?}",
        rep.max_jacobian_error,
        rep.max_hessian_error
    );
    // fixed j: 18 inputs
    let g = mott_program::AutoDiff::new(program::PosedFullRankMott {
        body_i: si,
        body_j: sj,
        fixed_j: Some(b.pose),
    });
    let mut w2: Vec<f64> = qi.to_vec();
    w2.extend(z.iter());
    mott_program::Evaluator::eval(&g, &w2, &mut y).unwrap();
    assert!(y.iter().all(|v| v.abs() < 1e-10));
    assert!(check_derivatives(&g, &w2, &lambda).unwrap().passes(1e-5));
}

#[test]
fn paper_smoothing_of_a_box_at_rho_1_is_an_ellipsoid() {
    // sum_k (2 y_k / ybar_k + 1)^2 <= 1 for the box -h <= x <= h is
    // 2 |x / h|^2 <= 1: the ellipsoid of semi-axes h / sqrt 2. An
    // independent check of the construction, ybar and the solver.
    let sc = scene();
    let solver = MottSolver::default();
    for (p, [a, b]) in sc.pairs.iter().enumerate().take(60) {
        let ell = |poly: &mott_geometry::Polytope| {
            let h = Vector3::new(poly.offsets()[0], poly.offsets()[1], poly.offsets()[2]);
            Ellipsoid::new(Point3::origin(), Rotation3::identity(), h / 2f64.sqrt()).unwrap()
        };
        let (ei, ej) = (ell(&a.polytope), ell(&b.polytope));
        let si = SmoothPolytope::new(&a.polytope, 1, Smoothing::Paper).unwrap();
        let sj = SmoothPolytope::new(&b.polytope, 1, Smoothing::Paper).unwrap();
        let s = solver.query(&si, &a.pose, &sj, &b.pose).unwrap();
        let e = solver.solve(&ei, &a.pose, &ej, &b.pose, Some(&s)).unwrap();
        let e0 = solver.solve(&ei, &a.pose, &ej, &b.pose, None).unwrap();
        assert!(
            (s.phi - e.phi).abs() < 1e-9 && (e0.phi - e.phi).abs() < 1e-9,
            "pair {p}: {} vs ellipsoids {} / {}",
            s.phi,
            e.phi,
            e0.phi
        );
    }
}

#[test]
fn warm_start_follows_a_moving_pair() {
    // a body moving through and out of its neighbour: each solve warm-started
    // from the previous solution agrees with a cold solve
    let sc = scene();
    let [a, b] = &sc.pairs[3];
    let si = SmoothPolytope::new(&a.polytope, 4, Smoothing::OneSided).unwrap();
    let sj = SmoothPolytope::new(&b.polytope, 4, Smoothing::OneSided).unwrap();
    let solver = MottSolver::default();
    let ci = a.pose.transform_point(&a.polytope.interior_point());
    let mut prev: Option<mott_geometry::MottSolution> = None;
    let (mut warm_it, mut n) = (0, 0);
    for k in 0..=40 {
        let s = k as f64 / 40.0;
        let mut q = b.pose.to_coordinates();
        for c in 0..3 {
            q[c] = (1.0 - s) * q[c] + s * ci[c] + 0.02 * (s * 7.0).sin();
        }
        q[5] += 0.5 * s;
        let pj = Pose::from_coordinates(&q);
        let cold = solver.query(&si, &a.pose, &sj, &pj).unwrap();
        let warm = solver.solve(&si, &a.pose, &sj, &pj, prev.as_ref()).unwrap();
        let r = smooth_distance(&si, &a.pose, &sj, &pj, &[cold.normal, warm.normal]).unwrap();
        eprintln!(
            "step {k}: warm {} cold {} reference {}",
            warm.phi, cold.phi, r.phi
        );
        assert!(mott::full_residual(&si, &a.pose, &sj, &pj, &warm.unknowns).norm() < 1e-10);
        if cold.phi > 0.0 {
            // apart, the solution is unique
            assert!(
                (cold.phi - warm.phi).abs() < 1e-9,
                "step {k}: warm {} cold {}",
                warm.phi,
                cold.phi
            );
        } else {
            // overlapping, both are local maxima of F, at most the global one
            assert!(warm.phi <= r.phi + 1e-9 && cold.phi <= r.phi + 1e-9);
        }
        warm_it += warm.iterations;
        n += 1;
        prev = Some(warm);
    }
    assert!(
        (warm_it as f64) / (n as f64) < 6.0,
        "warm starts take {warm_it} iterations over {n} steps"
    );
}

#[test]
fn static_runner_rejects_rho_zero() {
    let sc = scene();
    let opts = StaticOptions {
        rho: vec![0],
        ipopt: false,
        records: false,
        limit: Some(2),
    };
    let e = run_static(&sc, &opts).unwrap_err();
    assert!(e.to_string().contains("rho is 0"), "{e}");
}
