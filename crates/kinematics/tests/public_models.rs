//! Real URDFs that nobody in this project wrote: the Franka Panda and the
//! KUKA LBR iiwa 14 as they ship in pybullet's `pybullet_data` (PyPI wheel
//! pybullet 3.2.7), with their meshes (Panda: OBJ through `package://`
//! URIs; iiwa: STL through relative paths) and the Panda's mimic finger
//! joint. They are not committed: `scripts/fetch-robot-models.sh` (run by
//! `make deps`) puts them in `target/robot-models/` (or `$MOTT_ROBOT_MODELS`).
//! These tests FAIL when the files are absent.

use approx::assert_relative_eq;
use mott_kinematics::{JointKind, Model, Shape, UrdfLoader, load_urdf};
use nalgebra::{Matrix3, Point3, Vector3};
use std::path::PathBuf;

fn models_dir() -> PathBuf {
    let dir = std::env::var_os("MOTT_ROBOT_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../target/robot-models"
            ))
        })
        .join("pybullet_data");
    assert!(
        dir.join("franka_panda/panda.urdf").is_file() && dir.join("kuka_iiwa/model.urdf").is_file(),
        "the public robot models are missing from {}: run `scripts/fetch-robot-models.sh` (or `make deps`)",
        dir.display()
    );
    dir
}

fn panda() -> Model {
    let dir = models_dir().join("franka_panda");
    // The meshes are `package://meshes/collision/linkN.obj`: the package
    // `meshes` lives in the robot's directory.
    UrdfLoader::new()
        .use_env(false)
        .package_path(&dir)
        .load_file(dir.join("panda.urdf"))
        .expect("pybullet's panda.urdf loads")
}

#[test]
fn panda_loads_with_meshes_mimic_and_limits() {
    let m = panda();
    let names: Vec<String> = (1..=7)
        .map(|i| format!("panda_joint{i}"))
        .chain(["panda_finger_joint1".to_owned()])
        .collect();
    assert_eq!(m.variable_names(), names);
    assert_eq!(m.num_links(), 13);
    // Limits as the file gives them (pybullet's are wider than the datasheet's).
    assert_eq!(m.lower_limits()[0], -2.9671);
    assert_eq!(m.upper_limits()[3], 0.0);
    assert_eq!(m.velocity_limits()[6], 2.61);
    assert_eq!(m.upper_limits()[7], 0.04);
    // The second finger mimics the first, along -y of the hand.
    let f2 = &m.joints()[m.joint_id("panda_finger_joint2").unwrap()];
    assert!(f2.is_mimic && f2.kind == JointKind::Prismatic);
    assert_eq!(f2.drive.unwrap().variable, 7);
    let mut q = [0.0; 8];
    q[7] = 0.03;
    let poses = m.forward_kinematics(&q).unwrap();
    let hand = poses[m.link_id("panda_hand").unwrap()];
    let l = hand
        .inverse()
        .compose(&poses[m.link_id("panda_leftfinger").unwrap()]);
    let r = hand
        .inverse()
        .compose(&poses[m.link_id("panda_rightfinger").unwrap()]);
    assert_relative_eq!(
        l.translation,
        Vector3::new(0.0, 0.03, 0.0584),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        r.translation,
        Vector3::new(0.0, -0.03, 0.0584),
        epsilon = 1e-12
    );
    // Every link with geometry has its collision mesh, as vertices.
    for link in m.links() {
        if let Some(c) = link.collisions.first() {
            assert!(
                matches!(&c.shape, Shape::ConvexMesh { vertices, path } if vertices.len() >= 8 && path.extension().unwrap() == "obj"),
                "{}",
                link.name
            );
        }
    }
    assert_eq!(
        m.links()
            .iter()
            .filter(|l| !l.collisions.is_empty())
            .count(),
        11
    );
    let hull = m.link_polytopes(m.link_id("panda_link3").unwrap()).unwrap();
    assert!(hull[0].num_facets() >= 20);
}

#[test]
fn panda_meshes_resolve_without_a_package_path_too() {
    // The URDF's own directory is searched last.
    let dir = models_dir().join("franka_panda");
    let m = UrdfLoader::new()
        .use_env(false)
        .load_file(dir.join("panda.urdf"))
        .unwrap();
    assert_eq!(
        m.links()
            .iter()
            .filter(|l| !l.collisions.is_empty())
            .count(),
        11
    );
}

/// The project's dual-arm model and pybullet's Panda have the same
/// kinematics: the flange relative to the base agrees at random q, and at
/// zero it is the published (0.088, 0, 0.926), diag(1, -1, -1).
#[test]
fn panda_kinematics_agree_with_the_dual_arm_model() {
    let p = panda();
    let d = load_urdf(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/dual_panda.urdf"
    ))
    .unwrap();
    let mut seed = 1u64;
    for trial in 0..20 {
        let mut q = [0.0; 7];
        if trial > 0 {
            for v in &mut q {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *v = ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0;
            }
        }
        let mut qp = q.to_vec();
        qp.push(0.0);
        let mut qd = q.to_vec();
        qd.extend_from_slice(&[0.0; 7]);
        let pp = p.forward_kinematics(&qp).unwrap();
        let pd = d.forward_kinematics(&qd).unwrap();
        for (a, b) in [
            ("panda_link8", "left_link8"),
            ("panda_hand", "left_hand"),
            ("panda_link4", "left_link4"),
        ] {
            let x = pp[p.link_id("panda_link0").unwrap()]
                .inverse()
                .compose(&pp[p.link_id(a).unwrap()]);
            let y = pd[d.link_id("left_link0").unwrap()]
                .inverse()
                .compose(&pd[d.link_id(b).unwrap()]);
            // pybullet's file writes pi/2 as 1.57079632679 (11 digits).
            assert_relative_eq!(x.translation, y.translation, epsilon = 1e-9);
            assert_relative_eq!(x.rotation, y.rotation, epsilon = 1e-9);
            if trial == 0 && a == "panda_link8" {
                assert_relative_eq!(
                    x.translation,
                    Vector3::new(0.088, 0.0, 0.926),
                    epsilon = 1e-9
                );
                assert_relative_eq!(
                    x.rotation,
                    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
                    epsilon = 1e-9
                );
            }
        }
    }
}

/// The boxes of the dual-arm model (scenes.md) cover the public collision
/// meshes, and are at most 3 mm larger on any side.
#[test]
fn dual_arm_boxes_cover_the_public_collision_meshes() {
    let p = panda();
    let d = load_urdf(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/dual_panda.urdf"
    ))
    .unwrap();
    for l in [
        "link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand",
    ] {
        let mesh = &p.links()[p.link_id(&format!("panda_{l}")).unwrap()].collisions[0];
        let bx = &d.links()[d.link_id(&format!("left_{l}")).unwrap()].collisions[0];
        let Shape::Box { half_extents: h } = bx.shape else {
            panic!()
        };
        let c = bx.origin.translation;
        let verts: Vec<Point3<f64>> = mesh.link_vertices();
        for k in 0..3 {
            let lo = verts.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
            let hi = verts.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                lo >= c[k] - h[k] - 1e-9 && hi <= c[k] + h[k] + 1e-9,
                "{l} axis {k}: mesh [{lo}, {hi}]"
            );
            assert!(
                lo - (c[k] - h[k]) < 3e-3 && c[k] + h[k] - hi < 3e-3,
                "{l} axis {k}: box too loose"
            );
        }
    }
}

#[test]
fn iiwa_loads_with_stl_meshes() {
    let dir = models_dir().join("kuka_iiwa");
    let m = UrdfLoader::new()
        .use_env(false)
        .load_file(dir.join("model.urdf"))
        .expect("pybullet's kuka_iiwa/model.urdf loads");
    let names: Vec<String> = (1..=7).map(|i| format!("lbr_iiwa_joint_{i}")).collect();
    assert_eq!(m.variable_names(), names);
    assert_relative_eq!(m.upper_limits()[1], 2.09439510239);
    assert_relative_eq!(m.lower_limits()[6], -3.05432619099);
    assert_eq!(m.velocity_limits(), vec![10.0; 7]);
    for link in m.links() {
        let c = &link.collisions[0];
        assert!(
            matches!(&c.shape, Shape::ConvexMesh { path, .. } if path.extension().unwrap() == "stl"),
            "{}",
            link.name
        );
    }
    // Straight up at zero: link 7 at 0.36 + 0.42 + 0.40 + 0.081 m (the
    // iiwa 14's d1, d3, d5 and the last offset of this model).
    let poses = m.forward_kinematics(&[0.0; 7]).unwrap();
    let t = poses[m.link_id("lbr_iiwa_link_7").unwrap()].translation;
    assert_relative_eq!(t, Vector3::new(0.0, 0.0, 1.261), epsilon = 1e-9);
    // Elbow (joint 4) at 90 degrees moves link 7 off the vertical.
    let mut q = [0.0; 7];
    q[3] = std::f64::consts::FRAC_PI_2;
    let poses = m.forward_kinematics(&q).unwrap();
    let t = poses[m.link_id("lbr_iiwa_link_7").unwrap()].translation;
    assert_relative_eq!(t.z, 0.36 + 0.42, epsilon = 1e-9);
    assert_relative_eq!(t.xy().norm(), 0.4 + 0.081, epsilon = 1e-9);
    let hulls = m
        .link_polytopes(m.link_id("lbr_iiwa_link_4").unwrap())
        .unwrap();
    assert!(hulls[0].num_facets() > 20);
}
