//! Errors of reading problem and trajectory files, and of writing outputs.
//!
//! Every `Display` is one line that starts with the JSON path of the offending field
//! (`subgraphs[1].regions[3]: lb[0]=1 > ub[0]=0`), then names the value and the reason.

use crate::geometry::GeometryError;
use std::fmt;
use thiserror::Error;

/// The syntax of a problem or trajectory file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// JSON (`.json`).
    Json,
    /// YAML with the same structure (`.yaml`, `.yml`).
    Yaml,
}

impl fmt::Display for FileFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileFormat::Json => "JSON",
            FileFormat::Yaml => "YAML",
        })
    }
}

/// Why a problem (or trajectory) file could not be turned into a valid value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProblemError {
    /// The file could not be read.
    #[error("cannot read {file}: {message}")]
    Read {
        /// The file.
        file: String,
        /// The operating system's reason.
        message: String,
    },
    /// Malformed text, a wrong type, an unknown or missing key, or a non-finite number.
    #[error("{}: {message}", parse_location(*.format, .path))]
    Parse {
        /// JSON or YAML.
        format: FileFormat,
        /// JSON path of the failing value (`.` at the top level).
        path: String,
        /// The parser's reason, with line and column.
        message: String,
    },
    /// The `"format"` key names another format or version.
    #[error("format: `{found}` is not supported, expected `{expected}`")]
    Format {
        /// The format string given.
        found: String,
        /// The format string required.
        expected: &'static str,
    },
    /// A vector or matrix row has the wrong length.
    #[error("{path}: has {found} entries, expected {expected} ({what})")]
    Dimension {
        /// JSON path of the vector.
        path: String,
        /// Length required.
        expected: usize,
        /// Length given.
        found: usize,
        /// What fixes the required length (`"dimension"`, `"rows of A"`).
        what: &'static str,
    },
    /// A name that refers to no subgraph.
    #[error("{path}: unknown subgraph `{name}` (known: {known})")]
    UnknownSubgraph {
        /// JSON path of the name.
        path: String,
        /// The name given.
        name: String,
        /// The subgraph names of the problem, comma-separated.
        known: String,
    },
    /// A value that parses but is not allowed (out of range, inconsistent, empty set, …).
    #[error("{path}: {reason}")]
    Invalid {
        /// JSON path of the offending field or object.
        path: String,
        /// The value and why it is rejected.
        reason: String,
    },
    /// A convex set that the geometry layer rejects.
    #[error("{path}: {source}")]
    Geometry {
        /// JSON path of the set.
        path: String,
        /// The geometry layer's reason.
        source: GeometryError,
    },
}

impl ProblemError {
    /// An [`ProblemError::Invalid`] at `path`.
    pub fn invalid(path: impl Into<String>, reason: impl Into<String>) -> Self {
        ProblemError::Invalid { path: path.into(), reason: one_line(&reason.into()) }
    }

    /// The JSON path the error points at (empty for [`ProblemError::Read`]).
    pub fn path(&self) -> &str {
        match self {
            ProblemError::Read { .. } => "",
            ProblemError::Format { .. } => "format",
            ProblemError::Parse { path, .. }
            | ProblemError::Dimension { path, .. }
            | ProblemError::UnknownSubgraph { path, .. }
            | ProblemError::Invalid { path, .. }
            | ProblemError::Geometry { path, .. } => path,
        }
    }
}

/// Errors of writing trajectory files and sample tables.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The sampling step is not a positive finite number.
    #[error("dt: {dt} must be finite and > 0")]
    InvalidStep {
        /// The step given, seconds.
        dt: f64,
    },
    /// A file could not be written.
    #[error("cannot write {file}: {message}")]
    Write {
        /// The file.
        file: String,
        /// The operating system's reason.
        message: String,
    },
    /// The output stream failed.
    #[error("cannot write samples: {0}")]
    Io(#[from] std::io::Error),
}

/// `path` for errors below the top level; the format name at the top.
fn parse_location(format: FileFormat, path: &str) -> String {
    if path.is_empty() || path == "." || path == "?" {
        format.to_string()
    } else {
        path.to_string()
    }
}

/// `s` with line breaks replaced by spaces, so that every message stays on one line.
pub(crate) fn one_line(s: &str) -> String {
    if s.contains(['\n', '\r']) {
        s.split(['\n', '\r']).filter(|p| !p.is_empty()).collect::<Vec<_>>().join(" ")
    } else {
        s.to_string()
    }
}

/// Turns a `serde_path_to_error` failure into [`ProblemError::Parse`], dropping the
/// parser's own path prefix (serde_yaml_ng repeats it) so the path is named once.
pub(crate) fn parse_error(format: FileFormat, path: String, inner: &dyn fmt::Display) -> ProblemError {
    let mut message = one_line(&inner.to_string());
    if let Some(idx) = message.find(": ") {
        let head = &message[..idx];
        if !head.is_empty() && !head.contains(' ') && path.starts_with(head) {
            message = message[idx + 2..].to_string();
        }
    }
    ProblemError::Parse { format, path, message }
}
