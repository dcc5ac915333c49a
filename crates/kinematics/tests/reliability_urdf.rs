//! Reliability of the URDF loader (issue 7): the error paths that
//! `tests/loading.rs` does not reach (unknown joint types, a missing
//! parent, empty and broken mesh files, meshes that load but have no 3-d
//! hull, a very deep chain), and a seeded fuzz of the loader: random
//! URDFs built from a grammar of valid and broken elements, and random
//! byte edits of the dual-arm model. No input may panic or hang; every
//! error names the source, and what is accepted can be used (forward
//! kinematics, Jacobians, the links' polytopes).

use mott_kinematics::{KinematicsError, Model, UrdfLoader, Workspace};
use nalgebra::Matrix6xX;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n{body}\n</robot>\n")
}

fn loader() -> UrdfLoader {
    UrdfLoader::new().use_env(false)
}

fn load(text: &str) -> Result<Model, KinematicsError> {
    loader().load_str(text, None)
}

fn msg(r: Result<Model, KinematicsError>) -> String {
    match r {
        Ok(m) => panic!("loaded a model with {} links", m.num_links()),
        Err(e) => e.to_string(),
    }
}

const TWO: &str = r#"<link name="base"/><link name="tip"/>"#;

/// A fresh directory of mesh files, good and bad.
fn mesh_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mott-rel-urdf-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let files: Vec<(&str, Vec<u8>)> = vec![
        (
            "tet.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n".to_vec(),
        ),
        ("empty.stl", vec![]),
        ("empty.obj", vec![]),
        ("comments.obj", b"# no vertices\n".to_vec()),
        ("zero_triangles.stl", {
            let mut v = vec![0u8; 80];
            v.extend_from_slice(&0u32.to_le_bytes());
            v
        }),
        ("truncated.stl", {
            let mut v = vec![0u8; 80];
            v.extend_from_slice(&5u32.to_le_bytes());
            v.extend_from_slice(&[1u8; 30]);
            v
        }),
        (
            "garbage.stl",
            b"solid x\nfacet normal 0 0 0\n outer loop\n vertex a b c\n".to_vec(),
        ),
        ("binary.obj", vec![0xff, 0xfe, 0x00, 0x01, 0x80]),
        (
            "nan.obj",
            b"v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n".to_vec(),
        ),
        (
            "plane.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n".to_vec(),
        ),
        (
            "line.obj",
            b"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n".to_vec(),
        ),
        ("mesh.dae", b"<COLLADA/>".to_vec()),
        ("noext", b"v 0 0 0\n".to_vec()),
    ];
    for (f, bytes) in files {
        std::fs::write(dir.join(f), bytes).unwrap();
    }
    dir
}

fn mesh_link(file: &str, scale: &str) -> String {
    robot(&format!(
        r#"<link name="base"><collision><geometry><mesh filename="{file}" scale="{scale}"/></geometry></collision></link>"#
    ))
}

#[test]
fn joint_types_that_are_not_modelled_or_not_urdf() {
    let text = robot(&format!(
        r#"{TWO}<joint name="ball" type="spherical"><parent link="base"/><child link="tip"/></joint>"#
    ));
    let e = load(&text).unwrap_err();
    assert!(matches!(e, KinematicsError::UnsupportedJoint { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "<string>: joint `ball` has type `spherical`, which is not supported (supported: revolute, continuous, prismatic, fixed; model a free body with ModelBuilder::add_free_body)"
    );
    // Not a URDF joint type at all, an empty one, none: urdf-rs refuses
    // the document and says which types exist.
    for (attr, needle) in [
        (
            r#"type="bogus""#,
            "unknown variant `bogus`, expected one of `revolute`",
        ),
        (r#"type="""#, "unknown variant ``"),
        ("", "missing field `type`"),
    ] {
        let text = robot(&format!(
            r#"{TWO}<joint name="j" {attr}><parent link="base"/><child link="tip"/></joint>"#
        ));
        let m = msg(load(&text));
        assert!(m.starts_with("malformed URDF <string>: "), "{m}");
        assert!(m.contains(needle), "`{needle}` not in `{m}`");
    }
}

#[test]
fn links_missing_or_absent() {
    let m = msg(load(&robot(
        r#"<link name="tip"/><joint name="j" type="fixed"><parent link="ghost"/><child link="tip"/></joint>"#,
    )));
    assert_eq!(
        m,
        "<string>: joint `j` names parent link `ghost`, which does not exist"
    );
    // No link at all, an empty text, text that is not XML.
    assert!(msg(load(&robot(""))).contains("expected one root link, found 0"));
    assert!(msg(load("")).starts_with("malformed URDF <string>"));
    assert!(msg(load("not xml at all")).starts_with("malformed URDF <string>"));
}

#[test]
fn empty_and_broken_mesh_files_name_the_file_and_the_link() {
    let dir = mesh_dir("broken");
    for (file, needle) in [
        ("empty.stl", "STL: failed to fill whole buffer"),
        ("truncated.stl", "STL: failed to fill whole buffer"),
        ("garbage.stl", "STL: invalid float literal"),
        ("zero_triangles.stl", "0 distinct vertices, a solid needs 4"),
        ("empty.obj", "0 distinct vertices, a solid needs 4"),
        ("comments.obj", "0 distinct vertices, a solid needs 4"),
        ("binary.obj", "OBJ: read error"),
        ("nan.obj", "a vertex is not finite"),
        (
            "mesh.dae",
            "unsupported mesh format `dae` (supported: stl, obj)",
        ),
        ("noext", "unsupported mesh format `` (supported: stl, obj)"),
    ] {
        let e = loader()
            .load_str(&mesh_link(file, "1 1 1"), Some(&dir))
            .unwrap_err();
        assert!(matches!(e, KinematicsError::BadMesh { .. }), "{file}: {e}");
        let m = e.to_string();
        assert!(
            m.starts_with("<string>: link `base`: mesh ") && m.contains(file) && m.contains(needle),
            "{file}: `{needle}` not in `{m}`"
        );
    }
    // A mesh that is not there, and a directory where a file should be.
    for file in ["nowhere.stl", "."] {
        let e = loader()
            .load_str(&mesh_link(file, "1 1 1"), Some(&dir))
            .unwrap_err();
        assert!(matches!(e, KinematicsError::MissingMesh { .. }), "{e}");
        assert!(e.to_string().contains("MOTT_PACKAGE_PATH"), "{e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn meshes_without_a_solid_hull_fail_when_the_polytope_is_made() {
    let dir = mesh_dir("hull");
    for (file, scale, needle) in [
        (
            "plane.obj",
            "1 1 1",
            "polytope is flat: its vertices span only 2 dimension(s)",
        ),
        (
            "line.obj",
            "1 1 1",
            "polytope is flat: its vertices span only 1 dimension(s)",
        ),
        (
            "tet.obj",
            "0 1 1",
            "polytope is flat: its vertices span only 2 dimension(s)",
        ),
        (
            "tet.obj",
            "nan 1 1",
            "non-finite input: point 0 coordinate 0 is NaN",
        ),
    ] {
        // The vertices are read (the loader does not hull them) ...
        let m = loader()
            .load_str(&mesh_link(file, scale), Some(&dir))
            .unwrap_or_else(|e| panic!("{file} {scale}: {e}"));
        // ... and the polytope of the link is an error naming it.
        let e = m.link_polytopes(0).unwrap_err();
        assert!(matches!(e, KinematicsError::Polytope { .. }), "{e}");
        let s = e.to_string();
        assert!(
            s.starts_with("<string>: link `base`: cannot make a polytope: ") && s.contains(needle),
            "{file} {scale}: `{needle}` not in `{s}`"
        );
    }
    // A mirrored mesh is fine.
    let m = loader()
        .load_str(&mesh_link("tet.obj", "-1 1 1"), Some(&dir))
        .unwrap();
    assert_eq!(m.link_polytopes(0).unwrap()[0].num_facets(), 4);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn non_finite_numbers_in_joints_and_shapes() {
    for (body, needle) in [
        (
            format!(
                r#"{TWO}<joint name="j" type="revolute"><parent link="base"/><child link="tip"/><origin xyz="nan 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#
            ),
            "joint `j`: the origin is not finite",
        ),
        (
            format!(
                r#"{TWO}<joint name="j" type="revolute"><parent link="base"/><child link="tip"/><limit lower="nan" upper="1" effort="1" velocity="1"/></joint>"#
            ),
            "joint `j`: the lower limit NaN is above the upper limit 1",
        ),
        (
            r#"<link name="a"/><link name="b"/><link name="c"/><joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint><joint name="j2" type="continuous"><parent link="b"/><child link="c"/><mimic joint="j1" multiplier="nan"/></joint>"#.to_owned(),
            "joint `j2`: the mimic multiplier and offset must be finite",
        ),
        (
            r#"<link name="base"><collision><geometry><sphere radius="nan"/></geometry></collision></link>"#.to_owned(),
            "link `base`: sphere radius NaN must be positive",
        ),
        (
            r#"<link name="base"><collision><geometry><box size="inf 1 1"/></geometry></collision></link>"#.to_owned(),
            "link `base`: box size [inf, 1.0, 1.0] must be positive",
        ),
        (
            r#"<link name="base"><collision><geometry><cylinder radius="0" length="1"/></geometry></collision></link>"#.to_owned(),
            "link `base`: cylinder radius 0 and length 1 must be positive",
        ),
    ] {
        let m = msg(load(&robot(&body)));
        assert!(m.starts_with("<string>: "), "{m}");
        assert!(m.contains(needle), "`{needle}` not in `{m}`");
    }
}

/// True if some collision element has a non-finite origin (the loader
/// refuses those: [`non_finite_collision_origins_are_errors`]).
fn has_non_finite_collision_origin(m: &Model) -> bool {
    m.links().iter().flat_map(|l| &l.collisions).any(|c| {
        !(c.origin.rotation.iter().all(|v| v.is_finite())
            && c.origin.translation.iter().all(|v| v.is_finite()))
    })
}

/// A NaN or an infinity in a collision element's `<origin>` is a
/// `BadShape` error naming the link. (It used to be accepted, and then
/// `Model::link_polytopes` never returned: nalgebra's
/// `Rotation3::from_matrix` iterates without limit on a NaN matrix. The
/// test still gives up after 10 s rather than hang.)
#[test]
fn non_finite_collision_origins_are_errors() {
    for origin in [r#"rpy="0 inf 0""#, r#"xyz="0 nan 0""#] {
        let text = robot(&format!(
            r#"<link name="base"><collision><origin {origin}/><geometry><box size="1 1 1"/></geometry></collision></link>"#
        ));
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let r = load(&text).map(|m| m.link_polytopes(0).map(|p| p.len()));
            let _ = tx.send(r.map_err(|e| e.to_string()));
        });
        match rx.recv_timeout(Duration::from_secs(10)) {
            Err(_) => panic!("{origin}: link_polytopes did not return in 10 s"),
            Ok(Ok(r)) => panic!("{origin}: accepted: {r:?}"),
            Ok(Err(m)) => assert!(
                m.contains("link `base`") || m.contains("base"),
                "{origin}: the error does not name the link: {m}"
            ),
        }
    }
}

#[test]
fn a_chain_of_five_thousand_links_loads_and_moves() {
    let n = 5000;
    let mut s = String::from(
        r#"<link name="l0"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>"#,
    );
    for k in 1..n {
        s += &format!(
            r#"<link name="l{k}"/><joint name="j{k}" type="continuous"><parent link="l{}"/><child link="l{k}"/><origin xyz="0 0 0.01"/></joint>"#,
            k - 1
        );
    }
    let t = Instant::now();
    let m = load(&robot(&s)).unwrap();
    assert_eq!(m.num_variables(), n - 1);
    let q = vec![0.001; n - 1];
    let poses = m.forward_kinematics(&q).unwrap();
    assert_eq!(poses.len(), n);
    let mut ws = Workspace::new(&m);
    m.update(&mut ws, &q).unwrap();
    let mut jac = Matrix6xX::zeros(m.num_variables());
    m.frame_jacobian(&ws, n - 1, &mut jac).unwrap();
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
}

// ---------------------------------------------------------------------------
// Fuzz: no input panics or hangs.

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
    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

const NAMES: [&str; 7] = ["base", "a", "b", "c", "d", "e", "ghost"];
const NUMBERS: [&str; 12] = [
    "0", "1", "-1", "0.5", "-0.25", "1e300", "-1e300", "nan", "inf", "-inf", "1e-300", "x",
];

/// Draws the parts of a random URDF; `wild` is the chance that a number,
/// a name or a type is a bad one.
struct Gen<'a> {
    rng: &'a mut Mix,
    wild: f64,
}

impl Gen<'_> {
    fn bad(&mut self) -> bool {
        self.rng.unit() < self.wild
    }
    fn number(&mut self, lo: f64, hi: f64) -> String {
        if self.bad() {
            self.rng.pick(&NUMBERS).to_owned()
        } else {
            format!("{:.3}", lo + self.rng.unit() * (hi - lo))
        }
    }
    fn triple(&mut self, lo: f64, hi: f64) -> String {
        format!(
            "{} {} {}",
            self.number(lo, hi),
            self.number(lo, hi),
            self.number(lo, hi)
        )
    }
    fn geometry(&mut self) -> String {
        let bad = self.bad();
        match self.rng.below(if bad { 7 } else { 5 }) {
            0 => format!(r#"<box size="{}"/>"#, self.triple(0.05, 0.5)),
            1 => format!(r#"<sphere radius="{}"/>"#, self.number(0.05, 0.3)),
            2 => format!(
                r#"<cylinder radius="{}" length="{}"/>"#,
                self.number(0.05, 0.3),
                self.number(0.05, 0.5)
            ),
            3 => format!(
                r#"<capsule radius="{}" length="{}"/>"#,
                self.number(0.05, 0.3),
                self.number(0.05, 0.5)
            ),
            4 => {
                let file = if bad {
                    self.rng.pick(&[
                        "plane.obj",
                        "empty.stl",
                        "garbage.stl",
                        "nan.obj",
                        "missing.stl",
                        "package://p/tet.obj",
                        "file:///nonexistent.obj",
                        "mesh.dae",
                    ])
                } else {
                    "tet.obj"
                };
                format!(
                    r#"<mesh filename="{file}" scale="{}"/>"#,
                    self.triple(0.5, 2.0)
                )
            }
            5 => "<box/>".to_owned(),
            _ => format!(
                r#"<box size="{} {}"/>"#,
                self.number(0.1, 1.0),
                self.number(0.1, 1.0)
            ),
        }
    }
    fn origin(&mut self) -> String {
        if self.rng.below(2) == 0 {
            String::new()
        } else {
            format!(
                r#"<origin xyz="{}" rpy="{}"/>"#,
                self.triple(-0.5, 0.5),
                self.triple(-3.0, 3.0)
            )
        }
    }
    fn link(&mut self, name: &str) -> String {
        if self.rng.below(3) == 0 {
            return format!(r#"<link name="{name}"/>"#);
        }
        let mut s = format!(r#"<link name="{name}">"#);
        for _ in 0..1 + self.rng.below(2) {
            s += &format!(
                "<collision>{}<geometry>{}</geometry></collision>",
                self.origin(),
                self.geometry()
            );
        }
        s + "</link>"
    }
    fn name(&mut self, good: &str) -> String {
        if self.bad() {
            self.rng.pick(&NAMES).to_owned()
        } else {
            good.to_owned()
        }
    }
    fn joint(&mut self, name: &str, parent: &str, child: &str, joints: &[String]) -> String {
        let kind = if self.bad() {
            self.rng
                .pick(&["floating", "planar", "spherical", "hinge", ""])
        } else {
            self.rng
                .pick(&["revolute", "continuous", "prismatic", "fixed"])
        };
        let (parent, child) = (self.name(parent), self.name(child));
        let mut j = format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{}"#,
            self.origin()
        );
        if self.rng.below(2) == 0 {
            j += &format!(r#"<axis xyz="{}"/>"#, self.triple(-1.0, 1.0));
        }
        if kind == "revolute" || kind == "prismatic" || self.bad() {
            j += &format!(
                r#"<limit lower="{}" upper="{}" effort="1" velocity="{}"/>"#,
                self.number(-2.0, -0.1),
                self.number(0.1, 2.0),
                self.number(0.5, 2.0)
            );
        }
        if !joints.is_empty() && self.rng.below(6) == 0 {
            let master = joints[self.rng.below(joints.len())].clone();
            let master = if self.bad() {
                "nobody".to_owned()
            } else {
                master
            };
            j += &format!(
                r#"<mimic joint="{master}" multiplier="{}" offset="{}"/>"#,
                self.number(-2.0, 2.0),
                self.number(-0.5, 0.5)
            );
        }
        j + "</joint>"
    }
}

/// A random URDF: a tree of up to 6 links (link `k` hangs from a random
/// earlier one), with wild numbers, names and types in some cases, and
/// sometimes broken XML.
fn random_urdf(rng: &mut Mix) -> String {
    let wild = [0.0, 0.0, 0.02, 0.1, 0.3][rng.below(5)];
    let mut g = Gen { rng, wild };
    let n = 1 + g.rng.below(6);
    let mut s = String::new();
    for name in &NAMES[..n] {
        s += &g.link(name);
    }
    if g.bad() {
        let dup = NAMES[g.rng.below(n)];
        s += &g.link(dup); // a duplicate link
    }
    let mut joints: Vec<String> = Vec::new();
    for k in 1..n {
        let name = if g.bad() && !joints.is_empty() {
            joints[0].clone() // a duplicate joint name
        } else {
            format!("j{k}")
        };
        let parent = NAMES[g.rng.below(k)];
        let j = g.joint(&name, parent, NAMES[k], &joints);
        s += &j;
        joints.push(name);
    }
    if g.bad() {
        // A joint back up the tree: a cycle, or a second parent.
        let child = NAMES[g.rng.below(n)];
        let j = g.joint("back", NAMES[n - 1], child, &joints);
        s += &j;
    }
    let mut text = robot(&s);
    if g.bad() {
        let i = g.rng.below(text.len());
        let cut = text
            .char_indices()
            .map(|(k, _)| k)
            .take_while(|&k| k <= i)
            .last()
            .unwrap_or(0);
        if g.rng.below(2) == 0 {
            text.truncate(cut);
        } else {
            text.insert(cut, ['<', '>', '"', '&', '/'][g.rng.below(5)]);
        }
    }
    text
}

/// Uses an accepted model: polytopes, forward kinematics and Jacobians at
/// a random and at a wrong-length configuration.
fn exercise(m: &Model, rng: &mut Mix) {
    assert!(
        !has_non_finite_collision_origin(m),
        "a model with a non-finite collision origin was accepted"
    );
    for l in 0..m.num_links() {
        let _ = m.link_polytopes(l);
    }
    let n = m.num_variables();
    let q: Vec<f64> = (0..n).map(|_| rng.unit() * 6.0 - 3.0).collect();
    let _ = m
        .forward_kinematics(&q)
        .map(|poses| assert_eq!(poses.len(), m.num_links()));
    assert!(m.forward_kinematics(&vec![0.0; n + 1]).is_err());
    let mut ws = Workspace::new(m);
    if m.update(&mut ws, &q).is_ok() {
        let mut jac = Matrix6xX::zeros(n);
        for l in 0..m.num_links() {
            let _ = m.frame_jacobian(&ws, l, &mut jac);
        }
        assert!(m.frame_jacobian(&ws, m.num_links(), &mut jac).is_err());
    }
}

fn no_panic(label: &str, text: &str, base: Option<&Path>, rng: &mut Mix) -> bool {
    let t = Instant::now();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        loader().package_path("/nonexistent").load_str(text, base)
    }));
    let Ok(r) = r else {
        panic!("{label} panicked on:\n{text}")
    };
    let ok = match r {
        Ok(m) => {
            let used = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| exercise(&m, rng)));
            assert!(
                used.is_ok(),
                "{label}: using the model panicked on:\n{text}"
            );
            true
        }
        Err(e) => {
            let s = e.to_string();
            assert!(
                s.starts_with("<string>") || s.starts_with("malformed URDF <string>"),
                "{label}: the error does not name its source: {s}"
            );
            false
        }
    };
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "{label} took {:?}:\n{text}",
        t.elapsed()
    );
    ok
}

#[test]
fn random_urdfs_never_panic() {
    let dir = mesh_dir("fuzz");
    let mut rng = Mix(0x00C0_FFEE_0007);
    let (mut loaded, mut refused) = (0, 0);
    for case in 0..10000 {
        let text = random_urdf(&mut rng);
        if no_panic(&format!("random case {case}"), &text, Some(&dir), &mut rng) {
            loaded += 1;
        } else {
            refused += 1;
        }
    }
    eprintln!("{loaded} loaded, {refused} refused");
    assert!(
        loaded > 50 && refused > 500,
        "{loaded} loaded, {refused} refused"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// One random edit of a text: a number replaced, a byte changed, a span
/// deleted or repeated, the text cut short.
fn mutate(text: &str, rng: &mut Mix) -> String {
    let bytes = text.as_bytes();
    let mut b = bytes.to_vec();
    match rng.below(5) {
        0 | 1 => {
            let digits: Vec<usize> = (0..bytes.len())
                .filter(|&i| bytes[i].is_ascii_digit())
                .collect();
            if digits.is_empty() {
                return text.to_owned();
            }
            let i = digits[rng.below(digits.len())];
            let mut e = i;
            while e < bytes.len() && (bytes[e].is_ascii_digit() || bytes[e] == b'.') {
                e += 1;
            }
            let bytes_new = rng.pick(&NUMBERS).bytes();
            b.splice(i..e, bytes_new);
        }
        2 => {
            let i = rng.below(b.len());
            b[i] = b"<>/\"= a0-\n&"[rng.below(11)];
        }
        3 => {
            let i = rng.below(b.len());
            let j = (i + rng.below(200)).min(b.len());
            if rng.below(2) == 0 {
                let span = b[i..j].to_vec();
                b.splice(i..i, span);
            } else {
                b.drain(i..j);
            }
        }
        _ => b.truncate(rng.below(b.len())),
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[test]
fn mutated_dual_arm_models_never_panic() {
    let urdf = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/dual_panda.urdf"
    ))
    .unwrap();
    let mut rng = Mix(0x0D0A_12A3);
    let (mut loaded, mut refused) = (0, 0);
    for case in 0..1500 {
        let mut t = mutate(&urdf, &mut rng);
        if rng.below(3) == 0 {
            t = mutate(&t, &mut rng);
        }
        if no_panic(&format!("dual_panda case {case}"), &t, None, &mut rng) {
            loaded += 1;
        } else {
            refused += 1;
        }
    }
    eprintln!("{loaded} loaded, {refused} refused");
    assert!(
        loaded > 20 && refused > 20,
        "{loaded} loaded, {refused} refused"
    );
}
