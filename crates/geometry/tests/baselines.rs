//! The ground truth (parry GJK/EPA) against independent methods, and the
//! minimum-scaling query with its derivatives against finite differences.

mod common;

use common::scene;
use mott_geometry::lp::solve_lp;
use mott_geometry::min_scaling::{min_scaling, min_scaling_clarabel, min_scaling_lp};
use mott_geometry::{Polytope, Pose, polytope_distance};
use nalgebra::Vector3;

/// Distance of two separated polytopes as a QP-free LP-free check: the
/// separation along the best direction among many candidates is a lower
/// bound, the witness points give an upper bound; here instead solve
/// `min |x_j - x_i|` with clarabel as an SOCP-free LP by the dual form:
/// the exact distance is `max over unit n of (min_j n.x - max_i n.x)`,
/// attained at the GJK normal; we check (1) the witnesses are in the
/// polytopes, (2) their distance is `phi`, (3) the GJK normal separates
/// with gap `phi` (a dual certificate of optimality).
fn check_apart(pi: &Polytope, qi: &Pose, pj: &Polytope, qj: &Pose, p: usize) {
    let d = polytope_distance(pi, qi, pj, qj).unwrap();
    let wi = pi.transformed(qi);
    let wj = pj.transformed(qj);
    assert!(
        wi.contains(&d.point_i, 1e-9) && wj.contains(&d.point_j, 1e-9),
        "pair {p}: witnesses"
    );
    assert!(
        ((d.point_j - d.point_i).norm() - d.phi).abs() < 1e-9,
        "pair {p}: witness distance"
    );
    let hi = wi.support(&d.normal).1;
    let hj = wj.support(&(-d.normal)).1;
    assert!(
        (-hi - hj - d.phi).abs() < 1e-8,
        "pair {p}: dual gap {} vs {}",
        -hi - hj,
        d.phi
    );
}

/// Penetration depth by the separating-axis theorem over face normals and
/// edge cross products (exact for polytopes).
fn sat_depth(a: &Polytope, b: &Polytope) -> f64 {
    let mut dirs: Vec<Vector3<f64>> = a.normals().iter().chain(b.normals()).copied().collect();
    let edges = |p: &Polytope| {
        let mut e = Vec::new();
        let f = p.facet_vertices();
        for i in 0..f.len() {
            for j in i + 1..f.len() {
                let common: Vec<usize> =
                    f[i].iter().filter(|v| f[j].contains(v)).copied().collect();
                if common.len() == 2 {
                    e.push(p.vertices()[common[1]] - p.vertices()[common[0]]);
                }
            }
        }
        e
    };
    for ea in edges(a) {
        for eb in edges(b) {
            let c = ea.cross(&eb);
            if c.norm() > 1e-9 {
                dirs.push(c.normalize());
            }
        }
    }
    dirs.iter()
        .map(|n| {
            let n = *n;
            (a.support(&n).1 + b.support(&(-n)).1).min(a.support(&(-n)).1 + b.support(&n).1)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn exact_distance_agrees_with_independent_checks() {
    let sc = scene();
    let (mut apart, mut overlap) = (0, 0);
    for (p, [a, b]) in sc.pairs.iter().enumerate() {
        let d = polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
        if d.phi > 0.0 {
            apart += 1;
            check_apart(&a.polytope, &a.pose, &b.polytope, &b.pose, p);
        } else {
            overlap += 1;
            let depth = sat_depth(
                &a.polytope.transformed(&a.pose),
                &b.polytope.transformed(&b.pose),
            );
            assert!(
                (depth + d.phi).abs() < 1e-7,
                "pair {p}: EPA {} SAT {}",
                -d.phi,
                depth
            );
        }
    }
    assert!(apart > 0 && overlap > 0);
}

fn coords(p: &Pose) -> [f64; 6] {
    p.to_coordinates()
}

#[test]
fn min_scaling_matches_lp_and_finite_differences() {
    let sc = scene();
    for p in [0usize, 7, 41, 66, 93, 118] {
        let [a, b] = &sc.pairs[p];
        let (qi, qj) = (coords(&a.pose), coords(&b.pose));
        let r = min_scaling(&a.polytope, &qi, &b.polytope, &qj).unwrap();
        let exact = polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
        assert_eq!(
            r.phi > 0.0,
            exact.phi > 0.0,
            "pair {p}: minimum scaling and distance agree on the sign"
        );
        // clarabel as an independent LP check of alpha
        let (alpha, _) = min_scaling_clarabel(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
        assert!((alpha - r.alpha).abs() < 1e-8);
        let f = |q: &[f64; 12]| {
            let qi = [q[0], q[1], q[2], q[3], q[4], q[5]];
            let qj = [q[6], q[7], q[8], q[9], q[10], q[11]];
            min_scaling_lp(
                &a.polytope,
                &Pose::from_coordinates(&qi),
                &b.polytope,
                &Pose::from_coordinates(&qj),
            )
            .unwrap()
            .0
        };
        let mut q = [0.0; 12];
        q[..6].copy_from_slice(&qi);
        q[6..].copy_from_slice(&qj);
        let h = 1e-5;
        for k in 0..12 {
            let (mut qp, mut qm) = (q, q);
            qp[k] += h;
            qm[k] -= h;
            let fd = (f(&qp) - f(&qm)) / (2.0 * h);
            assert!(
                (fd - r.gradient[k]).abs() < 1e-5 * (1.0 + fd.abs()),
                "pair {p}: d phi / d q{k}: {} vs FD {fd}",
                r.gradient[k]
            );
            // Hessian column by FD of the analytic gradient
            let gp = min_scaling(
                &a.polytope,
                &[qp[0], qp[1], qp[2], qp[3], qp[4], qp[5]],
                &b.polytope,
                &[qp[6], qp[7], qp[8], qp[9], qp[10], qp[11]],
            )
            .unwrap();
            let gm = min_scaling(
                &a.polytope,
                &[qm[0], qm[1], qm[2], qm[3], qm[4], qm[5]],
                &b.polytope,
                &[qm[6], qm[7], qm[8], qm[9], qm[10], qm[11]],
            )
            .unwrap();
            if gp.active == r.active && gm.active == r.active {
                let col = (gp.gradient - gm.gradient) / (2.0 * h);
                assert!(
                    (col - r.hessian.unwrap().column(k)).norm() < 1e-4 * (1.0 + col.norm()),
                    "pair {p}: Hessian column {k}"
                );
            }
        }
    }
    // an LP error path: an impossible LP
    let e = solve_lp(
        &[1.0],
        &[vec![1.0], vec![-1.0]],
        &[-1.0, -1.0],
        &[],
        &[],
        "infeasible test LP",
    )
    .unwrap_err();
    assert!(e.to_string().contains("infeasible test LP"), "{e}");
}

#[test]
fn dedicated_simplex_matches_clarabel_on_all_pairs() {
    use mott_geometry::small_lp::solve_small_lp;
    use nalgebra::Vector4;
    let sc = scene();
    for (p, [a, b]) in sc.pairs.iter().enumerate() {
        let (fast, _) = min_scaling_lp(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
        let (slow, _) = min_scaling_clarabel(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap();
        assert!(
            (fast - slow).abs() < 1e-8 * (1.0 + slow.abs()),
            "pair {p}: simplex {fast} clarabel {slow}"
        );
    }
    // the simplex itself answers (no clarabel fallback) on a plain LP
    let g = [
        Vector4::new(1.0, 0.0, 0.0, -1.0),
        Vector4::new(-1.0, 0.0, 0.0, -1.0),
        Vector4::new(0.0, 1.0, 0.0, -1.0),
        Vector4::new(0.0, -1.0, 0.0, -1.0),
        Vector4::new(0.0, 0.0, 1.0, -1.0),
        Vector4::new(0.0, 0.0, -1.0, -1.0),
    ];
    let h = [1.0; 6]; // min alpha with |x|, |y|, |z| <= 1 + alpha: alpha = -1
    let s = solve_small_lp(&Vector4::new(0.0, 0.0, 0.0, 1.0), &g, &h).expect("certified solution");
    assert!(
        (s.value + 1.0).abs() < 1e-12 && s.z.xyz().norm() < 1e-12,
        "{s:?}"
    );
}

#[test]
fn non_finite_inputs_are_errors() {
    let c = Polytope::cuboid(Vector3::new(0.1, 0.1, 0.1)).unwrap();
    let bad = [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(min_scaling(&c, &bad, &c, &[0.0; 6]).is_err());
    let p = Pose::from_coordinates(&bad);
    assert!(min_scaling_lp(&c, &p, &c, &Pose::identity()).is_err());
    assert!(polytope_distance(&c, &p, &c, &Pose::identity()).is_err());
    let s = mott_geometry::SmoothPolytope::new(&c, 2, mott_geometry::Smoothing::Paper).unwrap();
    assert!(
        mott_geometry::MottSolver::default()
            .query(&s, &p, &s, &Pose::identity())
            .is_err()
    );
    assert!(
        mott_geometry::MottSolver::default()
            .solve_from_direction(
                &s,
                &Pose::identity(),
                &s,
                &Pose::identity(),
                &Vector3::zeros()
            )
            .is_err()
    );
}
