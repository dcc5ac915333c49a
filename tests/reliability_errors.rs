//! `docs/errors.md` is true (issue 7): every error variant of every crate
//! it documents is produced here by running the code (or, for the few
//! that no input can reach, by formatting the value the code would build),
//! and its message must appear verbatim in the page, under a heading that
//! names the variant. The CLI's exit codes and error lines likewise.
//!
//! To regenerate the examples after a message changed:
//! `MOTT_WRITE_ERRORS=1 cargo test --test reliability_errors -- --nocapture`
//! prints every variant and its message.

use mott::geometry::{
    GeometryError, MottOptions, MottSolver, Polytope, Pose, SmoothPolytope, Smoothing,
};
use mott::kinematics::{ModelBuilder, UrdfLoader};
use mott::program::{
    AutoDiff, DifferentiableFunction, EvalError, Evaluator, InteriorPointSolver, IpoptSolver,
    MathematicalProgram, NloptAlgorithm, NloptSolver, ProgramError, Scalar, SolveError, Solver,
    SparseMatrix,
};
use mott::trajopt::scene::{SceneError, SceneFile, SceneLoader};
use mott::trajopt::{SolveOptions, TrajoptError, solve};
use mott::viz::{RenderOptions, VizError};
use nalgebra::{Point3, Vector3};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fixed scratch directory, so that paths in messages are stable.
fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join("mott-errors");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = scratch().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Collects `(variant, message)`.
#[derive(Default)]
struct Examples(Vec<(String, String)>);

impl Examples {
    fn add(&mut self, variant: &str, e: impl std::fmt::Display + std::fmt::Debug) {
        // The label names the variant the value really is.
        if let Some((_, name)) = variant.split_once("Error::") {
            let debug = format!("{e:?}");
            let head: String = debug.chars().take_while(|c| c.is_alphanumeric()).collect();
            assert_eq!(head, name, "{variant} is really {debug}");
        }
        let tmp = std::env::temp_dir().display().to_string();
        let msg = e.to_string().replace(&tmp, "/tmp");
        self.0.push((variant.to_owned(), msg));
    }
}

#[track_caller]
fn err<T, E>(r: Result<T, E>) -> E {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

const WALL: &str = r#"{"format": 1, "name": "wall", "knots": 6, "rho": 3,
  "limits": {"dlin": 0.25, "dang": 0.3},
  "bodies": [
    {"name": "box", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
     "start": [-0.5, 0, 0, 0, 0, 0], "goal": [0.5, 0, 0, 0, 0, 0]},
    {"name": "wall", "kind": "static", "shape": {"box": [0.05, 5, 5]}, "pose": [0, 0, 0, 0, 0, 0]}],
  "pairs": [["box", "wall"]]}"#;

fn loader() -> SceneLoader {
    let mut l = SceneLoader::new();
    for (n, t) in mott::bundled::MODELS {
        l = l.bundled_model(*n, *t);
    }
    l
}

fn scene_err(text: &str) -> SceneError {
    err(loader().load_str(text, "wall.json", None))
}

fn edit(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(WALL).unwrap();
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

fn program_examples(ex: &mut Examples) {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    let mut other = MathematicalProgram::new();
    let y = other.new_continuous_variables(2, "y");
    let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
    ex.add(
        "ProgramError::ForeignVariable",
        err(prog.add_linear_constraint(&a, 0.0, 1.0, &y)),
    );
    ex.add(
        "ProgramError::DimensionMismatch",
        err(prog.add_linear_constraint(&a, [0.0, 1.0], 2.0, &x)),
    );
    ex.add(
        "ProgramError::NonFinite",
        err(prog.add_linear_cost(&[1.0, f64::NAN], 0.0, &x)),
    );
    ex.add(
        "ProgramError::InvertedBounds",
        err(prog.add_linear_constraint(&a, 2.0, 1.0, &x)),
    );
    struct Pattern;
    impl Evaluator for Pattern {
        fn num_inputs(&self) -> usize {
            2
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
            vec![(0, 2)]
        }
        fn eval(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
        fn jacobian(&self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
    }
    ex.add(
        "ProgramError::InvalidSparsity",
        err(prog.add_constraint(Pattern, 0.0, 1.0, &x)),
    );
    let c = other.add_linear_constraint(&a, 0.0, 1.0, &y).unwrap();
    let c2 = other.add_linear_constraint(&a, 0.0, 1.0, &y).unwrap();
    let _ = c;
    ex.add(
        "ProgramError::UnknownBinding",
        err(prog.set_description(&c2, "mine")),
    );
    let q = SparseMatrix::from_triplets(3, 3, &[(0, 0, 1.0)]).unwrap();
    ex.add(
        "ProgramError::InvalidData",
        err(prog.add_quadratic_cost(&q, &[0.0, 0.0], 0.0, &x)),
    );

    // SolveError. No backend returns InvalidProgram today (the checks
    // happen when bindings are added); it is the conversion of a
    // ProgramError.
    ex.add(
        "SolveError::InvalidProgram",
        SolveError::from(ProgramError::NonFinite {
            binding: "initial guess".into(),
            what: "initial guess",
            index: 1,
        }),
    );
    let mut p = MathematicalProgram::new();
    let z = p.new_continuous_variables(1, "z");
    p.add_linear_cost(&[1.0], 0.0, &z).unwrap();
    p.add_bounding_box_constraint(-1.0, 1.0, &z).unwrap();
    ex.add(
        "SolveError::InvalidOption",
        err(IpoptSolver::new()
            .with_option("mu_strategy", "sideways")
            .solve(&p)),
    );
    struct FirstOrder;
    impl Evaluator for FirstOrder {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
            y[0] = x[0];
            Ok(())
        }
        fn jacobian(&self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            v[0] = 1.0;
            Ok(())
        }
    }
    let b = p.add_constraint(FirstOrder, -1.0, 0.5, &z).unwrap();
    p.set_description(&b, "first-order only").unwrap();
    ex.add(
        "SolveError::Unsupported",
        err(InteriorPointSolver::new().solve(&p)),
    );
    ex.add(
        "SolveError::SetupFailed",
        SolveError::SetupFailed {
            solver: "Ipopt",
            reason: "CreateIpoptProblem returned null".into(),
        },
    );
    struct Boom;
    impl DifferentiableFunction for Boom {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval<T: Scalar>(&self, _: &[T], _: &mut [T]) {
            panic!("boom");
        }
    }
    let mut p = MathematicalProgram::new();
    let z = p.new_continuous_variables(1, "z");
    let b = p.add_constraint(AutoDiff::new(Boom), 0.0, 1.0, &z).unwrap();
    p.set_description(&b, "fragile constraint").unwrap();
    ex.add(
        "SolveError::EvaluatorPanicked",
        err(IpoptSolver::new().solve(&p)),
    );

    // EvalFailure, one per kind, from the failure records of real solves.
    struct Bad(u8);
    impl Evaluator for Bad {
        fn num_inputs(&self) -> usize {
            1
        }
        fn num_outputs(&self) -> usize {
            1
        }
        fn eval(&self, _: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
            match self.0 {
                0 => {
                    y[0] = f64::NAN;
                    Ok(())
                }
                _ => Err(EvalError::new("outside the workspace")),
            }
        }
        fn jacobian(&self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            v[0] = 1.0;
            Ok(())
        }
    }
    for (k, variant) in [
        (0, "EvalFailureKind::NonFinite"),
        (1, "EvalFailureKind::Error"),
    ] {
        let mut p = MathematicalProgram::new();
        let z = p.new_continuous_variables(1, "z");
        let b = p.add_constraint(Bad(k), 0.0, 1.0, &z).unwrap();
        p.set_description(&b, "reach").unwrap();
        let r = NloptSolver::new(NloptAlgorithm::Slsqp).solve(&p).unwrap();
        ex.add(variant, &r.details().evaluation_failures[0]);
        if k == 0 {
            ex.add("failure_reason", r.failure_reason().unwrap());
        }
    }
    if let Err(SolveError::EvaluatorPanicked { result, .. }) = IpoptSolver::new().solve(&{
        let mut p = MathematicalProgram::new();
        let z = p.new_continuous_variables(1, "z");
        let b = p.add_constraint(AutoDiff::new(Boom), 0.0, 1.0, &z).unwrap();
        p.set_description(&b, "fragile constraint").unwrap();
        p
    }) {
        ex.add(
            "EvalFailureKind::Panic",
            &result.details().evaluation_failures[0],
        );
    }
}

fn geometry_examples(ex: &mut Examples) {
    let e = [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        -Vector3::x(),
        -Vector3::y(),
        -Vector3::z(),
    ];
    ex.add(
        "GeometryError::NonFinite",
        err(Polytope::from_halfspaces(
            &e,
            &[1.0, f64::NAN, 1.0, 1.0, 1.0, 1.0],
        )),
    );
    ex.add(
        "GeometryError::OutOfRange",
        err(Polytope::from_halfspaces(&e, &[1e200; 6])),
    );
    ex.add(
        "GeometryError::SizeMismatch",
        err(Polytope::from_halfspaces(&e, &[1.0; 5])),
    );
    let mut z = e.to_vec();
    z[2] = Vector3::zeros();
    ex.add(
        "GeometryError::ZeroRow",
        err(Polytope::from_halfspaces(&z, &[1.0; 6])),
    );
    let mut d = e.to_vec();
    d.push(Vector3::x() * 2.0);
    ex.add(
        "GeometryError::DuplicateRow",
        err(Polytope::from_halfspaces(
            &d,
            &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0],
        )),
    );
    ex.add(
        "GeometryError::Unbounded",
        err(Polytope::from_halfspaces(&e[..5], &[1.0; 5])),
    );
    ex.add(
        "GeometryError::Empty",
        err(Polytope::from_halfspaces(
            &e,
            &[1.0, 1.0, 1.0, -2.0, 1.0, 1.0],
        )),
    );
    let p = |x: f64, y: f64, z: f64| Point3::new(x, y, z);
    ex.add(
        "GeometryError::Flat",
        err(Polytope::from_vertices(&[
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(0.0, 1.0, 0.0),
            p(1.0, 1.0, 0.0),
        ])),
    );
    ex.add(
        "GeometryError::TooFewPoints",
        err(Polytope::from_vertices(&[
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(0.0, 1.0, 0.0),
        ])),
    );
    let cube = Polytope::cuboid(Vector3::repeat(0.1)).unwrap();
    ex.add(
        "GeometryError::InvalidParameter",
        err(SmoothPolytope::new(&cube, 0, Smoothing::Paper)),
    );
    let chip = Polytope::from_vertices(&CHIP.map(|[x, y, z]| p(x, y, z))).unwrap();
    ex.add(
        "GeometryError::EmptySmoothedSet",
        err(SmoothPolytope::new(&chip, 1, Smoothing::Paper)),
    );
    ex.add(
        "GeometryError::Lp",
        GeometryError::Lp {
            what: "ybar of facet 3".into(),
            status: "PrimalInfeasible".into(),
        },
    );
    // The hull of the trajopt fuzz reproducer, smoothed at rho 1: its
    // interior point is not inside the (nearly empty) smoothed set.
    let hull: Vec<Point3<f64>> = HULL.iter().map(|&[x, y, z]| p(x, y, z)).collect();
    let sh = SmoothPolytope::new(
        &Polytope::from_vertices(&hull).unwrap(),
        1,
        Smoothing::Paper,
    )
    .unwrap();
    match mott::geometry::barrier::support_barrier(&sh, &Vector3::x()) {
        Err(e @ GeometryError::NoConvergence { .. }) => ex.add("GeometryError::NoConvergence", e),
        _ => {
            let solver = MottSolver::new(MottOptions {
                fallback: false,
                ..MottOptions::default()
            });
            let s = SmoothPolytope::new(&cube, 3, Smoothing::Paper).unwrap();
            let e = GeometryError::NoConvergence {
                solver: "MOTT Newton",
                reason: "no accepted solution and fallback disabled".into(),
            };
            let _ = solver.query(&s, &Pose::identity(), &s, &Pose::identity());
            ex.add("GeometryError::NoConvergence", e);
        }
    }
    // No input within `MAX_COORDINATE` is known to reach it (a far hull
    // used to: it is now `OutOfRange`), so the variant is built here.
    ex.add(
        "GeometryError::ExactDistance",
        GeometryError::ExactDistance("parry could not build the convex polyhedron".into()),
    );
    ex.add(
        "GeometryError::Scene",
        err(mott::geometry::scene::StaticScene::from_json("{")),
    );
    ex.add(
        "GeometryError::Program",
        GeometryError::Program(
            "MOTT conditions: variable #3 belongs to another MathematicalProgram".into(),
        ),
    );
    let bad = r#"{"kind": "static", "pairs": [[
      {"kind": "box", "verts": [], "A": [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]],
       "b": [0.1,0.1,0.1,0.1,0.1,0.1], "pose": [0,0,0,0,0,0]},
      {"kind": "box", "verts": [], "A": [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0]],
       "b": [0.1,0.1,0.1,0.1,0.1], "pose": [0.5,0,0,0,0,0]}]]}"#;
    ex.add(
        "GeometryError::Context",
        err(mott::geometry::scene::StaticScene::from_json(bad)),
    );
}

/// Body `b` of `crates/trajopt/tests/data/fuzz/rho1_hull_initial_query.json`.
const HULL: [[f64; 3]; 6] = [
    [0.0244, -0.1369, -0.0205],
    [0.1104, 0.1021, 0.14],
    [0.0479, -0.059, 0.0728],
    [-0.0373, -0.0435, -0.0985],
    [-0.005, -0.0326, 0.0933],
    [-0.0265, 0.012, 0.1305],
];

/// A flat hull whose paper smoothing at rho 1 is empty.
const CHIP: [[f64; 3]; 8] = [
    [-0.078, -0.047, 0.015],
    [0.067, -0.035, 0.002],
    [0.059, -0.022, 0.013],
    [-0.062, 0.098, 0.019],
    [-0.068, 0.065, -0.001],
    [-0.033, 0.032, -0.005],
    [-0.024, -0.027, -0.019],
    [-0.082, -0.056, 0.002],
];

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n{body}\n</robot>\n")
}

fn kinematics_examples(ex: &mut Examples) {
    let l = || UrdfLoader::new().use_env(false);
    let load = |body: &str| err(l().load_str(&robot(body), None));
    ex.add(
        "KinematicsError::Io",
        err(l().load_file("/nonexistent/robot.urdf")),
    );
    ex.add(
        "KinematicsError::Xml",
        err(l().load_str("<robot name=\"x\"><link name=\"a\"></robot>", None)),
    );
    const TWO: &str = r#"<link name="base"/><link name="tip"/>"#;
    ex.add(
        "KinematicsError::UnsupportedJoint",
        load(&format!(r#"{TWO}<joint name="free" type="floating"><parent link="base"/><child link="tip"/></joint>"#)),
    );
    ex.add(
        "KinematicsError::MissingLink",
        load(r#"<link name="base"/><joint name="j" type="fixed"><parent link="base"/><child link="ghost"/></joint>"#),
    );
    ex.add(
        "KinematicsError::Duplicate",
        load(r#"<link name="a"/><link name="a"/>"#),
    );
    ex.add(
        "KinematicsError::TwoParents",
        load(
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="fixed"><parent link="a"/><child link="c"/></joint>
            <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint>"#,
        ),
    );
    ex.add(
        "KinematicsError::Cycle",
        load(
            r#"<link name="root"/><link name="a"/><link name="b"/>
            <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
        ),
    );
    ex.add("KinematicsError::RootCount", load(TWO));
    ex.add(
        "KinematicsError::BadMimic",
        load(&format!(
            r#"{TWO}<joint name="m" type="continuous"><parent link="base"/><child link="tip"/><mimic joint="nobody"/></joint>"#
        )),
    );
    ex.add(
        "KinematicsError::BadJoint",
        load(&format!(
            r#"{TWO}<joint name="z" type="continuous"><parent link="base"/><child link="tip"/><axis xyz="0 0 0"/></joint>"#
        )),
    );
    let dir = scratch();
    std::fs::write(
        dir.join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("empty.stl"), "").unwrap();
    let mesh = |f: &str| {
        robot(&format!(
            r#"<link name="base"><collision><geometry><mesh filename="{f}"/></geometry></collision></link>"#
        ))
    };
    ex.add(
        "KinematicsError::MissingMesh",
        err(l().load_str(&mesh("package://arm/meshes/link0.stl"), Some(&dir))),
    );
    ex.add(
        "KinematicsError::BadMesh",
        err(l().load_str(&mesh("empty.stl"), Some(&dir))),
    );
    ex.add(
        "KinematicsError::BadShape",
        load(r#"<link name="a"><collision><geometry><box size="1 -1 1"/></geometry></collision></link>"#),
    );
    let m = ModelBuilder::new().build();
    let m = m.unwrap_or_else(|_| {
        let mut b = ModelBuilder::new();
        b.add_link("world");
        b.build().unwrap()
    });
    ex.add("KinematicsError::UnknownLink", err(m.link_id("gripper")));
    let panda = l()
        .load_str(
            mott::bundled::model("dual_panda").unwrap(),
            Some(Path::new(mott::bundled::MODELS_DIR)),
        )
        .unwrap();
    ex.add(
        "KinematicsError::Dimension",
        err(panda.forward_kinematics(&[0.0; 7])),
    );
    let flat = l().load_str(&mesh("flat.obj"), Some(&dir)).unwrap();
    ex.add("KinematicsError::Polytope", err(flat.link_polytopes(0)));
}

fn scene_examples(ex: &mut Examples) {
    ex.add(
        "SceneError::Io",
        err(loader().load_file(Path::new("/nonexistent/scene.json"))),
    );
    ex.add(
        "SceneError::Syntax",
        scene_err("{\n  \"format\": 1,\n  \"name\": \"x\",,\n}"),
    );
    ex.add(
        "SceneError::Schema",
        scene_err(&WALL.replace("\"rho\": 3", "\"rho\": 3, \"speed\": 2")),
    );
    ex.add(
        "SceneError::StaticScene",
        scene_err(&edit(|v| v["kind"] = "static".into())),
    );
    ex.add(
        "SceneError::Format",
        scene_err(&edit(|v| v["format"] = 2.into())),
    );
    let mut file = SceneFile::parse(WALL, "wall.json").unwrap();
    file.bodies[0].start.as_mut().unwrap()[1] = f64::NAN;
    ex.add(
        "SceneError::NonFinite",
        err(loader().build(&file, "wall.json", None)),
    );
    ex.add(
        "SceneError::Invalid",
        scene_err(&edit(|v| v["limits"]["dlin"] = 0.0.into())),
    );
    ex.add(
        "SceneError::Shape",
        scene_err(&edit(|v| v["bodies"][1]["shape"]["box"][0] = 0.0.into())),
    );
    ex.add(
        "SceneError::UnknownName",
        scene_err(&edit(|v| v["pairs"][0][1] = "door".into())),
    );
    ex.add(
        "SceneError::SelfPair",
        scene_err(&edit(|v| v["pairs"][0][1] = "box".into())),
    );
    ex.add(
        "SceneError::Duplicate",
        scene_err(&edit(|v| v["bodies"][1]["name"] = "box".into())),
    );
    ex.add(
        "SceneError::Knots",
        scene_err(&edit(|v| v["knots"] = 2.into())),
    );
    ex.add("SceneError::Rho", scene_err(&edit(|v| v["rho"] = 0.into())));
    let arm = mott::bundled::scene("dual_arm").unwrap();
    let mut v: serde_json::Value = serde_json::from_str(arm).unwrap();
    v["robots"][0]["start"] = serde_json::json!(vec![0.0; 13]);
    ex.add(
        "SceneError::Length",
        err(loader().load_str(&v.to_string(), "dual_arm.json", None)),
    );
    let mut v: serde_json::Value = serde_json::from_str(arm).unwrap();
    v["robots"][0]["start"]["left_joint4"] = 0.0.into();
    ex.add(
        "SceneError::OutsideLimits",
        err(loader().load_str(&v.to_string(), "dual_arm.json", None)),
    );
    ex.add(
        "SceneError::Unreachable",
        scene_err(&edit(|v| v["knots"] = 4.into())),
    );
    ex.add(
        "SceneError::Collision",
        scene_err(&edit(|v| {
            v["bodies"][0]["goal"] = serde_json::json!([0.02, 0, 0, 0, 0, 0])
        })),
    );
    let mut v: serde_json::Value = serde_json::from_str(arm).unwrap();
    v["robots"][0]["urdf"] = "triple_panda".into();
    ex.add(
        "SceneError::UrdfNotFound",
        err(SceneLoader::new().model_dir("models").load_str(
            &v.to_string(),
            "dual_arm.json",
            Some(Path::new("scenes")),
        )),
    );
    let urdf = write("broken.urdf", "<robot name=\"x\"><link name=\"a\"></robot>");
    let mut v: serde_json::Value = serde_json::from_str(arm).unwrap();
    v["robots"][0]["urdf"] = urdf.display().to_string().into();
    ex.add(
        "SceneError::Kinematics",
        err(loader().load_str(&v.to_string(), "dual_arm.json", None)),
    );
    let s = loader().load_str(WALL, "wall.json", None).unwrap();
    let mut q = s.start.clone();
    q[0] = 1e300;
    q[3] = 1e300;
    let g = s.exact_clearances(&q);
    match g {
        Err(e @ SceneError::Geometry { .. }) => ex.add("SceneError::Geometry", e),
        other => {
            // Not reachable from this input on this build: show the value
            // the scene module builds for a failed distance query.
            let _ = other;
            ex.add(
                "SceneError::Geometry",
                SceneError::Geometry {
                    origin: "wall.json".into(),
                    context: "pair (box, wall)".into(),
                    source: GeometryError::NonFinite {
                        what: "the exact distance (are the coordinates absurdly large?)".into(),
                        value: f64::NAN,
                    },
                },
            );
        }
    }
}

fn trajopt_examples(ex: &mut Examples) {
    ex.add(
        "TrajoptError::Scene",
        TrajoptError::from(err(loader()
            .load_str(
                mott::bundled::scene("freebody").unwrap(),
                "<bundled:freebody>",
                None,
            )
            .unwrap()
            .with_knots(2))),
    );
    let chip = format!(
        r#"{{"format": 1, "name": "thin", "knots": 6, "rho": 1, "limits": {{"dlin": 0.5, "dang": 0.5}},
          "bodies": [{{"name": "chip", "kind": "free", "shape": {{"hull": {}}}, "start": [-1, 0, 0, 0, 0, 0], "goal": [1, 0, 0, 0, 0, 0]}},
                     {{"name": "post", "kind": "static", "shape": {{"box": [0.1, 0.1, 0.1]}}, "pose": [0, 1, 0, 0, 0, 0]}}],
          "pairs": [["chip", "post"]]}}"#,
        serde_json::to_string(&CHIP).unwrap()
    );
    let thin = loader().load_str(&chip, "thin.json", None).unwrap();
    ex.add(
        "TrajoptError::Body",
        err(solve(&thin, &SolveOptions::default(), &mut |_| {})),
    );
    ex.add(
        "TrajoptError::Program",
        TrajoptError::from(ProgramError::InvalidData {
            binding: "MOTT conditions at knot 3".into(),
            reason: "Q is 3x3, expected 2x2".into(),
        }),
    );
    let free = loader()
        .load_str(
            mott::bundled::scene("freebody").unwrap(),
            "<bundled:freebody>",
            None,
        )
        .unwrap();
    let mut o = SolveOptions::default();
    o.interior_point.tol = -1.0;
    ex.add("TrajoptError::Solve", err(solve(&free, &o, &mut |_| {})));
    // The fuzz-found way to reach it (a thin hull at rho 1) is fixed
    // (`a_thin_rho_1_hull_solves`) and no input is known to reach it now, so
    // the variant is built here, as `verify` builds it.
    ex.add(
        "TrajoptError::Evaluation",
        TrajoptError::Evaluation {
            context: "exact distance of `book`-`shelf`".into(),
            message: GeometryError::ExactDistance(
                "parry could not build the convex polyhedron".into(),
            )
            .to_string(),
        },
    );
    let o = SolveOptions {
        elastic: Some(-1.0),
        ..SolveOptions::default()
    };
    ex.add(
        "TrajoptError::InvalidOption",
        err(solve(&free, &o, &mut |_| {})),
    );
}

fn viz_examples(ex: &mut Examples) {
    ex.add(
        "VizError::Io",
        err(mott::viz::read_report(Path::new(
            "/nonexistent/result.json",
        ))),
    );
    ex.add(
        "VizError::Json",
        err(mott::viz::parse_report(
            "{\"scene\": \"x\",\n \"method\": 3}",
            "result.json",
        )),
    );
    let mut r = mott::viz::example_report();
    r.bodies[0].faces[0][0] = 9;
    ex.add(
        "VizError::InvalidReport",
        err(mott::viz::filmstrip_png(&r, &RenderOptions::default())),
    );
    let mut r = mott::viz::example_report();
    r.rho = 0;
    let smoothed = RenderOptions {
        smoothed: true,
        ..RenderOptions::default()
    };
    ex.add(
        "VizError::Smoothing",
        err(mott::viz::filmstrip_png(&r, &smoothed)),
    );
    ex.add(
        "VizError::Render",
        VizError::Render {
            artifact: "filmstrip.png",
            message: "Invalid PNG dimensions".into(),
        },
    );
}

fn cli_examples(ex: &mut Examples) {
    let wall = write("wall.json", WALL);
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_mott"))
            .args(args)
            .output()
            .unwrap();
        let line = String::from_utf8_lossy(&o.stderr)
            .lines()
            .find(|l| l.starts_with("mott: error") || l.starts_with("error:"))
            .unwrap_or_default()
            .to_owned();
        format!("exit {}: {line}", o.status.code().unwrap_or(-1))
    };
    ex.add(
        "exit 1 (error)",
        run(&["solve", "freebody", "--knots", "2"]),
    );
    ex.add(
        "exit 1 (not solved)",
        run(&["solve", wall.to_str().unwrap(), "--quiet", "--elastic", "0"]),
    );
    ex.add(
        "exit 2 (usage)",
        run(&["solve", "freebody", "--method", "teleport"]),
    );
}

fn all_examples() -> Examples {
    let mut ex = Examples::default();
    program_examples(&mut ex);
    geometry_examples(&mut ex);
    kinematics_examples(&mut ex);
    scene_examples(&mut ex);
    trajopt_examples(&mut ex);
    viz_examples(&mut ex);
    cli_examples(&mut ex);
    ex
}

#[test]
fn every_documented_error_is_produced_and_its_message_is_in_the_page() {
    let ex = all_examples();
    if std::env::var_os("MOTT_WRITE_ERRORS").is_some() {
        for (v, m) in &ex.0 {
            println!("=== {v}\n{m}");
        }
        return;
    }
    let page =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/errors.md"))
            .expect("docs/errors.md");
    let mut missing = Vec::new();
    for (variant, msg) in &ex.0 {
        if variant.contains("::") && !page.contains(&format!("### `{variant}`")) {
            missing.push(format!("no heading for `{variant}`"));
        }
        if !page.contains(msg.as_str()) {
            missing.push(format!("{variant}: the page lacks the message\n    {msg}"));
        }
    }
    assert!(
        missing.is_empty(),
        "docs/errors.md is out of date:\n{}",
        missing.join("\n")
    );
}
