//! Free bodies and robots in one forest: the free-body chain is exactly the
//! scene convention `R = Rz(yaw) Ry(pitch) Rx(roll)`, prefixed robots keep
//! their variables, limits and mimic joints.

use approx::assert_relative_eq;
use mott_geometry::Pose;
use mott_kinematics::{Collision, ModelBuilder, Transform, UrdfLoader, load_urdf};
use nalgebra::Vector3;

const DUAL_PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/dual_panda.urdf");

#[test]
fn free_body_pose_is_the_scene_convention() {
    let mut b = ModelBuilder::new();
    b.add_link("world");
    b.add_free_body(
        "book",
        "world",
        vec![Collision::cuboid_at(
            Vector3::zeros(),
            Vector3::new(0.1, 0.02, 0.14),
        )],
    );
    let m = b.build().unwrap();
    assert_eq!(
        m.variable_names(),
        [
            "book.x",
            "book.y",
            "book.z",
            "book.roll",
            "book.pitch",
            "book.yaw"
        ]
    );
    assert!(m.lower_limits().iter().all(|v| *v == f64::NEG_INFINITY));
    let book = m.link_id("book").unwrap();
    assert_eq!(m.links()[book].collisions.len(), 1);
    let mut seed = 5u64;
    for _ in 0..50 {
        let mut q = [0.0; 6];
        for v in &mut q {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v = ((seed >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0;
        }
        let t = m.link_pose(&q, book).unwrap();
        let expected = Pose::from_coordinates(&q);
        assert_relative_eq!(t.rotation, *expected.rotation.matrix(), epsilon = 1e-14);
        assert_relative_eq!(t.translation, expected.translation, epsilon = 1e-15);
        assert_relative_eq!(
            t.rotation,
            Transform::from_xyz_rpy([0.0; 3], [q[3], q[4], q[5]]).rotation,
            epsilon = 1e-14
        );
    }
}

#[test]
fn robots_and_free_bodies_share_one_joint_vector() {
    let robot = load_urdf(DUAL_PANDA).unwrap();
    let mimic = UrdfLoader::new()
        .load_str(
            r#"<robot name="g"><link name="palm"/><link name="f1"/><link name="f2"/>
            <joint name="finger" type="prismatic"><parent link="palm"/><child link="f1"/><axis xyz="0 1 0"/>
              <limit lower="0" upper="0.04" velocity="0.2" effort="1"/></joint>
            <joint name="finger2" type="prismatic"><parent link="palm"/><child link="f2"/><axis xyz="0 -1 0"/>
              <limit lower="0" upper="0.04" velocity="0.2" effort="1"/><mimic joint="finger"/></joint></robot>"#,
            None,
        )
        .unwrap();
    let mut b = ModelBuilder::new();
    b.add_link("world");
    b.add_free_body("a", "world", vec![]);
    b.add_model(
        &robot,
        "arms/",
        Transform::from_translation(Vector3::new(0.0, 0.0, 0.1)),
    );
    b.add_model(&mimic, "gripper/", Transform::identity());
    b.add_free_body("b", "world", vec![]);
    let m = b.build().unwrap();
    let names = m.variable_names();
    assert_eq!(names.len(), 6 + 14 + 1 + 6);
    assert_eq!(names[6], "arms/left_joint1");
    assert_eq!(names[20], "gripper/finger");
    assert_eq!(names[21], "b.x");
    assert_eq!(m.upper_limits()[9], -0.0698);
    assert_eq!(m.roots().len(), 3);
    // The robot's root was placed; its flange moved up by 0.1.
    let mut q = vec![0.0; m.num_variables()];
    q[20] = 0.03;
    let poses = m.forward_kinematics(&q).unwrap();
    let flange = poses[m.link_id("arms/left_link8").unwrap()];
    assert_relative_eq!(
        flange.translation,
        Vector3::new(0.088, -0.5, 1.026),
        epsilon = 1e-12
    );
    let f2 = poses[m.link_id("gripper/f2").unwrap()];
    assert_relative_eq!(
        f2.translation,
        Vector3::new(0.0, -0.03, 0.0),
        epsilon = 1e-15
    );
    let j = &m.joints()[m.joint_id("gripper/finger2").unwrap()];
    assert!(j.is_mimic && j.drive.unwrap().variable == 20);
}
