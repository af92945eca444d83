//! The checker's robot part: clearance to the scene sampled every `check_dt` (and at the
//! nonlinear rounding's own sample points against `min_distance`), task-space constraints at
//! their curve parameters, task-space goals of released point subgraphs.

use super::{Checker, Metric, ViolationKind, SET_TOL};
use crate::trajopt::robot_setup::RobotSetup;
use crate::trajopt::trajectory::{Segment, Trajectory};
use nalgebra::DVector;

/// Tolerance of task-space rows (m, rad, m/s, m/s²).
pub const TASK_TOL: f64 = 1e-6;

impl Checker<'_> {
    /// Records `v` for `metric`, keeping the smallest.
    fn metric_min(&mut self, metric: Metric, v: f64) {
        match self.report.metrics.iter_mut().find(|m| m.0 == metric) {
            Some(m) => m.1 = m.1.min(v),
            None => self.report.metrics.push((metric, v)),
        }
    }

    /// Largest task row of the tasks of point subgraph `gi` at `x` (released goals).
    pub(super) fn task_goal_violation(robot: &RobotSetup, gi: usize, x: &DVector<f64>) -> f64 {
        let mut rows = Vec::new();
        for t in robot.tasks.iter().filter(|t| t.subgraph == gi) {
            t.rows(&*robot.body, x.as_slice(), None, None, &mut rows);
        }
        rows.into_iter().fold(f64::NEG_INFINITY, f64::max)
    }

    pub(super) fn robot(&mut self, traj: &Trajectory) {
        let Some(robot) = self.p.robot.clone() else { return };
        // Clearance every check_dt seconds (and at every segment end).
        let mut worst = f64::INFINITY;
        let mut worst_at = (0.0, DVector::zeros(0));
        for seg in &traj.segments {
            let n = ((seg.duration / robot.check_dt_s).ceil() as usize).clamp(1, 1_000_000);
            for i in 0..=n {
                let q = seg.curve.eval(i as f64 / n as f64);
                if let Some(d) = robot.clearance(q.as_slice()) {
                    if d < worst {
                        worst = d;
                        worst_at = (seg.t_start + seg.duration * i as f64 / n as f64, q);
                    }
                }
            }
        }
        if worst.is_finite() {
            self.metric_min(Metric::MinRobotDistance, worst);
            let (t, q) = &worst_at;
            if worst < 0.0 {
                let (a, b) = robot.closest(q.as_slice()).map(|c| c.names).unwrap_or_default();
                let msg = format!("robot: {a} penetrates {b} by {:.4} m at t = {t:.3} s", -worst);
                if robot.min_distance.is_some() {
                    self.fail(ViolationKind::RobotClearance, msg);
                } else {
                    tracing::warn!("{msg} (no robot.min_distance: the regions alone keep the robot clear)");
                }
            }
        }
        if let Some(d_min) = robot.min_distance {
            self.distance_samples(&robot, traj, d_min);
        }
        for seg in &traj.segments {
            self.task_rows(&robot, seg);
        }
    }

    /// `min_distance` at the nonlinear rounding's sample points of every segment.
    fn distance_samples(&mut self, robot: &RobotSetup, traj: &Trajectory, d_min: f64) {
        let mut worst = f64::INFINITY;
        for seg in &traj.segments {
            let region = &self.p.subgraphs[seg.subgraph].regions[seg.region];
            let m = crate::trajopt::refine::sample_count(region, self.p.sample_step);
            for i in 0..=m {
                let q = seg.curve.eval(i as f64 / m as f64);
                if let Some(d) = robot.clearance(q.as_slice()) {
                    worst = worst.min(d);
                }
            }
        }
        self.metric_min(Metric::MinRobotDistanceAtSamples, worst);
        if worst < d_min - SET_TOL {
            self.fail(
                ViolationKind::RobotClearance,
                format!("robot: clearance {worst:.5} m at a distance sample is below min_distance {d_min} m"),
            );
        }
    }

    fn task_rows(&mut self, robot: &RobotSetup, seg: &Segment) {
        let mut rows = Vec::new();
        for (ti, t) in robot.tasks.iter().enumerate().filter(|(_, t)| t.subgraph == seg.subgraph) {
            for &s in &t.s {
                rows.clear();
                let q = seg.curve.eval(s);
                let h = seg.duration.max(1e-12);
                let qd = seg.curve.derivative(1).eval(s) / h;
                let qdd = if seg.curve.order() >= 2 {
                    seg.curve.derivative(2).eval(s) / (h * h)
                } else {
                    DVector::zeros(q.len())
                };
                t.rows(&*robot.body, q.as_slice(), Some(&qd), Some(&qdd), &mut rows);
                let worst = rows.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                self.metric(Metric::TaskSpaceViolation, worst.max(0.0));
                if worst > TASK_TOL {
                    self.fail(
                        ViolationKind::TaskSpace,
                        format!(
                            "robot.task_space[{ti}]: violated by {worst:.2e} at s = {s} of a segment in '{}'",
                            self.p.subgraphs[seg.subgraph].name
                        ),
                    );
                }
            }
        }
    }
}
