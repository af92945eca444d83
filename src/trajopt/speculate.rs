//! A path guessed before the relaxation is solved: the shortest source–target path through
//! the regions' Chebyshev centers. Its restriction is solved on a spare core while the
//! relaxation runs, and for nonlinear problems then its refinement; when the rounding draws
//! the same path, both are reused instead of done again.

use super::candidates::{refine_alone, Started};
use super::refine::{RefineSettings, Refined};
use super::transcribe::{Transcription, VertexKind};
use super::Problem;
use crate::conic::ConicSettings;
use crate::gcs::{k_shortest_paths, solve_restriction, EdgeId, Restriction};
use nalgebra::DVector;
use std::collections::HashMap;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::thread::{Scope, ScopedJoinHandle};

/// The guessed path's restriction and refinement, under way on a thread of their own.
pub struct Speculation<'s> {
    restriction: mpsc::Receiver<Restriction>,
    refined: ScopedJoinHandle<'s, Option<Refined>>,
    cancel: &'s AtomicBool,
}

impl<'s> Speculation<'s> {
    /// Starts guessing the path (see [`guess_path`]) and solving its restriction with
    /// `restriction`, then, with `refine`, refining it as [`refine_alone`] does. Setting
    /// `cancel` stops the refinement early.
    pub fn start<'e: 's>(
        scope: &'s Scope<'s, 'e>,
        problem: &'e Problem,
        tr: &'e Transcription,
        active: &'e [bool],
        restriction: ConicSettings,
        refine: Option<RefineSettings>,
        cancel: &'s AtomicBool,
    ) -> Self {
        let (tx, rx) = mpsc::channel();
        let refined = scope.spawn(move || {
            let path = guess_path(problem, tr, active)?;
            let r = solve_restriction(&tr.graph, &path, &restriction);
            let warm = r.solution.is_solved().then(|| (r.vertices.clone(), r.values.clone()));
            // The receiver may be gone (the plan ended early): nothing to do then.
            tx.send(r).ok()?;
            let ((vertices, values), settings) = (warm?, refine?);
            Some(refine_alone(problem, tr, &vertices, &values, &settings, cancel))
        });
        Speculation { restriction: rx, refined, cancel }
    }

    /// The guessed path's restriction (waits for it; `None` without a guess).
    pub fn restriction(&self) -> Option<Restriction> {
        self.restriction.recv().ok()
    }

    /// Stops the refinement: its result is not wanted.
    pub fn cancel(&self) {
        self.cancel.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    /// The refinement, for [`refine_all`](super::candidates::refine_all) to wait for.
    pub fn into_started(self) -> Started<'s> {
        let handle = self.refined;
        Box::new(move || handle.join().ok().flatten())
    }
}

/// The least-length path over the `active` edges, where a vertex sits at its region's
/// Chebyshev center and dummies add no length; `None` without centers or without a path.
pub fn guess_path(problem: &Problem, tr: &Transcription, active: &[bool]) -> Option<Vec<EdgeId>> {
    guess_paths(problem, tr, active, 1).into_iter().next()
}

/// The `k` least-length paths in the sense of [`guess_path`], least first.
pub fn guess_paths(problem: &Problem, tr: &Transcription, active: &[bool], k: usize) -> Vec<Vec<EdgeId>> {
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
    k_shortest_paths(g, &out, tr.source, tr.target, k, weight)
}
