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

/// Builds and solves the restriction of `graph` to the path `edges`.
pub fn solve_restriction(graph: &Graph, edges: &[EdgeId], settings: &ConicSettings) -> Restriction {
    let t0 = Instant::now();
    let vertices = path_vertices(graph, edges);
    let (prog, offsets) = build_restriction(graph, edges);
    let solution = prog.solve(settings);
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
