//! Planar geometry for drawing: view rectangles, half-plane intersections, convex hulls.

use nalgebra::{DMatrix, DVector};

/// A point of the plane.
pub(super) type P2 = (f64, f64);

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]` (empty while `x0 > x1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct View {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl View {
    /// The empty rectangle, grown by [`View::include`].
    pub fn empty() -> Self {
        Self { x0: f64::INFINITY, x1: f64::NEG_INFINITY, y0: f64::INFINITY, y1: f64::NEG_INFINITY }
    }

    /// Grows the rectangle to contain `p`; non-finite points are ignored.
    pub fn include(&mut self, p: P2) {
        if p.0.is_finite() && p.1.is_finite() {
            self.x0 = self.x0.min(p.0);
            self.x1 = self.x1.max(p.0);
            self.y0 = self.y0.min(p.1);
            self.y1 = self.y1.max(p.1);
        }
    }

    /// True once some point was included.
    pub fn is_set(&self) -> bool {
        self.x0 <= self.x1 && self.y0 <= self.y1
    }

    /// Width and height.
    pub fn size(&self) -> (f64, f64) {
        (self.x1 - self.x0, self.y1 - self.y0)
    }

    /// A usable plotting range: a unit square when empty, a nonzero extent per axis, and a
    /// margin of `frac` of the larger side all around.
    pub fn padded(&self, frac: f64) -> View {
        if !self.is_set() {
            return View { x0: -1.0, x1: 1.0, y0: -1.0, y1: 1.0 };
        }
        let (w, h) = self.size();
        let side = if w.max(h) > 0.0 { w.max(h) } else { 1.0 };
        let m = frac * side;
        // a flat axis gets the full side length, centered
        let mx = m + if w > 0.0 { 0.0 } else { 0.5 * side };
        let my = m + if h > 0.0 { 0.0 } else { 0.5 * side };
        View { x0: self.x0 - mx, x1: self.x1 + mx, y0: self.y0 - my, y1: self.y1 + my }
    }

    /// Widens one axis (around the center) so that `width / height == ratio`, the aspect of
    /// the pixel area the view is drawn into.
    pub fn fit_aspect(&self, ratio: f64) -> View {
        let (w, h) = self.size();
        if !(ratio.is_finite() && ratio > 0.0 && w > 0.0 && h > 0.0) {
            return *self;
        }
        let (cx, cy) = (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1));
        let (w, h) = if w / h < ratio { (h * ratio, h) } else { (w, w / ratio) };
        View { x0: cx - 0.5 * w, x1: cx + 0.5 * w, y0: cy - 0.5 * h, y1: cy + 0.5 * h }
    }

    /// The rectangle as half-planes `A x ≤ b`.
    fn rows(&self) -> [([f64; 2], f64); 4] {
        [([1.0, 0.0], self.x1), ([-1.0, 0.0], -self.x0), ([0.0, 1.0], self.y1), ([0.0, -1.0], -self.y0)]
    }
}

/// Vertices, counter-clockwise, of `{x ∈ ℝ² : A x ≤ b} ∩ clip` (empty when the
/// intersection is empty, fewer than 3 points when it is degenerate, and empty for an `A`
/// that is not `m × 2` or holds non-finite values).
pub(super) fn halfplane_vertices(a: &DMatrix<f64>, b: &DVector<f64>, clip: &View) -> Vec<P2> {
    if a.ncols() != 2 || a.nrows() != b.len() {
        return Vec::new();
    }
    let mut rows: Vec<([f64; 2], f64)> = Vec::with_capacity(a.nrows() + 4);
    for i in 0..a.nrows() {
        let (r, rhs) = ([a[(i, 0)], a[(i, 1)]], b[i]);
        let norm = r[0].hypot(r[1]);
        if !(norm.is_finite() && rhs.is_finite()) {
            return Vec::new();
        }
        if norm == 0.0 {
            if rhs < 0.0 {
                return Vec::new();
            }
            continue;
        }
        rows.push(([r[0] / norm, r[1] / norm], rhs / norm));
    }
    rows.extend(clip.rows());
    // slack for rounding: relative to the row's offset and the point's magnitude
    let inside = |p: P2| {
        let slack = |c: f64| 1e-9 * (1.0 + c.abs() + p.0.abs() + p.1.abs());
        rows.iter().all(|(r, c)| r[0] * p.0 + r[1] * p.1 <= c + slack(*c))
    };
    let mut pts = Vec::new();
    for i in 0..rows.len() {
        for j in i + 1..rows.len() {
            pts.extend(intersect_lines(rows[i], rows[j]).filter(|&p| inside(p)));
        }
    }
    convex_hull(pts)
}

/// Corners, counter-clockwise, of the 2-D box `[lb, ub] ∩ clip` (empty when they do not
/// overlap or the bounds are not finite 2-vectors).
pub(super) fn box_vertices(lb: &DVector<f64>, ub: &DVector<f64>, clip: &View) -> Vec<P2> {
    if lb.len() != 2 || ub.len() != 2 || lb.iter().chain(ub.iter()).any(|v| !v.is_finite()) {
        return Vec::new();
    }
    let (x0, x1) = (lb[0].max(clip.x0), ub[0].min(clip.x1));
    let (y0, y1) = (lb[1].max(clip.y0), ub[1].min(clip.y1));
    if x0 > x1 || y0 > y1 {
        return Vec::new();
    }
    convex_hull(vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
}

/// The intersection point of the lines `r₁·x = c₁` and `r₂·x = c₂` (None when parallel).
fn intersect_lines((r1, c1): ([f64; 2], f64), (r2, c2): ([f64; 2], f64)) -> Option<P2> {
    let det = r1[0] * r2[1] - r1[1] * r2[0];
    if det.abs() < 1e-12 {
        return None;
    }
    Some(((c1 * r2[1] - r1[1] * c2) / det, (r1[0] * c2 - c1 * r2[0]) / det))
}

/// Convex hull, counter-clockwise, of finite points (Andrew's monotone chain; duplicates
/// and collinear points dropped).
pub(super) fn convex_hull(mut pts: Vec<P2>) -> Vec<P2> {
    pts.retain(|p| p.0.is_finite() && p.1.is_finite());
    pts.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
    pts.dedup_by(|p, q| (p.0 - q.0).abs() <= 1e-12 && (p.1 - q.1).abs() <= 1e-12);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: P2, a: P2, b: P2| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<P2> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &P2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// `count` points on the circle of radius `r` around `c`.
pub(super) fn circle(c: P2, r: f64, count: usize) -> Vec<P2> {
    (0..count)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / count as f64;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(x0: f64, x1: f64, y0: f64, y1: f64) -> View {
        View { x0, x1, y0, y1 }
    }

    #[test]
    fn triangle_vertices_and_clipping() {
        // x ≥ 0, y ≥ 0, x + y ≤ 1
        let a = DMatrix::from_row_slice(3, 2, &[-1.0, 0.0, 0.0, -1.0, 1.0, 1.0]);
        let b = DVector::from_vec(vec![0.0, 0.0, 1.0]);
        let v = halfplane_vertices(&a, &b, &view(-10.0, 10.0, -10.0, 10.0));
        assert_eq!(v.len(), 3);
        for p in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)] {
            assert!(
                v.iter().any(|q| (q.0 - p.0).abs() < 1e-12 && (q.1 - p.1).abs() < 1e-12),
                "{p:?} in {v:?}"
            );
        }
        // an unbounded half-plane is cut by the clip box
        let v = halfplane_vertices(
            &a.rows(0, 1).into_owned(),
            &b.rows(0, 1).into_owned(),
            &view(-1.0, 1.0, -1.0, 1.0),
        );
        assert_eq!(v.len(), 4);
        // empty and malformed input
        let bneg = DVector::from_vec(vec![0.0, 0.0, -1.0]);
        assert!(halfplane_vertices(&a, &bneg, &view(-10.0, 10.0, -10.0, 10.0)).is_empty());
        assert!(halfplane_vertices(&DMatrix::zeros(2, 3), &DVector::zeros(2), &view(0.0, 1.0, 0.0, 1.0))
            .is_empty());
        let anan = DMatrix::from_row_slice(1, 2, &[f64::NAN, 1.0]);
        assert!(halfplane_vertices(&anan, &DVector::zeros(1), &view(0.0, 1.0, 0.0, 1.0)).is_empty());
    }

    #[test]
    fn hull_is_counter_clockwise() {
        let h = convex_hull(vec![(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.5, 0.5), (0.0, 1.0), (1.0, 0.0)]);
        assert_eq!(h, vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
    }

    #[test]
    fn views_pad_and_fit() {
        assert!(!View::empty().is_set());
        assert_eq!(View::empty().padded(0.1), view(-1.0, 1.0, -1.0, 1.0));
        let mut v = View::empty();
        v.include((2.0, 3.0));
        v.include((f64::NAN, 0.0));
        let p = v.padded(0.1);
        assert!(p.size().0 > 0.0 && p.size().1 > 0.0);
        let f = view(0.0, 4.0, 0.0, 1.0).fit_aspect(2.0);
        assert!((f.size().0 / f.size().1 - 2.0).abs() < 1e-12);
        assert_eq!(f.x0, 0.0);
    }
}
