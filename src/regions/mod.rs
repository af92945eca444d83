//! The region graph: collision-free convex polytopes in configuration space, grown from a
//! collision checker alone, kept on disk.
//!
//! - [`iris`]: IRIS-ZO (Werner et al. 2024): grow one polytope around a seed configuration
//!   with sampled particles, bisection and separating hyperplanes, stopped by a one-sided
//!   binomial test on the collision fraction.
//! - [`ellipsoid`]: the maximum-volume inscribed ellipsoid of an H-polytope (SOC program).
//! - [`sampling`]: seeded hit-and-run sampling in a polytope, in parallel chains.
//! - [`seeding`]: hand seeds, then coverage-driven automatic seeds.
//! - [`carve`]: new obstacles carved out of a region graph (the regions they reach regrown
//!   inside themselves).
//! - [`graph`]: regions + adjacency, lookup of the region holding a configuration, growth
//!   on demand.
//! - [`config`] and [`cache`]: the build configuration (YAML) and the versioned on-disk cache
//!   ([`load_or_build`]).
//!
//! Depends on [`crate::geometry`], [`crate::conic`] and [`crate::robot`] only.

pub mod cache;
pub mod carve;
pub mod config;
pub mod ellipsoid;
mod error;
pub mod graph;
pub mod iris;
pub mod sampling;
pub mod seeding;
mod stats;
pub mod verify;

pub use cache::{load_or_build, CacheOutcome, RebuildReason};
pub use config::BuildConfig;
pub use ellipsoid::Ellipsoid;
pub use error::RegionError;
pub use graph::{Region, RegionGraph};
pub use iris::{grow_region, GrownRegion, IrisZoSettings};
pub use seeding::{BuildProgress, CoverageSettings};
pub use stats::{binomial_threshold, particles_for, upper_bound};

use crate::robot::RobotScene;
use nalgebra::DVector;

/// A configuration-space collision checker: all IRIS-ZO needs of a robot.
pub trait CollisionChecker: Sync {
    /// Number of coordinates.
    fn dim(&self) -> usize;
    /// Lower and upper position limits (rad or m), finite.
    fn limits(&self) -> (DVector<f64>, DVector<f64>);
    /// True when `q` (length [`Self::dim`]) is collision-free (robot-scene and self pairs).
    fn is_free(&self, q: &[f64]) -> bool;
    /// Names of the coordinates, in order.
    fn coordinate_names(&self) -> Vec<String>;
    /// True for coordinate `i` when it is an angle that wraps around (a continuous joint):
    /// each region then stays narrower than π on it.
    fn wraps(&self, i: usize) -> bool;
}

/// Half-width (rad) of the slab around the seed that bounds a region on a coordinate that
/// wraps around: under π/2, so that the planner's wrapped copies never overlap.
pub const WRAP_HALF_WIDTH: f64 = 1.5;

/// Limit used for coordinates without finite limits and without a build `bounds` entry: ±π
/// (rad, or m for a base's translations).
pub const UNBOUNDED_LIMIT: f64 = std::f64::consts::PI;

impl CollisionChecker for RobotScene {
    fn dim(&self) -> usize {
        self.model.dof()
    }

    fn limits(&self) -> (DVector<f64>, DVector<f64>) {
        let c = &self.model.coordinates;
        let lo = |v: f64| if v.is_finite() { v } else { -UNBOUNDED_LIMIT };
        let hi = |v: f64| if v.is_finite() { v } else { UNBOUNDED_LIMIT };
        (
            DVector::from_iterator(c.len(), c.iter().map(|k| lo(k.lower))),
            DVector::from_iterator(c.len(), c.iter().map(|k| hi(k.upper))),
        )
    }

    fn is_free(&self, q: &[f64]) -> bool {
        let posed = self.pose_unchecked(q);
        !self.pairs.iter().any(|p| self.pair_collides(&posed, p))
    }

    fn coordinate_names(&self) -> Vec<String> {
        self.model.coordinate_names()
    }

    fn wraps(&self, i: usize) -> bool {
        self.model.coordinates[i].continuous
    }
}
