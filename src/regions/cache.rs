//! The on-disk region cache and [`load_or_build`].
//!
//! **Format** (JSON, `format: "gcs-planner/regions-cache@1"`):
//! `{format, key, dimension, joint_order, min_overlap, coverage, build_seconds,
//!   regions: [{name, seed, certified, A, b}], edges: [[i, j], …]}`, a region being
//! `{q : A q ≤ b}` in `joint_order` (rad or m).
//!
//! **Key**: `fnv1a64:<16 hex digits>`, the FNV-1a 64 hash of the format string, this crate's
//! version, the robot fingerprint (URDF text, scene text, collision mesh files), the hand
//! seeds (names and exact bits) and the settings (canonical JSON). Any change of those
//! rebuilds. FNV is a change detector, not a cryptographic hash.
//!
//! **Writes** are atomic: a temporary file in the same directory, synced, then renamed over
//! the cache, so a crash leaves the old file or the new one, never half of one.
//! **Loads** trust nothing: format, key, dimensions, finiteness, boundedness of nothing is
//! assumed; any problem is a typed [`RebuildReason`], logged, and the cache is rebuilt.

use super::config::{feed, BuildConfig, LoadedRobot, FNV_OFFSET};
use super::graph::{Region, RegionGraph};
use super::seeding::{build_regions, BuildProgress};
use super::RegionError;
use crate::geometry::HPolytope;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// The format string of cache files.
pub const CACHE_FORMAT: &str = "gcs-planner/regions-cache@1";

/// Why a cache was not used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RebuildReason {
    /// There was no cache file.
    #[error("no cache file")]
    Missing,
    /// It could not be read.
    #[error("unreadable: {0}")]
    Unreadable(String),
    /// It does not parse (e.g. truncated).
    #[error("corrupt: {0}")]
    Corrupt(String),
    /// Another format or version.
    #[error("format '{found}' is not '{CACHE_FORMAT}'")]
    Format {
        /// The file's format string.
        found: String,
    },
    /// Made for another robot, scene, seeds or settings.
    #[error("key {found} is not {expected} (robot, scene, seeds or settings changed)")]
    KeyChanged {
        /// The key the inputs give now.
        expected: String,
        /// The file's key.
        found: String,
    },
    /// It parses but its content is inconsistent (dimensions, NaN, empty regions…).
    #[error("invalid: {0}")]
    Invalid(String),
}

/// What [`load_or_build`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum CacheOutcome {
    /// The cache was valid and loaded.
    Loaded {
        /// The cache file.
        path: PathBuf,
    },
    /// The regions were built (and the cache written).
    Built {
        /// Why the cache was not used.
        reason: RebuildReason,
        /// Build time (s).
        seconds: f64,
        /// Coverage of the collision-free samples (fraction).
        coverage: f64,
    },
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CacheRegion {
    name: String,
    seed: Vec<f64>,
    certified: bool,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CacheFile {
    format: String,
    key: String,
    dimension: usize,
    joint_order: Vec<String>,
    min_overlap: f64,
    coverage: f64,
    build_seconds: f64,
    regions: Vec<CacheRegion>,
    edges: Vec<[usize; 2]>,
}

/// The cache key of `config` with `robot`.
pub fn cache_key(config: &BuildConfig, robot: &LoadedRobot) -> String {
    let mut h = feed(FNV_OFFSET, CACHE_FORMAT.as_bytes());
    h = feed(h, env!("CARGO_PKG_VERSION").as_bytes());
    h = feed(h, &robot.fingerprint.to_le_bytes());
    h = feed(h, &config.settings_hash().to_le_bytes());
    format!("fnv1a64:{h:016x}")
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RegionError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| RegionError::io(dir, e))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "cache".into());
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        std::fs::remove_file(&tmp).ok();
        return Err(RegionError::io(path, e));
    }
    if let Ok(d) = std::fs::File::open(dir) {
        d.sync_all().ok(); // the rename itself durable, where the platform allows
    }
    Ok(())
}

/// Writes `graph` as a cache file with `key`.
pub fn write_cache(
    path: &Path,
    key: &str,
    graph: &RegionGraph,
    coverage: f64,
    seconds: f64,
) -> Result<(), RegionError> {
    let regions = graph
        .regions
        .iter()
        .map(|r| CacheRegion {
            name: r.name.clone(),
            seed: r.seed.iter().copied().collect(),
            certified: r.certified,
            a: (0..r.polytope.num_faces()).map(|i| r.polytope.a.row(i).iter().copied().collect()).collect(),
            b: r.polytope.b.iter().copied().collect(),
        })
        .collect();
    let file = CacheFile {
        format: CACHE_FORMAT.into(),
        key: key.into(),
        dimension: graph.dim(),
        joint_order: graph.joint_order.clone(),
        min_overlap: graph.min_overlap,
        coverage,
        build_seconds: seconds,
        regions,
        edges: graph.edges.iter().map(|&(i, j)| [i, j]).collect(),
    };
    let text = serde_json::to_vec(&file).map_err(|e| RegionError::io(path, e))?;
    write_atomic(path, &text)
}

/// Reads a cache, checking format, `key` (when given), dimensions, finiteness and edges.
/// Returns the graph and the stored coverage.
pub fn read_cache(path: &Path, key: Option<&str>) -> Result<(RegionGraph, f64), RebuildReason> {
    let text = match std::fs::read(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(RebuildReason::Missing),
        Err(e) => return Err(RebuildReason::Unreadable(e.to_string())),
    };
    let v: serde_json::Value =
        serde_json::from_slice(&text).map_err(|e| RebuildReason::Corrupt(e.to_string()))?;
    let format = v.get("format").and_then(|f| f.as_str()).unwrap_or("").to_string();
    if format != CACHE_FORMAT {
        return Err(RebuildReason::Format { found: format });
    }
    let f: CacheFile = serde_path_to_error::deserialize(v)
        .map_err(|e| RebuildReason::Corrupt(format!("{} at {}", e.inner(), e.path())))?;
    if let Some(k) = key {
        if f.key != k {
            return Err(RebuildReason::KeyChanged { expected: k.into(), found: f.key });
        }
    }
    let bad = |s: String| RebuildReason::Invalid(s);
    let n = f.dimension;
    if n == 0 || f.joint_order.len() != n {
        return Err(bad(format!("{} joint names for dimension {n}", f.joint_order.len())));
    }
    if f.regions.is_empty() {
        return Err(bad("no region".into()));
    }
    let mut regions = Vec::with_capacity(f.regions.len());
    for (k, r) in f.regions.into_iter().enumerate() {
        let at = format!("regions[{k}] ('{}')", r.name);
        if r.seed.len() != n
            || r.a.len() != r.b.len()
            || r.a.is_empty()
            || r.a.iter().any(|row| row.len() != n)
        {
            return Err(bad(format!("{at}: shapes do not match dimension {n}")));
        }
        let a = DMatrix::from_fn(r.a.len(), n, |i, j| r.a[i][j]);
        let p = HPolytope::new(a, DVector::from_vec(r.b)).map_err(|e| bad(format!("{at}: {e}")))?;
        if !r.seed.iter().all(|x| x.is_finite()) {
            return Err(bad(format!("{at}: seed not finite")));
        }
        regions.push(Region {
            name: r.name,
            polytope: p,
            seed: DVector::from_vec(r.seed),
            certified: r.certified,
        });
    }
    let m = regions.len();
    if let Some(e) = f.edges.iter().find(|[i, j]| !(i < j && *j < m)) {
        return Err(bad(format!("edge {e:?} for {m} regions")));
    }
    if !(f.min_overlap >= 0.0 && f.min_overlap.is_finite() && f.coverage.is_finite()) {
        return Err(bad("min_overlap or coverage not finite".into()));
    }
    let graph = RegionGraph {
        joint_order: f.joint_order,
        regions,
        edges: f.edges.iter().map(|&[i, j]| (i, j)).collect(),
        min_overlap: f.min_overlap,
    };
    Ok((graph, f.coverage))
}

/// Loads the region graph of `config` from its cache when the cache is valid and its key
/// matches; else builds it (hand seeds, then automatic seeds) and writes the cache
/// atomically (a failed write is logged, the built graph still returned). Regions added
/// later by [`RegionGraph::grow_at`] are kept by calling [`write_cache`] with
/// [`cache_key`]. `robot` comes from [`BuildConfig::load_robot`] (the node keeps it to call
/// [`RegionGraph::grow_at`]). `progress` is called after each region of a build.
pub fn load_or_build(
    config: &BuildConfig,
    robot: &LoadedRobot,
    progress: &(dyn Fn(&BuildProgress) + Sync),
) -> Result<(RegionGraph, CacheOutcome), RegionError> {
    let path = config.cache_path();
    let key = cache_key(config, robot);
    let names = super::CollisionChecker::coordinate_names(&robot.scene);
    let reason = match read_cache(&path, Some(&key)) {
        Ok((g, _)) if g.joint_order == names => {
            tracing::info!(path = %path.display(), regions = g.regions.len(), "region cache loaded");
            return Ok((g, CacheOutcome::Loaded { path }));
        }
        Ok(_) => RebuildReason::Invalid("joint order differs from the robot's".into()),
        Err(r) => r,
    };
    if reason != RebuildReason::Missing {
        tracing::warn!(path = %path.display(), "region cache not used ({reason}): rebuilding");
    }
    let t0 = Instant::now();
    let seeds = config.seed_configurations(&robot.scene)?;
    let (regions, coverage) = build_regions(&robot.scene, &seeds, &config.iris, &config.coverage, progress)?;
    let graph = RegionGraph::new(names, regions, config.min_overlap)?;
    let seconds = t0.elapsed().as_secs_f64();
    if let Err(e) = write_cache(&path, &key, &graph, coverage, seconds) {
        // The regions are good; only the next start will build again.
        tracing::warn!("region cache not written: {e}");
    }
    Ok((graph, CacheOutcome::Built { reason, seconds, coverage }))
}
