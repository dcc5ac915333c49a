//! The cold MOTT query of two collision bodies (`bodies::mott_query`
//! without a warm start) starts from the exact polytopes' witness normal:
//! from the centre line, Newton can land on the spurious maximum-offset
//! solution of two nearly flat faces (the bodies touching "from the other
//! side", `phi = -(gap + widths)`).

use mott_geometry::{MottSolver, polytope_distance};
use mott_trajopt::bodies::mott_query;
use mott_trajopt::problem::collision_bodies;
use mott_trajopt::scene::SceneLoader;
use std::path::Path;

/// The book at its goal, between the bookends (2 cm to each, 2 cm above
/// the shelf): every pair's offset is at least the exact distance (the
/// smoothed sets are inside the polytopes) and at most that plus the two
/// bodies' insets.
#[test]
fn the_book_at_its_goal_has_offsets_between_the_distance_and_the_insets() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = SceneLoader::new()
        .model_dir(root.join("models"))
        .load_file(&root.join("scenes/bookshelf.json"))
        .unwrap();
    let bodies = collision_bodies(&scene, 0.1, false).unwrap();
    let poses = scene.body_poses(&scene.goal).unwrap();
    let solver = MottSolver::default();
    for &(a, b) in &scene.pairs {
        let phi = mott_query(&solver, &bodies[a], &poses[a], &bodies[b], &poses[b], None)
            .unwrap()
            .phi;
        let d = polytope_distance(
            &scene.bodies[a].polytope,
            &poses[a],
            &scene.bodies[b].polytope,
            &poses[b],
        )
        .unwrap()
        .phi;
        let (na, nb) = (&bodies[a].name, &bodies[b].name);
        assert!((d - 0.02).abs() < 1e-9, "{na}-{nb}: exact {d}");
        assert!(phi >= d - 1e-9, "{na}-{nb}: phi {phi} < exact {d}");
        let slack = bodies[a].inset + bodies[b].inset + 1e-9;
        assert!(
            phi <= d + slack,
            "{na}-{nb}: phi {phi} > {d} + insets {slack}"
        );
    }
}
