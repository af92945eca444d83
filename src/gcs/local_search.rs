//! Local improvement of a rounded path: insert, remove or substitute one vertex, re-solve the
//! restriction of each neighbouring path (in parallel), keep the best, repeat.

use super::graph::{EdgeId, Graph, VertexId};
use super::restriction::{cannot_beat, path_vertices, solve_restriction, Restriction};
use crate::conic::ConicSettings;
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};

/// Paths one move away from `vertices` (source and target stay), as edge lists.
fn neighbours(
    graph: &Graph,
    by_pair: &HashMap<(VertexId, VertexId), EdgeId>,
    vertices: &[VertexId],
) -> Vec<Vec<EdgeId>> {
    let on_path: HashSet<VertexId> = vertices.iter().copied().collect();
    let n = graph.vertices.len();
    let mut out: Vec<Vec<VertexId>> = Vec::new();
    let last = vertices.len() - 1;
    for k in 0..last {
        // Insert w between vertices[k] and vertices[k + 1].
        for w in (0..n).filter(|w| !on_path.contains(w)) {
            if by_pair.contains_key(&(vertices[k], w)) && by_pair.contains_key(&(w, vertices[k + 1])) {
                let mut p = vertices.to_vec();
                p.insert(k + 1, w);
                out.push(p);
            }
        }
        if k == 0 {
            continue;
        }
        // Remove vertices[k], or replace it by w.
        if by_pair.contains_key(&(vertices[k - 1], vertices[k + 1])) {
            let mut p = vertices.to_vec();
            p.remove(k);
            out.push(p);
        }
        for w in (0..n).filter(|w| !on_path.contains(w)) {
            if by_pair.contains_key(&(vertices[k - 1], w)) && by_pair.contains_key(&(w, vertices[k + 1])) {
                let mut p = vertices.to_vec();
                p[k] = w;
                out.push(p);
            }
        }
    }
    out.into_iter()
        .filter_map(|p| p.windows(2).map(|w| by_pair.get(&(w[0], w[1])).copied()).collect::<Option<Vec<_>>>())
        .collect()
}

/// A lower bound on a path's restriction cost (`None`: no bound known).
pub type LowerBound<'a> = &'a (dyn Fn(&[EdgeId]) -> Option<f64> + Sync);

/// Improves `start` by at most `rounds` rounds of best-improvement local search over the
/// `active` edges; returns the best restriction found, the number of paths evaluated and how
/// many of them were skipped because `lower_bound` put them above the best cost (see
/// [`cannot_beat`]: they could not improve it, so the result is the same without them).
pub fn improve_path(
    graph: &Graph,
    active: &[bool],
    start: Restriction,
    rounds: usize,
    settings: &ConicSettings,
    lower_bound: Option<LowerBound>,
) -> (Restriction, usize, usize) {
    let by_pair: HashMap<(VertexId, VertexId), EdgeId> =
        graph.edges.iter().enumerate().filter(|(e, _)| active[*e]).map(|(e, x)| ((x.u, x.v), e)).collect();
    let mut best = start;
    let mut seen: HashSet<Vec<EdgeId>> = HashSet::from([best.edges.clone()]);
    let (mut evaluated, skipped) = (0, std::sync::atomic::AtomicUsize::new(0));
    for _ in 0..rounds {
        let cands: Vec<Vec<EdgeId>> = neighbours(graph, &by_pair, &path_vertices(graph, &best.edges))
            .into_iter()
            .filter(|p| seen.insert(p.clone()))
            .collect();
        evaluated += cands.len();
        let round_best = cands
            .par_iter()
            .filter(|p| {
                let hopeless = lower_bound.and_then(|lb| lb(p)).is_some_and(|b| cannot_beat(b, best.cost));
                if hopeless {
                    skipped.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
                !hopeless
            })
            .map(|p| solve_restriction(graph, p, settings))
            .filter(|r| r.solution.is_solved())
            .min_by(|a, b| a.cost.total_cmp(&b.cost));
        match round_best {
            Some(r) if r.cost < best.cost - 1e-9 * best.cost.abs().max(1.0) => best = r,
            _ => break,
        }
    }
    (best, evaluated, skipped.into_inner())
}
