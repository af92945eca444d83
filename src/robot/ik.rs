//! Inverse kinematics of one frame of the robot, by damped least squares.

use super::kinematics::fk;
use super::model::RobotModel;
use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, Vector3};

/// Inverse kinematics: a configuration within the model's coordinate limits near `seed`
/// whose frame (`link`, `offset`) reaches `target` (world, m; NaN components are free) and,
/// if given, the world `orientation`, by damped least squares; none if the residual stays
/// above 1e-6 (m / rad).
pub fn solve_ik(
    model: &RobotModel,
    link: usize,
    offset: &Isometry3<f64>,
    target: &Vector3<f64>,
    orientation: Option<&Rotation3<f64>>,
    seed: &[f64],
) -> Option<Vec<f64>> {
    let lower: Vec<f64> = model.coordinates.iter().map(|c| c.lower).collect();
    let upper: Vec<f64> = model.coordinates.iter().map(|c| c.upper).collect();
    let mut q = seed.to_vec();
    let n = q.len();
    let mut lambda = 1e-3;
    let residual = |q: &[f64]| -> (DVector<f64>, DMatrix<f64>) {
        let k = fk(model, q);
        let x = k.link_poses[link] * offset;
        let p = x.translation.vector;
        let jac = k.jacobian(link, &p);
        let mut r = Vec::new();
        let mut rows = Vec::new();
        for i in 0..3 {
            if target[i].is_finite() {
                r.push(p[i] - target[i]);
                rows.push(3 + i);
            }
        }
        if let Some(t) = orientation {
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
