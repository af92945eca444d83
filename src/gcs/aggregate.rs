//! The vertex-aggregate relaxation: a weaker, much smaller relaxation for graphs whose
//! vertex sets have many rows. Each vertex has one perspective variable `y_v ∈ φ_v·X_v`
//! carrying its costs; edges keep copies only of the variables their own constraints and
//! costs touch (constrained by the set rows that involve only those), tied to `y_v` by
//! spatial conservation. It is a valid relaxation and exact on paths, but its bound is
//! looser than the edge-copy relaxation's (perspective of a sum ≤ sum of perspectives).

use super::emit::Emitter;
use super::graph::{Graph, VertexId};
use crate::conic::{ConicProgram, Var};

/// The program, the flow variables, and where each vertex's `y_v` lives.
pub(crate) struct Built {
    pub prog: ConicProgram,
    pub phi: Vec<Var>,
    /// First variable of `y_v` per vertex (dim of the vertex), `usize::MAX` if absent.
    pub y0: Vec<usize>,
}

/// Local index → slot in a reduced copy (`usize::MAX` when absent).
fn positions(dim: usize, vars: &[usize]) -> Vec<usize> {
    let mut pos = vec![usize::MAX; dim];
    for (slot, &i) in vars.iter().enumerate() {
        pos[i] = slot;
    }
    pos
}

/// Builds the aggregate relaxation over the `active` edges.
pub(crate) fn build(
    graph: &Graph,
    source: VertexId,
    target: VertexId,
    active: &[bool],
    copy_rows_max: usize,
) -> Built {
    let nv = graph.vertices.len();
    let ne = graph.edges.len();
    let (out, inc) = graph.incidence(active);
    let mut prog = ConicProgram::new();
    let mut phi = vec![usize::MAX; ne];
    for e in (0..ne).filter(|&e| active[e]) {
        phi[e] = prog.add_vars(1);
        prog.add_bounds(phi[e], 0.0, 1.0);
    }
    // Vertex flow: Σ_in φ (or Σ_out φ at the source); y_v ∈ φ_v X_v.
    let mut y0 = vec![usize::MAX; nv];
    let mut phi_v = vec![usize::MAX; nv];
    let mut terms = Vec::new();
    for v in 0..nv {
        if inc[v].is_empty() && out[v].is_empty() {
            continue;
        }
        let dim = graph.vertices[v].dim;
        y0[v] = prog.add_vars(dim);
        let f = prog.add_vars(1);
        phi_v[v] = f;
        terms.clear();
        terms.push((f, -1.0));
        let side = if inc[v].is_empty() { &out[v] } else { &inc[v] };
        terms.extend(side.iter().map(|&e| (phi[e], 1.0)));
        prog.add_eq(&terms, 0.0);
        if v == source || v == target {
            prog.add_eq(&[(f, 1.0)], -1.0);
        } else {
            terms.clear();
            terms.extend(out[v].iter().map(|&e| (phi[e], 1.0)));
            terms.extend(inc[v].iter().map(|&e| (phi[e], -1.0)));
            prog.add_eq(&terms, 0.0);
            prog.add_le(&[(f, 1.0)], 1.0);
        }
    }
    // Edge copies of the touched variables only.
    let tails: Vec<Vec<usize>> = (0..nv).map(|v| graph.tail_support(v, &out[v])).collect();
    let heads: Vec<Vec<usize>> = (0..nv).map(|v| graph.head_support(v, &inc[v])).collect();
    let tpos: Vec<Vec<usize>> = (0..nv).map(|v| positions(graph.vertices[v].dim, &tails[v])).collect();
    let hpos: Vec<Vec<usize>> = (0..nv).map(|v| positions(graph.vertices[v].dim, &heads[v])).collect();
    let mut t0 = vec![usize::MAX; ne];
    let mut h0 = vec![usize::MAX; ne];
    for e in (0..ne).filter(|&e| active[e]) {
        let edge = &graph.edges[e];
        t0[e] = prog.add_vars(tails[edge.u].len());
        h0[e] = prog.add_vars(heads[edge.v].len());
    }
    // Spatial conservation: the copies on each side sum to y_v on their variables.
    for v in (0..nv).filter(|&v| y0[v] != usize::MAX) {
        for (edges, vars, start) in [(&out[v], &tails[v], &t0), (&inc[v], &heads[v], &h0)] {
            if edges.is_empty() {
                continue;
            }
            for (slot, &i) in vars.iter().enumerate() {
                terms.clear();
                terms.push((y0[v] + i, -1.0));
                terms.extend(edges.iter().map(|&e| (start[e] + slot, 1.0)));
                prog.add_eq(&terms, 0.0);
            }
        }
    }
    let mut em = Emitter::new(&mut prog);
    for v in (0..nv).filter(|&v| y0[v] != usize::MAX) {
        let base = y0[v];
        let map = |i: usize| base + i;
        for c in graph.vertices[v].relaxation_constraints() {
            em.constraint(c, &map, Some(phi_v[v]));
        }
        for c in &graph.vertices[v].costs {
            em.cost(c, &map, Some(phi_v[v]));
        }
    }
    for e in (0..ne).filter(|&e| active[e]) {
        let edge = &graph.edges[e];
        let (u, v, p) = (edge.u, edge.v, Some(phi[e]));
        let du = graph.vertices[u].dim;
        let (tp, hp) = (&tpos[u], &hpos[v]);
        for (vertex, pos, start) in [(u, tp, t0[e]), (v, hp, h0[e])] {
            let map = |i: usize| start + pos[i];
            for c in graph.vertices[vertex].relaxation_constraints() {
                let small = c.rows.len() <= copy_rows_max;
                if small && c.rows.iter().all(|r| r.terms.iter().all(|&(i, _)| pos[i] != usize::MAX)) {
                    em.constraint(c, &map, p);
                }
            }
        }
        let emap = |i: usize| if i < du { t0[e] + tp[i] } else { h0[e] + hp[i - du] };
        for c in &edge.constraints {
            em.constraint(c, &emap, p);
        }
        for c in &edge.costs {
            em.cost(c, &emap, p);
        }
    }
    Built { prog, phi, y0 }
}
