//! Polyhedra in half-space form `{x : A x ≤ b}`.

use super::lp::{self, LP_TOL};
use super::{check_finite, AxisBox, GeometryError};
use crate::conic::{ConicProgram, ConicStatus};
use nalgebra::{DMatrix, DVector};

/// Largest Chebyshev radius reported: for sets containing arbitrarily large balls
/// (unbounded ones) [`HPolytope::chebyshev_center`] stops at this radius.
pub const CHEBYSHEV_RADIUS_CAP: f64 = 1e6;

/// Lower and upper axis extents and the LP optima that attain them.
pub(crate) type Extremes = (DVector<f64>, DVector<f64>, Vec<DVector<f64>>);

/// A polyhedron `{x : A x ≤ b}` (not necessarily bounded or nonempty).
#[derive(Debug, Clone, PartialEq)]
pub struct HPolytope {
    /// Constraint matrix, one row per half-space.
    pub a: DMatrix<f64>,
    /// Right-hand side, one entry per row of `a`.
    pub b: DVector<f64>,
}

impl HPolytope {
    /// `{x : A x ≤ b}` after checking shapes and finiteness. All-zero rows with `b_i ≥ 0`
    /// (always satisfied) are dropped; all-zero rows with `b_i < 0` are kept, they make the
    /// set empty (see [`HPolytope::is_empty`]).
    pub fn new(a: DMatrix<f64>, b: DVector<f64>) -> Result<Self, GeometryError> {
        let p = Self { a, b };
        p.validate()?;
        let keep: Vec<usize> = (0..p.a.nrows())
            .filter(|&i| p.b[i] < 0.0 || (0..p.a.ncols()).any(|j| p.a[(i, j)] != 0.0))
            .collect();
        if keep.len() == p.a.nrows() {
            return Ok(p);
        }
        Ok(p.select_rows(&keep))
    }

    /// Re-checks the invariants of [`HPolytope::new`] (the fields are public): `b` has one
    /// entry per row, at least one column, every entry finite.
    pub fn validate(&self) -> Result<(), GeometryError> {
        if self.b.len() != self.a.nrows() {
            return Err(GeometryError::DimensionMismatch { expected: self.a.nrows(), found: self.b.len() });
        }
        if self.a.ncols() == 0 {
            return Err(GeometryError::ZeroDimension);
        }
        for j in 0..self.a.ncols() {
            for i in 0..self.a.nrows() {
                let v = self.a[(i, j)];
                if !v.is_finite() {
                    return Err(GeometryError::NonFiniteEntry { what: "A", row: i, col: j, value: v });
                }
            }
        }
        check_finite("b", self.b.as_slice())
    }

    /// The box `{x : lb ≤ x ≤ ub}` as 2n half-spaces; validated like [`AxisBox::new`].
    pub fn from_box(lb: DVector<f64>, ub: DVector<f64>) -> Result<Self, GeometryError> {
        Ok(AxisBox::new(lb, ub)?.to_hpolytope())
    }

    /// Ambient dimension (columns of `a`).
    pub fn dim(&self) -> usize {
        self.a.ncols()
    }

    /// Number of half-spaces (rows of `a`), redundant ones included.
    pub fn num_faces(&self) -> usize {
        self.a.nrows()
    }

    /// The polytope made of the given rows (valid indices), in that order.
    pub(crate) fn select_rows(&self, rows: &[usize]) -> HPolytope {
        HPolytope { a: self.a.select_rows(rows), b: self.b.select_rows(rows) }
    }

    /// True if `a_i·x ≤ b_i + tol·‖a_i‖` for every row, i.e. `x` is within distance `tol` of
    /// every half-space; false for a point of another dimension or with NaN.
    pub fn contains(&self, x: &DVector<f64>, tol: f64) -> bool {
        x.len() == self.dim()
            && self.b.len() == self.num_faces()
            && (0..self.num_faces())
                .all(|i| lp::row_dot(&self.a, i, x.as_slice()) <= self.b[i] + tol * lp::row_norm(&self.a, i))
    }

    /// The same set with every nonzero row scaled to unit Euclidean norm.
    pub fn normalized(&self) -> HPolytope {
        let mut p = self.clone();
        for i in 0..p.num_faces().min(p.b.len()) {
            let n = lp::row_norm(&p.a, i);
            if n > 0.0 {
                p.a.row_mut(i).unscale_mut(n);
                p.b[i] /= n;
            }
        }
        p
    }

    /// `self ∩ other`, by stacking the rows (no redundancy removal).
    pub fn intersection(&self, other: &HPolytope) -> Result<HPolytope, GeometryError> {
        self.validate()?;
        other.validate()?;
        if self.dim() != other.dim() {
            return Err(GeometryError::DimensionMismatch { expected: self.dim(), found: other.dim() });
        }
        let (m1, m2, n) = (self.num_faces(), other.num_faces(), self.dim());
        let mut a = DMatrix::zeros(m1 + m2, n);
        a.rows_mut(0, m1).copy_from(&self.a);
        a.rows_mut(m1, m2).copy_from(&other.a);
        let mut b = DVector::zeros(m1 + m2);
        b.rows_mut(0, m1).copy_from(&self.b);
        b.rows_mut(m1, m2).copy_from(&other.b);
        Ok(HPolytope { a, b })
    }

    /// Typical distance of the half-spaces from the origin, plus one: LP verdicts are
    /// trusted to `1e-7` times this.
    pub(crate) fn lp_scale(&self) -> f64 {
        let mut s: f64 = 0.0;
        for i in 0..self.num_faces() {
            let n = lp::row_norm(&self.a, i);
            if n > 0.0 {
                s = s.max(self.b[i].abs() / n);
            }
        }
        1.0 + s
    }

    /// Center and radius of the largest inscribed ball: solves
    /// `min t  s.t.  a_i·x − ‖a_i‖·t ≤ b_i,  t ≥ −CHEBYSHEV_RADIUS_CAP` and returns
    /// `(x, max(−t, 0))`. `None` if the set is empty (`t > 1e-7·scale`); a lower-dimensional
    /// set has radius 0; the radius is capped at [`CHEBYSHEV_RADIUS_CAP`] (e.g. for a
    /// half-space).
    pub fn chebyshev_center(&self) -> Result<Option<(DVector<f64>, f64)>, GeometryError> {
        self.validate()?;
        if lp::has_infeasible_zero_row(&self.a, self.b.as_slice()) {
            return Ok(None);
        }
        let n = self.dim();
        let mut p = ConicProgram::new();
        let x = p.add_vars(n);
        let t = p.add_vars(1);
        let mut buf = Vec::with_capacity(n + 1);
        lp::add_rows(&mut p, &self.a, self.b.as_slice(), x, Some(t), &mut buf);
        p.add_bounds(t, -CHEBYSHEV_RADIUS_CAP, f64::INFINITY);
        p.add_linear_cost(t, 1.0);
        let s = lp::solve(&p);
        if !s.is_solved() {
            return Err(lp::failure("the Chebyshev center", &s));
        }
        let depth = s.x[t];
        if depth > LP_TOL * self.lp_scale() {
            return Ok(None);
        }
        Ok(Some((DVector::from_column_slice(&s.x[x..x + n]), (-depth).max(0.0))))
    }

    /// True if no point satisfies every row (to the LP accuracy, `1e-7·scale`; one LP).
    pub fn is_empty(&self) -> Result<bool, GeometryError> {
        Ok(self.chebyshev_center()?.is_none())
    }

    /// True if the set is bounded. Tests the recession cone `{d : A d ≤ 0} = {0}`: `A` must
    /// have rank `n` and a strictly positive `y` with `Aᵀ y = 0` must exist (one small LP).
    /// Empty sets count as bounded.
    pub fn is_bounded(&self) -> Result<bool, GeometryError> {
        self.validate()?;
        let unit = self.normalized();
        let (m, n) = (unit.num_faces(), unit.dim());
        let cone_trivial = m > n && full_column_rank(&unit.a) && {
            // Aᵀ y = 0, y ≥ 1 feasible?
            let mut p = ConicProgram::new();
            let y = p.add_vars(m);
            let mut buf = Vec::with_capacity(m);
            for j in 0..n {
                buf.clear();
                buf.extend((0..m).filter(|&i| unit.a[(i, j)] != 0.0).map(|i| (y + i, unit.a[(i, j)])));
                p.add_eq(&buf, 0.0);
            }
            for i in 0..m {
                p.add_bounds(y + i, 1.0, f64::INFINITY);
            }
            let s = lp::solve(&p);
            match s.status {
                ConicStatus::Solved => true,
                ConicStatus::Infeasible => false,
                _ => return Err(lp::failure("the boundedness test", &s)),
            }
        };
        if cone_trivial {
            return Ok(true);
        }
        self.is_empty()
    }

    /// Smallest axis-aligned box `(lb, ub)` containing the set (2n LPs).
    /// Errors: [`GeometryError::Empty`], or [`GeometryError::Unbounded`] naming the axis.
    pub fn bounding_box(&self) -> Result<(DVector<f64>, DVector<f64>), GeometryError> {
        let (lb, ub) = self.axis_extents()?;
        for k in 0..self.dim() {
            if !lb[k].is_finite() {
                return Err(GeometryError::Unbounded { what: format!("below along axis {k}") });
            }
            if !ub[k].is_finite() {
                return Err(GeometryError::Unbounded { what: format!("above along axis {k}") });
            }
        }
        Ok((lb, ub))
    }

    /// Like [`HPolytope::bounding_box`] but with `±∞` on unbounded sides.
    pub fn axis_extents(&self) -> Result<(DVector<f64>, DVector<f64>), GeometryError> {
        let (lb, ub, _) = self.axis_extremes()?;
        Ok((lb, ub))
    }

    /// [`HPolytope::axis_extents`] plus the optimal points of its bounded LPs (points of
    /// the set, up to the LP accuracy).
    pub(crate) fn axis_extremes(&self) -> Result<Extremes, GeometryError> {
        self.validate()?;
        if lp::has_infeasible_zero_row(&self.a, self.b.as_slice()) {
            return Err(GeometryError::Empty);
        }
        let n = self.dim();
        let mut lb = DVector::zeros(n);
        let mut ub = DVector::zeros(n);
        let mut points = Vec::with_capacity(2 * n);
        let mut buf = Vec::with_capacity(n);
        let mut base = ConicProgram::new();
        let x = base.add_vars(n);
        lp::add_rows(&mut base, &self.a, self.b.as_slice(), x, None, &mut buf);
        for k in 0..n {
            for (sign, out) in [(1.0, &mut lb), (-1.0, &mut ub)] {
                let mut p = base.clone();
                p.add_linear_cost(x + k, sign);
                let s = lp::solve(&p);
                out[k] = match s.status {
                    ConicStatus::Solved => {
                        points.push(DVector::from_column_slice(&s.x[x..x + n]));
                        s.x[x + k]
                    }
                    ConicStatus::Unbounded => -sign * f64::INFINITY,
                    _ => return Err(lp::failure("the bounding box", &s)),
                };
            }
        }
        Ok((lb, ub, points))
    }
}

/// True if the columns of `a` are linearly independent (relative tolerance 1e-10).
fn full_column_rank(a: &DMatrix<f64>) -> bool {
    if a.nrows() < a.ncols() {
        return false;
    }
    let sv = a.singular_values();
    let max = sv.max();
    max > 0.0 && sv.iter().all(|&s| s > 1e-10 * max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(rows: &[&[f64]], b: &[f64]) -> HPolytope {
        let n = rows[0].len();
        let a = DMatrix::from_row_iterator(rows.len(), n, rows.iter().flat_map(|r| r.iter().copied()));
        HPolytope::new(a, DVector::from_column_slice(b)).unwrap()
    }

    fn triangle() -> HPolytope {
        // x ≥ 0, y ≥ 0, x + y ≤ 1
        poly(&[&[-1.0, 0.0], &[0.0, -1.0], &[1.0, 1.0]], &[0.0, 0.0, 1.0])
    }

    #[test]
    fn validation_names_the_value() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, f64::NAN, 1.0]);
        let e = HPolytope::new(a, DVector::from_vec(vec![1.0, 1.0])).unwrap_err();
        assert!(matches!(e, GeometryError::NonFiniteEntry { what: "A", row: 1, col: 0, .. }), "{e}");
        let e = HPolytope::new(DMatrix::identity(2, 2), DVector::from_vec(vec![1.0])).unwrap_err();
        assert_eq!(e, GeometryError::DimensionMismatch { expected: 2, found: 1 });
        let e = HPolytope::new(DMatrix::identity(1, 1), DVector::from_vec(vec![f64::INFINITY])).unwrap_err();
        assert_eq!(e.to_string(), "b[0] = inf is not finite");
    }

    #[test]
    fn zero_rows() {
        let p = poly(&[&[1.0, 0.0], &[0.0, 0.0]], &[1.0, 2.0]);
        assert_eq!(p.num_faces(), 1);
        let p = poly(&[&[1.0, 0.0], &[0.0, 0.0]], &[1.0, -2.0]);
        assert_eq!(p.num_faces(), 2);
        assert!(p.is_empty().unwrap());
        assert!(!p.contains(&DVector::from_vec(vec![0.0, 0.0]), 1e-9));
    }

    #[test]
    fn chebyshev_box_and_triangle() {
        let b = HPolytope::from_box(DVector::from_vec(vec![0.0, 0.0]), DVector::from_vec(vec![4.0, 1.0]))
            .unwrap();
        let (c, r) = b.chebyshev_center().unwrap().unwrap();
        assert!((r - 0.5).abs() < 1e-6, "{r}");
        assert!((c[1] - 0.5).abs() < 1e-6 && c[0] > 0.5 - 1e-6 && c[0] < 3.5 + 1e-6);
        // Right isosceles triangle with legs 1: inradius (2 − √2)/2, center (r, r).
        let (c, r) = triangle().chebyshev_center().unwrap().unwrap();
        let r0 = (2.0 - 2f64.sqrt()) / 2.0;
        assert!((r - r0).abs() < 1e-6 && (c[0] - r0).abs() < 1e-6 && (c[1] - r0).abs() < 1e-6);
    }

    #[test]
    fn emptiness_and_boundedness() {
        let t = triangle();
        assert!(!t.is_empty().unwrap());
        assert!(t.is_bounded().unwrap());
        let slab = poly(&[&[1.0, 0.0], &[-1.0, 0.0]], &[1.0, 1.0]);
        assert!(!slab.is_bounded().unwrap());
        assert!(!slab.is_empty().unwrap());
        let (_, r) = slab.chebyshev_center().unwrap().unwrap();
        assert!((r - 1.0).abs() < 1e-6);
        let half = poly(&[&[1.0, 1.0]], &[1.0]);
        let (_, r) = half.chebyshev_center().unwrap().unwrap();
        assert!((r - CHEBYSHEV_RADIUS_CAP).abs() < 1.0, "{r}");
        let cone = poly(&[&[-1.0, 0.0], &[0.0, -1.0], &[-1.0, -1.0]], &[0.0, 0.0, 0.0]);
        assert!(!cone.is_bounded().unwrap());
        let empty = poly(&[&[1.0, 0.0], &[-1.0, 0.0]], &[0.0, -1e-3]);
        assert!(empty.is_empty().unwrap());
        assert!(empty.chebyshev_center().unwrap().is_none());
        assert!(empty.is_bounded().unwrap());
        // A segment (equalities as two inequalities) is nonempty with radius 0.
        let seg = poly(&[&[0.0, 1.0], &[0.0, -1.0], &[1.0, 0.0], &[-1.0, 0.0]], &[0.5, -0.5, 1.0, 0.0]);
        let (c, r) = seg.chebyshev_center().unwrap().unwrap();
        assert!(r.abs() < 1e-6 && (c[1] - 0.5).abs() < 1e-6);
        assert!(seg.is_bounded().unwrap());
    }

    #[test]
    fn whole_space_has_no_rows() {
        let all = HPolytope::new(DMatrix::zeros(0, 3), DVector::zeros(0)).unwrap();
        assert_eq!((all.dim(), all.num_faces()), (3, 0));
        assert!(all.contains(&DVector::from_element(3, 1e9), 0.0));
        assert!(!all.is_empty().unwrap());
        assert!(!all.is_bounded().unwrap());
        let (_, r) = all.chebyshev_center().unwrap().unwrap();
        assert!((r - CHEBYSHEV_RADIUS_CAP).abs() < 1.0);
        assert!(matches!(all.bounding_box(), Err(GeometryError::Unbounded { .. })));
        let e = HPolytope::new(DMatrix::zeros(0, 0), DVector::zeros(0)).unwrap_err();
        assert_eq!(e, GeometryError::ZeroDimension);
    }

    #[test]
    fn bounding_box_and_intersection() {
        let (lb, ub) = triangle().bounding_box().unwrap();
        for k in 0..2 {
            assert!(lb[k].abs() < 1e-6 && (ub[k] - 1.0).abs() < 1e-6);
        }
        let slab = poly(&[&[1.0, 0.0], &[-1.0, 0.0]], &[1.0, 1.0]);
        let e = slab.bounding_box().unwrap_err();
        assert!(matches!(e, GeometryError::Unbounded { .. }), "{e}");
        let i = triangle().intersection(&slab).unwrap();
        assert_eq!(i.num_faces(), 5);
        let other = HPolytope::from_box(DVector::zeros(3), DVector::from_element(3, 1.0)).unwrap();
        assert!(matches!(triangle().intersection(&other), Err(GeometryError::DimensionMismatch { .. })));
    }

    #[test]
    fn normalized_rows_have_unit_norm() {
        let p = poly(&[&[3.0, 4.0], &[0.0, -2.0]], &[5.0, 1.0]).normalized();
        assert!((p.a[(0, 0)] - 0.6).abs() < 1e-15 && (p.b[0] - 1.0).abs() < 1e-15);
        assert!((p.b[1] - 0.5).abs() < 1e-15);
        assert!(p.contains(&DVector::from_vec(vec![0.6, 0.8]), 1e-12));
    }
}
