//! Finite-difference checks of every analytic gradient, Hessian and Jacobian.

mod common;

use common::{fd_gradient, fd_jacobian_3, scene};
use mott_geometry::mott::{self, FullUnknowns, LiteralUnknowns};
use mott_geometry::{
    Ellipsoid, GenericShape, Pose, SmoothConvex, SmoothPolytope, Smoothing, Sphere,
};
use nalgebra::{Point3, Rotation3, SVector, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn check_shape<S: SmoothConvex + GenericShape>(s: &S, x: &Vector3<f64>, what: &str) {
    let (g, dg, h) = s.evaluate(x);
    let scale = dg.norm().max(1e-3);
    let fd = fd_gradient(|y| s.value(y), x, 1e-6);
    assert!(
        (fd - dg).norm() <= 1e-6 * scale,
        "{what}: gradient {dg:?} vs FD {fd:?}"
    );
    let fdh = fd_jacobian_3(|y| s.gradient(y), x, 1e-6);
    let hs = h.norm().max(1.0);
    assert!(
        (fdh - h).norm() <= 2e-5 * hs,
        "{what}: Hessian\n{h}\nvs FD\n{fdh}"
    );
    assert!(
        (s.value_t(x) - g).abs() <= 1e-12 * (1.0 + g.abs()),
        "{what}: generic value"
    );
    assert!(
        (s.gradient_t(x) - dg).norm() <= 1e-12 * scale,
        "{what}: generic gradient"
    );
    assert!((s.value(x) - g).abs() == 0.0 && (s.hessian(x) - h).norm() == 0.0);
}

#[test]
fn smoothed_polytope_derivatives() {
    let sc = scene();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for p in [0usize, 5, 61, 90] {
        let poly = &sc.pairs[p][0].polytope;
        for rho in [1u32, 3, 9] {
            for sm in [Smoothing::Paper, Smoothing::OneSided] {
                let Ok(s) = SmoothPolytope::new(poly, rho, sm) else {
                    continue;
                };
                for _ in 0..6 {
                    // points near the surface, where solvers evaluate
                    let d = Vector3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    let (x, _) = mott_geometry::barrier::support(&s, &d).unwrap();
                    let x = x + d * 0.01;
                    check_shape(&s, &x, &format!("pair {p} rho {rho} {}", sm.name()));
                }
            }
        }
    }
}

#[test]
fn sphere_and_ellipsoid_derivatives() {
    let s = Sphere::new(Point3::new(0.1, -0.2, 0.3), 0.7).unwrap();
    let e = Ellipsoid::new(
        Point3::new(0.1, 0.2, 0.3),
        Rotation3::from_euler_angles(0.3, -0.4, 1.1),
        Vector3::new(0.5, 0.2, 0.1),
    )
    .unwrap();
    for x in [Vector3::new(0.3, 0.1, -0.2), Vector3::new(-1.0, 0.5, 0.2)] {
        check_shape(&s, &x, "sphere");
        check_shape(&e, &x, "ellipsoid");
    }
}

fn poses() -> (Pose, Pose) {
    (
        Pose::from_xyz_rpy(0.1, -0.2, 0.05, 0.3, -0.6, 1.2),
        Pose::from_xyz_rpy(0.5, 0.3, -0.1, -1.0, 0.2, 0.4),
    )
}

#[test]
fn full_rank_jacobian_matches_fd_and_is_nonsingular() {
    let sc = scene();
    let (pi, pj) = poses();
    let si = SmoothPolytope::new(&sc.pairs[70][0].polytope, 3, Smoothing::OneSided).unwrap();
    let sj = SmoothPolytope::new(&sc.pairs[3][1].polytope, 3, Smoothing::Paper).unwrap();
    let z = FullUnknowns {
        u_i: Vector3::new(0.05, -0.02, 0.1),
        u_j: Vector3::new(-0.1, 0.03, 0.02),
        a: Vector3::new(0.6, 0.7, -0.2),
        phi: 0.3,
        l_i: 0.8,
        l_j: 1.3,
    };
    let jac = mott::full_jacobian(&si, &pi, &sj, &pj, &z);
    let v = z.to_vector();
    for k in 0..12 {
        let mut e = SVector::<f64, 12>::zeros();
        e[k] = 1e-6;
        let rp = mott::full_residual(&si, &pi, &sj, &pj, &FullUnknowns::from_vector(&(v + e)));
        let rm = mott::full_residual(&si, &pi, &sj, &pj, &FullUnknowns::from_vector(&(v - e)));
        let col = (rp - rm) / 2e-6;
        assert!(
            (col - jac.column(k)).norm() < 1e-5 * (1.0 + col.norm()),
            "column {k}"
        );
    }
    // at a solution the square system is non-singular
    let sol = mott_geometry::MottSolver::default()
        .query(&si, &pi, &sj, &pj)
        .unwrap();
    let j = mott::full_jacobian(&si, &pi, &sj, &pj, &sol.unknowns);
    let sv = j.svd(false, false).singular_values;
    assert!(
        sv.min() > 1e-6 * sv.max(),
        "full-rank Jacobian singular at the solution: {sv}"
    );
}

#[test]
fn literal_jacobian_matches_fd_and_is_rank_deficient() {
    let sc = scene();
    let (pi, pj) = poses();
    let si = SmoothPolytope::new(&sc.pairs[70][0].polytope, 3, Smoothing::Paper).unwrap();
    let sj = SmoothPolytope::new(&sc.pairs[3][1].polytope, 3, Smoothing::Paper).unwrap();
    let sol = mott_geometry::MottSolver::default()
        .query(&si, &pi, &sj, &pj)
        .unwrap();
    let w = LiteralUnknowns {
        x_i: sol.point_i.coords,
        x_j: sol.point_j.coords,
        a: sol.normal,
        phi: sol.phi,
    };
    let (r, jac) = mott::literal_residual_jacobian(&si, &pi, &sj, &pj, &w);
    assert!(
        r.norm() < 1e-9,
        "the dedicated solution satisfies the literal form: {r}"
    );
    let flat = |w: &LiteralUnknowns| {
        let mut v = SVector::<f64, 10>::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&w.x_i);
        v.fixed_rows_mut::<3>(3).copy_from(&w.x_j);
        v.fixed_rows_mut::<3>(6).copy_from(&w.a);
        v[9] = w.phi;
        v
    };
    let unflat = |v: &SVector<f64, 10>| LiteralUnknowns {
        x_i: v.fixed_rows::<3>(0).into(),
        x_j: v.fixed_rows::<3>(3).into(),
        a: v.fixed_rows::<3>(6).into(),
        phi: v[9],
    };
    let v = flat(&w);
    for k in 0..10 {
        let mut e = SVector::<f64, 10>::zeros();
        e[k] = 1e-6;
        let col = (mott::literal_residual(&si, &pi, &sj, &pj, &unflat(&(v + e)))
            - mott::literal_residual(&si, &pi, &sj, &pj, &unflat(&(v - e))))
            / 2e-6;
        assert!(
            (col - jac.column(k)).norm() < 1e-5 * (1.0 + col.norm()),
            "literal column {k}"
        );
    }
    // 11 equations, rank 10: the rows are dependent at every solution (LICQ
    // fails), while the unknowns are determined (full column rank)
    let sv = jac.svd(false, false).singular_values;
    let rank = sv.iter().filter(|&&s| s > 1e-8 * sv.max()).count();
    assert_eq!(rank, 10, "singular values {sv}");
}
