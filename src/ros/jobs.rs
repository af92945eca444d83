//! The node's blocking work, run off the message loop: planning a request, and watching the
//! active trajectory after obstacle updates (check its clearance; replan the rest of it when
//! an obstacle comes within `min_distance`).

use super::config::{ObstacleSettings, ReplanFrom};
use super::joints::JointLimits;
use super::msgs::{error_codes, Header, JointState, PlanTrajectoryRequest, PlanTrajectoryResponse};
use super::regions::RegionSet;
use super::replan::{clearance_along, replan_request, ActivePlan, Clearance};
use super::request::{
    check_clearance, point_goals, problem_for_request_from, response_for_result, start_configuration,
    start_velocity, PlannerDefaults,
};
use super::response::error_response;
use crate::trajopt::RobotSetup;
use crate::trajopt::{plan, PlannerSettings, Problem, Trajectory};
use nalgebra::DVector;
use std::sync::Arc;
use std::time::Instant;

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
    let response = response_for_result(req, &result, problem, &ctx.limits.names, period, header);
    let trajectory = if response.error_code == error_codes::SUCCESS { result.trajectory } else { None };
    Planned { response, trajectory }
}

/// What watching the active trajectory found.
#[derive(Debug, Clone)]
pub enum Watch {
    /// No obstacle within `min_distance` from now on (clearance `None`: no obstacles).
    Clear(Option<Clearance>),
    /// Blocked and not replanned (replanning off, or the trajectory ends first).
    Blocked(Clearance, String),
    /// Blocked and replanned from trajectory time `from_s`.
    Replanned {
        /// The clearance that was found.
        clearance: Clearance,
        /// The replan's request.
        request: Box<PlanTrajectoryRequest>,
        /// Its result.
        planned: Box<Planned>,
        /// Trajectory time of the old plan where the new one starts (s).
        from_s: f64,
    },
}

/// A watched trajectory is blocked below this fraction of `min_distance`.
pub const WATCH_FRACTION: f64 = 0.95;

/// Checks `plan` against `setup` from `now` on and replans it if it comes closer than
/// [`WATCH_FRACTION`] · `min_distance` to an obstacle.
pub fn watch(
    plan: &ActivePlan,
    setup: Option<&Arc<RobotSetup>>,
    ctx: &PlanContext,
    settings: &ObstacleSettings,
    latest: Option<&JointState>,
    now: Instant,
) -> Watch {
    let Some(setup) = setup else { return Watch::Clear(None) };
    let elapsed = now.saturating_duration_since(plan.origin).as_secs_f64();
    // 5 % below min_distance: a trajectory planned to min_distance may dip that little
    // between its samples, and must not be replanned for it.
    let threshold = WATCH_FRACTION * settings.min_distance_m;
    let Some(c) = clearance_along(&plan.trajectory, setup, elapsed, settings.check_dt_s, threshold) else {
        return Watch::Clear(None);
    };
    let Some(hit) = c.first_below_s else { return Watch::Clear(Some(c)) };
    if !settings.replan {
        return Watch::Blocked(c, "replanning is off".into());
    }
    let from_s = elapsed + settings.latency_s;
    let state = match settings.replan_from {
        ReplanFrom::Trajectory => None,
        ReplanFrom::JointState => latest,
    };
    let Some(req) = replan_request(plan, from_s, state) else {
        return Watch::Blocked(
            c,
            format!("the trajectory ends before the replan could start at t = {from_s:.3} s"),
        );
    };
    let fail = |why: String| {
        let note = if hit < from_s {
            format!("{why} (the obstacle is reached at t = {hit:.3} s, before the replan's start)")
        } else {
            why
        };
        Watch::Blocked(c.clone(), note)
    };
    // The replan's request names its start: `latest` is not used.
    let problem = match build_problem(&req, ctx, None, Some(setup)) {
        Ok(p) => p,
        Err(r) => return fail(format!("no replan: {}", r.message)),
    };
    let planned = plan_problem(&req, &problem, ctx, Header::default());
    if planned.trajectory.is_none() {
        return fail(format!("replan failed: {}", planned.response.message));
    }
    Watch::Replanned { clearance: c, request: Box::new(req), planned: Box::new(planned), from_s }
}
