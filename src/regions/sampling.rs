//! Seeded sampling: hit-and-run in an H-polytope (uniform in the limit), uniform in a box.
//!
//! Hit-and-run (Smith 1984): from a point `x` inside, draw a direction `v = W g` with
//! `g ~ N(0, I)`, intersect the line `x + t v` with the polytope, and move to a uniform
//! point of that chord. With `W` the factor of an inscribed ellipsoid this is plain
//! hit-and-run in whitened coordinates, where the image of the uniform distribution is
//! uniform, so the target stays uniform while long thin polytopes mix much faster.
//! Chains run in parallel (rayon); each has its own ChaCha8 stream derived from the seed
//! and its index, so results do not depend on the number of threads.

use super::RegionError;
use crate::geometry::HPolytope;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// How a hit-and-run sample set is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HitAndRun {
    /// Steps discarded at the start of each chain.
    pub burn_in: usize,
    /// Steps between two kept samples (1 keeps every step).
    pub thin: usize,
    /// Independent chains (each starts at the start point).
    pub chains: usize,
}

impl Default for HitAndRun {
    /// 50 burn-in steps, every 10th step kept, 16 chains.
    fn default() -> Self {
        Self { burn_in: 50, thin: 10, chains: 16 }
    }
}

/// SplitMix64 of `a` and `b`: a well-mixed stream seed.
pub(crate) fn mix_seed(a: u64, b: u64) -> u64 {
    let mut z = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A standard normal draw (Box-Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `count` samples of `p` by hit-and-run from `start` (strictly inside), directions shaped by
/// `whitening` (a square matrix of full rank; none: isotropic), seeded by `seed`.
pub fn hit_and_run(
    p: &HPolytope,
    start: &DVector<f64>,
    whitening: Option<&DMatrix<f64>>,
    count: usize,
    how: &HitAndRun,
    seed: u64,
) -> Result<Vec<DVector<f64>>, RegionError> {
    let n = p.dim();
    if start.len() != n {
        return Err(RegionError::invalid(
            "hit-and-run start",
            format!("{} coordinates for dimension {n}", start.len()),
        ));
    }
    if let Some(i) = (0..p.num_faces()).find(|&i| (p.a.row(i) * start)[0] >= p.b[i]) {
        return Err(RegionError::invalid("hit-and-run start", format!("not strictly inside face {i}")));
    }
    let chains = how.chains.clamp(1, count.max(1));
    let thin = how.thin.max(1);
    let runs: Vec<Result<Vec<DVector<f64>>, RegionError>> = (0..chains)
        .into_par_iter()
        .map(|c| {
            let want = count / chains + usize::from(c < count % chains);
            let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(seed, c as u64));
            let mut chain = Chain::new(p, start.clone());
            let mut out = Vec::with_capacity(want);
            for _ in 0..how.burn_in {
                chain.step(whitening, &mut rng)?;
            }
            while out.len() < want {
                for _ in 0..thin {
                    chain.step(whitening, &mut rng)?;
                }
                out.push(chain.x.clone());
            }
            Ok(out)
        })
        .collect();
    let mut all = Vec::with_capacity(count);
    for r in runs {
        all.extend(r?);
    }
    Ok(all)
}

/// One hit-and-run chain: the point and its slacks `b − A x`.
struct Chain<'a> {
    p: &'a HPolytope,
    x: DVector<f64>,
    slack: DVector<f64>,
    steps: usize,
}

impl<'a> Chain<'a> {
    fn new(p: &'a HPolytope, x: DVector<f64>) -> Self {
        let slack = &p.b - &p.a * &x;
        Self { p, x, slack, steps: 0 }
    }

    fn step(&mut self, w: Option<&DMatrix<f64>>, rng: &mut ChaCha8Rng) -> Result<(), RegionError> {
        let n = self.x.len();
        let g = DVector::from_iterator(n, (0..n).map(|_| normal(rng)));
        let v = match w {
            Some(w) => w * g,
            None => g,
        };
        let av = &self.p.a * &v;
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..av.len() {
            let s = self.slack[i].max(0.0);
            if av[i] > 0.0 {
                hi = hi.min(s / av[i]);
            } else if av[i] < 0.0 {
                lo = lo.max(s / av[i]);
            }
        }
        if !lo.is_finite() || !hi.is_finite() {
            return Err(RegionError::invalid("hit-and-run polytope", "unbounded"));
        }
        let t = lo + rng.random::<f64>() * (hi - lo).max(0.0);
        self.x += t * &v;
        self.steps += 1;
        if self.steps % 64 == 0 {
            self.slack = &self.p.b - &self.p.a * &self.x; // no drift
        } else {
            self.slack -= t * av;
        }
        Ok(())
    }
}

/// `count` uniform samples of the box `[lb, ub]`, seeded.
pub fn uniform_in_box(lb: &DVector<f64>, ub: &DVector<f64>, count: usize, seed: u64) -> Vec<DVector<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(seed, 0xB0C5));
    (0..count)
        .map(|_| {
            DVector::from_iterator(
                lb.len(),
                (0..lb.len()).map(|j| lb[j] + rng.random::<f64>() * (ub[j] - lb[j])),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_inside_and_roughly_uniform() {
        // The triangle {x ≥ 0, y ≥ 0, x + y ≤ 1}: mean (1/3, 1/3); P[x < 0.5] = 3/4.
        let a = DMatrix::from_row_slice(3, 2, &[-1.0, 0.0, 0.0, -1.0, 1.0, 1.0]);
        let p = HPolytope::new(a, DVector::from_vec(vec![0.0, 0.0, 1.0])).unwrap();
        let start = DVector::from_vec(vec![0.2, 0.2]);
        let s = hit_and_run(&p, &start, None, 20_000, &HitAndRun::default(), 7).unwrap();
        assert_eq!(s.len(), 20_000);
        assert!(s.iter().all(|x| p.contains(x, 1e-12)));
        let mean = s.iter().fold(DVector::zeros(2), |m, x| m + x) / s.len() as f64;
        assert!((&mean - DVector::from_vec(vec![1.0 / 3.0; 2])).norm() < 0.01, "{mean}");
        let left = s.iter().filter(|x| x[0] < 0.5).count() as f64 / s.len() as f64;
        assert!((left - 0.75).abs() < 0.015, "{left}");
        // Deterministic under the seed, different under another.
        let again = hit_and_run(&p, &start, None, 20_000, &HitAndRun::default(), 7).unwrap();
        assert_eq!(s, again);
        let other = hit_and_run(&p, &start, None, 20_000, &HitAndRun::default(), 8).unwrap();
        assert_ne!(s, other);
    }

    #[test]
    fn whitened_directions_keep_a_thin_box_uniform() {
        let p = HPolytope::from_box(DVector::from_vec(vec![0.0, 0.0]), DVector::from_vec(vec![100.0, 0.01]))
            .unwrap();
        let w = DMatrix::from_diagonal(&DVector::from_vec(vec![50.0, 0.005]));
        let s =
            hit_and_run(&p, &DVector::from_vec(vec![1.0, 0.005]), Some(&w), 10_000, &HitAndRun::default(), 1)
                .unwrap();
        let mean_x = s.iter().map(|x| x[0]).sum::<f64>() / s.len() as f64;
        assert!((mean_x - 50.0).abs() < 2.0, "{mean_x}");
    }

    #[test]
    fn a_start_outside_is_refused() {
        let p = HPolytope::from_box(DVector::from_vec(vec![0.0]), DVector::from_vec(vec![1.0])).unwrap();
        assert!(hit_and_run(&p, &DVector::from_vec(vec![2.0]), None, 5, &HitAndRun::default(), 0).is_err());
    }
}
