//! Size of a polytope by random directions (thesis Algorithm 1).

use super::lp;
use super::{GeometryError, HPolytope};
use crate::conic::{ConicProgram, ConicStatus};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Estimates the largest distance between two points of `set` (its diameter) by thesis
/// Algorithm 1: for each of `samples` directions `c ~ N(0, I)` (Box–Muller from a
/// `ChaCha8Rng` seeded with `seed`), solve the LP `min cᵀ(x₁ − x₂)` over `x₁, x₂` in the
/// set and keep the largest `‖x₁* − x₂*‖`. The estimate never exceeds the diameter (up
/// to the LP accuracy, ~1e-7) and is deterministic for a seed; `samples = 0` gives 0.
/// Errors: [`GeometryError::Empty`], [`GeometryError::Unbounded`].
pub fn estimate_extent(set: &HPolytope, samples: usize, seed: u64) -> Result<f64, GeometryError> {
    set.validate()?;
    if lp::has_infeasible_zero_row(&set.a, set.b.as_slice()) {
        return Err(GeometryError::Empty);
    }
    let n = set.dim();
    let mut base = ConicProgram::new();
    let x1 = base.add_vars(n);
    let x2 = base.add_vars(n);
    let mut buf = Vec::with_capacity(n);
    lp::add_rows(&mut base, &set.a, set.b.as_slice(), x1, None, &mut buf);
    lp::add_rows(&mut base, &set.a, set.b.as_slice(), x2, None, &mut buf);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut normal = Normal::default();
    let mut best: f64 = 0.0;
    for _ in 0..samples {
        let mut p = base.clone();
        for k in 0..n {
            let c = normal.sample(&mut rng);
            p.add_linear_cost(x1 + k, c);
            p.add_linear_cost(x2 + k, -c);
        }
        let s = lp::solve(&p);
        match s.status {
            ConicStatus::Solved => {}
            ConicStatus::Unbounded => {
                return Err(GeometryError::Unbounded { what: "along a sampled direction".into() })
            }
            _ => return Err(lp::failure("the extent estimate", &s)),
        }
        let d = (0..n).map(|k| (s.x[x1 + k] - s.x[x2 + k]).powi(2)).sum::<f64>().sqrt();
        best = best.max(d);
    }
    Ok(best)
}

/// Standard normal draws by the Box–Muller transform, using both outputs of each pair.
#[derive(Debug, Default)]
struct Normal {
    spare: Option<f64>,
}

impl Normal {
    fn sample(&mut self, rng: &mut impl Rng) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - rng.random::<f64>(); // (0, 1]: ln is finite
        let u2: f64 = rng.random();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn unit_square() -> HPolytope {
        HPolytope::from_box(DVector::zeros(2), DVector::from_element(2, 1.0)).unwrap()
    }

    #[test]
    fn unit_square_extent_is_sqrt2() {
        let sq = unit_square();
        let r2 = std::f64::consts::SQRT_2;
        for seed in 0..5 {
            let e = estimate_extent(&sq, 3, seed).unwrap();
            assert!(e <= r2 + 1e-7, "seed {seed}: {e}");
        }
        // Any direction not parallel to an axis picks opposite corners.
        let e = estimate_extent(&sq, 20, 1).unwrap();
        assert!((e - r2).abs() < 1e-6, "{e}");
        assert_eq!(estimate_extent(&sq, 0, 1).unwrap(), 0.0);
    }

    #[test]
    fn deterministic_for_a_seed() {
        // A thin rotated rectangle, where the estimate depends on the directions drawn.
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0]);
        let p = HPolytope::new(a, DVector::from_vec(vec![3.0, 0.0, 0.1, 0.1])).unwrap();
        let e1 = estimate_extent(&p, 5, 42).unwrap();
        let e2 = estimate_extent(&p, 5, 42).unwrap();
        assert_eq!(e1, e2);
        assert!(e1 > 2.0 && e1 <= 2.2 + 1e-6, "{e1}");
    }

    #[test]
    fn normal_draws_have_unit_variance() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut n = Normal::default();
        let xs: Vec<f64> = (0..20000).map(|_| n.sample(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.05, "{mean} {var}");
    }

    #[test]
    fn empty_and_unbounded_are_errors() {
        let half =
            HPolytope::new(DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DVector::from_vec(vec![1.0])).unwrap();
        assert!(matches!(estimate_extent(&half, 2, 0), Err(GeometryError::Unbounded { .. })));
        let empty =
            HPolytope::new(DMatrix::from_row_slice(2, 1, &[1.0, -1.0]), DVector::from_vec(vec![0.0, -1.0]))
                .unwrap();
        assert_eq!(estimate_extent(&empty, 2, 0), Err(GeometryError::Empty));
    }
}
