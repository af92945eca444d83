//! Errors of region building, lookup and caching: each names the field, file or value.

use crate::geometry::GeometryError;
use crate::robot::RobotError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a region could not be built, found, read or written.
#[derive(Debug, Error)]
pub enum RegionError {
    /// A setting or configuration value is out of range.
    #[error("{field}: {why}")]
    Invalid {
        /// The field (e.g. `iris.epsilon`, `seeds.AS`).
        field: String,
        /// What is wrong, with the value.
        why: String,
    },
    /// The seed configuration is in collision.
    #[error("seed '{name}' is in collision")]
    SeedInCollision {
        /// The seed's name.
        name: String,
    },
    /// A file could not be read or written.
    #[error("{}: {why}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        why: String,
    },
    /// A configuration file does not parse (`at` is the field path).
    #[error("{}: {why} at {at}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Where in the file.
        at: String,
        /// The parser's message.
        why: String,
    },
    /// A cache file is corrupt, of another format, or for another robot/scene/settings.
    #[error("cache {}: {why}", path.display())]
    Cache {
        /// The cache file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The robot model or scene.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A geometric query failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A convex solve (e.g. the inscribed ellipsoid) failed.
    #[error("{what}: {detail}")]
    Solver {
        /// Which program.
        what: &'static str,
        /// Status and iterations.
        detail: String,
    },
    /// Automatic seeding found no collision-free configuration.
    #[error("no collision-free configuration among {tried} uniform samples")]
    NoFreeSpace {
        /// Samples drawn.
        tried: usize,
    },
}

impl RegionError {
    /// An [`RegionError::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, why: impl Into<String>) -> Self {
        Self::Invalid { field: field.into(), why: why.into() }
    }

    /// An [`RegionError::Io`] for `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::Io { path: path.to_path_buf(), why: e.to_string() }
    }
}
