//! The node's request translation end to end on the bundled iiwa (URDF limits, the 9 IRIS
//! regions): the five-leg tour of the benchmarks as one PlanTrajectory request.

use gcs_planner::geometry::ConvexSet;
use gcs_planner::io::read_problem_file;
use gcs_planner::ros::joints::joint_limits_from_urdf;
use gcs_planner::ros::msgs::{error_codes, Header, JointGoal, JointState, PlanTrajectoryRequest};
use gcs_planner::ros::regions::read_region_file;
use gcs_planner::ros::request::{
    problem_for_request, response_for_result, start_configuration, PlannerDefaults,
};
use gcs_planner::trajopt::{check::check_trajectory, plan, PlannerSettings};
use std::path::PathBuf;

fn here(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

#[test]
fn the_iiwa_tour_as_a_five_goal_request_matches_the_benchmark() {
    let bench = here("tests/data/benchmarks/iiwa_tour_ngcs.json");
    assert!(bench.is_file(), "test data {} is missing", bench.display());
    let tour = read_problem_file(&bench).expect("benchmark");
    let point = |s: &ConvexSet| match s {
        ConvexSet::Point(p) => p.iter().copied().collect::<Vec<f64>>(),
        other => panic!("not a point: {other:?}"),
    };
    let start = point(&tour.subgraphs[tour.source].regions[0]);
    let mut goals: Vec<JointGoal> = tour
        .connections
        .iter()
        .filter_map(|c| c.subspace.as_ref())
        .map(|s| JointGoal { positions: point(s), stop: true, ..Default::default() })
        .collect();
    goals.push(JointGoal {
        positions: point(&tour.subgraphs[tour.target].regions[0]),
        stop: true,
        ..Default::default()
    });
    assert_eq!(goals.len(), 5);

    let urdf = std::fs::read_to_string(here("urdf/iiwa14.urdf")).expect("bundled URDF");
    let limits = joint_limits_from_urdf(&urdf).expect("URDF limits");
    let regions = read_region_file(&here("config/iiwa_regions.json")).expect("bundled regions");
    assert_eq!(regions.joint_order, limits.names);
    let req = PlanTrajectoryRequest {
        request_id: "tour".into(),
        start: JointState { name: limits.names.clone(), position: start, ..Default::default() },
        goals,
        time_weight: 0.0,
        path_length_weight: 0.0,
        smoothness_weight: 0.0,
        ..Default::default()
    };
    let q0 = start_configuration(&req, None, &limits).expect("start");
    let problem = problem_for_request(&req, &q0, &limits, &regions.regions, &PlannerDefaults::default())
        .expect("problem");
    let result = plan(&problem, &PlannerSettings::default());
    let traj = result.trajectory.as_ref().expect("a trajectory");
    assert!(check_trajectory(&problem, traj).passed);
    let cost = result.cost.expect("cost");
    // The same problem as the benchmark (whose cost here is 22.837; Drake + SNOPT 23.355).
    assert!(cost <= 23.355, "cost {cost}");
    let r = response_for_result(&req, &result, &problem, &limits.names, 0.01, Header::default());
    assert_eq!(r.error_code, error_codes::SUCCESS, "{}", r.message);
    assert_eq!(r.trajectory.joint_names, limits.names);
    // Every sample within the URDF's velocity and acceleration limits.
    for p in &r.trajectory.points {
        for j in 0..7 {
            assert!(p.velocities[j].abs() <= limits.velocity[j] * (1.0 + 1e-6));
            assert!(p.accelerations[j].abs() <= limits.acceleration[j] * (1.0 + 1e-6));
        }
    }
    eprintln!(
        "iiwa tour via request: cost {cost:.4}, duration {:.3} s, solve {:.3} s",
        traj.duration(),
        result.timing.total
    );
}
