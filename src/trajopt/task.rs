//! Task-space constraints on a frame of the robot (thesis 3.2.5): position in a box,
//! orientation within a tolerance, speed and acceleration bounds of the frame origin
//! (ẋ = J q̇, ẍ = J q̈ + J̇ q̇, eq. 3.17), as rows `g ≤ 0`.

use super::robot_body::{Frame, RobotBody};
use nalgebra::{DVector, Rotation3, Vector3};

/// The orientation row `2·sin(θ/2) − 2·sin(tol/2)` for the angle θ (rad) between `target`
/// and `actual`: about θ − tol, with a gradient of about 1 (`cos tol − cos θ` would vanish with
/// θ near a small tolerance, and would read a violation of 1e-3 rad as about 1e-6).
pub fn orientation_row(target: &Rotation3<f64>, actual: &Rotation3<f64>, tol: f64) -> f64 {
    let err = target.inverse() * actual;
    let one_minus_cos = (1.0 - (err.matrix().trace() - 1.0) / 2.0).clamp(0.0, 2.0);
    2.0 * ((one_minus_cos / 2.0).sqrt() - (tol / 2.0).sin())
}

/// A task-space constraint on one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskConstraint {
    /// Index of the subgraph it applies to.
    pub subgraph: usize,
    /// Curve parameters s ∈ [0, 1] of every segment in that subgraph where it holds (point
    /// subgraphs: their single point).
    pub s: Vec<f64>,
    /// The constrained frame.
    pub frame: Frame,
    /// World position bounds (m) of the frame origin.
    pub position: Option<(Vector3<f64>, Vector3<f64>)>,
    /// Target world orientation and tolerance (rad).
    pub orientation: Option<(Rotation3<f64>, f64)>,
    /// Speed bound of the frame origin (m/s).
    pub max_speed: Option<f64>,
    /// Acceleration bound of the frame origin (m/s²).
    pub max_acceleration: Option<f64>,
}

impl TaskConstraint {
    /// Number of rows [`Self::rows`] appends.
    pub fn num_rows(&self) -> usize {
        let pos = self.position.as_ref().map_or(0, |(lb, ub)| {
            lb.iter().filter(|v| v.is_finite()).count() + ub.iter().filter(|v| v.is_finite()).count()
        });
        pos + usize::from(self.orientation.is_some())
            + usize::from(self.max_speed.is_some())
            + usize::from(self.max_acceleration.is_some())
    }

    /// True when the constraint involves velocities (needs q̇, q̈).
    pub fn is_dynamic(&self) -> bool {
        self.max_speed.is_some() || self.max_acceleration.is_some()
    }

    /// Appends the rows (≤ 0 when satisfied; m, rad for the orientation, m/s, m/s²) at
    /// configuration `q` with joint velocity `qd` and acceleration `qdd` (zero if none).
    pub fn rows(
        &self,
        body: &dyn RobotBody,
        q: &[f64],
        qd: Option<&DVector<f64>>,
        qdd: Option<&DVector<f64>>,
        out: &mut Vec<f64>,
    ) {
        let zero = DVector::zeros(q.len());
        let rates = self.is_dynamic().then(|| (qd.unwrap_or(&zero), qdd.unwrap_or(&zero)));
        let motion = body.frame_motion(&self.frame, q, rates);
        let x = motion.pose;
        let p = x.translation.vector;
        if let Some((lb, ub)) = &self.position {
            for i in 0..3 {
                if ub[i].is_finite() {
                    out.push(p[i] - ub[i]);
                }
                if lb[i].is_finite() {
                    out.push(lb[i] - p[i]);
                }
            }
        }
        if let Some((target, tol)) = &self.orientation {
            out.push(orientation_row(target, &x.rotation.to_rotation_matrix(), *tol));
        }
        if let (Some(vmax), Some(v)) = (self.max_speed, motion.velocity) {
            out.push(v.norm() - vmax);
        }
        if let (Some(amax), Some(a)) = (self.max_acceleration, motion.acceleration) {
            out.push(a.norm() - amax);
        }
    }

    /// The point the position box asks for: its centre, or the finite bound on a side
    /// with one; NaN on a free coordinate (the IK target of a task-space goal).
    pub fn position_target(&self) -> Option<Vector3<f64>> {
        let (lb, ub) = self.position.as_ref()?;
        Some(Vector3::from_fn(|i, _| {
            let (l, u) = (lb[i], ub[i]);
            match (l.is_finite(), u.is_finite()) {
                (true, true) => 0.5 * (l + u),
                (true, false) => l,
                (false, true) => u,
                (false, false) => f64::NAN,
            }
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::orientation_row;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn the_orientation_row_reads_the_excess_angle_in_radians() {
        let target = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        for (angle, tol) in [(1.1e-3, 1e-3), (0.5, 0.1), (2e-3, 0.0), (5e-4, 1e-3)] {
            let actual = target * Rotation3::from_axis_angle(&Vector3::y_axis(), angle);
            let row = orientation_row(&target, &actual, tol);
            let exact = 2.0 * ((angle / 2.0).sin() - (tol / 2.0).sin());
            assert!(
                (row - exact).abs() <= 1e-9 && (row - (angle - tol)).abs() <= 0.02 * (angle - tol).abs(),
                "{angle} {tol}: {row}"
            );
        }
        // 0.1 mrad over a 1 mrad tolerance is a violation far above the checker's 1e-6.
        let actual = target * Rotation3::from_axis_angle(&Vector3::x_axis(), 1.1e-3);
        assert!(orientation_row(&target, &actual, 1e-3) > 9e-5);
    }
}
