//! Facet normals of the convex hull of full-dimensional point sets (internal).
//!
//! Points are stored flat, `d` coordinates each. Only outward unit normals are returned:
//! the caller sets each offset to the maximum of `normal · v` over the input, which makes
//! every input point lie inside the result exactly and absorbs the tolerances used here.

use super::hull_nd;
use super::GeometryError;
use std::cmp::Ordering;

/// Outward unit facet normals of the hull of `pts` (`d` coordinates per point), repeats
/// (within `1e-9`) removed. `eps` is the distance below which a point counts as lying on
/// a facet. The points must span `R^d` affinely.
pub(crate) fn facet_normals(pts: &[f64], d: usize, eps: f64) -> Result<Vec<Vec<f64>>, GeometryError> {
    let mut normals = match d {
        0 => return Err(GeometryError::ZeroDimension),
        1 => vec![vec![1.0], vec![-1.0]],
        2 => monotone_chain(pts, eps)?,
        _ => hull_nd::facet_normals(pts, d, eps)?,
    };
    dedup_normals(&mut normals);
    Ok(normals)
}

/// Andrew's monotone chain: counter-clockwise hull, collinear points dropped, then the
/// outward normal `(dy, −dx)/len` of each edge.
fn monotone_chain(pts: &[f64], eps: f64) -> Result<Vec<Vec<f64>>, GeometryError> {
    let mut p: Vec<[f64; 2]> = pts.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
    p.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return Err(GeometryError::Hull { detail: format!("{} distinct points span no polygon", p.len()) });
    }
    // Pops `a` when it is not at least `eps` to the left of the line from `o` to `b`.
    let turns_left = |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| {
        let cross = (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
        let len = ((b[0] - o[0]).powi(2) + (b[1] - o[1]).powi(2)).sqrt();
        cross > eps * len
    };
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for q in p.iter() {
        while h.len() >= 2 && !turns_left(&h[h.len() - 2], &h[h.len() - 1], q) {
            h.pop();
        }
        h.push(*q);
    }
    let lower = h.len() + 1;
    for q in p.iter().rev().skip(1) {
        while h.len() >= lower && !turns_left(&h[h.len() - 2], &h[h.len() - 1], q) {
            h.pop();
        }
        h.push(*q);
    }
    h.pop(); // the first point again
    if h.len() < 3 {
        return Err(GeometryError::Hull { detail: "the points are collinear within tolerance".into() });
    }
    let mut normals = Vec::with_capacity(h.len());
    for i in 0..h.len() {
        let (a, b) = (h[i], h[(i + 1) % h.len()]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        normals.push(vec![dy / len, -dx / len]);
    }
    Ok(normals)
}

/// Removes normals within `1e-9` (max-norm) of the previous one in lexicographic order
/// (the n-D hull already merged coplanar neighbours; this catches exact repeats).
fn dedup_normals(normals: &mut Vec<Vec<f64>>) {
    normals.sort_by(|a, b| {
        a.iter()
            .zip(b.iter())
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| *o != Ordering::Equal)
            .unwrap_or(Ordering::Equal)
    });
    normals.dedup_by(|v, u| u.iter().zip(v.iter()).all(|(x, y)| (x - y).abs() <= 1e-9));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_interior_and_duplicates() {
        let pts = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.5, 0.5, 1.0, 1.0, 0.0, 0.0, 0.5, 0.0];
        let n = facet_normals(&pts, 2, 1e-12).unwrap();
        assert_eq!(n.len(), 4, "{n:?}");
        for v in &n {
            assert!(v.iter().filter(|x| **x == 0.0).count() == 1 && v.iter().any(|x| x.abs() == 1.0));
        }
    }

    #[test]
    fn collinear_polygon_is_an_error() {
        let pts = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0];
        assert!(matches!(facet_normals(&pts, 2, 1e-12), Err(GeometryError::Hull { .. })));
    }
}
