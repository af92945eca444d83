//! Linear constraints of trajectory segments and joints, in conic form for the graph:
//! regions, duration bounds, exact velocity bounds, the derivative-bound surrogate
//! (thesis eq. 3.10), continuity and its surrogate (eq. 3.12, 3.14), zero derivatives.

use super::layout::Layout;
use super::problem::Bounds;
use crate::gcs::{AffineExpr, ConeType, Constraint};
use crate::geometry::ConvexSet;

/// Rows putting the point whose coordinate j is variable `var(j)` into `set`.
pub fn point_in_set(set: &ConvexSet, var: impl Fn(usize) -> usize) -> Vec<Constraint> {
    match set {
        ConvexSet::Point(p) => {
            let rows = (0..p.len()).map(|j| AffineExpr::new(vec![(var(j), 1.0)], -p[j])).collect();
            vec![Constraint { cone: ConeType::Zero, rows }]
        }
        ConvexSet::Box(b) => {
            let mut rows = Vec::with_capacity(2 * b.lb.len());
            for j in 0..b.lb.len() {
                if b.lb[j].is_finite() {
                    rows.push(AffineExpr::new(vec![(var(j), 1.0)], -b.lb[j]));
                }
                if b.ub[j].is_finite() {
                    rows.push(AffineExpr::new(vec![(var(j), -1.0)], b.ub[j]));
                }
            }
            vec![Constraint { cone: ConeType::Nonneg, rows }]
        }
        ConvexSet::HPolytope(h) => {
            let rows = (0..h.a.nrows())
                .map(|i| {
                    let terms = (0..h.a.ncols())
                        .filter(|&j| h.a[(i, j)] != 0.0)
                        .map(|j| (var(j), -h.a[(i, j)]))
                        .collect();
                    AffineExpr::new(terms, h.b[i])
                })
                .collect();
            vec![Constraint { cone: ConeType::Nonneg, rows }]
        }
    }
}

/// Every control point of the segment in `region` (the whole curve then stays inside it).
pub fn control_points_in_region(l: &Layout, region: &ConvexSet) -> Vec<Constraint> {
    (0..=l.order).flat_map(|k| point_in_set(region, |j| l.r(k, j))).collect()
}

/// `h_min ≤ h ≤ h_max`.
pub fn duration_bounds(l: &Layout, h_min: f64, h_max: f64) -> Constraint {
    let mut rows = vec![AffineExpr::new(vec![(l.h(), 1.0)], -h_min)];
    if h_max.is_finite() {
        rows.push(AffineExpr::new(vec![(l.h(), -1.0)], h_max));
    }
    Constraint { cone: ConeType::Nonneg, rows }
}

/// `lb·h·s ≤ e ≤ ub·h·s` for a derivative control point expression `e` (rows appended).
fn scaled_bounds_rows(rows: &mut Vec<AffineExpr>, e: AffineExpr, h: usize, lb: f64, ub: f64, s: f64) {
    if ub.is_finite() {
        let mut t: Vec<_> = e.terms.iter().map(|&(i, c)| (i, -c)).collect();
        t.push((h, ub * s));
        rows.push(AffineExpr::new(t, 0.0));
    }
    if lb.is_finite() {
        let mut t = e.terms;
        t.push((h, -lb * s));
        rows.push(AffineExpr::new(t, 0.0));
    }
}

/// Exact velocity bounds: every control point of `ṙ` in `h·[lb, ub]` (thesis eq. 3.6a).
pub fn velocity_bounds(l: &Layout, b: &Bounds) -> Constraint {
    derivative_bound_surrogate(l, 1, b, 1.0)
}

/// The surrogate `r⁽ᴺ⁾ ∈ h0^{N−1}·h·D` on every control point of `r⁽ᴺ⁾` (thesis eq. 3.10).
pub fn derivative_bound_surrogate(l: &Layout, order: usize, b: &Bounds, h0: f64) -> Constraint {
    let mut rows = Vec::new();
    if order <= l.order {
        let s = h0.powi(order as i32 - 1);
        for i in 0..=l.order - order {
            for j in 0..l.n {
                scaled_bounds_rows(&mut rows, l.derivative_cp(order, i, j, 1.0), l.h(), b.lb[j], b.ub[j], s);
            }
        }
    }
    Constraint { cone: ConeType::Nonneg, rows }
}

/// The McCormick surrogate `r⁽ᴺ⁾ ∈ (α·h + β)·D` for `h ∈ [lo, hi]`, where `α·h + β` is the
/// secant of hᴺ over the interval (thesis eq. 3.9): it over-estimates hᴺ there, so the
/// surrogate relaxes the true bound on that interval.
pub fn derivative_bound_mccormick(l: &Layout, order: usize, b: &Bounds, lo: f64, hi: f64) -> Constraint {
    let n = order as i32;
    let (alpha, beta) = if hi > lo {
        let a = (hi.powi(n) - lo.powi(n)) / (hi - lo);
        (a, lo.powi(n) - a * lo)
    } else {
        (0.0, lo.powi(n))
    };
    let mut rows = Vec::new();
    if order <= l.order {
        for i in 0..=l.order - order {
            for j in 0..l.n {
                let e = l.derivative_cp(order, i, j, 1.0);
                // ub·(α h + β) − e ≥ 0   and   e − lb·(α h + β) ≥ 0.
                for (sign, bound) in [(-1.0, b.ub[j]), (1.0, b.lb[j])] {
                    if bound.is_finite() {
                        let mut t: Vec<_> = e.terms.iter().map(|&(v, c)| (v, sign * c)).collect();
                        t.push((l.h(), -sign * bound * alpha));
                        rows.push(AffineExpr::new(t, -sign * bound * beta));
                    }
                }
            }
        }
    }
    Constraint { cone: ConeType::Nonneg, rows }
}

/// Velocity bounds at one end of a segment: `r'(end) ∈ h·[lb, ub]`.
pub fn endpoint_velocity_bounds(l: &Layout, at_end: bool, b: &Bounds) -> Constraint {
    let mut rows = Vec::new();
    for j in 0..l.n {
        scaled_bounds_rows(&mut rows, l.derivative_at(1, at_end, j, 1.0), l.h(), b.lb[j], b.ub[j], 1.0);
    }
    Constraint { cone: ConeType::Nonneg, rows }
}

/// C0 across an edge: the last point of `u` equals the first point of `v`.
pub fn position_continuity(u: &Layout, v: &Layout) -> Constraint {
    let rows = (0..u.n)
        .map(|j| AffineExpr::new(vec![(u.endpoint(true, j), 1.0), (v.endpoint(false, j), -1.0)], 0.0))
        .collect();
    Constraint { cone: ConeType::Zero, rows }
}

/// The continuity surrogate `r_u⁽ᴺ⁾(1)·h0_v^N = r_v⁽ᴺ⁾(0)·h0_u^N` for N = 1..=k (eq. 3.14).
pub fn continuity_surrogate(u: &Layout, v: &Layout, k: usize, h0_u: f64, h0_v: f64) -> Option<Constraint> {
    let mut rows = Vec::new();
    for order in 1..=k.min(u.order).min(v.order) {
        let (su, sv) = (h0_v.powi(order as i32), h0_u.powi(order as i32));
        for j in 0..u.n {
            let mut e = u.derivative_at(order, true, j, su);
            e.terms.extend(v.derivative_at(order, false, j, -sv).terms);
            rows.push(e);
        }
    }
    (!rows.is_empty()).then_some(Constraint { cone: ConeType::Zero, rows })
}

/// `r⁽ᴺ⁾ = 0` at one end for N = 1..=k (q's derivatives vanish there since h > 0).
pub fn zero_derivatives(l: &Layout, at_end: bool, k: usize) -> Option<Constraint> {
    let rows: Vec<_> = (1..=k.min(l.order))
        .flat_map(|order| (0..l.n).map(move |j| l.derivative_at(order, at_end, j, 1.0)))
        .collect();
    (!rows.is_empty()).then_some(Constraint { cone: ConeType::Zero, rows })
}
