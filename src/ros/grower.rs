//! Regions the node builds itself (`regions_build`: a `gcs-planner regions build`
//! configuration): loaded from their cache or built at start, and grown on demand at a start
//! or goal that no region holds (saved back to the cache).

use super::regions::RegionSet;
use crate::geometry::ConvexSet;
use crate::regions::cache::{cache_key, write_cache};
use crate::regions::config::LoadedRobot;
use crate::regions::{load_or_build, BuildConfig, BuildProgress, CacheOutcome, RegionGraph};
use nalgebra::DVector;
use std::path::Path;
use std::time::Instant;
use tracing::{info, warn};

/// The built region graph with what it takes to grow it.
pub struct Grower {
    config: BuildConfig,
    robot: LoadedRobot,
    graph: RegionGraph,
    coverage: f64,
}

impl Grower {
    /// Reads the build configuration at `path` and loads or builds its regions (progress
    /// logged).
    pub fn load(path: &Path) -> Result<(Self, CacheOutcome), String> {
        let config = BuildConfig::read(path).map_err(|e| e.to_string())?;
        let robot = config.load_robot().map_err(|e| e.to_string())?;
        let progress = |p: &BuildProgress| info!(progress = ?p, "building regions");
        let (graph, outcome) = load_or_build(&config, &robot, &progress).map_err(|e| e.to_string())?;
        let coverage = match &outcome {
            CacheOutcome::Built { coverage, .. } => *coverage,
            CacheOutcome::Loaded { .. } => f64::NAN,
        };
        Ok((Self { config, robot, graph, coverage }, outcome))
    }

    /// The regions as the planner uses them.
    pub fn region_set(&self) -> RegionSet {
        RegionSet {
            joint_order: self.graph.joint_order.clone(),
            names: self.graph.regions.iter().map(|r| r.name.clone()).collect(),
            regions: self.graph.regions.iter().map(|r| ConvexSet::HPolytope(r.polytope.clone())).collect(),
        }
    }

    /// Grows a region at each configuration of `qs` that no region holds and saves the cache;
    /// returns how many were grown. A configuration in collision is an error.
    pub fn grow(&mut self, qs: &[DVector<f64>]) -> Result<usize, String> {
        let t0 = Instant::now();
        let mut grown = 0;
        for q in qs {
            let (k, new) =
                self.graph.grow_at(&self.robot.scene, q, &self.config.iris).map_err(|e| e.to_string())?;
            if new {
                grown += 1;
                info!(
                    region = self.graph.regions[k].name.as_str(),
                    "grew a region at a request's configuration"
                );
            }
        }
        if grown > 0 {
            let key = cache_key(&self.config, &self.robot);
            let secs = t0.elapsed().as_secs_f64();
            if let Err(e) = write_cache(&self.config.cache_path(), &key, &self.graph, self.coverage, secs) {
                warn!("the grown regions were not saved: {e}");
            }
        }
        Ok(grown)
    }
}
