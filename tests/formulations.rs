//! The relaxation formulations give valid bounds, and the tight relaxation is chosen in the
//! problem's solver section.

use gcs_planner::gcs::{solve_relaxation, Formulation, RelaxationSettings};
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::transcribe::transcribe;
use gcs_planner::trajopt::{plan, PlannerSettings};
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
