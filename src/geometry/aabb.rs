//! Axis-aligned boxes `{x : lb ≤ x ≤ ub}`.

use super::{check_finite, GeometryError, HPolytope};
use nalgebra::{DMatrix, DVector};

/// An axis-aligned box `{x : lb ≤ x ≤ ub}` with finite bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisBox {
    /// Lower corner.
    pub lb: DVector<f64>,
    /// Upper corner.
    pub ub: DVector<f64>,
}

impl AxisBox {
    /// A box from its corners; checks equal lengths, finiteness and `lb ≤ ub` entrywise.
    pub fn new(lb: DVector<f64>, ub: DVector<f64>) -> Result<Self, GeometryError> {
        let b = Self { lb, ub };
        b.validate()?;
        Ok(b)
    }

    /// Re-checks the invariants of [`AxisBox::new`] (the fields are public).
    pub fn validate(&self) -> Result<(), GeometryError> {
        if self.lb.len() != self.ub.len() {
            return Err(GeometryError::DimensionMismatch { expected: self.lb.len(), found: self.ub.len() });
        }
        if self.lb.is_empty() {
            return Err(GeometryError::ZeroDimension);
        }
        check_finite("lb", self.lb.as_slice())?;
        check_finite("ub", self.ub.as_slice())?;
        for (i, (&l, &u)) in self.lb.iter().zip(self.ub.iter()).enumerate() {
            if l > u {
                return Err(GeometryError::BoundsSwapped { index: i, lb: l, ub: u });
            }
        }
        Ok(())
    }

    /// Ambient dimension. (A box whose `lb` and `ub` differ in length, which only a struct
    /// literal can make, is treated as having the shorter length here and in the other
    /// infallible methods, and fails [`AxisBox::validate`].)
    pub fn dim(&self) -> usize {
        self.lb.len().min(self.ub.len())
    }

    /// Midpoint of the box.
    pub fn center(&self) -> DVector<f64> {
        DVector::from_fn(self.dim(), |i, _| 0.5 * (self.lb[i] + self.ub[i]))
    }

    /// Half of the edge length along every axis.
    pub fn half_widths(&self) -> DVector<f64> {
        DVector::from_fn(self.dim(), |i, _| 0.5 * (self.ub[i] - self.lb[i]))
    }

    /// True if `lb − tol ≤ x ≤ ub + tol`; false for a point of another dimension or with NaN.
    pub fn contains(&self, x: &DVector<f64>, tol: f64) -> bool {
        x.len() == self.lb.len()
            && x.len() == self.ub.len()
            && x.iter()
                .zip(self.lb.iter().zip(self.ub.iter()))
                .all(|(&xi, (&l, &u))| xi >= l - tol && xi <= u + tol)
    }

    /// True if the boxes overlap or touch: some point is within `tol` of both, i.e. the gap
    /// along every axis is at most `2·tol` (closed form, no LP); false for boxes of
    /// different dimensions.
    pub fn intersects(&self, other: &AxisBox, tol: f64) -> bool {
        self.dim() == other.dim()
            && (0..self.dim())
                .all(|i| self.lb[i] - tol <= other.ub[i] + tol && other.lb[i] - tol <= self.ub[i] + tol)
    }

    /// The common part of two boxes, `None` if they do not overlap (touching boxes give a
    /// flat box) or differ in dimension.
    pub fn intersection(&self, other: &AxisBox) -> Option<AxisBox> {
        let n = self.dim();
        if other.dim() != n {
            return None;
        }
        let lb = DVector::from_fn(n, |i, _| self.lb[i].max(other.lb[i]));
        let ub = DVector::from_fn(n, |i, _| self.ub[i].min(other.ub[i]));
        lb.iter().zip(ub.iter()).all(|(l, u)| l <= u).then_some(AxisBox { lb, ub })
    }

    /// The box as `[I; −I] x ≤ [ub; −lb]`.
    pub fn to_hpolytope(&self) -> HPolytope {
        let n = self.dim();
        let mut a = DMatrix::zeros(2 * n, n);
        let mut b = DVector::zeros(2 * n);
        for i in 0..n {
            a[(i, i)] = 1.0;
            b[i] = self.ub[i];
            a[(n + i, i)] = -1.0;
            b[n + i] = -self.lb[i];
        }
        HPolytope { a, b }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(lb: &[f64], ub: &[f64]) -> AxisBox {
        AxisBox::new(DVector::from_column_slice(lb), DVector::from_column_slice(ub)).unwrap()
    }

    #[test]
    fn swapped_bounds_name_the_index() {
        let e = AxisBox::new(DVector::from_vec(vec![1.0]), DVector::from_vec(vec![0.0])).unwrap_err();
        assert_eq!(e, GeometryError::BoundsSwapped { index: 0, lb: 1.0, ub: 0.0 });
        assert_eq!(e.to_string(), "lb[0]=1 > ub[0]=0");
    }

    #[test]
    fn nan_and_mismatch_are_rejected() {
        let e = AxisBox::new(DVector::from_vec(vec![0.0, f64::NAN]), DVector::from_vec(vec![1.0, 1.0]));
        assert!(matches!(e, Err(GeometryError::NonFinite { what: "lb", index: 1, .. })));
        let e = AxisBox::new(DVector::from_vec(vec![0.0]), DVector::from_vec(vec![1.0, 1.0]));
        assert_eq!(e, Err(GeometryError::DimensionMismatch { expected: 1, found: 2 }));
    }

    #[test]
    fn contains_center_and_hrep() {
        let b = bx(&[0.0, -1.0], &[2.0, 1.0]);
        assert_eq!(b.center(), DVector::from_vec(vec![1.0, 0.0]));
        assert!(b.contains(&DVector::from_vec(vec![2.0, 1.0]), 0.0));
        assert!(!b.contains(&DVector::from_vec(vec![2.1, 1.0]), 0.0));
        assert!(!b.contains(&DVector::from_vec(vec![1.0]), 0.0));
        let h = b.to_hpolytope();
        assert!(h.contains(&DVector::from_vec(vec![0.0, -1.0]), 0.0));
        assert!(!h.contains(&DVector::from_vec(vec![-0.1, 0.0]), 0.0));
    }

    #[test]
    fn box_intersection_closed_form() {
        let a = bx(&[0.0, 0.0], &[1.0, 1.0]);
        assert!(a.intersects(&bx(&[1.0, 0.5], &[2.0, 2.0]), 0.0), "shared face");
        assert!(!a.intersects(&bx(&[1.001, 0.5], &[2.0, 2.0]), 1e-6), "gap 1e-3");
        assert!(a.intersects(&bx(&[0.5, 0.5], &[0.6, 0.6]), 0.0));
        let i = a.intersection(&bx(&[1.0, 0.5], &[2.0, 2.0])).unwrap();
        assert_eq!(i.lb[0], 1.0);
        assert_eq!(i.ub[0], 1.0);
        assert!(a.intersection(&bx(&[1.5, 0.5], &[2.0, 2.0])).is_none());
    }
}
