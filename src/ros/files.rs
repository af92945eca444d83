//! Reading the node's data files (configuration, regions): one error type that names the
//! file and, for bad content, the field.

use serde::de::DeserializeOwned;
use std::path::Path;
use thiserror::Error;

/// Why a data file cannot be used.
#[derive(Debug, Error)]
pub enum FileError {
    /// Unreadable.
    #[error("{path}: {why}")]
    Read {
        /// File.
        path: String,
        /// Why.
        why: String,
    },
    /// Readable but invalid.
    #[error("{path}: {field}: {why}")]
    Invalid {
        /// File.
        path: String,
        /// Path of the bad field (e.g. `regions[0].A`).
        field: String,
        /// Why.
        why: String,
    },
}

impl FileError {
    /// A bad `field` of the file at `path`.
    pub fn invalid(path: &Path, field: impl Into<String>, why: impl Into<String>) -> Self {
        FileError::Invalid { path: path.display().to_string(), field: field.into(), why: why.into() }
    }
}

fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path)
        .map_err(|e| FileError::Read { path: path.display().to_string(), why: e.to_string() })
}

fn parse_error<E: std::fmt::Display>(path: &Path, e: serde_path_to_error::Error<E>) -> FileError {
    FileError::invalid(path, e.path().to_string(), e.inner().to_string())
}

/// Reads a JSON file into `T`; errors name the field.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, FileError> {
    let text = read_text(path)?;
    serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(&text))
        .map_err(|e| parse_error(path, e))
}

/// Reads a YAML file into `T`; errors name the field.
pub fn read_yaml<T: DeserializeOwned>(path: &Path) -> Result<T, FileError> {
    let text = read_text(path)?;
    serde_path_to_error::deserialize(serde_yaml_ng::Deserializer::from_str(&text))
        .map_err(|e| parse_error(path, e))
}
