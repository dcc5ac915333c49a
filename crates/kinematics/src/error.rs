//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong when loading or querying a kinematic model.
///
/// Every message names the source (a URDF file, or `<builder>` for a tree
/// built in code) and the element (link or joint name) it is about.
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The XML is malformed or is not a URDF document urdf-rs understands.
    #[error("malformed URDF {source_name}: {message}")]
    Xml {
        /// The file (or `<string>`).
        source_name: String,
        /// What urdf-rs reported.
        message: String,
    },
    /// A joint type this crate does not model (floating, planar, spherical).
    #[error(
        "{source_name}: joint `{joint}` has type `{kind}`, which is not supported (supported: revolute, continuous, prismatic, fixed; model a free body with ModelBuilder::add_free_body)"
    )]
    UnsupportedJoint {
        /// The file.
        source_name: String,
        /// The joint.
        joint: String,
        /// Its type as written.
        kind: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("{source_name}: joint `{joint}` names {role} link `{link}`, which does not exist")]
    MissingLink {
        /// The file.
        source_name: String,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// Two links, or two joints, with the same name.
    #[error("{source_name}: two {what}s are named `{name}`")]
    Duplicate {
        /// The file.
        source_name: String,
        /// `link` or `joint`.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A link is the child of two joints.
    #[error("{source_name}: link `{link}` is the child of two joints, `{first}` and `{second}`")]
    TwoParents {
        /// The file.
        source_name: String,
        /// The link.
        link: String,
        /// One joint.
        first: String,
        /// The other joint.
        second: String,
    },
    /// The joints form a cycle.
    #[error("{source_name}: the joints form a cycle through link `{link}` (joint `{joint}`)")]
    Cycle {
        /// The file.
        source_name: String,
        /// A link on the cycle.
        link: String,
        /// A joint on the cycle.
        joint: String,
    },
    /// A URDF must have exactly one root link (a link that is no joint's child).
    #[error("{source_name}: expected one root link, found {}: {}", roots.len(), roots.join(", "))]
    RootCount {
        /// The file.
        source_name: String,
        /// The roots found (empty when there is none).
        roots: Vec<String>,
    },
    /// A mimic joint names a joint that does not exist, is fixed, or the mimic
    /// relations form a cycle.
    #[error("{source_name}: joint `{joint}` mimics `{master}`: {reason}")]
    BadMimic {
        /// The file.
        source_name: String,
        /// The mimic joint.
        joint: String,
        /// The joint it names.
        master: String,
        /// Why it cannot be honoured.
        reason: &'static str,
    },
    /// A moving joint with a zero or non-finite axis, or a non-finite origin.
    #[error("{source_name}: joint `{joint}`: {reason}")]
    BadJoint {
        /// The file.
        source_name: String,
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A mesh file named by a link's collision element was not found.
    #[error(
        "{source_name}: link `{link}`: mesh `{uri}` not found (tried: {}); set the package search path (--package-path, or MOTT_PACKAGE_PATH)",
        display_paths(tried)
    )]
    MissingMesh {
        /// The file.
        source_name: String,
        /// The link.
        link: String,
        /// The filename as written in the URDF.
        uri: String,
        /// The paths that were tried.
        tried: Vec<PathBuf>,
    },
    /// A mesh file exists but cannot be used (unknown format, parse error,
    /// no vertices).
    #[error("{source_name}: link `{link}`: mesh {}: {message}", path.display())]
    BadMesh {
        /// The file.
        source_name: String,
        /// The link.
        link: String,
        /// The mesh file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A collision shape with non-positive or non-finite dimensions.
    #[error("{source_name}: link `{link}`: {reason}")]
    BadShape {
        /// The file.
        source_name: String,
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A link name that the model does not have.
    #[error("{source_name}: no link named `{name}`")]
    UnknownLink {
        /// The model's source.
        source_name: String,
        /// The name asked for.
        name: String,
    },
    /// A vector or matrix of the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// The size expected (e.g. `14` or `6x14`).
        expected: String,
        /// The size given.
        got: String,
    },
    /// A collision shape could not be turned into a polytope.
    #[error("{source_name}: link `{link}`: cannot make a polytope: {message}")]
    Polytope {
        /// The model's source.
        source_name: String,
        /// The link.
        link: String,
        /// What the geometry crate reported.
        message: String,
    },
}

fn display_paths(paths: &[PathBuf]) -> String {
    if paths.is_empty() {
        return "nothing".to_owned();
    }
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, KinematicsError>;
