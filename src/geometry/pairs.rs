//! All intersecting pairs of a list of sets (graph edges), with cheap pruning.

use super::lp::LP_TOL;
use super::queries::separated_from_box;
use super::{check_tol, intersects, ConvexSet, GeometryError};
use nalgebra::DVector;
use rayon::prelude::*;

/// What is precomputed once per set: an outer box grown by `tol` and points of the set.
struct Summary {
    lo: DVector<f64>,
    hi: DVector<f64>,
    /// Center first, then box-extreme points; empty if not computed.
    inner: Vec<DVector<f64>>,
}

/// Every pair `(i, j)`, `i < j`, of sets that intersect (same meaning of `tol` as
/// [`intersects`]), in increasing order. For many sets (more than `4n + 3`), each
/// polyhedron first costs `2n + 1` LPs (bounding box and Chebyshev center, in parallel);
/// then pairs whose boxes are apart, or with a facet of one beyond the other's box, are
/// rejected without an LP, and pairs where the center or a box-extreme point of one lies
/// in the other are accepted without one. The remaining pairs get the intersection LP (in parallel). Empty sets
/// intersect nothing.
pub fn intersecting_pairs(sets: &[ConvexSet], tol: f64) -> Result<Vec<(usize, usize)>, GeometryError> {
    check_tol(tol)?;
    let Some(first) = sets.first() else {
        return Ok(Vec::new());
    };
    let n = first.dim();
    for s in sets {
        s.validate()?;
        if s.dim() != n {
            return Err(GeometryError::DimensionMismatch { expected: n, found: s.dim() });
        }
    }
    // Precomputing pays when each set meets more other sets than it costs LPs.
    let precompute = sets.len() > 2 * (2 * n + 1) + 1;
    let summaries: Vec<Option<Summary>> =
        sets.par_iter().map(|s| summarize(s, precompute, tol)).collect::<Result<_, _>>()?;
    let mut candidates = Vec::new();
    for i in 0..sets.len() {
        let Some(si) = &summaries[i] else { continue };
        for (j, sj) in summaries.iter().enumerate().skip(i + 1) {
            let Some(sj) = sj else { continue };
            let boxes_meet = (0..n).all(|k| si.lo[k] <= sj.hi[k] && sj.lo[k] <= si.hi[k]);
            if boxes_meet && !facet_beyond_box(&sets[i], sj, tol) && !facet_beyond_box(&sets[j], si, tol) {
                candidates.push((i, j));
            }
        }
    }
    let verdicts: Vec<bool> = candidates
        .par_iter()
        .map(|&(i, j)| {
            let (si, sj) = (summaries[i].as_ref(), summaries[j].as_ref());
            let inside = |s: Option<&Summary>, other: &ConvexSet| {
                s.is_some_and(|s| s.inner.iter().any(|c| other.contains(c, tol)))
            };
            if inside(si, &sets[j]) || inside(sj, &sets[i]) {
                Ok(true)
            } else {
                intersects(&sets[i], &sets[j], tol)
            }
        })
        .collect::<Result<_, _>>()?;
    Ok(candidates.into_iter().zip(verdicts).filter(|(_, v)| *v).map(|(p, _)| p).collect())
}

/// True if `set` is a polyhedron with a facet that has the whole (grown) outer box of
/// `other` more than `tol` beyond it.
fn facet_beyond_box(set: &ConvexSet, other: &Summary, tol: f64) -> bool {
    match set {
        ConvexSet::HPolytope(h) => separated_from_box(h, &other.lo, &other.hi, tol),
        _ => false,
    }
}

/// Outer box grown by `tol` and points of a set (for a polyhedron only if `precompute`,
/// else an infinite box and no point); `None` if it is known to be empty.
fn summarize(s: &ConvexSet, precompute: bool, tol: f64) -> Result<Option<Summary>, GeometryError> {
    Ok(match s {
        ConvexSet::Point(p) => {
            Some(Summary { lo: p.add_scalar(-tol), hi: p.add_scalar(tol), inner: vec![p.clone()] })
        }
        ConvexSet::Box(b) => {
            Some(Summary { lo: b.lb.add_scalar(-tol), hi: b.ub.add_scalar(tol), inner: vec![b.center()] })
        }
        ConvexSet::HPolytope(h) if !precompute => {
            let n = h.dim();
            Some(Summary {
                lo: DVector::from_element(n, f64::NEG_INFINITY),
                hi: DVector::from_element(n, f64::INFINITY),
                inner: Vec::new(),
            })
        }
        ConvexSet::HPolytope(h) => match h.chebyshev_center()? {
            None => None,
            Some((center, _)) => {
                // LP optima may sit slightly inside the set: widen by the LP accuracy.
                let (lo, hi, mut inner) = h.axis_extremes()?;
                inner.insert(0, center);
                let margin = tol + LP_TOL * h.lp_scale();
                Some(Summary { lo: lo.add_scalar(-margin), hi: hi.add_scalar(margin), inner })
            }
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::AxisBox;

    #[test]
    fn grid_of_boxes_matches_pairwise_tests() {
        // 3 × 3 unit boxes on a grid with spacing 1 (touching) plus one far away, half as
        // boxes and half as polytopes.
        let mut sets = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                let b = AxisBox::new(
                    DVector::from_vec(vec![i as f64, j as f64]),
                    DVector::from_vec(vec![i as f64 + 1.0, j as f64 + 1.0]),
                )
                .unwrap();
                sets.push(if (i + j) % 2 == 0 {
                    ConvexSet::Box(b)
                } else {
                    ConvexSet::HPolytope(b.to_hpolytope())
                });
            }
        }
        sets.push(ConvexSet::point(DVector::from_vec(vec![10.0, 10.0])).unwrap());
        let pairs = intersecting_pairs(&sets, 1e-6).unwrap();
        let mut brute = Vec::new();
        for i in 0..sets.len() {
            for j in i + 1..sets.len() {
                if intersects(&sets[i], &sets[j], 1e-6).unwrap() {
                    brute.push((i, j));
                }
            }
        }
        assert_eq!(pairs, brute);
        // Neighbours including diagonal ones: 12 edge-sharing + 8 corner-sharing pairs.
        assert_eq!(pairs.len(), 20);
    }
}
