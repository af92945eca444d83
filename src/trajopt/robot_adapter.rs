//! The robot model as a [`RobotBody`]: the one place where trajectory optimization meets
//! [`robot`](crate::robot).

use super::robot_body::{Closest, CoordinateInfo, Frame, FrameMotion, RobotBody};
use super::rows::DistanceSample;
use crate::robot::{fk, solve_ik, PairDistance, RobotScene};
use nalgebra::{DVector, Rotation3, Vector3};

/// The closest checked pair of `scene` at `q` (self pairs only with `self_collision`).
fn closest_pair(scene: &RobotScene, q: &[f64], self_collision: bool) -> Option<PairDistance> {
    let posed = scene.pose_unchecked(q);
    scene.closest_of(&posed, scene.pairs.iter().filter(|p| self_collision || !p.self_pair))
}

impl RobotBody for RobotScene {
    fn coordinates(&self) -> Vec<CoordinateInfo> {
        let names = self.model.coordinate_names();
        (self.model.coordinates.iter().zip(names))
            .map(|(c, name)| CoordinateInfo { name, continuous: c.continuous })
            .collect()
    }

    fn distances(&self, q: &[f64], self_collision: bool, cutoff_m: f64, out: &mut Vec<DistanceSample>) {
        let posed = self.pose_unchecked(q);
        for p in self.pairs.iter().filter(|p| self_collision || !p.self_pair) {
            let d = self.pair_distance(&posed, p, cutoff_m);
            let gradient = self.gradient(&posed, &d);
            out.push(DistanceSample { distance: d.distance, gradient });
        }
    }

    fn clearance(&self, q: &[f64], self_collision: bool) -> Option<f64> {
        closest_pair(self, q, self_collision).map(|d| d.distance)
    }

    fn closest(&self, q: &[f64], self_collision: bool) -> Option<Closest> {
        let d = closest_pair(self, q, self_collision)?;
        let points = d.witness.as_ref().map(|w| (w.point_a, w.point_b));
        Some(Closest { distance: d.distance, names: self.pair_names(&d), points })
    }

    fn frame_motion(
        &self,
        frame: &Frame,
        q: &[f64],
        rates: Option<(&DVector<f64>, &DVector<f64>)>,
    ) -> FrameMotion {
        let k = fk(&self.model, q);
        let pose = k.link_poses[frame.link] * frame.offset;
        let mut motion = FrameMotion { pose, velocity: None, acceleration: None };
        if let Some((qd, qdd)) = rates {
            let p = pose.translation.vector;
            let j = k.point_jacobian(frame.link, &p);
            motion.velocity = Some(&j * qd);
            let bias = k.jacobian_dot_qdot(frame.link, &p, qd).fixed_rows::<3>(3).into_owned();
            motion.acceleration = Some(&j * qdd + bias);
        }
        motion
    }

    fn solve_ik(
        &self,
        frame: &Frame,
        target: &Vector3<f64>,
        orientation: Option<&Rotation3<f64>>,
        seed: &[f64],
    ) -> Option<Vec<f64>> {
        solve_ik(&self.model, frame.link, &frame.offset, target, orientation, seed)
    }
}
