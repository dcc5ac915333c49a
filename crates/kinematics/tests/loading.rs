//! URDF loading: joint kinds, mimic joints, limits, collision geometry,
//! mesh paths (relative, package://, file://) and every error path, each
//! with a message that names the file and the element.

use mott_kinematics::{KinematicsError, Shape, UrdfLoader};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// A fresh directory under the system temp dir.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mott-kinematics-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// An ASCII STL of the unit cube [0, 1]^3 (12 triangles).
fn cube_stl() -> String {
    let v = |i: usize| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64];
    let tris = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut s = String::from("solid cube\n");
    for t in tris {
        s += "facet normal 0 0 0\nouter loop\n";
        for i in t {
            let p = v(i);
            s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid cube\n"
}

/// An OBJ tetrahedron.
const TETRA_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n{body}\n</robot>\n")
}

fn load(text: &str) -> Result<mott_kinematics::Model, KinematicsError> {
    UrdfLoader::new().use_env(false).load_str(text, None)
}

const TWO_LINKS: &str = r#"<link name="base"/><link name="tip"/>"#;

#[test]
fn joint_kinds_limits_and_mimic() {
    let text = robot(
        r#"<link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
        <joint name="rev" type="revolute"><parent link="base"/><child link="a"/>
          <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 0 2"/>
          <limit lower="-1" upper="2" velocity="3" effort="4"/></joint>
        <joint name="cont" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/></joint>
        <joint name="pri" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
          <limit lower="0" upper="0.5" velocity="0.2" effort="1"/></joint>
        <joint name="mim" type="revolute"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/>
          <limit lower="-1" upper="1" velocity="1" effort="1"/>
          <mimic joint="rev" multiplier="-2" offset="0.5"/></joint>"#,
    );
    let m = load(&text).unwrap();
    assert_eq!(m.variable_names(), ["rev", "cont", "pri"]);
    assert_eq!(m.lower_limits(), [-1.0, f64::NEG_INFINITY, 0.0]);
    assert_eq!(m.upper_limits(), [2.0, f64::INFINITY, 0.5]);
    assert_eq!(m.velocity_limits(), [3.0, f64::INFINITY, 0.2]);
    let mim = &m.joints()[m.joint_id("mim").unwrap()];
    assert!(mim.is_mimic);
    let d = mim.drive.unwrap();
    assert_eq!((d.variable, d.multiplier, d.offset), (0, -2.0, 0.5));
    // The axis is normalized; the mimic turns by -2 * 0.3 + 0.5 = -0.1 about x.
    let poses = m.forward_kinematics(&[0.3, 0.0, 0.0]).unwrap();
    let rel = poses[m.link_id("c").unwrap()]
        .inverse()
        .compose(&poses[m.link_id("d").unwrap()]);
    assert!((rel.rpy()[0] + 0.1).abs() < 1e-12);
    assert!((poses[m.link_id("a").unwrap()].rpy()[2] - 0.3).abs() < 1e-12);
}

#[test]
fn primitive_collision_shapes() {
    let text = robot(
        r#"<link name="base">
          <collision name="b"><origin xyz="1 2 3" rpy="0 0 0.5"/><geometry><box size="0.2 0.4 0.6"/></geometry></collision>
          <collision><geometry><sphere radius="0.1"/></geometry></collision>
          <collision><geometry><cylinder radius="0.1" length="0.5"/></geometry></collision>
        </link>"#,
    );
    let m = load(&text).unwrap();
    let c = &m.links()[0].collisions;
    assert_eq!(c.len(), 3);
    assert_eq!(c[0].name.as_deref(), Some("b"));
    assert_eq!(c[0].origin.translation, Vector3::new(1.0, 2.0, 3.0));
    assert!(
        matches!(c[0].shape, Shape::Box { half_extents } if (half_extents - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15)
    );
    assert_eq!(c[1].shape, Shape::Sphere { radius: 0.1 });
    assert_eq!(
        c[2].shape,
        Shape::Cylinder {
            radius: 0.1,
            length: 0.5
        }
    );
    // Polytopes: exact box, outer approximations of the round shapes.
    let p = m.link_polytopes(0).unwrap();
    assert_eq!(p[0].num_facets(), 6);
    assert!(p[0].contains(&nalgebra::Point3::new(1.0, 2.0, 3.0), 0.0));
    for s in &p[1..] {
        for dir in [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            Vector3::new(1.0, 1.0, 1.0).normalize(),
        ] {
            assert!(s.support(&dir).1 >= 0.1 - 1e-12);
        }
    }
}

#[test]
fn meshes_relative_package_and_file_uris() {
    let root = temp_dir("meshes");
    write(&root.join("robot/meshes/cube.stl"), &cube_stl());
    write(&root.join("pkgs/mypkg/meshes/tetra.obj"), TETRA_OBJ);
    let abs = root.join("robot/meshes/cube.stl");
    let text = robot(&format!(
        r#"<link name="base">
          <collision><geometry><mesh filename="meshes/cube.stl" scale="2 1 1"/></geometry></collision>
          <collision><geometry><mesh filename="package://mypkg/meshes/tetra.obj"/></geometry></collision>
          <collision><geometry><mesh filename="file://{}"/></geometry></collision>
        </link>"#,
        abs.display()
    ));
    let urdf = root.join("robot/r.urdf");
    write(&urdf, &text);
    // Without the package path the package:// mesh is missing.
    let err = UrdfLoader::new()
        .use_env(false)
        .load_file(&urdf)
        .unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KinematicsError::MissingMesh { .. }), "{msg}");
    assert!(
        msg.contains("r.urdf") && msg.contains("`base`") && msg.contains("package://mypkg"),
        "{msg}"
    );
    // With it (the directory holding the package, or the package itself).
    for dir in [root.join("pkgs"), root.join("pkgs/mypkg")] {
        let m = UrdfLoader::new()
            .use_env(false)
            .package_path(&dir)
            .load_file(&urdf)
            .unwrap();
        let c = &m.links()[0].collisions;
        assert_eq!(c.len(), 3);
        match (&c[0].shape, &c[1].shape, &c[2].shape) {
            (
                Shape::ConvexMesh { vertices: cube, .. },
                Shape::ConvexMesh {
                    vertices: tet,
                    path,
                },
                Shape::ConvexMesh {
                    vertices: cube2, ..
                },
            ) => {
                assert_eq!(cube.len(), 8);
                assert!(cube.iter().any(|p| p.x == 2.0), "scale applied");
                assert_eq!(tet.len(), 4);
                assert!(path.ends_with("mypkg/meshes/tetra.obj"));
                assert_eq!(cube2.len(), 8);
            }
            other => panic!("{other:?}"),
        }
        let polys = m.link_polytopes(0).unwrap();
        assert_eq!(polys[0].num_facets(), 6);
        assert_eq!(polys[1].num_facets(), 4);
    }
    // Without meshes the file loads and the mesh elements are dropped.
    let m = UrdfLoader::new()
        .use_env(false)
        .load_meshes(false)
        .load_file(&urdf)
        .unwrap();
    assert!(m.links()[0].collisions.is_empty());
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn bad_mesh_files_are_errors() {
    let root = temp_dir("badmesh");
    write(&root.join("m.dae"), "<COLLADA/>");
    write(
        &root.join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    for (file, needle) in [
        ("m.dae", "unsupported mesh format"),
        ("flat.obj", "3 distinct vertices"),
    ] {
        let text = robot(&format!(
            r#"<link name="base"><collision><geometry><mesh filename="{file}"/></geometry></collision></link>"#
        ));
        let urdf = root.join("r.urdf");
        write(&urdf, &text);
        let err = UrdfLoader::new()
            .use_env(false)
            .load_file(&urdf)
            .unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, KinematicsError::BadMesh { .. }), "{msg}");
        assert!(
            msg.contains(needle) && msg.contains("`base`") && msg.contains("r.urdf"),
            "{msg}"
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn missing_file() {
    let err = UrdfLoader::new()
        .load_file("/nonexistent/robot.urdf")
        .unwrap_err();
    assert!(matches!(err, KinematicsError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/robot.urdf"), "{err}");
}

#[test]
fn malformed_xml_reports_what_urdf_rs_says() {
    let root = temp_dir("xml");
    let urdf = root.join("broken.urdf");
    write(&urdf, "<robot name=\"x\"><link name=\"a\"></robot>");
    let err = UrdfLoader::new().load_file(&urdf).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KinematicsError::Xml { .. }), "{msg}");
    assert!(
        msg.starts_with("malformed URDF") && msg.contains("broken.urdf"),
        "{msg}"
    );
    // Not a URDF at all: a joint without a child.
    let err = load(&robot(
        r#"<link name="a"/><joint name="j" type="fixed"><parent link="a"/></joint>"#,
    ))
    .unwrap_err();
    assert!(matches!(err, KinematicsError::Xml { .. }), "{err}");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn floating_and_planar_joints_are_not_supported() {
    for kind in ["floating", "planar"] {
        let text = robot(&format!(
            r#"{TWO_LINKS}<joint name="free" type="{kind}"><parent link="base"/><child link="tip"/></joint>"#
        ));
        let err = load(&text).unwrap_err();
        let msg = err.to_string();
        assert!(
            matches!(err, KinematicsError::UnsupportedJoint { .. }),
            "{msg}"
        );
        assert!(
            msg.contains("`free`") && msg.contains(kind) && msg.contains("not supported"),
            "{msg}"
        );
    }
}

#[test]
fn joint_naming_a_missing_link() {
    let text = robot(
        r#"<link name="base"/><joint name="j" type="fixed"><parent link="base"/><child link="ghost"/></joint>"#,
    );
    let err = load(&text).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KinematicsError::MissingLink { .. }), "{msg}");
    assert!(
        msg.contains("`j`") && msg.contains("`ghost`") && msg.contains("child"),
        "{msg}"
    );
}

#[test]
fn cycles() {
    let text = robot(
        r#"<link name="root"/><link name="a"/><link name="b"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
    );
    let err = load(&text).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KinematicsError::Cycle { .. }), "{msg}");
    assert!(
        msg.contains("cycle") && (msg.contains("`a`") || msg.contains("`b`")),
        "{msg}"
    );
    // A cycle through every link: no root at all.
    let text = robot(
        r#"<link name="a"/><link name="b"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
    );
    assert!(matches!(
        load(&text).unwrap_err(),
        KinematicsError::Cycle { .. }
    ));
}

#[test]
fn two_roots_where_one_is_expected() {
    let err = load(&robot(TWO_LINKS)).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KinematicsError::RootCount { .. }), "{msg}");
    assert!(
        msg.contains("expected one root link, found 2: base, tip"),
        "{msg}"
    );
}

#[test]
fn two_parents_duplicates_bad_mimic_bad_axis_bad_limits_bad_shapes() {
    let cases = [
        (
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="fixed"><parent link="a"/><child link="c"/></joint>
            <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint>"#,
            "link `c` is the child of two joints, `j1` and `j2`",
        ),
        (
            r#"<link name="a"/><link name="a"/>"#,
            "two links are named `a`",
        ),
        (
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint>"#,
            "two joints are named `j`",
        ),
        (
            &format!(
                r#"{TWO_LINKS}<joint name="m" type="continuous"><parent link="base"/><child link="tip"/>
                <mimic joint="nobody"/></joint>"#
            ),
            "joint `m` mimics `nobody`: there is no joint of that name",
        ),
        (
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="m" type="continuous"><parent link="b"/><child link="c"/><mimic joint="f"/></joint>"#,
            "joint `m` mimics `f`: that joint is fixed",
        ),
        (
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="m1" type="continuous"><parent link="a"/><child link="b"/><mimic joint="m2"/></joint>
            <joint name="m2" type="continuous"><parent link="b"/><child link="c"/><mimic joint="m1"/></joint>"#,
            "the mimic relations form a cycle",
        ),
        (
            &format!(
                r#"{TWO_LINKS}<joint name="z" type="continuous"><parent link="base"/><child link="tip"/>
                <axis xyz="0 0 0"/></joint>"#
            ),
            "joint `z`: the axis (0, 0, 0) of a continuous joint must be a non-zero vector",
        ),
        (
            &format!(
                r#"{TWO_LINKS}<joint name="l" type="revolute"><parent link="base"/><child link="tip"/>
                <limit lower="1" upper="-1" velocity="1" effort="1"/></joint>"#
            ),
            "joint `l`: the lower limit 1 is above the upper limit -1",
        ),
        (
            r#"<link name="a"><collision><geometry><box size="1 -1 1"/></geometry></collision></link>"#,
            "link `a`: box size [1.0, -1.0, 1.0] must be positive",
        ),
    ];
    for (body, needle) in cases {
        let err = load(&robot(body)).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("<string>: "), "{msg}");
        assert!(msg.contains(needle), "expected `{needle}` in `{msg}`");
    }
}

#[test]
fn builder_models_can_have_several_roots_but_urdf_cannot() {
    let mut b = mott_kinematics::ModelBuilder::new();
    b.add_link("a").add_link("b");
    assert_eq!(b.build().unwrap().roots().len(), 2);
}
