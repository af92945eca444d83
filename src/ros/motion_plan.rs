//! MoveIt's planning service, `moveit_msgs/srv/GetMotionPlan`, as a request of the node: a
//! `MotionPlanRequest` becomes a [`PlanTrajectoryRequest`] (joint constraints become a goal box,
//! a link's position and orientation constraints a configuration by inverse kinematics), and
//! the node's response becomes a `MotionPlanResponse`. What the node cannot honour is refused
//! with MoveIt's code and the field's name.

use super::joints::JointLimits;
use super::moveit_msgs::{
    Constraints, MotionPlanRequest, MotionPlanResponse, MoveItErrorCodes, RobotState, RobotTrajectory,
};
use super::msgs::{
    error_codes as codes, Duration, JointGoal, JointState, PlanTrajectoryRequest, PlanTrajectoryResponse,
};
use super::pose_goal::{pose_target, solve_pose};
use super::request::{reject, start_configuration, Rejection};
use crate::geometry::ConvexSet;
use crate::robot::RobotModel;
use nalgebra::Isometry3;

/// What a motion plan request is read against.
pub struct MotionContext<'a> {
    /// The planning group the node serves (an empty `group_name` also means it).
    pub group: &'a str,
    /// The robot's joints.
    pub limits: &'a JointLimits,
    /// The latest `/joint_states`.
    pub latest: Option<&'a JointState>,
    /// The robot model, for pose goals.
    pub model: Option<&'a RobotModel>,
    /// The regions (inverse kinematics keeps solutions inside them).
    pub regions: &'a [ConvexSet],
    /// A frame's pose in the base frame.
    pub to_base: &'a dyn Fn(&str) -> Option<Isometry3<f64>>,
}

/// The fields of `req` the node does not support, refused with MoveIt's code and the field.
fn unsupported(req: &MotionPlanRequest, group: &str) -> Result<(), Rejection> {
    if !req.group_name.is_empty() && req.group_name != group {
        return Err(reject(
            codes::INVALID_GROUP_NAME,
            format!("group_name: `{}` is not the planning group `{group}`", req.group_name),
        ));
    }
    let s = &req.start_state;
    if !s.multi_dof_joint_state.joint_names.is_empty() {
        return Err(reject(
            codes::INVALID_ROBOT_STATE,
            "start_state.multi_dof_joint_state: the robot has no multi-DOF joints",
        ));
    }
    if !s.attached_collision_objects.is_empty() {
        return Err(reject(
            codes::INVALID_ROBOT_STATE,
            "start_state.attached_collision_objects: not supported",
        ));
    }
    let planning = [
        (!req.path_constraints.is_empty(), "path_constraints"),
        (!req.trajectory_constraints.constraints.is_empty(), "trajectory_constraints"),
        (!req.reference_trajectories.is_empty(), "reference_trajectories"),
        (req.max_cartesian_speed != 0.0, "max_cartesian_speed"),
    ];
    if let Some((_, field)) = planning.iter().find(|(set, _)| *set) {
        return Err(reject(codes::PLANNING_FAILED, format!("{field}: not supported by gcs-planner")));
    }
    let t = req.allowed_planning_time;
    if !t.is_finite() || t < 0.0 {
        return Err(reject(
            codes::INVALID_GOAL_CONSTRAINTS,
            format!("allowed_planning_time = {t} is not ≥ 0"),
        ));
    }
    Ok(())
}

/// The start: the given joints over the latest joint state (as `move_group` applies a start
/// state to the current one); a state that names every joint is taken as it is.
fn start_state(s: &RobotState, ctx: &MotionContext) -> Result<JointState, Rejection> {
    let given = &s.joint_state;
    let complete = ctx.limits.names.iter().all(|n| given.name.contains(n));
    if given.name.is_empty() || (complete && !s.is_diff) {
        return Ok(given.clone());
    }
    let latest = ctx.latest.ok_or_else(|| {
        reject(codes::ROBOT_STATE_STALE, "start_state: partial or a diff, and no /joint_states received yet")
    })?;
    if given.position.len() != given.name.len() {
        return Err(reject(
            codes::INVALID_ROBOT_STATE,
            format!(
                "start_state.joint_state: {} names but {} positions",
                given.name.len(),
                given.position.len()
            ),
        ));
    }
    let mut merged = JointState { header: latest.header.clone(), ..JointState::default() };
    for n in &ctx.limits.names {
        let from =
            |st: &JointState| st.name.iter().position(|m| m == n).and_then(|i| st.position.get(i).copied());
        if let Some(p) = from(given).or_else(|| from(latest)) {
            merged.name.push(n.clone());
            merged.position.push(p);
        }
    }
    Ok(merged)
}

/// The goal box of joint constraints (a point when every joint is pinned exactly).
fn joint_goal(c: &Constraints, k: usize, limits: &JointLimits) -> Result<JointGoal, Rejection> {
    let (mut lower, mut upper) = (limits.lower.clone(), limits.upper.clone());
    let mut pinned = vec![false; limits.len()];
    for (i, j) in c.joint_constraints.iter().enumerate() {
        let f = format!("goal_constraints[{k}].joint_constraints[{i}]");
        let bad = |why: String| reject(codes::INVALID_GOAL_CONSTRAINTS, format!("{f}: {why}"));
        let idx = limits
            .index(&j.joint_name)
            .ok_or_else(|| bad(format!("joint_name `{}` is not a joint of the group", j.joint_name)))?;
        let values = [j.position, j.tolerance_above, j.tolerance_below];
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("{v} is not a finite number")));
        }
        if j.tolerance_above < 0.0 || j.tolerance_below < 0.0 {
            return Err(bad(format!("tolerances {} / {} must be ≥ 0", j.tolerance_above, j.tolerance_below)));
        }
        let (lo, hi) = (j.position - j.tolerance_below, j.position + j.tolerance_above);
        if lo > upper[idx] || hi < lower[idx] {
            return Err(bad(format!(
                "[{lo}, {hi}] is outside the joint's limits [{}, {}]",
                limits.lower[idx], limits.upper[idx]
            )));
        }
        lower[idx] = lower[idx].max(lo);
        upper[idx] = upper[idx].min(hi);
        pinned[idx] = j.tolerance_above == 0.0 && j.tolerance_below == 0.0;
    }
    if let Some(i) = (0..limits.len()).find(|&i| !lower[i].is_finite() || !upper[i].is_finite()) {
        return Err(reject(
            codes::INVALID_GOAL_CONSTRAINTS,
            format!(
                "goal_constraints[{k}]: the continuous joint `{}` needs a joint constraint",
                limits.names[i]
            ),
        ));
    }
    if pinned.iter().all(|&p| p) {
        return Ok(JointGoal { positions: lower, stop: true, ..JointGoal::default() });
    }
    Ok(JointGoal { lower, upper, stop: true, ..JointGoal::default() })
}

/// The node's request for `req` (goals in robot order), or why it cannot be planned.
pub fn plan_request(
    req: &MotionPlanRequest,
    ctx: &MotionContext,
) -> Result<PlanTrajectoryRequest, Rejection> {
    unsupported(req, ctx.group)?;
    let mut out = PlanTrajectoryRequest {
        request_id: "GetMotionPlan".into(),
        start: start_state(&req.start_state, ctx)?,
        joint_names: ctx.limits.names.clone(),
        velocity_scaling: req.max_velocity_scaling_factor,
        acceleration_scaling: req.max_acceleration_scaling_factor,
        allowed_planning_time: Duration::from_secs_f64(req.allowed_planning_time),
        ..PlanTrajectoryRequest::default()
    };
    let c = match req.goal_constraints.as_slice() {
        [c] => c,
        [] => return Err(reject(codes::INVALID_GOAL_CONSTRAINTS, "goal_constraints: empty")),
        many => {
            return Err(reject(
                codes::INVALID_GOAL_CONSTRAINTS,
                format!("goal_constraints: {} alternatives; one is supported", many.len()),
            ))
        }
    };
    if !c.visibility_constraints.is_empty() {
        return Err(reject(
            codes::INVALID_GOAL_CONSTRAINTS,
            "goal_constraints[0].visibility_constraints: not supported",
        ));
    }
    if c.is_empty() {
        return Err(reject(codes::INVALID_GOAL_CONSTRAINTS, "goal_constraints[0]: constrains nothing"));
    }
    let model = ctx.model;
    let pose = match model {
        Some(m) => pose_target(c, 0, m, ctx.to_base)?,
        None if c.position_constraints.is_empty() && c.orientation_constraints.is_empty() => None,
        None => {
            return Err(reject(
                codes::FAILURE,
                "goal_constraints[0]: a pose goal needs the robot model, not loaded yet",
            ))
        }
    };
    let goal = match (pose, model) {
        (Some(t), Some(m)) => {
            if !c.joint_constraints.is_empty() {
                return Err(reject(
                    codes::INVALID_GOAL_CONSTRAINTS,
                    "goal_constraints[0]: joint constraints together with a pose are not supported",
                ));
            }
            if m.coordinate_names() != ctx.limits.names {
                return Err(reject(
                    codes::FAILURE,
                    "the robot model's joints differ from the planned joints",
                ));
            }
            let q0 = start_configuration(&out, ctx.latest, ctx.limits)?;
            let link = c
                .position_constraints
                .first()
                .map_or_else(|| c.orientation_constraints[0].link_name.as_str(), |p| p.link_name.as_str());
            let q = solve_pose(&t, m, &q0, ctx.regions, link)?;
            JointGoal { positions: q.as_slice().to_vec(), stop: true, ..JointGoal::default() }
        }
        _ => joint_goal(c, 0, ctx.limits)?,
    };
    out.goals = vec![goal];
    Ok(out)
}

/// MoveIt's response for the node's `resp` in planning group `group`.
pub fn motion_response(resp: &PlanTrajectoryResponse, group: &str) -> MotionPlanResponse {
    let t = &resp.trajectory;
    MotionPlanResponse {
        trajectory_start: RobotState { joint_state: t.start_state(), ..RobotState::default() },
        group_name: group.to_string(),
        trajectory: RobotTrajectory { joint_trajectory: t.clone(), ..RobotTrajectory::default() },
        planning_time: resp.planning_time,
        error_code: MoveItErrorCodes {
            val: resp.error_code,
            message: resp.message.clone(),
            source: "gcs_planner".into(),
        },
    }
}

/// MoveIt's response refusing a request.
pub fn refusal(r: &Rejection, group: &str) -> MotionPlanResponse {
    MotionPlanResponse {
        group_name: group.to_string(),
        error_code: MoveItErrorCodes {
            val: r.code,
            message: r.message.clone(),
            source: "gcs_planner".into(),
        },
        ..MotionPlanResponse::default()
    }
}

#[cfg(test)]
mod tests;
