//! Bézier curves of any order and dimension.
//!
//! A curve of order `d` in ℝⁿ has `d + 1` control points, stored as the columns of an
//! `n × (d+1)` matrix, and is defined for `s ∈ [0, 1]`. Its `k`-th derivative is a Bézier
//! curve of order `d − k` whose control points are a fixed linear map of the original ones
//! ([`derivative_weights`]); that map is what makes derivative constraints linear.

use nalgebra::{DMatrix, DVector};

/// A Bézier curve `r(s)`, `s ∈ [0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BezierCurve {
    /// Control points as columns (`dim × (order + 1)`).
    pub control_points: DMatrix<f64>,
}

/// Binomial coefficient C(n, k) as f64.
pub fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Weights of the `k`-th derivative's control points: row `j` (for `j = 0..=d−k`) holds the
/// coefficients of the original control points `r_0 … r_d` in control point `j` of `r⁽ᵏ⁾`:
/// `c_j = d!/(d−k)! · Σᵢ (−1)^{k−i} C(k,i) r_{j+i}`. Returns an empty matrix when `k > d`.
pub fn derivative_weights(order: usize, k: usize) -> DMatrix<f64> {
    if k > order {
        return DMatrix::zeros(0, order + 1);
    }
    let falling: f64 = (0..k).map(|i| (order - i) as f64).product();
    let mut w = DMatrix::zeros(order - k + 1, order + 1);
    for j in 0..=order - k {
        for i in 0..=k {
            let sign = if (k - i) % 2 == 0 { 1.0 } else { -1.0 };
            w[(j, j + i)] = falling * sign * binomial(k, i);
        }
    }
    w
}

impl BezierCurve {
    /// A curve from its control points (columns).
    pub fn new(control_points: DMatrix<f64>) -> Self {
        Self { control_points }
    }

    /// Polynomial order `d` (number of control points − 1).
    pub fn order(&self) -> usize {
        self.control_points.ncols().saturating_sub(1)
    }

    /// Dimension of the space the curve lives in.
    pub fn dim(&self) -> usize {
        self.control_points.nrows()
    }

    /// `r(s)` by de Casteljau's algorithm (stable for any `s`; meant for `s ∈ [0, 1]`).
    pub fn eval(&self, s: f64) -> DVector<f64> {
        let mut pts = self.control_points.clone();
        let m = pts.ncols();
        if m == 0 {
            return DVector::zeros(self.dim());
        }
        for level in 1..m {
            for j in 0..m - level {
                let next = pts.column(j + 1).clone_owned();
                let mut col = pts.column_mut(j);
                col *= 1.0 - s;
                col.axpy(s, &next, 1.0);
            }
        }
        pts.column(0).clone_owned()
    }

    /// The `k`-th derivative `dᵏr/dsᵏ` as a Bézier curve of order `d − k` (zero curve if `k > d`).
    pub fn derivative(&self, k: usize) -> BezierCurve {
        if k > self.order() {
            return BezierCurve::new(DMatrix::zeros(self.dim(), 1));
        }
        let w = derivative_weights(self.order(), k);
        BezierCurve::new(&self.control_points * w.transpose())
    }

    /// `r(sᵢ)` at `count ≥ 2` equally spaced parameters from 0 to 1 (one point if `count = 1`).
    pub fn sample(&self, count: usize) -> Vec<DVector<f64>> {
        match count {
            0 => Vec::new(),
            1 => vec![self.eval(0.0)],
            _ => (0..count).map(|i| self.eval(i as f64 / (count - 1) as f64)).collect(),
        }
    }

    /// Splits the curve at `s` into two curves covering `[0, s]` and `[s, 1]`.
    pub fn split(&self, s: f64) -> (BezierCurve, BezierCurve) {
        let m = self.control_points.ncols();
        let n = self.dim();
        let mut pts = self.control_points.clone();
        let mut left = DMatrix::zeros(n, m);
        let mut right = DMatrix::zeros(n, m);
        for level in 0..m {
            left.set_column(level, &pts.column(0));
            right.set_column(m - 1 - level, &pts.column(m - 1 - level));
            for j in 0..m - 1 - level {
                let next = pts.column(j + 1).clone_owned();
                let mut col = pts.column_mut(j);
                col *= 1.0 - s;
                col.axpy(s, &next, 1.0);
            }
        }
        (BezierCurve::new(left), BezierCurve::new(right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic() -> BezierCurve {
        BezierCurve::new(DMatrix::from_column_slice(2, 4, &[0., 0., 1., 2., 3., 2., 4., 0.]))
    }

    /// Power-basis evaluation of a Bézier curve, independent of de Casteljau.
    fn bernstein_eval(c: &BezierCurve, s: f64) -> DVector<f64> {
        let d = c.order();
        let mut out = DVector::zeros(c.dim());
        for k in 0..=d {
            let b = binomial(d, k) * s.powi(k as i32) * (1.0 - s).powi((d - k) as i32);
            out += c.control_points.column(k) * b;
        }
        out
    }

    #[test]
    fn eval_matches_bernstein_sum() {
        let c = cubic();
        for i in 0..=10 {
            let s = i as f64 / 10.0;
            assert!((c.eval(s) - bernstein_eval(&c, s)).norm() < 1e-12);
        }
        assert_eq!(c.eval(0.0), DVector::from_vec(vec![0., 0.]));
        assert_eq!(c.eval(1.0), DVector::from_vec(vec![4., 0.]));
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let c = cubic();
        let eps = 1e-5;
        for k in 1..=3 {
            let dk = c.derivative(k);
            let dkm1 = c.derivative(k - 1);
            for &s in &[0.2, 0.5, 0.8] {
                let fd = (dkm1.eval(s + eps) - dkm1.eval(s - eps)) / (2.0 * eps);
                assert!((dk.eval(s) - fd).norm() < 1e-5, "k={k} s={s}");
            }
        }
        assert_eq!(c.derivative(4).control_points.norm(), 0.0);
        // end derivatives: r'(0) = d (r1 - r0)
        let d1 = c.derivative(1);
        assert!((d1.eval(0.0) - DVector::from_vec(vec![3.0, 6.0])).norm() < 1e-12);
    }

    #[test]
    fn split_reproduces_both_halves() {
        let c = cubic();
        let (l, r) = c.split(0.3);
        for i in 0..=10 {
            let u = i as f64 / 10.0;
            assert!((l.eval(u) - c.eval(0.3 * u)).norm() < 1e-12);
            assert!((r.eval(u) - c.eval(0.3 + 0.7 * u)).norm() < 1e-12);
        }
    }

    #[test]
    fn weights_shape_and_binomials() {
        assert_eq!(binomial(6, 2), 15.0);
        let w = derivative_weights(5, 2);
        assert_eq!((w.nrows(), w.ncols()), (4, 6));
        assert_eq!(w[(0, 0)], 20.0);
        assert_eq!(w[(0, 1)], -40.0);
        assert_eq!(w[(0, 2)], 20.0);
        assert_eq!(derivative_weights(2, 3).nrows(), 0);
    }
}
