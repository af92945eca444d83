//! Replanning only what an obstacle blocks. From the replan's start the active trajectory is
//! cut into spans at the goals where it stops (point goals with `stop`): each span is planned
//! on its own, so only the spans whose clearance dips are replanned, first among the regions
//! their old segments use (a warm corridor), then among all regions; the other spans keep their
//! old segments, and all of them are joined again (no ROS I/O here).

use super::msgs::{JointState, PlanTrajectoryRequest};
use super::replan::ActivePlan;
use crate::trajopt::Trajectory;
use std::ops::RangeInclusive;

/// A stretch of the active trajectory that is planned as one.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Its legs, 1-based in the active request's goal order (leg k reaches goal k − 1).
    pub legs: RangeInclusive<usize>,
    /// Trajectory time where it starts (s).
    pub t0_s: f64,
    /// Trajectory time where it ends (s).
    pub t1_s: f64,
}

/// The leg of trajectory time `t_s` (legs are subgraphs 1..=K; subgraph 0 is the start).
pub fn leg_at(traj: &Trajectory, t_s: f64) -> Option<usize> {
    let (seg, _) = traj.locate(t_s)?;
    Some(traj.segments[seg].subgraph.max(1))
}

/// The spans of `plan` from trajectory time `from_s` to its end: a span ends after every leg
/// whose goal is a point with `stop` (the robot is at rest there, at a known configuration), and
/// at the last leg. Empty when the trajectory is over.
pub fn spans(plan: &ActivePlan, from_s: f64) -> Vec<Span> {
    let traj = &plan.trajectory;
    let goals = &plan.request.goals;
    let Some(first) = leg_at(traj, from_s).filter(|_| from_s < traj.end_time()) else { return Vec::new() };
    let leg_end = |k: usize| {
        traj.segments.iter().filter(|s| s.subgraph == k).map(|s| s.t_end()).fold(f64::NAN, f64::max)
    };
    let mut out = Vec::new();
    let (mut start_leg, mut t0) = (first, from_s.max(traj.start_time()));
    for k in first..=goals.len() {
        let end = leg_end(k);
        let pinned = goals.get(k - 1).is_some_and(|g| g.stop && !g.positions.is_empty());
        if k == goals.len() || (pinned && end.is_finite()) {
            let t1 = if k == goals.len() { traj.end_time() } else { end };
            out.push(Span { legs: start_leg..=k, t0_s: t0, t1_s: t1.max(t0) });
            (start_leg, t0) = (k + 1, t1.max(t0));
        }
    }
    out
}

/// The request that plans `span` of `plan` on its own: its goals, from the trajectory's state at
/// its start (or `state`, when given).
pub fn span_request(plan: &ActivePlan, span: &Span, state: Option<&JointState>) -> PlanTrajectoryRequest {
    let traj = &plan.trajectory;
    let v = |x: Option<nalgebra::DVector<f64>>| x.map(|x| x.iter().copied().collect()).unwrap_or_default();
    let start = match state {
        Some(s) => s.clone(),
        None => JointState {
            name: plan.names.clone(),
            position: v(traj.position(span.t0_s)),
            // A span after the first starts where the robot stops (at rest, exactly).
            velocity: if span.t0_s > traj.start_time() && is_stop_start(plan, span) {
                Vec::new()
            } else {
                v(traj.velocity(span.t0_s))
            },
            ..JointState::default()
        },
    };
    let goals = plan.request.goals.get(span.legs.start() - 1..*span.legs.end()).unwrap_or_default().to_vec();
    PlanTrajectoryRequest { start, goals, ..plan.request.clone() }
}

/// Whether `span` starts at a goal the robot stops at.
fn is_stop_start(plan: &ActivePlan, span: &Span) -> bool {
    let k = *span.legs.start();
    k >= 2
        && plan.request.goals.get(k - 2).is_some_and(|g| g.stop && !g.positions.is_empty())
        && leg_at(&plan.trajectory, span.t0_s).is_some_and(|l| l < k)
}

/// The regions (indices into the node's region set) the old segments of `span` are in, sorted.
pub fn corridor(plan: &ActivePlan, span: &Span) -> Vec<usize> {
    let mut out: Vec<usize> =
        plan.trajectory.window(span.t0_s, span.t1_s).segments.iter().map(|s| s.region).collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The trajectory from `spans[0].t0_s` on, from time 0: each span's replacement where there is
/// one (its legs numbered from 1 within it, regions already the node's), else the old segments.
/// Legs are renumbered from 1 at the first span's first leg, as in the replan's request.
pub fn splice(plan: &ActivePlan, spans: &[Span], replaced: &[Option<Trajectory>]) -> Trajectory {
    let Some(first) = spans.first().map(|s| *s.legs.start()) else { return Trajectory::default() };
    let mut out = Trajectory::default();
    for (span, new) in spans.iter().zip(replaced) {
        let mut part = match new {
            Some(t) => {
                let mut t = t.clone();
                for seg in &mut t.segments {
                    seg.subgraph += span.legs.start() - 1;
                }
                t
            }
            None => plan.trajectory.window(span.t0_s, span.t1_s),
        };
        for seg in &mut part.segments {
            seg.subgraph = seg.subgraph + 1 - first;
        }
        let t0 = part.start_time();
        out.append(part.shifted(-t0));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bezier::BezierCurve;
    use crate::ros::msgs::JointGoal;
    use crate::trajopt::Segment;
    use nalgebra::DMatrix;
    use std::time::Instant;

    fn line(a: f64, b: f64, t_start: f64, subgraph: usize, region: usize) -> Segment {
        let cp = DMatrix::from_column_slice(1, 2, &[a, b]);
        Segment { curve: BezierCurve::new(cp), t_start, duration: 1.0, subgraph, region }
    }

    fn plan(stops: [bool; 3]) -> ActivePlan {
        let goal = |q: f64, stop| JointGoal { positions: vec![q], stop, ..JointGoal::default() };
        ActivePlan {
            id: 1,
            request: PlanTrajectoryRequest {
                goals: vec![goal(1.0, stops[0]), goal(2.0, stops[1]), goal(3.0, stops[2])],
                request_id: "r".into(),
                ..Default::default()
            },
            names: vec!["j".into()],
            trajectory: Trajectory {
                segments: vec![
                    line(0.0, 1.0, 0.0, 1, 4),
                    line(1.0, 1.5, 1.0, 2, 5),
                    line(1.5, 2.0, 2.0, 2, 6),
                    line(2.0, 3.0, 3.0, 3, 4),
                ],
            },
            origin: Instant::now(),
            safe: true,
            regions: Default::default(),
            replans: 0,
        }
    }

    #[test]
    fn spans_end_at_the_stops() {
        let p = plan([true, true, true]);
        let s = spans(&p, 0.5);
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].legs.clone(), s[0].t0_s, s[0].t1_s), (1..=1, 0.5, 1.0));
        assert_eq!((s[1].legs.clone(), s[1].t0_s, s[1].t1_s), (2..=2, 1.0, 3.0));
        assert_eq!((s[2].legs.clone(), s[2].t1_s), (3..=3, 4.0));
        assert_eq!(corridor(&p, &s[1]), vec![5, 6]);
        let r = span_request(&p, &s[1], None);
        assert_eq!((r.goals.len(), r.goals[0].positions[0], r.start.position[0]), (1, 2.0, 1.0));
        // Passing through goal 2 joins legs 2 and 3; from leg 2 on, leg 1 is gone.
        let s = spans(&plan([true, false, true]), 1.5);
        assert_eq!(s.len(), 1);
        assert_eq!((s[0].legs.clone(), s[0].t0_s), (2..=3, 1.5));
        assert!(spans(&p, 4.0).is_empty(), "over");
    }

    #[test]
    fn a_splice_keeps_the_old_spans_and_renumbers_the_legs() {
        let p = plan([true, true, true]);
        let s = spans(&p, 0.5);
        // Leg 2 replaced by a 3 s straight line in region 7.
        let mut new = line(1.0, 2.0, 0.0, 1, 7);
        new.duration = 3.0;
        let t = splice(&p, &s, &[None, Some(Trajectory { segments: vec![new] }), None]);
        let legs: Vec<usize> = t.segments.iter().map(|g| g.subgraph).collect();
        assert_eq!(legs, vec![1, 2, 3]);
        assert!((t.start_time(), t.end_time()) == (0.0, 4.5), "{} {}", t.start_time(), t.end_time());
        assert!((t.position(0.0).unwrap()[0] - 0.5).abs() < 1e-12, "starts at the old state");
        assert!((t.position(2.0).unwrap()[0] - (1.0 + 1.5 / 3.0)).abs() < 1e-12, "the new span");
        assert!((t.position(4.0).unwrap()[0] - 2.5).abs() < 1e-12, "the old last leg, later");
    }
}
