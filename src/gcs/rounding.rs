//! Randomized depth-first rounding of relaxed flows into distinct source–target paths
//! (Marcucci et al. 2023): at each vertex, pick a not-yet-visited successor with
//! probability proportional to its edge flow; back up at dead ends.
//!
//! All `max_rounding_trials` walks are drawn (they cost microseconds), and of the distinct
//! paths found the `max_rounded_paths` most probable ones (largest product of edge flows)
//! are returned, most probable first, since the most probable paths tend to be at least as
//! cheap as the first distinct draws.

use super::graph::{EdgeId, Graph, VertexId};
use super::paths::shortest_path;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Settings of the rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct RoundingSettings {
    /// Stop after this many distinct paths (default 5).
    pub max_rounded_paths: usize,
    /// Stop after this many random walks (default 100).
    pub max_rounding_trials: usize,
    /// Edges with flow at or below this are never taken (default 1e-4).
    pub flow_tolerance: f64,
    /// Seed of the random draws (default 0).
    pub seed: u64,
    /// Also consider the greedy path (largest flow at every step) (default true).
    pub include_greedy: bool,
}

impl Default for RoundingSettings {
    fn default() -> Self {
        Self {
            max_rounded_paths: 5,
            max_rounding_trials: 100,
            flow_tolerance: 1e-4,
            seed: 0,
            include_greedy: true,
        }
    }
}

/// Draws distinct paths (as edge lists, source to target) from the flows.
pub fn round_paths(
    graph: &Graph,
    flows: &[f64],
    source: VertexId,
    target: VertexId,
    settings: &RoundingSettings,
) -> Vec<Vec<EdgeId>> {
    round_paths_with_costs(graph, flows, None, source, target, settings)
}

/// Like [`round_paths`], and when `vertex_costs` (a cost estimate per vertex, e.g. the
/// relaxation's cost of the vertex's flow-averaged point) is given, the path of least
/// estimated cost (Dijkstra over edges with flow) is tried first. It finds the straight
/// routes that fractional flows on symmetric graphs (grids) hide from random walks.
pub fn round_paths_with_costs(
    graph: &Graph,
    flows: &[f64],
    vertex_costs: Option<&[f64]>,
    source: VertexId,
    target: VertexId,
    settings: &RoundingSettings,
) -> Vec<Vec<EdgeId>> {
    let mut out_edges: Vec<Vec<EdgeId>> = vec![Vec::new(); graph.vertices.len()];
    for (e, edge) in graph.edges.iter().enumerate() {
        if flows[e] > settings.flow_tolerance {
            out_edges[edge.u].push(e);
        }
    }
    let mut paths: Vec<Vec<EdgeId>> = Vec::new();
    if settings.max_rounded_paths == 0 {
        return paths;
    }
    let mut first: Vec<Vec<EdgeId>> = Vec::new();
    if let Some(costs) = vertex_costs {
        let w = |e: EdgeId| costs[graph.edges[e].v].max(0.0);
        if let Some(p) = shortest_path(graph, &out_edges, source, target, w) {
            first.push(p);
        }
    }
    if settings.include_greedy {
        if let Some(p) = walk(graph, flows, &out_edges, source, target, None) {
            paths.push(p);
        }
    }
    let mut seen: std::collections::HashSet<Vec<EdgeId>> = paths.iter().cloned().collect();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    for _ in 0..settings.max_rounding_trials {
        if let Some(p) = walk(graph, flows, &out_edges, source, target, Some(&mut rng)) {
            if seen.insert(p.clone()) {
                paths.push(p);
            }
        }
    }
    let log_likelihood = |p: &Vec<EdgeId>| p.iter().map(|&e| flows[e].ln()).sum::<f64>();
    let mut scored: Vec<(f64, Vec<EdgeId>)> =
        paths.into_iter().filter(|p| !first.contains(p)).map(|p| (log_likelihood(&p), p)).collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    first.extend(scored.into_iter().map(|(_, p)| p));
    first.truncate(settings.max_rounded_paths);
    first
}

/// One depth-first walk; random choices when `rng` is given, else greedy by flow.
fn walk(
    graph: &Graph,
    flows: &[f64],
    out_edges: &[Vec<EdgeId>],
    source: VertexId,
    target: VertexId,
    mut rng: Option<&mut ChaCha8Rng>,
) -> Option<Vec<EdgeId>> {
    let n = graph.vertices.len();
    let mut visited = vec![false; n];
    let mut dead = vec![false; n];
    let mut stack: Vec<EdgeId> = Vec::new();
    let mut at = source;
    visited[source] = true;
    let mut cand: Vec<EdgeId> = Vec::new();
    while at != target {
        cand.clear();
        cand.extend(
            out_edges[at].iter().copied().filter(|&e| !visited[graph.edges[e].v] && !dead[graph.edges[e].v]),
        );
        if cand.is_empty() {
            dead[at] = true;
            let e = stack.pop()?;
            at = graph.edges[e].u;
            continue;
        }
        let pick = match rng.as_deref_mut() {
            Some(r) => {
                let total: f64 = cand.iter().map(|&e| flows[e]).sum();
                let mut x = r.random::<f64>() * total;
                let mut chosen = cand[cand.len() - 1];
                for &e in &cand {
                    x -= flows[e];
                    if x <= 0.0 {
                        chosen = e;
                        break;
                    }
                }
                chosen
            }
            None => {
                let mut best = cand[0];
                for &e in &cand[1..] {
                    if flows[e] > flows[best] {
                        best = e;
                    }
                }
                best
            }
        };
        stack.push(pick);
        at = graph.edges[pick].v;
        visited[at] = true;
    }
    Some(stack)
}
