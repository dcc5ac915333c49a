//! The exact verification of a trajectory: clearances at the knots,
//! conservative advancement between them, and the depth of an overlap on a
//! segment it cannot certify.

use mott_trajopt::scene::{Scene, SceneLoader};
use mott_trajopt::verify::{UNCERTIFIED_SAMPLES, verify};

/// A 0.2 m cube moving along x at height `y` past a 0.2 x 0.2 x 1 m post
/// at the origin (clear when `y > 0.2`).
fn scene() -> Scene {
    let text = r#"{
      "format": 1, "name": "pass", "knots": 3, "rho": 3, "smoothing": "one-sided",
      "limits": {"dlin": 2.0, "dang": 0.3},
      "bodies": [
        {"name": "mover", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
         "start": [-1.0, 0.5, 0, 0, 0, 0], "goal": [1.0, 0.5, 0, 0, 0, 0]},
        {"name": "post", "kind": "static", "shape": {"box": [0.1, 0.1, 0.5]}, "pose": [0, 0, 0, 0, 0, 0]}
      ],
      "pairs": [["mover", "post"]]
    }"#;
    SceneLoader::new().load_str(text, "<pass>", None).unwrap()
}

fn line(y: f64) -> Vec<Vec<f64>> {
    [-1.0, 0.0, 1.0]
        .iter()
        .map(|&x| vec![x, y, 0.0, 0.0, 0.0, 0.0])
        .collect()
}

#[test]
fn a_clear_pass_is_certified_with_its_clearances() {
    let s = scene();
    let v = verify(&s, &line(0.5)).unwrap();
    assert!(v.is_safe());
    for (t, c) in v.clearance[0].iter().enumerate() {
        // Corner to edge at the ends: gaps 0.8 along x and 0.3 along y.
        let exact = if t == 1 { 0.3 } else { 0.8f64.hypot(0.3) };
        assert!((c - exact).abs() < 1e-6, "knot {t}: {c}");
    }
    assert!(v.certified[0].iter().all(|&c| c));
    assert!(v.min_overall() > 0.29, "{}", v.min_overall());
}

/// Both knots of the first segment are clear, the middle of it is not:
/// advancement stops at the first contact (about 0 m) and the sampling
/// reads the depth of the overlap (0.05 m at the middle).
#[test]
fn an_overlap_between_clear_knots_reads_its_depth() {
    let s = scene();
    let traj = vec![
        vec![-1.0, 0.15, 0.0, 0.0, 0.0, 0.0],
        vec![1.0, 0.15, 0.0, 0.0, 0.0, 0.0],
        vec![1.0, 0.5, 0.0, 0.0, 0.0, 0.0],
    ];
    let v = verify(&s, &traj).unwrap();
    assert!(v.clearance[0].iter().all(|&c| c > 0.5));
    assert!(!v.certified[0][0]);
    assert!(!v.is_safe());
    let (min, at) = (v.segment_min[0][0], v.segment_argmin[0][0]);
    assert!((min + 0.05).abs() < 1e-6, "depth {min}");
    assert!(
        (at - 0.5).abs() <= 1.0 / UNCERTIFIED_SAMPLES as f64,
        "at {at}"
    );
    assert!(v.certified[0][1]);
}
