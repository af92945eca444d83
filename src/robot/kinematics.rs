//! Forward kinematics of every link frame, geometric Jacobians of points on links (rows
//! [ω; v], as Drake's `CalcJacobianSpatialVelocity`), and the bias term J̇·q̇ for task-space
//! accelerations (thesis eq. 3.17: ẍ = J q̈ + J̇ q̇).

use super::error::RobotError;
use super::model::{Motion, RobotModel};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3xX, Vector3, Vector6};

/// The link poses at one configuration and what the Jacobians need.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// World pose of every link frame (index as in [`RobotModel::links`]).
    pub link_poses: Vec<Isometry3<f64>>,
    /// Per coordinate: world axis of its motion.
    axes: Vec<Vector3<f64>>,
    /// Per coordinate: world position of the frame it moves.
    origins: Vec<Vector3<f64>>,
    /// Per coordinate: true for rotations.
    revolute: Vec<bool>,
    /// Per link: the coordinates that move it, root side first.
    link_coordinates: std::sync::Arc<Vec<Vec<usize>>>,
}

/// Forward kinematics of `model` at `q` (checked: one finite value per coordinate).
pub fn forward_kinematics(model: &RobotModel, q: &[f64]) -> Result<Kinematics, RobotError> {
    model.check_configuration(q)?;
    Ok(fk(model, q))
}

/// Forward kinematics without checking `q` (its length must be `model.dof()`).
pub fn fk(model: &RobotModel, q: &[f64]) -> Kinematics {
    let n = model.dof();
    let mut link_poses = vec![Isometry3::identity(); model.links.len()];
    let mut axes = vec![Vector3::zeros(); n];
    let mut origins = vec![Vector3::zeros(); n];
    let mut revolute = vec![false; n];
    for j in &model.joints {
        let mut x = link_poses[j.parent] * j.origin;
        for c in j.motion_order() {
            let m = &model.coordinates[c].motion;
            let (axis, rev) = match m {
                Motion::Revolute(a) => (a, true),
                Motion::Prismatic(a) => (a, false),
            };
            axes[c] = x.rotation * axis.into_inner();
            origins[c] = x.translation.vector;
            revolute[c] = rev;
            x *= m.transform(q[c]);
        }
        link_poses[j.child] = x;
    }
    Kinematics { link_poses, axes, origins, revolute, link_coordinates: model.link_coordinates().clone() }
}

impl Kinematics {
    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.axes.len()
    }

    /// The coordinates that move `link`, root side first.
    pub fn coordinates_of(&self, link: usize) -> &[usize] {
        &self.link_coordinates[link]
    }

    /// The 3×n Jacobian of the velocity (m/s per unit q̇) of the point at world position
    /// `p` (m) fixed on `link`.
    pub fn point_jacobian(&self, link: usize, p: &Vector3<f64>) -> Matrix3xX<f64> {
        let mut j = Matrix3xX::zeros(self.dof());
        for &c in &self.link_coordinates[link] {
            let col = self.linear_column(c, p);
            j.set_column(c, &col);
        }
        j
    }

    /// `v·(∂p/∂q)`: the gradient in q of `v·p` for the point at world position `p` on
    /// `link` (added into `out`, scaled by `scale`).
    pub fn add_point_gradient(
        &self,
        link: usize,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        scale: f64,
        out: &mut [f64],
    ) {
        for &c in &self.link_coordinates[link] {
            out[c] += scale * v.dot(&self.linear_column(c, p));
        }
    }

    fn linear_column(&self, c: usize, p: &Vector3<f64>) -> Vector3<f64> {
        if self.revolute[c] {
            self.axes[c].cross(&(p - self.origins[c]))
        } else {
            self.axes[c]
        }
    }

    /// The 6×n geometric Jacobian of the frame at world position `p` fixed on `link`,
    /// rows [ω (rad/s); v (m/s)] per unit q̇, measured and expressed in the world.
    pub fn jacobian(&self, link: usize, p: &Vector3<f64>) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(6, self.dof());
        for &c in &self.link_coordinates[link] {
            if self.revolute[c] {
                j.fixed_view_mut::<3, 1>(0, c).copy_from(&self.axes[c]);
            }
            j.fixed_view_mut::<3, 1>(3, c).copy_from(&self.linear_column(c, p));
        }
        j
    }

    /// J̇·q̇ of [`Self::jacobian`] at joint velocities `qd`: the spatial acceleration [ω̇; a]
    /// of the frame at `p` on `link` when q̈ = 0.
    pub fn jacobian_dot_qdot(&self, link: usize, p: &Vector3<f64>, qd: &DVector<f64>) -> Vector6<f64> {
        let chain = &self.link_coordinates[link];
        let mut omega = Vector3::zeros(); // angular velocity of the frame before coordinate c
        let mut p_dot = Vector3::zeros();
        for &c in chain {
            p_dot += self.linear_column(c, p) * qd[c];
        }
        let mut out = Vector6::zeros();
        for (k, &c) in chain.iter().enumerate() {
            // Velocity of the frame origin that coordinate c moves, from the coordinates before it.
            let o_dot: Vector3<f64> =
                chain[..k].iter().map(|&b| self.linear_column(b, &self.origins[c]) * qd[b]).sum();
            let a_dot = omega.cross(&self.axes[c]);
            if self.revolute[c] {
                let lin = a_dot.cross(&(p - self.origins[c])) + self.axes[c].cross(&(p_dot - o_dot));
                out.fixed_rows_mut::<3>(0).axpy(qd[c], &a_dot, 1.0);
                out.fixed_rows_mut::<3>(3).axpy(qd[c], &lin, 1.0);
                omega += self.axes[c] * qd[c];
            } else {
                out.fixed_rows_mut::<3>(3).axpy(qd[c], &a_dot, 1.0);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = r#"<robot name="arm">
      <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
        <origin xyz="0.2 0 0" rpy="0 0.4 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="j3" type="continuous"><parent link="l2"/><child link="tool"/>
        <origin xyz="0 0.25 0.1" rpy="0.3 -0.2 1.0"/><axis xyz="0 1 1"/></joint>
    </robot>"#;

    fn point_on(model: &RobotModel, q: &[f64], link: usize, local: &Vector3<f64>) -> Vector3<f64> {
        let k = fk(model, q);
        (k.link_poses[link] * nalgebra::Point3::from(*local)).coords
    }

    const FLOATING: &str = r#"<robot name="float">
      <link name="world"/><link name="body"/><link name="tool"/>
      <joint name="base" type="floating"><parent link="world"/><child link="body"/>
        <origin xyz="0.1 0 0.5" rpy="0 0 0.2"/></joint>
      <joint name="j1" type="revolute"><parent link="body"/><child link="tool"/>
        <origin xyz="0.3 0.1 0" rpy="0.2 0.1 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
    </robot>"#;

    #[test]
    fn jacobian_and_bias_match_finite_differences() {
        check_against_finite_differences(ARM, &[0.4, 0.3, -0.7], &[0.5, -0.2, 0.9]);
    }

    #[test]
    fn floating_base_jacobian_and_bias_match_finite_differences() {
        check_against_finite_differences(
            FLOATING,
            &[0.3, -0.2, 0.1, 0.4, -0.3, 1.1, 0.6],
            &[0.2, 0.1, -0.3, 0.7, -0.4, 0.5, 0.9],
        );
    }

    fn check_against_finite_differences(urdf: &str, q: &[f64], qd: &[f64]) {
        let m = RobotModel::from_urdf_str(urdf).unwrap();
        let tool = m.link("tool").unwrap();
        let n = q.len();
        let qd = DVector::from_column_slice(qd);
        let local = Vector3::new(0.05, -0.02, 0.1);
        let k = fk(&m, q);
        let p = point_on(&m, q, tool, &local);
        let j = k.jacobian(tool, &p);
        let eps = 1e-6;
        for c in 0..n {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[c] += eps;
            qm[c] -= eps;
            let v = (point_on(&m, &qp, tool, &local) - point_on(&m, &qm, tool, &local)) / (2.0 * eps);
            assert!((v - j.fixed_view::<3, 1>(3, c)).norm() < 1e-8, "v column {c}");
            let (rp, rm) = (fk(&m, &qp).link_poses[tool].rotation, fk(&m, &qm).link_poses[tool].rotation);
            let w = (rp * rm.inverse()).scaled_axis() / (2.0 * eps);
            assert!((w - j.fixed_view::<3, 1>(0, c)).norm() < 1e-8, "ω column {c}");
        }
        // J̇q̇ = d/dt (J(q(t)) q̇) along q(t) = q + t q̇.
        let at = |t: f64| {
            let qt: Vec<f64> = (0..n).map(|i| q[i] + t * qd[i]).collect();
            let kt = fk(&m, &qt);
            kt.jacobian(tool, &point_on(&m, &qt, tool, &local)) * &qd
        };
        let fd = (at(eps) - at(-eps)) / (2.0 * eps);
        let bias = k.jacobian_dot_qdot(tool, &p, &qd);
        for r in 0..6 {
            assert!((fd[r] - bias[r]).abs() < 1e-7, "row {r}: fd {} vs {}", fd[r], bias[r]);
        }
    }
}
