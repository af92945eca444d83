//! Watching the active trajectory after obstacle updates: check its clearance from now on;
//! when an obstacle comes within `min_distance`, replan the spans it blocks in time for the
//! replan's start, or else stop along the path before the obstacle (no ROS I/O here).

use super::config::{ObstacleSettings, ReplanFrom};
use super::jobs::{build_problem, clearance_failure, PlanContext, Planned, CLEARANCE_DT_S};
use super::msgs::{error_codes, Header, JointState, JointTrajectory, PlanTrajectoryRequest};
use super::regions::RegionSet;
use super::repair::{corridor, span_request, spans, splice, Span};
use super::replan::{clearance_along, replan_request, ActivePlan, Clearance};
use super::response::{joint_trajectory, response_for_result};
use crate::retime::{stop_along, stop_exists, Stop, StopError};
use crate::trajopt::check::check_trajectory;
use crate::trajopt::{
    self as trajopt, PlanResult, PlanStatus, PlannerSettings, Refinement, RobotSetup, Timing, Trajectory,
};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What watching the active trajectory found.
#[derive(Debug, Clone)]
pub enum Watch {
    /// No obstacle within `min_distance` from now on (clearance `None`: no obstacles).
    Clear(Option<Clearance>),
    /// Blocked, and neither replanned nor stopped (replanning off, or no stop in time).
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
    /// Blocked with no replan in time: a stop along the path from trajectory time `from_s`,
    /// at rest before the obstacle.
    Stopped {
        /// The clearance that was found.
        clearance: Clearance,
        /// The stop, from time 0 (at the old trajectory's `from_s`).
        trajectory: Trajectory,
        /// Its message.
        message: Box<JointTrajectory>,
        /// Trajectory time of the old plan where the stop starts (s).
        from_s: f64,
        /// Old trajectory time where the robot is at rest (s).
        rest_at_s: f64,
        /// Why there was no replan.
        why: String,
    },
}

/// A watched trajectory is blocked below this fraction of `min_distance`.
pub const WATCH_FRACTION: f64 = 0.95;

/// A replan must be ready this long before its start (s): the time to publish it.
pub const PUBLISH_MARGIN_S: f64 = 0.02;

/// A replan gives way this long before the start of the stop that would replace it (s): the
/// time a planner stage may overrun its limit.
pub const STOP_RESERVE_S: f64 = 0.1;

/// Checks `plan` against `setup` from `now` on; when it comes closer than [`WATCH_FRACTION`] ·
/// `min_distance`, replans the blocked spans from its state `latency_s` ahead, or stops.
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
    // The stop is ready before the replan starts: a replan that fails, or is not ready by the
    // latest start of a stop, gives way to it.
    let stop = latest_stop(plan, setup, ctx, settings, elapsed, (hit > from_s).then_some(from_s), hit);
    let what = plan.trajectory.position(hit).and_then(|q| setup.closest(q.as_slice()));
    let what = what.map_or_else(|| "an obstacle".into(), |c| format!("`{}` (by `{}`)", c.names.1, c.names.0));
    let why = if hit <= from_s {
        format!("{what} is reached at t = {hit:.3} s, before a replan could start at t = {from_s:.3} s")
    } else {
        let state = match settings.replan_from {
            ReplanFrom::Trajectory => None,
            ReplanFrom::JointState => latest,
        };
        // Published before the robot reaches from_s, or the stop's start.
        let until_s = stop.as_ref().map_or(from_s, |(t, _)| (t - STOP_RESERVE_S).min(from_s));
        let deadline = plan.origin + Duration::from_secs_f64((until_s - PUBLISH_MARGIN_S).max(0.0));
        match replan(plan, setup, ctx, settings, from_s, state, deadline) {
            Ok((request, planned)) => return Watch::Replanned { clearance: c, request, planned, from_s },
            Err(why) => why,
        }
    };
    // A replan that overran its deadline leaves the stop's start too close: stop later instead.
    let now_s = plan.origin.elapsed().as_secs_f64();
    let stop = match stop {
        Ok((t, _)) if now_s > t - PUBLISH_MARGIN_S => {
            latest_stop(plan, setup, ctx, settings, now_s, Some(hit), hit)
        }
        other => other,
    };
    match stop {
        Ok((from_s, s)) => {
            let l = &ctx.limits;
            let message = joint_trajectory(&s.trajectory, &l.names, ctx.period_s, Header::default());
            Watch::Stopped {
                clearance: c,
                trajectory: s.trajectory,
                message: Box::new(message),
                from_s,
                rest_at_s: s.rest_at_s,
                why,
            }
        }
        Err(e) => Watch::Blocked(c, format!("{why}; {e}")),
    }
}

/// Replans the spans of `plan` from `from_s` whose clearance dips, each first in its corridor
/// and then among all regions, by `deadline`; the joined trajectory passes the checker of the
/// whole replan and keeps `min_distance` at 1 ms samples.
fn replan(
    plan: &ActivePlan,
    setup: &Arc<RobotSetup>,
    ctx: &PlanContext,
    settings: &ObstacleSettings,
    from_s: f64,
    state: Option<&JointState>,
    deadline: Instant,
) -> Result<(Box<PlanTrajectoryRequest>, Box<Planned>), String> {
    let t_start = Instant::now();
    let request = replan_request(plan, from_s, state)
        .ok_or_else(|| format!("the trajectory ends before the replan could start at t = {from_s:.3} s"))?;
    let all = spans(plan, from_s);
    let threshold = WATCH_FRACTION * settings.min_distance_m;
    let mut replaced = Vec::with_capacity(all.len());
    for (k, span) in all.iter().enumerate() {
        let window = plan.trajectory.window(span.t0_s, span.t1_s);
        let from_state = k == 0 && state.is_some();
        let blocked = from_state
            || clearance_along(&window, setup, span.t0_s, settings.check_dt_s, threshold)
                .is_some_and(|c| c.first_below_s.is_some());
        if !blocked {
            replaced.push(None);
            continue;
        }
        let req = span_request(plan, span, if from_state { state } else { None });
        replaced.push(Some(replan_span(plan, span, &req, setup, ctx, deadline)?));
    }
    let traj = splice(plan, &all, &replaced);
    let problem =
        build_problem(&request, ctx, None, Some(setup)).map_err(|r| format!("no replan: {}", r.message))?;
    let result = PlanResult {
        status: PlanStatus::Solved,
        error: None,
        check: Some(check_trajectory(&problem, &traj)),
        path: traj.segments.iter().map(|s| (s.subgraph, s.region)).collect(),
        timing: Timing { total: t_start.elapsed().as_secs_f64(), ..Timing::default() },
        trajectory: Some(traj.clone()),
        ..PlanResult::failure(PlanStatus::Solved, "")
    };
    let period = ctx.period_s.max(traj.duration() / ctx.max_points as f64);
    let mut response =
        response_for_result(&request, &result, &problem, &ctx.limits.names, period, Header::default());
    if response.error_code != error_codes::SUCCESS {
        return Err(format!("replan failed: {}", response.message));
    }
    if let Some(why) = clearance_failure(&traj, setup, ctx.min_distance_m) {
        return Err(format!("replan failed: {why}"));
    }
    if Instant::now() > deadline {
        return Err(format!("the replan took {:.3} s, past its start", t_start.elapsed().as_secs_f64()));
    }
    response.planning_time = t_start.elapsed().as_secs_f64();
    Ok((Box::new(request), Box::new(Planned { response, trajectory: Some(traj) })))
}

/// The share of the time left that the attempt in a span's corridor may use.
const CORRIDOR_SHARE: f64 = 0.6;

/// Plans one span on its own (fast refinement), first among the regions of its old segments,
/// then among all regions; its trajectory with the node's region indices, from time 0.
fn replan_span(
    plan: &ActivePlan,
    span: &Span,
    req: &PlanTrajectoryRequest,
    setup: &Arc<RobotSetup>,
    ctx: &PlanContext,
    deadline: Instant,
) -> Result<Trajectory, String> {
    let near = corridor(plan, span);
    let mut last = String::new();
    for regions in [Some(near), None] {
        let left = deadline.saturating_duration_since(Instant::now()).as_secs_f64();
        // The corridor leaves time for the attempt among all regions.
        let limit = if regions.is_some() { CORRIDOR_SHARE * left } else { left };
        if left <= 0.0 {
            return Err(format!("no replan in time for its start ({last})"));
        }
        let mut sub = ctx.clone();
        if let Some(keep) = &regions {
            sub.regions = Arc::new(subset(&ctx.regions, keep));
        }
        let problem =
            build_problem(req, &sub, None, Some(setup)).map_err(|r| format!("no replan: {}", r.message))?;
        let settings = PlannerSettings {
            time_limit_s: Some(limit),
            refinement: Refinement::Fast,
            speculate: false,
            ..PlannerSettings::default()
        };
        let result = trajopt::plan(&problem, &settings);
        let passed = result.status == PlanStatus::Solved && result.check.as_ref().is_some_and(|c| c.passed);
        // A span that dips below min_distance between the checker's samples goes on to the
        // next attempt rather than failing the replan.
        let dips = match &result.trajectory {
            Some(t) if passed => clearance_failure(t, setup, ctx.min_distance_m),
            _ => None,
        };
        match result.trajectory {
            Some(_) if dips.is_some() => last = dips.unwrap_or_default(),
            Some(mut t) if passed => {
                if let Some(keep) = &regions {
                    for seg in &mut t.segments {
                        seg.region = keep.get(seg.region).copied().unwrap_or(seg.region);
                    }
                }
                return Ok(t);
            }
            _ => {
                last = match (&result.error, &result.check) {
                    (Some(e), _) => e.clone(),
                    (None, Some(c)) => format!("the checker refused it: {}", c.summary()),
                    (None, None) => result.status.as_str().into(),
                }
            }
        }
    }
    Err(format!("replan failed: {last}"))
}

/// The regions `keep` of `set`, in that order.
fn subset(set: &RegionSet, keep: &[usize]) -> RegionSet {
    RegionSet {
        joint_order: set.joint_order.clone(),
        names: keep.iter().filter_map(|&i| set.names.get(i).cloned()).collect(),
        regions: keep.iter().filter_map(|&i| set.regions.get(i).cloned()).collect(),
    }
}

/// Bisection steps for the latest start of a stop.
const STOP_BISECTIONS: usize = 8;

/// A stop along `plan`'s path, at rest before the first point within `min_distance` at 1 ms
/// samples (which is at or before `hit_s`), that starts `stop_latency_s` ahead of `elapsed_s`,
/// or as late as it can by `until_s` when given: its start (old trajectory time, s) and the stop.
fn latest_stop(
    plan: &ActivePlan,
    setup: &Arc<RobotSetup>,
    ctx: &PlanContext,
    settings: &ObstacleSettings,
    elapsed_s: f64,
    until_s: Option<f64>,
    hit_s: f64,
) -> Result<(f64, Stop), StopError> {
    let dt = CLEARANCE_DT_S;
    let ahead = plan.trajectory.window(elapsed_s, hit_s);
    let first = clearance_along(&ahead, setup, elapsed_s, dt, settings.min_distance_m)
        .and_then(|c| c.first_below_s)
        .unwrap_or(hit_s);
    let l = &ctx.limits;
    let before = first - dt;
    let make =
        |t0: f64| stop_along(&plan.trajectory, t0, before, &l.velocity, &l.acceleration).map(|s| (t0, s));
    let lo = elapsed_s + settings.stop_latency_s;
    let Some(until_s) = until_s else { return make(lo) };
    let exists = |t0: f64| stop_exists(&plan.trajectory, t0, before, &l.velocity, &l.acceleration);
    let hi = until_s.min(before);
    if hi > lo && exists(hi).is_ok() {
        return make(hi);
    }
    exists(lo)?;
    let (mut a, mut b) = (lo, hi);
    for _ in 0..STOP_BISECTIONS {
        if b <= a {
            break;
        }
        let m = 0.5 * (a + b);
        match exists(m) {
            Ok(()) => a = m,
            Err(_) => b = m,
        }
    }
    make(a)
}
