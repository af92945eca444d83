//! The robot of a problem: its body (a [`RobotBody`]), minimum-distance settings and
//! task-space constraints; implements [`DistanceModel`] for the nonlinear rounding.

use super::robot_body::{Closest, RobotBody};
use super::rows::{DistanceModel, DistanceSample};
use super::task::TaskConstraint;
use nalgebra::DVector;
use std::sync::Arc;

/// Default [`RobotSetup::influence_m`] (m).
pub const DEFAULT_INFLUENCE_M: f64 = 0.1;
/// Default sampling period of the clearance check (s).
pub const DEFAULT_CHECK_DT_S: f64 = 1e-3;
/// Default [`RobotSetup::dense_fraction`].
pub const DEFAULT_DENSE_FRACTION: f64 = 0.5;

/// A robot problem's robot.
#[derive(Debug, Clone)]
pub struct RobotSetup {
    /// The robot in its static scene.
    pub body: Arc<dyn RobotBody>,
    /// Minimum signed distance (m) between checked pairs, enforced at samples in the
    /// nonlinear rounding; `None`: no distance constraints (the regions alone).
    pub min_distance: Option<f64>,
    /// Whether self-collision pairs are constrained too.
    pub self_collision: bool,
    /// Pairs farther than `min_distance + influence_m` (m) are left out of the linearization
    /// (their rows are constant; the merit still sees them if a step brings them close).
    pub influence_m: f64,
    /// Sampling period (s) of the independent clearance check.
    pub check_dt_s: f64,
    /// After the SCP, a distance sample is added wherever the clearance checked every
    /// `check_dt_s` is below this fraction of `min_distance` (then the SCP runs again, at
    /// most 3 rounds). 1 asks for `min_distance` between samples too.
    pub dense_fraction: f64,
    /// Task-space constraints.
    pub tasks: Vec<TaskConstraint>,
    /// Point subgraphs whose point (an IK solution, the relaxation's surrogate) the nonlinear
    /// rounding frees: their task constraints hold instead.
    pub released: Vec<usize>,
}

impl RobotSetup {
    /// A setup of `body` with no distance rows, no tasks and the default settings.
    pub fn new(body: Arc<dyn RobotBody>) -> Self {
        RobotSetup {
            body,
            min_distance: None,
            self_collision: false,
            influence_m: DEFAULT_INFLUENCE_M,
            check_dt_s: DEFAULT_CHECK_DT_S,
            dense_fraction: DEFAULT_DENSE_FRACTION,
            tasks: Vec::new(),
            released: Vec::new(),
        }
    }

    /// The smallest signed distance (m) at `q` over the checked pairs (self pairs only with
    /// `self_collision`), exact.
    pub fn clearance(&self, q: &[f64]) -> Option<f64> {
        self.body.clearance(q, self.self_collision)
    }

    /// [`clearance`](Self::clearance) with the closest pair's names.
    pub fn closest(&self, q: &[f64]) -> Option<Closest> {
        self.body.closest(q, self.self_collision)
    }
}

impl PartialEq for RobotSetup {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.body, &other.body)
            && self.min_distance == other.min_distance
            && self.self_collision == other.self_collision
            && self.influence_m == other.influence_m
            && self.check_dt_s == other.check_dt_s
            && self.dense_fraction == other.dense_fraction
            && self.tasks == other.tasks
            && self.released == other.released
    }
}

impl DistanceModel for RobotSetup {
    fn distances(&self, q: &DVector<f64>, out: &mut Vec<DistanceSample>) {
        let Some(d_min) = self.min_distance else { return };
        self.body.distances(q.as_slice(), self.self_collision, d_min + self.influence_m, out);
    }
}
