//! Loading URDF files (through urdf-rs) into a [`Model`].
//!
//! Joints: revolute, continuous, prismatic and fixed; `<mimic>` honoured;
//! floating and planar joints are rejected ("not supported"). Limits: a
//! missing `<limit>` of a continuous joint means none; a velocity of 0
//! (absent) means no velocity limit. Exactly one root link is required.
//!
//! Collision geometry: box, sphere, cylinder, capsule, and meshes (STL, OBJ)
//! whose vertices are kept (their convex hull is the link's polytope).
//! Mesh filenames may be
//!
//! - relative paths: relative to the URDF file's directory;
//! - absolute paths or `file://` URIs;
//! - `package://NAME/REST`: looked up, in this order, in the directories
//!   given with [`UrdfLoader::package_path`], then in those of the
//!   environment variable [`PACKAGE_PATH_ENV`] (`MOTT_PACKAGE_PATH`,
//!   colon-separated, like ROS's `ROS_PACKAGE_PATH`), then in the URDF's own
//!   directory. In a search directory `DIR` the package is `DIR/NAME` if that
//!   is a directory, or `DIR` itself if its last component is `NAME`; the
//!   mesh is then `PACKAGE/REST`.

use nalgebra::Vector3;
use std::path::{Path, PathBuf};

use crate::Transform;
use crate::error::{KinematicsError, Result};
use crate::model::{Actuation, JointKind, JointSpec, Limits, Model, ModelBuilder};
use crate::shapes::{Collision, Shape, read_mesh_vertices};

/// The environment variable with extra package search directories
/// (colon-separated).
pub const PACKAGE_PATH_ENV: &str = "MOTT_PACKAGE_PATH";

/// Loads URDF files; holds the package search path and options.
///
/// ```
/// use mott_kinematics::UrdfLoader;
/// let text = r#"<robot name="r">
///   <link name="base"/>
///   <link name="tip"><collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
///   <joint name="j" type="prismatic"><parent link="base"/><child link="tip"/>
///     <axis xyz="1 0 0"/><limit lower="0" upper="0.5" velocity="1" effort="1"/></joint>
/// </robot>"#;
/// let model = UrdfLoader::new().load_str(text, None).unwrap();
/// assert_eq!(model.variable_names(), vec!["j"]);
/// assert_eq!(model.upper_limits(), vec![0.5]);
/// ```
#[derive(Clone, Debug)]
pub struct UrdfLoader {
    package_dirs: Vec<PathBuf>,
    use_env: bool,
    load_meshes: bool,
}

impl Default for UrdfLoader {
    fn default() -> Self {
        Self::new()
    }
}

impl UrdfLoader {
    /// A loader that reads `MOTT_PACKAGE_PATH` and loads meshes.
    pub fn new() -> Self {
        UrdfLoader {
            package_dirs: Vec::new(),
            use_env: true,
            load_meshes: true,
        }
    }
    /// Adds a package search directory (searched before the environment's).
    pub fn package_path(mut self, dir: impl Into<PathBuf>) -> Self {
        self.package_dirs.push(dir.into());
        self
    }
    /// Whether to read `MOTT_PACKAGE_PATH` (default yes).
    pub fn use_env(mut self, yes: bool) -> Self {
        self.use_env = yes;
        self
    }
    /// Whether to read mesh files (default yes). Without, mesh collision
    /// elements are dropped and missing meshes go unnoticed.
    pub fn load_meshes(mut self, yes: bool) -> Self {
        self.load_meshes = yes;
        self
    }

    /// The package search directories in the order they are tried (without
    /// the URDF's own directory, which comes last).
    pub fn search_dirs(&self) -> Vec<PathBuf> {
        let mut dirs = self.package_dirs.clone();
        if self.use_env {
            if let Some(v) = std::env::var_os(PACKAGE_PATH_ENV) {
                dirs.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
            }
        }
        dirs
    }

    /// Loads a URDF file.
    pub fn load_file(&self, path: impl AsRef<Path>) -> Result<Model> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| KinematicsError::Io {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        });
        self.load_impl(&text, dir, &path.display().to_string())
    }

    /// Loads URDF text; relative mesh paths are relative to `base_dir` (the
    /// working directory if `None`). Errors name the source `<string>`.
    pub fn load_str(&self, text: &str, base_dir: Option<&Path>) -> Result<Model> {
        self.load_impl(text, base_dir, "<string>")
    }

    /// Loads URDF text whose errors name `source_name`.
    pub fn load_str_named(
        &self,
        text: &str,
        base_dir: Option<&Path>,
        source_name: &str,
    ) -> Result<Model> {
        self.load_impl(text, base_dir, source_name)
    }

    /// Resolves a mesh filename as written in a URDF; on failure returns the
    /// paths tried.
    pub fn resolve_mesh(
        &self,
        filename: &str,
        base_dir: Option<&Path>,
    ) -> std::result::Result<PathBuf, Vec<PathBuf>> {
        let base = base_dir.unwrap_or(Path::new("."));
        if let Some(rest) = filename.strip_prefix("package://") {
            let (name, rel) = rest.split_once('/').unwrap_or((rest, ""));
            let mut tried = Vec::new();
            let mut dirs = self.search_dirs();
            dirs.push(base.to_owned());
            for dir in dirs {
                let mut candidates = vec![dir.join(name)];
                if dir.file_name().and_then(|n| n.to_str()) == Some(name) {
                    candidates.push(dir.clone());
                }
                for pkg in candidates {
                    let p = pkg.join(rel);
                    if pkg.is_dir() && p.is_file() {
                        return Ok(p);
                    }
                    tried.push(p);
                }
            }
            return Err(tried);
        }
        let p = match filename.strip_prefix("file://") {
            Some(abs) => PathBuf::from(abs),
            None => base.join(filename),
        };
        if p.is_file() { Ok(p) } else { Err(vec![p]) }
    }

    fn load_impl(&self, text: &str, base_dir: Option<&Path>, src: &str) -> Result<Model> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| KinematicsError::Xml {
            source_name: src.to_owned(),
            message: e.to_string(),
        })?;
        let mut b = ModelBuilder::with_source(src);
        for link in &robot.links {
            let mut collisions = Vec::new();
            for c in &link.collision {
                if let Some(shape) = self.collision_shape(&link.name, &c.geometry, base_dir, src)? {
                    collisions.push(Collision {
                        name: c.name.clone(),
                        origin: pose_to_transform(&c.origin),
                        shape,
                    });
                }
            }
            b.add_link_with(&link.name, collisions);
        }
        for j in &robot.joints {
            b.add_joint(joint_spec(j, src)?);
        }
        b.build_single_root()
    }

    /// The shape of a collision element of link `link`, its sizes checked;
    /// `None` for a mesh when meshes are not loaded.
    fn collision_shape(
        &self,
        link: &str,
        geometry: &urdf_rs::Geometry,
        base_dir: Option<&Path>,
        src: &str,
    ) -> Result<Option<Shape>> {
        let bad = |reason: String| KinematicsError::BadShape {
            source_name: src.to_owned(),
            link: link.to_owned(),
            reason,
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let shape = match geometry {
            urdf_rs::Geometry::Box { size } => {
                if !size.iter().all(|&v| positive(v)) {
                    return Err(bad(format!("box size {:?} must be positive", size.0)));
                }
                Shape::Box {
                    half_extents: Vector3::new(size[0], size[1], size[2]) * 0.5,
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                if !positive(*radius) {
                    return Err(bad(format!("sphere radius {radius} must be positive")));
                }
                Shape::Sphere { radius: *radius }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                if !positive(*radius) || !positive(*length) {
                    return Err(bad(format!(
                        "cylinder radius {radius} and length {length} must be positive"
                    )));
                }
                Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                if !(positive(*radius) && length.is_finite() && *length >= 0.0) {
                    return Err(bad(format!(
                        "capsule radius {radius} must be positive and length {length} non-negative"
                    )));
                }
                Shape::Capsule {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Mesh { filename, scale } => {
                if !self.load_meshes {
                    return Ok(None);
                }
                let path = self.resolve_mesh(filename, base_dir).map_err(|tried| {
                    KinematicsError::MissingMesh {
                        source_name: src.to_owned(),
                        link: link.to_owned(),
                        uri: filename.clone(),
                        tried,
                    }
                })?;
                let scale = scale.map(|s| s.0).unwrap_or([1.0; 3]);
                let vertices = read_mesh_vertices(&path, scale).map_err(|message| {
                    KinematicsError::BadMesh {
                        source_name: src.to_owned(),
                        link: link.to_owned(),
                        path: path.clone(),
                        message,
                    }
                })?;
                Shape::ConvexMesh { vertices, path }
            }
        };
        Ok(Some(shape))
    }
}

/// The builder's description of URDF joint `j`: its kind (floating,
/// planar and spherical joints are not supported), limits (a velocity or
/// effort of 0, URDF's default, means none) and mimic relation.
fn joint_spec(j: &urdf_rs::Joint, src: &str) -> Result<JointSpec> {
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => {
            let kind = match other {
                urdf_rs::JointType::Floating => "floating",
                urdf_rs::JointType::Planar => "planar",
                _ => "spherical",
            };
            return Err(KinematicsError::UnsupportedJoint {
                source_name: src.to_owned(),
                joint: j.name.clone(),
                kind: kind.to_owned(),
            });
        }
    };
    let l = &j.limit;
    let unlimited_if_zero = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
    let actuation = match &j.mimic {
        Some(m) => Actuation::Mimic {
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        },
        None => Actuation::Own,
    };
    Ok(JointSpec {
        name: j.name.clone(),
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        origin: pose_to_transform(&j.origin),
        axis: Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]),
        limits: Limits {
            lower: l.lower,
            upper: l.upper,
            velocity: unlimited_if_zero(l.velocity),
            effort: unlimited_if_zero(l.effort),
        },
        actuation,
    })
}

fn pose_to_transform(p: &urdf_rs::Pose) -> Transform {
    Transform::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

/// Loads a URDF file with the default [`UrdfLoader`] (meshes loaded,
/// `MOTT_PACKAGE_PATH` honoured).
pub fn load_urdf(path: impl AsRef<Path>) -> Result<Model> {
    UrdfLoader::new().load_file(path)
}
