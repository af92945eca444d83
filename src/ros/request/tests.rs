use super::*;
use crate::io::read_problem_file;
use crate::ros::msgs::{Header, PlanTrajectoryResponse};
use crate::trajopt::{check::check_trajectory, plan, PlannerSettings};

/// A 2-D "robot" (two prismatic joints) in the bundled 2-D scene.
fn scene() -> (JointLimits, Vec<ConvexSet>) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/problems/2d_gcs.json");
    let p = read_problem_file(std::path::Path::new(path)).expect("bundled example");
    let regions = p.subgraphs[p.subgraph_index("main").expect("main")].regions.clone();
    let limits = JointLimits {
        names: vec!["x".into(), "y".into()],
        lower: vec![0.0, 0.0],
        upper: vec![5.0, 5.0],
        velocity: vec![2.0, 2.0],
        acceleration: vec![1.0, 1.0],
    };
    (limits, regions)
}

fn state(names: &[&str], q: &[f64]) -> JointState {
    JointState {
        name: names.iter().map(|s| s.to_string()).collect(),
        position: q.to_vec(),
        ..Default::default()
    }
}

fn goal(q: &[f64], stop: bool) -> JointGoal {
    JointGoal { positions: q.to_vec(), stop, ..Default::default() }
}

fn request(goals: Vec<JointGoal>) -> PlanTrajectoryRequest {
    PlanTrajectoryRequest {
        request_id: "t1".into(),
        start: state(&["x", "y"], &[0.2, 0.2]),
        goals,
        time_weight: 0.0,
        path_length_weight: 0.0,
        smoothness_weight: 0.0,
        ..Default::default()
    }
}

fn solve(req: &PlanTrajectoryRequest) -> (Problem, PlanTrajectoryResponse) {
    let (limits, regions) = scene();
    let q0 = start_configuration(req, None, &limits).expect("start");
    // Order 6: with rest at both ends and C² through the scene's thin corridors, order-5
    // segments leave the convex relaxation infeasible here (the iiwa regions are roomier).
    let d = PlannerDefaults { order: 6, ..PlannerDefaults::default() };
    let problem = problem_for_request(req, &q0, &limits, &regions, &d).expect("problem");
    let result = plan(&problem, &PlannerSettings::default());
    let resp = response_for_result(req, &result, &problem, &limits.names, 0.05, Header::default());
    if let Some(t) = &result.trajectory {
        assert!(check_trajectory(&problem, t).passed);
    }
    (problem, resp)
}

#[test]
fn a_one_goal_request_is_planned_and_sampled_exactly_at_its_ends() {
    let req = request(vec![goal(&[4.8, 4.8], true)]);
    let (_, r) = solve(&req);
    assert_eq!(r.error_code, codes::SUCCESS, "{}", r.message);
    assert_eq!(r.request_id, "t1");
    let pts = &r.trajectory.points;
    let (first, last) = (&pts[0], &pts[pts.len() - 1]);
    assert!((first.positions[0] - 0.2).abs() < 1e-6 && (last.positions[1] - 4.8).abs() < 1e-6);
    assert!(first.velocities.iter().chain(&last.velocities).all(|v| v.abs() < 1e-6));
    assert!((last.time_from_start.as_secs_f64() - r.duration.as_secs_f64()).abs() < 1e-8);
    assert!(pts.windows(2).all(|w| w[1].time_from_start.as_secs_f64() > w[0].time_from_start.as_secs_f64()));
    // The velocity and acceleration limits hold at every sample.
    for p in pts {
        assert!(p.velocities.iter().all(|v| v.abs() <= 2.0 + 1e-6));
        assert!(p.accelerations.iter().all(|a| a.abs() <= 1.0 + 1e-6));
    }
    assert_eq!(r.bezier.segments.len(), r.region_path.len());
    assert_eq!(r.bezier.segments[0].dimension, 2);
}

#[test]
fn waypoints_are_passed_exactly_and_stops_are_at_rest() {
    let via = [2.3, 3.7];
    for stop in [true, false] {
        let req = request(vec![goal(&via, stop), goal(&[4.8, 4.8], true)]);
        let (problem, r) = solve(&req);
        assert_eq!(r.error_code, codes::SUCCESS, "stop={stop}: {}", r.message);
        assert_eq!(problem.subgraphs.len(), 4, "start, two legs, goal");
        let at_via = r
            .trajectory
            .points
            .iter()
            .find(|p| (p.positions[0] - via[0]).abs() < 1e-6 && (p.positions[1] - via[1]).abs() < 1e-6)
            .expect("a sample exactly at the waypoint");
        let speed = at_via.velocities.iter().map(|v| v.abs()).fold(0.0, f64::max);
        if stop {
            assert!(speed < 1e-6, "stops at the waypoint: {speed}");
        } else {
            assert!(speed > 1e-3, "passes through the waypoint: {speed}");
        }
    }
}

#[test]
fn bad_requests_get_specific_codes_and_messages() {
    let (limits, regions) = scene();
    let d = PlannerDefaults::default();
    let q0 = DVector::from_vec(vec![0.2, 0.2]);
    let code = |req: &PlanTrajectoryRequest| match problem_for_request(req, &q0, &limits, &regions, &d) {
        Ok(_) => panic!("accepted"),
        Err(r) => (r.code, r.message),
    };
    let (c, m) = code(&request(vec![]));
    assert_eq!((c, m.as_str()), (codes::INVALID_GOAL_CONSTRAINTS, "goals: empty"));
    let (c, m) = code(&request(vec![goal(&[f64::NAN, 1.0], true)]));
    assert!(c == codes::INVALID_GOAL_CONSTRAINTS && m.contains("NaN"), "{m}");
    let (c, m) = code(&request(vec![goal(&[1.0], true)]));
    assert!(c == codes::INVALID_GOAL_CONSTRAINTS && m.contains("1 values for 2 joints"), "{m}");
    let (c, m) = code(&request(vec![goal(&[3.0, 1.0], true)]));
    assert!(c == codes::GOAL_STATE_INVALID && m.contains("outside"), "{m}");
    let mut r = request(vec![goal(&[4.8, 4.8], true)]);
    r.joint_names = vec!["x".into(), "z".into()];
    let (c, m) = code(&r);
    assert!(c == codes::INVALID_GOAL_CONSTRAINTS && m.contains("unknown joint `z`"), "{m}");
    let mut r = request(vec![goal(&[4.8, 4.8], true)]);
    r.velocity_scaling = 1.5;
    assert!(code(&r).1.contains("velocity_scaling"));
    let boxed = JointGoal { lower: vec![4.9, 4.0], upper: vec![4.5, 5.0], ..Default::default() };
    assert!(code(&request(vec![boxed])).1.contains("lower 4.9 > upper 4.5"));
    let both =
        JointGoal { positions: vec![1.0, 1.0], lower: vec![0.0, 0.0], upper: vec![1.0, 1.0], stop: true };
    assert!(code(&request(vec![both])).1.contains("both"));
    // The start: outside every region, unknown or missing joints, NaN, stale.
    let outside = DVector::from_vec(vec![3.0, 1.0]);
    let r = problem_for_request(&request(vec![goal(&[4.8, 4.8], true)]), &outside, &limits, &regions, &d);
    assert_eq!(r.map_err(|e| e.code), Err(codes::START_STATE_INVALID));
    let mut r = request(vec![goal(&[4.8, 4.8], true)]);
    r.start = state(&["x"], &[0.2]);
    assert_eq!(start_configuration(&r, None, &limits).map_err(|e| e.code), Err(codes::INVALID_ROBOT_STATE));
    r.start = state(&["x", "y"], &[0.2, f64::INFINITY]);
    assert_eq!(start_configuration(&r, None, &limits).map_err(|e| e.code), Err(codes::INVALID_ROBOT_STATE));
    r.start = state(&["x", "y"], &[0.2]);
    assert_eq!(start_configuration(&r, None, &limits).map_err(|e| e.code), Err(codes::INVALID_ROBOT_STATE));
    r.start = JointState::default();
    assert_eq!(start_configuration(&r, None, &limits).map_err(|e| e.code), Err(codes::ROBOT_STATE_STALE));
    // The latest joint state, with an extra joint the robot does not have, is used.
    let latest = state(&["gripper", "y", "x"], &[0.0, 0.3, 0.4]);
    let q = start_configuration(&r, Some(&latest), &limits).expect("latest state");
    assert_eq!(q.as_slice(), &[0.4, 0.3]);
}

#[test]
fn a_box_goal_is_reached_inside_the_box() {
    let boxed = JointGoal { lower: vec![4.6, 4.4], upper: vec![5.0, 5.0], stop: true, ..Default::default() };
    let (_, r) = solve(&request(vec![boxed]));
    assert_eq!(r.error_code, codes::SUCCESS, "{}", r.message);
    let last = r.trajectory.points.last().expect("points");
    assert!(last.positions[0] >= 4.6 - 1e-6 && last.positions[1] >= 4.4 - 1e-6);
}

#[test]
fn a_zero_weight_is_the_default_and_a_negative_one_switches_the_cost_off() {
    assert_eq!(weight(0.0, 3.0, "w"), Ok(3.0));
    assert_eq!(weight(2.5, 3.0, "w"), Ok(2.5));
    assert_eq!(weight(-1.0, 3.0, "w"), Ok(0.0));
    let e = weight(f64::NAN, 3.0, "time_weight").expect_err("NaN");
    assert_eq!(e.code, codes::INVALID_GOAL_CONSTRAINTS);
}
