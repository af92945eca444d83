//! The trajectory the node last published, watched against reported obstacles: the sampled
//! clearance from now on, and the request that replans the rest of it from a later state (no
//! ROS I/O here).

use super::msgs::{JointState, PlanTrajectoryRequest};
use crate::trajopt::RobotSetup;
use crate::trajopt::Trajectory;
use nalgebra::DVector;
use std::time::Instant;

/// A published trajectory the node watches.
#[derive(Debug, Clone)]
pub struct ActivePlan {
    /// Counts plans and replans (a replan's id is new).
    pub id: u64,
    /// The request whose goals the trajectory reaches (a replan's: the goals left).
    pub request: PlanTrajectoryRequest,
    /// Joint names of the trajectory, robot order.
    pub names: Vec<String>,
    /// The exact trajectory; its time 0 is at `origin`.
    pub trajectory: Trajectory,
    /// When the robot is at the trajectory's start (its publication, or a replan's start).
    pub origin: Instant,
    /// False once an obstacle is within `min_distance` of it and no replan has cleared it.
    pub safe: bool,
    /// Replans so far in its chain.
    pub replans: u32,
    /// The region graph it was planned on (its segments' region indices are into it), which
    /// its replans use.
    pub regions: std::sync::Arc<super::regions::RegionSet>,
}

/// The closest approach of a trajectory to the obstacles over a stretch of time.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// Smallest signed distance (m) at the samples.
    pub min_m: f64,
    /// Trajectory time of it (s).
    pub at_s: f64,
    /// The first sample time below `min_distance` (s), if any.
    pub first_below_s: Option<f64>,
}

/// Samples `traj` every `dt_s` (and at its end) from `from_s` and measures the clearance of
/// the robot to the obstacles of `setup` (self pairs only if `setup.self_collision`), noting
/// the first sample below `threshold_m`; `None` when nothing is sampled or no obstacle is
/// near enough for the broad phase at any sample.
pub fn clearance_along(
    traj: &Trajectory,
    setup: &RobotSetup,
    from_s: f64,
    dt_s: f64,
    threshold_m: f64,
) -> Option<Clearance> {
    let (t0, t1) = (traj.start_time().max(from_s), traj.end_time());
    if t0 > t1 || dt_s.is_nan() || dt_s <= 0.0 {
        return None;
    }
    let n = (((t1 - t0) / dt_s).ceil() as usize).clamp(1, 10_000_000);
    let mut out: Option<Clearance> = None;
    for k in 0..=n {
        let t = (t0 + k as f64 * dt_s).min(t1);
        let Some(q) = traj.position(t) else { continue };
        let Some(d) = setup.clearance(q.as_slice()) else { continue };
        let c = out.get_or_insert(Clearance { min_m: f64::INFINITY, at_s: t, first_below_s: None });
        if d < c.min_m {
            c.min_m = d;
            c.at_s = t;
        }
        if d < threshold_m && c.first_below_s.is_none() {
            c.first_below_s = Some(t);
        }
    }
    out
}

/// The request that replans `plan` from trajectory time `t_s` (clamped to it): the same
/// request with the goals not yet reached at `t_s` and the start `q(t_s)`, `q̇(t_s)` (or
/// `state` instead, when given). `None` when the trajectory is over.
pub fn replan_request(
    plan: &ActivePlan,
    t_s: f64,
    state: Option<&JointState>,
) -> Option<PlanTrajectoryRequest> {
    let traj = &plan.trajectory;
    if t_s >= traj.end_time() {
        return None;
    }
    let t = t_s.max(traj.start_time());
    let (seg, _) = traj.locate(t)?;
    // Legs are subgraphs 1..=K in goal order (subgraph 0 is the start point).
    let leg = traj.segments[seg].subgraph.max(1);
    let goals = plan.request.goals.get(leg - 1..)?.to_vec();
    let start = match state {
        Some(s) => s.clone(),
        None => {
            let v = |x: DVector<f64>| x.iter().copied().collect::<Vec<f64>>();
            JointState {
                name: plan.names.clone(),
                position: v(traj.position(t)?),
                velocity: v(traj.velocity(t)?),
                ..JointState::default()
            }
        }
    };
    Some(PlanTrajectoryRequest {
        start,
        // Goals stay in the request's joint order; the start names its joints.
        goals,
        request_id: format!("{}/replan{}", base_id(&plan.request.request_id), plan.replans + 1),
        ..plan.request.clone()
    })
}

fn base_id(id: &str) -> &str {
    id.split("/replan").next().unwrap_or(id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bezier::BezierCurve;
    use crate::ros::msgs::JointGoal;
    use crate::trajopt::Segment;
    use nalgebra::DMatrix;

    fn line(a: f64, b: f64, t_start: f64, subgraph: usize) -> Segment {
        let cp = DMatrix::from_column_slice(1, 2, &[a, b]);
        Segment { curve: BezierCurve::new(cp), t_start, duration: 1.0, subgraph, region: 0 }
    }

    #[test]
    fn a_replan_keeps_the_goals_not_yet_reached() {
        let goal = |q: f64| JointGoal { positions: vec![q], stop: true, ..JointGoal::default() };
        let plan = ActivePlan {
            id: 1,
            request: PlanTrajectoryRequest {
                goals: vec![goal(1.0), goal(2.0)],
                request_id: "r".into(),
                ..Default::default()
            },
            names: vec!["j".into()],
            trajectory: Trajectory { segments: vec![line(0.0, 1.0, 0.0, 1), line(1.0, 2.0, 1.0, 2)] },
            origin: Instant::now(),
            safe: true,
            regions: Default::default(),
            replans: 0,
        };
        let r = replan_request(&plan, 0.5, None).expect("a request");
        assert_eq!(r.goals.len(), 2);
        assert_eq!((r.start.position[0], r.start.velocity[0]), (0.5, 1.0));
        assert_eq!(r.request_id, "r/replan1");
        let r = replan_request(&plan, 1.25, None).expect("a request");
        assert_eq!((r.goals.len(), r.goals[0].positions[0]), (1, 2.0));
        assert!(replan_request(&plan, 2.0, None).is_none(), "over");
    }
}
