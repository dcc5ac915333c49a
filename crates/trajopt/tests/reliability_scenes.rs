//! Reliability of the scene loader and of solves of arbitrary scenes
//! (issue 7). `tests/scenes.rs` tests every error path of the loader on
//! hand-made variants and fuzzes it with byte edits of the shipped files;
//! this file adds:
//!
//! - robots whose URDF or meshes are bad, seen through a scene file;
//! - a structure-aware fuzz: random [`SceneFile`]s (any number of bodies,
//!   shapes good and bad, names that exist or not, odd knots, rho and
//!   limits, a robot), built directly and through their JSON text, which
//!   must agree; nothing panics or hangs, every error starts with the
//!   scene's origin, every accepted scene has free endpoints;
//! - short solves (a few iterations) of accepted random scenes, which
//!   must come back with a report or an error, never a panic.

use mott_trajopt::scene::{
    BodyKindSpec, BodySpec, CollisionLinks, Groups, HalfspacesSpec, JointValues, LimitsSpec,
    RobotSpec, Scene, SceneError, SceneFile, SceneLoader, ShapeSpec, SmoothingSpec,
};
use mott_trajopt::{SolveOptions, solve};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes")
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mott-rel-scenes-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene with one robot from `urdf` (a path) and nothing else.
fn robot_scene(urdf: &Path, links: &str) -> String {
    format!(
        r#"{{"format": 1, "name": "r", "knots": 10, "rho": 3, "limits": {{"dang": 0.5}},
            "robots": [{{"name": "arm", "urdf": "{}", "collision_links": {links},
                        "start": [0.0, 0.0], "goal": [1.0, 0.5]}}],
            "pairs": [["l1", "l2"]]}}"#,
        urdf.display()
    )
}

/// Two links on revolute joints, each with the given collision geometry.
fn two_link_urdf(geometry_1: &str, geometry_2: &str) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="two">
        <link name="base"/>
        <link name="l1"><collision><geometry>{geometry_1}</geometry></collision></link>
        <link name="l2"><collision><origin xyz="1 0 0"/><geometry>{geometry_2}</geometry></collision></link>
        <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
          <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
          <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#
    )
}

#[test]
fn robots_with_bad_meshes_are_scene_errors_naming_robot_link_and_file() {
    let dir = temp_dir("meshes");
    std::fs::write(
        dir.join("plane.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("empty.stl"), "").unwrap();
    let good = r#"<box size="0.2 0.2 0.2"/>"#;
    for (geometry, needles) in [
        (
            r#"<mesh filename="plane.obj"/>"#,
            &[
                "robots[0]: robot `arm`, collision geometry",
                "link `l2`: cannot make a polytope",
                "flat",
            ][..],
        ),
        (
            r#"<mesh filename="empty.stl"/>"#,
            &["robots[0]", "link `l2`: mesh", "empty.stl", "STL"][..],
        ),
        (
            r#"<mesh filename="gone.stl"/>"#,
            &["robots[0]", "link `l2`: mesh `gone.stl` not found"][..],
        ),
    ] {
        let urdf = dir.join("two.urdf");
        std::fs::write(&urdf, two_link_urdf(good, geometry)).unwrap();
        let err = SceneLoader::new()
            .load_str(&robot_scene(&urdf, "\"all\""), "<test>", None)
            .unwrap_err();
        assert!(matches!(err, SceneError::Kinematics { .. }), "{err}");
        let msg = err.to_string();
        assert!(msg.starts_with("<test>: "), "{msg}");
        for n in needles {
            assert!(msg.contains(n), "`{n}` not in `{msg}`");
        }
    }
    // A malformed URDF and an unsupported joint, through the scene.
    let urdf = dir.join("two.urdf");
    std::fs::write(
        &urdf,
        two_link_urdf(good, good).replace("type=\"revolute\"", "type=\"planar\""),
    )
    .unwrap();
    let err = SceneLoader::new()
        .load_str(&robot_scene(&urdf, "\"all\""), "<test>", None)
        .unwrap_err();
    assert!(
        err.to_string().contains("joint `j1` has type `planar`"),
        "{err}"
    );
    std::fs::write(&urdf, "<robot name=\"x\"><link name=\"a\"></robot>").unwrap();
    let err = SceneLoader::new()
        .load_str(&robot_scene(&urdf, "\"all\""), "<test>", None)
        .unwrap_err();
    assert!(err.to_string().contains("malformed URDF"), "{err}");
    // The good robot loads.
    std::fs::write(&urdf, two_link_urdf(good, good)).unwrap();
    let s = SceneLoader::new()
        .load_str(&robot_scene(&urdf, "[\"l1\", \"l2\"]"), "<test>", None)
        .unwrap();
    assert_eq!(s.pair_names(), ["l1-l2"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scene_copies_are_checked_again() {
    let text = std::fs::read_to_string(data_dir().join("slider.json")).unwrap();
    let s = SceneLoader::new()
        .load_str(&text, "<test>", Some(&data_dir()))
        .unwrap();
    for (k, ok) in [
        (0, false),
        (2, false),
        (3, false),
        (100_001, false),
        (10, true),
    ] {
        let r = s.clone().with_knots(k);
        assert_eq!(r.is_ok(), ok, "knots {k}: {:?}", r.err());
    }
    for (rho, ok) in [(0, false), (1001, false), (1, true), (1000, true)] {
        assert_eq!(s.clone().with_rho(rho).is_ok(), ok, "rho {rho}");
    }
    let mut goal = s.goal.clone();
    goal[0] = f64::NAN;
    let e = s.clone().with_endpoints(s.start.clone(), goal).unwrap_err();
    assert!(matches!(e, SceneError::NonFinite { .. }), "{e}");
    assert!(e.to_string().starts_with("<test>: goal.s_slide"), "{e}");
    let mut goal = s.goal.clone();
    goal[0] = 5.0; // beyond the rail's limit 1.0
    let e = s.clone().with_endpoints(s.start.clone(), goal).unwrap_err();
    assert!(matches!(e, SceneError::OutsideLimits { .. }), "{e}");
}

/// Vertex enumeration of a half-space shape is quartic in the number of
/// rows: 120 rows take well under a second, so a scene file of that size
/// is fine (see the report of issue 7 for larger ones).
#[test]
fn a_halfspace_shape_with_120_rows_loads_quickly() {
    let m = 120;
    let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let rows: Vec<[f64; 3]> = (0..m)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
            let r = (1.0 - z * z).sqrt();
            [r * (g * k as f64).cos(), r * (g * k as f64).sin(), z]
        })
        .collect();
    let file = SceneFile {
        bodies: vec![
            free(
                "a",
                ShapeSpec::Box([0.1; 3]),
                [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ),
            BodySpec {
                name: "ball".into(),
                kind: BodyKindSpec::Static,
                shape: ShapeSpec::Halfspaces(HalfspacesSpec {
                    a: rows,
                    b: vec![0.2; m],
                }),
                pose: Some([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
                start: None,
                goal: None,
            },
        ],
        pairs: vec![["a".into(), "ball".into()]],
        ..base_file()
    };
    let t = Instant::now();
    let s = SceneLoader::new().build(&file, "<test>", None).unwrap();
    assert_eq!(s.bodies[1].polytope.num_facets(), m);
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
}

// ---------------------------------------------------------------------------
// Structure-aware fuzz.

/// SplitMix64, so that a failing case repeats from its seed.
struct Mix(u64);

impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + self.unit() * (hi - lo)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

fn base_file() -> SceneFile {
    SceneFile {
        format: 1,
        kind: None,
        name: "fuzz".into(),
        description: String::new(),
        knots: 12,
        rho: 3,
        smoothing: None,
        limits: LimitsSpec {
            dlin: Some(0.3),
            dang: Some(0.5),
        },
        active_distance: None,
        bodies: Vec::new(),
        robots: Vec::new(),
        groups: Groups::default(),
        pairs: Vec::new(),
    }
}

fn free(name: &str, shape: ShapeSpec, start: [f64; 6], goal: [f64; 6]) -> BodySpec {
    BodySpec {
        name: name.into(),
        kind: BodyKindSpec::Free,
        shape,
        pose: None,
        start: Some(start),
        goal: Some(goal),
    }
}

const NAMES: [&str; 8] = ["a", "b", "c", "d", "wall", "world", "", "ghost"];

/// Draws a random scene file; `wild` is the chance of each bad choice.
struct Gen<'a> {
    rng: &'a mut Mix,
    wild: f64,
}

impl Gen<'_> {
    fn bad(&mut self) -> bool {
        self.rng.chance(self.wild)
    }
    /// A number in `[lo, hi]`, or (when bad) an extreme or non-finite one.
    fn num(&mut self, lo: f64, hi: f64) -> f64 {
        if self.bad() {
            [
                0.0,
                -0.0,
                -1.0,
                1e-300,
                1e300,
                -1e300,
                1e9,
                f64::NAN,
                f64::INFINITY,
            ][self.rng.below(9)]
        } else {
            self.rng.range(lo, hi)
        }
    }
    fn shape(&mut self) -> ShapeSpec {
        let kinds = if self.bad() { 4 } else { 3 };
        match self.rng.below(kinds) {
            0 | 1 => ShapeSpec::Box([
                self.num(0.03, 0.2),
                self.num(0.03, 0.2),
                self.num(0.03, 0.2),
            ]),
            2 => {
                let n = if self.bad() {
                    self.rng.below(5)
                } else {
                    4 + self.rng.below(6)
                };
                let flat = self.bad();
                ShapeSpec::Hull(
                    (0..n)
                        .map(|_| {
                            let z = if flat { 0.0 } else { self.num(-0.15, 0.15) };
                            [self.num(-0.15, 0.15), self.num(-0.15, 0.15), z]
                        })
                        .collect(),
                )
            }
            _ => {
                let m = self.rng.below(9);
                let mut a: Vec<[f64; 3]> = (0..m)
                    .map(|_| {
                        [
                            self.num(-1.0, 1.0),
                            self.num(-1.0, 1.0),
                            self.num(-1.0, 1.0),
                        ]
                    })
                    .collect();
                if self.rng.chance(0.5) {
                    // Often a bounded set: add the box rows.
                    a.extend([
                        [1.0, 0.0, 0.0],
                        [-1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0],
                        [0.0, -1.0, 0.0],
                        [0.0, 0.0, 1.0],
                        [0.0, 0.0, -1.0],
                    ]);
                }
                let rows = a.len() + usize::from(self.rng.chance(0.1));
                let b = (0..rows).map(|_| self.num(0.05, 0.2)).collect();
                ShapeSpec::Halfspaces(HalfspacesSpec { a, b })
            }
        }
    }
    /// A configuration near `x` along the x axis.
    fn config(&mut self, x: f64) -> [f64; 6] {
        [
            x + self.num(-0.05, 0.05),
            self.num(-0.3, 0.3),
            self.num(-0.3, 0.3),
            self.num(-1.0, 1.0),
            self.num(-1.0, 1.0),
            self.num(-1.0, 1.0),
        ]
    }
    fn name(&mut self, k: usize) -> String {
        if self.bad() {
            NAMES[self.rng.below(NAMES.len())].to_owned()
        } else {
            NAMES[k % 5].to_owned()
        }
    }
    fn body(&mut self, k: usize) -> BodySpec {
        // Bodies sit 1 m apart along x, so that most endpoints are free;
        // free bodies move 0.6 m along y.
        let x = k as f64;
        let stat = self.rng.chance(0.4);
        let mut b = BodySpec {
            name: self.name(k),
            kind: if stat {
                BodyKindSpec::Static
            } else {
                BodyKindSpec::Free
            },
            shape: self.shape(),
            pose: None,
            start: None,
            goal: None,
        };
        if stat {
            b.pose = Some(self.config(x));
        } else {
            b.start = Some(self.config(x));
            let mut g = self.config(x);
            g[1] += 0.6;
            b.goal = Some(g);
        }
        if self.bad() {
            // A field of the other kind, or a missing one.
            match self.rng.below(3) {
                0 => b.pose = Some(self.config(x)),
                1 => b.start = None,
                _ => b.goal = Some(self.config(x)),
            }
        }
        b
    }
    fn robot(&mut self) -> RobotSpec {
        let values = |g: &mut Gen, v: [f64; 2]| {
            if g.rng.chance(0.5) {
                JointValues::Ordered(if g.bad() { vec![v[0]] } else { v.to_vec() })
            } else {
                let turn = if g.bad() { "elbow" } else { "turn" };
                JointValues::Named(vec![("slide".into(), v[0]), (turn.into(), v[1])])
            }
        };
        let start = [self.num(-0.9, -0.5), self.num(-1.0, 1.0)];
        let goal = [self.num(0.5, 0.9), self.num(-1.0, 1.0)];
        RobotSpec {
            name: "slider".into(),
            urdf: if self.bad() {
                "nowhere.urdf".into()
            } else {
                "slider.urdf".into()
            },
            prefix: if self.rng.chance(0.5) {
                "s_".into()
            } else {
                String::new()
            },
            base: Some([0.0, -2.0, 0.0, 0.0, 0.0, self.num(-1.0, 1.0)]),
            collision_links: if self.bad() {
                CollisionLinks::Only(vec!["tip".into()])
            } else if self.rng.chance(0.5) {
                CollisionLinks::All
            } else {
                CollisionLinks::Only(vec!["paddle".into()])
            },
            start: values(self, start),
            goal: values(self, goal),
        }
    }
    fn file(&mut self) -> SceneFile {
        let mut f = base_file();
        if self.bad() {
            f.format = [0, 2, 1][self.rng.below(3)];
        }
        if self.bad() {
            f.kind = Some(["trajectory", "static", "movie"][self.rng.below(3)].into());
        }
        if self.bad() {
            f.name = ["", " ", "x"][self.rng.below(3)].into();
        }
        f.knots = if self.bad() {
            [0, 1, 2, 3, 4, 100_001][self.rng.below(6)]
        } else {
            4 + self.rng.below(8)
        };
        f.rho = if self.bad() {
            [0, 1, 1000, 1001, u32::MAX][self.rng.below(5)]
        } else {
            1 + self.rng.below(5) as u32
        };
        f.smoothing = [
            None,
            Some(SmoothingSpec::Paper),
            Some(SmoothingSpec::OneSided),
        ][self.rng.below(3)];
        f.limits = LimitsSpec {
            dlin: if self.bad() {
                [None, Some(0.0), Some(-1.0), Some(f64::NAN)][self.rng.below(4)]
            } else {
                Some(self.rng.range(0.2, 0.5))
            },
            dang: if self.bad() {
                [None, Some(0.0), Some(f64::INFINITY)][self.rng.below(3)]
            } else {
                Some(self.rng.range(0.5, 1.0))
            },
        };
        f.active_distance = if self.bad() {
            [Some(0.0), Some(-0.1), Some(f64::NAN)][self.rng.below(3)]
        } else {
            [None, Some(0.05)][self.rng.below(2)]
        };
        let n = self.rng.below(5);
        f.bodies = (0..n).map(|k| self.body(k)).collect();
        if self.rng.chance(0.2) {
            f.robots.push(self.robot());
        }
        let mut names: Vec<String> = f.bodies.iter().map(|b| b.name.clone()).collect();
        if !f.robots.is_empty() {
            let p = f.robots[0].prefix.clone();
            names.extend([format!("{p}carriage"), format!("{p}paddle")]);
        }
        if self.rng.chance(0.3) && !names.is_empty() {
            let members: Vec<String> = (0..1 + self.rng.below(3))
                .map(|_| names[self.rng.below(names.len())].clone())
                .collect();
            f.groups = Groups(vec![("g".into(), members)]);
            names.push("g".into());
        }
        if self.bad() {
            names.push("ghost".into());
        }
        if names.len() >= 2 {
            for _ in 0..1 + self.rng.below(4) {
                let i = self.rng.below(names.len());
                let mut j = self.rng.below(names.len());
                if i == j && !self.bad() {
                    j = (i + 1) % names.len();
                }
                let pair = [names[i].clone(), names[j].clone()];
                let seen = f.pairs.iter().any(|[a, b]| {
                    (a == &pair[0] && b == &pair[1]) || (a == &pair[1] && b == &pair[0])
                });
                if !seen || self.bad() {
                    f.pairs.push(pair);
                }
            }
        }
        f
    }
}

fn has_non_finite(f: &SceneFile) -> bool {
    let six = |v: &Option<[f64; 6]>| v.is_some_and(|v| v.iter().any(|x| !x.is_finite()));
    let shape = |s: &ShapeSpec| match s {
        ShapeSpec::Box(h) => h.iter().any(|x| !x.is_finite()),
        ShapeSpec::Hull(p) => p.iter().flatten().any(|x| !x.is_finite()),
        ShapeSpec::Halfspaces(h) => h.a.iter().flatten().chain(&h.b).any(|x| !x.is_finite()),
    };
    let values = |v: &JointValues| match v {
        JointValues::Ordered(v) => v.iter().any(|x| !x.is_finite()),
        JointValues::Named(v) => v.iter().any(|(_, x)| !x.is_finite()),
    };
    f.limits.dlin.is_some_and(|x| !x.is_finite())
        || f.limits.dang.is_some_and(|x| !x.is_finite())
        || f.active_distance.is_some_and(|x| !x.is_finite())
        || f.bodies
            .iter()
            .any(|b| six(&b.pose) || six(&b.start) || six(&b.goal) || shape(&b.shape))
        || f.robots
            .iter()
            .any(|r| six(&r.base) || values(&r.start) || values(&r.goal))
}

/// What an accepted scene promises.
fn check_scene(s: &Scene, case: usize) {
    assert!(s.knots >= 3 && s.rho >= 1, "case {case}");
    let c = s.exact_clearances(&s.start).unwrap();
    assert!(c.iter().all(|&d| d > 0.0), "case {case}: start {c:?}");
    let c = s.exact_clearances(&s.goal).unwrap();
    assert!(c.iter().all(|&d| d > 0.0), "case {case}: goal {c:?}");
    let line = s.straight_line();
    assert_eq!(line.len(), s.knots);
    for q in &line {
        s.exact_clearances(q).unwrap();
    }
    let needed = s.steps_needed().into_iter().fold(0.0, f64::max);
    assert!(needed <= (s.knots - 1) as f64 * (1.0 + 1e-9), "case {case}");
}

/// A few iterations of a solve: a report or an error, never a panic; the
/// report has one configuration per knot and one clearance per pair.
fn short_solve(s: &Scene, case: usize) -> String {
    let mut options = SolveOptions::default();
    options.interior_point.max_iter = 5;
    options.safe_settings.max_rounds = 2;
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        solve(s, &options, &mut |_| {})
    }));
    match r {
        Err(_) => panic!("case {case}: the solve panicked on {s:?}"),
        Ok(Err(e)) => format!("error: {e}"),
        Ok(Ok(o)) => {
            assert_eq!(o.report.trajectory.len(), s.knots, "case {case}");
            assert_eq!(o.report.pairs.len(), s.pairs.len(), "case {case}");
            assert_eq!(o.verification.clearance.len(), s.pairs.len(), "case {case}");
            assert!(
                o.report.trajectory.iter().flatten().all(|v| v.is_finite()),
                "case {case}"
            );
            assert!(!o.report.status.is_empty());
            if !o.report.success {
                assert!(
                    o.report.failure.is_some(),
                    "case {case}: a failure without a reason"
                );
            }
            o.report.status
        }
    }
}

#[test]
fn random_scene_files_never_panic_and_their_json_agrees() {
    let loader = SceneLoader::new().model_dir(data_dir());
    let mut rng = Mix(0x0005_CE7E_0007);
    let (mut accepted, mut refused, mut solved) = (0, 0, 0);
    let mut statuses: Vec<String> = Vec::new();
    let started = Instant::now();
    for case in 0..6000 {
        let wild = [0.0, 0.0, 0.03, 0.1, 0.3][rng.below(5)];
        let file = Gen {
            rng: &mut rng,
            wild,
        }
        .file();
        let t = Instant::now();
        let direct = std::panic::catch_unwind(|| loader.build(&file, "<fuzz>", None))
            .unwrap_or_else(|_| {
                panic!("case {case}: build panicked on\n{}", file.to_json_pretty())
            });
        // The JSON text says the same (JSON cannot carry NaN or infinity).
        let text = file.to_json_pretty();
        let parsed = std::panic::catch_unwind(|| loader.load_str(&text, "<fuzz>", None))
            .unwrap_or_else(|_| panic!("case {case}: load_str panicked on\n{text}"));
        if !has_non_finite(&file) {
            match (&direct, &parsed) {
                (Ok(_), Ok(_)) => {}
                // Both refuse (with several faults, the first one
                // reported may differ: the parser checks `format` first).
                (Err(_), Err(_)) => {}
                (a, b) => panic!(
                    "case {case}: build {:?} but load_str {:?}\n{text}",
                    a.as_ref().err(),
                    b.as_ref().err()
                ),
            }
        }
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "case {case} took {:?}:\n{text}",
            t.elapsed()
        );
        match direct {
            Ok(s) => {
                accepted += 1;
                check_scene(&s, case);
                if accepted % 4 == 1 {
                    statuses.push(short_solve(&s, case));
                    solved += 1;
                }
            }
            Err(e) => {
                refused += 1;
                assert!(e.to_string().starts_with("<fuzz>"), "case {case}: {e}");
            }
        }
    }
    statuses.sort();
    statuses.dedup();
    eprintln!(
        "{accepted} accepted ({solved} solved briefly), {refused} refused in {:?}; statuses: {statuses:?}",
        started.elapsed()
    );
    assert!(
        accepted > 100 && refused > 300,
        "{accepted} accepted, {refused} refused"
    );
}

/// Found by the fuzz above (case 3702, reduced): a valid scene (a 6-point
/// hull at rho 1, paper smoothing, 1.7 m from a box) whose smoothed set is
/// a sliver (min g = -6e-4 m). Its solve used to end in
/// `TrajoptError::Evaluation` ("initial MOTT query of `d-b`: ... the start
/// point is not strictly inside the body"): the curvature floor was centred
/// at the polytope's interior point and lifted the sliver above zero. With
/// the floor centred at the minimizer of `g`, it solves.
#[test]
fn a_thin_rho_1_hull_solves() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz/rho1_hull_initial_query.json");
    let s = SceneLoader::new().load_file(&path).unwrap();
    let o = solve(&s, &SolveOptions::default(), &mut |_| {}).expect("a report");
    assert!(o.report.success, "{}", o.report.status);
}
