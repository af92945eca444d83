//! The region graph: named collision-free polytopes, their usable adjacency, the lookup of
//! the region holding a configuration, and growth on demand at a configuration no region
//! holds.

use super::iris::{grow_region, IrisZoSettings};
use super::{CollisionChecker, RegionError};
use crate::geometry::HPolytope;
use nalgebra::DVector;
use rayon::prelude::*;
use serde_json::{json, Value};

/// Default minimum overlap of two adjacent regions: Chebyshev radius of their intersection
/// (rad or m).
pub const DEFAULT_MIN_OVERLAP: f64 = 1e-3;

/// One region of the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Its name (a hand seed's name, or `auto_<k>`, `grown_<k>`).
    pub name: String,
    /// `{q : A q ≤ b}` in the graph's joint order.
    pub polytope: HPolytope,
    /// The seed configuration it was grown from.
    pub seed: DVector<f64>,
    /// True when it passed the statistical collision test.
    pub certified: bool,
}

/// Regions and their adjacency.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionGraph {
    /// Coordinate names, in the order of the regions' columns.
    pub joint_order: Vec<String>,
    /// The regions.
    pub regions: Vec<Region>,
    /// Pairs `(i, j)`, `i < j`, whose intersection holds a ball of radius `min_overlap`.
    pub edges: Vec<(usize, usize)>,
    /// Minimum overlap (Chebyshev radius of the intersection, rad or m) of an edge.
    pub min_overlap: f64,
}

/// Chebyshev radius of `a ∩ b` (0 when empty or flat); a bounding-box test first.
pub fn overlap_radius(a: &HPolytope, b: &HPolytope, boxes: Option<(&Bbox, &Bbox)>, min: f64) -> f64 {
    if let Some((x, y)) = boxes {
        if (0..x.0.len()).any(|k| x.1[k].min(y.1[k]) - x.0[k].max(y.0[k]) < 2.0 * min) {
            return 0.0;
        }
    }
    match a.intersection(b).and_then(|p| p.chebyshev_center()) {
        Ok(Some((_, r))) => r,
        _ => 0.0,
    }
}

/// An axis-aligned bounding box `(lb, ub)`.
pub type Bbox = (DVector<f64>, DVector<f64>);

impl RegionGraph {
    /// The graph of `regions`, with edges where the overlap is at least `min_overlap`.
    pub fn new(
        joint_order: Vec<String>,
        regions: Vec<Region>,
        min_overlap: f64,
    ) -> Result<Self, RegionError> {
        if !(min_overlap >= 0.0 && min_overlap.is_finite()) {
            return Err(RegionError::invalid("graph.min_overlap", format!("{min_overlap} is not ≥ 0")));
        }
        let n = joint_order.len();
        for r in &regions {
            r.polytope.validate()?;
            if r.polytope.dim() != n || r.seed.len() != n {
                return Err(RegionError::invalid(
                    format!("region {}", r.name),
                    format!("not of dimension {n}"),
                ));
            }
        }
        let mut g = Self { joint_order, regions, edges: Vec::new(), min_overlap };
        let boxes = g.boxes()?;
        let pairs: Vec<(usize, usize)> =
            (0..g.regions.len()).flat_map(|i| (i + 1..g.regions.len()).map(move |j| (i, j))).collect();
        g.edges = pairs.into_par_iter().filter(|&(i, j)| g.adjacent(i, j, &boxes)).collect();
        Ok(g)
    }

    fn boxes(&self) -> Result<Vec<Bbox>, RegionError> {
        self.regions.par_iter().map(|r| Ok(r.polytope.bounding_box()?)).collect()
    }

    fn adjacent(&self, i: usize, j: usize, boxes: &[Bbox]) -> bool {
        let r = overlap_radius(
            &self.regions[i].polytope,
            &self.regions[j].polytope,
            Some((&boxes[i], &boxes[j])),
            self.min_overlap,
        );
        r > 0.0 && r >= self.min_overlap
    }

    /// Dimension of the configuration space.
    pub fn dim(&self) -> usize {
        self.joint_order.len()
    }

    /// Indices of the regions adjacent to region `i`.
    pub fn neighbors(&self, i: usize) -> Vec<usize> {
        self.edges
            .iter()
            .filter_map(|&(a, b)| {
                if a == i {
                    Some(b)
                } else if b == i {
                    Some(a)
                } else {
                    None
                }
            })
            .collect()
    }

    /// The region holding `q` deepest (largest distance to its nearest face), if any.
    pub fn locate(&self, q: &DVector<f64>) -> Option<usize> {
        if q.len() != self.dim() {
            return None;
        }
        let depth = |p: &HPolytope| {
            (0..p.num_faces())
                .map(|i| (p.b[i] - (p.a.row(i) * q)[0]) / p.a.row(i).norm().max(f64::MIN_POSITIVE))
                .fold(f64::INFINITY, f64::min)
        };
        self.regions
            .iter()
            .enumerate()
            .map(|(k, r)| (k, depth(&r.polytope)))
            .filter(|(_, d)| *d >= 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// The region holding `q`; when none does, grows one at `q` (IRIS-ZO, seed kept inside),
    /// adds it with its edges and returns its index. Errors when `q` collides.
    pub fn grow_at(
        &mut self,
        checker: &dyn CollisionChecker,
        q: &DVector<f64>,
        settings: &IrisZoSettings,
    ) -> Result<(usize, bool), RegionError> {
        if let Some(k) = self.locate(q) {
            return Ok((k, false));
        }
        let name = format!("grown_{}", self.regions.len());
        let settings = IrisZoSettings { require_seed_contained: true, ..settings.clone() };
        let grown = grow_region(checker, &name, q, None, &settings)?;
        tracing::info!(region = %name, faces = grown.polytope.num_faces(), "grew a region on demand");
        self.regions.push(Region {
            name,
            polytope: grown.polytope,
            seed: q.clone(),
            certified: grown.certified,
        });
        let k = self.regions.len() - 1;
        let boxes = self.boxes()?;
        let new: Vec<(usize, usize)> =
            (0..k).into_par_iter().filter(|&i| self.adjacent(i, k, &boxes)).map(|i| (i, k)).collect();
        self.edges.extend(new);
        Ok((k, true))
    }

    /// The regions in the region-file format of `config/iiwa_regions.json` (readable by
    /// `ros::regions::read_region_file` and usable in problem files).
    pub fn to_region_file(&self, description: &str) -> Value {
        let regions: Vec<Value> = self
            .regions
            .iter()
            .map(|r| {
                let p = &r.polytope;
                let a: Vec<Vec<f64>> =
                    (0..p.num_faces()).map(|i| p.a.row(i).iter().copied().collect()).collect();
                json!({"name": r.name, "num_halfspaces": p.num_faces(), "A": a, "b": p.b.as_slice()})
            })
            .collect();
        json!({
            "description": description,
            "dimension": self.dim(),
            "joint_order": self.joint_order,
            "regions": regions,
        })
    }
}
