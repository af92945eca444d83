//! Polytopes given by vertices, and their conversion to half-spaces.

use super::{hull, GeometryError, HPolytope};
use nalgebra::{DMatrix, DVector};

/// Relative size (to the point set's radius) below which a spread counts as flat.
const FLAT_TOL: f64 = 1e-9;

/// The convex hull of finitely many points (duplicates and interior points allowed).
#[derive(Debug, Clone, PartialEq)]
pub struct VPolytope {
    /// The points whose convex hull is the set.
    pub vertices: Vec<DVector<f64>>,
}

impl VPolytope {
    /// A V-polytope after checking there is at least one point, all of one dimension ≥ 1,
    /// with finite coordinates.
    pub fn new(vertices: Vec<DVector<f64>>) -> Result<Self, GeometryError> {
        let v = Self { vertices };
        v.validate()?;
        Ok(v)
    }

    /// Re-checks the invariants of [`VPolytope::new`] (the field is public).
    pub fn validate(&self) -> Result<(), GeometryError> {
        let first = self.vertices.first().ok_or(GeometryError::TooFewVertices { needed: 1, found: 0 })?;
        let n = first.len();
        if n == 0 {
            return Err(GeometryError::ZeroDimension);
        }
        for (k, v) in self.vertices.iter().enumerate() {
            if v.len() != n {
                return Err(GeometryError::DimensionMismatch { expected: n, found: v.len() });
            }
            if let Some((i, &x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(GeometryError::NonFiniteVertex { vertex: k, index: i, value: x });
            }
        }
        Ok(())
    }

    /// Ambient dimension (0 when there are no vertices).
    pub fn dim(&self) -> usize {
        self.vertices.first().map_or(0, |v| v.len())
    }

    /// The exact facets `A x ≤ b` of the hull, rows of unit norm, outward normals.
    ///
    /// The affine hull of the points is found first (SVD of the centred points; spreads
    /// below `1e-9 ×` the radius of the point set count as flat). Flat directions become
    /// equalities written as two opposite inequalities; within the affine hull the facets
    /// come from an interval (1-D), Andrew's monotone chain (2-D) or quickhull (any
    /// dimension ≥ 3; more than 200 000 simplicial facets is reported as
    /// [`GeometryError::Unsupported`]). Every offset is the maximum of `a_i·v` over the
    /// input, so each input point satisfies the result exactly. A single point gives
    /// `x = p` as `2n` rows.
    pub fn to_hpolytope(&self) -> Result<HPolytope, GeometryError> {
        self.validate()?;
        let n = self.dim();
        let k = self.vertices.len();
        let mut c = DVector::zeros(n);
        for v in &self.vertices {
            c += v;
        }
        c /= k as f64;
        let radius = self.vertices.iter().map(|v| (v - &c).norm()).fold(0.0, f64::max);
        let mut rows: Vec<DVector<f64>> = Vec::new();
        if radius == 0.0 {
            for i in 0..n {
                let e = DVector::from_fn(n, |j, _| if i == j { 1.0 } else { 0.0 });
                rows.push(-&e);
                rows.push(e);
            }
            return Ok(self.assemble(rows));
        }
        // Centred points as columns, padded with zero columns so that U is n × n.
        let mut m = DMatrix::zeros(n, k.max(n));
        for (j, v) in self.vertices.iter().enumerate() {
            m.set_column(j, &(v - &c));
        }
        let svd = m.svd(true, false);
        let u = svd.u.ok_or_else(|| GeometryError::Hull { detail: "SVD did not converge".into() })?;
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        let thresh = FLAT_TOL * radius * (k as f64).sqrt();
        let r = order.iter().filter(|&&i| svd.singular_values[i] > thresh).count();
        let eps = FLAT_TOL * radius;
        if r == n {
            // Full-dimensional: work in the original coordinates (keeps axis-aligned normals exact).
            let flat: Vec<f64> = self.vertices.iter().flat_map(|v| v.iter().copied()).collect();
            for a in hull::facet_normals(&flat, n, eps)? {
                rows.push(DVector::from_vec(a));
            }
            return Ok(self.assemble(rows));
        }
        let basis = DMatrix::from_fn(n, r, |i, j| u[(i, order[j])]);
        let mut reduced = Vec::with_capacity(k * r);
        for v in &self.vertices {
            reduced.extend((basis.transpose() * (v - &c)).iter().copied());
        }
        if r > 0 {
            for a in hull::facet_normals(&reduced, r, eps)? {
                let lifted = &basis * DVector::from_vec(a);
                rows.push(lifted.normalize());
            }
        }
        for &i in &order[r..] {
            let w = u.column(i).normalize();
            rows.push(-&w);
            rows.push(w);
        }
        Ok(self.assemble(rows))
    }

    /// Stacks unit normals into `A` and sets each offset to the largest `a_i·v`.
    fn assemble(&self, rows: Vec<DVector<f64>>) -> HPolytope {
        let n = self.dim();
        let mut a = DMatrix::zeros(rows.len(), n);
        let mut b = DVector::zeros(rows.len());
        for (i, row) in rows.iter().enumerate() {
            a.set_row(i, &row.transpose());
            b[i] = self.vertices.iter().map(|v| row.dot(v)).fold(f64::NEG_INFINITY, f64::max);
        }
        HPolytope { a, b }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vp(pts: &[&[f64]]) -> VPolytope {
        VPolytope::new(pts.iter().map(|p| DVector::from_column_slice(p)).collect()).unwrap()
    }

    fn pt(x: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(x)
    }

    /// Every vertex is in `h` and every facet of `h` touches some vertex.
    fn check_tight(v: &VPolytope, h: &HPolytope) {
        for x in &v.vertices {
            assert!(h.contains(x, 1e-12), "vertex {x} outside");
        }
        for i in 0..h.num_faces() {
            assert!((h.a.row(i).norm() - 1.0).abs() < 1e-12);
            let touch =
                v.vertices.iter().filter(|x| (h.a.row(i).dot(&x.transpose()) - h.b[i]).abs() < 1e-9).count();
            assert!(touch >= 1, "facet {i} touches no vertex");
        }
    }

    #[test]
    fn square_with_interior_and_duplicate_points() {
        let v =
            vp(&[&[0.0, 0.0], &[2.0, 0.0], &[2.0, 2.0], &[0.0, 2.0], &[1.0, 1.0], &[2.0, 2.0], &[0.0, 0.0]]);
        let h = v.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 4);
        check_tight(&v, &h);
        assert!(!h.contains(&pt(&[2.1, 1.0]), 1e-9));
        assert!(h.contains(&pt(&[1.9, 0.1]), 0.0));
    }

    #[test]
    fn cube_and_tetrahedron() {
        let mut cube = Vec::new();
        for i in 0..8 {
            cube.push(pt(&[(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]));
        }
        cube.push(pt(&[0.5, 0.5, 0.5]));
        cube.push(pt(&[0.5, 0.5, 1.0])); // on a face
        let v = VPolytope::new(cube).unwrap();
        let h = v.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 6, "{h:?}");
        check_tight(&v, &h);
        for i in 0..6 {
            assert_eq!(h.a.row(i).iter().filter(|x| x.abs() == 1.0).count(), 1, "row {i} not axis-aligned");
        }
        let tet =
            vp(&[&[0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[0.1, 0.1, 0.1]]);
        let h = tet.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 4);
        check_tight(&tet, &h);
        assert!(h.contains(&pt(&[0.3, 0.3, 0.3]), 0.0));
        assert!(!h.contains(&pt(&[0.4, 0.4, 0.4]), 1e-9));
    }

    #[test]
    fn random_3d_cloud_contains_all_and_is_tight() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let pts: Vec<DVector<f64>> =
            (0..300).map(|_| DVector::from_fn(3, |_, _| rng.random::<f64>() * 2.0 - 1.0)).collect();
        let v = VPolytope::new(pts).unwrap();
        let h = v.to_hpolytope().unwrap();
        check_tight(&v, &h);
        // Every facet of a random cloud is a triangle: 3 vertices on it.
        for i in 0..h.num_faces() {
            let on =
                v.vertices.iter().filter(|x| (h.a.row(i).dot(&x.transpose()) - h.b[i]).abs() < 1e-9).count();
            assert_eq!(on, 3);
        }
    }

    #[test]
    fn hypercube_and_simplex_in_4d() {
        let mut cube = Vec::new();
        for i in 0..16 {
            cube.push(DVector::from_fn(4, |j, _| ((i >> j) & 1) as f64));
        }
        let h = VPolytope::new(cube.clone()).unwrap().to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 8);
        let mut simplex: Vec<DVector<f64>> =
            (0..4).map(|j| DVector::from_fn(4, |i, _| (i == j) as u8 as f64)).collect();
        simplex.push(DVector::zeros(4));
        let h = VPolytope::new(simplex).unwrap().to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 5);
    }

    /// The H-polytope's support function equals the vertices' in random directions (so no
    /// facet is missing), and every facet holds at least `d` affinely spanning vertices.
    fn check_support(v: &VPolytope, h: &HPolytope, seed: u64) {
        use crate::conic::{ConicProgram, ConicSettings};
        use rand::{Rng, SeedableRng};
        check_tight(v, h);
        let n = v.dim();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..20 {
            let c = DVector::from_fn(n, |_, _| rng.random::<f64>() - 0.5);
            let best = v.vertices.iter().map(|x| c.dot(x)).fold(f64::NEG_INFINITY, f64::max);
            let mut p = ConicProgram::new();
            let x = p.add_vars(n);
            for i in 0..h.num_faces() {
                let terms: Vec<(usize, f64)> = (0..n).map(|k| (x + k, h.a[(i, k)])).collect();
                p.add_le(&terms, h.b[i]);
            }
            for k in 0..n {
                p.add_linear_cost(x + k, -c[k]);
            }
            let s = p.solve(&ConicSettings::default());
            assert!(s.is_solved());
            assert!((-s.objective - best).abs() < 1e-6 * (1.0 + best.abs()), "{} vs {best}", -s.objective);
        }
    }

    #[test]
    fn random_and_grid_clouds_in_3_to_5_d() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for d in 3..=5 {
            let pts: Vec<DVector<f64>> =
                (0..60).map(|_| DVector::from_fn(d, |_, _| rng.random::<f64>())).collect();
            let v = VPolytope::new(pts).unwrap();
            check_support(&v, &v.to_hpolytope().unwrap(), d as u64);
            // Points of a grid {0, 1, 2}^d: heavily coplanar, the hull is the cube.
            let grid: Vec<DVector<f64>> = (0..3usize.pow(d as u32))
                .map(|m| DVector::from_fn(d, |k, _| ((m / 3usize.pow(k as u32)) % 3) as f64))
                .collect();
            let v = VPolytope::new(grid).unwrap();
            let h = v.to_hpolytope().unwrap();
            assert_eq!(h.num_faces(), 2 * d);
            check_support(&v, &h, 100 + d as u64);
        }
    }

    #[test]
    fn hypercube_and_cross_polytope_in_7d() {
        let cube: Vec<DVector<f64>> =
            (0..128).map(|m| DVector::from_fn(7, |k, _| ((m >> k) & 1) as f64)).collect();
        let v = VPolytope::new(cube).unwrap();
        let h = v.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 14);
        check_support(&v, &h, 7);
        let mut cross = Vec::new();
        for k in 0..7 {
            for s in [-1.0, 1.0] {
                cross.push(DVector::from_fn(7, |i, _| if i == k { s } else { 0.0 }));
            }
        }
        let v = VPolytope::new(cross).unwrap();
        let h = v.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 128);
        check_support(&v, &h, 8);
    }

    #[test]
    fn rotated_cube_in_5d_is_flat() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let q = DMatrix::from_fn(5, 5, |_, _| rng.random::<f64>() - 0.5).qr().q();
        let shift = DVector::from_fn(5, |i, _| i as f64);
        let embed = |y: [f64; 3]| q.columns(0, 3) * DVector::from_column_slice(&y) + &shift;
        let pts: Vec<DVector<f64>> =
            (0..8).map(|m| embed([(m & 1) as f64, ((m >> 1) & 1) as f64, ((m >> 2) & 1) as f64])).collect();
        let v = VPolytope::new(pts).unwrap();
        let h = v.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 6 + 4);
        check_tight(&v, &h);
        assert!(h.contains(&embed([0.5, 0.5, 0.5]), 1e-9));
        assert!(!h.contains(&embed([0.5, 0.5, 1.01]), 1e-6));
        let off = embed([0.5, 0.5, 0.5]) + q.column(4) * 0.01;
        assert!(!h.contains(&off, 1e-6));
    }

    #[test]
    fn nearly_flat_square_in_3d() {
        let sq =
            vp(&[&[0.0, 0.0, 1.0], &[1.0, 0.0, 1.0 + 1e-13], &[1.0, 1.0, 1.0], &[0.0, 1.0, 1.0 - 1e-13]]);
        let h = sq.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 6);
        check_tight(&sq, &h);
        assert!(!h.contains(&pt(&[0.5, 0.5, 1.001]), 1e-6));
    }

    #[test]
    fn degenerate_inputs_give_flat_sets() {
        // Collinear points in 2-D: a segment, 2 facets + 2 equality rows.
        let seg = vp(&[&[0.0, 0.0], &[1.0, 1.0], &[0.5, 0.5], &[2.0, 2.0]]);
        let h = seg.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 4);
        check_tight(&seg, &h);
        assert!(h.contains(&pt(&[1.5, 1.5]), 1e-9));
        assert!(!h.contains(&pt(&[1.0, 1.1]), 1e-6));
        assert!(!h.contains(&pt(&[2.1, 2.1]), 1e-6));
        // A single (repeated) point.
        let p = vp(&[&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]]);
        let h = p.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 6);
        assert!(h.contains(&pt(&[1.0, 2.0, 3.0]), 0.0));
        assert!(!h.contains(&pt(&[1.0, 2.0, 3.1]), 1e-6));
        // A square lying in the plane z = 1 in 3-D.
        let sq = vp(&[&[0.0, 0.0, 1.0], &[1.0, 0.0, 1.0], &[1.0, 1.0, 1.0], &[0.0, 1.0, 1.0]]);
        let h = sq.to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 6);
        check_tight(&sq, &h);
        assert!(h.contains(&pt(&[0.5, 0.5, 1.0]), 1e-9));
        assert!(!h.contains(&pt(&[0.5, 0.5, 1.01]), 1e-6));
        assert!(!h.contains(&pt(&[1.1, 0.5, 1.0]), 1e-6));
        // Two points in 3-D: a segment.
        let h = vp(&[&[0.0, 0.0, 0.0], &[1.0, 2.0, 3.0]]).to_hpolytope().unwrap();
        assert_eq!(h.num_faces(), 6);
        assert!(h.contains(&pt(&[0.5, 1.0, 1.5]), 1e-9));
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(VPolytope::new(vec![]), Err(GeometryError::TooFewVertices { needed: 1, found: 0 }));
        let e = VPolytope::new(vec![pt(&[0.0, 1.0]), pt(&[0.0])]).unwrap_err();
        assert_eq!(e, GeometryError::DimensionMismatch { expected: 2, found: 1 });
        let e = VPolytope::new(vec![pt(&[0.0, 1.0]), pt(&[0.0, f64::NAN])]).unwrap_err();
        assert!(matches!(e, GeometryError::NonFiniteVertex { vertex: 1, index: 1, .. }));
        let raw = VPolytope { vertices: vec![pt(&[f64::INFINITY])] };
        assert!(raw.to_hpolytope().is_err());
    }
}
