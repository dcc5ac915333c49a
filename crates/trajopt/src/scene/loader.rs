//! [`SceneLoader`]: from a scene file to a checked [`Scene`].

use mott_geometry::{Polytope, Smoothing};
use mott_kinematics::{
    Actuation, Collision, JointSpec, Model, ModelBuilder, Transform, UrdfLoader,
};
use nalgebra::{Point3, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::error::SceneError;
use super::file::{
    BodyKindSpec, BodySpec, CollisionLinks, JointValues, RobotSpec, SceneFile, ShapeSpec,
};
use super::{BodyKind, CoordinateKind, Scene, SceneBody, WORLD};

/// Reads scene files. Where a robot's `urdf` is looked up:
///
/// - a **model name** (no `.urdf` ending, no `/`), e.g. `"dual_panda"`: the
///   models registered with [`SceneLoader::bundled_model`] first, then the
///   file `NAME.urdf` in the scene file's directory, then in each
///   [`SceneLoader::model_dir`] in the order added;
/// - a **path** (ends with `.urdf` or has a `/`): as is if absolute, else
///   relative to the scene file's directory, then to each model directory.
///
/// For [`SceneLoader::load_str`] without a `base_dir`, "the scene file's
/// directory" is the working directory. Meshes inside a URDF are found as
/// [`mott_kinematics::UrdfLoader`] finds them, with the directories of
/// [`SceneLoader::package_path`] searched first.
///
/// ```
/// use mott_trajopt::scene::SceneLoader;
/// let urdf = r#"<robot name="arm">
///   <link name="world"/>
///   <link name="tip"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
///   <joint name="slide" type="prismatic"><parent link="world"/><child link="tip"/>
///     <axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
/// </robot>"#;
/// let scene = r#"{"format": 1, "name": "slider", "knots": 5, "rho": 2,
///   "limits": {"dlin": 0.5},
///   "bodies": [{"name": "post", "kind": "static", "shape": {"box": [0.05, 0.05, 0.5]},
///               "pose": [0, 0.3, 0, 0, 0, 0]}],
///   "robots": [{"name": "arm", "urdf": "slider_arm", "start": [-0.8], "goal": {"slide": 0.8}}],
///   "pairs": [["tip", "post"]]}"#;
/// let loader = SceneLoader::new().bundled_model("slider_arm", urdf);
/// let s = loader.load_str(scene, "<string>", None)?;
/// assert_eq!(s.variable_names(), ["slide"]);
/// assert_eq!((s.lower[0], s.upper[0]), (-1.0, 1.0));
/// # Ok::<(), mott_trajopt::scene::SceneError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct SceneLoader {
    model_dirs: Vec<PathBuf>,
    bundled: Vec<(String, String)>,
    package_dirs: Vec<PathBuf>,
}

/// A body before the model is built (its link known by name).
struct PendingBody {
    name: String,
    kind: BodyKind,
    link: String,
    polytope: Polytope,
}

/// What the bodies and robots of a file add before the model is built.
struct Collected<'o> {
    origin: &'o str,
    /// The scene's kinematic model, under construction.
    builder: ModelBuilder,
    /// The bodies, their links known by name.
    pending: Vec<PendingBody>,
    /// Where each body name was defined, for duplicate messages.
    body_at: HashMap<String, String>,
    /// Where each robot name was defined.
    robot_at: HashMap<String, String>,
    /// Endpoint values by scene variable name.
    values: HashMap<String, (f64, f64)>,
}

impl<'o> Collected<'o> {
    /// Nothing but the world link yet.
    fn new(origin: &'o str) -> Self {
        let mut builder = ModelBuilder::with_source(origin);
        builder.add_link(WORLD);
        Self {
            origin,
            builder,
            pending: Vec::new(),
            body_at: HashMap::new(),
            robot_at: HashMap::new(),
            values: HashMap::new(),
        }
    }

    /// Records body `name`, defined at `at`; an error if it was defined
    /// before.
    fn add_name(&mut self, name: &str, at: &str) -> Result<(), SceneError> {
        if let Some(first) = self.body_at.get(name) {
            return Err(SceneError::Duplicate {
                origin: self.origin.to_owned(),
                path: at.to_owned(),
                what: "body",
                name: name.to_owned(),
                message: format!("is already defined at {first}"),
            });
        }
        self.body_at.insert(name.to_owned(), at.to_owned());
        Ok(())
    }
}

/// Each body's index by name.
fn body_index(bodies: &[SceneBody]) -> HashMap<&str, usize> {
    bodies
        .iter()
        .enumerate()
        .map(|(k, b)| (b.name.as_str(), k))
        .collect()
}

impl SceneLoader {
    /// A loader with no model directory, no bundled model and the default
    /// package search path (`MOTT_PACKAGE_PATH`).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a directory where URDFs named in scenes are looked up (after the
    /// scene file's own directory).
    pub fn model_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.model_dirs.push(dir.into());
        self
    }

    /// Registers a URDF by name (for the models compiled into a binary): a
    /// robot whose `urdf` is `name` uses `urdf_text`. A later registration of
    /// the same name replaces the earlier one.
    pub fn bundled_model(mut self, name: impl Into<String>, urdf_text: impl Into<String>) -> Self {
        let name = name.into();
        self.bundled.retain(|(n, _)| *n != name);
        self.bundled.push((name, urdf_text.into()));
        self
    }

    /// Adds a package search directory for `package://` mesh paths in URDFs.
    pub fn package_path(mut self, dir: impl Into<PathBuf>) -> Self {
        self.package_dirs.push(dir.into());
        self
    }

    /// The names of the bundled models.
    pub fn bundled_names(&self) -> Vec<String> {
        self.bundled.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Reads, parses and checks the scene file at `path`; URDF paths are
    /// relative to its directory. The scene's `source` is the path.
    pub fn load_file(&self, path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        self.load_str(&text, &path.display().to_string(), Some(&dir))
    }

    /// Parses and checks scene-file text. `origin` names it in errors and
    /// becomes the scene's `source` (`<string>`, `<bundled:NAME>`, a path);
    /// relative URDF paths are relative to `base_dir` (the working
    /// directory if `None`).
    pub fn load_str(
        &self,
        text: &str,
        origin: &str,
        base_dir: Option<&Path>,
    ) -> Result<Scene, SceneError> {
        let file = SceneFile::parse(text, origin)?;
        self.build(&file, origin, base_dir)
    }

    /// Checks a parsed scene file and makes the [`Scene`] (see the
    /// [module documentation](super) for the checks).
    pub fn build(
        &self,
        file: &SceneFile,
        origin: &str,
        base_dir: Option<&Path>,
    ) -> Result<Scene, SceneError> {
        Builder {
            loader: self,
            origin,
            base_dir,
        }
        .build(file)
    }

    /// Finds and loads the URDF of a robot.
    fn load_urdf(
        &self,
        urdf: &str,
        base_dir: Option<&Path>,
        origin: &str,
        path: &str,
        robot: &str,
    ) -> Result<Model, SceneError> {
        let is_path = urdf.ends_with(".urdf")
            || urdf.contains('/')
            || urdf.contains('\\')
            || Path::new(urdf).is_absolute();
        let loader = self
            .package_dirs
            .iter()
            .fold(UrdfLoader::new(), |l, d| l.package_path(d.clone()));
        let kin_err = |context: String| {
            move |source| SceneError::Kinematics {
                origin: origin.to_owned(),
                context,
                source: Box::new(source),
            }
        };
        if urdf.is_empty() {
            return Err(SceneError::Invalid {
                origin: origin.to_owned(),
                path: path.to_owned(),
                message: "the URDF name is empty".to_owned(),
            });
        }
        if !is_path {
            if let Some((_, text)) = self.bundled.iter().find(|(n, _)| n == urdf) {
                let src = format!("<bundled:{urdf}>");
                return loader
                    .load_str_named(text, None, &src)
                    .map_err(kin_err(format!("{path}: robot `{robot}`, URDF {src}")));
            }
        }
        let file_name = if is_path {
            PathBuf::from(urdf)
        } else {
            PathBuf::from(format!("{urdf}.urdf"))
        };
        let mut tried = Vec::new();
        if file_name.is_absolute() {
            tried.push(file_name.clone());
        } else {
            tried.push(base_dir.unwrap_or(Path::new(".")).join(&file_name));
            for d in &self.model_dirs {
                tried.push(d.join(&file_name));
            }
        }
        if let Some(found) = tried.iter().find(|p| p.is_file()) {
            return loader.load_file(found).map_err(kin_err(format!(
                "{path}: robot `{robot}`, URDF {}",
                found.display()
            )));
        }
        Err(SceneError::UrdfNotFound {
            origin: origin.to_owned(),
            path: path.to_owned(),
            urdf: urdf.to_owned(),
            tried,
            bundled: self.bundled_names().into_boxed_slice(),
        })
    }
}

/// Shortens a list of names for a message.
fn known_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    const MAX: usize = 24;
    let all: Vec<&str> = names.into_iter().collect();
    if all.is_empty() {
        return "none".to_owned();
    }
    let mut s = all
        .iter()
        .take(MAX)
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if all.len() > MAX {
        s.push_str(&format!(", ... ({} in all)", all.len()));
    }
    s
}

/// One step of the build: the context every check needs.
struct Builder<'a> {
    loader: &'a SceneLoader,
    origin: &'a str,
    base_dir: Option<&'a Path>,
}

impl Builder<'_> {
    fn invalid(&self, path: impl Into<String>, message: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            origin: self.origin.to_owned(),
            path: path.into(),
            message: message.into(),
        }
    }

    fn finite(&self, path: impl Fn() -> String, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(SceneError::NonFinite {
                origin: self.origin.to_owned(),
                path: path(),
                value: v,
            })
        }
    }

    fn finite_all(&self, path: &str, v: &[f64]) -> Result<(), SceneError> {
        for (k, &x) in v.iter().enumerate() {
            self.finite(|| format!("{path}[{k}]"), x)?;
        }
        Ok(())
    }

    fn pose(&self, path: &str, p: &[f64; 6]) -> Result<Transform, SceneError> {
        self.finite_all(path, p)?;
        Ok(Transform::from_xyz_rpy(
            [p[0], p[1], p[2]],
            [p[3], p[4], p[5]],
        ))
    }

    fn polytope(&self, path: &str, body: &str, shape: &ShapeSpec) -> Result<Polytope, SceneError> {
        let wrap = |source| SceneError::Shape {
            origin: self.origin.to_owned(),
            path: path.to_owned(),
            body: body.to_owned(),
            source,
        };
        match shape {
            ShapeSpec::Box(h) => {
                self.finite_all(&format!("{path}.box"), h)?;
                Polytope::cuboid(Vector3::new(h[0], h[1], h[2])).map_err(wrap)
            }
            ShapeSpec::Hull(vertices) => {
                for (i, v) in vertices.iter().enumerate() {
                    self.finite_all(&format!("{path}.hull[{i}]"), v)?;
                }
                let points: Vec<Point3<f64>> = vertices
                    .iter()
                    .map(|v| Point3::new(v[0], v[1], v[2]))
                    .collect();
                Polytope::from_vertices(&points).map_err(wrap)
            }
            ShapeSpec::Halfspaces(h) => {
                for (i, row) in h.a.iter().enumerate() {
                    self.finite_all(&format!("{path}.halfspaces.A[{i}]"), row)?;
                }
                self.finite_all(&format!("{path}.halfspaces.b"), &h.b)?;
                if h.a.len() != h.b.len() {
                    return Err(self.invalid(
                        format!("{path}.halfspaces"),
                        format!(
                            "body `{body}`: A has {} rows but b has {} entries",
                            h.a.len(),
                            h.b.len()
                        ),
                    ));
                }
                Polytope::from_rows(&h.a, &h.b).map_err(wrap)
            }
        }
    }

    fn check_name(&self, path: &str, what: &str, name: &str) -> Result<(), SceneError> {
        if name.trim().is_empty() {
            return Err(self.invalid(path, format!("the {what} name is empty")));
        }
        if name == WORLD {
            return Err(self.invalid(
                path,
                format!(
                    "`{WORLD}` is the name of the scene's root link; choose another {what} name"
                ),
            ));
        }
        Ok(())
    }

    /// The scene of `file`, every check done, in the order of the file:
    /// the header, the bodies, the robots, the groups, the pairs, the
    /// endpoints and step limits, then [`Scene::validate`] (reachability,
    /// collision-free ends).
    fn build(&self, file: &SceneFile) -> Result<Scene, SceneError> {
        self.check_header(file)?;
        let mut collected = Collected::new(self.origin);
        for (i, b) in file.bodies.iter().enumerate() {
            self.add_body(&mut collected, i, b)?;
        }
        for (r, spec) in file.robots.iter().enumerate() {
            self.add_robot_spec(&mut collected, r, spec)?;
        }
        let Collected {
            builder,
            pending,
            body_at,
            values,
            ..
        } = collected;
        let model = builder.build().map_err(|source| SceneError::Kinematics {
            origin: self.origin.to_owned(),
            context: "the scene's kinematic model".to_owned(),
            source: Box::new(source),
        })?;
        let bodies = self.place_bodies(&model, pending)?;
        let groups = self.groups(file, &body_at, &bodies)?;
        let pairs = self.pairs(file, &model, &bodies, &groups)?;
        let (start, goal) = self.endpoints(&model, &values)?;
        let mut scene = Scene {
            name: file.name.clone(),
            description: file.description.clone(),
            source: self.origin.to_owned(),
            knots: file.knots,
            rho: file.rho,
            smoothing: file.smoothing.map(Smoothing::from).unwrap_or_default(),
            active_distance: file.active_distance,
            lower: model.lower_limits(),
            upper: model.upper_limits(),
            model,
            bodies,
            pairs,
            start,
            goal,
            step_limits: Vec::new(),
        };
        scene.step_limits = self.step_limits(file, &scene)?;
        scene.validate()?;
        Ok(scene)
    }

    /// The checks that need no model: kind, format, name, knots, `rho`
    /// and step limits (reported even when a URDF is missing).
    fn check_header(&self, file: &SceneFile) -> Result<(), SceneError> {
        let origin = self.origin;
        match file.kind.as_deref() {
            None | Some("trajectory") => {}
            Some("static") => {
                return Err(SceneError::StaticScene {
                    origin: origin.to_owned(),
                });
            }
            Some(other) => {
                return Err(self.invalid(
                    "kind",
                    format!("unknown kind `{other}`: a trajectory scene has \"kind\": \"trajectory\" or no kind"),
                ));
            }
        }
        if file.format != super::FORMAT_VERSION {
            return Err(SceneError::Format {
                origin: origin.to_owned(),
                message: format!(
                    "format {} is not supported: this loader reads format {}",
                    file.format,
                    super::FORMAT_VERSION
                ),
            });
        }
        if file.name.trim().is_empty() {
            return Err(self.invalid("name", "the scene name is empty"));
        }
        // Cheap checks first, so that they are reported even if a URDF is
        // missing.
        if !(3..=super::MAX_KNOTS).contains(&file.knots) {
            return Err(SceneError::Knots {
                origin: origin.to_owned(),
                knots: file.knots,
                max: super::MAX_KNOTS,
            });
        }
        if !(1..=super::MAX_RHO).contains(&file.rho) {
            return Err(SceneError::Rho {
                origin: origin.to_owned(),
                rho: file.rho,
                max: super::MAX_RHO,
            });
        }
        if let Some(d) = file.active_distance {
            self.finite(|| "active_distance".to_owned(), d)?;
            if d <= 0.0 {
                return Err(self.invalid(
                    "active_distance",
                    format!("{d} is not a positive distance (m)"),
                ));
            }
        }
        for (name, v) in [("dlin", file.limits.dlin), ("dang", file.limits.dang)] {
            if let Some(v) = v {
                self.finite(|| format!("limits.{name}"), v)?;
                if v <= 0.0 {
                    return Err(self.invalid(
                        format!("limits.{name}"),
                        format!("{v} is not a positive step limit"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Free or static body `i` of the file: its name, shape and, for a
    /// free body, its six variables' start and goal.
    fn add_body(
        &self,
        collected: &mut Collected,
        i: usize,
        b: &BodySpec,
    ) -> Result<(), SceneError> {
        let at = format!("bodies[{i}]");
        self.check_name(&format!("{at}.name"), "body", &b.name)?;
        collected.add_name(&b.name, &at)?;
        let Collected {
            builder,
            pending,
            values,
            ..
        } = collected;
        let polytope = self.polytope(&format!("{at}.shape"), &b.name, &b.shape)?;
        let kind = match b.kind {
            BodyKindSpec::Free => {
                if b.pose.is_some() {
                    return Err(self.invalid(
                        format!("{at}.pose"),
                        format!("free body `{}`: `pose` is for static bodies; a free body has `start` and `goal`", b.name),
                    ));
                }
                let (Some(start), Some(goal)) = (b.start, b.goal) else {
                    let missing = if b.start.is_none() { "start" } else { "goal" };
                    return Err(self.invalid(
                        format!("{at}.{missing}"),
                        format!(
                            "free body `{}` needs `{missing}` ([x, y, z, roll, pitch, yaw])",
                            b.name
                        ),
                    ));
                };
                self.finite_all(&format!("{at}.start"), &start)?;
                self.finite_all(&format!("{at}.goal"), &goal)?;
                for (c, coord) in ["x", "y", "z", "roll", "pitch", "yaw"].iter().enumerate() {
                    values.insert(format!("{}.{coord}", b.name), (start[c], goal[c]));
                }
                builder.add_free_body(&b.name, WORLD, Vec::new());
                BodyKind::Free
            }
            BodyKindSpec::Static => {
                if b.start.is_some() || b.goal.is_some() {
                    let which = if b.start.is_some() { "start" } else { "goal" };
                    return Err(self.invalid(
                        format!("{at}.{which}"),
                        format!("static body `{}`: `{which}` is for free bodies; a static body has `pose`", b.name),
                    ));
                }
                let Some(pose) = b.pose else {
                    return Err(self.invalid(
                        format!("{at}.pose"),
                        format!(
                            "static body `{}` needs `pose` ([x, y, z, roll, pitch, yaw])",
                            b.name
                        ),
                    ));
                };
                let t = self.pose(&format!("{at}.pose"), &pose)?;
                builder.add_link(&b.name);
                builder.add_joint(JointSpec::fixed(
                    &format!("{}.fixed", b.name),
                    WORLD,
                    &b.name,
                    t,
                ));
                BodyKind::Static
            }
        };
        pending.push(PendingBody {
            name: b.name.clone(),
            kind,
            link: b.name.clone(),
            polytope,
        });
        Ok(())
    }

    /// Robot `r` of the file: its URDF under its prefix and base, its
    /// collision links as bodies, its joints' start and goal.
    fn add_robot_spec(
        &self,
        collected: &mut Collected,
        r: usize,
        spec: &RobotSpec,
    ) -> Result<(), SceneError> {
        let origin = self.origin;
        let at = format!("robots[{r}]");
        self.check_name(&format!("{at}.name"), "robot", &spec.name)?;
        if let Some(first) = collected.robot_at.get(spec.name.as_str()) {
            return Err(SceneError::Duplicate {
                origin: origin.to_owned(),
                path: at,
                what: "robot",
                name: spec.name.clone(),
                message: format!("is already defined at {first}"),
            });
        }
        collected.robot_at.insert(spec.name.clone(), at.clone());
        let base = match &spec.base {
            Some(p) => self.pose(&format!("{at}.base"), p)?,
            None => Transform::identity(),
        };
        let robot = self.loader.load_urdf(
            &spec.urdf,
            self.base_dir,
            origin,
            &format!("{at}.urdf"),
            &spec.name,
        )?;
        add_robot(&mut collected.builder, &robot, &spec.prefix, base).map_err(|source| {
            SceneError::Kinematics {
                origin: origin.to_owned(),
                context: format!("{at}: robot `{}`", spec.name),
                source: Box::new(source),
            }
        })?;
        let link_ids = self.collision_link_ids(&at, spec, &robot)?;
        for (k, &l) in link_ids.iter().enumerate() {
            let link_name = format!("{}{}", spec.prefix, robot.links()[l].name);
            let polys = robot
                .link_polytopes(l)
                .map_err(|source| SceneError::Kinematics {
                    origin: origin.to_owned(),
                    context: format!("{at}: robot `{}`, collision geometry", spec.name),
                    source: Box::new(source),
                })?;
            let several = polys.len() > 1;
            for (e, polytope) in polys.into_iter().enumerate() {
                let name = if several {
                    format!("{link_name}#{e}")
                } else {
                    link_name.clone()
                };
                collected.add_name(&name, &format!("{at}.collision_links[{k}]"))?;
                // The robot's root `world` is the scene's world link.
                let link = if link_name == WORLD && robot.links()[l].parent.is_none() {
                    WORLD.to_owned()
                } else {
                    link_name.clone()
                };
                collected.pending.push(PendingBody {
                    name,
                    kind: BodyKind::RobotLink,
                    link,
                    polytope,
                });
            }
        }
        // Endpoints.
        let start = self.joint_values(&format!("{at}.start"), spec, &robot, &spec.start)?;
        let goal = self.joint_values(&format!("{at}.goal"), spec, &robot, &spec.goal)?;
        for (k, v) in robot.variables().iter().enumerate() {
            collected
                .values
                .insert(format!("{}{}", spec.prefix, v.name), (start[k], goal[k]));
        }
        Ok(())
    }

    /// The robot's links that carry collision bodies: all those with
    /// collision geometry, or the listed ones (by URDF name, or with the
    /// robot's prefix).
    fn collision_link_ids(
        &self,
        at: &str,
        spec: &RobotSpec,
        robot: &Model,
    ) -> Result<Vec<usize>, SceneError> {
        let origin = self.origin;
        Ok(match &spec.collision_links {
            CollisionLinks::All => (0..robot.num_links())
                .filter(|&l| !robot.links()[l].collisions.is_empty())
                .collect(),
            CollisionLinks::Only(names) => {
                let mut ids = Vec::with_capacity(names.len());
                for (k, n) in names.iter().enumerate() {
                    let path = format!("{at}.collision_links[{k}]");
                    let id = robot
                        .link_id(n)
                        .ok()
                        .or_else(|| {
                            n.strip_prefix(spec.prefix.as_str())
                                .filter(|_| !spec.prefix.is_empty())
                                .and_then(|s| robot.link_id(s).ok())
                        })
                        .ok_or_else(|| SceneError::UnknownName {
                            origin: origin.to_owned(),
                            path: path.clone(),
                            what: "link",
                            name: n.clone(),
                            known: known_list(robot.links().iter().map(|l| l.name.as_str())),
                        })?;
                    if ids.contains(&id) {
                        return Err(SceneError::Duplicate {
                            origin: origin.to_owned(),
                            path,
                            what: "link",
                            name: n.clone(),
                            message: "is listed twice".to_owned(),
                        });
                    }
                    if robot.links()[id].collisions.is_empty() {
                        return Err(self.invalid(
                            path,
                            format!(
                                "link `{n}` of robot `{}` has no collision geometry",
                                spec.name
                            ),
                        ));
                    }
                    ids.push(id);
                }
                ids
            }
        })
    }

    /// The bodies on their links of the built `model`.
    fn place_bodies(
        &self,
        model: &Model,
        pending: Vec<PendingBody>,
    ) -> Result<Vec<SceneBody>, SceneError> {
        let origin = self.origin;
        let mut bodies = Vec::with_capacity(pending.len());
        for p in pending {
            let link = model
                .link_id(&p.link)
                .map_err(|source| SceneError::Kinematics {
                    origin: origin.to_owned(),
                    context: format!("body `{}`", p.name),
                    source: Box::new(source),
                })?;
            bodies.push(SceneBody {
                name: p.name,
                kind: p.kind,
                link,
                polytope: p.polytope,
            });
        }
        Ok(bodies)
    }

    /// The file's groups as body indices; `body_at` says where each body
    /// name was defined (a group may not reuse one).
    fn groups<'f>(
        &self,
        file: &'f SceneFile,
        body_at: &HashMap<String, String>,
        bodies: &[SceneBody],
    ) -> Result<HashMap<&'f str, Vec<usize>>, SceneError> {
        let origin = self.origin;
        let body_index = body_index(bodies);
        let mut groups: HashMap<&str, Vec<usize>> = HashMap::new();
        for (g, members) in &file.groups.0 {
            let at = format!("groups.{g}");
            if g.trim().is_empty() {
                return Err(self.invalid(at, "the group name is empty"));
            }
            if let Some(first) = body_at.get(g.as_str()) {
                return Err(SceneError::Duplicate {
                    origin: origin.to_owned(),
                    path: at,
                    what: "group",
                    name: g.clone(),
                    message: format!("has the name of the body defined at {first}"),
                });
            }
            if members.is_empty() {
                return Err(self.invalid(at, format!("group `{g}` is empty")));
            }
            let mut ids = Vec::with_capacity(members.len());
            for (k, m) in members.iter().enumerate() {
                let path = format!("{at}[{k}]");
                let Some(&id) = body_index.get(m.as_str()) else {
                    return Err(SceneError::UnknownName {
                        origin: origin.to_owned(),
                        path,
                        what: "body",
                        name: m.clone(),
                        known: known_list(bodies.iter().map(|b| b.name.as_str())),
                    });
                };
                if ids.contains(&id) {
                    return Err(SceneError::Duplicate {
                        origin: origin.to_owned(),
                        path,
                        what: "body",
                        name: m.clone(),
                        message: format!("is listed twice in group `{g}`"),
                    });
                }
                ids.push(id);
            }
            groups.insert(g.as_str(), ids);
        }
        Ok(groups)
    }

    /// The collision pairs: each entry of the file names two bodies or
    /// groups; a group stands for each of its bodies. Pairs that never
    /// move relative to each other are left out of a group's pairs and are
    /// an error when named alone.
    fn pairs(
        &self,
        file: &SceneFile,
        model: &Model,
        bodies: &[SceneBody],
        groups: &HashMap<&str, Vec<usize>>,
    ) -> Result<Vec<(usize, usize)>, SceneError> {
        let origin = self.origin;
        let body_index = body_index(bodies);
        let fixed = |i: usize, j: usize| {
            let (li, lj) = (bodies[i].link, bodies[j].link);
            li == lj || (model.chain(li).is_empty() && model.chain(lj).is_empty())
        };
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut seen: HashSet<(usize, usize)> = HashSet::new();
        let mut entries: Vec<(&str, &str)> = Vec::new();
        for (p, [a, b]) in file.pairs.iter().enumerate() {
            let at = format!("pairs[{p}]");
            if let Some(q) = entries
                .iter()
                .position(|&(x, y)| (x == a && y == b) || (x == b && y == a))
            {
                return Err(SceneError::Duplicate {
                    origin: origin.to_owned(),
                    path: at,
                    what: "pair",
                    name: format!("{a}-{b}"),
                    message: format!("is already listed at pairs[{q}]"),
                });
            }
            entries.push((a, b));
            let resolve = |name: &str, side: usize| -> Result<(bool, Vec<usize>), SceneError> {
                if let Some(&k) = body_index.get(name) {
                    Ok((false, vec![k]))
                } else if let Some(ids) = groups.get(name) {
                    Ok((true, ids.clone()))
                } else {
                    Err(SceneError::UnknownName {
                        origin: origin.to_owned(),
                        path: format!("{at}[{side}]"),
                        what: "body or group",
                        name: name.to_owned(),
                        known: known_list(
                            bodies
                                .iter()
                                .map(|b| b.name.as_str())
                                .chain(file.groups.0.iter().map(|(g, _)| g.as_str())),
                        ),
                    })
                }
            };
            let (ga, ia) = resolve(a, 0)?;
            let (gb, ib) = resolve(b, 1)?;
            if !ga && !gb {
                let (i, j) = (ia[0], ib[0]);
                if i == j {
                    return Err(SceneError::SelfPair {
                        origin: origin.to_owned(),
                        path: at,
                        body: a.clone(),
                    });
                }
                if fixed(i, j) {
                    return Err(self.invalid(
                        at,
                        format!("bodies `{a}` and `{b}` never move relative to each other (both fixed in the world, or on the same link): their distance is constant"),
                    ));
                }
            }
            let mut candidates = 0;
            for &i in &ia {
                for &j in &ib {
                    if i == j || fixed(i, j) {
                        continue;
                    }
                    candidates += 1;
                    if seen.insert((i.min(j), i.max(j))) {
                        pairs.push((i, j));
                    }
                }
            }
            if candidates == 0 {
                return Err(self.invalid(
                    at,
                    format!(
                        "`{a}` and `{b}` give no pair of bodies that move relative to each other"
                    ),
                ));
            }
        }
        Ok(pairs)
    }

    /// Every variable's start and goal, in the model's order.
    fn endpoints(
        &self,
        model: &Model,
        values: &HashMap<String, (f64, f64)>,
    ) -> Result<(Vec<f64>, Vec<f64>), SceneError> {
        let n = model.num_variables();
        let mut start = Vec::with_capacity(n);
        let mut goal = Vec::with_capacity(n);
        for v in model.variables() {
            let Some(&(s, g)) = values.get(&v.name) else {
                return Err(self.invalid(
                    ".",
                    format!("no start and goal for the variable `{}`", v.name),
                ));
            };
            start.push(s);
            goal.push(g);
        }
        Ok((start, goal))
    }

    /// Every coordinate's step limit: `dlin` for translations, `dang` for
    /// angles.
    fn step_limits(&self, file: &SceneFile, scene: &Scene) -> Result<Vec<f64>, SceneError> {
        let n = scene.num_variables();
        let names = scene.variable_names();
        let mut step_limits = Vec::with_capacity(n);
        for (k, kind) in scene.coordinate_kinds().into_iter().enumerate() {
            let (limit, what) = match kind {
                CoordinateKind::Translation => (file.limits.dlin, "translations"),
                CoordinateKind::Angle => (file.limits.dang, "angles"),
            };
            let Some(limit) = limit else {
                return Err(self.invalid(
                    format!("limits.{}", kind.limit_name()),
                    format!(
                        "missing: the step limit of {what} is needed by the coordinate `{}`",
                        names[k]
                    ),
                ));
            };
            step_limits.push(limit);
        }
        Ok(step_limits)
    }

    /// A robot's start or goal in the URDF's variable order.
    fn joint_values(
        &self,
        path: &str,
        spec: &RobotSpec,
        robot: &Model,
        values: &JointValues,
    ) -> Result<Vec<f64>, SceneError> {
        let names = robot.variable_names();
        match values {
            JointValues::Ordered(v) => {
                if v.len() != names.len() {
                    return Err(SceneError::Length {
                        origin: self.origin.to_owned(),
                        path: path.to_owned(),
                        expected: names.len(),
                        got: v.len(),
                        hint: format!(" (robot `{}`: {})", spec.name, names.join(", ")),
                    });
                }
                self.finite_all(path, v)?;
                Ok(v.clone())
            }
            JointValues::Named(pairs) => {
                let mut out: Vec<Option<f64>> = vec![None; names.len()];
                for (key, x) in pairs {
                    let at = format!("{path}.{key}");
                    let k = robot
                        .variable_index(key)
                        .or_else(|| {
                            key.strip_prefix(spec.prefix.as_str())
                                .filter(|_| !spec.prefix.is_empty())
                                .and_then(|s| robot.variable_index(s))
                        })
                        .ok_or_else(|| SceneError::UnknownName {
                            origin: self.origin.to_owned(),
                            path: at.clone(),
                            what: "joint variable",
                            name: key.clone(),
                            known: known_list(names.iter().copied()),
                        })?;
                    if out[k].is_some() {
                        return Err(SceneError::Duplicate {
                            origin: self.origin.to_owned(),
                            path: at,
                            what: "joint",
                            name: names[k].to_owned(),
                            message: "is given twice".to_owned(),
                        });
                    }
                    out[k] = Some(self.finite(|| at.clone(), *x)?);
                }
                let missing: Vec<&str> = (0..names.len())
                    .filter(|&k| out[k].is_none())
                    .map(|k| names[k])
                    .collect();
                if !missing.is_empty() {
                    return Err(self.invalid(
                        path,
                        format!(
                            "robot `{}`: missing values for the joints {}",
                            spec.name,
                            known_list(missing.iter().copied())
                        ),
                    ));
                }
                Ok(out.into_iter().map(|x| x.unwrap_or_default()).collect())
            }
        }
    }
}

/// Copies `robot` into `builder`: names prefixed, roots placed at `base *
/// root_pose`; a root that is called `world` after prefixing is merged into
/// the scene's `world` link (its children hang from it, its collision
/// elements move onto it).
fn add_robot(
    builder: &mut ModelBuilder,
    robot: &Model,
    prefix: &str,
    base: Transform,
) -> mott_kinematics::Result<()> {
    let links = robot.links();
    let merged =
        |l: usize| links[l].parent.is_none() && format!("{prefix}{}", links[l].name) == WORLD;
    for (l, link) in links.iter().enumerate() {
        let name = format!("{prefix}{}", link.name);
        if link.parent.is_none() {
            let place = base.compose(&link.root_pose);
            if merged(l) {
                for c in &link.collisions {
                    builder.add_collision(
                        WORLD,
                        Collision {
                            origin: place.compose(&c.origin),
                            ..c.clone()
                        },
                    )?;
                }
            } else {
                builder.add_link_with(&name, link.collisions.clone());
                builder.set_root_pose(&name, place)?;
            }
        } else {
            builder.add_link_with(&name, link.collisions.clone());
        }
    }
    for joint in robot.joints() {
        let parent = &links[joint.parent];
        let origin = if merged(joint.parent) {
            base.compose(&parent.root_pose).compose(&joint.origin)
        } else {
            joint.origin
        };
        let actuation = match (joint.is_mimic, joint.drive) {
            (true, Some(d)) => Actuation::Mimic {
                joint: format!(
                    "{prefix}{}",
                    robot
                        .variables()
                        .get(d.variable)
                        .map(|v| v.name.as_str())
                        .unwrap_or_default()
                ),
                multiplier: d.multiplier,
                offset: d.offset,
            },
            _ => Actuation::Own,
        };
        builder.add_joint(JointSpec {
            name: format!("{prefix}{}", joint.name),
            kind: joint.kind,
            parent: format!("{prefix}{}", parent.name),
            child: format!("{prefix}{}", links[joint.child].name),
            origin,
            axis: joint.axis,
            limits: joint.limits,
            actuation,
        });
    }
    Ok(())
}
