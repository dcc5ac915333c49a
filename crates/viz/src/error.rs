//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong while reading a report or drawing it.
///
/// No function of this crate panics on bad input: a malformed report, an
/// unwritable directory or a failed drawing call all end up here.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// Reading or writing a file failed.
    #[error("{action} {path}: {source}")]
    Io {
        /// `"reading"`, `"writing"`, `"creating directory"`.
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The report is not valid JSON or does not match the schema.
    #[error("{source_name}: bad report JSON: {message}")]
    Json {
        /// Where the text came from (a path or `"<string>"`).
        source_name: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// serde_json's message (it names the line and column too).
        message: String,
    },
    /// The report parsed but is inconsistent (a face index out of range,
    /// a body with the wrong number of poses, a non-finite vertex, ...).
    #[error("invalid report: {0}")]
    InvalidReport(String),
    /// Meshing a smoothed set failed (the polytope or the smoothing could
    /// not be built).
    #[error("smoothed set of body '{body}': {message}")]
    Smoothing {
        /// The body's name.
        body: String,
        /// What failed.
        message: String,
    },
    /// A drawing or encoding call failed.
    #[error("rendering {artifact}: {message}")]
    Render {
        /// `"filmstrip.png"`, `"convergence.png"`, `"viewer.html"`.
        artifact: &'static str,
        /// What failed.
        message: String,
    },
}

impl VizError {
    /// A [`VizError::Render`] from anything printable.
    pub(crate) fn render(artifact: &'static str, e: impl std::fmt::Display) -> Self {
        VizError::Render {
            artifact,
            message: e.to_string(),
        }
    }

    /// A [`VizError::Json`] from a serde_json error.
    pub(crate) fn json(source_name: impl Into<String>, e: &serde_json::Error) -> Self {
        VizError::Json {
            source_name: source_name.into(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        }
    }
}

/// The crate's result type.
pub type Result<T, E = VizError> = std::result::Result<T, E>;
