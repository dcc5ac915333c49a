//! Prints the world pose of every link of the dual-arm model
//! (`models/dual_panda.urdf`) at the zero configuration and at the start
//! and goal of the `dual_arm` scene, with the flange check of the
//! published Panda model.
//!
//! `cargo run --example dual_arm_fk`

use mott::kinematics::{Model, UrdfLoader};

const START: [f64; 14] = [
    0.4182, 0.0569, 0.0, -2.1431, 0.0, 1.7530, 0.7850, //
    -0.4182, 0.0569, 0.0, -2.1431, 0.0, 1.7530, 0.7850,
];
const GOAL: [f64; 14] = [
    1.1071, 0.6589, 0.0, -0.9319, 0.0, 2.4218, 0.7850, //
    -1.1342, 1.1119, 0.0, -0.9032, 0.0, 2.4624, 0.7850,
];

fn print_poses(model: &Model, label: &str, q: &[f64]) -> Result<(), Box<dyn std::error::Error>> {
    println!("\n{label}: q = {q:?}");
    println!(
        "{:<14} {:>9} {:>9} {:>9}   {:>9} {:>9} {:>9}",
        "link", "x", "y", "z", "roll", "pitch", "yaw"
    );
    let poses = model.forward_kinematics(q)?;
    for (link, pose) in model.links().iter().zip(&poses) {
        let t = pose.translation;
        let [r, p, y] = pose.rpy();
        println!(
            "{:<14} {:>9.4} {:>9.4} {:>9.4}   {:>9.4} {:>9.4} {:>9.4}",
            link.name, t.x, t.y, t.z, r, p, y
        );
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let text = mott::bundled::model("dual_panda").ok_or("dual_panda is not bundled")?;
    let model = UrdfLoader::new().load_str_named(text, None, "models/dual_panda.urdf")?;
    println!(
        "{}: {} links, {} variables: {}",
        model.source(),
        model.num_links(),
        model.num_variables(),
        model.variable_names().join(", ")
    );
    print_poses(&model, "zero", &[0.0; 14])?;
    print_poses(&model, "dual_arm start", &START)?;
    print_poses(&model, "dual_arm goal", &GOAL)?;

    let poses = model.forward_kinematics(&[0.0; 14])?;
    for arm in ["left", "right"] {
        let base = poses[model.link_id(&format!("{arm}_link0"))?];
        let flange = poses[model.link_id(&format!("{arm}_link8"))?];
        let rel = base.inverse().compose(&flange);
        println!(
            "\n{arm} flange from its base at zero: {:.4?}, rotation diagonal {:.4?} (published: (0.088, 0, 0.926), diag(1, -1, -1))",
            rel.translation.as_slice(),
            rel.rotation.diagonal().as_slice()
        );
    }
    Ok(())
}
