//! The smoothed sets: inside their polytope, ybar, insets, emptiness, errors.

mod common;

use common::scene;
use mott_geometry::smooth::{ybar, ybar_by_vertices};
use mott_geometry::{GeometryError, Polytope, SmoothConvex, SmoothPolytope, Smoothing, barrier};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_in_box(rng: &mut ChaCha8Rng, lo: &Vector3<f64>, hi: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(lo.x..hi.x),
        rng.random_range(lo.y..hi.y),
        rng.random_range(lo.z..hi.z),
    )
}

fn bbox(p: &Polytope) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for v in p.vertices() {
        lo = lo.inf(&v.coords);
        hi = hi.sup(&v.coords);
    }
    (lo, hi)
}

#[test]
fn ybar_lp_matches_vertex_enumeration() {
    let sc = scene();
    for (p, pair) in sc.pairs.iter().enumerate() {
        for b in pair {
            let lp = ybar(&b.polytope).unwrap();
            let ve = ybar_by_vertices(&b.polytope);
            for (k, (x, y)) in lp.iter().zip(&ve).enumerate() {
                assert!(
                    (x - y).abs() < 1e-8,
                    "pair {p} facet {k}: LP {x} vertices {y}"
                );
            }
        }
    }
}

#[test]
fn smoothed_set_is_inside_its_polytope() {
    let sc = scene();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for p in [0usize, 17, 60, 77, 101] {
        let poly = &sc.pairs[p][1].polytope;
        let (lo, hi) = bbox(poly);
        let pad = (hi - lo) * 0.1;
        for rho in [1u32, 2, 5, 9] {
            for sm in [Smoothing::Paper, Smoothing::OneSided] {
                let Ok(s) = SmoothPolytope::new(poly, rho, sm) else {
                    continue;
                };
                let mut inside = 0;
                for _ in 0..3000 {
                    let x = random_in_box(&mut rng, &(lo - pad), &(hi + pad));
                    if s.value(&x) <= 0.0 {
                        inside += 1;
                        assert!(
                            poly.contains(&Point3::from(x), 0.0),
                            "pair {p} rho {rho} {}: {x:?} in S, not in P",
                            sm.name()
                        );
                    }
                }
                assert!(inside > 0, "sampling found no point of the smoothed set");
                // and the surface points themselves
                for _ in 0..50 {
                    let d = random_in_box(&mut rng, &Vector3::repeat(-1.0), &Vector3::repeat(1.0));
                    let (x, _) = barrier::support(&s, &d).unwrap();
                    assert!(poly.contains(&Point3::from(x), 1e-12));
                }
            }
        }
    }
}

#[test]
fn box_face_inset_matches_the_closed_form() {
    let h = Vector3::new(0.3, 0.2, 0.1);
    let cube = Polytope::cuboid(h).unwrap();
    for rho in 1..=9u32 {
        let s = SmoothPolytope::new(&cube, rho, Smoothing::Paper).unwrap();
        let f = s.face_insets().unwrap();
        for k in 0..6 {
            let expect = h[k % 3] * (1.0 - 2f64.powf(-1.0 / (2.0 * rho as f64)));
            assert!(
                (f[k] - expect).abs() < 1e-9,
                "rho {rho} facet {k}: {} vs {expect}",
                f[k]
            );
        }
    }
}

#[test]
fn inset_bound_holds_and_is_tight() {
    let sc = scene();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for p in [2usize, 64, 88] {
        let poly = &sc.pairs[p][0].polytope;
        for (rho, sm) in [
            (1u32, Smoothing::OneSided),
            (3, Smoothing::Paper),
            (3, Smoothing::OneSided),
            (8, Smoothing::Paper),
        ] {
            let Ok(s) = SmoothPolytope::new(poly, rho, sm) else {
                continue;
            };
            let h = s.inset().unwrap();
            let vi = s.vertex_insets().unwrap();
            // tight: attained at a vertex
            assert!((vi.iter().copied().fold(0.0, f64::max) - h).abs() < 1e-12);
            // correct: random points of the polytope (convex combinations of
            // vertices) are within h of the smoothed set
            let vs = poly.vertices();
            let mut worst = 0.0f64;
            for _ in 0..300 {
                let w: Vec<f64> = (0..vs.len())
                    .map(|_| rng.random_range(0.0..1.0f64).powi(4))
                    .collect();
                let tot: f64 = w.iter().sum();
                let x = vs
                    .iter()
                    .zip(&w)
                    .fold(Vector3::zeros(), |acc, (v, wi)| acc + v.coords * (wi / tot));
                let (_, d) = barrier::project(&s, &x).unwrap();
                worst = worst.max(d);
                assert!(
                    d <= h + 1e-12,
                    "pair {p} rho {rho}: point {d} away, bound {h}"
                );
            }
            // each vertex distance is a true distance: the projection is on the surface
            for v in vs {
                let (x, d) = barrier::project(&s, &v.coords).unwrap();
                assert!(s.value(&x).abs() < 1e-10 && ((x - v.coords).norm() - d).abs() < 1e-12);
            }
            assert!(worst <= h);
        }
    }
}

#[test]
fn empty_smoothed_sets_are_detected() {
    let sc = scene();
    let mut empty = 0;
    for (p, pair) in sc.pairs.iter().enumerate() {
        for b in pair {
            match SmoothPolytope::new(&b.polytope, 1, Smoothing::Paper) {
                Ok(s) => assert!(s.min_value() < 0.0),
                Err(GeometryError::EmptySmoothedSet {
                    rho: 1, min_value, ..
                }) => {
                    empty += 1;
                    assert!(min_value >= 0.0, "pair {p}");
                    assert!(p >= 60, "only hulls are empty at rho 1, pair {p}");
                }
                Err(e) => panic!("pair {p}: unexpected error {e}"),
            }
        }
    }
    assert!(
        empty > 0,
        "the paper's rho = 1 smoothing is empty for some hulls"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let cube = Polytope::cuboid(Vector3::new(0.1, 0.1, 0.1)).unwrap();
    assert!(matches!(
        SmoothPolytope::new(&cube, 0, Smoothing::Paper),
        Err(GeometryError::InvalidParameter { .. })
    ));
    assert!(matches!(
        SmoothPolytope::with_ybar(&cube, vec![1.0; 5], 2, Smoothing::Paper),
        Err(GeometryError::SizeMismatch { .. })
    ));
    assert!(matches!(
        SmoothPolytope::with_ybar(
            &cube,
            vec![1.0, 1.0, -1.0, 1.0, 1.0, 1.0],
            2,
            Smoothing::Paper
        ),
        Err(GeometryError::InvalidParameter { .. })
    ));
    // ybar far too small: the set is empty
    assert!(matches!(
        SmoothPolytope::with_ybar(&cube, vec![0.01; 6], 1, Smoothing::Paper),
        Err(GeometryError::EmptySmoothedSet { .. })
    ));
    assert!(mott_geometry::Sphere::new(Point3::origin(), -1.0).is_err());
    assert!(mott_geometry::Sphere::new(Point3::new(f64::NAN, 0.0, 0.0), 1.0).is_err());
    assert!(
        mott_geometry::Ellipsoid::new(
            Point3::origin(),
            nalgebra::Rotation3::identity(),
            Vector3::new(1.0, 0.0, 1.0)
        )
        .is_err()
    );
    let e = mott_geometry::scene::StaticScene::from_json(r#"{"kind": "trajectory", "pairs": []}"#)
        .unwrap_err();
    assert!(e.to_string().contains("expected \"static\""));
    let e = mott_geometry::scene::StaticScene::from_json("{").unwrap_err();
    assert!(e.to_string().contains("parse error"));
    let bad = r#"{"kind": "static", "pairs": [[
      {"kind": "box", "verts": [[5,5,5]], "A": [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]],
       "b": [0.1,0.1,0.1,0.1,0.1,0.1], "pose": [0,0,0,0,0,0]},
      {"kind": "box", "verts": [], "A": [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0]],
       "b": [0.1,0.1,0.1,0.1,0.1], "pose": [0.5,0,0,0,0,0]}]]}"#;
    let e = mott_geometry::scene::StaticScene::from_json(bad).unwrap_err();
    assert!(
        e.to_string().contains("pair 0, body i") && e.to_string().contains("outside"),
        "{e}"
    );
    let bad2 = bad.replace("[[5,5,5]]", "[]");
    let e = mott_geometry::scene::StaticScene::from_json(&bad2).unwrap_err();
    assert!(
        e.to_string().contains("pair 0, body j") && e.to_string().contains("unbounded"),
        "{e}"
    );
}

#[test]
fn insets_exist_for_every_static_body() {
    let sc = scene();
    for (p, pair) in sc.pairs.iter().enumerate() {
        for b in pair {
            for sm in [Smoothing::Paper, Smoothing::OneSided] {
                let s = SmoothPolytope::new(&b.polytope, 3, sm).unwrap();
                let h = s.inset().unwrap_or_else(|e| panic!("pair {p}: {e}"));
                let f = s.face_insets().unwrap().into_iter().fold(0.0, f64::max);
                // a vertex on facet k is at least the face inset of k away
                assert!(
                    h >= f - 1e-12 && h < b.polytope.radius(),
                    "pair {p}: h {h} face {f}"
                );
            }
        }
    }
}

#[test]
fn hull_of_a_mesh_like_point_cloud() {
    // 300 points on an ellipsoid: a hull with hundreds of facets
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let pts: Vec<Point3<f64>> = (0..300)
        .map(|_| {
            let v =
                random_in_box(&mut rng, &Vector3::repeat(-1.0), &Vector3::repeat(1.0)).normalize();
            Point3::new(0.3 * v.x, 0.2 * v.y, 0.1 * v.z)
        })
        .collect();
    let t = std::time::Instant::now();
    let p = Polytope::from_vertices(&pts).unwrap();
    assert!(
        p.num_facets() > 200 && p.vertices().len() > 100,
        "{} facets",
        p.num_facets()
    );
    for v in &pts {
        assert!(p.contains(v, 1e-9));
    }
    let yb = ybar_by_vertices(&p);
    let s = SmoothPolytope::with_ybar(&p, yb.clone(), 3, Smoothing::OneSided).unwrap();
    let h = s.inset().unwrap();
    let paper = SmoothPolytope::with_ybar(&p, yb, 3, Smoothing::Paper).map(|s| s.inset().unwrap());
    eprintln!(
        "{} facets: inset one-sided {h:.4} m, paper {paper:?}",
        p.num_facets()
    );
    // many facets meet near every surface point: both smoothings shrink a
    // lot (known limitation); the one-sided one less
    assert!(paper.is_err() || h < paper.unwrap());
    assert!(t.elapsed().as_secs_f64() < 20.0);
}
