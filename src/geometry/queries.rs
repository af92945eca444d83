//! Intersection tests between convex sets.
//!
//! Meaning of `tol`: the sets intersect when some point `x` lies within `tol` of every
//! one of them (per axis for boxes, per half-space `a_i·x ≤ b_i + tol·‖a_i‖` for
//! polyhedra), so touching sets intersect, as in Drake's GCS edge construction. A point
//! set is never moved: it intersects when it lies within `tol` of all the other sets.
//! For two boxes this is the closed form `lb_a ≤ ub_b + 2·tol` per axis. Polyhedra need
//! one LP, `min t  s.t.  every set grown by t has a common point, t ≥ −1`, and intersect
//! iff `t* ≤ tol`; as the LP is accurate to about `1e-7` relative to the data, LP
//! verdicts use `max(tol, 1e-7·scale)`.

use super::lp::{self, LP_TOL};
use super::{check_tol, AxisBox, ConvexSet, GeometryError, HPolytope};
use crate::conic::ConicProgram;
use nalgebra::DVector;

/// Largest number of faces for which a 2-D polytope's vertices are enumerated directly.
const POLYGON_MAX_FACES: usize = 64;

/// Vertices of a bounded, non-degenerate 2-D polytope (None otherwise).
fn polygon_vertices(h: &HPolytope) -> Option<Vec<[f64; 2]>> {
    let m = h.a.nrows();
    if !(3..=POLYGON_MAX_FACES).contains(&m) {
        return None;
    }
    let scale = h.b.amax().max(1.0);
    let mut out = Vec::new();
    for i in 0..m {
        for j in i + 1..m {
            let (a1, a2) = ((h.a[(i, 0)], h.a[(i, 1)]), (h.a[(j, 0)], h.a[(j, 1)]));
            let det = a1.0 * a2.1 - a1.1 * a2.0;
            if det.abs() < 1e-12 * (a1.0.hypot(a1.1) * a2.0.hypot(a2.1)).max(1e-300) {
                continue;
            }
            let x = (h.b[i] * a2.1 - a1.1 * h.b[j]) / det;
            let y = (a1.0 * h.b[j] - h.b[i] * a2.0) / det;
            let inside = (0..m).all(|k| {
                let row = h.a[(k, 0)].hypot(h.a[(k, 1)]);
                h.a[(k, 0)] * x + h.a[(k, 1)] * y <= h.b[k] + 1e-12 * scale * row.max(1.0)
            });
            if inside {
                out.push([x, y]);
            }
        }
    }
    // Fewer than three distinct vertices: degenerate (a segment or a point) or unbounded.
    let distinct = out
        .iter()
        .filter(|p| out.iter().any(|q| (p[0] - q[0]).abs() + (p[1] - q[1]).abs() > 1e-12 * scale))
        .count();
    (distinct >= 3).then_some(out)
}

/// Exact test for two 2-D polygons (polytopes or boxes) by separating axes: convex polygons are
/// disjoint iff a face normal of one of them separates them; with `tol`, a separation of at most
/// `tol` counts as touching. None when a set is not a bounded, non-degenerate polygon.
fn intersects_polygons(a: &ConvexSet, b: &ConvexSet, tol: f64) -> Option<bool> {
    let poly = |s: &ConvexSet| match s {
        ConvexSet::HPolytope(h) => Some(h.clone()),
        ConvexSet::Box(b) => Some(b.to_hpolytope()),
        ConvexSet::Point(_) => None,
    };
    let (ha, hb) = (poly(a)?, poly(b)?);
    let (va, vb) = (polygon_vertices(&ha)?, polygon_vertices(&hb)?);
    let separates = |h: &HPolytope, other: &[[f64; 2]]| {
        (0..h.a.nrows()).any(|i| {
            let (x, y) = (h.a[(i, 0)], h.a[(i, 1)]);
            let gap = other.iter().map(|v| x * v[0] + y * v[1]).fold(f64::INFINITY, f64::min) - h.b[i];
            gap > tol * x.hypot(y)
        })
    };
    Some(!separates(&ha, &vb) && !separates(&hb, &va))
}

/// True if `a` and `b` intersect or touch (see the module doc for `tol`). No LP for pairs
/// involving a point or two boxes.
pub fn intersects(a: &ConvexSet, b: &ConvexSet, tol: f64) -> Result<bool, GeometryError> {
    intersects_all(&[a, b], tol)
}

/// True if all the sets have a common point (within `tol`, see the module doc), e.g.
/// region ∩ region ∩ subspace; one LP for all the polyhedra and boxes together. An empty
/// list is the whole space (true).
pub fn intersects_all(sets: &[&ConvexSet], tol: f64) -> Result<bool, GeometryError> {
    check_tol(tol)?;
    let Some(first) = sets.first() else {
        return Ok(true);
    };
    let n = first.dim();
    for s in sets {
        s.validate()?;
        if s.dim() != n {
            return Err(GeometryError::DimensionMismatch { expected: n, found: s.dim() });
        }
    }
    if let Some(p) = sets.iter().find_map(|s| match s {
        ConvexSet::Point(p) => Some(p),
        _ => None,
    }) {
        return Ok(sets.iter().all(|s| s.contains(p, tol)));
    }
    if let ([a, b], 2) = (sets, n) {
        if let Some(verdict) = intersects_polygons(a, b, tol) {
            return Ok(verdict);
        }
    }
    let boxes: Vec<&AxisBox> = sets
        .iter()
        .filter_map(|s| match s {
            ConvexSet::Box(b) => Some(b),
            _ => None,
        })
        .collect();
    let polys: Vec<&HPolytope> = sets
        .iter()
        .filter_map(|s| match s {
            ConvexSet::HPolytope(h) => Some(h),
            _ => None,
        })
        .collect();
    // Closed form for the boxes: the common box of all of them grown by tol.
    let mut lo = DVector::from_element(n, f64::NEG_INFINITY);
    let mut hi = DVector::from_element(n, f64::INFINITY);
    for b in &boxes {
        for k in 0..n {
            lo[k] = lo[k].max(b.lb[k] - tol);
            hi[k] = hi[k].min(b.ub[k] + tol);
        }
    }
    if (0..n).any(|k| lo[k] > hi[k]) {
        return Ok(false);
    }
    if polys.is_empty() {
        return Ok(true);
    }
    for h in &polys {
        if lp::has_infeasible_zero_row(&h.a, h.b.as_slice())
            || (!boxes.is_empty() && separated_from_box(h, &lo, &hi, tol))
        {
            return Ok(false);
        }
    }
    // Cheap acceptance: the center of the common (grown) box within tol of every polytope.
    if !boxes.is_empty() {
        let c = (&lo + &hi) * 0.5;
        if polys.iter().all(|h| h.contains(&c, tol)) {
            return Ok(true);
        }
    }
    let t_star = relaxation_lp(&boxes, &polys, n)?;
    let scale = polys.iter().map(|h| h.lp_scale()).fold(1.0, f64::max);
    Ok(t_star <= tol.max(LP_TOL * scale))
}

/// True if some row of `h` has the whole box `[lo, hi]` more than `tol` beyond it.
pub(crate) fn separated_from_box(h: &HPolytope, lo: &DVector<f64>, hi: &DVector<f64>, tol: f64) -> bool {
    (0..h.num_faces()).any(|i| {
        let mut min = 0.0;
        for k in 0..h.dim() {
            let a = h.a[(i, k)];
            if a > 0.0 {
                min += a * lo[k];
            } else if a < 0.0 {
                min += a * hi[k];
            }
        }
        // min is −∞ when the box is unbounded in a direction the row depends on.
        min > h.b[i] + tol * lp::row_norm(&h.a, i)
    })
}

/// `min t` such that every box and polytope grown by `t` share a point, `t ≥ −1`.
fn relaxation_lp(boxes: &[&AxisBox], polys: &[&HPolytope], n: usize) -> Result<f64, GeometryError> {
    let mut p = ConicProgram::new();
    let x = p.add_vars(n);
    let t = p.add_vars(1);
    let mut buf = Vec::with_capacity(n + 1);
    for b in boxes {
        for k in 0..n {
            p.add_le(&[(x + k, 1.0), (t, -1.0)], b.ub[k]);
            p.add_le(&[(x + k, -1.0), (t, -1.0)], -b.lb[k]);
        }
    }
    for h in polys {
        lp::add_rows(&mut p, &h.a, h.b.as_slice(), x, Some(t), &mut buf);
    }
    p.add_bounds(t, -1.0, f64::INFINITY);
    p.add_linear_cost(t, 1.0);
    let s = lp::solve(&p);
    if !s.is_solved() {
        return Err(lp::failure("the intersection test", &s));
    }
    Ok(s.x[t])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn bx(lb: &[f64], ub: &[f64]) -> ConvexSet {
        ConvexSet::Box(AxisBox::new(DVector::from_column_slice(lb), DVector::from_column_slice(ub)).unwrap())
    }

    fn hbox(lb: &[f64], ub: &[f64]) -> ConvexSet {
        ConvexSet::HPolytope(
            HPolytope::from_box(DVector::from_column_slice(lb), DVector::from_column_slice(ub)).unwrap(),
        )
    }

    fn triangle(shift: f64) -> ConvexSet {
        // x ≥ shift, y ≥ 0, x + y ≤ 1 + shift
        let a = DMatrix::from_row_slice(3, 2, &[-1.0, 0.0, 0.0, -1.0, 1.0, 1.0]);
        ConvexSet::HPolytope(HPolytope::new(a, DVector::from_vec(vec![-shift, 0.0, 1.0 + shift])).unwrap())
    }

    fn pt(x: &[f64]) -> ConvexSet {
        ConvexSet::point(DVector::from_column_slice(x)).unwrap()
    }

    #[test]
    fn boxes_touching_overlapping_separated() {
        let tol = 1e-6;
        for make in [bx, hbox] {
            let a = make(&[0.0, 0.0], &[1.0, 1.0]);
            assert!(intersects(&a, &make(&[1.0, 0.2], &[2.0, 0.8]), tol).unwrap(), "shared face");
            assert!(intersects(&a, &make(&[1.0, 1.0], &[2.0, 2.0]), tol).unwrap(), "shared corner");
            assert!(intersects(&a, &make(&[0.5, 0.5], &[2.0, 2.0]), tol).unwrap(), "overlap");
            assert!(!intersects(&a, &make(&[1.001, 0.0], &[2.0, 1.0]), tol).unwrap(), "gap 1e-3");
            assert!(!intersects(&a, &make(&[1.001, 1.001], &[2.0, 2.0]), tol).unwrap(), "diagonal gap");
        }
        // Mixed box / polytope.
        let a = bx(&[0.0, 0.0], &[1.0, 1.0]);
        assert!(intersects(&a, &hbox(&[1.0, 0.2], &[2.0, 0.8]), 1e-6).unwrap());
        assert!(!intersects(&a, &hbox(&[1.001, 0.2], &[2.0, 0.8]), 1e-6).unwrap());
    }

    #[test]
    fn polytopes_touching_and_separated() {
        let tol = 1e-6;
        let t0 = triangle(0.0);
        assert!(intersects(&t0, &triangle(0.5), tol).unwrap());
        assert!(intersects(&t0, &triangle(1.0), tol).unwrap(), "touch at a vertex");
        assert!(!intersects(&t0, &triangle(1.001), tol).unwrap());
        // The hypotenuse x + y = 1 touched by a box corner, then missed by 1e-3.
        assert!(intersects(&t0, &hbox(&[0.5, 0.5], &[1.0, 1.0]), tol).unwrap());
        assert!(intersects(&t0, &bx(&[0.5, 0.5], &[1.0, 1.0]), tol).unwrap());
        assert!(!intersects(&t0, &hbox(&[0.501, 0.5], &[1.0, 1.0]), tol).unwrap());
        assert!(!intersects(&t0, &bx(&[0.501, 0.5], &[1.0, 1.0]), tol).unwrap());
    }

    #[test]
    fn points_and_three_way() {
        let tol = 1e-6;
        let t0 = triangle(0.0);
        assert!(intersects(&pt(&[0.5, 0.5]), &t0, tol).unwrap());
        assert!(!intersects(&pt(&[0.5, 0.501]), &t0, tol).unwrap());
        assert!(intersects(&pt(&[1.0, 1.0]), &bx(&[0.0, 0.0], &[1.0, 1.0]), tol).unwrap());
        assert!(intersects(&pt(&[1.0, 1.0]), &pt(&[1.0, 1.0]), tol).unwrap());
        assert!(!intersects(&pt(&[1.0, 1.0]), &pt(&[1.0, 1.1]), tol).unwrap());
        // Two overlapping triangles and a thin box (a subspace) that meets both, or misses.
        let t1 = triangle(0.5);
        let sub = bx(&[0.6, 0.0], &[0.6, 1.0]);
        assert!(intersects_all(&[&t0, &t1, &sub], tol).unwrap());
        let sub = bx(&[0.2, 0.0], &[0.2, 1.0]);
        assert!(intersects(&t0, &sub, tol).unwrap());
        assert!(!intersects_all(&[&t0, &t1, &sub], tol).unwrap());
        assert!(intersects_all(&[], tol).unwrap());
    }

    #[test]
    fn errors() {
        let a = bx(&[0.0, 0.0], &[1.0, 1.0]);
        let b = bx(&[0.0], &[1.0]);
        assert_eq!(intersects(&a, &b, 1e-6), Err(GeometryError::DimensionMismatch { expected: 2, found: 1 }));
        assert!(matches!(intersects(&a, &a, f64::NAN), Err(GeometryError::InvalidTolerance { .. })));
        assert!(matches!(intersects(&a, &a, -1.0), Err(GeometryError::InvalidTolerance { .. })));
        let nan = ConvexSet::Point(DVector::from_vec(vec![f64::NAN, 0.0]));
        assert!(matches!(intersects(&a, &nan, 1e-6), Err(GeometryError::NonFinite { .. })));
        let swapped = ConvexSet::Box(AxisBox {
            lb: DVector::from_vec(vec![1.0, 0.0]),
            ub: DVector::from_vec(vec![0.0, 1.0]),
        });
        assert!(matches!(intersects(&a, &swapped, 1e-6), Err(GeometryError::BoundsSwapped { index: 0, .. })));
    }
}

#[cfg(test)]
mod polygon_tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A regular polygon (`k` faces, circumradius 1, rotated by `phase`) around `c`.
    fn polygon(c: [f64; 2], k: usize, phase: f64) -> HPolytope {
        let apothem = (std::f64::consts::PI / k as f64).cos();
        let mut a = DMatrix::zeros(k, 2);
        let mut b = DVector::zeros(k);
        for i in 0..k {
            let t = phase + 2.0 * std::f64::consts::PI * i as f64 / k as f64;
            a[(i, 0)] = t.cos();
            a[(i, 1)] = t.sin();
            b[i] = apothem + t.cos() * c[0] + t.sin() * c[1];
        }
        HPolytope::new(a, b).expect("polygon")
    }

    /// The prism `polygon × [0, 1]`: intersection tests on prisms take the LP path.
    fn prism(h: &HPolytope) -> ConvexSet {
        let m = h.a.nrows();
        let mut a = DMatrix::zeros(m + 2, 3);
        let mut b = DVector::zeros(m + 2);
        for i in 0..m {
            a[(i, 0)] = h.a[(i, 0)];
            a[(i, 1)] = h.a[(i, 1)];
            b[i] = h.b[i];
        }
        a[(m, 2)] = 1.0;
        b[m] = 1.0;
        a[(m + 1, 2)] = -1.0;
        ConvexSet::HPolytope(HPolytope::new(a, b).expect("prism"))
    }

    #[test]
    fn separating_axes_agree_with_the_lp() {
        let mut agree = 0;
        for i in 0..200 {
            let t = i as f64 * 0.37;
            let r = 0.8 + 1.6 * (i as f64 * 0.618_034).fract();
            let (p, q) =
                (polygon([0.0, 0.0], 3 + i % 5, t), polygon([r * t.cos(), r * t.sin()], 3 + i % 7, 0.5 * t));
            let (a, b) = (ConvexSet::HPolytope(p.clone()), ConvexSet::HPolytope(q.clone()));
            let fast = intersects(&a, &b, 1e-9).expect("2-D test");
            let lp = intersects(&prism(&p), &prism(&q), 1e-9).expect("3-D test");
            assert_eq!(fast, lp, "case {i}");
            agree += usize::from(fast);
        }
        // Both outcomes occur.
        assert!(agree > 20 && agree < 180, "{agree} intersecting of 200");
    }

    #[test]
    fn touching_polygons_intersect() {
        // Two unit squares sharing one corner only.
        let sq = |x: f64, y: f64| {
            ConvexSet::Box(
                AxisBox::new(DVector::from_vec(vec![x, y]), DVector::from_vec(vec![x + 1.0, y + 1.0]))
                    .expect("box"),
            )
        };
        let diamond = {
            let a = DMatrix::from_row_slice(4, 2, &[1.0, 1.0, -1.0, 1.0, 1.0, -1.0, -1.0, -1.0]);
            ConvexSet::HPolytope(
                HPolytope::new(a, DVector::from_vec(vec![1.0, 1.0, 1.0, 1.0])).expect("diamond"),
            )
        };
        assert!(intersects(&sq(1.0, 0.0), &diamond, 1e-9).expect("test"));
        assert!(!intersects(&sq(1.001, 0.0), &diamond, 1e-9).expect("test"));
    }
}
