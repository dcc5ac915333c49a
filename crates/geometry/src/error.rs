//! The one error type of the crate.
//!
//! Every fallible function of `mott-geometry` returns
//! [`GeometryError`]. Its messages say which check failed and, where the
//! caller gave one, on which body or pair (see [`GeometryError::context`]).

use thiserror::Error;

/// Everything that can go wrong in `mott-geometry`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    /// An input number is NaN or infinite.
    #[error("non-finite input: {what} is {value}")]
    NonFinite {
        /// Which input (for example `"b[3]"` or `"vertex 2"`).
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A coordinate or a plane's distance from the origin is beyond
    /// [`crate::MAX_COORDINATE`] (metres): the tolerances of the vertex
    /// enumeration and the hull are not meant for it.
    #[error("{what} is {value:e}, outside the supported range |x| <= {limit:e} m")]
    OutOfRange {
        /// Which input (for example `"point 2 coordinate 0"`).
        what: String,
        /// The offending value.
        value: f64,
        /// The limit, [`crate::MAX_COORDINATE`].
        limit: f64,
    },
    /// The numbers of rows of `A` and `b` differ, or similar.
    #[error("size mismatch: {what}")]
    SizeMismatch {
        /// What does not match.
        what: String,
    },
    /// A half-space row has a (numerically) zero normal.
    #[error("half-space row {row} has a zero normal (norm {norm:e})")]
    ZeroRow {
        /// Row index in the input.
        row: usize,
        /// Norm of the row.
        norm: f64,
    },
    /// Two half-space rows are the same plane.
    #[error("half-space rows {first} and {second} are the same plane (duplicated row)")]
    DuplicateRow {
        /// The first row index in the input.
        first: usize,
        /// The second row index in the input.
        second: usize,
    },
    /// The half-spaces do not bound a finite set.
    #[error("polytope is unbounded: it extends to infinity along direction {direction:?}")]
    Unbounded {
        /// A recession direction of the set.
        direction: [f64; 3],
    },
    /// The half-spaces have no common point.
    #[error("polytope is empty: the half-spaces have no common point")]
    Empty,
    /// The set is not full-dimensional.
    #[error("polytope is flat: its vertices span only {dimension} dimension(s), not 3")]
    Flat {
        /// The affine dimension of the set.
        dimension: usize,
    },
    /// Too few points for a convex hull.
    #[error("too few points for a 3-d convex hull: {count} (need at least 4)")]
    TooFewPoints {
        /// How many points were given.
        count: usize,
    },
    /// A parameter is out of its range.
    #[error("invalid parameter: {what}")]
    InvalidParameter {
        /// What is wrong.
        what: String,
    },
    /// The smoothed set of a polytope has no interior point.
    #[error(
        "smoothed set is empty: {smoothing} smoothing at rho {rho} has min g = {min_value:.3e} > 0 \
         (thin hull with many facets: raise rho or use the other smoothing)"
    )]
    EmptySmoothedSet {
        /// Name of the smoothing.
        smoothing: &'static str,
        /// The exponent.
        rho: u32,
        /// The minimum over the polytope of the normalized `g` (positive: empty).
        min_value: f64,
    },
    /// A linear program failed.
    #[error("linear program failed: {what}: {status}")]
    Lp {
        /// Which LP.
        what: String,
        /// The solver status.
        status: String,
    },
    /// A numerical solver did not converge.
    #[error("{solver} did not converge: {reason}")]
    NoConvergence {
        /// Which solver.
        solver: &'static str,
        /// Why it stopped.
        reason: String,
    },
    /// The exact distance query (parry) failed.
    #[error("exact distance query failed: {0}")]
    ExactDistance(String),
    /// A scene file could not be read or parsed.
    #[error("scene file: {0}")]
    Scene(String),
    /// A program-crate error while building or solving a MOTT program.
    #[error("mathematical program: {0}")]
    Program(String),
    /// Another error, located: which body or pair it concerns.
    #[error("{location}: {source}")]
    Context {
        /// Where (for example `"pair 17, body j"`).
        location: String,
        /// The underlying error.
        source: Box<GeometryError>,
    },
}

impl GeometryError {
    /// Wraps this error with a location (body, pair, file...).
    pub fn context(self, location: impl Into<String>) -> Self {
        GeometryError::Context {
            location: location.into(),
            source: Box::new(self),
        }
    }

    /// The innermost error, without its locations.
    pub fn root(&self) -> &GeometryError {
        match self {
            GeometryError::Context { source, .. } => source.root(),
            e => e,
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, GeometryError>;

/// Checks that a number is finite, naming it in the error.
/// `Err(OutOfRange)` when `|value| > MAX_COORDINATE`.
pub(crate) fn check_range(what: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.abs() <= crate::MAX_COORDINATE {
        Ok(())
    } else {
        Err(GeometryError::OutOfRange {
            what: what(),
            value,
            limit: crate::MAX_COORDINATE,
        })
    }
}

pub(crate) fn check_finite(what: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(GeometryError::NonFinite {
            what: what(),
            value,
        })
    }
}
