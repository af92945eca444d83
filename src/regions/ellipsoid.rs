//! Ellipsoids `E = {c + L u : ‖u‖ ≤ 1}` (`L` lower triangular, positive diagonal) and the
//! maximum-volume ellipsoid inscribed in an H-polytope.
//!
//! **The program.** `vol E ∝ det L = Π L_kk`, and `E ⊂ {x : a_i·x ≤ b_i}` iff
//! `a_i·c + ‖Lᵀ a_i‖ ≤ b_i`, a second-order cone in `(L, c)`. Every positive definite shape
//! `L Lᵀ` has a Cholesky factor, so restricting `L` to lower triangular loses nothing and
//! keeps the constraints linear in `L`. Maximizing `log det L` is the same as maximizing the
//! geometric mean `(Π L_kk)^{1/n}`, which is SOC-representable by a binary tree of rotated
//! cones `w² ≤ u·v` (Ben-Tal and Nemirovski, *Lectures on Modern Convex Optimization*, 2001,
//! §3.3). So the log-det MVIE is solved *exactly* by [`crate::conic`] with second-order
//! cones alone: no PSD or exponential cone is needed, and the problem is well-conditioned
//! after shifting the polytope to its Chebyshev centre and normalizing its rows.

use super::RegionError;
use crate::conic::{ConicProgram, ConicSettings, Term, Var};
use crate::geometry::HPolytope;
use nalgebra::{DMatrix, DVector};

/// An ellipsoid `{center + l·u : ‖u‖ ≤ 1}`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipsoid {
    /// Centre (rad or m).
    pub center: DVector<f64>,
    /// Lower-triangular factor with positive diagonal; `l·lᵀ` is the shape matrix.
    pub l: DMatrix<f64>,
}

impl Ellipsoid {
    /// The ball of `radius` around `center`.
    pub fn ball(center: DVector<f64>, radius: f64) -> Self {
        let n = center.len();
        Self { center, l: DMatrix::identity(n, n) * radius }
    }

    /// `ln det l` (the log-volume up to the constant of the unit ball).
    pub fn log_det(&self) -> f64 {
        (0..self.l.nrows()).map(|k| self.l[(k, k)].ln()).sum()
    }

    /// `u = l⁻¹ (x − center)` (whitened coordinates).
    pub fn whiten(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut u = x - &self.center;
        let n = u.len();
        for i in 0..n {
            let s: f64 = (0..i).map(|j| self.l[(i, j)] * u[j]).sum();
            u[i] = (u[i] - s) / self.l[(i, i)];
        }
        u
    }

    /// The ellipsoidal norm `‖l⁻¹ (x − center)‖` (1 on the boundary).
    pub fn metric(&self, x: &DVector<f64>) -> f64 {
        self.whiten(x).norm()
    }

    /// Unit outward normal at `x` of the scaled copy of the ellipsoid through `x`:
    /// `l⁻ᵀ l⁻¹ (x − center)`, normalized; `None` at the centre.
    pub fn normal_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        let u = self.whiten(x);
        // Back substitution with lᵀ.
        let n = u.len();
        let mut g = u;
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|j| self.l[(j, i)] * g[j]).sum();
            g[i] = (g[i] - s) / self.l[(i, i)];
        }
        let norm = g.norm();
        (norm > 0.0 && norm.is_finite()).then(|| g / norm)
    }

    /// The largest value of `a·x` over the ellipsoid: `a·center + ‖lᵀ a‖`.
    pub fn support(&self, a: &DVector<f64>) -> f64 {
        a.dot(&self.center) + (self.l.transpose() * a).norm()
    }
}

/// The maximum-volume ellipsoid inscribed in the bounded, full-dimensional polytope `p`.
pub fn max_volume_inscribed(p: &HPolytope) -> Result<Ellipsoid, RegionError> {
    let n = p.dim();
    let (c0, r0) = p
        .chebyshev_center()?
        .ok_or(RegionError::Solver { what: "inscribed ellipsoid", detail: "the polytope is empty".into() })?;
    if r0 <= 0.0 {
        return Err(RegionError::Solver {
            what: "inscribed ellipsoid",
            detail: "the polytope is flat".into(),
        });
    }
    let mut prog = ConicProgram::new();
    let lidx = |k: usize, j: usize| k * (k + 1) / 2 + j; // k ≥ j
    let l0 = prog.add_vars(n * (n + 1) / 2);
    let d0 = prog.add_vars(n);
    let t = prog.add_vars(1);
    let mut rows: Vec<Vec<Term>> = vec![Vec::new(); n + 1];
    for i in 0..p.num_faces() {
        let a = p.a.row(i);
        let norm = a.norm();
        if norm == 0.0 {
            continue;
        }
        let a = a / norm;
        let b = (p.b[i] - (p.a.row(i) * &c0)[0]) / norm; // shifted to c0
        rows.iter_mut().for_each(Vec::clear);
        rows[0].extend((0..n).map(|j| (d0 + j, -a[j])));
        for j in 0..n {
            rows[j + 1].extend((j..n).map(|k| (l0 + lidx(k, j), a[k])));
        }
        let cone: Vec<(&[Term], f64)> =
            rows.iter().enumerate().map(|(r, v)| (v.as_slice(), if r == 0 { b } else { 0.0 })).collect();
        prog.add_soc(&cone);
    }
    // Geometric mean tree: leaves L_kk, padded with t to a power of two.
    let mut level: Vec<Var> = (0..n).map(|k| l0 + lidx(k, k)).collect();
    while !level.len().is_power_of_two() {
        level.push(t);
    }
    while level.len() > 1 {
        let mut next = Vec::with_capacity(level.len() / 2);
        for pair in level.chunks(2) {
            let w = prog.add_vars(1);
            prog.add_rotated_soc((&[(pair[0], 1.0)], 0.0), (&[(pair[1], 0.5)], 0.0), &[(&[(w, 1.0)], 0.0)]);
            next.push(w);
        }
        level = next;
    }
    prog.add_le(&[(t, 1.0), (level[0], -1.0)], 0.0);
    prog.add_linear_cost(t, -1.0);
    let sol = prog.solve(&ConicSettings::default());
    if !sol.is_solved() {
        return Err(RegionError::Solver {
            what: "inscribed ellipsoid",
            detail: format!("status {} after {} iterations", sol.detail, sol.iterations),
        });
    }
    let mut l = DMatrix::zeros(n, n);
    for k in 0..n {
        for j in 0..=k {
            l[(k, j)] = sol.x[l0 + lidx(k, j)];
        }
    }
    if (0..n).any(|k| l[(k, k)].is_nan() || l[(k, k)] <= 0.0) || l.iter().any(|v| !v.is_finite()) {
        return Err(RegionError::Solver { what: "inscribed ellipsoid", detail: "degenerate factor".into() });
    }
    let center = c0 + DVector::from_iterator(n, (0..n).map(|j| sol.x[d0 + j]));
    Ok(Ellipsoid { center, l })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(a: &[&[f64]], b: &[f64]) -> HPolytope {
        let n = a[0].len();
        HPolytope::new(DMatrix::from_fn(a.len(), n, |i, j| a[i][j]), DVector::from_column_slice(b)).unwrap()
    }

    #[test]
    fn box_gives_the_axis_ellipse() {
        let p = HPolytope::from_box(DVector::from_vec(vec![-1.0, 0.0]), DVector::from_vec(vec![1.0, 4.0]))
            .unwrap();
        let e = max_volume_inscribed(&p).unwrap();
        assert!((&e.center - DVector::from_vec(vec![0.0, 2.0])).norm() < 1e-5, "{}", e.center);
        let shape = &e.l * e.l.transpose();
        assert!((shape - DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 4.0]))).norm() < 1e-4);
    }

    #[test]
    fn simplex_gives_the_steiner_inellipse() {
        // {x ≥ 0, y ≥ 0, x + y ≤ 1}: centre at the centroid, area π/(3√3)·½.
        let p = poly(&[&[-1.0, 0.0], &[0.0, -1.0], &[1.0, 1.0]], &[0.0, 0.0, 1.0]);
        let e = max_volume_inscribed(&p).unwrap();
        assert!((&e.center - DVector::from_vec(vec![1.0 / 3.0; 2])).norm() < 1e-5);
        let area = std::f64::consts::PI * e.log_det().exp();
        let want = std::f64::consts::PI / (3.0 * 3f64.sqrt()) * 0.5;
        assert!((area - want).abs() < 1e-5 * want.max(1.0), "{area} vs {want}");
        // Inside: the support in every face direction is at most b.
        for i in 0..3 {
            let a = p.a.row(i).transpose();
            assert!(e.support(&a) <= p.b[i] + 1e-6);
        }
    }

    #[test]
    fn metric_and_normal() {
        let e = Ellipsoid {
            center: DVector::from_vec(vec![1.0, 0.0]),
            l: DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 1.0])),
        };
        let x = DVector::from_vec(vec![3.0, 0.0]);
        assert!((e.metric(&x) - 1.0).abs() < 1e-12);
        let nrm = e.normal_at(&DVector::from_vec(vec![1.0, 0.5])).unwrap();
        assert!((nrm - DVector::from_vec(vec![0.0, 1.0])).norm() < 1e-12);
        assert!(e.normal_at(&e.center.clone()).is_none());
    }
}
