//! Small synthetic reports for examples, doctests and tests: real geometry
//! and exact clearances (computed here), made-up solver logs.

use mott_geometry::{Polytope, Pose as GPose, polytope_distance};
use mott_trajopt::report::{
    BodyJson, BodyKindJson, IterationJson, PairJson, PoseJson, SolveReport,
};
use nalgebra::{Point3, Rotation3, Vector3};

fn polytope_json(
    name: &str,
    kind: BodyKindJson,
    points: &[[f64; 3]],
) -> (BodyJson, Option<Polytope>) {
    let pts: Vec<Point3<f64>> = points.iter().map(|p| Point3::from(*p)).collect();
    let poly = Polytope::from_vertices(&pts).ok();
    let (vertices, faces) = match &poly {
        Some(p) => {
            let v: Vec<Vector3<f64>> = p.vertices().iter().map(|q| q.coords).collect();
            let faces = p
                .facet_vertices()
                .iter()
                .map(|f| crate::scene::order_face(&v, f))
                .collect();
            (v.iter().map(|q| [q.x, q.y, q.z]).collect(), faces)
        }
        None => (points.to_vec(), Vec::new()),
    };
    (
        BodyJson {
            name: name.into(),
            kind,
            vertices,
            faces,
            poses: Vec::new(),
            inset: 0.0,
        },
        poly,
    )
}

fn cuboid(h: [f64; 3]) -> Vec<[f64; 3]> {
    (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -h[0] } else { h[0] },
                if i & 2 == 0 { -h[1] } else { h[1] },
                if i & 4 == 0 { -h[2] } else { h[2] },
            ]
        })
        .collect()
}

fn convergence(rounds: &[usize]) -> Vec<IterationJson> {
    let mut out = Vec::new();
    for (round, &n) in rounds.iter().enumerate() {
        for i in 0..n {
            let t = i as f64 / n.max(1) as f64;
            out.push(IterationJson {
                iteration: i,
                objective: 4.0 * (-(3.0 * t)).exp() + 0.8 + 0.1 * round as f64,
                primal_infeasibility: 0.5 * 10f64.powf(-9.0 * t) / (1.0 + round as f64),
                dual_infeasibility: 1e-2 * 10f64.powf(-6.0 * t),
                round,
            });
        }
    }
    out
}

/// Build the report from bodies with poses per knot, computing the exact
/// clearances of `pairs`.
fn assemble(
    scene: &str,
    bodies: Vec<(BodyJson, Option<Polytope>)>,
    pairs: &[(usize, usize)],
    knots: usize,
    rounds: &[usize],
) -> SolveReport {
    let mut pair_json = Vec::new();
    for &(a, b) in pairs {
        let mut clearance = Vec::with_capacity(knots);
        for k in 0..knots {
            let c = match (&bodies[a].1, &bodies[b].1) {
                (Some(pa), Some(pb)) => {
                    let pose = |bj: &BodyJson| {
                        let p = &bj.poses[k.min(bj.poses.len() - 1)];
                        let r = nalgebra::Matrix3::from_fn(|i, j| p.rotation[i][j]);
                        GPose::new(
                            Rotation3::from_matrix_unchecked(r),
                            Vector3::from(p.translation),
                        )
                    };
                    polytope_distance(pa, &pose(&bodies[a].0), pb, &pose(&bodies[b].0))
                        .map(|d| d.phi)
                        .unwrap_or(f64::NAN)
                }
                _ => f64::NAN,
            };
            clearance.push(c);
        }
        let segment_min = clearance
            .windows(2)
            .map(|w| w[0].min(w[1]) - 0.002)
            .collect();
        pair_json.push(PairJson {
            name: format!("{}-{}", bodies[a].0.name, bodies[b].0.name),
            body_a: a,
            body_b: b,
            phi: clearance.iter().map(|c| c + 0.01).collect(),
            clearance,
            segment_min,
            certified: true,
        });
    }
    let min_knot = pair_json
        .iter()
        .flat_map(|p| p.clearance.iter().copied())
        .fold(f64::INFINITY, f64::min);
    let min_all = pair_json
        .iter()
        .flat_map(|p| p.segment_min.iter().copied())
        .fold(min_knot, f64::min);
    let log = convergence(rounds);
    SolveReport {
        scene: scene.into(),
        method: "mott".into(),
        rho: 3,
        smoothing: "paper".into(),
        safe: rounds.len() > 1,
        outer_sets: false,
        start: "line".into(),
        active_distance: None,
        success: min_all >= 0.0,
        status: "Solve_Succeeded".into(),
        failure: None,
        solve_ms: 123.4,
        iterations: log.len(),
        rounds: rounds.len(),
        cost: log.last().map(|i| i.objective).unwrap_or(0.0),
        min_exact_clearance: min_all,
        min_knot_clearance: min_knot,
        variables: Vec::new(),
        trajectory: vec![Vec::new(); knots],
        bodies: bodies.into_iter().map(|b| b.0).collect(),
        pairs: pair_json,
        convergence: log,
        first_attempt_failure: None,
    }
}

/// Two free boxes swap places, one over and one under, past a static
/// block and a static octahedron: 12 knots, 3 pairs, a 2-round log.
pub fn example_report() -> SolveReport {
    let knots = 12;
    let mut a = polytope_json("a", BodyKindJson::Free, &cuboid([0.2, 0.1, 0.1]));
    let mut b = polytope_json("b", BodyKindJson::Free, &cuboid([0.2, 0.1, 0.1]));
    let mut block = polytope_json("block", BodyKindJson::Static, &cuboid([0.15, 0.15, 0.3]));
    let s = 0.3;
    let mut rock = polytope_json(
        "rock",
        BodyKindJson::Static,
        &[
            [s, 0.0, 0.0],
            [-s, 0.0, 0.0],
            [0.0, s, 0.0],
            [0.0, -s, 0.0],
            [0.0, 0.0, s],
            [0.0, 0.0, -s],
        ],
    );
    for k in 0..knots {
        let t = k as f64 / (knots - 1) as f64;
        let arc = (std::f64::consts::PI * t).sin();
        let pa = GPose::from_xyz_rpy(-0.8 + 1.6 * t, 0.0, 0.32 * arc, 0.0, 0.0, 0.6 * arc);
        let pb = GPose::from_xyz_rpy(0.8 - 1.6 * t, 0.05, -0.32 * arc, 0.3 * arc, 0.0, 0.0);
        a.0.poses.push(PoseJson::from(&pa));
        b.0.poses.push(PoseJson::from(&pb));
    }
    block.0.poses.push(PoseJson::from(&GPose::from_xyz_rpy(
        0.0, 0.55, 0.0, 0.0, 0.0, 0.3,
    )));
    rock.0.poses.push(PoseJson::from(&GPose::from_xyz_rpy(
        0.1, -0.6, 0.1, 0.0, 0.0, 0.0,
    )));
    for body in [&mut a.0, &mut b.0, &mut block.0, &mut rock.0] {
        body.inset = 0.012;
    }
    assemble(
        "example",
        vec![a, b, block, rock],
        &[(0, 1), (0, 2), (1, 3)],
        knots,
        &[9, 5],
    )
}

/// A two-link "arm" (robot links) swings past a static post: 10 knots,
/// 2 pairs; drawn as side-by-side panels.
pub fn example_arm_report() -> SolveReport {
    let knots = 10;
    let mut upper = polytope_json("upper", BodyKindJson::RobotLink, &cuboid([0.05, 0.05, 0.2]));
    let mut lower = polytope_json(
        "lower",
        BodyKindJson::RobotLink,
        &cuboid([0.04, 0.04, 0.15]),
    );
    let mut post = polytope_json("post", BodyKindJson::Static, &cuboid([0.06, 0.06, 0.35]));
    for k in 0..knots {
        let t = k as f64 / (knots - 1) as f64;
        let q1 = -1.2 + 2.4 * t;
        let q2 = 0.9 * (std::f64::consts::PI * t).sin();
        let r1 = Rotation3::from_euler_angles(0.0, 0.0, q1)
            * Rotation3::from_euler_angles(0.0, 0.6, 0.0);
        let base = Vector3::new(0.0, 0.0, 0.1);
        let p1 = GPose::new(r1, base + r1 * Vector3::new(0.0, 0.0, 0.2));
        let elbow = base + r1 * Vector3::new(0.0, 0.0, 0.4);
        let r2 = r1 * Rotation3::from_euler_angles(0.0, q2 + 0.6, 0.0);
        let p2 = GPose::new(r2, elbow + r2 * Vector3::new(0.0, 0.0, 0.15));
        upper.0.poses.push(PoseJson::from(&p1));
        lower.0.poses.push(PoseJson::from(&p2));
    }
    post.0.poses.push(PoseJson::from(&GPose::from_xyz_rpy(
        0.45, 0.0, 0.35, 0.0, 0.0, 0.0,
    )));
    for body in [&mut upper.0, &mut lower.0, &mut post.0] {
        body.inset = 0.01;
    }
    let mut r = assemble(
        "example_arm",
        vec![upper, lower, post],
        &[(0, 2), (1, 2)],
        knots,
        &[7],
    );
    r.rho = 5;
    r.smoothing = "one-sided".into();
    r
}
