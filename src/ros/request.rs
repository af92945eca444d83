//! A plan request as a planning problem: the translation of `gcs_planner_msgs/srv/PlanTrajectory`
//! requests to the library (no ROS I/O here; the way back is [`super::response`]).
//!
//! Goals become a hierarchical problem: a point subgraph for the start, one subgraph per leg
//! (every region, the robot's velocity and acceleration limits, C^k continuity), connections
//! through each waypoint (a point or box subspace; zero velocity and acceleration where the
//! goal says `stop`, C^k continuity otherwise) and a target subgraph for the final goal.

use super::joints::JointLimits;
use super::msgs::{error_codes as codes, JointGoal, JointState, PlanTrajectoryRequest};
use crate::geometry::{AxisBox, ConvexSet};
use crate::trajopt::{
    Bounds, Connection, CostWeights, DerivativeBound, EdgeRule, Problem, SolverOptions, Subgraph,
};
use nalgebra::DVector;

pub use super::response::{bezier_trajectory, joint_trajectory, response_for_result};

/// Planner defaults of the node (units: s, rad).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerDefaults {
    /// Bézier order of the segments.
    pub order: usize,
    /// Shortest and longest segment, seconds.
    pub h_min: f64,
    /// Longest segment, seconds.
    pub h_max: f64,
    /// C^k continuity inside legs and through waypoints that do not stop.
    pub continuity_order: usize,
    /// Weight of the duration (1/s).
    pub time_weight: f64,
    /// Weight of the path length (1/rad).
    pub path_length_weight: f64,
    /// Weight of the regularization of the derivative `smoothness_order`.
    pub smoothness_weight: f64,
    /// The derivative the smoothness weight regularizes (e.g. 3: jerk).
    pub smoothness_order: usize,
    /// Planning budget when the request gives none, seconds.
    pub time_limit_s: f64,
    /// Solver options (rounding, relaxation); `nonlinear` is set by the node.
    pub solver: SolverOptions,
}

impl Default for PlannerDefaults {
    fn default() -> Self {
        Self {
            order: 5,
            h_min: 1e-3,
            h_max: 20.0,
            continuity_order: 2,
            time_weight: 1.0,
            path_length_weight: 1.0,
            smoothness_weight: 0.0,
            smoothness_order: 3,
            time_limit_s: 30.0,
            // Two rounds of local search: on a large graph, such as a tour passing its waypoints
            // without stopping, they find markedly cheaper paths for moderately more time.
            solver: SolverOptions { nonlinear: true, local_search: 2, ..SolverOptions::default() },
        }
    }
}

/// A request the node answers without planning: the error code and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// One of [`codes`].
    pub code: i32,
    /// One line: the field, the value, why.
    pub message: String,
}

/// A rejection with `code` and `message`.
pub(super) fn reject(code: i32, message: impl Into<String>) -> Rejection {
    Rejection { code, message: message.into() }
}

/// For each of the request's vector positions, the robot joint it is (request order given
/// by `names`, empty = the robot's order).
fn joint_order(
    names: &[String],
    limits: &JointLimits,
    what: &str,
    code: i32,
) -> Result<Vec<usize>, Rejection> {
    if names.is_empty() {
        return Ok((0..limits.len()).collect());
    }
    if names.len() != limits.len() {
        return Err(reject(
            code,
            format!("{what}: {} joint names for a robot of {} joints", names.len(), limits.len()),
        ));
    }
    let mut seen = vec![false; limits.len()];
    names
        .iter()
        .map(|n| {
            let i = limits.index(n).ok_or_else(|| reject(code, format!("{what}: unknown joint `{n}`")))?;
            if std::mem::replace(&mut seen[i], true) {
                return Err(reject(code, format!("{what}: joint `{n}` given twice")));
            }
            Ok(i)
        })
        .collect()
}

/// A vector of the request in robot order.
fn reorder(values: &[f64], order: &[usize], what: &str, code: i32) -> Result<DVector<f64>, Rejection> {
    if values.len() != order.len() {
        return Err(reject(code, format!("{what}: {} values for {} joints", values.len(), order.len())));
    }
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(reject(code, format!("{what}[{i}] = {v} is not a finite number")));
    }
    let mut out = DVector::zeros(order.len());
    for (k, &i) in order.iter().enumerate() {
        out[i] = values[k];
    }
    Ok(out)
}

/// The start configuration: the request's `start` if it names joints, else `latest`.
pub fn start_configuration(
    req: &PlanTrajectoryRequest,
    latest: Option<&JointState>,
    limits: &JointLimits,
) -> Result<DVector<f64>, Rejection> {
    let state = if req.start.name.is_empty() {
        latest.ok_or_else(|| {
            reject(codes::ROBOT_STATE_STALE, "start: empty and no /joint_states received yet")
        })?
    } else {
        &req.start
    };
    // Joint states may carry more joints than the robot's (e.g. a gripper): pick ours.
    let mut q = DVector::from_element(limits.len(), f64::NAN);
    if state.position.len() != state.name.len() {
        return Err(reject(
            codes::INVALID_ROBOT_STATE,
            format!("start: {} names but {} positions", state.name.len(), state.position.len()),
        ));
    }
    for (n, &p) in state.name.iter().zip(&state.position) {
        if let Some(i) = limits.index(n) {
            if !p.is_finite() {
                return Err(reject(codes::INVALID_ROBOT_STATE, format!("start: position of `{n}` is {p}")));
            }
            q[i] = p;
        }
    }
    if let Some(i) = (0..limits.len()).find(|&i| q[i].is_nan()) {
        return Err(reject(
            codes::INVALID_ROBOT_STATE,
            format!("start: no position for joint `{}`", limits.names[i]),
        ));
    }
    Ok(q)
}

/// Start velocities below this (rad/s) in every joint are a start at rest.
pub const AT_REST: f64 = 1e-9;

/// The start velocity (rad/s, robot order) of the state [`start_configuration`] uses: `None`
/// when it gives none or all are below [`AT_REST`] (the start is at rest).
pub fn start_velocity(
    req: &PlanTrajectoryRequest,
    latest: Option<&JointState>,
    limits: &JointLimits,
) -> Result<Option<DVector<f64>>, Rejection> {
    let state = if req.start.name.is_empty() { latest } else { Some(&req.start) };
    let Some(state) = state.filter(|s| !s.velocity.is_empty()) else { return Ok(None) };
    if state.velocity.len() != state.name.len() {
        return Err(reject(
            codes::INVALID_ROBOT_STATE,
            format!("start: {} names but {} velocities", state.name.len(), state.velocity.len()),
        ));
    }
    let mut v = DVector::zeros(limits.len());
    for (n, &x) in state.name.iter().zip(&state.velocity) {
        if let Some(i) = limits.index(n) {
            if !x.is_finite() {
                return Err(reject(codes::INVALID_ROBOT_STATE, format!("start: velocity of `{n}` is {x}")));
            }
            v[i] = x;
        }
    }
    Ok((v.amax() > AT_REST).then_some(v))
}

/// With minimum-distance constraints, the start and every point goal of `problem` must keep
/// `min_distance` from the obstacles of its robot (they could not be planned otherwise): the
/// first that does not, as a rejection naming the pair.
pub fn check_clearance(problem: &Problem) -> Result<(), Rejection> {
    let Some(robot) = &problem.robot else { return Ok(()) };
    let Some(d_min) = robot.min_distance else { return Ok(()) };
    let points = problem.subgraphs.iter().enumerate().filter_map(|(i, g)| match g.regions.as_slice() {
        [ConvexSet::Point(p)] if g.order == 0 => Some((i, p)),
        _ => None,
    });
    for (i, q) in points {
        let Some(d) = robot.closest(q.as_slice()).filter(|d| d.distance < d_min) else { continue };
        let (a, b) = d.names;
        let (code, what) = if i == problem.source {
            (codes::START_STATE_INVALID, "start".to_string())
        } else {
            (codes::GOAL_STATE_INVALID, format!("goal `{}`", problem.subgraphs[i].name))
        };
        return Err(reject(
            code,
            format!("{what}: {a} is {:.4} m from {b}, closer than the {d_min:.4} m planned to", d.distance),
        ));
    }
    Ok(())
}

/// The goals of `req` given as positions, in robot order (boxes left out).
pub fn point_goals(
    req: &PlanTrajectoryRequest,
    limits: &JointLimits,
) -> Result<Vec<DVector<f64>>, Rejection> {
    let order = joint_order(&req.joint_names, limits, "joint_names", codes::INVALID_GOAL_CONSTRAINTS)?;
    let mut out = Vec::new();
    for (k, g) in req.goals.iter().enumerate() {
        if let ConvexSet::Point(p) = goal_set(g, k, &order)? {
            out.push(p);
        }
    }
    Ok(out)
}

/// A goal as a convex set in robot order.
fn goal_set(g: &JointGoal, k: usize, order: &[usize]) -> Result<ConvexSet, Rejection> {
    let code = codes::INVALID_GOAL_CONSTRAINTS;
    let what = |f: &str| format!("goals[{k}].{f}");
    match (g.positions.is_empty(), g.lower.is_empty() && g.upper.is_empty()) {
        (false, true) => Ok(ConvexSet::Point(reorder(&g.positions, order, &what("positions"), code)?)),
        (true, false) => {
            let lb = reorder(&g.lower, order, &what("lower"), code)?;
            let ub = reorder(&g.upper, order, &what("upper"), code)?;
            if let Some(i) = (0..lb.len()).find(|&i| lb[i] > ub[i]) {
                return Err(reject(
                    code,
                    format!("{}: lower {} > upper {} at joint {i}", what("box"), lb[i], ub[i]),
                ));
            }
            AxisBox::new(lb, ub)
                .map(ConvexSet::Box)
                .map_err(|e| reject(code, format!("{}: {e}", what("box"))))
        }
        (false, false) => Err(reject(code, format!("goals[{k}]: both positions and a box given"))),
        (true, true) => Err(reject(code, format!("goals[{k}]: neither positions nor a box"))),
    }
}

/// A scaling factor in (0, 1]; 0 means 1.
fn scaling(v: f64, what: &str) -> Result<f64, Rejection> {
    match v {
        0.0 => Ok(1.0),
        v if v > 0.0 && v <= 1.0 => Ok(v),
        v => Err(reject(codes::INVALID_GOAL_CONSTRAINTS, format!("{what} = {v} is not in (0, 1]"))),
    }
}

/// A weight as requested: 0 (a field left unset) means `default`, a negative value switches the
/// cost off (weight 0), a positive one is the weight.
fn weight(v: f64, default: f64, what: &str) -> Result<f64, Rejection> {
    if !v.is_finite() {
        return Err(reject(codes::INVALID_GOAL_CONSTRAINTS, format!("{what} = {v} is not a finite number")));
    }
    Ok(if v == 0.0 { default } else { v.max(0.0) })
}

/// The planning problem of `req` from configuration `start` (at rest) among `regions`.
pub fn problem_for_request(
    req: &PlanTrajectoryRequest,
    start: &DVector<f64>,
    limits: &JointLimits,
    regions: &[ConvexSet],
    d: &PlannerDefaults,
) -> Result<Problem, Rejection> {
    problem_for_request_from(req, start, None, limits, regions, d)
}

/// [`problem_for_request`] from a moving start: the trajectory leaves `start` with velocity
/// `start_velocity` (rad/s; `None`: at rest). Acceleration at the start is left free.
pub fn problem_for_request_from(
    req: &PlanTrajectoryRequest,
    start: &DVector<f64>,
    start_velocity: Option<&DVector<f64>>,
    limits: &JointLimits,
    regions: &[ConvexSet],
    d: &PlannerDefaults,
) -> Result<Problem, Rejection> {
    let n = limits.len();
    if req.goals.is_empty() {
        return Err(reject(codes::INVALID_GOAL_CONSTRAINTS, "goals: empty"));
    }
    let order = joint_order(&req.joint_names, limits, "joint_names", codes::INVALID_GOAL_CONSTRAINTS)?;
    let goals: Vec<ConvexSet> =
        req.goals.iter().enumerate().map(|(k, g)| goal_set(g, k, &order)).collect::<Result<_, _>>()?;
    let inside = |x: &DVector<f64>| regions.iter().any(|r| r.contains(x, 1e-9));
    if !inside(start) {
        return Err(reject(codes::START_STATE_INVALID, "start: outside every region of the region graph"));
    }
    for (k, g) in goals.iter().enumerate() {
        if let ConvexSet::Point(p) = g {
            if !inside(p) {
                return Err(reject(codes::GOAL_STATE_INVALID, format!("goals[{k}]: outside every region")));
            }
        }
    }
    let (vs, a_s) = (
        scaling(req.velocity_scaling, "velocity_scaling")?,
        scaling(req.acceleration_scaling, "acceleration_scaling")?,
    );
    let costs = CostWeights {
        time: weight(req.time_weight, d.time_weight, "time_weight")?,
        path_length: weight(req.path_length_weight, d.path_length_weight, "path_length_weight")?,
        derivative_regularization: {
            let w = weight(req.smoothness_weight, d.smoothness_weight, "smoothness_weight")?;
            if w > 0.0 {
                vec![(d.smoothness_order, w)]
            } else {
                Vec::new()
            }
        },
    };
    let v = DVector::from_iterator(n, limits.velocity.iter().map(|v| v * vs));
    if let Some(v0) = start_velocity {
        if v0.len() != n {
            return Err(reject(
                codes::INVALID_ROBOT_STATE,
                format!("start: {} velocities for {n} joints", v0.len()),
            ));
        }
        if let Some(i) = (0..n).find(|&i| v0[i].abs() > v[i]) {
            return Err(reject(
                codes::INVALID_ROBOT_STATE,
                format!(
                    "start: velocity {} of `{}` exceeds the (scaled) limit {}",
                    v0[i], limits.names[i], v[i]
                ),
            ));
        }
    }
    let acc: Vec<f64> = limits.acceleration.iter().map(|a| a * a_s).collect();
    let derivative_bounds = if acc.iter().all(|a| a.is_finite()) {
        vec![DerivativeBound { order: 2, bounds: Bounds::symmetric(DVector::from_vec(acc)), h0: 1.0 }]
    } else {
        Vec::new()
    };
    let point = |name: String, set: ConvexSet| Subgraph {
        name,
        order: 0,
        h_min: 0.0,
        h_max: 0.0,
        regions: vec![set],
        edges: EdgeRule::Intersecting,
        costs: CostWeights::default(),
        velocity_bounds: None,
        derivative_bounds: Vec::new(),
        continuity_order: 0,
    };
    let mut subgraphs = vec![point("start".into(), ConvexSet::Point(start.clone()))];
    let mut connections = Vec::new();
    let last = goals.len() - 1;
    for (k, g) in goals.iter().enumerate() {
        subgraphs.push(Subgraph {
            name: format!("leg{}", k + 1),
            order: d.order,
            h_min: d.h_min,
            h_max: d.h_max,
            regions: regions.to_vec(),
            edges: EdgeRule::Intersecting,
            costs: costs.clone(),
            velocity_bounds: Some(Bounds::symmetric(v.clone())),
            derivative_bounds: derivative_bounds.clone(),
            continuity_order: d.continuity_order,
        });
        let leg = subgraphs.len() - 1;
        let from = if k == 0 { 0 } else { leg - 1 };
        let moving_start = k == 0 && start_velocity.is_some();
        let stops_before = (k == 0 && !moving_start) || (k > 0 && req.goals[k - 1].stop);
        let zero = if stops_before { 2 } else { 0 };
        connections.push(Connection {
            from,
            to: leg,
            zero_derivatives: zero,
            subspace: if k == 0 { None } else { Some(goals[k - 1].clone()) },
            // The start velocity, exactly (r'(0) = h·v0 is linear in the control points and h).
            velocity_bounds: start_velocity
                .filter(|_| k == 0)
                .map(|v0| Bounds { lb: v0.clone(), ub: v0.clone() }),
            continuity_order: if stops_before || k == 0 { 0 } else { d.continuity_order },
        });
        if k == last {
            subgraphs.push(point("goal".into(), g.clone()));
            connections.push(Connection {
                from: leg,
                to: leg + 1,
                zero_derivatives: 2,
                subspace: None,
                velocity_bounds: None,
                continuity_order: 0,
            });
        }
    }
    let target = subgraphs.len() - 1;
    let time_limit = if req.allowed_planning_time.as_secs_f64() > 0.0 {
        req.allowed_planning_time.as_secs_f64()
    } else {
        d.time_limit_s
    };
    Ok(Problem {
        dimension: n,
        subgraphs,
        connections,
        source: 0,
        target,
        obstacles: Vec::new(),
        min_distance: 0.0,
        sample_step: None,
        solver: SolverOptions { time_limit_s: Some(time_limit), ..d.solver.clone() },
        robot: None,
    })
}

#[cfg(test)]
mod tests;
