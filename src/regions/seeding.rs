//! Seeding: regions at the named hand seeds first, then automatic seeds until a coverage
//! target. Coverage is the fraction of a fixed set of uniform collision-free samples (drawn
//! once, seeded) that lie in at least one region. Each automatic seed is a fresh uniform
//! collision-free sample that no region holds yet (a coverage-driven sampler; the samples
//! that measure coverage are never used as seeds, so the estimate is not biased by them).

use super::graph::Region;
use super::iris::{grow_region, IrisZoSettings};
use super::sampling::{mix_seed, uniform_in_box};
use super::{CollisionChecker, RegionError};
use nalgebra::DVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// When automatic seeding stops; every field has a default (in brackets).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoverageSettings {
    /// Stop when this fraction of the collision-free samples lies in a region [0.7].
    pub target: f64,
    /// Collision-free samples of the coverage estimate [2000].
    pub samples: usize,
    /// Regions at most, hand seeds included [40].
    pub max_regions: usize,
    /// Uniform draws tried for one uncovered collision-free seed before stopping [20000].
    pub max_seed_draws: usize,
    /// Consecutive failed growths before stopping [5].
    pub max_failures: usize,
    /// Random seed of the coverage samples and automatic seeds [7].
    pub seed: u64,
}

impl Default for CoverageSettings {
    fn default() -> Self {
        Self { target: 0.7, samples: 2000, max_regions: 40, max_seed_draws: 20_000, max_failures: 5, seed: 7 }
    }
}

impl CoverageSettings {
    /// Checks ranges; errors name `coverage.<field>`.
    pub fn validate(&self) -> Result<(), RegionError> {
        if !(self.target >= 0.0 && self.target <= 1.0) {
            return Err(RegionError::invalid("coverage.target", format!("{} is not in [0, 1]", self.target)));
        }
        if self.samples == 0 {
            return Err(RegionError::invalid("coverage.samples", "must be at least 1"));
        }
        if self.max_regions == 0 {
            return Err(RegionError::invalid("coverage.max_regions", "must be at least 1"));
        }
        Ok(())
    }
}

/// What [`build_regions`] reports after each region.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildProgress {
    /// Regions so far.
    pub regions: usize,
    /// The most there will be.
    pub max_regions: usize,
    /// Coverage so far (fraction).
    pub coverage: f64,
    /// The target (fraction).
    pub target: f64,
    /// Name of the last region.
    pub last: String,
}

/// `count` uniform collision-free samples of the checker's limits (seeded), and the
/// fraction of all uniform draws that were collision-free; errors when `max_draws` draws
/// yield none.
pub fn free_samples(
    checker: &dyn CollisionChecker,
    count: usize,
    seed: u64,
    max_draws: usize,
) -> Result<(Vec<DVector<f64>>, f64), RegionError> {
    let (lb, ub) = checker.limits();
    let mut out = Vec::with_capacity(count);
    let (mut drawn, mut batch) = (0usize, 0u64);
    while out.len() < count && drawn < max_draws {
        let qs = uniform_in_box(&lb, &ub, 1024, mix_seed(seed, batch));
        batch += 1;
        drawn += qs.len();
        let free: Vec<bool> = qs.par_iter().map(|q| checker.is_free(q.as_slice())).collect();
        out.extend(qs.into_iter().zip(free).filter(|(_, f)| *f).map(|(q, _)| q));
    }
    if out.is_empty() {
        return Err(RegionError::NoFreeSpace { tried: drawn });
    }
    let free_fraction = out.len() as f64 / drawn as f64;
    out.truncate(count);
    Ok((out, free_fraction))
}

/// Fraction of `samples` in at least one region.
pub fn coverage(regions: &[Region], samples: &[DVector<f64>]) -> f64 {
    let inside = samples.par_iter().filter(|q| regions.iter().any(|r| r.polytope.contains(q, 0.0))).count();
    inside as f64 / samples.len().max(1) as f64
}

/// Grows regions at the hand `seeds` (in parallel), then at automatic seeds until
/// `cov.target` or `cov.max_regions`; returns the regions and the final coverage.
pub fn build_regions(
    checker: &dyn CollisionChecker,
    seeds: &[(String, DVector<f64>)],
    iris: &IrisZoSettings,
    cov: &CoverageSettings,
    progress: &(dyn Fn(&BuildProgress) + Sync),
) -> Result<(Vec<Region>, f64), RegionError> {
    iris.validate()?;
    cov.validate()?;
    let grown: Vec<Result<Region, RegionError>> = seeds
        .par_iter()
        .map(|(name, q)| {
            let g = grow_region(checker, name, q, None, iris)?;
            Ok(Region { name: name.clone(), polytope: g.polytope, seed: q.clone(), certified: g.certified })
        })
        .collect();
    let mut regions = grown.into_iter().collect::<Result<Vec<_>, _>>()?;
    let (test, _) = free_samples(checker, cov.samples, mix_seed(cov.seed, 1), 200 * cov.samples)?;
    let mut covered: Vec<bool> =
        test.iter().map(|q| regions.iter().any(|r| r.polytope.contains(q, 0.0))).collect();
    let frac = |c: &[bool]| c.iter().filter(|v| **v).count() as f64 / c.len() as f64;
    let report = |regions: &[Region], c: f64| {
        let last = regions.last().map(|r| r.name.clone()).unwrap_or_default();
        progress(&BuildProgress {
            regions: regions.len(),
            max_regions: cov.max_regions,
            coverage: c,
            target: cov.target,
            last,
        });
    };
    report(&regions, frac(&covered));
    let (mut failures, mut k, mut round) = (0, 0, 0u64);
    while frac(&covered) < cov.target && regions.len() < cov.max_regions && failures < cov.max_failures {
        round += 1;
        let Some(q) = uncovered_seed(checker, &regions, cov, mix_seed(cov.seed, 1000 + round)) else {
            tracing::info!("no uncovered collision-free seed in {} draws: stopping", cov.max_seed_draws);
            break;
        };
        let name = format!("auto_{k}");
        match grow_region(checker, &name, &q, None, iris) {
            Ok(g) => {
                k += 1;
                failures = 0;
                let p = g.polytope;
                covered.par_iter_mut().zip(&test).for_each(|(c, s)| *c = *c || p.contains(s, 0.0));
                regions.push(Region { name, polytope: p, seed: q, certified: g.certified });
                report(&regions, frac(&covered));
            }
            Err(e) => {
                failures += 1;
                tracing::warn!("automatic seed {name} failed: {e}");
            }
        }
    }
    Ok((regions, frac(&covered)))
}

/// A uniform collision-free configuration that no region holds, or none in the draw budget.
fn uncovered_seed(
    checker: &dyn CollisionChecker,
    regions: &[Region],
    cov: &CoverageSettings,
    seed: u64,
) -> Option<DVector<f64>> {
    let (lb, ub) = checker.limits();
    let mut drawn = 0;
    let mut batch = 0u64;
    while drawn < cov.max_seed_draws {
        let qs = uniform_in_box(&lb, &ub, 256, mix_seed(seed, batch));
        batch += 1;
        drawn += qs.len();
        let hit = qs.par_iter().position_first(|q| {
            !regions.iter().any(|r| r.polytope.contains(q, 0.0)) && checker.is_free(q.as_slice())
        });
        if let Some(i) = hit {
            return Some(qs[i].clone());
        }
    }
    None
}
