//! Where the variables of one trajectory segment live in its vertex: control points
//! `r_0 … r_d` (n each, point-major) and then the duration `h` (absent for order 0).

use crate::bezier::derivative_weights;
use crate::gcs::AffineExpr;

/// Variable layout of a segment vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Configuration-space dimension n.
    pub n: usize,
    /// Bézier order d.
    pub order: usize,
    /// Offset of this vertex's variables in a stacked edge vector.
    pub offset: usize,
}

impl Layout {
    /// Layout of a vertex of order `order` in ℝⁿ.
    pub fn new(n: usize, order: usize) -> Self {
        Self { n, order, offset: 0 }
    }

    /// The same layout shifted by `offset` (the head of an edge).
    pub fn shifted(self, offset: usize) -> Self {
        Self { offset, ..self }
    }

    /// Whether the vertex has a duration variable.
    pub fn has_h(&self) -> bool {
        self.order > 0
    }

    /// Number of variables.
    pub fn dim(&self) -> usize {
        (self.order + 1) * self.n + usize::from(self.has_h())
    }

    /// Index of coordinate `j` of control point `k`.
    pub fn r(&self, k: usize, j: usize) -> usize {
        self.offset + k * self.n + j
    }

    /// Index of the duration h (only when `has_h`).
    pub fn h(&self) -> usize {
        self.offset + (self.order + 1) * self.n
    }

    /// Coordinate j of control point i of the k-th derivative `r⁽ᵏ⁾`, scaled by `scale`.
    pub fn derivative_cp(&self, k: usize, i: usize, j: usize, scale: f64) -> AffineExpr {
        let w = derivative_weights(self.order, k);
        let terms = (0..=self.order)
            .filter(|&c| w[(i, c)] != 0.0)
            .map(|c| (self.r(c, j), scale * w[(i, c)]))
            .collect();
        AffineExpr::new(terms, 0.0)
    }

    /// Coordinate j of `r⁽ᵏ⁾(0)` (at_end = false) or `r⁽ᵏ⁾(1)` (at_end = true), times `scale`.
    pub fn derivative_at(&self, k: usize, at_end: bool, j: usize, scale: f64) -> AffineExpr {
        let i = if at_end { self.order - k } else { 0 };
        self.derivative_cp(k, i, j, scale)
    }

    /// Coordinate j of the first (at_end = false) or last control point.
    pub fn endpoint(&self, at_end: bool, j: usize) -> usize {
        self.r(if at_end { self.order } else { 0 }, j)
    }
}
