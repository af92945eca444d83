//! A path guessed before the relaxation is solved: the shortest source–target path through
//! the regions' Chebyshev centers. Its restriction is solved on a spare core while the
//! relaxation runs; when the rounding then draws the same path, that restriction is reused
//! instead of solved again (on `2d_gcs` this saves one of three rounds of two restrictions).

use super::transcribe::{Transcription, VertexKind};
use super::Problem;
use crate::gcs::{shortest_path, EdgeId};
use nalgebra::DVector;
use std::collections::HashMap;

/// The least-length path over the `active` edges, where a vertex sits at its region's
/// Chebyshev center and dummies add no length; `None` without centers or without a path.
pub fn guess_path(problem: &Problem, tr: &Transcription, active: &[bool]) -> Option<Vec<EdgeId>> {
    let g = &tr.graph;
    let mut centers: HashMap<(usize, usize), Option<DVector<f64>>> = HashMap::new();
    let mut at: Vec<Option<DVector<f64>>> = Vec::with_capacity(g.vertices.len());
    for kind in &tr.kinds {
        at.push(match *kind {
            VertexKind::Region { subgraph, region } => centers
                .entry((subgraph, region))
                .or_insert_with(|| {
                    let set = &problem.subgraphs.get(subgraph)?.regions.get(region)?;
                    set.chebyshev_center().ok().flatten().map(|(c, _)| c)
                })
                .clone(),
            VertexKind::Dummy => None,
        });
    }
    let mut out: Vec<Vec<EdgeId>> = vec![Vec::new(); g.vertices.len()];
    for (e, edge) in g.edges.iter().enumerate() {
        if active.get(e).copied().unwrap_or(false) {
            out[edge.u].push(e);
        }
    }
    // Edges at a region without a center are never taken (infinite weight).
    let weight = |e: EdgeId| {
        let edge = &g.edges[e];
        match (&at[edge.u], &at[edge.v], &tr.kinds[edge.u], &tr.kinds[edge.v]) {
            (Some(a), Some(b), _, _) => (a - b).norm(),
            (_, _, VertexKind::Dummy, _) | (_, _, _, VertexKind::Dummy) => 0.0,
            _ => f64::INFINITY,
        }
    };
    shortest_path(g, &out, tr.source, tr.target, weight)
}
