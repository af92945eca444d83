//! End-to-end tests of the convex GCS pipeline on problems with known answers.

use gcs_planner::geometry::{AxisBox, ConvexSet};
use gcs_planner::trajopt::check::check_trajectory;
use gcs_planner::trajopt::ViolationKind;
use gcs_planner::trajopt::{
    plan, Bounds, Connection, CostWeights, EdgeRule, PlanStatus, PlannerSettings, Problem, SolverOptions,
    Subgraph,
};
use nalgebra::DVector;

fn v(x: &[f64]) -> DVector<f64> {
    DVector::from_vec(x.to_vec())
}

fn boxed(lb: &[f64], ub: &[f64]) -> ConvexSet {
    ConvexSet::Box(AxisBox::new(v(lb), v(ub)).expect("valid box"))
}

fn points(name: &str, pts: &[&[f64]]) -> Subgraph {
    Subgraph {
        name: name.into(),
        order: 0,
        h_min: 0.0,
        h_max: 0.0,
        regions: pts.iter().map(|p| ConvexSet::Point(v(p))).collect(),
        edges: EdgeRule::Intersecting,
        costs: CostWeights::default(),
        velocity_bounds: None,
        derivative_bounds: Vec::new(),
        continuity_order: 0,
    }
}

fn main_subgraph(regions: Vec<ConvexSet>, order: usize, costs: CostWeights, vmax: f64) -> Subgraph {
    Subgraph {
        name: "main".into(),
        order,
        h_min: 1e-4,
        h_max: 50.0,
        regions,
        edges: EdgeRule::Intersecting,
        costs,
        velocity_bounds: Some(Bounds::symmetric(v(&[vmax, vmax]))),
        derivative_bounds: Vec::new(),
        continuity_order: 0,
    }
}

fn conn(from: usize, to: usize, zero: usize) -> Connection {
    Connection {
        from,
        to,
        zero_derivatives: zero,
        subspace: None,
        velocity_bounds: None,
        continuity_order: 0,
    }
}

fn problem(start: &[&[f64]], main: Subgraph, goal: &[&[f64]]) -> Problem {
    Problem {
        dimension: 2,
        subgraphs: vec![points("source", start), main, points("target", goal)],
        connections: vec![conn(0, 1, 0), conn(1, 2, 0)],
        source: 0,
        target: 2,
        obstacles: Vec::new(),
        min_distance: 0.0,
        sample_step: None,
        solver: SolverOptions::default(),
        robot: None,
    }
}

fn time_only() -> CostWeights {
    CostWeights { time: 1.0, ..CostWeights::default() }
}

#[test]
fn straight_line_in_one_box_takes_distance_over_vmax() {
    // 6 m along x at |v| ≤ 2 m/s: the optimum is exactly 3 s, for any Bézier order.
    for order in [1, 3, 6] {
        let main = main_subgraph(vec![boxed(&[-1.0, -1.0], &[10.0, 1.0])], order, time_only(), 2.0);
        let p = problem(&[&[0.0, 0.0]], main, &[&[6.0, 0.0]]);
        let r = plan(&p, &PlannerSettings::default());
        assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
        let t = r.trajectory.as_ref().expect("trajectory");
        assert!((t.duration() - 3.0).abs() < 1e-5, "order {order}: duration {}", t.duration());
        assert!((r.cost.expect("cost") - 3.0).abs() < 1e-5);
        // The relaxation is solved to 1e-6 relative accuracy; it is exact here (one region).
        assert!(r.relaxation_cost.expect("relaxation") <= r.cost.expect("cost") * (1.0 + 1e-5));
        assert!(r.check.as_ref().expect("check").passed, "{:?}", r.check);
    }
}

#[test]
fn time_plus_length_adds_the_distance() {
    // Cost h + L: the straight segment has L = 5 (3-4-5 triangle) and h = max(3/2, 4/2) = 2.
    let costs = CostWeights { time: 1.0, path_length: 1.0, ..CostWeights::default() };
    let main = main_subgraph(vec![boxed(&[-1.0, -1.0], &[10.0, 10.0])], 4, costs, 2.0);
    let p = problem(&[&[0.0, 0.0]], main, &[&[3.0, 4.0]]);
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved);
    assert!((r.cost.expect("cost") - 7.0).abs() < 1e-5, "cost {:?}", r.cost);
}

#[test]
fn corridor_forces_a_turn_through_the_overlap() {
    // An L-shaped free space made of two boxes; the straight line is blocked.
    let regions = vec![boxed(&[0.0, 0.0], &[4.0, 1.0]), boxed(&[3.0, 0.0], &[4.0, 4.0])];
    let main =
        main_subgraph(regions, 3, CostWeights { time: 1.0, path_length: 1.0, ..Default::default() }, 1.0);
    let p = problem(&[&[0.5, 0.5]], main, &[&[3.5, 3.5]]);
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
    assert_eq!(r.path, vec![(1, 0), (1, 1)]);
    let check = r.check.expect("check");
    assert!(check.passed, "{:?}", check.violations);
    // The optimum turns at the inner corner (3, 1): two straight legs of length √6.5, each
    // taking 2.5 s at 1 m/s along its longer axis.
    let expected = 5.0 + 2.0 * 6.5f64.sqrt();
    assert!((r.cost.expect("cost") - expected).abs() < 1e-4, "cost {:?} vs {expected}", r.cost);
}

#[test]
fn multi_start_picks_the_closer_start() {
    let main = main_subgraph(vec![boxed(&[0.0, 0.0], &[10.0, 1.0])], 2, time_only(), 1.0);
    let p = problem(&[&[0.0, 0.5], &[7.0, 0.5]], main, &[&[9.0, 0.5]]);
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved);
    assert!((r.cost.expect("cost") - 2.0).abs() < 1e-5, "{:?}", r.cost);
    let t = r.trajectory.expect("trajectory");
    assert!((t.position(0.0).expect("q")[0] - 7.0).abs() < 1e-6);
}

#[test]
fn disconnected_regions_are_infeasible_with_a_reason() {
    let regions = vec![boxed(&[0.0, 0.0], &[1.0, 1.0]), boxed(&[2.0, 0.0], &[3.0, 1.0])];
    let main = main_subgraph(regions, 2, time_only(), 1.0);
    let p = problem(&[&[0.5, 0.5]], main, &[&[2.5, 0.5]]);
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Infeasible);
    assert!(r.error.expect("error").contains("no path from source to target"));
}

#[test]
fn zero_velocity_at_the_ends_is_exact() {
    let main = main_subgraph(vec![boxed(&[-1.0, -1.0], &[10.0, 1.0])], 5, time_only(), 2.0);
    let mut p = problem(&[&[0.0, 0.0]], main, &[&[6.0, 0.0]]);
    p.connections = vec![conn(0, 1, 2), conn(1, 2, 2)];
    let r = plan(&p, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved);
    let t = r.trajectory.expect("trajectory");
    assert!(t.velocity(0.0).expect("v").amax() < 1e-6);
    assert!(t.acceleration(t.end_time()).expect("a").amax() < 1e-5);
    // Slower than 3 s because it has to start and stop.
    assert!(t.duration() > 3.0 + 1e-3);
}

#[test]
fn checker_rejects_corrupted_trajectories() {
    let regions = vec![boxed(&[0.0, 0.0], &[4.0, 1.0]), boxed(&[3.0, 0.0], &[4.0, 4.0])];
    let main = main_subgraph(regions, 3, time_only(), 1.0);
    let p = problem(&[&[0.5, 0.5]], main, &[&[3.5, 3.5]]);
    let r = plan(&p, &PlannerSettings::default());
    let good = r.trajectory.expect("trajectory");
    assert!(check_trajectory(&p, &good).passed);

    let mut outside = good.clone();
    outside.segments[0].curve.control_points[(1, 1)] = 2.0; // y = 2 is outside box 0
    let rep = check_trajectory(&p, &outside);
    assert!(
        !rep.passed && rep.violations.iter().any(|v| v.kind == ViolationKind::Region),
        "{:?}",
        rep.violations
    );

    let mut fast = good.clone();
    for s in &mut fast.segments {
        s.duration *= 0.5;
    }
    let mut t = 0.0;
    for s in &mut fast.segments {
        s.t_start = t;
        t += s.duration;
    }
    let rep = check_trajectory(&p, &fast);
    assert!(
        !rep.passed && rep.violations.iter().any(|v| v.kind == ViolationKind::DerivativeBound { order: 1 }),
        "{:?}",
        rep.violations
    );

    let mut torn = good.clone();
    let last = torn.segments[1].curve.order();
    torn.segments[1].curve.control_points[(0, 0)] += 0.01;
    let _ = last;
    let rep = check_trajectory(&p, &torn);
    assert!(
        !rep.passed && rep.violations.iter().any(|v| matches!(v.kind, ViolationKind::Continuity { .. })),
        "{:?}",
        rep.violations
    );
}
