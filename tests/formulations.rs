//! The relaxation formulations and the lazily added interior rows give valid bounds and
//! the same trajectories as the full programs.

use gcs_planner::gcs::{solve_relaxation, Formulation, RelaxationSettings};
use gcs_planner::geometry::{ConvexSet, HPolytope};
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::transcribe::transcribe;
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
        assert!(r.solution.is_solved(), "{f:?}: {}", r.solution.detail);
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
