//! `mott fk`: the world pose of every link of a URDF, from the shell.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/dual_panda.urdf");

fn mott(args: &[&str], env: Option<(&str, &Path)>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mott"));
    cmd.arg("fk").args(args).env_remove("MOTT_PACKAGE_PATH");
    if let Some((k, v)) = env {
        cmd.env(k, v);
    }
    cmd.output().expect("run mott")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "mott fk failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn link<'a>(doc: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    doc["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == name)
        .unwrap()
}

fn vec3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < tol)
}

#[test]
fn dual_panda_at_zero_and_at_the_scene_start() {
    let doc = json(&mott(&[MODEL, "--json"], None));
    assert_eq!(doc["joints"].as_array().unwrap().len(), 14);
    assert_eq!(doc["joints"][0], "left_joint1");
    assert_eq!(doc["q"].as_array().unwrap().len(), 14);
    let flange = link(&doc, "left_link8");
    assert!(close(
        vec3(&flange["translation"]),
        [0.088, -0.5, 0.926],
        1e-12
    ));
    let r = &flange["rotation"];
    assert!(
        close(vec3(&r[1]), [0.0, -1.0, 0.0], 1e-12) && close(vec3(&r[2]), [0.0, 0.0, -1.0], 1e-12)
    );
    assert_eq!(link(&doc, "left_link1")["parent"], "left_link0");
    assert!(link(&doc, "world")["parent"].is_null());
    // The left arm's start configuration; the right arm's values omitted (zero).
    let doc = json(&mott(
        &[
            MODEL,
            "--q",
            "0.4182,0.0569,0,-2.1431,0,1.7530,0.7850",
            "--json",
        ],
        None,
    ));
    assert!(close(
        vec3(&link(&doc, "left_hand")["translation"]),
        [0.45, -0.30, 0.35],
        1e-4
    ));
    assert_eq!(doc["q"][3].as_f64(), Some(-2.1431));
    assert_eq!(doc["q"][13].as_f64(), Some(0.0));
}

#[test]
fn bundled_model_by_name_and_table_output() {
    let out = mott(&["dual_panda"], None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("joint order and values:") && text.contains("right_joint7"),
        "{text}"
    );
    let line = text
        .lines()
        .find(|l| l.starts_with("right_link8 "))
        .unwrap();
    let cols: Vec<f64> = line
        .split_whitespace()
        .skip(1)
        .map(|c| c.parse().unwrap())
        .collect();
    assert!(
        close([cols[0], cols[1], cols[2]], [0.088, 0.5, 0.926], 1e-6),
        "{line}"
    );
}

#[test]
fn errors_exit_with_a_message() {
    let out = mott(&[MODEL, "--q", &["0"; 15].join(",")], None);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("15 joint values given") && err.contains("14 variables"),
        "{err}"
    );
    let out = mott(&["/nonexistent.urdf"], None);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cannot read URDF file /nonexistent.urdf")
    );
}

#[test]
fn package_path_from_the_flag_and_from_mott_package_path() {
    let root = std::env::temp_dir().join(format!("mott-cli-fk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mesh = root.join("pkgs/mypkg/tetra.obj");
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(
        &mesh,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n",
    )
    .unwrap();
    let urdf: PathBuf = root.join("robot/r.urdf");
    std::fs::create_dir_all(urdf.parent().unwrap()).unwrap();
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="base"><collision><geometry>
        <mesh filename="package://mypkg/tetra.obj"/></geometry></collision></link></robot>"#,
    )
    .unwrap();
    let u = urdf.to_str().unwrap();
    let out = mott(&[u, "--json"], None);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("package://mypkg/tetra.obj") && err.contains("MOTT_PACKAGE_PATH"),
        "{err}"
    );
    let pkgs = root.join("pkgs");
    json(&mott(
        &[u, "--package-path", pkgs.to_str().unwrap(), "--json"],
        None,
    ));
    json(&mott(&[u, "--json"], Some(("MOTT_PACKAGE_PATH", &pkgs))));
    json(&mott(&[u, "--no-meshes", "--json"], None));
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_closed_stdout_ends_quietly() {
    // The reader goes away before `mott` writes (`mott fk ... | head -c0`):
    // the write fails with a broken pipe, which must not be a panic.
    let mut child = Command::new(env!("CARGO_BIN_EXE_mott"))
        .args(["fk", MODEL, "--json"])
        .env_remove("MOTT_PACKAGE_PATH")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run mott");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait for mott");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
}
