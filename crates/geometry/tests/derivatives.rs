//! Finite-difference checks of every analytic gradient, Hessian and Jacobian.

mod common;

use common::{fd_gradient, fd_jacobian_3, scene};
use mott_geometry::convex::third_contraction_ad;
use mott_geometry::mott::{self, FullUnknowns, LiteralUnknowns};
use mott_geometry::{
    Ellipsoid, GenericShape, Polytope, Pose, SmoothConvex, SmoothPolytope, Smoothing, Sphere,
};
use nalgebra::{Matrix3, Point3, Rotation3, SVector, Vector3};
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

/// Central finite difference of the Hessian along `v`.
fn fd_hessian_along<S: SmoothConvex>(
    s: &S,
    x: &Vector3<f64>,
    v: &Vector3<f64>,
    h: f64,
) -> Matrix3<f64> {
    (s.hessian(&(x + v * h)) - s.hessian(&(x - v * h))) / (2.0 * h)
}

/// The closed-form third derivative of the smoothed polytopes
/// (`SmoothPolytope::evaluate_third`, `third_contraction`) against the
/// hyper-dual path and against finite differences of the analytic Hessian,
/// at points inside, on and outside the set (also far outside, where the
/// largest `t_k` is large), several `rho`, both smoothings.
#[test]
fn smoothed_polytope_third_derivatives() {
    let sc = scene();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut polys: Vec<Polytope> = [0usize, 5, 61, 90]
        .iter()
        .map(|&p| sc.pairs[p][0].polytope.clone())
        .collect();
    polys.push(Polytope::cuboid(Vector3::new(0.3, 0.1, 0.05)).unwrap());
    let mut checked = 0;
    for (i, poly) in polys.iter().enumerate() {
        for rho in [1u32, 2, 3, 5, 9, 20, 100] {
            for sm in [Smoothing::Paper, Smoothing::OneSided] {
                let Ok(s) = SmoothPolytope::new(poly, rho, sm) else {
                    continue;
                };
                let c = s.interior_point().coords;
                let size = s.size();
                for j in 0..12 {
                    let d = Vector3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    )
                    .normalize();
                    let (xs, _) = mott_geometry::barrier::support(&s, &d).unwrap();
                    let (x, place) = match j % 4 {
                        0 => (c + (xs - c) * rng.random_range(0.2..0.95), "inside"),
                        1 => (xs, "on"),
                        2 => (xs + d * (0.05 * size), "outside"),
                        _ => (xs + d * (3.0 * size), "far outside"),
                    };
                    let v = Vector3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    let what = format!("polytope {i} rho {rho} {} {place}", sm.name());
                    let (g, dg, h, t) = s.evaluate_third(&x, &v);
                    let (g0, dg0, h0) = s.evaluate(&x);
                    assert!(
                        g == g0 && dg == dg0 && h == h0,
                        "{what}: evaluate_third's value, gradient or Hessian"
                    );
                    assert_eq!(s.third_contraction(&x, &v), t, "{what}");
                    let ad = third_contraction_ad(&s, &x, &v);
                    let scale = ad.norm().max(1e-12);
                    // Far outside, one t_k dominates and Hess f = (N-1)/f (S -
                    // grad f grad f^T) is a difference of nearly equal terms
                    // (in both paths): rounding is relative to the size of
                    // the terms, L N^2 |c|^3 |v| / f^2 (L N |c|^2 / f for the
                    // Hessian), not to the result, and u_k^(N-3) multiplies
                    // the relative rounding of u_k by N.
                    let n = sm.exponent(rho) as f64;
                    let f = g0 / s.scale() + 1.0;
                    let cmax = s.ybar().iter().fold(0.0f64, |m, &y| m.max(2.0 / y));
                    let hterms = s.scale() * n * cmax * cmax / f;
                    let tterms = hterms * n * cmax * v.norm() / f;
                    assert!(
                        (t - ad).norm() <= 1e-9 * scale + 1e-15 * n * tterms,
                        "{what}: closed form\n{t}\nvs hyper-dual\n{ad}\ndiff {:e} scale {scale:e} tterms {tterms:e}",
                        (t - ad).norm()
                    );
                    assert!(
                        (t - t.transpose()).norm() <= 1e-12 * scale,
                        "{what}: not symmetric"
                    );
                    // FD step: a small part of the length scales, 1 / (N |c_k|)
                    // (along which t_k^N changes by the factor e) and
                    // |grad g| / |Hess g| (near the minimum of the norm).
                    let radius = dg0.norm() / h0.norm().max(1e-300);
                    let step = 1e-3 * (1.0 / (n * cmax)).min(radius) / v.norm();
                    // (Richardson extrapolation: O(step^4))
                    let fd = (fd_hessian_along(&s, &x, &v, step / 2.0) * 4.0
                        - fd_hessian_along(&s, &x, &v, step))
                        / 3.0;
                    assert!(
                        (t - fd).norm() <= 1e-5 * scale + 1e-14 * n.max(10.0) * hterms / step,
                        "{what}: closed form\n{t}\nvs FD\n{fd}\ndiff {:e} scale {scale:e} hterms {hterms:e} step {step:e} h {:e}",
                        (t - fd).norm(),
                        h0.norm()
                    );
                    // full symmetry: T(e_a)_bc = T(e_b)_ac
                    let te: Vec<Matrix3<f64>> = (0..3)
                        .map(|a| s.third_contraction(&x, &Vector3::ith(a, 1.0)))
                        .collect();
                    for a in 0..3 {
                        for b in 0..3 {
                            for cc in 0..3 {
                                assert!(
                                    (te[a][(b, cc)] - te[b][(a, cc)]).abs()
                                        <= 1e-10 * te[a].norm() + 1e-15 * n * tterms / v.norm(),
                                    "{what}: third derivative not symmetric"
                                );
                            }
                        }
                    }
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 400, "only {checked} points checked");
}

/// The default (hyper-dual) third derivative of quadratic shapes is zero.
#[test]
fn quadratic_shapes_have_no_third_derivative() {
    let s = Sphere::new(Point3::new(0.1, -0.2, 0.3), 0.7).unwrap();
    let e = Ellipsoid::new(
        Point3::new(0.1, 0.2, 0.3),
        Rotation3::from_euler_angles(0.3, -0.4, 1.1),
        Vector3::new(0.5, 0.2, 0.1),
    )
    .unwrap();
    let (x, v) = (Vector3::new(0.3, 0.1, -0.2), Vector3::new(-1.0, 0.5, 0.2));
    assert_eq!(s.third_contraction(&x, &v), Matrix3::zeros());
    assert_eq!(e.third_contraction(&x, &v), Matrix3::zeros());
}
