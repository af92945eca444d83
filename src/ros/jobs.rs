//! The node's blocking work of planning a request, run off the message loop: the problem of a
//! request, its plan and response, and the clearance rule every trajectory with obstacles
//! meets (`min_distance` at 1 ms samples).

use super::joints::JointLimits;
use super::msgs::{error_codes, Header, JointState, PlanTrajectoryRequest, PlanTrajectoryResponse};
use super::regions::RegionSet;
use super::replan::clearance_along;
use super::request::{
    check_clearance, point_goals, problem_for_request_from, response_for_result, start_configuration,
    start_velocity, PlannerDefaults,
};
use super::response::error_response;
use crate::trajopt::RobotSetup;
use crate::trajopt::{plan, PlannerSettings, Problem, Trajectory};
use nalgebra::DVector;
use std::sync::Arc;

/// What planning needs besides the request.
#[derive(Debug, Clone)]
pub struct PlanContext {
    /// The robot's joints.
    pub limits: JointLimits,
    /// The region graph.
    pub regions: Arc<RegionSet>,
    /// Planner defaults.
    pub defaults: PlannerDefaults,
    /// Sampling period of trajectory messages (s) and their most points.
    pub period_s: f64,
    /// Most points of a trajectory message.
    pub max_points: usize,
    /// The clearance (m) a trajectory among reported obstacles keeps at 1 ms samples
    /// (`obstacles.min_distance_m`).
    pub min_distance_m: f64,
    /// The robot among every obstacle, which trajectories are checked against (the problem's
    /// rows may leave out obstacles that the regions learned).
    pub checked: Option<Arc<RobotSetup>>,
}

/// Trajectories among obstacles keep `min_distance_m` at samples this far apart (s).
pub const CLEARANCE_DT_S: f64 = 1e-3;

/// Why `traj` fails the clearance rule: closer than `min_distance_m` to an obstacle of `setup`
/// at some 1 ms sample; `None` when it keeps it.
pub fn clearance_failure(traj: &Trajectory, setup: &RobotSetup, min_distance_m: f64) -> Option<String> {
    let c = clearance_along(traj, setup, traj.start_time(), CLEARANCE_DT_S, min_distance_m)?;
    c.first_below_s?;
    Some(format!(
        "it comes within {:.4} m of an obstacle at t = {:.3} s, closer than min_distance {min_distance_m} m at 1 ms samples",
        c.min_m, c.at_s
    ))
}

/// The problem of `req` from the start it names (or `latest`), with the robot among the
/// reported obstacles; the response when it cannot be planned.
pub fn build_problem(
    req: &PlanTrajectoryRequest,
    ctx: &PlanContext,
    latest: Option<&JointState>,
    setup: Option<&Arc<RobotSetup>>,
) -> Result<Problem, Box<PlanTrajectoryResponse>> {
    let fail = |code: i32, message: String| Box::new(error_response(req, code, message));
    let limits = &ctx.limits;
    let q0 = start_configuration(req, latest, limits).map_err(|r| fail(r.code, r.message))?;
    let v0 = start_velocity(req, latest, limits).map_err(|r| fail(r.code, r.message))?;
    let mut problem =
        problem_for_request_from(req, &q0, v0.as_ref(), limits, &ctx.regions.regions, &ctx.defaults)
            .map_err(|r| fail(r.code, r.message))?;
    problem.robot = setup.cloned();
    check_clearance(&problem).map_err(|r| fail(r.code, r.message))?;
    Ok(problem)
}

/// The start and point goals of `req` that no region of `ctx` holds (growth candidates).
pub fn outside_points(
    req: &PlanTrajectoryRequest,
    ctx: &PlanContext,
    latest: Option<&JointState>,
) -> Vec<DVector<f64>> {
    let mut points: Vec<DVector<f64>> = start_configuration(req, latest, &ctx.limits).into_iter().collect();
    points.extend(point_goals(req, &ctx.limits).unwrap_or_default());
    points.retain(|q| !ctx.regions.regions.iter().any(|r| r.contains(q, 1e-9)));
    points
}

/// A planned request: the response and the exact trajectory when solved.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The response.
    pub response: PlanTrajectoryResponse,
    /// The trajectory (only with `SUCCESS`).
    pub trajectory: Option<Trajectory>,
}

/// Plans `problem` (built from `req`) and makes the response.
pub fn plan_problem(
    req: &PlanTrajectoryRequest,
    problem: &Problem,
    ctx: &PlanContext,
    header: Header,
) -> Planned {
    let result = plan(problem, &PlannerSettings::default());
    // Keep messages under 64 KiB (see `trajectory_max_points`).
    let duration = result.trajectory.as_ref().map_or(0.0, |t| t.duration());
    let period = ctx.period_s.max(duration / ctx.max_points as f64);
    let mut response = response_for_result(req, &result, problem, &ctx.limits.names, period, header);
    let too_close = match (&result.trajectory, ctx.checked.as_ref().or(problem.robot.as_ref())) {
        (Some(t), Some(setup)) if response.error_code == error_codes::SUCCESS => {
            clearance_failure(t, setup, ctx.min_distance_m)
        }
        _ => None,
    };
    if let Some(why) = too_close {
        response = error_response(
            req,
            error_codes::INVALID_MOTION_PLAN,
            format!("the trajectory failed the check: {why}"),
        );
    }
    let trajectory = if response.error_code == error_codes::SUCCESS { result.trajectory } else { None };
    Planned { response, trajectory }
}

/// Plans `problem`; when that fails and there is a `fallback` (the request on the configured
/// regions with rows to every obstacle), plans the fallback. The planning time reported is
/// the sum; true when the fallback was planned.
pub fn plan_or_fall_back(
    req: &PlanTrajectoryRequest,
    problem: &Problem,
    fallback: Option<&Problem>,
    ctx: &PlanContext,
    header: Header,
) -> (Planned, bool) {
    let first = plan_problem(req, problem, ctx, header.clone());
    let Some(fallback) = fallback.filter(|_| first.trajectory.is_none()) else {
        return (first, false);
    };
    tracing::info!(
        request = req.request_id.as_str(),
        "the plan on the learned regions failed ({}); planning on the configured ones",
        first.response.message
    );
    let mut second = plan_problem(req, fallback, ctx, header);
    second.response.planning_time += first.response.planning_time;
    (second, true)
}
