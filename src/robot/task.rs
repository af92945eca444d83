//! Task-space constraints on a frame of the robot (thesis 3.2.5): position in a box, orientation
//! within a tolerance, speed and acceleration bounds of the frame origin (ẋ = J q̇,
//! ẍ = J q̈ + J̇ q̇, eq. 3.17), as rows `g ≤ 0`; and inverse kinematics for the convex
//! surrogate (an IK solution from a region's Chebyshev centre used as a point goal).

use super::collision::RobotScene;
use super::kinematics::fk;
use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, Vector3};

/// A task-space constraint on one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskConstraint {
    /// Index of the subgraph it applies to.
    pub subgraph: usize,
    /// Curve parameters s ∈ [0, 1] of every segment in that subgraph where it holds (point
    /// subgraphs: their single point).
    pub s: Vec<f64>,
    /// The frame's link.
    pub link: usize,
    /// The frame's pose in the link.
    pub offset: Isometry3<f64>,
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

    /// Appends the rows (≤ 0 when satisfied; m, or 1 − cos for the orientation) at
    /// configuration `q` with joint velocity `qd` and acceleration `qdd` (zero if none).
    pub fn rows(
        &self,
        scene: &RobotScene,
        q: &[f64],
        qd: Option<&DVector<f64>>,
        qdd: Option<&DVector<f64>>,
        out: &mut Vec<f64>,
    ) {
        let k = fk(&scene.model, q);
        let x = k.link_poses[self.link] * self.offset;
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
            let err = target.inverse() * x.rotation.to_rotation_matrix();
            let cos = ((err.matrix().trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
            out.push(tol.cos() - cos);
        }
        let zero = DVector::zeros(q.len());
        let (qd, qdd) = (qd.unwrap_or(&zero), qdd.unwrap_or(&zero));
        if self.is_dynamic() {
            let j = k.point_jacobian(self.link, &p);
            let v = &j * qd;
            if let Some(vmax) = self.max_speed {
                out.push(v.norm() - vmax);
            }
            if let Some(amax) = self.max_acceleration {
                let bias = k.jacobian_dot_qdot(self.link, &p, qd).fixed_rows::<3>(3).into_owned();
                out.push((&j * qdd + bias).norm() - amax);
            }
        }
    }
}

/// Inverse kinematics: a configuration within `[lower, upper]` near `seed` whose frame
/// (`link`, `offset`) reaches the position box centre and (if given) the orientation of
/// `task`, by damped least squares; none if the residual stays above 1e-6 (m / rad).
pub fn solve_ik(
    scene: &RobotScene,
    task: &TaskConstraint,
    seed: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> Option<Vec<f64>> {
    let (lb, ub) = task.position.as_ref()?;
    let target = Vector3::from_fn(|i, _| {
        let (l, u) = (lb[i], ub[i]);
        match (l.is_finite(), u.is_finite()) {
            (true, true) => 0.5 * (l + u),
            (true, false) => l,
            (false, true) => u,
            (false, false) => f64::NAN,
        }
    });
    let mut q = seed.to_vec();
    let n = q.len();
    let mut lambda = 1e-3;
    let residual = |q: &[f64]| -> (DVector<f64>, DMatrix<f64>) {
        let k = fk(&scene.model, q);
        let x = k.link_poses[task.link] * task.offset;
        let p = x.translation.vector;
        let jac = k.jacobian(task.link, &p);
        let mut r = Vec::new();
        let mut rows = Vec::new();
        for i in 0..3 {
            if target[i].is_finite() {
                r.push(p[i] - target[i]);
                rows.push(3 + i);
            }
        }
        if let Some((t, _)) = &task.orientation {
            let e = (x.rotation.to_rotation_matrix() * t.inverse()).scaled_axis();
            for i in 0..3 {
                r.push(e[i]);
                rows.push(i);
            }
        }
        let j = DMatrix::from_fn(rows.len(), n, |a, c| jac[(rows[a], c)]);
        (DVector::from_vec(r), j)
    };
    for _ in 0..200 {
        let (r, j) = residual(&q);
        if r.amax() < 1e-9 {
            break;
        }
        let h = j.transpose() * &j + DMatrix::identity(n, n) * lambda;
        let step = h.lu().solve(&(-j.transpose() * &r))?;
        let trial: Vec<f64> = (0..n).map(|i| (q[i] + step[i]).clamp(lower[i], upper[i])).collect();
        if residual(&trial).0.norm() < r.norm() {
            q = trial;
            lambda = (lambda * 0.3).max(1e-9);
        } else {
            lambda *= 10.0;
            if lambda > 1e6 {
                break;
            }
        }
    }
    (residual(&q).0.amax() < 1e-6).then_some(q)
}
