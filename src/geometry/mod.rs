//! Convex sets and the queries GCS needs on them.
//!
//! Sets: [`ConvexSet`] (a point, an [`AxisBox`] or an [`HPolytope`] `{x : A x ≤ b}`) and
//! [`VPolytope`] (vertices, converted to half-spaces by an exact convex hull). Queries:
//! containment, Chebyshev center, emptiness, boundedness, bounding box, redundancy removal,
//! [`intersects`] / [`intersects_all`] / [`intersecting_pairs`] (graph edges) and
//! [`estimate_extent`] (thesis Algorithm 1). Every LP goes through [`crate::conic`].
//! Nothing here panics on bad data: shapes, NaN, swapped bounds and empty sets are
//! reported as [`GeometryError`]s.

mod aabb;
mod convex_set;
mod error;
mod extent;
mod hpolytope;
mod hull;
mod hull_nd;
mod lp;
mod pairs;
mod queries;
mod redundancy;
mod vpolytope;

#[cfg(test)]
mod benchmark_tests;

pub use aabb::AxisBox;
pub use convex_set::ConvexSet;
pub use error::GeometryError;
pub use extent::estimate_extent;
pub use hpolytope::{HPolytope, CHEBYSHEV_RADIUS_CAP};
pub use pairs::intersecting_pairs;
pub use queries::{intersects, intersects_all};
pub use vpolytope::VPolytope;

/// Errors with the first non-finite entry of `v`, named `what`.
pub(crate) fn check_finite(what: &'static str, v: &[f64]) -> Result<(), GeometryError> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(GeometryError::NonFinite { what, index, value }),
        None => Ok(()),
    }
}

/// Errors unless `tol` is finite and nonnegative.
pub(crate) fn check_tol(tol: f64) -> Result<(), GeometryError> {
    if tol.is_finite() && tol >= 0.0 {
        Ok(())
    } else {
        Err(GeometryError::InvalidTolerance { value: tol })
    }
}
