//! The convex sets a graph of convex sets is made of.

use super::{check_finite, AxisBox, GeometryError, HPolytope};
use nalgebra::{DMatrix, DVector};

/// A convex region: a single point, an axis-aligned box or a polyhedron.
#[derive(Debug, Clone, PartialEq)]
pub enum ConvexSet {
    /// The singleton `{p}`.
    Point(DVector<f64>),
    /// An axis-aligned box.
    Box(AxisBox),
    /// A polyhedron `{x : A x ≤ b}`.
    HPolytope(HPolytope),
}

impl From<AxisBox> for ConvexSet {
    fn from(b: AxisBox) -> Self {
        ConvexSet::Box(b)
    }
}

impl From<HPolytope> for ConvexSet {
    fn from(p: HPolytope) -> Self {
        ConvexSet::HPolytope(p)
    }
}

impl ConvexSet {
    /// The singleton `{p}` after checking `p` is finite and nonempty.
    pub fn point(p: DVector<f64>) -> Result<Self, GeometryError> {
        let s = ConvexSet::Point(p);
        s.validate()?;
        Ok(s)
    }

    /// Checks the data of the variant (shapes, finiteness, box bounds in order).
    pub fn validate(&self) -> Result<(), GeometryError> {
        match self {
            ConvexSet::Point(p) if p.is_empty() => Err(GeometryError::ZeroDimension),
            ConvexSet::Point(p) => check_finite("point", p.as_slice()),
            ConvexSet::Box(b) => b.validate(),
            ConvexSet::HPolytope(h) => h.validate(),
        }
    }

    /// Ambient dimension.
    pub fn dim(&self) -> usize {
        match self {
            ConvexSet::Point(p) => p.len(),
            ConvexSet::Box(b) => b.dim(),
            ConvexSet::HPolytope(h) => h.dim(),
        }
    }

    /// True if `x` is within `tol` of the set: per coordinate for points and boxes, per
    /// half-space (`a_i·x ≤ b_i + tol·‖a_i‖`) for polyhedra. False for another dimension.
    pub fn contains(&self, x: &DVector<f64>, tol: f64) -> bool {
        match self {
            ConvexSet::Point(p) => {
                x.len() == p.len() && x.iter().zip(p.iter()).all(|(a, b)| (a - b).abs() <= tol)
            }
            ConvexSet::Box(b) => b.contains(x, tol),
            ConvexSet::HPolytope(h) => h.contains(x, tol),
        }
    }

    /// The set as half-spaces (a point `p` becomes `[I; −I] x ≤ [p; −p]`).
    pub fn to_hpolytope(&self) -> HPolytope {
        match self {
            ConvexSet::Point(p) => {
                let n = p.len();
                let mut a = DMatrix::zeros(2 * n, n);
                let mut b = DVector::zeros(2 * n);
                for i in 0..n {
                    a[(i, i)] = 1.0;
                    b[i] = p[i];
                    a[(n + i, i)] = -1.0;
                    b[n + i] = -p[i];
                }
                HPolytope { a, b }
            }
            ConvexSet::Box(b) => b.to_hpolytope(),
            ConvexSet::HPolytope(h) => h.clone(),
        }
    }

    /// Center and radius of the largest inscribed ball: `(p, 0)` for a point, the box
    /// center and smallest half-width for a box, [`HPolytope::chebyshev_center`] (one LP)
    /// for a polyhedron; `None` if the set is empty.
    pub fn chebyshev_center(&self) -> Result<Option<(DVector<f64>, f64)>, GeometryError> {
        self.validate()?;
        match self {
            ConvexSet::Point(p) => Ok(Some((p.clone(), 0.0))),
            ConvexSet::Box(b) => Ok(Some((b.center(), b.half_widths().min()))),
            ConvexSet::HPolytope(h) => h.chebyshev_center(),
        }
    }

    /// True if the set has no point (points and valid boxes never are; one LP for a
    /// polyhedron).
    pub fn is_empty(&self) -> Result<bool, GeometryError> {
        self.validate()?;
        match self {
            ConvexSet::HPolytope(h) => h.is_empty(),
            _ => Ok(false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_agree_with_their_hpolytopes() {
        let b = AxisBox::new(DVector::from_vec(vec![0.0, 0.0]), DVector::from_vec(vec![2.0, 1.0])).unwrap();
        let sets = [
            ConvexSet::point(DVector::from_vec(vec![0.5, 0.5])).unwrap(),
            ConvexSet::from(b.clone()),
            ConvexSet::from(b.to_hpolytope()),
        ];
        for s in &sets {
            assert_eq!(s.dim(), 2);
            assert!(!s.is_empty().unwrap());
            let (c, r) = s.chebyshev_center().unwrap().unwrap();
            assert!(s.contains(&c, 1e-9));
            let h = s.to_hpolytope();
            assert!(h.contains(&c, 1e-9));
            assert!(r <= 0.5 + 1e-6);
        }
        let (_, r) = sets[1].chebyshev_center().unwrap().unwrap();
        assert_eq!(r, 0.5);
        let (_, r) = sets[0].chebyshev_center().unwrap().unwrap();
        assert_eq!(r, 0.0);
        assert!(!sets[0].contains(&DVector::from_vec(vec![0.5, 0.6]), 1e-3));
    }

    #[test]
    fn malformed_literals_do_not_panic() {
        let b = AxisBox { lb: DVector::from_vec(vec![0.0, 0.0]), ub: DVector::from_vec(vec![1.0]) };
        let x = DVector::from_vec(vec![0.5, 0.5]);
        assert!(!b.contains(&x, 0.0));
        let _ = (b.center(), b.half_widths(), b.to_hpolytope(), b.intersects(&b, 0.0));
        let s = ConvexSet::Box(b);
        assert!(s.validate().is_err() && s.chebyshev_center().is_err() && s.is_empty().is_err());
        let h = HPolytope { a: DMatrix::identity(2, 2), b: DVector::from_vec(vec![1.0]) };
        assert!(!h.contains(&x, 0.0));
        let _ = h.normalized();
        assert!(h.chebyshev_center().is_err() && h.is_bounded().is_err());
        assert!(h.intersection(&h).is_err() && h.remove_redundant(1e-9).is_err());
        assert!(h.bounding_box().is_err());
        assert!(crate::geometry::estimate_extent(&h, 3, 0).is_err());
        let s = ConvexSet::HPolytope(h);
        assert!(crate::geometry::intersects(&s, &s, 1e-6).is_err());
    }

    #[test]
    fn bad_point_is_rejected() {
        let e = ConvexSet::point(DVector::from_vec(vec![0.0, f64::NAN])).unwrap_err();
        assert_eq!(e.to_string(), "point[1] = NaN is not finite");
        let raw = ConvexSet::Point(DVector::from_vec(vec![f64::NAN]));
        assert!(raw.chebyshev_center().is_err());
    }
}
