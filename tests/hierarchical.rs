//! Hierarchical problems through the convex pipeline: a passage subspace between two copies
//! of a scene, multi-start/multi-goal through dummy vertices, zero derivatives at joints.
//! (These benchmark files ask for nonlinear rounding, which is a later milestone; the convex
//! result must still respect every linear constraint: regions, subspace, zero derivatives,
//! velocity bounds, C0.)

use gcs_planner::geometry::ConvexSet;
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::{plan, PlanStatus, PlannerSettings, Violation, ViolationKind};
use std::path::PathBuf;

/// A benchmark problem of `tests/data/benchmarks`; panics if it is missing.
fn benchmark(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/benchmarks").join(name);
    assert!(p.is_file(), "test data {} is missing", p.display());
    p
}

/// Violations the convex pipeline may leave (exact derivative bounds, C^k of q(t) for k ≥ 1).
fn is_nonlinear_violation(v: &Violation) -> bool {
    matches!(v.kind, ViolationKind::DerivativeBound { order: 2 } | ViolationKind::Continuity { order: 1 | 2 })
}

#[test]
fn passage_goes_through_the_subspace_with_zero_end_velocities() {
    let path = benchmark("2d_passage.json");
    let p = read_problem_file(&path).expect("parses");
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
    let traj = r.trajectory.as_ref().expect("trajectory");
    let (before, after) =
        (p.subgraph_index("before").expect("before"), p.subgraph_index("after").expect("after"));
    let k = traj.segments.iter().position(|s| s.subgraph == after).expect("reaches the second copy");
    assert!(k > 0 && traj.segments[k - 1].subgraph == before);
    let joint = traj.segments[k].curve.eval(0.0);
    let Some(ConvexSet::Box(b)) = &p.connections[1].subspace else { panic!("the passage is a box") };
    assert!(b.contains(&joint, 1e-6), "joint {joint:?} outside the passage {b:?}");
    assert!(traj.velocity(0.0).expect("v").amax() < 1e-6);
    assert!(traj.acceleration(traj.end_time()).expect("a").amax() < 1e-5);
    let check = r.check.expect("check");
    let others: Vec<_> = check.violations.iter().filter(|v| !is_nonlinear_violation(v)).collect();
    assert!(others.is_empty(), "{others:?}");
}

#[test]
fn multi_start_and_goal_use_one_of_the_given_sets() {
    let path = benchmark("2d_multi.json");
    let p = read_problem_file(&path).expect("parses");
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
    let traj = r.trajectory.as_ref().expect("trajectory");
    let (start, end) = (traj.position(0.0).expect("q0"), traj.position(traj.end_time()).expect("q1"));
    let src = &p.subgraphs[p.source];
    let tgt = &p.subgraphs[p.target];
    assert!(src.regions.iter().any(|s| s.contains(&start, 1e-6)), "start {start:?}");
    assert!(tgt.regions.iter().any(|s| s.contains(&end, 1e-6)), "end {end:?}");
    let check = r.check.expect("check");
    let others: Vec<_> = check.violations.iter().filter(|v| !is_nonlinear_violation(v)).collect();
    assert!(others.is_empty(), "{others:?}");
}
