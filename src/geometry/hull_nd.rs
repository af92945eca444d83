//! Quickhull (Barber, Dobkin, Huhdanpaa 1996) in `d ≥ 3` dimensions (internal).
//!
//! Facets are simplices of `d` points kept with their outward unit normal and a conflict
//! list of the points above them. Adjacency is a map from each ridge (a facet minus one
//! point, as sorted indices) to its two facets. A point counts as above a facet only when
//! it is more than `eps` above it, so nearly coplanar points are absorbed; coplanar
//! neighbouring simplices are merged into one facet at the end.

use super::GeometryError;
use nalgebra::DMatrix;
use std::collections::HashMap;

/// Largest number of simplicial facets built before giving up.
pub(crate) const MAX_FACETS: usize = 200_000;

/// Marks a missing facet in a ridge slot.
const NONE: usize = usize::MAX;

struct Facet {
    /// Sorted point indices, `d` of them.
    verts: Vec<usize>,
    normal: Vec<f64>,
    offset: f64,
    /// Points above this facet and assigned to it.
    outside: Vec<usize>,
    alive: bool,
}

struct Hull<'a> {
    pts: &'a [f64],
    d: usize,
    eps: f64,
    /// A point strictly inside every hull built (centroid of the first simplex).
    inner: Vec<f64>,
    facets: Vec<Facet>,
    ridges: HashMap<Vec<usize>, [usize; 2]>,
    alive: usize,
}

/// Outward unit normals of the facets of the hull of `pts` (`d ≥ 3` coordinates each),
/// coplanar neighbours merged.
pub(crate) fn facet_normals(pts: &[f64], d: usize, eps: f64) -> Result<Vec<Vec<f64>>, GeometryError> {
    let count = pts.len() / d;
    let simplex = initial_simplex(pts, d, eps)?;
    let mut inner = vec![0.0; d];
    for &i in &simplex {
        for (c, x) in inner.iter_mut().zip(&pts[i * d..(i + 1) * d]) {
            *c += x / (d + 1) as f64;
        }
    }
    let mut h = Hull { pts, d, eps, inner, facets: Vec::new(), ridges: HashMap::new(), alive: 0 };
    for k in 0..=d {
        let mut verts: Vec<usize> =
            simplex.iter().enumerate().filter(|&(j, _)| j != k).map(|(_, &v)| v).collect();
        verts.sort_unstable();
        h.add_facet(verts)?;
    }
    let in_simplex = |i: usize| simplex.contains(&i);
    let first: Vec<usize> = (0..h.facets.len()).collect();
    h.assign((0..count).filter(|&i| !in_simplex(i)), &first);
    let mut pending: Vec<usize> = first;
    while let Some(f) = pending.pop() {
        if !h.facets[f].alive || h.facets[f].outside.is_empty() {
            continue;
        }
        let new = h.add_point(f)?;
        pending.extend(new.into_iter().filter(|&g| !h.facets[g].outside.is_empty()));
        if h.alive > MAX_FACETS {
            return Err(GeometryError::Unsupported {
                what: format!("a {d}-D hull with more than {MAX_FACETS} simplicial facets"),
            });
        }
    }
    h.check_closed()?;
    Ok(h.merged_normals())
}

/// `d + 1` affinely independent points chosen greedily (each farthest from the affine hull
/// of the previous ones).
fn initial_simplex(pts: &[f64], d: usize, eps: f64) -> Result<Vec<usize>, GeometryError> {
    let count = pts.len() / d;
    let p = |i: usize| &pts[i * d..(i + 1) * d];
    let first = (0..count)
        .min_by(|&i, &j| {
            p(i).iter()
                .zip(p(j))
                .map(|(a, b)| a.total_cmp(b))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .ok_or_else(|| GeometryError::TooFewVertices { needed: d + 1, found: 0 })?;
    let mut chosen = vec![first];
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(d);
    let mut r = vec![0.0; d];
    while chosen.len() <= d {
        let mut best = (0.0, NONE, Vec::new());
        for i in 0..count {
            for (c, (x, o)) in r.iter_mut().zip(p(i).iter().zip(p(first))) {
                *c = x - o;
            }
            for u in &basis {
                let s: f64 = u.iter().zip(&r).map(|(a, b)| a * b).sum();
                for (c, a) in r.iter_mut().zip(u) {
                    *c -= s * a;
                }
            }
            let norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > best.0 {
                best = (norm, i, r.clone());
            }
        }
        if best.0 <= eps {
            return Err(GeometryError::Hull {
                detail: format!(
                    "the points are flat within {eps:e} in {d}-D (only {} affinely independent)",
                    chosen.len()
                ),
            });
        }
        chosen.push(best.1);
        basis.push(best.2.iter().map(|x| x / best.0).collect());
    }
    Ok(chosen)
}

impl Hull<'_> {
    fn point(&self, i: usize) -> &[f64] {
        &self.pts[i * self.d..(i + 1) * self.d]
    }

    /// Signed distance of point `i` above facet `f`.
    fn dist(&self, f: usize, i: usize) -> f64 {
        let fct = &self.facets[f];
        fct.normal.iter().zip(self.point(i)).map(|(a, b)| a * b).sum::<f64>() - fct.offset
    }

    /// Unit normal (by cofactors, exact for axis-aligned facets) and offset of the
    /// hyperplane through `verts`, oriented away from `inner`.
    fn hyperplane(&self, verts: &[usize]) -> Result<(Vec<f64>, f64), GeometryError> {
        let d = self.d;
        let q0 = self.point(verts[0]);
        let m = DMatrix::from_fn(d - 1, d, |i, j| self.point(verts[i + 1])[j] - q0[j]);
        let mut normal = vec![0.0; d];
        let mut minor = DMatrix::zeros(d - 1, d - 1);
        for (k, nk) in normal.iter_mut().enumerate() {
            for (c, j) in (0..d).filter(|&j| j != k).enumerate() {
                minor.set_column(c, &m.column(j));
            }
            let det = minor.clone().lu().determinant();
            *nk = if k % 2 == 0 { det } else { -det };
        }
        let norm = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(GeometryError::Hull { detail: format!("degenerate facet through points {verts:?}") });
        }
        normal.iter_mut().for_each(|x| *x /= norm);
        let mut offset: f64 = normal.iter().zip(q0).map(|(a, b)| a * b).sum();
        let inner: f64 = normal.iter().zip(&self.inner).map(|(a, b)| a * b).sum();
        if inner > offset {
            normal.iter_mut().for_each(|x| *x = -*x);
            offset = -offset;
        }
        Ok((normal, offset))
    }

    fn ridge(verts: &[usize], skip: usize) -> Vec<usize> {
        verts.iter().enumerate().filter(|&(j, _)| j != skip).map(|(_, &v)| v).collect()
    }

    fn add_facet(&mut self, verts: Vec<usize>) -> Result<usize, GeometryError> {
        let (normal, offset) = self.hyperplane(&verts)?;
        let id = self.facets.len();
        for k in 0..self.d {
            let slots = self.ridges.entry(Self::ridge(&verts, k)).or_insert([NONE, NONE]);
            match slots.iter().position(|&s| s == NONE) {
                Some(s) => slots[s] = id,
                None => {
                    return Err(GeometryError::Hull {
                        detail: format!("ridge {:?} has more than two facets", Self::ridge(&verts, k)),
                    })
                }
            }
        }
        self.facets.push(Facet { verts, normal, offset, outside: Vec::new(), alive: true });
        self.alive += 1;
        Ok(id)
    }

    fn remove_facet(&mut self, f: usize) {
        for k in 0..self.d {
            let key = Self::ridge(&self.facets[f].verts, k);
            if let Some(slots) = self.ridges.get_mut(&key) {
                slots.iter_mut().filter(|s| **s == f).for_each(|s| *s = NONE);
                if slots == &[NONE, NONE] {
                    self.ridges.remove(&key);
                }
            }
        }
        self.facets[f].alive = false;
        self.facets[f].outside = Vec::new();
        self.alive -= 1;
    }

    /// Puts every point on the conflict list of the candidate facet it is farthest above
    /// (by more than `eps`); points above none are inside and dropped.
    fn assign(&mut self, points: impl Iterator<Item = usize>, candidates: &[usize]) {
        for i in points {
            let mut best = (self.eps, NONE);
            for &f in candidates {
                let dist = self.dist(f, i);
                if dist > best.0 {
                    best = (dist, f);
                }
            }
            if best.1 != NONE {
                self.facets[best.1].outside.push(i);
            }
        }
    }

    /// Adds the farthest point above facet `f`; returns the new facets.
    fn add_point(&mut self, f: usize) -> Result<Vec<usize>, GeometryError> {
        let outside = &self.facets[f].outside;
        let p = outside
            .iter()
            .copied()
            .max_by(|&a, &b| self.dist(f, a).total_cmp(&self.dist(f, b)))
            .unwrap_or(NONE);
        // Visible region by breadth-first search from f; horizon = ridges to non-visible facets.
        let mut mark: HashMap<usize, bool> = HashMap::new();
        mark.insert(f, true);
        let mut visible = vec![f];
        let mut horizon: Vec<Vec<usize>> = Vec::new();
        let mut next = 0;
        while next < visible.len() {
            let g = visible[next];
            next += 1;
            for k in 0..self.d {
                let key = Self::ridge(&self.facets[g].verts, k);
                let nb = match self.ridges.get(&key) {
                    Some(s) if s[0] == g => s[1],
                    Some(s) => s[0],
                    None => NONE,
                };
                if nb == NONE {
                    return Err(GeometryError::Hull { detail: format!("ridge {key:?} lost a facet") });
                }
                match mark.get(&nb) {
                    Some(true) => {}
                    Some(false) => horizon.push(key),
                    None => {
                        let vis = self.dist(nb, p) > self.eps;
                        mark.insert(nb, vis);
                        if vis {
                            visible.push(nb);
                        } else {
                            horizon.push(key);
                        }
                    }
                }
            }
        }
        let mut orphans: Vec<usize> = Vec::new();
        for &g in &visible {
            orphans.extend(self.facets[g].outside.iter().copied().filter(|&q| q != p));
            self.remove_facet(g);
        }
        let mut new = Vec::with_capacity(horizon.len());
        for mut verts in horizon {
            verts.push(p);
            verts.sort_unstable();
            new.push(self.add_facet(verts)?);
        }
        self.assign(orphans.into_iter(), &new);
        Ok(new)
    }

    /// Every ridge of a live facet must have two live facets.
    fn check_closed(&self) -> Result<(), GeometryError> {
        for (key, s) in &self.ridges {
            if s.iter().any(|&f| f == NONE || !self.facets[f].alive) {
                return Err(GeometryError::Hull { detail: format!("ridge {key:?} is open") });
            }
        }
        Ok(())
    }

    /// One normal per group of adjacent live facets whose normals agree to `1e-9`.
    fn merged_normals(&self) -> Vec<Vec<f64>> {
        let n = self.facets.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for s in self.ridges.values() {
            let (a, b) = (&self.facets[s[0]].normal, &self.facets[s[1]].normal);
            if a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9) {
                let (ra, rb) = (root(&mut parent, s[0]), root(&mut parent, s[1]));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
        (0..n)
            .filter(|&f| self.facets[f].alive && root(&mut parent, f) == f)
            .map(|f| self.facets[f].normal.clone())
            .collect()
    }
}
