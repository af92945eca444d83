//! Continuous revolute joints: the angle is unbounded and wraps around every 2π rad. The
//! planner works with unwrapped angles and gives the graph shifted copies (±2π) of the
//! regions that reach past ±π/2 on such a joint, and of the target points there, so that a
//! motion across ±π finds intersecting regions and the goal angle modulo 2π. Regions must be
//! narrower than π on these joints (then a region and its copies never overlap, and the
//! straight segment between two points of a region is the short way round).

use super::problem::{EdgeRule, Subgraph};
use crate::geometry::{AxisBox, ConvexSet, HPolytope};
use nalgebra::DVector;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// `set` translated by `shift`.
pub fn shifted(set: &ConvexSet, shift: &DVector<f64>) -> ConvexSet {
    match set {
        ConvexSet::Point(p) => ConvexSet::Point(p + shift),
        ConvexSet::Box(b) => ConvexSet::Box(AxisBox { lb: &b.lb + shift, ub: &b.ub + shift }),
        ConvexSet::HPolytope(h) => ConvexSet::HPolytope(HPolytope { a: h.a.clone(), b: &h.b + &h.a * shift }),
    }
}

/// Lower and upper bounds of `set` on each coordinate of `coords`.
fn extents(set: &ConvexSet, coords: &[usize]) -> Result<Vec<(f64, f64)>, String> {
    let (lb, ub) = match set {
        ConvexSet::Point(p) => (p.clone(), p.clone()),
        ConvexSet::Box(b) => (b.lb.clone(), b.ub.clone()),
        ConvexSet::HPolytope(h) => h.bounding_box().map_err(|e| e.to_string())?,
    };
    Ok(coords.iter().map(|&c| (lb[c], ub[c])).collect())
}

/// The shifts (multiples of 2π on the continuous coordinates `coords`, not all zero) under
/// which copies of a set with extents `ext` on them are useful.
fn shifts(ext: &[(f64, f64)], n: usize, coords: &[usize]) -> Vec<DVector<f64>> {
    let mut out = vec![DVector::zeros(n)];
    for (&c, &(lo, hi)) in coords.iter().zip(ext) {
        let mut options = vec![0.0];
        if lo < -FRAC_PI_2 {
            options.push(TAU);
        }
        if hi > FRAC_PI_2 {
            options.push(-TAU);
        }
        out = out
            .iter()
            .flat_map(|s| {
                options.iter().map(move |&o| {
                    let mut t = s.clone();
                    t[c] += o;
                    t
                })
            })
            .collect();
    }
    out.into_iter().filter(|s| s.amax() > 0.0).collect()
}

/// Adds the wrapped copies to every subgraph of order ≥ 1 and to the target subgraph
/// `target`. `names` are the coordinate names (for errors).
pub fn wrap_continuous(
    subgraphs: &mut [Subgraph],
    coords: &[usize],
    names: &[String],
    target: usize,
) -> Result<(), String> {
    if coords.is_empty() {
        return Ok(());
    }
    for (gi, g) in subgraphs.iter_mut().enumerate() {
        if g.order == 0 && gi != target {
            continue;
        }
        if g.order > 0 && matches!(g.edges, EdgeRule::Explicit(_)) {
            return Err(format!(
                "subgraphs[{gi}].edges: explicit edges cannot be combined with the continuous joint(s) {}; use \"intersecting\"",
                coords.iter().map(|&c| names[c].as_str()).collect::<Vec<_>>().join(", ")
            ));
        }
        let mut copies = Vec::new();
        for (ri, r) in g.regions.iter().enumerate() {
            let ext = extents(r, coords)?;
            for (&c, &(lo, hi)) in coords.iter().zip(&ext) {
                if hi - lo >= PI {
                    return Err(format!(
                        "subgraphs[{gi}].regions[{ri}]: spans {:.4} rad on the continuous joint `{}`; regions must be narrower than π there",
                        hi - lo,
                        names[c]
                    ));
                }
            }
            copies.extend(shifts(&ext, r.dim(), coords).iter().map(|s| shifted(r, s)));
        }
        g.regions.extend(copies);
    }
    Ok(())
}
