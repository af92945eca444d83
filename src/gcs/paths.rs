//! Least-weight paths over a subset of a graph's edges: Dijkstra for one path, Yen's
//! algorithm for the `k` least-weight loopless paths.

use super::graph::{EdgeId, Graph, VertexId};
use std::collections::HashSet;

/// Least-weight source–target path over the edges in `out_edges` (Dijkstra, weights ≥ 0;
/// an edge of infinite weight is never taken).
pub fn shortest_path(
    graph: &Graph,
    out_edges: &[Vec<EdgeId>],
    source: VertexId,
    target: VertexId,
    w: impl Fn(EdgeId) -> f64,
) -> Option<Vec<EdgeId>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = graph.vertices.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut via: Vec<Option<EdgeId>> = vec![None; n];
    let mut heap = BinaryHeap::new();
    dist[source] = 0.0;
    heap.push(Reverse((OrdF64(0.0), source)));
    while let Some(Reverse((OrdF64(d), x))) = heap.pop() {
        if d > dist[x] || x == target {
            continue;
        }
        for &e in &out_edges[x] {
            let y = graph.edges[e].v;
            let nd = d + w(e);
            if nd < dist[y] {
                dist[y] = nd;
                via[y] = Some(e);
                heap.push(Reverse((OrdF64(nd), y)));
            }
        }
    }
    let mut path = Vec::new();
    let mut at = target;
    while at != source {
        let e = via[at]?;
        path.push(e);
        at = graph.edges[e].u;
        if path.len() > n {
            return None;
        }
    }
    path.reverse();
    Some(path)
}

/// Total order on finite f64 for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// The `k` least-weight loopless source–target paths over the edges in `out_edges`, least
/// first (Yen 1971; weights ≥ 0, an edge of infinite weight is never taken). Fewer when the
/// graph has fewer such paths.
pub fn k_shortest_paths(
    graph: &Graph,
    out_edges: &[Vec<EdgeId>],
    source: VertexId,
    target: VertexId,
    k: usize,
    w: impl Fn(EdgeId) -> f64,
) -> Vec<Vec<EdgeId>> {
    let weight = |p: &[EdgeId]| p.iter().map(|&e| w(e)).sum::<f64>();
    let mut found: Vec<Vec<EdgeId>> = Vec::new();
    match shortest_path(graph, out_edges, source, target, &w) {
        Some(p) if k > 0 => found.push(p),
        _ => return found,
    }
    let mut pending: Vec<(f64, Vec<EdgeId>)> = Vec::new();
    let mut seen: HashSet<Vec<EdgeId>> = found.iter().cloned().collect();
    while found.len() < k {
        let last = found[found.len() - 1].clone();
        let mut root_vertices = vec![source];
        for i in 0..last.len() {
            let spur = graph.edges[last[i]].u;
            let root = &last[..i];
            // Edges leaving the spur vertex along a found path with this root are banned,
            // and so are the root's vertices (the path stays loopless).
            let banned: HashSet<EdgeId> =
                found.iter().filter(|p| p.len() > i && &p[..i] == root).map(|p| p[i]).collect();
            let on_root: HashSet<VertexId> = root_vertices[..i].iter().copied().collect();
            let spur_w = |e: EdgeId| {
                if banned.contains(&e) || on_root.contains(&graph.edges[e].v) {
                    f64::INFINITY
                } else {
                    w(e)
                }
            };
            if let Some(tail) = shortest_path(graph, out_edges, spur, target, spur_w) {
                let mut p = root.to_vec();
                p.extend(tail);
                if seen.insert(p.clone()) {
                    pending.push((weight(&p), p));
                }
            }
            root_vertices.push(graph.edges[last[i]].v);
        }
        let Some(best) = (0..pending.len()).min_by(|&a, &b| pending[a].0.total_cmp(&pending[b].0)) else {
            break;
        };
        found.push(pending.swap_remove(best).1);
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::Vertex;

    /// A graph of `n` empty vertices and the given edges, with their out-edge lists.
    fn graph(n: usize, edges: &[(usize, usize)]) -> (Graph, Vec<Vec<EdgeId>>) {
        let mut g = Graph::new();
        for _ in 0..n {
            g.add_vertex(Vertex::default());
        }
        let mut out = vec![Vec::new(); n];
        for &(u, v) in edges {
            out[u].push(g.add_edge(u, v, Vec::new(), Vec::new()));
        }
        (g, out)
    }

    #[test]
    fn yen_lists_every_loopless_path_in_order_of_weight() {
        // 0 → 1 → 3, 0 → 2 → 3, 0 → 1 → 2 → 3 and a back edge 2 → 1 that would make loops.
        let edges = [(0, 1), (0, 2), (1, 3), (2, 3), (1, 2), (2, 1)];
        let weights = [1.0, 2.5, 1.0, 1.0, 0.2, 0.1];
        let (g, out) = graph(4, &edges);
        let paths = k_shortest_paths(&g, &out, 0, 3, 10, |e| weights[e]);
        let as_vertices: Vec<Vec<usize>> = paths
            .iter()
            .map(|p| std::iter::once(0).chain(p.iter().map(|&e| g.edges[e].v)).collect())
            .collect();
        // Weights: 0-1-3 2.0, 0-1-2-3 2.2, 0-2-3 3.5, 0-2-1-3 3.6.
        assert_eq!(as_vertices, vec![vec![0, 1, 3], vec![0, 1, 2, 3], vec![0, 2, 3], vec![0, 2, 1, 3]]);
        assert_eq!(k_shortest_paths(&g, &out, 0, 3, 2, |e| weights[e]).len(), 2);
        assert!(k_shortest_paths(&g, &out, 3, 0, 3, |e| weights[e]).is_empty(), "no path back");
    }
}
