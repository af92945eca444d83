//! A plan result as a `PlanTrajectory` response: the trajectory sampled as a
//! `trajectory_msgs/JointTrajectory` (and exactly at every segment joint), the exact
//! `BezierTrajectory`, the error code and message (no ROS I/O here).

use super::msgs::{
    error_codes as codes, BezierSegment, BezierTrajectory, Duration, Header, JointTrajectory,
    JointTrajectoryPoint, PlanTrajectoryRequest, PlanTrajectoryResponse,
};
use crate::trajopt::{PlanResult, PlanStatus, Problem, Trajectory};
use nalgebra::DVector;

/// Sample times: every `period_s` and every segment boundary (waypoints exactly).
fn sample_times(traj: &Trajectory, period_s: f64) -> Vec<f64> {
    let mut ts = traj.sample_times(period_s);
    ts.extend(traj.segments.iter().map(|s| s.t_start));
    ts.push(traj.end_time());
    ts.sort_by(f64::total_cmp);
    ts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    ts
}

/// The sampled trajectory message (positions, velocities, accelerations).
pub fn joint_trajectory(
    traj: &Trajectory,
    names: &[String],
    period_s: f64,
    header: Header,
) -> JointTrajectory {
    let t0 = traj.start_time();
    let points = sample_times(traj, period_s)
        .into_iter()
        .filter_map(|t| {
            let vec = |v: DVector<f64>| v.iter().copied().collect::<Vec<f64>>();
            Some(JointTrajectoryPoint {
                positions: vec(traj.position(t)?),
                velocities: vec(traj.velocity(t)?),
                accelerations: vec(traj.acceleration(t)?),
                effort: Vec::new(),
                time_from_start: Duration::from_secs_f64(t - t0),
            })
        })
        .collect();
    JointTrajectory { header, joint_names: names.to_vec(), points }
}

/// The exact trajectory message.
pub fn bezier_trajectory(
    traj: &Trajectory,
    problem: &Problem,
    names: &[String],
    header: Header,
) -> BezierTrajectory {
    let t0 = traj.start_time();
    let segments = traj
        .segments
        .iter()
        .map(|s| BezierSegment {
            t_start: Duration::from_secs_f64(s.t_start - t0),
            duration: Duration::from_secs_f64(s.duration),
            dimension: s.curve.dim() as u32,
            control_points: s.curve.control_points.iter().copied().collect(),
            subgraph: problem.subgraphs.get(s.subgraph).map(|g| g.name.clone()).unwrap_or_default(),
            region: s.region as u32,
        })
        .collect();
    BezierTrajectory { header, joint_names: names.to_vec(), segments }
}

/// The answer to `req` when it is not planned: `code` (one of [`codes`]) and why.
pub fn error_response(req: &PlanTrajectoryRequest, code: i32, message: String) -> PlanTrajectoryResponse {
    PlanTrajectoryResponse {
        request_id: req.request_id.clone(),
        error_code: code,
        message,
        ..Default::default()
    }
}

/// The response to `req` for `result` (planned from `problem`).
pub fn response_for_result(
    req: &PlanTrajectoryRequest,
    result: &PlanResult,
    problem: &Problem,
    names: &[String],
    period_s: f64,
    header: Header,
) -> PlanTrajectoryResponse {
    let mut r = PlanTrajectoryResponse {
        request_id: req.request_id.clone(),
        planning_time: result.timing.total,
        ..Default::default()
    };
    let checked = result.check.as_ref().is_some_and(|c| c.passed);
    match (&result.trajectory, result.status) {
        (Some(traj), PlanStatus::Solved) if checked => {
            r.error_code = codes::SUCCESS;
            r.message = "solved".into();
            r.trajectory = joint_trajectory(traj, names, period_s, header.clone());
            r.bezier = bezier_trajectory(traj, problem, names, header);
            r.duration = Duration::from_secs_f64(traj.duration());
            r.cost = result.cost.unwrap_or(f64::NAN);
            r.region_path = result
                .path
                .iter()
                .map(|&(g, i)| {
                    format!("{}[{i}]", problem.subgraphs.get(g).map(|s| s.name.as_str()).unwrap_or("?"))
                })
                .collect();
        }
        (Some(_), PlanStatus::Solved) => {
            r.error_code = codes::INVALID_MOTION_PLAN;
            let why = result
                .check
                .as_ref()
                .and_then(|c| c.violations.first().map(|v| v.message.clone()))
                .unwrap_or_default();
            r.message = format!("the trajectory failed the checker: {why}");
        }
        (_, PlanStatus::TimeLimit) => {
            r.error_code = codes::TIMED_OUT;
            r.message = result.error.clone().unwrap_or_else(|| "time limit".into());
        }
        _ => {
            r.error_code = codes::PLANNING_FAILED;
            r.message = result.error.clone().unwrap_or_else(|| result.status.as_str().into());
        }
    }
    r
}
