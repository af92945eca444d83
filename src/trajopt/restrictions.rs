//! The rounded paths' convex restrictions: those of guessed paths already solved beside the
//! relaxation are reused, convex plans skip the paths whose chord bound is above the guessed
//! path's cost ([`ChordBound`]), and the rest are solved in parallel.

use super::chord::{prune, ChordBound};
use super::prefetch::Prefetch;
use super::speculate::guess_path;
use super::transcribe::{IntersectionCache, Transcription};
use super::{GraphStats, Problem};
use crate::conic::ConicSettings;
use crate::gcs::{solve_restriction, EdgeId, Graph, Restriction};
use rayon::prelude::*;
use std::sync::Arc;

/// What the restrictions are solved for.
pub struct Inputs<'a> {
    /// The problem.
    pub problem: &'a Problem,
    /// Its graph.
    pub tr: &'a Transcription,
    /// The intersection tests made for it (the chord program reuses them).
    pub cache: &'a IntersectionCache,
    /// The edges on source–target walks.
    pub active: &'a [bool],
    /// The restrictions' solver settings.
    pub settings: &'a ConicSettings,
}

/// The outcome for the drawn paths.
pub struct Drawn {
    /// Restrictions of the paths kept (drawn order), then of the guessed path when it was
    /// not drawn but bounds the others.
    pub restrictions: Vec<Restriction>,
    /// Pruned paths with their chord bounds.
    pub pruned: Vec<(Vec<EdgeId>, f64)>,
    /// The guessed path's cost the pruned paths were compared with (infinite without one).
    pub upper: f64,
    /// The guessed path, when it was added to the drawn ones.
    pub added_guess: Option<Vec<EdgeId>>,
    /// The chord bound, when pruning used one.
    pub bound: Option<Arc<ChordBound>>,
}

/// The restrictions of the drawn `paths`, reusing `guessed` (the guessed path's restriction
/// made beside the relaxation) or those `prefetch` made; with `prune`, paths whose chord bound
/// is above the guessed path's cost are skipped and the guessed path joins the candidates
/// (whatever was pruned cannot beat it, so the result is never worse than without pruning);
/// without, the guessed path joins them whenever rounding did not draw it.
pub fn rounded_restrictions(
    inputs: &Inputs,
    paths: Vec<Vec<EdgeId>>,
    guessed: Option<&Restriction>,
    prefetch: Option<&Prefetch>,
    prune_paths: bool,
    stats: &mut GraphStats,
) -> Drawn {
    let Inputs { problem, tr, cache, active, settings } = *inputs;
    let g = &tr.graph;
    let speculated = guessed.is_some();
    let mut guessed = guessed.cloned();
    // The transcription settings only say which interior control points are lazy: chords
    // have none.
    let bound = match (prune_paths, prefetch) {
        (false, _) => None,
        (true, Some(p)) => p.chord_bound(),
        (true, None) => ChordBound::new(problem, tr, &Default::default(), cache).map(Arc::new),
    };
    let first = match (&bound, prefetch, &guessed) {
        (None, _, Some(r)) => Some(r.edges.clone()),
        (None, _, None) => guess_path(problem, tr, active),
        (Some(_), Some(p), _) => p.first_guess(),
        (Some(_), None, Some(r)) => Some(r.edges.clone()),
        (Some(_), None, None) => guess_path(problem, tr, active),
    };
    let (bounds, upper) = match (&bound, &first) {
        (Some(bound), Some(first)) => {
            if let Some(p) = prefetch {
                let mut claim = paths.clone();
                claim.extend((!paths.contains(first)).then(|| first.clone()));
                p.claim(&claim);
            }
            let upper = || {
                let r = match (prefetch, &guessed) {
                    (Some(p), _) => p.get(g, first, settings),
                    (None, Some(r)) => r.clone(),
                    (None, None) => solve_restriction(g, first, settings),
                };
                let cost = if r.solution.is_solved() { r.cost } else { f64::INFINITY };
                guessed.get_or_insert(r);
                cost
            };
            // Beside a prefetch the spare core is busy: the bounds are computed here.
            prune(bound, &paths, first, upper, settings, prefetch.is_none())
        }
        _ => (vec![None; paths.len()], f64::INFINITY),
    };
    let mut kept = Vec::with_capacity(paths.len() + 1);
    let mut pruned: Vec<(Vec<EdgeId>, f64)> = Vec::new();
    for (p, b) in paths.into_iter().zip(bounds) {
        match b {
            Some(b) => pruned.push((p, b)),
            None => kept.push(p),
        }
    }
    // The guessed path joins the candidates: pruned against (when its restriction solved), or
    // without pruning whenever rounding did not draw it, speculated beside the relaxation or not.
    let added_guess = match &bound {
        Some(_) => first.filter(|f| upper.is_finite() && !kept.contains(f)),
        None => first.filter(|f| !kept.contains(f)),
    };
    kept.extend(added_guess.clone());
    stats.paths_pruned = pruned.len();
    let restrictions = match prefetch {
        Some(prefetch) => {
            let (restrictions, reused) = prefetch.restrictions(g, &kept, settings);
            stats.guess_reused = reused > 0;
            stats.restrictions_reused = reused;
            restrictions
        }
        None => {
            stats.guess_reused = speculated && guessed.as_ref().is_some_and(|r| kept.contains(&r.edges));
            stats.restrictions_reused = usize::from(stats.guess_reused);
            solve_restrictions(g, &kept, guessed.as_ref(), settings)
        }
    };
    Drawn { restrictions, pruned, upper, added_guess, bound }
}

/// The restrictions of `paths`, in parallel, reusing `guessed` where it is one of them. The
/// longest paths start first, one path per task, so that no core idles while another works
/// through a fixed share of the list.
fn solve_restrictions(
    g: &Graph,
    paths: &[Vec<usize>],
    guessed: Option<&Restriction>,
    settings: &ConicSettings,
) -> Vec<Restriction> {
    let mut order: Vec<usize> = (0..paths.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(paths[i].len()));
    let mut solved: Vec<(usize, Restriction)> = order
        .par_iter()
        .with_max_len(1)
        .map(|&i| {
            let r = match guessed {
                Some(r) if r.edges == paths[i] => r.clone(),
                _ => solve_restriction(g, &paths[i], settings),
            };
            (i, r)
        })
        .collect();
    solved.sort_by_key(|(i, _)| *i);
    solved.into_iter().map(|(_, r)| r).collect()
}
