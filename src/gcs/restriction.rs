//! The convex restriction: the program on one fixed path, where every flow is 1 and the
//! vertex variables are used directly.

use super::emit::Emitter;
use super::graph::{EdgeId, Graph, VertexId};
use crate::conic::{ConicProgram, ConicSettings, ConicSolution, ConicStatus};
use std::time::Instant;

/// Result of a restriction solve.
#[derive(Debug, Clone)]
pub struct Restriction {
    /// The path's edges.
    pub edges: Vec<EdgeId>,
    /// The path's vertices, source first.
    pub vertices: Vec<VertexId>,
    /// Solver status.
    pub status: ConicStatus,
    /// Optimal cost on this path (when solved).
    pub cost: f64,
    /// Values of every vertex on the path, in path order.
    pub values: Vec<Vec<f64>>,
    /// Wall time of build and solve, in seconds.
    pub time_s: f64,
    /// The solver's report.
    pub solution: ConicSolution,
}

/// Vertices visited by a path given as edges (source first).
pub fn path_vertices(graph: &Graph, edges: &[EdgeId]) -> Vec<VertexId> {
    let mut vs = Vec::with_capacity(edges.len() + 1);
    if let Some(&e0) = edges.first() {
        vs.push(graph.edges[e0].u);
    }
    vs.extend(edges.iter().map(|&e| graph.edges[e].v));
    vs
}

/// The restriction's conic program and the first variable of every path vertex.
pub fn build_restriction(graph: &Graph, edges: &[EdgeId]) -> (ConicProgram, Vec<usize>) {
    build_restriction_lazy(graph, edges, None)
}

/// Like [`build_restriction`]; with `lazy = Some(included)`, the vertices' `restriction_only`
/// constraints enter only where `included[k][c]` (path position k, constraint c) is true.
fn build_restriction_lazy(
    graph: &Graph,
    edges: &[EdgeId],
    lazy: Option<&[Vec<bool>]>,
) -> (ConicProgram, Vec<usize>) {
    let vertices = path_vertices(graph, edges);
    let mut prog = ConicProgram::new();
    let offsets: Vec<usize> = vertices.iter().map(|&v| prog.add_vars(graph.vertices[v].dim)).collect();
    let mut em = Emitter::new(&mut prog);
    for (k, &v) in vertices.iter().enumerate() {
        let off = offsets[k];
        let map = |i: usize| off + i;
        for c in &graph.vertices[v].constraints {
            em.constraint(c, &map, None);
        }
        for (ci, c) in graph.vertices[v].restriction_only.iter().enumerate() {
            if lazy.is_none_or(|inc| inc[k][ci]) {
                em.constraint(c, &map, None);
            }
        }
        for c in &graph.vertices[v].costs {
            em.cost(c, &map, None);
        }
    }
    for (k, &e) in edges.iter().enumerate() {
        let (ou, ov) = (offsets[k], offsets[k + 1]);
        let du = graph.vertices[graph.edges[e].u].dim;
        let map = |i: usize| if i < du { ou + i } else { ov + (i - du) };
        for c in &graph.edges[e].constraints {
            em.constraint(c, &map, None);
        }
        for c in &graph.edges[e].costs {
            em.cost(c, &map, None);
        }
    }
    (prog, offsets)
}

/// Violation above which a lazily left-out constraint is added and the program re-solved.
pub const LAZY_TOL: f64 = 1e-9;

/// Builds and solves the restriction of `graph` to the path `edges`. The vertices'
/// `restriction_only` constraints are added lazily: solve without them, add those the
/// solution violates, repeat (at most 8 rounds, then all of them). The result satisfies every
/// constraint, as the full program's does; it is usually found by one or two smaller solves.
pub fn solve_restriction(graph: &Graph, edges: &[EdgeId], settings: &ConicSettings) -> Restriction {
    let t0 = Instant::now();
    let vertices = path_vertices(graph, edges);
    let mut included: Vec<Vec<bool>> =
        vertices.iter().map(|&v| vec![false; graph.vertices[v].restriction_only.len()]).collect();
    let lazy_rounds = if included.iter().all(|c| c.is_empty()) { 0 } else { 8 };
    let mut round = 0;
    let (solution, offsets) = loop {
        let all = round >= lazy_rounds;
        let (prog, offsets) = build_restriction_lazy(graph, edges, (!all).then_some(&included[..]));
        let solution = prog.solve(settings);
        // A subset of the constraints that is infeasible proves the whole program infeasible;
        // an unbounded subset proves nothing, so then every constraint goes in.
        if !all && solution.status == crate::conic::ConicStatus::Unbounded {
            round = lazy_rounds;
            continue;
        }
        if all || !solution.is_solved() {
            break (solution, offsets);
        }
        let mut added = false;
        for (k, &v) in vertices.iter().enumerate() {
            let x = &solution.x[offsets[k]..offsets[k] + graph.vertices[v].dim];
            for (ci, c) in graph.vertices[v].restriction_only.iter().enumerate() {
                if !included[k][ci] && c.violation(x) > LAZY_TOL {
                    included[k][ci] = true;
                    added = true;
                }
            }
        }
        if !added {
            break (solution, offsets);
        }
        round += 1;
    };
    let values = vertices
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let d = graph.vertices[v].dim;
            if solution.x.len() >= offsets[k] + d {
                solution.x[offsets[k]..offsets[k] + d].to_vec()
            } else {
                vec![f64::NAN; d]
            }
        })
        .collect();
    Restriction {
        edges: edges.to_vec(),
        vertices,
        status: solution.status,
        cost: solution.objective,
        values,
        time_s: t0.elapsed().as_secs_f64(),
        solution,
    }
}

/// Whether a path whose restriction costs at least `bound` cannot beat a path of cost `cost`,
/// with a margin of 1e-6 relative for the solvers' tolerances (1e-7).
pub fn cannot_beat(bound: f64, cost: f64) -> bool {
    bound > cost + 1e-6 * cost.abs().max(1.0)
}

/// Cost of given vertex values on a path, evaluated directly from the graph's costs
/// (independent of the solver's objective).
pub fn path_cost(graph: &Graph, edges: &[EdgeId], values: &[Vec<f64>]) -> f64 {
    let vertices = path_vertices(graph, edges);
    let mut total = 0.0;
    for (k, &v) in vertices.iter().enumerate() {
        total += graph.vertices[v].costs.iter().map(|c| c.eval(&values[k])).sum::<f64>();
    }
    for (k, &e) in edges.iter().enumerate() {
        let mut x = values[k].clone();
        x.extend_from_slice(&values[k + 1]);
        total += graph.edges[e].costs.iter().map(|c| c.eval(&x)).sum::<f64>();
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::{AffineExpr, Constraint, Cost, Vertex};

    fn le(var: usize, bound: f64) -> Constraint {
        Constraint::ge0(AffineExpr::new(vec![(var, -1.0)], bound))
    }

    #[test]
    fn lazily_added_constraints_hold_in_the_result() {
        // Two scalar vertices; maximize x0 + x1 with x ≤ 5 always and x ≤ 1 (x ≤ 2) only on paths.
        let mut g = Graph::new();
        let cost = vec![Cost::Linear(AffineExpr::new(vec![(0, -1.0)], 0.0))];
        let a = g.add_vertex(Vertex {
            dim: 1,
            constraints: vec![le(0, 5.0)],
            costs: cost.clone(),
            restriction_only: vec![le(0, 1.0)],
            ..Vertex::default()
        });
        let b = g.add_vertex(Vertex {
            dim: 1,
            constraints: vec![le(0, 5.0)],
            costs: cost,
            restriction_only: vec![le(0, 2.0)],
            ..Vertex::default()
        });
        let e = g.add_edge(a, b, Vec::new(), Vec::new());
        let r = solve_restriction(&g, &[e], &ConicSettings::default());
        assert!(r.solution.is_solved());
        assert!((r.values[0][0] - 1.0).abs() < 1e-6 && (r.values[1][0] - 2.0).abs() < 1e-6, "{:?}", r.values);
        assert!((r.cost + 3.0).abs() < 1e-6);
    }

    #[test]
    fn an_unbounded_subset_falls_back_to_every_constraint() {
        let mut g = Graph::new();
        let v = g.add_vertex(Vertex {
            dim: 1,
            constraints: Vec::new(),
            costs: vec![Cost::Linear(AffineExpr::new(vec![(0, -1.0)], 0.0))],
            restriction_only: vec![le(0, 3.0)],
            ..Vertex::default()
        });
        let w = g.add_vertex(Vertex { dim: 0, ..Vertex::default() });
        let e = g.add_edge(v, w, Vec::new(), Vec::new());
        let r = solve_restriction(&g, &[e], &ConicSettings::default());
        assert!(r.solution.is_solved(), "{}", r.solution.detail);
        assert!((r.values[0][0] - 3.0).abs() < 1e-6);
    }
}
