//! Independent verification of regions by fresh samples (never the builder's particles):
//! the collision fraction of each region, and the coverage of the collision-free space.

use super::ellipsoid::max_volume_inscribed;
use super::sampling::{hit_and_run, mix_seed, HitAndRun};
use super::seeding::free_samples;
use super::stats::upper_bound;
use super::{CollisionChecker, RegionError};
use crate::geometry::HPolytope;
use rayon::prelude::*;

/// Hit-and-run used for verification: 500 burn-in steps, every 20th step, 50 chains, from the
/// Chebyshev centre, directions shaped by the inscribed ellipsoid.
pub const VERIFY_SAMPLER: HitAndRun = HitAndRun { burn_in: 500, thin: 20, chains: 50 };

/// The sampled collision fraction of one region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionCheck {
    /// Half-spaces.
    pub faces: usize,
    /// Radius of the largest inscribed ball (rad or m).
    pub chebyshev_radius: f64,
    /// Samples drawn.
    pub samples: usize,
    /// Samples in collision.
    pub colliding: usize,
    /// One-sided 95 % upper bound on the collision fraction (Clopper-Pearson).
    pub upper95: f64,
}

impl RegionCheck {
    /// `colliding / samples`.
    pub fn fraction(&self) -> f64 {
        self.colliding as f64 / self.samples.max(1) as f64
    }
}

/// Draws `samples` points of `p` uniformly (hit-and-run, [`VERIFY_SAMPLER`], `seed`) and
/// counts those in collision.
pub fn check_region(
    checker: &dyn CollisionChecker,
    p: &HPolytope,
    samples: usize,
    seed: u64,
) -> Result<RegionCheck, RegionError> {
    let (c, r) = p
        .chebyshev_center()?
        .filter(|(_, r)| *r > 0.0)
        .ok_or_else(|| RegionError::invalid("region", "empty or flat"))?;
    let w = max_volume_inscribed(p).ok().map(|e| e.l);
    let qs = hit_and_run(p, &c, w.as_ref(), samples, &VERIFY_SAMPLER, mix_seed(seed, 0x5EED))?;
    let colliding = qs.par_iter().filter(|q| !checker.is_free(q.as_slice())).count();
    Ok(RegionCheck {
        faces: p.num_faces(),
        chebyshev_radius: r,
        samples: qs.len(),
        colliding,
        upper95: upper_bound(colliding, qs.len(), 0.05),
    })
}

/// Fraction of `samples` uniform collision-free configurations (seeded) that lie in at least
/// one of `regions`, and the fraction of uniform draws that were collision-free.
pub fn free_space_coverage(
    checker: &dyn CollisionChecker,
    regions: &[&HPolytope],
    samples: usize,
    seed: u64,
) -> Result<(f64, f64), RegionError> {
    let (qs, free_fraction) = free_samples(checker, samples, mix_seed(seed, 0xC0E5), 1000 * samples)?;
    let inside = qs.par_iter().filter(|q| regions.iter().any(|p| p.contains(q, 0.0))).count();
    Ok((inside as f64 / qs.len() as f64, free_fraction))
}
