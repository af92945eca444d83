//! Errors of the geometry layer.

use thiserror::Error;

/// What went wrong in a geometric construction or query; every variant names the
/// offending value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    /// Two objects (or a shape and its data) disagree in size.
    #[error("dimension mismatch: expected {expected}, found {found}")]
    DimensionMismatch {
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A set of dimension 0 was given.
    #[error("dimension 0 is not supported")]
    ZeroDimension,
    /// A vector entry is NaN or infinite.
    #[error("{what}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which vector (`"b"`, `"lb"`, `"x"`, `"vertex 3"`, …).
        what: &'static str,
        /// Entry index.
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// A matrix entry is NaN or infinite.
    #[error("{what}[{row}, {col}] = {value} is not finite")]
    NonFiniteEntry {
        /// Which matrix (`"A"`).
        what: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The bad value.
        value: f64,
    },
    /// A vertex has a NaN or infinite coordinate.
    #[error("vertex {vertex}, coordinate {index} = {value} is not finite")]
    NonFiniteVertex {
        /// Vertex index.
        vertex: usize,
        /// Coordinate index.
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// A box has a lower bound above its upper bound.
    #[error("lb[{index}]={lb} > ub[{index}]={ub}")]
    BoundsSwapped {
        /// Coordinate index.
        index: usize,
        /// Lower bound given.
        lb: f64,
        /// Upper bound given.
        ub: f64,
    },
    /// A tolerance is negative or not finite.
    #[error("tolerance {value} must be finite and nonnegative")]
    InvalidTolerance {
        /// The tolerance given.
        value: f64,
    },
    /// The operation needs a nonempty set.
    #[error("the set is empty")]
    Empty,
    /// The operation needs a bounded set.
    #[error("the set is unbounded {what}")]
    Unbounded {
        /// Where it is unbounded (e.g. `"above along axis 2"`).
        what: String,
    },
    /// A V-polytope without vertices.
    #[error("a V-polytope needs at least {needed} vertex, found {found}")]
    TooFewVertices {
        /// Vertices needed.
        needed: usize,
        /// Vertices given.
        found: usize,
    },
    /// The input is valid but this operation does not handle it.
    #[error("unsupported: {what}")]
    Unsupported {
        /// What is not supported, with the offending value.
        what: String,
    },
    /// The convex hull construction lost consistency (numerically degenerate input).
    #[error("convex hull failed: {detail}")]
    Hull {
        /// What was inconsistent.
        detail: String,
    },
    /// A linear program did not solve.
    #[error("LP for {what} failed: {detail}")]
    Solver {
        /// Which query's LP.
        what: &'static str,
        /// Solver status and context.
        detail: String,
    },
}
