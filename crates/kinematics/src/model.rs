//! The kinematic model: a forest of links joined by joints, and the builder
//! that makes one (from code, or from URDF through [`crate::UrdfLoader`]).
//!
//! Every link but the roots has exactly one parent joint. A moving joint
//! (revolute, continuous, prismatic) is *driven*: its value is
//! `theta = multiplier * q[variable] + offset`. A joint of its own has
//! multiplier 1 and offset 0 and a variable of its own; a URDF mimic joint
//! reuses the variable of the joint it mimics (followed through chains of
//! mimics) and has none of its own. Variables are numbered in the order the
//! joints were added (for URDF: the order of the `<joint>` elements in the
//! file), skipping fixed and mimic joints; their names are the joint names.
//!
//! Links are stored in topological order (every parent before its children,
//! depth-first from the roots), so forward kinematics is one pass.

use nalgebra::Vector3;
use std::collections::HashMap;

use crate::Transform;
use crate::error::{KinematicsError, Result};
use crate::shapes::Collision;

/// Index of a link in [`Model::links`] (topological order).
pub type LinkId = usize;
/// Index of a joint in [`Model::joints`] (the order they were added).
pub type JointId = usize;

/// The kind of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis, without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointKind {
    /// True for revolute and continuous joints.
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
    /// True for every kind but fixed.
    pub fn is_moving(self) -> bool {
        self != JointKind::Fixed
    }
    /// The URDF name of the kind.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// Position and velocity limits of a joint (infinite where there is none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Largest absolute velocity (rad/s or m/s).
    pub velocity: f64,
    /// Largest absolute effort (N m or N), informational.
    pub effort: f64,
}

impl Limits {
    /// No limits at all.
    pub const NONE: Limits = Limits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };

    /// Position limits `[lower, upper]` and a velocity limit.
    pub fn new(lower: f64, upper: f64, velocity: f64) -> Self {
        Limits {
            lower,
            upper,
            velocity,
            effort: f64::INFINITY,
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits::NONE
    }
}

/// How a moving joint gets its value.
#[derive(Clone, Debug, PartialEq)]
pub enum Actuation {
    /// A variable of its own.
    Own,
    /// `theta = multiplier * theta_master + offset` (URDF `<mimic>`).
    Mimic {
        /// The name of the joint mimicked.
        joint: String,
        /// Multiplier (URDF default 1).
        multiplier: f64,
        /// Offset (URDF default 0).
        offset: f64,
    },
}

/// A joint to add to a [`ModelBuilder`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Name (unique in the model).
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// The joint frame in the parent link frame (URDF `<origin>`); the child
    /// link frame is the joint frame moved by the joint's motion.
    pub origin: Transform,
    /// The axis in the joint frame (normalized when built; ignored if fixed).
    pub axis: Vector3<f64>,
    /// Limits (ignored for fixed and mimic joints; position limits ignored
    /// for continuous joints).
    pub limits: Limits,
    /// Own variable or mimic.
    pub actuation: Actuation,
}

impl JointSpec {
    fn base(name: &str, kind: JointKind, parent: &str, child: &str, origin: Transform) -> Self {
        JointSpec {
            name: name.to_owned(),
            kind,
            parent: parent.to_owned(),
            child: child.to_owned(),
            origin,
            axis: Vector3::z(),
            limits: Limits::NONE,
            actuation: Actuation::Own,
        }
    }
    /// A fixed joint.
    pub fn fixed(name: &str, parent: &str, child: &str, origin: Transform) -> Self {
        Self::base(name, JointKind::Fixed, parent, child, origin)
    }
    /// A revolute joint about `axis` with `limits`.
    pub fn revolute(
        name: &str,
        parent: &str,
        child: &str,
        origin: Transform,
        axis: Vector3<f64>,
        limits: Limits,
    ) -> Self {
        JointSpec {
            axis,
            limits,
            ..Self::base(name, JointKind::Revolute, parent, child, origin)
        }
    }
    /// A continuous joint about `axis`.
    pub fn continuous(
        name: &str,
        parent: &str,
        child: &str,
        origin: Transform,
        axis: Vector3<f64>,
    ) -> Self {
        JointSpec {
            axis,
            ..Self::base(name, JointKind::Continuous, parent, child, origin)
        }
    }
    /// A prismatic joint along `axis` with `limits`.
    pub fn prismatic(
        name: &str,
        parent: &str,
        child: &str,
        origin: Transform,
        axis: Vector3<f64>,
        limits: Limits,
    ) -> Self {
        JointSpec {
            axis,
            limits,
            ..Self::base(name, JointKind::Prismatic, parent, child, origin)
        }
    }
    /// Makes this joint mimic `joint`: `theta = multiplier * theta_joint + offset`.
    pub fn mimic(mut self, joint: &str, multiplier: f64, offset: f64) -> Self {
        self.actuation = Actuation::Mimic {
            joint: joint.to_owned(),
            multiplier,
            offset,
        };
        self
    }
}

/// The variable that drives a moving joint: `theta = multiplier * q[variable] + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Index into the joint vector `q`.
    pub variable: usize,
    /// `d theta / d q[variable]`.
    pub multiplier: f64,
    /// `theta` at `q[variable] = 0`.
    pub offset: f64,
}

/// A joint of a built [`Model`].
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// The joint frame in the parent link frame.
    pub origin: Transform,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// The variable driving the joint (`None` for fixed joints).
    pub drive: Option<Drive>,
    /// Limits as given (for mimic joints they do not constrain anything).
    pub limits: Limits,
    /// True if this joint mimics another one.
    pub is_mimic: bool,
}

/// A link of a built [`Model`].
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name.
    pub name: String,
    /// The joint whose child this link is (`None` for a root).
    pub parent_joint: Option<JointId>,
    /// The parent link (`None` for a root).
    pub parent: Option<LinkId>,
    /// The world pose of a root link (identity unless placed); unused for
    /// other links.
    pub root_pose: Transform,
    /// Collision elements in the link frame.
    pub collisions: Vec<Collision>,
}

/// One variable of the joint vector `q`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name: the name of the joint it belongs to.
    pub name: String,
    /// The joint it belongs to.
    pub joint: JointId,
    /// Lower position limit (`-inf` if none).
    pub lower: f64,
    /// Upper position limit (`+inf` if none).
    pub upper: f64,
    /// Velocity limit (`+inf` if none).
    pub velocity: f64,
}

/// How the axis of a joint lies in its frame (for cheaper rotations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AxisClass {
    /// `+-e_i` (index, sign).
    Canonical(usize, f64),
    /// Any other unit vector.
    General,
}

/// A kinematic forest: links, joints, variables and, for each link, the
/// moving joints between it and its root.
///
/// ```
/// use mott_kinematics::{JointSpec, Limits, ModelBuilder, Transform};
/// use nalgebra::Vector3;
/// let mut b = ModelBuilder::new();
/// b.add_link("base");
/// b.add_link("arm");
/// b.add_joint(JointSpec::revolute(
///     "shoulder", "base", "arm",
///     Transform::from_xyz_rpy([0.0, 0.0, 1.0], [0.0; 3]),
///     Vector3::z(), Limits::new(-1.0, 1.0, 2.0),
/// ));
/// let model = b.build().unwrap();
/// assert_eq!(model.variable_names(), vec!["shoulder"]);
/// let poses = model.forward_kinematics(&[0.5_f64]).unwrap();
/// let arm = model.link_id("arm").unwrap();
/// assert!((poses[arm].translation.z - 1.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) source: String,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) variables: Vec<Variable>,
    pub(crate) axis_class: Vec<AxisClass>,
    pub(crate) chain_start: Vec<usize>,
    pub(crate) chain_joints: Vec<JointId>,
    link_by_name: HashMap<String, LinkId>,
    joint_by_name: HashMap<String, JointId>,
}

impl Model {
    /// Where the model came from: the URDF path, or `<builder>`.
    pub fn source(&self) -> &str {
        &self.source
    }
    /// The links, in topological order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// The joints, in the order they were added.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The variables, in the order of `q`.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }
    /// The length of `q`.
    pub fn num_variables(&self) -> usize {
        self.variables.len()
    }
    /// The number of links.
    pub fn num_links(&self) -> usize {
        self.links.len()
    }
    /// The names of the variables, in the order of `q`.
    pub fn variable_names(&self) -> Vec<&str> {
        self.variables.iter().map(|v| v.name.as_str()).collect()
    }
    /// Lower position limits in the order of `q`.
    pub fn lower_limits(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.lower).collect()
    }
    /// Upper position limits in the order of `q`.
    pub fn upper_limits(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.upper).collect()
    }
    /// Velocity limits in the order of `q`.
    pub fn velocity_limits(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.velocity).collect()
    }
    /// The link named `name`.
    pub fn link_id(&self, name: &str) -> Result<LinkId> {
        self.link_by_name
            .get(name)
            .copied()
            .ok_or_else(|| KinematicsError::UnknownLink {
                source_name: self.source.clone(),
                name: name.to_owned(),
            })
    }
    /// The joint named `name`, if any.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joint_by_name.get(name).copied()
    }
    /// The index in `q` of the variable named `name` (a joint name), if any.
    pub fn variable_index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }
    /// The moving joints between `link` and its root, root first. Panics
    /// if `link` is out of range (like slice indexing).
    pub fn chain(&self, link: LinkId) -> &[JointId] {
        &self.chain_joints[self.chain_start[link]..self.chain_start[link + 1]]
    }
    /// The variables that move `link`, sorted, without repetition (the
    /// sparsity of its Jacobians). Panics if `link` is out of range.
    pub fn chain_variables(&self, link: LinkId) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .chain(link)
            .iter()
            .filter_map(|&j| self.joints[j].drive.map(|d| d.variable))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }
    /// The root links (no parent joint).
    pub fn roots(&self) -> Vec<LinkId> {
        (0..self.links.len())
            .filter(|&l| self.links[l].parent_joint.is_none())
            .collect()
    }

    pub(crate) fn check_q_len(&self, len: usize) -> Result<()> {
        if len != self.variables.len() {
            return Err(KinematicsError::Dimension {
                what: "joint vector q",
                expected: self.variables.len().to_string(),
                got: len.to_string(),
            });
        }
        Ok(())
    }
}

#[derive(Clone, Debug)]
struct LinkSpec {
    name: String,
    root_pose: Transform,
    collisions: Vec<Collision>,
}

/// Builds a [`Model`] from links and joints added in any order; all checks
/// happen in [`ModelBuilder::build`].
///
/// Free bodies ([`ModelBuilder::add_free_body`]) and whole models
/// ([`ModelBuilder::add_model`], e.g. robots loaded from URDF, with a name
/// prefix) can be put into one forest, so that every moving body is handled
/// the same way.
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    source: String,
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
}

impl Default for ModelBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl ModelBuilder {
    /// An empty builder; errors name the source `<builder>`.
    pub fn new() -> Self {
        Self::with_source("<builder>")
    }
    /// An empty builder whose errors name `source` (e.g. a file).
    pub fn with_source(source: &str) -> Self {
        ModelBuilder {
            source: source.to_owned(),
            links: Vec::new(),
            joints: Vec::new(),
        }
    }
    /// Adds a link without collision geometry.
    pub fn add_link(&mut self, name: &str) -> &mut Self {
        self.add_link_with(name, Vec::new())
    }
    /// Adds a link with collision elements.
    pub fn add_link_with(&mut self, name: &str, collisions: Vec<Collision>) -> &mut Self {
        self.links.push(LinkSpec {
            name: name.to_owned(),
            root_pose: Transform::identity(),
            collisions,
        });
        self
    }
    /// Adds a collision element to the link named `link` (added before).
    pub fn add_collision(&mut self, link: &str, collision: Collision) -> Result<&mut Self> {
        let spec = self
            .links
            .iter_mut()
            .find(|l| l.name == link)
            .ok_or_else(|| KinematicsError::UnknownLink {
                source_name: self.source.clone(),
                name: link.to_owned(),
            })?;
        spec.collisions.push(collision);
        Ok(self)
    }
    /// Places a root link in the world (it must stay a root).
    pub fn set_root_pose(&mut self, link: &str, pose: Transform) -> Result<&mut Self> {
        let spec = self
            .links
            .iter_mut()
            .find(|l| l.name == link)
            .ok_or_else(|| KinematicsError::UnknownLink {
                source_name: self.source.clone(),
                name: link.to_owned(),
            })?;
        spec.root_pose = pose;
        Ok(self)
    }
    /// Adds a joint (its links may be added before or after).
    pub fn add_joint(&mut self, joint: JointSpec) -> &mut Self {
        self.joints.push(joint);
        self
    }

    /// Adds a free body `name` under the link `parent` (e.g. a `world`
    /// root): six variables `name.x, name.y, name.z, name.roll, name.pitch,
    /// name.yaw` (in this order in `q`), the chain `parent -> prismatic x ->
    /// prismatic y -> prismatic z -> revolute z (yaw) -> revolute y (pitch)
    /// -> revolute x (roll) -> name`, all origins identity, so the body's
    /// pose is `(x, y, z)` and `R = Rz(yaw) Ry(pitch) Rx(roll)`. The
    /// intermediate links are named `name/x`, `name/y`, `name/z`,
    /// `name/yaw`, `name/pitch`; the body link `name` carries `collisions`.
    /// No limits.
    pub fn add_free_body(
        &mut self,
        name: &str,
        parent: &str,
        collisions: Vec<Collision>,
    ) -> &mut Self {
        let l = |s: &str| format!("{name}/{s}");
        let j = |s: &str| format!("{name}.{s}");
        for s in ["x", "y", "z", "yaw", "pitch"] {
            self.add_link(&l(s));
        }
        self.add_link_with(name, collisions);
        let id = Transform::identity();
        let (px, py, pz, pyaw, ppitch) = (l("x"), l("y"), l("z"), l("yaw"), l("pitch"));
        let none = Limits::NONE;
        self.add_joint(JointSpec::prismatic(
            &j("x"),
            parent,
            &px,
            id,
            Vector3::x(),
            none,
        ));
        self.add_joint(JointSpec::prismatic(
            &j("y"),
            &px,
            &py,
            id,
            Vector3::y(),
            none,
        ));
        self.add_joint(JointSpec::prismatic(
            &j("z"),
            &py,
            &pz,
            id,
            Vector3::z(),
            none,
        ));
        // Variables follow the order of the joints: roll, pitch, yaw.
        self.add_joint(JointSpec::continuous(
            &j("roll"),
            &ppitch,
            name,
            id,
            Vector3::x(),
        ));
        self.add_joint(JointSpec::continuous(
            &j("pitch"),
            &pyaw,
            &ppitch,
            id,
            Vector3::y(),
        ));
        self.add_joint(JointSpec::continuous(
            &j("yaw"),
            &pz,
            &pyaw,
            id,
            Vector3::z(),
        ));
        self
    }

    /// Adds every link and joint of `model`, names prefixed with `prefix`
    /// (mimic references too), its roots placed at `world_pose * root_pose`.
    /// Its variables keep their order and follow the ones added before.
    pub fn add_model(&mut self, model: &Model, prefix: &str, world_pose: Transform) -> &mut Self {
        for link in &model.links {
            self.links.push(LinkSpec {
                name: format!("{prefix}{}", link.name),
                root_pose: world_pose.compose(&link.root_pose),
                collisions: link.collisions.clone(),
            });
        }
        for joint in &model.joints {
            let actuation = match (joint.is_mimic, joint.drive) {
                (true, Some(d)) => {
                    let master = &model.variables[d.variable].name;
                    Actuation::Mimic {
                        joint: format!("{prefix}{master}"),
                        multiplier: d.multiplier,
                        offset: d.offset,
                    }
                }
                _ => Actuation::Own,
            };
            self.joints.push(JointSpec {
                name: format!("{prefix}{}", joint.name),
                kind: joint.kind,
                parent: format!("{prefix}{}", model.links[joint.parent].name),
                child: format!("{prefix}{}", model.links[joint.child].name),
                origin: joint.origin,
                axis: joint.axis,
                limits: joint.limits,
                actuation,
            });
        }
        self
    }

    /// Checks and builds the model (any number of roots).
    pub fn build(self) -> Result<Model> {
        self.build_impl(false)
    }

    /// Like [`ModelBuilder::build`], but a model needs exactly one root (as
    /// a URDF does).
    pub fn build_single_root(self) -> Result<Model> {
        self.build_impl(true)
    }

    fn build_impl(self, single_root: bool) -> Result<Model> {
        let link_by_spec_name = self.link_index()?;
        let joint_by_name = self.joint_index()?;
        let tree = self.topology(&link_by_spec_name)?;
        let roots = tree.roots();
        if single_root && roots.len() != 1 {
            return Err(self.root_count_error(&roots));
        }
        let order = self.depth_first_order(&tree, &roots)?;
        let (variables, own_drives) = self.own_variables();
        let drives = self.mimic_drives(&joint_by_name, own_drives)?;
        let (links, joints, axis_class) = self.sorted(&tree, &order, &drives);
        let (chain_start, chain_joints) = moving_chains(&links, &joints);
        let link_by_name = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.clone(), i))
            .collect();
        Ok(Model {
            source: self.source,
            links,
            joints,
            variables,
            axis_class,
            chain_start,
            chain_joints,
            link_by_name,
            joint_by_name,
        })
    }

    /// Checks that link names are unique and that the links' poses are
    /// finite; returns each link's index (as added) by name.
    fn link_index(&self) -> Result<HashMap<&str, usize>> {
        let src = &self.source;
        let mut link_by_name: HashMap<&str, usize> = HashMap::new();
        for (i, l) in self.links.iter().enumerate() {
            if link_by_name.insert(l.name.as_str(), i).is_some() {
                return Err(KinematicsError::Duplicate {
                    source_name: src.clone(),
                    what: "link",
                    name: l.name.clone(),
                });
            }
            // A non-finite origin would make the polytopes NaN (and the
            // rotation's orthonormalization never converge).
            if !is_finite(&l.root_pose) {
                return Err(KinematicsError::BadShape {
                    source_name: src.clone(),
                    link: l.name.clone(),
                    reason: "the root pose is not finite".to_owned(),
                });
            }
            if let Some(c) = l.collisions.iter().find(|c| !is_finite(&c.origin)) {
                return Err(KinematicsError::BadShape {
                    source_name: src.clone(),
                    link: l.name.clone(),
                    reason: format!(
                        "the origin of collision element {} is not finite",
                        c.name.as_deref().unwrap_or("(unnamed)")
                    ),
                });
            }
        }
        Ok(link_by_name)
    }

    /// Checks that joint names are unique; returns each joint by name.
    fn joint_index(&self) -> Result<HashMap<String, JointId>> {
        let mut joint_by_name: HashMap<String, JointId> = HashMap::new();
        for (i, j) in self.joints.iter().enumerate() {
            if joint_by_name.insert(j.name.clone(), i).is_some() {
                return Err(KinematicsError::Duplicate {
                    source_name: self.source.clone(),
                    what: "joint",
                    name: j.name.clone(),
                });
            }
        }
        Ok(joint_by_name)
    }

    /// Each joint's parent and child link (by `link_by_name`, the links as
    /// added), checking that every link has at most one parent joint and
    /// that each joint's own description is valid ([`check_joint`]).
    fn topology(&self, link_by_name: &HashMap<&str, usize>) -> Result<Topology> {
        let src = &self.source;
        let mut parent_joint: Vec<Option<JointId>> = vec![None; self.links.len()];
        let mut parent_of_joint = Vec::with_capacity(self.joints.len());
        let mut child_of_joint = Vec::with_capacity(self.joints.len());
        for (ji, j) in self.joints.iter().enumerate() {
            let find = |name: &str, role: &'static str| {
                link_by_name
                    .get(name)
                    .copied()
                    .ok_or_else(|| KinematicsError::MissingLink {
                        source_name: src.clone(),
                        joint: j.name.clone(),
                        role,
                        link: name.to_owned(),
                    })
            };
            let p = find(&j.parent, "parent")?;
            let c = find(&j.child, "child")?;
            if let Some(prev) = parent_joint[c] {
                return Err(KinematicsError::TwoParents {
                    source_name: src.clone(),
                    link: j.child.clone(),
                    first: self.joints[prev].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[c] = Some(ji);
            parent_of_joint.push(p);
            child_of_joint.push(c);
            check_joint(src, j)?;
        }
        Ok(Topology {
            parent_joint,
            parent_of_joint,
            child_of_joint,
        })
    }

    /// The error of a model that needs one root and has `roots`: a cycle
    /// when there is none (every link then has a parent), else the roots.
    fn root_count_error(&self, roots: &[usize]) -> KinematicsError {
        let src = self.source.clone();
        if let (true, Some(j)) = (roots.is_empty(), self.joints.first()) {
            return KinematicsError::Cycle {
                source_name: src,
                link: j.child.clone(),
                joint: j.name.clone(),
            };
        }
        KinematicsError::RootCount {
            source_name: src,
            roots: roots.iter().map(|&l| self.links[l].name.clone()).collect(),
        }
    }

    /// The links (as added) in depth-first order from `roots`, each link's
    /// children in joint order; an error naming a link on a cycle when some
    /// link is not reached.
    fn depth_first_order(&self, tree: &Topology, roots: &[usize]) -> Result<Vec<usize>> {
        let n_links = self.links.len();
        let mut children: Vec<Vec<JointId>> = vec![Vec::new(); n_links];
        for (ji, &p) in tree.parent_of_joint.iter().enumerate() {
            children[p].push(ji);
        }
        let mut order: Vec<usize> = Vec::with_capacity(n_links);
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        while let Some(l) = stack.pop() {
            order.push(l);
            for &ji in children[l].iter().rev() {
                stack.push(tree.child_of_joint[ji]);
            }
        }
        if order.len() == n_links {
            return Ok(order);
        }
        // Links not reached from a root lie on (or hang from) a cycle. Walk
        // up from an unreached link until a link repeats: that one is on it.
        let mut reached = vec![false; n_links];
        for &l in &order {
            reached[l] = true;
        }
        let start = (0..n_links).find(|&l| !reached[l]).unwrap_or(0);
        let mut seen = vec![false; n_links];
        let mut l = start;
        while !seen[l] {
            seen[l] = true;
            match tree.parent_joint[l] {
                Some(ji) => l = tree.parent_of_joint[ji],
                None => break,
            }
        }
        let joint = tree.parent_joint[l]
            .map(|ji| self.joints[ji].name.clone())
            .unwrap_or_default();
        Err(KinematicsError::Cycle {
            source_name: self.source.clone(),
            link: self.links[l].name.clone(),
            joint,
        })
    }

    /// One variable per moving joint of its own, in joint order (limits
    /// infinite for a continuous joint), and the drives of those joints
    /// (`None` for the others).
    fn own_variables(&self) -> (Vec<Variable>, Vec<Option<Drive>>) {
        let mut variables = Vec::new();
        let mut drives: Vec<Option<Drive>> = vec![None; self.joints.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            if j.kind.is_moving() && j.actuation == Actuation::Own {
                let (lower, upper) = if j.kind == JointKind::Continuous {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    (j.limits.lower, j.limits.upper)
                };
                drives[ji] = Some(Drive {
                    variable: variables.len(),
                    multiplier: 1.0,
                    offset: 0.0,
                });
                variables.push(Variable {
                    name: j.name.clone(),
                    joint: ji,
                    lower,
                    upper,
                    velocity: j.limits.velocity,
                });
            }
        }
        (variables, drives)
    }

    /// `drives` (those of the joints of their own) with the drives of the
    /// mimic joints added: each follows its chain of mimics to a joint of
    /// its own, composing `theta = multiplier * theta_master + offset`.
    fn mimic_drives(
        &self,
        joint_by_name: &HashMap<String, JointId>,
        mut drives: Vec<Option<Drive>>,
    ) -> Result<Vec<Option<Drive>>> {
        for (ji, j) in self.joints.iter().enumerate() {
            if !j.kind.is_moving() {
                continue;
            }
            let Actuation::Mimic { .. } = j.actuation else {
                continue;
            };
            let (mut mult, mut off) = (1.0, 0.0);
            let mut cur = ji;
            let mut steps = 0;
            while let Actuation::Mimic {
                joint: ref master,
                multiplier,
                offset,
            } = self.joints[cur].actuation
            {
                // theta_cur = multiplier * theta_master + offset.
                off += mult * offset;
                mult *= multiplier;
                let bad = |reason| KinematicsError::BadMimic {
                    source_name: self.source.clone(),
                    joint: j.name.clone(),
                    master: master.clone(),
                    reason,
                };
                let Some(&m) = joint_by_name.get(master) else {
                    return Err(bad("there is no joint of that name"));
                };
                if !self.joints[m].kind.is_moving() {
                    return Err(bad("that joint is fixed"));
                }
                steps += 1;
                if steps > self.joints.len() {
                    return Err(bad("the mimic relations form a cycle"));
                }
                cur = m;
            }
            let d = drives[cur].expect("a joint of its own has a variable");
            drives[ji] = Some(Drive {
                variable: d.variable,
                multiplier: mult,
                offset: off,
            });
        }
        Ok(drives)
    }

    /// The links in `order` and the joints (in the order they were added)
    /// with the links' new indices, and each joint's axis class.
    fn sorted(
        &self,
        tree: &Topology,
        order: &[usize],
        drives: &[Option<Drive>],
    ) -> (Vec<Link>, Vec<Joint>, Vec<AxisClass>) {
        let mut new_index = vec![0usize; self.links.len()];
        for (i, &l) in order.iter().enumerate() {
            new_index[l] = i;
        }
        let links = order
            .iter()
            .map(|&l| {
                let spec = &self.links[l];
                let parent_joint = tree.parent_joint[l];
                Link {
                    name: spec.name.clone(),
                    parent_joint,
                    parent: parent_joint.map(|ji| new_index[tree.parent_of_joint[ji]]),
                    root_pose: spec.root_pose,
                    collisions: spec.collisions.clone(),
                }
            })
            .collect();
        let mut joints = Vec::with_capacity(self.joints.len());
        let mut axis_class = Vec::with_capacity(self.joints.len());
        for (ji, j) in self.joints.iter().enumerate() {
            let axis = if j.kind.is_moving() {
                j.axis.normalize()
            } else {
                Vector3::z()
            };
            axis_class.push(classify_axis(&axis));
            joints.push(Joint {
                name: j.name.clone(),
                kind: j.kind,
                parent: new_index[tree.parent_of_joint[ji]],
                child: new_index[tree.child_of_joint[ji]],
                origin: j.origin,
                axis,
                drive: drives[ji],
                limits: j.limits,
                is_mimic: j.kind.is_moving() && j.actuation != Actuation::Own,
            });
        }
        (links, joints, axis_class)
    }
}

/// A builder's tree in the indices of its links and joints as they were
/// added (before the links are sorted).
struct Topology {
    /// Each link's parent joint (`None` for a root).
    parent_joint: Vec<Option<JointId>>,
    /// Each joint's parent link.
    parent_of_joint: Vec<usize>,
    /// Each joint's child link.
    child_of_joint: Vec<usize>,
}

impl Topology {
    /// The links without a parent joint.
    fn roots(&self) -> Vec<usize> {
        (0..self.parent_joint.len())
            .filter(|&l| self.parent_joint[l].is_none())
            .collect()
    }
}

/// Every link's moving joints from its root to it, root first, in one
/// list: link `l`'s are `chain_joints[chain_start[l]..chain_start[l + 1]]`
/// (`links` in topological order, so a parent's chain is there first).
fn moving_chains(links: &[Link], joints: &[Joint]) -> (Vec<usize>, Vec<JointId>) {
    let mut chain_start = Vec::with_capacity(links.len() + 1);
    let mut chain_joints = Vec::new();
    for link in links {
        let start = chain_joints.len();
        chain_start.push(start);
        if let Some(ji) = link.parent_joint {
            // The parent comes before this link, so its chain ends where the
            // link after it starts (this link's `start` when the parent is
            // the link just before).
            let p = joints[ji].parent;
            chain_joints.extend_from_within(chain_start[p]..chain_start[p + 1]);
            if joints[ji].kind.is_moving() {
                chain_joints.push(ji);
            }
        }
    }
    chain_start.push(chain_joints.len());
    (chain_start, chain_joints)
}

/// Every number of `t` is finite.
fn is_finite(t: &Transform) -> bool {
    t.rotation
        .iter()
        .chain(t.translation.iter())
        .all(|v| v.is_finite())
}

fn check_joint(src: &str, j: &JointSpec) -> Result<()> {
    let bad = |reason: String| KinematicsError::BadJoint {
        source_name: src.to_owned(),
        joint: j.name.clone(),
        reason,
    };
    if !is_finite(&j.origin) {
        return Err(bad("the origin is not finite".to_owned()));
    }
    if j.kind.is_moving() {
        let n = j.axis.norm();
        if !n.is_finite() || n < 1e-12 {
            return Err(bad(format!(
                "the axis ({}, {}, {}) of a {} joint must be a non-zero vector",
                j.axis.x,
                j.axis.y,
                j.axis.z,
                j.kind.as_str()
            )));
        }
        if j.actuation == Actuation::Own
            && j.kind != JointKind::Continuous
            && (j.limits.lower.is_nan()
                || j.limits.upper.is_nan()
                || j.limits.lower > j.limits.upper)
        {
            return Err(bad(format!(
                "the lower limit {} is above the upper limit {}",
                j.limits.lower, j.limits.upper
            )));
        }
        if let Actuation::Mimic {
            multiplier, offset, ..
        } = j.actuation
        {
            if !(multiplier.is_finite() && offset.is_finite()) {
                return Err(bad(
                    "the mimic multiplier and offset must be finite".to_owned()
                ));
            }
        }
    }
    Ok(())
}

fn classify_axis(axis: &Vector3<f64>) -> AxisClass {
    for i in 0..3 {
        let others = (0..3).filter(|&k| k != i).all(|k| axis[k] == 0.0);
        if others && axis[i].abs() == 1.0 {
            return AxisClass::Canonical(i, axis[i]);
        }
    }
    AxisClass::General
}

impl Model {
    /// The polytopes of the collision elements of `link`, in the link frame
    /// (see [`Collision::to_polytope`]).
    pub fn link_polytopes(&self, link: LinkId) -> Result<Vec<mott_geometry::Polytope>> {
        let l = self
            .links
            .get(link)
            .ok_or_else(|| KinematicsError::Dimension {
                what: "link id",
                expected: format!("< {}", self.links.len()),
                got: link.to_string(),
            })?;
        l.collisions
            .iter()
            .map(|c| {
                c.to_polytope().map_err(|e| KinematicsError::Polytope {
                    source_name: self.source.clone(),
                    link: l.name.clone(),
                    message: e.to_string(),
                })
            })
            .collect()
    }
}
