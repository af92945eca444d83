//! The exact nonconvex constraints of a piecewise-Bézier trajectory, linearized for SCP:
//! derivative bounds `r⁽ᴺ⁾ ∈ hᴺ·D` on every control point of the N-th derivative (thesis
//! eq. 3.9), continuity of q⁽ᴺ⁾ across a joint `r_u⁽ᴺ⁾(1)·h_vᴺ = r_v⁽ᴺ⁾(0)·h_uᴺ` (eq. 3.13),
//! and minimum distance to obstacles at sample points (eq. 3.15).
//!
//! Scaling: each row is divided by `h_refᴺ` (both durations for continuity) and by a
//! magnitude σ of the quantity, so it reads as a *relative* error of a time derivative of
//! q(t): a bound row as the excess over the bound (1 = 100 %), a continuity row as the
//! jump of q⁽ᴺ⁾ relative to `max(1, |q⁽ᴺ⁾|)` at the joint, the measure the checker uses.
//! The raw rows carry factors h⁴ ≈ 1e-12 at h = 1e-3, N = 4; the scaled ones stay O(1).
//! `h_ref` and σ are fixed between rescalings, so merit values stay comparable.

use super::distance::{DistanceModel, DistanceSample};
use crate::bezier::binomial;
use crate::nonlinear::{LinearizedRow, RowKind};
use crate::trajopt::layout::Layout;
use crate::trajopt::Bounds;
use nalgebra::DVector;

/// `r⁽ᴺ⁾ ∈ hᴺ·[lb, ub]` on every control point of the N-th derivative of one segment.
#[derive(Debug, Clone)]
pub struct DerivativeBoundTerm {
    /// The segment's variables.
    pub seg: Layout,
    /// Derivative order N ≥ 2.
    pub order: usize,
    /// The bounds D (time units: q per sᴺ).
    pub bounds: Bounds,
    h_ref: f64,
}

impl DerivativeBoundTerm {
    /// A bound term (scaled at h = 1 until rescaled).
    pub fn new(seg: Layout, order: usize, bounds: Bounds) -> Self {
        Self { seg, order, bounds, h_ref: 1.0 }
    }

    /// Fixes the scale at the iterate `x`.
    pub fn rescale(&mut self, x: &[f64]) {
        self.h_ref = x[self.seg.h()].abs().max(1e-12);
    }

    /// Appends the linearized rows at `x`.
    pub fn linearize(&self, x: &[f64], out: &mut Vec<LinearizedRow>) {
        let (l, n) = (&self.seg, self.order as i32);
        if self.order > l.order {
            return;
        }
        let h = x[l.h()];
        let (hn, dhn) = (h.powi(n), f64::from(n) * h.powi(n - 1));
        let href_n = self.h_ref.powi(n);
        for i in 0..=l.order - self.order {
            for j in 0..l.n {
                let e = l.derivative_cp(self.order, i, j, 1.0);
                let ev = e.eval(x);
                let (lb, ub) = (self.bounds.lb[j], self.bounds.ub[j]);
                let s = 1.0 / (href_n * self.bounds.scale(j));
                // e − ub·hᴺ ≤ 0   and   lb·hᴺ − e ≤ 0.
                for (sign, bound) in [(1.0, ub), (-1.0, lb)] {
                    if !bound.is_finite() {
                        continue;
                    }
                    let mut grad: Vec<(usize, f64)> =
                        e.terms.iter().map(|&(v, c)| (v, sign * c * s)).collect();
                    grad.push((l.h(), -sign * bound * dhn * s));
                    // ±bound·hᴺ is convex in h when it bounds from above (concave from below): conservative.
                    out.push(LinearizedRow {
                        kind: RowKind::Le,
                        value: sign * (ev - bound * hn) * s,
                        grad,
                        conservative: sign * bound >= 0.0,
                    });
                }
            }
        }
    }
}

/// Continuity of q⁽ᴺ⁾ between the end of segment `u` and the start of segment `v`.
#[derive(Debug, Clone)]
pub struct ContinuityTerm {
    /// The segment ending at the joint.
    pub u: Layout,
    /// The segment starting there.
    pub v: Layout,
    /// Derivative order N ≥ 1.
    pub order: usize,
    h_ref: (f64, f64),
    sigma: f64,
}

impl ContinuityTerm {
    /// A continuity term (scaled at h = 1, σ = 1 until rescaled).
    pub fn new(u: Layout, v: Layout, order: usize) -> Self {
        Self { u, v, order, h_ref: (1.0, 1.0), sigma: 1.0 }
    }

    /// Fixes the scale at the iterate `x`: durations and σ = max(1, |q⁽ᴺ⁾|∞) at the joint.
    pub fn rescale(&mut self, x: &[f64]) {
        let (hu, hv) = (x[self.u.h()].abs().max(1e-12), x[self.v.h()].abs().max(1e-12));
        let n = self.order as i32;
        let mut sigma: f64 = 1.0;
        for j in 0..self.u.n {
            sigma = sigma.max((self.u.derivative_at(self.order, true, j, 1.0).eval(x) / hu.powi(n)).abs());
            sigma = sigma.max((self.v.derivative_at(self.order, false, j, 1.0).eval(x) / hv.powi(n)).abs());
        }
        self.h_ref = (hu, hv);
        self.sigma = sigma;
    }

    /// Appends the linearized rows at `x`: `a·h_vᴺ − b·h_uᴺ = 0` per coordinate.
    pub fn linearize(&self, x: &[f64], out: &mut Vec<LinearizedRow>) {
        let n = self.order as i32;
        let (hu, hv) = (x[self.u.h()], x[self.v.h()]);
        let (hun, hvn) = (hu.powi(n), hv.powi(n));
        let (dhun, dhvn) = (f64::from(n) * hu.powi(n - 1), f64::from(n) * hv.powi(n - 1));
        let s = 1.0 / ((self.h_ref.0 * self.h_ref.1).powi(n) * self.sigma);
        for j in 0..self.u.n {
            let a = self.u.derivative_at(self.order, true, j, 1.0);
            let b = self.v.derivative_at(self.order, false, j, 1.0);
            let (av, bv) = (a.eval(x), b.eval(x));
            let mut grad: Vec<(usize, f64)> = a.terms.iter().map(|&(k, c)| (k, c * hvn * s)).collect();
            grad.extend(b.terms.iter().map(|&(k, c)| (k, -c * hun * s)));
            grad.push((self.v.h(), av * dhvn * s));
            grad.push((self.u.h(), -bv * dhun * s));
            out.push(LinearizedRow {
                kind: RowKind::Eq,
                value: (av * hvn - bv * hun) * s,
                grad,
                conservative: false,
            });
        }
    }
}

/// Bernstein weights of a curve of order `d` at `s`: `r(s) = Σ_c w_c·r_c`.
pub fn bernstein_weights(d: usize, s: f64) -> Vec<f64> {
    (0..=d).map(|c| binomial(d, c) * s.powi(c as i32) * (1.0 - s).powi((d - c) as i32)).collect()
}

/// `distance(q(s)) ≥ d_min` for every obstacle of a model at a point `s` of one segment.
#[derive(Debug, Clone)]
pub struct DistanceTerm {
    /// The segment's variables.
    pub seg: Layout,
    /// Curve parameter of the sample in [0, 1].
    pub s: f64,
    weights: Vec<f64>,
}

impl DistanceTerm {
    /// A sample at `s` of segment `seg`.
    pub fn new(seg: Layout, s: f64) -> Self {
        Self { seg, s, weights: bernstein_weights(seg.order, s) }
    }

    /// The configuration `q(s)` at `x`.
    pub fn point(&self, x: &[f64]) -> DVector<f64> {
        let l = &self.seg;
        DVector::from_fn(l.n, |j, _| (0..=l.order).map(|c| self.weights[c] * x[l.r(c, j)]).sum())
    }

    /// Appends `d_min − d(q̄) − ∇d·(q − q̄) ≤ 0` (in distance units) for every obstacle.
    /// For convex obstacles the linearization is a supporting half-space of the inflated
    /// obstacle, so the linearized constraint implies the exact one.
    pub fn linearize(
        &self,
        x: &[f64],
        model: &dyn DistanceModel,
        d_min: f64,
        buf: &mut Vec<DistanceSample>,
        out: &mut Vec<LinearizedRow>,
    ) {
        let l = &self.seg;
        buf.clear();
        model.distances(&self.point(x), buf);
        for d in buf.iter() {
            let mut grad = Vec::with_capacity((l.order + 1) * l.n);
            for c in 0..=l.order {
                for j in 0..l.n {
                    let g = -self.weights[c] * d.gradient[j];
                    if g != 0.0 {
                        grad.push((l.r(c, j), g));
                    }
                }
            }
            out.push(LinearizedRow {
                kind: RowKind::Le,
                value: d_min - d.distance,
                grad,
                conservative: model.is_convex(),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Finite-difference check of a row's gradient.
    fn check_gradients(x: &[f64], rows_at: impl Fn(&[f64]) -> Vec<LinearizedRow>) {
        let base = rows_at(x);
        for k in 0..x.len() {
            let step = 1e-6 * x[k].abs().max(1.0);
            let mut xp = x.to_vec();
            xp[k] += step;
            let moved = rows_at(&xp);
            for (b, m) in base.iter().zip(&moved) {
                let fd = (m.value - b.value) / step;
                let g: f64 = b.grad.iter().filter(|t| t.0 == k).map(|t| t.1).sum();
                assert!((fd - g).abs() < 1e-4 * g.abs().max(1.0), "var {k}: fd {fd} vs {g}");
            }
        }
    }

    fn sample_x(dim: usize) -> Vec<f64> {
        (0..dim).map(|i| ((i * 7919) % 13) as f64 * 0.1 - 0.4).collect()
    }

    #[test]
    fn bound_and_continuity_gradients_match_finite_differences() {
        let u = Layout::new(2, 5);
        let v = Layout::new(2, 5).shifted(u.dim());
        let mut x = sample_x(u.dim() + v.dim());
        x[u.h()] = 0.7;
        x[v.h()] = 1.3;
        let b = Bounds::symmetric(DVector::from_vec(vec![1.0, 2.0]));
        let mut t = DerivativeBoundTerm::new(u, 2, b);
        t.rescale(&x);
        check_gradients(&x, |x| {
            let mut out = Vec::new();
            t.linearize(x, &mut out);
            out
        });
        for order in 1..=3 {
            let mut c = ContinuityTerm::new(u, v, order);
            c.rescale(&x);
            check_gradients(&x, |x| {
                let mut out = Vec::new();
                c.linearize(x, &mut out);
                out
            });
        }
    }

    #[test]
    fn continuity_rows_stay_well_scaled_at_one_millisecond() {
        // Two quartic-continuous segments of h = 1e-3 s: a curve q(t) = t⁴·c split at t = h.
        // The rows of a C⁴-continuous joint are ~0, and a 1 % jump in q⁽⁴⁾ reads as ~1e-2.
        let (n, d) = (1, 7);
        let h = 1e-3;
        let u = Layout::new(n, d);
        let v = Layout::new(n, d).shifted(u.dim());
        // Control points of q(t) = t⁵ on [0, h] and [h, 2h] (monomial → Bernstein by sampling).
        let fit = |t0: f64| -> Vec<f64> {
            let f = |s: f64| (t0 + s * h).powi(5);
            // Bernstein coefficients of a degree-5 polynomial in degree 7 via the blossom of samples:
            // solve the (d+1)×(d+1) collocation system.
            let m = nalgebra::DMatrix::from_fn(d + 1, d + 1, |r, c| {
                let s = r as f64 / d as f64;
                bernstein_weights(d, s)[c]
            });
            let rhs = DVector::from_fn(d + 1, |r, _| f(r as f64 / d as f64));
            m.lu().solve(&rhs).expect("collocation").iter().copied().collect()
        };
        let mut x = fit(0.0);
        x.push(h);
        x.extend(fit(h));
        x.push(h);
        for order in 1..=4 {
            let mut c = ContinuityTerm::new(u, v, order);
            c.rescale(&x);
            let mut rows = Vec::new();
            c.linearize(&x, &mut rows);
            assert!(rows[0].value.abs() < 1e-8, "order {order}: {}", rows[0].value);
            let gmax = rows[0].grad.iter().map(|g| g.1.abs()).fold(0.0, f64::max);
            assert!(gmax.is_finite() && gmax < 1e16, "order {order}: gradient {gmax}");
            // A 1 % change of the last control point's N-th difference shows as O(1e-2).
            let mut y = x.clone();
            let q4 = 120.0 * h; // q⁽⁴⁾ at t = h for t⁵
            let w = crate::bezier::derivative_weights(d, order);
            let dq = 0.01 * q4.abs().max(1.0) * h.powi(order as i32) / w[(d - order, d)].abs();
            y[u.r(d, 0)] += dq;
            let mut moved = Vec::new();
            c.linearize(&y, &mut moved);
            let rel = moved[0].value.abs();
            assert!(rel > 1e-4 && rel < 1.0, "order {order}: a small jump reads {rel}");
        }
    }
}
