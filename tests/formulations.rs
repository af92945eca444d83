//! The relaxation formulations and the lazily added interior rows give valid bounds and
//! the same trajectories as the full programs.

use gcs_planner::gcs::{solve_relaxation, solve_restriction, Formulation, Graph, RelaxationSettings};
use gcs_planner::geometry::{ConvexSet, HPolytope};
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::transcribe::{
    transcribe, transcribe_with, IntersectionCache, TranscriptionSettings,
};
use gcs_planner::trajopt::{
    plan, Bounds, Connection, CostWeights, EdgeRule, PlanStatus, PlannerSettings, Problem, SolverOptions,
    Subgraph,
};
use nalgebra::{DMatrix, DVector};
use std::path::PathBuf;

#[test]
fn edge_copies_bound_is_at_least_the_aggregate_bound_and_both_are_below_the_plan() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/problems/2d_gcs.json");
    let p = read_problem_file(&path).expect("bundled problem parses");
    let tr = transcribe(&p).expect("transcription");
    let active = tr.graph.edges_on_source_target_walks(tr.source, tr.target);
    let bound = |f| {
        let s = RelaxationSettings { formulation: f, ..RelaxationSettings::default() };
        let r = solve_relaxation(&tr.graph, tr.source, tr.target, &active, &s);
        assert!(r.solution.is_solved(), "{f:?}: {}", r.solution.raw_status);
        r.cost
    };
    let (copies, aggregate) = (bound(Formulation::EdgeCopies), bound(Formulation::VertexAggregate));
    let cost = plan(&p, &PlannerSettings::default()).cost.expect("solved");
    assert!(aggregate <= copies + 1e-5, "aggregate {aggregate} above edge copies {copies}");
    assert!(copies <= cost * (1.0 + 1e-5), "edge copies {copies} above the rounded cost {cost}");
    // Measured values (README): 15.476 and 15.644 against 16.357.
    assert!((aggregate - 15.476).abs() < 1e-2 && (copies - 15.644).abs() < 1e-2, "{aggregate} {copies}");
}

/// A regular polygon with `faces` sides and circumradius `r` around `c`.
fn polygon(c: [f64; 2], r: f64, faces: usize) -> ConvexSet {
    let apothem = r * (std::f64::consts::PI / faces as f64).cos();
    let mut a = DMatrix::zeros(faces, 2);
    let mut b = DVector::zeros(faces);
    for i in 0..faces {
        let t = 2.0 * std::f64::consts::PI * i as f64 / faces as f64;
        a[(i, 0)] = t.cos();
        a[(i, 1)] = t.sin();
        b[i] = apothem + t.cos() * c[0] + t.sin() * c[1];
    }
    ConvexSet::HPolytope(HPolytope::new(a, b).expect("valid polygon"))
}

fn subgraph(name: &str, order: usize, regions: Vec<ConvexSet>) -> Subgraph {
    Subgraph {
        name: name.into(),
        order,
        h_min: 1e-4,
        h_max: 20.0,
        regions,
        edges: EdgeRule::Intersecting,
        costs: CostWeights { time: 1.0, path_length: 1.0, ..CostWeights::default() },
        velocity_bounds: Some(Bounds::symmetric(DVector::from_vec(vec![1.0, 1.0]))),
        derivative_bounds: Vec::new(),
        continuity_order: 0,
    }
}

#[test]
fn interior_rows_left_to_the_restriction_give_the_same_plan() {
    // Two overlapping 40-gons; the start and goal sit near the far rims, so the interior
    // control points press against the boundary.
    let regions = vec![polygon([0.0, 0.0], 1.0, 40), polygon([1.5, 0.3], 1.0, 40)];
    let point = |x: f64, y: f64| ConvexSet::Point(DVector::from_vec(vec![x, y]));
    let conn = |from, to| Connection {
        from,
        to,
        zero_derivatives: 1,
        subspace: None,
        velocity_bounds: None,
        continuity_order: 0,
    };
    let p = Problem {
        dimension: 2,
        subgraphs: vec![
            subgraph("start", 0, vec![point(-0.9, 0.1)]),
            subgraph("free", 5, regions),
            subgraph("goal", 0, vec![point(2.4, 0.5)]),
        ],
        connections: vec![conn(0, 1), conn(1, 2)],
        source: 0,
        target: 2,
        obstacles: Vec::new(),
        min_distance: 0.0,
        sample_step: None,
        solver: SolverOptions::default(),
        robot: None,
    };
    let run = |min_faces| {
        let mut s = PlannerSettings::default();
        s.transcription.interior_rows_min_faces = min_faces;
        s.transcription.lazy_interior_rows = false;
        let r = plan(&p, &s);
        assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
        assert!(r.check.as_ref().expect("check").passed, "{:?}", r.check);
        (r.cost.expect("cost"), r.relaxation_cost.expect("bound"))
    };
    let (full_cost, full_bound) = run(usize::MAX);
    let (lazy_cost, lazy_bound) = run(16);
    assert!((full_cost - lazy_cost).abs() <= 1e-5 * full_cost, "{full_cost} vs {lazy_cost}");
    assert!(lazy_bound <= full_bound + 1e-5, "the looser relaxation's bound {lazy_bound} > {full_bound}");
    assert!(lazy_bound <= lazy_cost * (1.0 + 1e-5));
}

/// An axis-aligned rectangle as a 4-face H-polytope (not a box: boxes keep their rows).
fn rectangle(lo: [f64; 2], hi: [f64; 2]) -> ConvexSet {
    let a = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0]);
    let b = DVector::from_vec(vec![hi[0], -lo[0], hi[1], -lo[1]]);
    ConvexSet::HPolytope(HPolytope::new(a, b).expect("valid rectangle"))
}

/// An L-shaped corridor of two thin rectangles, C² inside, at rest at both ends: the turn
/// makes the interior control points near the joint leave their rectangles unless kept in.
fn corridor() -> Problem {
    let regions = vec![rectangle([0.0, 0.0], [3.0, 0.4]), rectangle([2.6, 0.0], [3.0, 3.0])];
    let point = |x: f64, y: f64| ConvexSet::Point(DVector::from_vec(vec![x, y]));
    let conn = |from, to| Connection {
        from,
        to,
        zero_derivatives: 1,
        subspace: None,
        velocity_bounds: None,
        continuity_order: 0,
    };
    let mut free = subgraph("free", 5, regions);
    free.continuity_order = 2;
    Problem {
        dimension: 2,
        subgraphs: vec![
            subgraph("start", 0, vec![point(0.2, 0.2)]),
            free,
            subgraph("goal", 0, vec![point(2.8, 2.8)]),
        ],
        connections: vec![conn(0, 1), conn(1, 2)],
        source: 0,
        target: 2,
        obstacles: Vec::new(),
        min_distance: 0.0,
        sample_step: None,
        solver: SolverOptions::default(),
        robot: None,
    }
}

#[test]
fn interior_rows_lazy_in_the_restriction_only_keep_the_relaxation_and_the_plan() {
    let p = corridor();
    let run = |lazy| {
        let mut s = PlannerSettings::default();
        s.transcription.lazy_interior_rows = lazy;
        let r = plan(&p, &s);
        assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
        assert!(r.check.as_ref().expect("check").passed, "{:?}", r.check);
        (r.cost.expect("cost"), r.relaxation_cost.expect("bound"), r.path)
    };
    let (full_cost, full_bound, full_path) = run(false);
    let (lazy_cost, lazy_bound, lazy_path) = run(true);
    assert_eq!(full_path, lazy_path);
    assert!((full_cost - lazy_cost).abs() <= 1e-5 * full_cost, "{full_cost} vs {lazy_cost}");
    // The same relaxation (its rows in another order).
    assert!((full_bound - lazy_bound).abs() <= 1e-6 * full_bound, "{full_bound} vs {lazy_bound}");
    // Every path's restriction is the same with the rows added lazily, and on some path the
    // first solve put an interior control point outside its region (a second solve was made).
    let transcribed = |lazy| {
        let s = TranscriptionSettings { lazy_interior_rows: lazy, ..TranscriptionSettings::default() };
        transcribe_with(&p, &s, &IntersectionCache::default()).expect("transcription")
    };
    let (full, lazy) = (transcribed(false), transcribed(true));
    let settings = PlannerSettings::default().restriction;
    let mut most_solves = 0;
    for path in all_paths(&lazy.graph, lazy.source, lazy.target) {
        let a = solve_restriction(&full.graph, &path, &settings);
        let b = solve_restriction(&lazy.graph, &path, &settings);
        assert!(a.solution.is_solved() && b.solution.is_solved(), "{path:?}");
        assert!((a.cost - b.cost).abs() <= 1e-5 * a.cost, "{path:?}: {} vs {}", a.cost, b.cost);
        assert_eq!(a.solves, 1, "{path:?}");
        most_solves = most_solves.max(b.solves);
    }
    assert!(most_solves > 1, "no lazy row was ever needed: the test does not exercise them");
}

/// Every simple source-target path of `g`, as edges.
fn all_paths(g: &Graph, source: usize, target: usize) -> Vec<Vec<usize>> {
    fn walk(g: &Graph, at: usize, target: usize, path: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if at == target {
            out.push(path.clone());
            return;
        }
        for (e, edge) in g.edges.iter().enumerate() {
            let seen = path.iter().any(|&p| g.edges[p].u == edge.v) || edge.v == g.edges[path[0]].u;
            if edge.u == at && !seen {
                path.push(e);
                walk(g, edge.v, target, path, out);
                path.pop();
            }
        }
    }
    let mut out = Vec::new();
    for (e, edge) in g.edges.iter().enumerate().filter(|(_, edge)| edge.u == source) {
        walk(g, edge.v, target, &mut vec![e], &mut out);
    }
    out
}

#[test]
fn the_relaxation_is_chosen_in_the_solver_section() {
    use gcs_planner::io::{parse_problem_str, FileFormat};
    use gcs_planner::trajopt::problem::RelaxationKind;
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/problems/2d_gcs.json");
    let text = std::fs::read_to_string(path).expect("bundled problem");
    let with = |value: &str| text.replace("\"seed\": 0", &format!("\"seed\": 0, \"relaxation\": {value}"));
    let tight = parse_problem_str(&with("\"tight\""), FileFormat::Json).expect("tight parses");
    assert_eq!(tight.solver.relaxation, RelaxationKind::Tight);
    let default = parse_problem_str(&text, FileFormat::Json).expect("parses");
    assert_eq!(default.solver.relaxation, RelaxationKind::Fast);
    let err = parse_problem_str(&with("\"medium\""), FileFormat::Json).expect_err("unknown kind");
    assert!(err.to_string().contains("solver.relaxation") && err.to_string().contains("medium"), "{err}");
    // The tight relaxation's bound is at least the fast one's, and both plans cost the same here.
    let (rt, rf) = (plan(&tight, &PlannerSettings::default()), plan(&default, &PlannerSettings::default()));
    let (bt, bf) = (rt.relaxation_cost.expect("bound"), rf.relaxation_cost.expect("bound"));
    assert!(bt >= bf - 1e-5, "tight {bt} < fast {bf}");
    assert!((rt.cost.expect("cost") - rf.cost.expect("cost")).abs() < 1e-5);
}
