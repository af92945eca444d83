//! A lower bound on the cost of a path's convex restriction, for pruning rounded paths in
//! convex plans: the restriction of the same problem with every segment reduced to its
//! chord (order 1), without higher derivative bounds, derivative regularization, zero
//! derivatives, joint velocity bounds and continuity beyond C0.
//!
//! Why it bounds: a trajectory feasible on the path maps to chords that are feasible there.
//! A segment's first and last control points lie in its region; its duration keeps its
//! bounds; the chord's displacement is the sum of the control polygon's steps, each within
//! `h·[lb, ub]/d` by the velocity bounds, so it lies within `h·[lb, ub]`; and the chord is no
//! longer than the control polygon. Time and length cost the same or less, the dropped costs
//! are nonnegative, and C0 and joint subspaces hold as before. So the chord program's optimum
//! is at most the restriction's.
//!
//! With time and path-length costs and velocity bounds only, the bound equals the restriction's
//! cost (evenly spaced control points on the chords are feasible there).

use super::problem::Problem;
use super::transcribe::{transcribe_with, IntersectionCache, Transcription, TranscriptionSettings};
use crate::conic::{ConicSettings, ConicStatus};
use crate::gcs::{cannot_beat, solve_restriction, Constraint, Cost, EdgeId, Graph};
use rayon::prelude::*;

/// The chord program of a problem, on a graph with the same vertices and edges.
pub struct ChordBound {
    tr: Transcription,
}

impl ChordBound {
    /// The chord program of `problem`, whose graph is `tr`; `None` when the problem is
    /// nonlinear (its costs are not the restriction's) or the chord graph differs from `tr`
    /// (the piecewise-McCormick copies, which exist only with derivative bounds).
    pub fn new(
        problem: &Problem,
        tr: &Transcription,
        opts: &TranscriptionSettings,
        cache: &IntersectionCache,
    ) -> Option<Self> {
        if problem.solver.nonlinear {
            return None;
        }
        let chord = transcribe_with(&chord_problem(problem), opts, cache).ok()?;
        let (a, b) = (&chord.graph, &tr.graph);
        let same = a.vertices.len() == b.vertices.len()
            && a.edges.len() == b.edges.len()
            && a.edges.iter().zip(&b.edges).all(|(x, y)| (x.u, x.v) == (y.u, y.v))
            && (chord.source, chord.target) == (tr.source, tr.target);
        // The bounds are solves too: they pay only when much smaller than the restrictions
        // (not so in 7-D regions of many faces, whose interior control points the
        // restrictions add lazily, so the chord program is nearly as large as them).
        let ratio = initial_rows(a) as f64 / initial_rows(b).max(1) as f64;
        tracing::debug!(ratio, same, "chord program");
        (same && ratio <= MAX_SIZE_RATIO).then_some(ChordBound { tr: chord })
    }

    /// A lower bound on the restriction's cost on `path` (infinite when the chord program is
    /// infeasible, and so the restriction too); `None` when the solve fails.
    pub fn lower_bound(&self, path: &[EdgeId], settings: &ConicSettings) -> Option<f64> {
        let r = solve_restriction(&self.tr.graph, path, settings);
        match r.status {
            ConicStatus::Solved => Some(r.cost),
            ConicStatus::Infeasible => Some(f64::INFINITY),
            _ => None,
        }
    }
}

/// Largest ratio of the chord program's rows to the restriction's at which bounds are used.
const MAX_SIZE_RATIO: f64 = 0.5;

/// Rows of every vertex's and edge's constraints and costs, without the rows that the
/// restrictions add lazily.
fn initial_rows(g: &Graph) -> usize {
    let cost_rows = |c: &Cost| match c {
        Cost::Linear(_) => 1,
        Cost::Norm(rows) => rows.len() + 1,
        Cost::QuadOverLin { num, .. } => num.len() + 2,
    };
    let rows = |constraints: &[Constraint], costs: &[Cost]| {
        constraints.iter().map(|c| c.rows.len()).sum::<usize>() + costs.iter().map(cost_rows).sum::<usize>()
    };
    let vertices = g.vertices.iter().map(|v| rows(&v.constraints, &v.costs));
    vertices.chain(g.edges.iter().map(|e| rows(&e.constraints, &e.costs))).sum()
}

/// For each of `paths`: its chord bound when it cannot win against `upper` (the cost of a
/// trajectory on the path `first`, asked for after the bounds are computed so that its
/// solve can finish meanwhile), `None` when it is kept. `first` itself is always kept. The
/// bounds are computed on rayon's threads when `parallel`, else on this one.
pub fn prune(
    bound: &ChordBound,
    paths: &[Vec<EdgeId>],
    first: &[EdgeId],
    upper: impl FnOnce() -> f64,
    settings: &ConicSettings,
    parallel: bool,
) -> (Vec<Option<f64>>, f64) {
    let one = |p: &Vec<EdgeId>| if p == first { None } else { bound.lower_bound(p, settings) };
    let bounds: Vec<Option<f64>> = if parallel {
        paths.par_iter().with_max_len(1).map(one).collect()
    } else {
        paths.iter().map(one).collect()
    };
    let upper = upper();
    (bounds.into_iter().map(|b| b.filter(|&b| cannot_beat(b, upper))).collect(), upper)
}

/// `p` with chords for segments (see the module documentation).
fn chord_problem(p: &Problem) -> Problem {
    let mut c = p.clone();
    for g in &mut c.subgraphs {
        g.order = g.order.min(1);
        g.derivative_bounds.clear();
        g.costs.derivative_regularization.clear();
        g.continuity_order = 0;
    }
    for k in &mut c.connections {
        k.zero_derivatives = 0;
        k.velocity_bounds = None;
        k.continuity_order = 0;
    }
    c.obstacles.clear();
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::{path_vertices, shortest_path};
    use crate::geometry::{AxisBox, ConvexSet};
    use crate::trajopt::problem::{Bounds, Connection, CostWeights, DerivativeBound, EdgeRule, Subgraph};
    use crate::trajopt::restrictions::{rounded_restrictions, Inputs};
    use crate::trajopt::speculate::guess_path;
    use crate::trajopt::transcribe::{transcribe, VertexKind};
    use crate::trajopt::GraphStats;
    use nalgebra::DVector;

    fn point(x: f64, y: f64) -> Subgraph {
        Subgraph {
            name: format!("p{x}{y}"),
            order: 0,
            h_min: 0.0,
            h_max: 0.0,
            regions: vec![ConvexSet::Point(DVector::from_vec(vec![x, y]))],
            edges: EdgeRule::Intersecting,
            costs: CostWeights::default(),
            velocity_bounds: None,
            derivative_bounds: Vec::new(),
            continuity_order: 0,
        }
    }

    /// From (0, 0) through two overlapping boxes to (3, 1), order 5, C2 inside, with an
    /// acceleration bound, regularization and zero velocity at both ends.
    fn bx(lb: [f64; 2], ub: [f64; 2]) -> ConvexSet {
        ConvexSet::Box(AxisBox { lb: DVector::from_vec(lb.to_vec()), ub: DVector::from_vec(ub.to_vec()) })
    }

    fn l_shaped() -> Problem {
        let main = Subgraph {
            name: "main".into(),
            order: 5,
            h_min: 1e-3,
            h_max: 20.0,
            regions: vec![bx([-0.5, -0.5], [0.5, 1.5]), bx([-0.5, 0.5], [3.5, 1.5])],
            edges: EdgeRule::Intersecting,
            costs: CostWeights { time: 1.0, path_length: 1.0, derivative_regularization: vec![(2, 0.1)] },
            velocity_bounds: Some(Bounds::symmetric(DVector::from_vec(vec![1.0, 1.0]))),
            derivative_bounds: vec![DerivativeBound {
                order: 2,
                bounds: Bounds::symmetric(DVector::from_vec(vec![1.0, 1.0])),
                h0: 1.0,
            }],
            continuity_order: 2,
        };
        let conn = |from, to| Connection {
            from,
            to,
            zero_derivatives: 1,
            subspace: None,
            velocity_bounds: None,
            continuity_order: 0,
        };
        Problem {
            dimension: 2,
            subgraphs: vec![point(0.0, 0.0), main, point(3.0, 1.0)],
            connections: vec![conn(0, 1), conn(1, 2)],
            source: 0,
            target: 2,
            obstacles: Vec::new(),
            min_distance: 0.0,
            sample_step: None,
            solver: Default::default(),
            robot: None,
        }
    }

    #[test]
    fn the_chord_bound_is_below_the_restriction_and_tight_for_straight_motion() {
        let problem = l_shaped();
        let tr = transcribe(&problem).expect("transcribes");
        let bound =
            ChordBound::new(&problem, &tr, &TranscriptionSettings::default(), &IntersectionCache::default())
                .expect("same graph");
        let g = &tr.graph;
        let out: Vec<Vec<EdgeId>> = (0..g.vertices.len())
            .map(|v| (0..g.edges.len()).filter(|&e| g.edges[e].u == v).collect())
            .collect();
        let path = shortest_path(g, &out, tr.source, tr.target, |_| 1.0).expect("a path");
        assert_eq!(path_vertices(g, &path).len(), 4, "point, both boxes, point");
        let settings = ConicSettings::default();
        let exact = solve_restriction(g, &path, &settings);
        assert_eq!(exact.status, ConicStatus::Solved);
        let lb = bound.lower_bound(&path, &settings).expect("solved");
        // Below the restriction (17.23), and well below: the acceleration bound, the stops
        // at both ends and the regularization cost what the chords (6.26) do not see.
        assert!(lb <= exact.cost + 1e-6, "bound {lb} above the restriction's {}", exact.cost);
        assert!(lb >= 1.0 + 3.0, "at least the two chords' lengths: {lb}");
        assert!(!cannot_beat(lb, exact.cost));
        assert!(cannot_beat(exact.cost * 1.01, exact.cost));

        // Without the acceleration bound, the regularization, the zero velocities and C2,
        // time and length with velocity bounds only: the bound is the restriction's cost.
        let mut plain = problem.clone();
        plain.subgraphs[1].derivative_bounds.clear();
        plain.subgraphs[1].costs.derivative_regularization.clear();
        plain.subgraphs[1].continuity_order = 0;
        for c in &mut plain.connections {
            c.zero_derivatives = 0;
        }
        let tr = transcribe(&plain).expect("transcribes");
        let bound =
            ChordBound::new(&plain, &tr, &TranscriptionSettings::default(), &IntersectionCache::default())
                .expect("same graph");
        let exact = solve_restriction(&tr.graph, &path, &settings);
        let lb = bound.lower_bound(&path, &settings).expect("solved");
        assert!((lb - exact.cost).abs() <= 1e-5 * exact.cost, "bound {lb}, restriction {}", exact.cost);
    }

    #[test]
    fn a_pruned_detour_leaves_the_guessed_path_as_candidate() {
        // From (0.5, 0.5) to (2.5, 0.5): straight along the bottom corridor (the guess), or
        // up, across the top and down again. Drawn alone, the detour's chord bound is above
        // the straight path's cost: it is pruned and the guessed path takes its place.
        let mut problem = l_shaped();
        let main = &mut problem.subgraphs[1];
        main.regions = vec![
            bx([0.0, 0.0], [1.0, 1.0]),
            bx([0.9, 0.0], [3.0, 1.0]),
            bx([0.0, 0.9], [1.0, 3.0]),
            bx([0.0, 2.9], [3.0, 3.0]),
            bx([2.0, 0.0], [3.0, 3.0]),
        ];
        main.derivative_bounds.clear();
        main.continuity_order = 0;
        problem.subgraphs[0] = point(0.5, 0.5);
        problem.subgraphs[2] = point(2.5, 0.5);
        let tr = transcribe(&problem).expect("transcribes");
        let g = &tr.graph;
        let vertex = |r: usize| {
            (0..g.vertices.len())
                .find(|&v| tr.kinds[v] == VertexKind::Region { subgraph: 1, region: r })
                .expect("region vertex")
        };
        let edge = |u: usize, v: usize| (0..g.edges.len()).find(|&e| (g.edges[e].u, g.edges[e].v) == (u, v));
        let via = |regions: &[usize]| -> Vec<EdgeId> {
            let mut vs = vec![tr.source];
            vs.extend(regions.iter().map(|&r| vertex(r)));
            vs.push(tr.target);
            vs.windows(2).map(|w| edge(w[0], w[1]).expect("edge")).collect()
        };
        let (straight, detour) = (via(&[0, 1]), via(&[0, 2, 3, 4]));
        let active = vec![true; g.edges.len()];
        assert_eq!(guess_path(&problem, &tr, &active).as_ref(), Some(&straight));
        let settings = ConicSettings::default();
        let cache = IntersectionCache::default();
        let inputs =
            Inputs { problem: &problem, tr: &tr, cache: &cache, active: &active, settings: &settings };
        let mut stats = GraphStats::default();
        let drawn = rounded_restrictions(&inputs, vec![detour.clone()], None, None, true, &mut stats);
        assert_eq!(drawn.pruned.len(), 1);
        assert_eq!(drawn.added_guess.as_ref(), Some(&straight));
        assert_eq!(drawn.restrictions.len(), 1);
        assert_eq!(drawn.restrictions[0].edges, straight);
        assert_eq!(drawn.upper, drawn.restrictions[0].cost);
        // The detour really costs more than its bound, which is above the straight path.
        let (bound, upper) = (drawn.pruned[0].1, drawn.upper);
        let real = solve_restriction(g, &detour, &settings).cost;
        assert!(real >= bound - 1e-6 && bound > upper, "detour {real}, bound {bound}, straight {upper}");
        // Without pruning the detour is solved, and the guessed path joins it.
        let drawn = rounded_restrictions(&inputs, vec![detour.clone()], None, None, false, &mut stats);
        assert!(drawn.pruned.is_empty() && drawn.added_guess.as_ref() == Some(&straight));
        let solved: Vec<&Vec<EdgeId>> = drawn.restrictions.iter().map(|r| &r.edges).collect();
        assert_eq!(solved, [&detour, &straight]);
        // A drawn guess is not added twice.
        let drawn = rounded_restrictions(&inputs, vec![straight.clone()], None, None, false, &mut stats);
        assert!(drawn.added_guess.is_none() && drawn.restrictions.len() == 1);
    }
}
