//! Transcription of a [`Problem`] into a graph of convex sets: one vertex per region
//! (a Bézier segment and its duration), edges inside subgraphs and along connections,
//! dummy vertices for multi-region sources and targets.

use super::constraints as cons;
use super::costs::segment_costs;
use super::layout::Layout;
use super::problem::{Connection, DerivativeSurrogate, EdgeRule, Problem, Subgraph};
use crate::gcs::{Constraint, Graph, Vertex, VertexId};
use crate::geometry::{intersects_all, ConvexSet, GeometryError};
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

/// Tolerance of the intersection tests that decide edges (touching regions count).
pub const INTERSECTION_TOL: f64 = 1e-9;

/// What a vertex of the transcribed graph stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexKind {
    /// Region `region` of subgraph `subgraph`.
    Region {
        /// Subgraph index.
        subgraph: usize,
        /// Region index.
        region: usize,
    },
    /// The empty-variable vertex joining several source (or target) regions.
    Dummy,
}

/// The graph and the bookkeeping to read trajectories back out of it.
#[derive(Debug, Clone)]
pub struct Transcription {
    /// The graph of convex sets.
    pub graph: Graph,
    /// Source vertex.
    pub source: VertexId,
    /// Target vertex.
    pub target: VertexId,
    /// What each vertex is.
    pub kinds: Vec<VertexKind>,
    /// Variable layout of each vertex (dummies: n = 0).
    pub layouts: Vec<Layout>,
    /// For each vertex, the first vertex of the same subgraph with an identical region (itself
    /// if none): paths that agree up to such copies give the same trajectories.
    pub twin: Vec<VertexId>,
}

/// Vertex variables, set and costs of region `r` of subgraph `g`.
/// With `h_range = Some((lo, hi))` the duration is restricted to `[lo, hi]` and derivative
/// bounds use the McCormick secant of hᴺ over it (thesis eq. 3.9); otherwise the h0
/// surrogate (eq. 3.10).
fn region_vertex(
    p: &Problem,
    g: &Subgraph,
    r: usize,
    opts: &TranscriptionSettings,
    h_range: Option<(f64, f64)>,
) -> (Vertex, Layout) {
    let l = Layout::new(p.dimension, g.order);
    let region = &g.regions[r];
    let faces = match region {
        ConvexSet::HPolytope(h) => h.num_faces(),
        _ => 0,
    };
    let (mut constraints, mut restriction_only) = (Vec::new(), Vec::new());
    for k in 0..=l.order {
        let rows = cons::point_in_set(region, |j| l.r(k, j));
        let interior = k > 0 && k < l.order;
        if interior && faces >= opts.interior_rows_min_faces {
            restriction_only.extend(rows);
        } else {
            constraints.extend(rows);
        }
    }
    let mut relaxation_only = Vec::new();
    if l.has_h() {
        constraints.push(cons::duration_bounds(&l, g.h_min, g.h_max));
        if let Some(v) = &g.velocity_bounds {
            constraints.push(cons::velocity_bounds(&l, v));
        }
        for d in &g.derivative_bounds {
            let h0 = cons::derivative_bound_surrogate(&l, d.order, &d.bounds, d.h0);
            match h_range {
                // The copy's range and secant shape the relaxation; a rounded path is
                // restricted on the region with the h0 surrogate, like without copies.
                Some((lo, hi)) => {
                    relaxation_only.push(cons::duration_bounds(&l, lo, hi));
                    relaxation_only.push(cons::derivative_bound_mccormick(&l, d.order, &d.bounds, lo, hi));
                    restriction_only.push(h0);
                }
                None => constraints.push(h0),
            }
        }
    }
    let name = match h_range {
        Some((lo, hi)) => format!("{}[{r}] h∈[{lo:.3e}, {hi:.3e}]", g.name),
        None => format!("{}[{r}]", g.name),
    };
    let v = Vertex {
        name,
        dim: l.dim(),
        constraints,
        costs: segment_costs(&l, &g.costs),
        restriction_only,
        relaxation_only,
    };
    (v, l)
}

/// Duration ranges of the copies of each region of `g`: `[None]` (one vertex, h0 surrogate)
/// unless the problem asks for the piecewise-McCormick surrogate and `g` has derivative
/// bounds; then K ranges ("fast … slow", thesis Figure 3.1) split at `h0·2^(i − K/2)`,
/// i = 1 … K−1, clipped to `[h_min, h_max]`.
fn mccormick_ranges(p: &Problem, g: &Subgraph) -> Vec<Option<(f64, f64)>> {
    match p.solver.derivative_surrogate {
        DerivativeSurrogate::McCormick { pieces } if g.order > 0 && !g.derivative_bounds.is_empty() => {
            let k = pieces.max(1);
            let mut cuts = vec![g.h_min];
            for i in 1..k {
                let c = g.h0() * 2f64.powf(i as f64 - k as f64 / 2.0);
                if c > *cuts.last().unwrap_or(&g.h_min) && c < g.h_max {
                    cuts.push(c);
                }
            }
            cuts.push(g.h_max);
            cuts.windows(2).map(|w| Some((w[0], w[1]))).collect()
        }
        _ => vec![None],
    }
}

/// H-polytope regions with at least this many faces are large: in the relaxation only their
/// first and last control points are constrained to them (the interior ones are left to the
/// restriction, which adds them lazily), and in the nonlinear refinement their rows are lazy.
/// The 7-D regions of a robot arm have dozens of faces, of which few are ever active, while
/// 2-D polygons and boxes stay whole.
pub const LARGE_REGION_FACES: usize = 16;

/// Options of the transcription.
#[derive(Debug, Clone, PartialEq)]
pub struct TranscriptionSettings {
    /// Regions with at least this many faces get relaxation rows on their first and last
    /// control points only (default [`LARGE_REGION_FACES`]; `usize::MAX`: every control point).
    pub interior_rows_min_faces: usize,
}

impl Default for TranscriptionSettings {
    fn default() -> Self {
        Self { interior_rows_min_faces: LARGE_REGION_FACES }
    }
}

/// A content hash of a set, so identical regions in several subgraphs share tests.
fn set_key(s: &ConvexSet) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let mut put = |x: &[f64]| x.iter().for_each(|v| v.to_bits().hash(&mut h));
    match s {
        ConvexSet::Point(p) => put(p.as_slice()),
        ConvexSet::Box(b) => {
            put(b.lb.as_slice());
            put(b.ub.as_slice());
        }
        ConvexSet::HPolytope(hp) => {
            put(hp.a.as_slice());
            put(hp.b.as_slice());
        }
    }
    h.finish()
}

/// A candidate edge between two regions, to be kept if the sets (and subspace) intersect.
struct EdgeCandidate<'a> {
    u: VertexId,
    v: VertexId,
    sets: [&'a ConvexSet; 2],
    subspace: Option<&'a ConvexSet>,
    conn: Option<usize>,
    /// Also add the reverse edge (pairs inside a subgraph are tested once).
    mirror: bool,
}

/// Results of intersection tests keyed by the content of the sets, shared between the
/// transcriptions of the stages of one problem.
#[derive(Debug, Default)]
pub struct IntersectionCache {
    known: std::sync::Mutex<HashMap<(u64, u64, u64), bool>>,
}

/// Runs the intersection tests of all candidates, in parallel: closed forms for boxes and
/// points, LPs (shared between identical pairs through `cache`) for polytopes.
fn test_candidates(cands: &[EdgeCandidate], cache: &IntersectionCache) -> Result<Vec<bool>, GeometryError> {
    let cheap = |c: &EdgeCandidate| {
        c.sets.iter().chain(c.subspace.as_ref()).all(|s| !matches!(s, ConvexSet::HPolytope(_)))
    };
    let (easy, hard): (Vec<usize>, Vec<usize>) = (0..cands.len()).partition(|&i| cheap(&cands[i]));
    let easy_results: Result<Vec<bool>, GeometryError> = easy
        .par_iter()
        .map(|&i| {
            let c = &cands[i];
            let mut sets: Vec<&ConvexSet> = c.sets.to_vec();
            sets.extend(c.subspace);
            intersects_all(&sets, INTERSECTION_TOL)
        })
        .collect();
    let hard_cands: Vec<&EdgeCandidate> = hard.iter().map(|&i| &cands[i]).collect();
    let hard_results = test_with_cache(&hard_cands, cache)?;
    let mut out = vec![false; cands.len()];
    for (&i, b) in easy.iter().zip(easy_results?) {
        out[i] = b;
    }
    for (&i, b) in hard.iter().zip(hard_results) {
        out[i] = b;
    }
    Ok(out)
}

/// Intersection tests through the content-keyed cache.
fn test_with_cache(cands: &[&EdgeCandidate], cache: &IntersectionCache) -> Result<Vec<bool>, GeometryError> {
    let keys: Vec<(u64, u64, u64)> = cands
        .iter()
        .map(|c| {
            let (a, b) = (set_key(c.sets[0]), set_key(c.sets[1]));
            (a.min(b), a.max(b), c.subspace.map(set_key).unwrap_or(0))
        })
        .collect();
    let mut first: HashMap<(u64, u64, u64), usize> = HashMap::new();
    for (i, k) in keys.iter().enumerate() {
        first.entry(*k).or_insert(i);
    }
    let known: HashMap<(u64, u64, u64), bool> = match cache.known.lock() {
        Ok(k) => first.keys().filter_map(|key| k.get(key).map(|&b| (*key, b))).collect(),
        Err(_) => HashMap::new(),
    };
    let unique: Vec<usize> = {
        let mut u: Vec<usize> =
            first.iter().filter(|(k, _)| !known.contains_key(k)).map(|(_, &i)| i).collect();
        u.sort_unstable();
        u
    };
    let results: Result<Vec<(usize, bool)>, GeometryError> = unique
        .par_iter()
        .map(|&i| {
            let c = &cands[i];
            let mut sets: Vec<&ConvexSet> = c.sets.to_vec();
            if let Some(s) = c.subspace {
                sets.push(s);
            }
            intersects_all(&sets, INTERSECTION_TOL).map(|b| (i, b))
        })
        .collect();
    let by_first: HashMap<usize, bool> = results?.into_iter().collect();
    if let Ok(mut k) = cache.known.lock() {
        for (&i, &b) in &by_first {
            k.insert(keys[i], b);
        }
    }
    Ok(keys.iter().map(|k| known.get(k).copied().unwrap_or_else(|| by_first[&first[k]])).collect())
}

/// Builds the graph of convex sets for `p` (assumed validated) with default settings.
pub fn transcribe(p: &Problem) -> Result<Transcription, GeometryError> {
    transcribe_with(p, &TranscriptionSettings::default(), &IntersectionCache::default())
}

/// Builds the graph of convex sets for `p` (assumed validated).
pub fn transcribe_with(
    p: &Problem,
    opts: &TranscriptionSettings,
    cache: &IntersectionCache,
) -> Result<Transcription, GeometryError> {
    let mut b = Builder::vertices(p, opts);
    let (cands, explicit) = edge_candidates(p, &b.ids);
    let keep = test_candidates(&cands, cache)?;
    for (u0, v0) in explicit {
        let gi = match b.kinds[u0] {
            VertexKind::Region { subgraph, .. } => subgraph,
            VertexKind::Dummy => usize::MAX,
        };
        let g = &p.subgraphs[gi];
        b.add_edges(u0, v0, |u, v| internal_edge(u, v, g));
    }
    b.add_intersecting_edges(&cands, &keep);
    for (c, _) in cands.iter().zip(&keep).filter(|(c, k)| **k && !c.mirror) {
        if let Some(ci) = c.conn {
            b.add_edges(c.u, c.v, |lu, lv| connection_edge(p, &p.connections[ci], lu, lv));
        }
    }
    let source = b.terminal(p.source, true);
    let target = b.terminal(p.target, false);
    let twin = b.twins();
    let Builder { graph, kinds, layouts, .. } = b;
    Ok(Transcription { graph, source, target, kinds, layouts, twin })
}

/// A graph under construction, with what its vertices stand for.
struct Builder<'p> {
    p: &'p Problem,
    graph: Graph,
    kinds: Vec<VertexKind>,
    layouts: Vec<Layout>,
    /// `ids[g][r]`: the (first) vertex of region r of subgraph g.
    ids: Vec<Vec<VertexId>>,
    /// `copies[v]`: every vertex standing for the same region as v (McCormick pieces), v first.
    copies: HashMap<VertexId, Vec<VertexId>>,
}

impl<'p> Builder<'p> {
    /// One vertex per region (several per McCormick piece), no edges.
    fn vertices(p: &'p Problem, opts: &TranscriptionSettings) -> Self {
        let mut b = Builder {
            p,
            graph: Graph::new(),
            kinds: Vec::new(),
            layouts: Vec::new(),
            ids: Vec::new(),
            copies: HashMap::new(),
        };
        for (gi, g) in p.subgraphs.iter().enumerate() {
            let mut row = Vec::new();
            let ranges = mccormick_ranges(p, g);
            for r in 0..g.regions.len() {
                let mut these = Vec::new();
                for range in &ranges {
                    let (v, l) = region_vertex(p, g, r, opts, *range);
                    these.push(b.graph.add_vertex(v));
                    b.kinds.push(VertexKind::Region { subgraph: gi, region: r });
                    b.layouts.push(l);
                }
                row.push(these[0]);
                b.copies.insert(these[0], these);
            }
            b.ids.push(row);
        }
        b
    }

    fn all(&self, v: VertexId) -> Vec<VertexId> {
        self.copies.get(&v).cloned().unwrap_or_else(|| vec![v])
    }

    /// Edges from every copy of `u0` to every copy of `v0`, with constraints `edge(lu, lv)`.
    fn add_edges(&mut self, u0: VertexId, v0: VertexId, edge: impl Fn(&Layout, &Layout) -> Vec<Constraint>) {
        for u in self.all(u0) {
            for v in self.all(v0) {
                let c = edge(&self.layouts[u], &self.layouts[v]);
                self.graph.add_edge(u, v, c, Vec::new());
            }
        }
    }

    /// The edges between intersecting regions of each subgraph, in a fixed order (i → j for
    /// all i ≠ j, row by row), so that edge ids, and with them the seeded rounding, do not
    /// depend on how pairs were tested.
    fn add_intersecting_edges(&mut self, cands: &[EdgeCandidate], keep: &[bool]) {
        let mut internal: HashMap<(VertexId, VertexId), bool> = HashMap::new();
        for (c, &k) in cands.iter().zip(keep).filter(|(c, _)| c.mirror) {
            internal.insert((c.u, c.v), k);
            internal.insert((c.v, c.u), k);
        }
        let p = self.p;
        for (gi, g) in p.subgraphs.iter().enumerate() {
            if g.order == 0 || g.edges != EdgeRule::Intersecting {
                continue;
            }
            for i in 0..g.regions.len() {
                for j in (0..g.regions.len()).filter(|&j| j != i) {
                    let (u0, v0) = (self.ids[gi][i], self.ids[gi][j]);
                    if internal.get(&(u0, v0)).copied().unwrap_or(false) {
                        self.add_edges(u0, v0, |u, v| internal_edge(u, v, g));
                    }
                }
            }
        }
    }

    /// The source (target) vertex of subgraph `gi`: its single region, or a dummy joined to
    /// every region.
    fn terminal(&mut self, gi: usize, is_source: bool) -> VertexId {
        if self.ids[gi].len() == 1 && self.all(self.ids[gi][0]).len() == 1 {
            return self.ids[gi][0];
        }
        let name = if is_source { "source" } else { "target" };
        let d = self.graph.add_vertex(Vertex { name: name.into(), ..Vertex::default() });
        self.kinds.push(VertexKind::Dummy);
        self.layouts.push(Layout::new(0, 0));
        let regions: Vec<VertexId> = self.ids[gi].iter().flat_map(|&r| self.all(r)).collect();
        for r in regions {
            if is_source {
                self.graph.add_edge(d, r, Vec::new(), Vec::new());
            } else {
                self.graph.add_edge(r, d, Vec::new(), Vec::new());
            }
        }
        d
    }

    /// Each vertex's twin: the first vertex of the first equal region of its subgraph
    /// (copies of one region, McCormick pieces, are twins too: their paths refine alike).
    fn twins(&self) -> Vec<VertexId> {
        (0..self.kinds.len())
            .map(|v| match self.kinds[v] {
                VertexKind::Region { subgraph, region } => {
                    let regions = &self.p.subgraphs[subgraph].regions;
                    let first = (0..region).find(|&r| regions[r] == regions[region]).unwrap_or(region);
                    self.ids[subgraph][first]
                }
                VertexKind::Dummy => v,
            })
            .collect()
    }
}

/// Candidate edges: pairs of regions inside subgraphs of order ≥ 1 (to test for
/// intersection; explicit pairs apart), then along connections.
fn edge_candidates<'p>(
    p: &'p Problem,
    ids: &[Vec<VertexId>],
) -> (Vec<EdgeCandidate<'p>>, Vec<(VertexId, VertexId)>) {
    let mut cands: Vec<EdgeCandidate> = Vec::new();
    let mut explicit: Vec<(VertexId, VertexId)> = Vec::new();
    for (gi, g) in p.subgraphs.iter().enumerate() {
        if g.order == 0 {
            continue;
        }
        match &g.edges {
            EdgeRule::Intersecting => {
                // Each unordered pair is tested once; both directions are added.
                for i in 0..g.regions.len() {
                    for j in i + 1..g.regions.len() {
                        let sets = [&g.regions[i], &g.regions[j]];
                        let (u, v) = (ids[gi][i], ids[gi][j]);
                        cands.push(EdgeCandidate { u, v, sets, subspace: None, conn: None, mirror: true });
                    }
                }
            }
            EdgeRule::Explicit(pairs) => {
                explicit.extend(pairs.iter().map(|&(i, j)| (ids[gi][i], ids[gi][j])))
            }
        }
    }
    for (ci, c) in p.connections.iter().enumerate() {
        let (a, b) = (&p.subgraphs[c.from], &p.subgraphs[c.to]);
        for i in 0..a.regions.len() {
            for j in 0..b.regions.len() {
                let sets = [&a.regions[i], &b.regions[j]];
                let (u, v) = (ids[c.from][i], ids[c.to][j]);
                let subspace = c.subspace.as_ref();
                cands.push(EdgeCandidate { u, v, sets, subspace, conn: Some(ci), mirror: false });
            }
        }
    }
    (cands, explicit)
}

/// Constraints of an edge between two regions of subgraph `g`: C0 and the continuity
/// surrogate up to `g.continuity_order`.
fn internal_edge(u: &Layout, v: &Layout, g: &Subgraph) -> Vec<Constraint> {
    let v = v.shifted(u.dim());
    let mut c = vec![cons::position_continuity(u, &v)];
    c.extend(cons::continuity_surrogate(u, &v, g.continuity_order, g.h0(), g.h0()));
    c
}

/// Constraints of an edge along a connection: C0, the subspace, zero derivatives,
/// joint velocity bounds and the continuity surrogate across the joint.
fn connection_edge(p: &Problem, c: &Connection, u: &Layout, v: &Layout) -> Vec<Constraint> {
    let v = v.shifted(u.dim());
    let mut out = vec![cons::position_continuity(u, &v)];
    if let Some(s) = &c.subspace {
        out.extend(cons::point_in_set(s, |j| u.endpoint(true, j)));
    }
    for (l, at_end) in [(u, true), (&v, false)] {
        if l.has_h() {
            out.extend(cons::zero_derivatives(l, at_end, c.zero_derivatives));
            if let Some(b) = &c.velocity_bounds {
                out.push(cons::endpoint_velocity_bounds(l, at_end, b));
            }
        }
    }
    let (h0u, h0v) = (p.subgraphs[c.from].h0(), p.subgraphs[c.to].h0());
    out.extend(cons::continuity_surrogate(u, &v, c.continuity_order, h0u, h0v));
    out
}
