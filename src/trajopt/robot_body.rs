//! What trajectory optimization needs of a robot, as one small trait: signed distances with
//! gradients, the exact clearance, frame kinematics with velocities and accelerations, and
//! inverse kinematics of a frame. [`robot_adapter`](super::robot_adapter) implements it for
//! the URDF robot model; anything else (a point robot, a test double) can too.

use super::rows::DistanceSample;
use nalgebra::{DVector, Isometry3, Rotation3, Vector3};

/// A frame of the robot: a pose `offset` in the link `link`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Index of the link.
    pub link: usize,
    /// The frame's pose in the link.
    pub offset: Isometry3<f64>,
}

/// The world pose of a frame and the motion of its origin.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMotion {
    /// World pose.
    pub pose: Isometry3<f64>,
    /// Velocity of the origin (m/s), `J q̇`, when rates were given.
    pub velocity: Option<Vector3<f64>>,
    /// Acceleration of the origin (m/s²), `J q̈ + J̇ q̇`, when rates were given.
    pub acceleration: Option<Vector3<f64>>,
}

/// The closest pair of bodies at a configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Closest {
    /// Signed distance (m; negative: penetration).
    pub distance: f64,
    /// Names of the two closest bodies (or shapes).
    pub names: (String, String),
    /// The closest points on the two (world, m), when computed exactly.
    pub points: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// One coordinate of the robot's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateInfo {
    /// Name (the joint's, with a suffix for multi-coordinate joints).
    pub name: String,
    /// True for an unbounded angle that wraps around every 2π rad.
    pub continuous: bool,
}

/// A robot as the planner sees it.
pub trait RobotBody: Send + Sync + std::fmt::Debug {
    /// The configuration's coordinates, in order.
    fn coordinates(&self) -> Vec<CoordinateInfo>;

    /// Appends one signed distance (m) with its gradient in q per checked pair (robot–scene
    /// pairs, and self pairs with `self_collision`), always in the same order. A pair farther
    /// than `cutoff_m` may be reported by a lower bound above `cutoff_m` with a zero gradient.
    fn distances(&self, q: &[f64], self_collision: bool, cutoff_m: f64, out: &mut Vec<DistanceSample>);

    /// The exact smallest signed distance (m) at `q` over the checked pairs.
    fn clearance(&self, q: &[f64], self_collision: bool) -> Option<f64>;

    /// [`clearance`](Self::clearance) with the names of the closest pair (for messages: it
    /// allocates them).
    fn closest(&self, q: &[f64], self_collision: bool) -> Option<Closest>;

    /// The world pose of `frame` at `q`, and with `rates = (q̇, q̈)` its origin's velocity and
    /// acceleration.
    fn frame_motion(
        &self,
        frame: &Frame,
        q: &[f64],
        rates: Option<(&DVector<f64>, &DVector<f64>)>,
    ) -> FrameMotion;

    /// A configuration near `seed`, within the coordinate limits, where `frame` reaches
    /// `target` (world, m; NaN components are free) and `orientation` if given; none when
    /// the residual stays above 1e-6 (m / rad).
    fn solve_ik(
        &self,
        frame: &Frame,
        target: &Vector3<f64>,
        orientation: Option<&Rotation3<f64>>,
        seed: &[f64],
    ) -> Option<Vec<f64>>;
}
