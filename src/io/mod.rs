//! Problem and trajectory files (format 1, `shared/design/problem-format.md`): reading and
//! checking problems (JSON or YAML), writing and reading trajectories, sample tables (CSV).
//!
//! Every error is a one-line [`ProblemError`] that names the JSON path of the offending
//! field, its value and the reason; nothing here panics on file contents. The choices made
//! where the spec is silent are listed in [`validate`]'s module documentation.

mod error;
mod problem_file;
mod robot;
mod samples;
mod sets;
mod subgraph;
mod trajectory_file;
pub mod validate;

pub use error::{FileFormat, OutputError, ProblemError};
pub use problem_file::PROBLEM_FORMAT;
pub use samples::write_samples_csv;
pub use trajectory_file::{
    check_json, read_trajectory_file, read_trajectory_json, write_trajectory_file, write_trajectory_json,
    TRAJECTORY_FORMAT,
};

use crate::trajopt::Problem;
use error::parse_error;
use problem_file::{FormatProbe, ProblemFile};
use std::path::Path;

impl FileFormat {
    /// The format a file name implies: `.json` → JSON, `.yaml`/`.yml` → YAML (any case),
    /// `None` for other extensions.
    pub fn from_path(path: &Path) -> Option<FileFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "json" => Some(FileFormat::Json),
            "yaml" | "yml" => Some(FileFormat::Yaml),
            _ => None,
        }
    }

    /// Guess from the contents: JSON if the first non-blank character is `{`, else YAML.
    pub fn sniff(text: &str) -> FileFormat {
        if text.trim_start().starts_with('{') {
            FileFormat::Json
        } else {
            FileFormat::Yaml
        }
    }
}

/// Parses `text` into a raw file structure with JSON-path error reporting.
fn parse_raw<T: serde::de::DeserializeOwned>(text: &str, format: FileFormat) -> Result<T, ProblemError> {
    match format {
        FileFormat::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            let v: T = serde_path_to_error::deserialize(&mut de)
                .map_err(|e| parse_error(format, e.path().to_string(), e.inner()))?;
            de.end().map_err(|e| parse_error(format, ".".to_string(), &e))?;
            Ok(v)
        }
        FileFormat::Yaml => {
            let de = serde_yaml_ng::Deserializer::from_str(text);
            serde_path_to_error::deserialize(de)
                .map_err(|e| parse_error(format, e.path().to_string(), e.inner()))
        }
    }
}

/// Deepest nesting of `[`/`{` accepted (problem files need fewer than 10 levels); deeper input
/// is refused before parsing, since the YAML parser's time grows with the square of the depth.
pub const MAX_NESTING: usize = 64;

fn check_nesting(text: &str) -> Result<(), ProblemError> {
    let (mut depth, mut deepest) = (0usize, 0usize);
    for c in text.bytes() {
        match c {
            b'[' | b'{' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if deepest > MAX_NESTING {
            return Err(ProblemError::invalid(
                ".",
                format!("brackets nested deeper than {MAX_NESTING} levels; not a problem file"),
            ));
        }
    }
    Ok(())
}

/// Parses and checks a problem given as text in `format`.
pub fn parse_problem_str(text: &str, format: FileFormat) -> Result<Problem, ProblemError> {
    parse_problem_in(text, format, None)
}

/// [`parse_problem_str`] with relative paths (the `robot` section's files) resolved against
/// `base` (the current directory when none).
pub fn parse_problem_in(
    text: &str,
    format: FileFormat,
    base: Option<&Path>,
) -> Result<Problem, ProblemError> {
    check_nesting(text)?;
    if let Ok(FormatProbe { format: Some(found) }) = parse_raw::<FormatProbe>(text, format) {
        if found != PROBLEM_FORMAT {
            return Err(ProblemError::Format { found, expected: PROBLEM_FORMAT });
        }
    }
    let file: ProblemFile = parse_raw(text, format)?;
    validate::to_problem(&file, base)
}

/// Reads and checks a problem file; the extension picks the syntax (`.json`, `.yaml`, `.yml`),
/// other names are sniffed ([`FileFormat::sniff`]).
pub fn read_problem_file(path: &Path) -> Result<Problem, ProblemError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ProblemError::Read { file: path.display().to_string(), message: e.to_string() })?;
    let format = FileFormat::from_path(path).unwrap_or_else(|| FileFormat::sniff(&text));
    parse_problem_in(&text, format, path.parent())
}

#[cfg(test)]
mod tests;
