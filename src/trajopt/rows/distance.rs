//! Signed distances from a configuration to obstacles, with gradients in q: the interface a
//! robot model implements for minimum-distance constraints, and its point-robot form (the
//! configuration is the robot's position; obstacles are balls and convex polytopes).

use crate::conic::{ConicProgram, ConicSettings};
use crate::geometry::{ConvexSet, HPolytope};
use crate::trajopt::Obstacle;
use nalgebra::{DMatrix, DVector};

/// One signed distance (m; negative = penetration) and its gradient in q.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceSample {
    /// Signed distance.
    pub distance: f64,
    /// ∂distance/∂q.
    pub gradient: DVector<f64>,
}

/// Signed distances from configuration `q` to every obstacle (or robot-obstacle pair) the
/// model knows, one sample each, always in the same order for the same model.
pub trait DistanceModel: Send + Sync {
    /// Appends one [`DistanceSample`] per obstacle (pair) to `out`.
    fn distances(&self, q: &DVector<f64>, out: &mut Vec<DistanceSample>);

    /// True when every distance is a convex function of q (a point robot among convex
    /// obstacles): linearized distance constraints are then conservative.
    fn is_convex(&self) -> bool {
        false
    }
}

/// A point robot among convex obstacles.
#[derive(Debug, Clone)]
pub struct PointObstacles {
    obstacles: Vec<PointObstacle>,
}

#[derive(Debug, Clone)]
enum PointObstacle {
    Ball {
        center: DVector<f64>,
        radius: f64,
    },
    Point(DVector<f64>),
    /// Rows normalized to unit length.
    Polytope(HPolytope),
}

impl PointObstacles {
    /// The model of `obstacles` (configuration = position).
    pub fn new(obstacles: &[Obstacle]) -> Self {
        let obstacles = obstacles
            .iter()
            .map(|o| match o {
                Obstacle::Ball { center, radius } => {
                    PointObstacle::Ball { center: center.clone(), radius: *radius }
                }
                Obstacle::Polytope(ConvexSet::Point(p)) => PointObstacle::Point(p.clone()),
                Obstacle::Polytope(s) => PointObstacle::Polytope(s.to_hpolytope().normalized()),
            })
            .collect();
        Self { obstacles }
    }
}

impl DistanceModel for PointObstacles {
    fn is_convex(&self) -> bool {
        true
    }

    fn distances(&self, q: &DVector<f64>, out: &mut Vec<DistanceSample>) {
        for o in &self.obstacles {
            out.push(match o {
                PointObstacle::Ball { center, radius } => away_from(q, center, -radius),
                PointObstacle::Point(p) => away_from(q, p, 0.0),
                PointObstacle::Polytope(h) => polytope_distance(h, q),
            });
        }
    }
}

/// `‖q − p‖ + offset` and its gradient (any unit vector when q = p).
fn away_from(q: &DVector<f64>, p: &DVector<f64>, offset: f64) -> DistanceSample {
    let d = q - p;
    let norm = d.norm();
    let gradient = if norm > 1e-15 {
        d / norm
    } else {
        let mut e = DVector::zeros(q.len());
        e[0] = 1.0;
        e
    };
    DistanceSample { distance: norm + offset, gradient }
}

/// Signed distance from `q` to a polytope with unit-normal rows: inside, the largest face
/// residual (exact); outside, the distance to the nearest point.
pub fn polytope_distance(h: &HPolytope, q: &DVector<f64>) -> DistanceSample {
    let residual = &h.a * q - &h.b;
    let (i_max, r_max) =
        residual.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |acc, (i, &r)| {
                if r > acc.1 {
                    (i, r)
                } else {
                    acc
                }
            },
        );
    if r_max <= 0.0 {
        return DistanceSample { distance: r_max, gradient: h.a.row(i_max).transpose() };
    }
    let p = nearest_point(h, q);
    away_from(q, &p, 0.0)
}

/// The point of the polytope nearest to `q` (outside it): exact active-set enumeration in
/// dimensions ≤ 3, a second-order-cone program otherwise.
fn nearest_point(h: &HPolytope, q: &DVector<f64>) -> DVector<f64> {
    let (m, n) = (h.a.nrows(), h.a.ncols());
    if n <= 3 && m <= 24 {
        let mut best: Option<(f64, DVector<f64>)> = None;
        let mut consider = |set: &[usize]| {
            let a = DMatrix::from_fn(set.len(), n, |r, c| h.a[(set[r], c)]);
            let rhs = DVector::from_fn(set.len(), |r, _| h.a.row(set[r]).dot(&q.transpose()) - h.b[set[r]]);
            let Some(inv) = (&a * a.transpose()).try_inverse() else { return };
            let p = q - a.transpose() * (inv * rhs);
            let feasible = (0..m).all(|i| h.a.row(i).dot(&p.transpose()) <= h.b[i] + 1e-9);
            let d = (&p - q).norm();
            if feasible && best.as_ref().is_none_or(|b| d < b.0) {
                best = Some((d, p));
            }
        };
        for i in 0..m {
            consider(&[i]);
            for j in i + 1..m {
                if n >= 2 {
                    consider(&[i, j]);
                }
                for k in j + 1..m {
                    if n >= 3 {
                        consider(&[i, j, k]);
                    }
                }
            }
        }
        if let Some((_, p)) = best {
            return p;
        }
    }
    // min t  s.t.  ‖p − q‖ ≤ t,  A p ≤ b.
    let mut prog = ConicProgram::new();
    let p = prog.add_vars(n);
    let t = prog.add_vars(1);
    prog.add_linear_cost(t, 1.0);
    for i in 0..m {
        let terms: Vec<_> = (0..n).map(|j| (p + j, h.a[(i, j)])).collect();
        prog.add_le(&terms, h.b[i]);
    }
    prog.add_soc_with(n + 1, |i, buf| {
        if i == 0 {
            buf.push((t, 1.0));
            0.0
        } else {
            buf.push((p + i - 1, 1.0));
            -q[i - 1]
        }
    });
    let sol = prog.solve(&ConicSettings::default());
    if sol.is_solved() {
        DVector::from_fn(n, |j, _| sol.x[p + j])
    } else {
        q.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> HPolytope {
        HPolytope::from_box(DVector::from_vec(vec![0.0, 0.0]), DVector::from_vec(vec![1.0, 1.0]))
            .expect("box")
            .normalized()
    }

    #[test]
    fn polytope_distances_are_exact_outside_and_inside() {
        let h = square();
        // Nearest point a corner: distance √2 from (2, 2).
        let s = polytope_distance(&h, &DVector::from_vec(vec![2.0, 2.0]));
        assert!((s.distance - 2f64.sqrt()).abs() < 1e-12);
        assert!((s.gradient[0] - 1.0 / 2f64.sqrt()).abs() < 1e-12);
        // Nearest point on a face.
        let s = polytope_distance(&h, &DVector::from_vec(vec![0.5, -0.25]));
        assert!((s.distance - 0.25).abs() < 1e-12 && (s.gradient[1] + 1.0).abs() < 1e-12);
        // Inside: negative, the depth to the nearest face.
        let s = polytope_distance(&h, &DVector::from_vec(vec![0.5, 0.9]));
        assert!((s.distance + 0.1).abs() < 1e-12 && (s.gradient[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_conic_fallback_agrees_with_enumeration() {
        let lb = DVector::from_element(4, 0.0);
        let ub = DVector::from_element(4, 1.0);
        let h = HPolytope::from_box(lb, ub).expect("box").normalized();
        let q = DVector::from_vec(vec![2.0, 2.0, 0.5, 0.5]);
        let s = polytope_distance(&h, &q);
        assert!((s.distance - 2f64.sqrt()).abs() < 1e-6, "{}", s.distance);
    }

    #[test]
    fn gradients_match_finite_differences() {
        let model = PointObstacles::new(&[
            Obstacle::Ball { center: DVector::from_vec(vec![3.0, 0.0]), radius: 0.5 },
            Obstacle::Polytope(ConvexSet::HPolytope(square())),
        ]);
        let q = DVector::from_vec(vec![1.7, 1.3]);
        let mut base = Vec::new();
        model.distances(&q, &mut base);
        for j in 0..2 {
            let mut qp = q.clone();
            qp[j] += 1e-7;
            let mut moved = Vec::new();
            model.distances(&qp, &mut moved);
            for (b, m) in base.iter().zip(&moved) {
                let fd = (m.distance - b.distance) / 1e-7;
                assert!((fd - b.gradient[j]).abs() < 1e-5, "{fd} vs {}", b.gradient[j]);
            }
        }
    }
}
