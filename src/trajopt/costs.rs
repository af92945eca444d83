//! Convex costs of a segment (thesis eq. 3.3-3.5): duration, control-polygon length and
//! derivative regularization `(c/h)·Σₖ ‖Δ r⁽ⁿ⁻¹⁾ₖ‖²`.

use super::layout::Layout;
use super::problem::CostWeights;
use crate::bezier::derivative_weights;
use crate::gcs::{AffineExpr, Cost};

/// All costs of one segment vertex with weights `w`.
pub fn segment_costs(l: &Layout, w: &CostWeights) -> Vec<Cost> {
    let mut costs = Vec::new();
    if !l.has_h() {
        return costs;
    }
    if w.time > 0.0 {
        costs.push(Cost::Linear(AffineExpr::new(vec![(l.h(), w.time)], 0.0)));
    }
    if w.path_length > 0.0 {
        for k in 0..l.order {
            let rows = (0..l.n)
                .map(|j| {
                    AffineExpr::new(vec![(l.r(k + 1, j), w.path_length), (l.r(k, j), -w.path_length)], 0.0)
                })
                .collect();
            costs.push(Cost::Norm(rows));
        }
    }
    for &(n, c) in &w.derivative_regularization {
        if let Some(cost) = derivative_regularization(l, n, c) {
            costs.push(cost);
        }
    }
    costs
}

/// `(c/h)·Σₖ ‖r⁽ⁿ⁻¹⁾ₖ₊₁ − r⁽ⁿ⁻¹⁾ₖ‖²` as one quadratic-over-linear cost (None when n > d or c = 0).
pub fn derivative_regularization(l: &Layout, n: usize, c: f64) -> Option<Cost> {
    if n == 0 || n > l.order || c <= 0.0 {
        return None;
    }
    let w = derivative_weights(l.order, n - 1);
    let sc = c.sqrt();
    let mut num = Vec::new();
    for k in 0..w.nrows() - 1 {
        for j in 0..l.n {
            let terms: Vec<_> = (0..=l.order)
                .map(|p| (l.r(p, j), sc * (w[(k + 1, p)] - w[(k, p)])))
                .filter(|t| t.1 != 0.0)
                .collect();
            num.push(AffineExpr::new(terms, 0.0));
        }
    }
    Some(Cost::QuadOverLin { num, den: AffineExpr::new(vec![(l.h(), 1.0)], 0.0) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bezier::BezierCurve;
    use nalgebra::DMatrix;

    #[test]
    fn regularization_matches_the_thesis_formula() {
        // D(r, h, n) = (1/h) Σ_k ‖r⁽ⁿ⁻¹⁾_{k+1} − r⁽ⁿ⁻¹⁾_k‖² on a random-ish quartic in ℝ².
        let l = Layout::new(2, 4);
        let cps = DMatrix::from_column_slice(2, 5, &[0.0, 0.0, 1.0, 2.0, 3.0, -1.0, 4.0, 0.5, 5.0, 2.0]);
        let h = 1.7;
        let mut x: Vec<f64> = cps.iter().copied().collect();
        x.push(h);
        for n in 1..=4 {
            let cost = derivative_regularization(&l, n, 0.3).expect("n ≤ d");
            let d = BezierCurve::new(cps.clone()).derivative(n - 1).control_points;
            let expected: f64 =
                (0..d.ncols() - 1).map(|k| (d.column(k + 1) - d.column(k)).norm_squared()).sum::<f64>() * 0.3
                    / h;
            assert!((cost.eval(&x) - expected).abs() < 1e-9 * expected.max(1.0), "n={n}");
        }
        assert!(derivative_regularization(&l, 5, 1.0).is_none());
    }

    #[test]
    fn time_and_length_costs() {
        let l = Layout::new(1, 2);
        let w = CostWeights { time: 2.0, path_length: 3.0, derivative_regularization: Vec::new() };
        let x = [0.0, 1.0, 3.0, 0.5]; // r = 0, 1, 3; h = 0.5
        let total: f64 = segment_costs(&l, &w).iter().map(|c| c.eval(&x)).sum();
        assert!((total - (2.0 * 0.5 + 3.0 * 3.0)).abs() < 1e-12);
    }
}
