//! Reliability of the geometry crate on bad and extreme input (issue 7):
//! every bad polytope is an error that names the failed check, and no
//! input makes a constructor, the smoothing, the exact distance or the
//! MOTT query panic or hang.
//!
//! The unit tests in `src/polytope.rs` (`errors`) and
//! `tests/smoothing.rs` (`bad_inputs_are_errors`), `tests/baselines.rs`
//! (`non_finite_inputs_are_errors`) cover one case of each error; this
//! file adds the variants of each (scaled duplicates, tiny rows, open
//! cones, collinear clouds...), the messages, and a seeded random sweep.

use mott_geometry::{
    GeometryError, MAX_COORDINATE, MottSolver, Polytope, Pose, SmoothPolytope, Smoothing,
    polytope_distance,
};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};

fn axes() -> Vec<Vector3<f64>> {
    vec![
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        -Vector3::x(),
        -Vector3::y(),
        -Vector3::z(),
    ]
}

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// The error of `r`, with its message checked for `needle`.
fn err(r: mott_geometry::Result<Polytope>, needle: &str) -> GeometryError {
    match r {
        Ok(poly) => panic!(
            "expected an error with `{needle}`, got a polytope with {} facets",
            poly.num_facets()
        ),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(needle), "`{needle}` not in `{msg}`");
            e
        }
    }
}

#[test]
fn unbounded_half_spaces_name_a_direction_of_escape() {
    // No rows, three rows, five of a box's six, an open pyramid.
    for (normals, offsets) in [
        (vec![], vec![]),
        (axes()[..3].to_vec(), vec![1.0; 3]),
        (axes()[..5].to_vec(), vec![1.0; 5]),
        (
            vec![
                Vector3::new(1.0, 0.0, -1.0),
                Vector3::new(-1.0, 0.0, -1.0),
                Vector3::new(0.0, 1.0, -1.0),
                Vector3::new(0.0, -1.0, -1.0),
            ],
            vec![0.0; 4],
        ),
    ] {
        let n = normals.len();
        let e = err(
            Polytope::from_halfspaces(&normals, &offsets),
            "polytope is unbounded: it extends to infinity along direction",
        );
        let GeometryError::Unbounded { direction } = e else {
            panic!("{e:?}")
        };
        // The direction really escapes: every row is <= 0 along it.
        let d = Vector3::from(direction);
        assert!((d.norm() - 1.0).abs() < 1e-9, "{n} rows: {d:?}");
        for a in &normals {
            assert!(a.dot(&d) <= 1e-9, "{n} rows: {a:?} . {d:?} > 0");
        }
    }
    // The open pyramid escapes upwards.
    let e = Polytope::from_rows(
        &[
            [1.0, 0.0, -1.0],
            [-1.0, 0.0, -1.0],
            [0.0, 1.0, -1.0],
            [0.0, -1.0, -1.0],
        ],
        &[0.0; 4],
    )
    .unwrap_err();
    let GeometryError::Unbounded { direction } = e else {
        panic!("{e:?}")
    };
    assert!(direction[2] > 0.5, "{direction:?}");
}

#[test]
fn empty_and_flat_half_spaces() {
    let e = axes();
    // x <= 1 and -x <= -2: no common point.
    let r = Polytope::from_halfspaces(&e, &[1.0, 1.0, 1.0, -2.0, 1.0, 1.0]);
    assert!(matches!(
        err(r, "polytope is empty: the half-spaces have no common point"),
        GeometryError::Empty
    ));
    // A slab, a segment and a point: flat of dimension 2, 1 and 0.
    for (b, dim) in [
        ([1.0, 1.0, 0.0, 1.0, 1.0, 0.0], 2),
        ([1.0, 0.0, 0.0, 1.0, 0.0, 0.0], 1),
        ([0.0; 6], 0),
    ] {
        let r = Polytope::from_halfspaces(&e, &b);
        let got = err(
            r,
            &format!("polytope is flat: its vertices span only {dim}"),
        );
        assert_eq!(got, GeometryError::Flat { dimension: dim });
    }
}

#[test]
fn zero_and_duplicated_rows_name_their_indices() {
    let mut z = axes();
    z[4] = Vector3::zeros();
    let e = err(
        Polytope::from_halfspaces(&z, &[1.0; 6]),
        "half-space row 4 has a zero normal",
    );
    assert!(matches!(e, GeometryError::ZeroRow { row: 4, .. }));
    // A row too small to define a plane is zero too.
    z[4] = Vector3::new(0.0, -1e-13, 0.0);
    let e = Polytope::from_halfspaces(&z, &[1.0; 6]).unwrap_err();
    assert!(matches!(e, GeometryError::ZeroRow { row: 4, .. }), "{e}");
    // Exact, scaled and nearly-equal duplicates of row 1.
    for (extra, off) in [
        (Vector3::y(), 1.0),
        (Vector3::new(0.0, 3.0, 0.0), 3.0),
        (Vector3::new(1e-12, 1.0, 0.0), 1.0 + 1e-12),
    ] {
        let mut d = axes();
        d.push(extra);
        let e = err(
            Polytope::from_halfspaces(&d, &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, off]),
            "half-space rows 1 and 6 are the same plane (duplicated row)",
        );
        assert_eq!(
            e,
            GeometryError::DuplicateRow {
                first: 1,
                second: 6
            }
        );
    }
    // The same normal with another offset is no duplicate: a redundant
    // row, dropped.
    let mut d = axes();
    d.push(Vector3::y());
    let poly = Polytope::from_halfspaces(&d, &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 5.0]).unwrap();
    assert_eq!(poly.num_facets(), 6);
}

#[test]
fn non_finite_and_mismatched_input_name_the_entry() {
    let e = axes();
    type Case = (Vec<Vector3<f64>>, Vec<f64>, &'static str);
    let cases: [Case; 5] = [
        (
            e.clone(),
            vec![1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0],
            "b[2] is NaN",
        ),
        (
            e.clone(),
            vec![1.0, 1.0, 1.0, f64::INFINITY, 1.0, 1.0],
            "b[3] is inf",
        ),
        (
            {
                let mut v = e.clone();
                v[5].y = f64::NAN;
                v
            },
            vec![1.0; 6],
            "A[5][1] is NaN",
        ),
        (
            {
                let mut v = e.clone();
                v[0].z = f64::NEG_INFINITY;
                v
            },
            vec![1.0; 6],
            "A[0][2] is -inf",
        ),
        (
            e.clone(),
            vec![1.0; 7],
            "6 normals (rows of A) but 7 offsets",
        ),
    ];
    for (n, b, needle) in cases {
        err(Polytope::from_halfspaces(&n, &b), needle);
    }
    let mut pts = vec![
        p(0.0, 0.0, 0.0),
        p(1.0, 0.0, 0.0),
        p(0.0, 1.0, 0.0),
        p(0.0, 0.0, 1.0),
    ];
    pts[3].y = f64::NAN;
    err(Polytope::from_vertices(&pts), "point 3 coordinate 1 is NaN");
    pts[3].y = f64::INFINITY;
    err(Polytope::from_vertices(&pts), "point 3 coordinate 1 is inf");
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let e = err(
            Polytope::cuboid(Vector3::new(0.1, h, 0.1)),
            "box half-extent 1 is",
        );
        assert!(matches!(e, GeometryError::InvalidParameter { .. }));
    }
    err(
        Polytope::cuboid_at(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::repeat(0.1)),
        "box center coordinate 0 is NaN",
    );
}

#[test]
fn degenerate_point_clouds() {
    err(
        Polytope::from_vertices(&[]),
        "too few points for a 3-d convex hull: 0",
    );
    err(
        Polytope::from_vertices(&[p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0), p(0.0, 1.0, 0.0)]),
        "too few points for a 3-d convex hull: 3 (need at least 4)",
    );
    // All equal, collinear, coplanar, and a sliver 1e-9 thick.
    for (pts, dim) in [
        (vec![p(1.0, 1.0, 1.0); 6], 0),
        (
            vec![
                p(0.0, 0.0, 0.0),
                p(1.0, 0.0, 0.0),
                p(2.0, 0.0, 0.0),
                p(3.0, 0.0, 0.0),
            ],
            1,
        ),
        (
            vec![
                p(0.0, 0.0, 0.0),
                p(1.0, 0.0, 0.0),
                p(0.0, 1.0, 0.0),
                p(1.0, 1.0, 0.0),
                p(0.5, 0.2, 0.0),
            ],
            2,
        ),
        (
            vec![
                p(0.0, 0.0, 0.0),
                p(1.0, 0.0, 0.0),
                p(0.0, 1.0, 0.0),
                p(0.3, 0.3, 1e-9),
            ],
            2,
        ),
    ] {
        let e = err(
            Polytope::from_vertices(&pts),
            &format!("polytope is flat: its vertices span only {dim} dimension(s), not 3"),
        );
        assert_eq!(e, GeometryError::Flat { dimension: dim });
    }
}

#[test]
fn smoothing_and_queries_refuse_bad_parameters() {
    let cube = Polytope::cuboid(Vector3::repeat(0.1)).unwrap();
    for rho in [0, 1001, u32::MAX] {
        let e = SmoothPolytope::new(&cube, rho, Smoothing::Paper).unwrap_err();
        assert!(
            e.to_string().contains(&format!(
                "invalid parameter: rho is {rho}, must be an integer in 1..=1000"
            )),
            "{e}"
        );
    }
    let e = SmoothPolytope::with_ybar(
        &cube,
        vec![1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0],
        2,
        Smoothing::Paper,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            GeometryError::NonFinite { .. } | GeometryError::InvalidParameter { .. }
        ),
        "{e}"
    );
    // Non-finite poses: errors, never NaN results.
    let s = SmoothPolytope::new(&cube, 3, Smoothing::OneSided).unwrap();
    for bad in [f64::NAN, f64::INFINITY] {
        let q = Pose::from_xyz_rpy(0.5, bad, 0.0, 0.0, 0.0, 0.0);
        assert!(polytope_distance(&cube, &Pose::identity(), &cube, &q).is_err());
        assert!(
            MottSolver::default()
                .query(&s, &Pose::identity(), &s, &q)
                .is_err()
        );
        let q = Pose::from_xyz_rpy(0.5, 0.0, 0.0, 0.0, bad, 0.0);
        assert!(polytope_distance(&cube, &Pose::identity(), &cube, &q).is_err());
    }
}

#[test]
fn extreme_but_finite_poses_give_finite_answers() {
    let cube = Polytope::cuboid(Vector3::repeat(0.1)).unwrap();
    let s = SmoothPolytope::new(&cube, 3, Smoothing::Paper).unwrap();
    for q in [
        Pose::identity(),
        Pose::from_xyz_rpy(1e-300, 0.0, 0.0, 0.0, 0.0, 0.0),
        Pose::from_xyz_rpy(1e12, 0.0, 0.0, 0.0, 0.0, 0.0),
        Pose::from_xyz_rpy(1e300, -1e300, 0.0, 0.0, 0.0, 0.0),
        Pose::from_xyz_rpy(0.5, 0.0, 0.0, 1e300, -1e300, 1e17),
    ] {
        let exact = polytope_distance(&cube, &Pose::identity(), &cube, &q)
            .unwrap()
            .phi;
        assert!(exact.is_finite(), "{q:?}: {exact}");
        match MottSolver::default().query(&s, &Pose::identity(), &s, &q) {
            Ok(m) => assert!(m.phi.is_finite(), "{q:?}: {}", m.phi),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
}

// ---------------------------------------------------------------------------
// A seeded random sweep: nothing panics, and what is accepted is a polytope.

/// A number of a random magnitude (and, rarely, not a number).
fn wild(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..20) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => 0.0,
        3 => -0.0,
        4 => rng.random_range(-1.0..1.0) * 1e-12,
        5 => rng.random_range(-1.0..1.0) * 1e12,
        6 => 1.0,
        7 => -1.0,
        _ => rng.random_range(-1.0..1.0),
    }
}

/// A random unit-ish normal, sometimes degenerate or repeated.
fn normal(rng: &mut ChaCha8Rng, previous: &[Vector3<f64>]) -> Vector3<f64> {
    match rng.random_range(0..12) {
        0 if !previous.is_empty() => {
            previous[rng.random_range(0..previous.len())] * rng.random_range(0.5..2.0)
        }
        1 if !previous.is_empty() => -previous[rng.random_range(0..previous.len())],
        2 => Vector3::new(wild(rng), wild(rng), wild(rng)),
        _ => Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ),
    }
}

/// Accepted polytopes satisfy their own description.
fn check_invariants(poly: &Polytope, what: &str) {
    assert!(
        poly.num_facets() >= 4,
        "{what}: {} facets",
        poly.num_facets()
    );
    assert!(poly.vertices().len() >= 4, "{what}");
    let scale = poly.radius().max(1e-300);
    for v in poly.vertices() {
        assert!(v.iter().all(|c| c.is_finite()), "{what}: vertex {v:?}");
        for (n, b) in poly.normals().iter().zip(poly.offsets()) {
            assert!((n.norm() - 1.0).abs() < 1e-9, "{what}: normal {n:?}");
            assert!(
                n.dot(&v.coords) <= b + 1e-6 * scale,
                "{what}: vertex outside"
            );
        }
    }
    assert!(
        poly.contains(&poly.interior_point(), 1e-9 * scale),
        "{what}"
    );
}

/// Smoothing, distance and MOTT query on an accepted polytope: no panic.
fn exercise(poly: &Polytope, rng: &mut ChaCha8Rng) {
    let rho = [1, 2, 3, 7][rng.random_range(0..4)];
    let sm = if rng.random_range(0..2) == 0 {
        Smoothing::Paper
    } else {
        Smoothing::OneSided
    };
    let q = Pose::from_xyz_rpy(
        rng.random_range(-3.0..3.0),
        rng.random_range(-3.0..3.0),
        rng.random_range(-3.0..3.0),
        rng.random_range(-4.0..4.0),
        rng.random_range(-4.0..4.0),
        rng.random_range(-4.0..4.0),
    );
    let d = polytope_distance(poly, &Pose::identity(), poly, &q);
    if let Ok(d) = &d {
        assert!(!d.phi.is_nan());
    }
    if let Ok(s) = SmoothPolytope::new(poly, rho, sm) {
        let _ = s.inset();
        let opts = mott_geometry::MottOptions {
            max_iterations: 60,
            ..Default::default()
        };
        let _ = MottSolver::new(opts).query(&s, &Pose::identity(), &s, &q);
    }
}

#[test]
fn random_half_spaces_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(7_000_001);
    let (mut ok, mut refused) = (0, 0);
    let started = Instant::now();
    for case in 0..4000 {
        let m = rng.random_range(0..14);
        let mut normals: Vec<Vector3<f64>> = Vec::new();
        for _ in 0..m {
            let n = normal(&mut rng, &normals);
            normals.push(n);
        }
        let mut offsets: Vec<f64> = (0..m)
            .map(|_| {
                if rng.random_range(0..10) == 0 {
                    wild(&mut rng)
                } else {
                    rng.random_range(-0.2..1.0)
                }
            })
            .collect();
        if rng.random_range(0..30) == 0 {
            offsets.pop();
        }
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| Polytope::from_halfspaces(&normals, &offsets));
        let Ok(r) = r else {
            panic!("case {case} panicked: A = {normals:?}, b = {offsets:?}")
        };
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "case {case} took {:?}",
            t.elapsed()
        );
        match r {
            Ok(poly) => {
                ok += 1;
                check_invariants(&poly, &format!("case {case}"));
                if case % 3 == 0 {
                    let poly2 = poly.clone();
                    let mut r2 = ChaCha8Rng::seed_from_u64(case);
                    let res = std::panic::catch_unwind(move || exercise(&poly2, &mut r2));
                    assert!(
                        res.is_ok(),
                        "case {case}: queries panicked: A = {normals:?}, b = {offsets:?}"
                    );
                }
            }
            Err(e) => {
                refused += 1;
                assert!(!e.to_string().is_empty());
            }
        }
    }
    eprintln!("{ok} accepted, {refused} refused");
    assert!(
        ok > 100 && refused > 100,
        "{ok} accepted, {refused} refused"
    );
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "{:?}",
        started.elapsed()
    );
}

#[test]
fn random_point_clouds_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(7_000_002);
    let (mut ok, mut refused) = (0, 0);
    for case in 0..4000 {
        let n = rng.random_range(0..24);
        // A random affine squash makes flat and thin clouds common.
        let squash = [
            if rng.random_range(0..4) == 0 {
                0.0
            } else {
                1.0
            },
            if rng.random_range(0..6) == 0 {
                1e-10
            } else {
                1.0
            },
            rng.random_range(0.01..1.0),
        ];
        let offset = if rng.random_range(0..8) == 0 {
            1e6
        } else {
            0.0
        };
        let mut pts: Vec<Point3<f64>> = (0..n)
            .map(|_| {
                p(
                    offset + rng.random_range(-1.0..1.0) * squash[0],
                    rng.random_range(-1.0..1.0) * squash[1],
                    rng.random_range(-1.0..1.0) * squash[2],
                )
            })
            .collect();
        if n > 0 && rng.random_range(0..6) == 0 {
            let k = rng.random_range(0..n);
            pts.push(pts[k]); // a repeated point
        }
        if n > 0 && rng.random_range(0..25) == 0 {
            let k = rng.random_range(0..n);
            pts[k].x = wild(&mut rng);
        }
        let input = pts.clone();
        let r = std::panic::catch_unwind(move || Polytope::from_vertices(&input));
        let Ok(r) = r else {
            panic!("case {case} panicked: points = {pts:?}")
        };
        match r {
            Ok(poly) => {
                ok += 1;
                check_invariants(&poly, &format!("case {case}"));
                // The hull contains every input point.
                let tol = 1e-6 * poly.radius().max(1.0) * (1.0 + offset);
                for q in &pts {
                    assert!(poly.contains(q, tol), "case {case}: {q:?} outside its hull");
                }
                if case % 3 == 0 {
                    let mut r2 = ChaCha8Rng::seed_from_u64(case);
                    let res = std::panic::catch_unwind(move || exercise(&poly, &mut r2));
                    assert!(
                        res.is_ok(),
                        "case {case}: queries panicked: points = {pts:?}"
                    );
                }
            }
            Err(e) => {
                refused += 1;
                assert!(!e.to_string().is_empty());
            }
        }
    }
    eprintln!("{ok} accepted, {refused} refused");
    assert!(
        ok > 100 && refused > 100,
        "{ok} accepted, {refused} refused"
    );
}

// ---------------------------------------------------------------------------
// Absurd but valid input: found by this file (issue 7), fixed. Coordinates
// beyond `MAX_COORDINATE` are refused as such, not with a misleading error.

/// A box of half-extent 1e200 used to be refused as "flat of dimension 0"
/// (the squared lengths of the affine-dimension test overflowed); now it is
/// out of range, and so is a unit tetrahedron at x = 1e9 (which used to
/// pass every check and fail with "exact distance query failed").
#[test]
fn huge_and_far_polytopes_are_out_of_range() {
    let out = |r: Result<Polytope, GeometryError>| match r {
        Err(GeometryError::OutOfRange { limit, .. }) => assert_eq!(limit, MAX_COORDINATE),
        other => panic!("{:?}", other.err()),
    };
    out(Polytope::from_halfspaces(&axes(), &[1e200; 6]));
    out(Polytope::from_vertices(&[
        p(0.0, 0.0, 0.0),
        p(1e200, 0.0, 0.0),
        p(0.0, 1e200, 0.0),
        p(0.0, 0.0, 1e200),
    ]));
    let x = 1e9;
    out(Polytope::from_vertices(&[
        p(x, 0.0, 0.0),
        p(x + 1.0, 0.0, 0.0),
        p(x, 1.0, 0.0),
        p(x, 0.0, 1.0),
    ]));
    // At the limit, a box is fine.
    let r = Polytope::from_halfspaces(&axes(), &[MAX_COORDINATE; 6]).unwrap();
    assert_eq!(r.vertices().len(), 8);
}

/// A row `1e308 x <= 1` is the plane `x <= 1e-308`; its norm used to
/// overflow and the polytope was called unbounded.
#[test]
fn huge_rows_are_normalized_without_overflow() {
    let mut n = axes();
    n[0] = Vector3::new(1e308, 0.0, 0.0);
    let r = Polytope::from_halfspaces(&n, &[1.0; 6]).unwrap();
    let xmax = r.vertices().iter().fold(f64::MIN, |m, v| m.max(v.x));
    assert!(xmax.abs() < 1e-300, "{xmax}");
}
