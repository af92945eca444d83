//! The convex relaxation of the shortest-path problem in a graph of convex sets
//! (Marcucci et al., SIAM J. Optim. 2024): flows `φ_e ∈ [0, 1]`, per-edge copies of the
//! endpoint variables in the perspective of their sets, flow and spatial conservation.
//!
//! Leaner than the textbook program in one respect: a vertex with in-edges keeps full
//! copies on its in-edges only; the copies on its out-edges hold just the variables that
//! the out-edges' constraints and costs touch (for trajectories: the last control points),
//! constrained by the set rows that involve only those variables. Costs sit on the full
//! copies. The result is still a valid relaxation (every path satisfies it) and is exact on
//! paths.

use super::emit::Emitter;
use super::graph::{EdgeId, Graph, VertexId};
use crate::conic::{ConicProgram, ConicSettings, ConicSolution, ConicStatus, Var};
use std::time::Instant;

/// Which convex relaxation to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Formulation {
    /// Per-edge copies of the endpoint variables in the perspective of their sets (tight).
    EdgeCopies,
    /// One perspective variable per vertex; edges copy only what they touch (small, looser).
    VertexAggregate,
}

/// Settings of the relaxation.
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxationSettings {
    /// The formulation (default [`Formulation::VertexAggregate`], a much smaller program that
    /// usually rounds to the same paths as [`Formulation::EdgeCopies`]).
    pub formulation: Formulation,
    /// Reduce out-edge copies to the variables the out-edges use (default true).
    pub lean_tail_copies: bool,
    /// Add the two-cycle cuts `φ_uv + φ_vu ≤ Σ_in(v) φ` (default false).
    pub two_cycle_cuts: bool,
    /// Aggregate formulation: a vertex-set constraint block is repeated on the edge copies
    /// only if it has at most this many rows (default 32: the end points of a segment in a
    /// large polytope are then constrained through the vertex's aggregate only, which keeps
    /// the relaxation small at the price of a looser bound).
    pub copy_rows_max: usize,
    /// Solver settings (default tolerances 1e-5, since the rounding needs no more accurate
    /// flows; no iterative refinement, which costs time without changing the flows).
    pub conic: ConicSettings,
}

impl Default for RelaxationSettings {
    fn default() -> Self {
        Self {
            formulation: Formulation::VertexAggregate,
            lean_tail_copies: true,
            two_cycle_cuts: false,
            copy_rows_max: 32,
            conic: ConicSettings {
                tol_gap_abs: 1e-5,
                tol_gap_rel: 1e-5,
                tol_feas: 1e-5,
                refinement_max_iter: 0,
                ..ConicSettings::default()
            },
        }
    }
}

/// Result of the relaxation.
#[derive(Debug, Clone)]
pub struct Relaxation {
    /// Solver status.
    pub status: ConicStatus,
    /// Optimal value: a lower bound on every path's cost (when solved).
    pub cost: f64,
    /// Flow of every edge of the graph (0 for inactive edges).
    pub flows: Vec<f64>,
    /// Flow-weighted vertex values `y_v = Σ_in z_e^v` (or `Σ_out` at the source), by vertex;
    /// divide by the vertex flow for an average point.
    pub vertex_sums: Vec<Vec<f64>>,
    /// Flow through every vertex.
    pub vertex_flows: Vec<f64>,
    /// Program size: variables, rows, second-order cones.
    pub size: (usize, usize, usize),
    /// Time to build the program, in seconds.
    pub build_time_s: f64,
    /// The solver's report.
    pub solution: ConicSolution,
}

/// Builds and solves the relaxation over the `active` edges.
pub fn solve_relaxation(
    graph: &Graph,
    source: VertexId,
    target: VertexId,
    active: &[bool],
    settings: &RelaxationSettings,
) -> Relaxation {
    if settings.formulation == Formulation::VertexAggregate {
        return solve_aggregate(graph, source, target, active, settings);
    }
    let t0 = Instant::now();
    let nv = graph.vertices.len();
    let (out, inc) = graph.incidence(active);
    let mut prog = ConicProgram::new();

    // Which vertices keep full copies on their in-edges (true) or on their out-edges.
    let full_on_in: Vec<bool> = (0..nv).map(|v| !inc[v].is_empty()).collect();
    // Local variables of the tail copies, per vertex; `tail_pos[v][i]` = slot of local i.
    let mut tail_vars: Vec<Vec<usize>> = vec![Vec::new(); nv];
    let mut tail_pos: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for v in 0..nv {
        let dim = graph.vertices[v].dim;
        tail_vars[v] = if full_on_in[v] && settings.lean_tail_copies {
            graph.tail_support(v, &out[v])
        } else {
            (0..dim).collect()
        };
        let mut pos = vec![usize::MAX; dim];
        for (slot, &i) in tail_vars[v].iter().enumerate() {
            pos[i] = slot;
        }
        tail_pos[v] = pos;
    }

    // Variables: per edge φ, tail copy, head copy (full).
    let ne = graph.edges.len();
    let mut phi = vec![usize::MAX; ne];
    let mut tail0 = vec![usize::MAX; ne];
    let mut head0 = vec![usize::MAX; ne];
    for e in (0..ne).filter(|&e| active[e]) {
        let edge = &graph.edges[e];
        phi[e] = prog.add_vars(1);
        tail0[e] = prog.add_vars(tail_vars[edge.u].len());
        head0[e] = prog.add_vars(graph.vertices[edge.v].dim);
        prog.add_bounds(phi[e], 0.0, 1.0);
    }

    // Flow conservation.
    let mut terms = Vec::new();
    for v in 0..nv {
        terms.clear();
        terms.extend(out[v].iter().map(|&e| (phi[e], 1.0)));
        terms.extend(inc[v].iter().map(|&e| (phi[e], -1.0)));
        if v == source {
            prog.add_eq(&terms, -1.0);
        } else if v == target {
            prog.add_eq(&terms, 1.0);
        } else if !terms.is_empty() {
            prog.add_eq(&terms, 0.0);
            let ins: Vec<_> = inc[v].iter().map(|&e| (phi[e], 1.0)).collect();
            if !ins.is_empty() {
                prog.add_le(&ins, 1.0);
            }
        }
    }

    // Spatial conservation over the tail-copy variables of every vertex with both sides.
    for v in 0..nv {
        if v == source || v == target || inc[v].is_empty() || out[v].is_empty() {
            continue;
        }
        for (slot, &i) in tail_vars[v].iter().enumerate() {
            terms.clear();
            terms.extend(inc[v].iter().map(|&e| (head0[e] + i, 1.0)));
            terms.extend(out[v].iter().map(|&e| (tail0[e] + slot, -1.0)));
            prog.add_eq(&terms, 0.0);
        }
    }

    let mut em = Emitter::new(&mut prog);
    for e in (0..ne).filter(|&e| active[e]) {
        let edge = &graph.edges[e];
        let (u, v) = (edge.u, edge.v);
        let (du, p) = (graph.vertices[u].dim, Some(phi[e]));
        // Head copy: the full set of v, and v's costs when v keeps full copies on in-edges.
        let hmap = |i: usize| head0[e] + i;
        let vert_v = &graph.vertices[v];
        for c in vert_v.relaxation_constraints() {
            em.constraint(c, &hmap, p);
        }
        if full_on_in[v] {
            for c in &vert_v.costs {
                em.cost(c, &hmap, p);
            }
        }
        // Tail copy: the rows of u's set that involve only tail variables.
        let tp = &tail_pos[u];
        let tmap = |i: usize| tail0[e] + tp[i];
        let vert_u = &graph.vertices[u];
        for c in vert_u.relaxation_constraints() {
            if c.rows.iter().all(|r| r.terms.iter().all(|&(i, _)| tp[i] != usize::MAX)) {
                em.constraint(c, &tmap, p);
            }
        }
        if !full_on_in[u] {
            for c in &vert_u.costs {
                em.cost(c, &tmap, p);
            }
        }
        // Edge constraints and costs over (tail, head).
        let emap = |i: usize| {
            if i < du {
                tail0[e] + tp[i]
            } else {
                head0[e] + (i - du)
            }
        };
        for c in &edge.constraints {
            em.constraint(c, &emap, p);
        }
        for c in &edge.costs {
            em.cost(c, &emap, p);
        }
    }

    if settings.two_cycle_cuts {
        add_two_cycle_cuts(graph, active, &inc, &phi, &mut prog);
    }

    let build_time_s = t0.elapsed().as_secs_f64();
    solve_and_read(graph, active, &prog, &phi, build_time_s, settings, |x, sums, vertex_flows, flows| {
        for e in (0..ne).filter(|&e| active[e]) {
            let edge = &graph.edges[e];
            for (i, s) in sums[edge.v].iter_mut().enumerate() {
                *s += x[head0[e] + i];
            }
            if !full_on_in[edge.u] {
                vertex_flows[edge.u] += flows[e];
                for (slot, s) in sums[edge.u].iter_mut().enumerate() {
                    *s += x[tail0[e] + slot];
                }
            }
        }
    })
}

/// Solves a built relaxation and reads its flows (and the flow into every head vertex);
/// `read(x, vertex_sums, vertex_flows, flows)` adds what depends on the formulation.
fn solve_and_read(
    graph: &Graph,
    active: &[bool],
    prog: &ConicProgram,
    phi: &[Var],
    build_time_s: f64,
    settings: &RelaxationSettings,
    read: impl FnOnce(&[f64], &mut [Vec<f64>], &mut [f64], &[f64]),
) -> Relaxation {
    let size = (prog.num_vars(), prog.num_rows(), prog.num_socs());
    let solution = prog.solve(&settings.conic);
    let mut flows = vec![0.0; graph.edges.len()];
    let mut vertex_sums: Vec<Vec<f64>> = graph.vertices.iter().map(|v| vec![0.0; v.dim]).collect();
    let mut vertex_flows = vec![0.0; graph.vertices.len()];
    if solution.is_solved() {
        for e in (0..graph.edges.len()).filter(|&e| active[e]) {
            flows[e] = solution.x[phi[e]].clamp(0.0, 1.0);
            vertex_flows[graph.edges[e].v] += flows[e];
        }
        read(&solution.x, &mut vertex_sums, &mut vertex_flows, &flows);
    }
    Relaxation {
        status: solution.status,
        cost: solution.objective,
        flows,
        vertex_sums,
        vertex_flows,
        size,
        build_time_s,
        solution,
    }
}

/// `φ_uv + φ_vu ≤ Σ_in(v) φ` for every pair of opposite edges (flow part of the cut).
fn add_two_cycle_cuts(
    graph: &Graph,
    active: &[bool],
    inc: &[Vec<EdgeId>],
    phi: &[Var],
    prog: &mut ConicProgram,
) {
    use std::collections::HashMap;
    let mut by_pair: HashMap<(usize, usize), EdgeId> = HashMap::new();
    for (e, edge) in graph.edges.iter().enumerate() {
        if active[e] {
            by_pair.insert((edge.u, edge.v), e);
        }
    }
    for (e, edge) in graph.edges.iter().enumerate() {
        if !active[e] || edge.u > edge.v {
            continue;
        }
        if let Some(&r) = by_pair.get(&(edge.v, edge.u)) {
            for w in [edge.u, edge.v] {
                let mut terms: Vec<_> = vec![(phi[e], 1.0), (phi[r], 1.0)];
                terms.extend(inc[w].iter().map(|&x| (phi[x], -1.0)));
                prog.add_le(&terms, 0.0);
            }
        }
    }
}

fn solve_aggregate(
    graph: &Graph,
    source: VertexId,
    target: VertexId,
    active: &[bool],
    settings: &RelaxationSettings,
) -> Relaxation {
    let t0 = Instant::now();
    let built = super::aggregate::build(graph, source, target, active, settings.copy_rows_max);
    let build_time_s = t0.elapsed().as_secs_f64();
    let y0 = &built.y0;
    solve_and_read(
        graph,
        active,
        &built.prog,
        &built.phi,
        build_time_s,
        settings,
        |x, sums, vertex_flows, _| {
            vertex_flows[source] = 1.0;
            for (v, sum) in sums.iter_mut().enumerate().filter(|(v, _)| y0[*v] != usize::MAX) {
                let d = sum.len();
                sum.copy_from_slice(&x[y0[v]..y0[v] + d]);
            }
        },
    )
}
