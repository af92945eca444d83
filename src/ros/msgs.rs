//! ROS 2 messages as Rust types whose serde layout is the CDR layout: the fields of each
//! struct are those of its `.msg` definition, in the same order, with the same primitive
//! types (CDR has no framing for structs, so a struct serializes as its fields in order).
//! `tests/ros_msgs.rs` checks every type against the definitions in `msg/` and the standard
//! ones in `tests/data/ros_interfaces/`.

use serde::{Deserialize, Serialize};

/// A ROS 2 interface type and its full name (`package/msg/Name` or `package/srv/Name`).
pub trait Interface {
    /// The ROS 2 name, e.g. `sensor_msgs/msg/JointState`.
    const NAME: &'static str;
}

/// `interface!(Type, "pkg/msg/Name")` implements [`Interface`] (also for `scene_msgs`).
macro_rules! interface {
    ($t:ty, $name:literal) => {
        impl $crate::ros::msgs::Interface for $t {
            const NAME: &'static str = $name;
        }
    };
}
pub(super) use interface;

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, `< 1e9`.
    pub nanosec: u32,
}

/// `builtin_interfaces/msg/Duration`: a signed span of time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Duration {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, `< 1e9`.
    pub nanosec: u32,
}

impl Duration {
    /// The duration of `s` seconds (saturating at the i32 range; NaN gives zero).
    pub fn from_secs_f64(s: f64) -> Self {
        if !s.is_finite() {
            return Self::default();
        }
        let total = (s * 1e9).round();
        let max = f64::from(i32::MAX) * 1e9;
        let total = total.clamp(-max, max);
        let sec = (total / 1e9).floor();
        let nanosec = (total - sec * 1e9).clamp(0.0, 999_999_999.0);
        Self { sec: sec as i32, nanosec: nanosec as u32 }
    }

    /// Seconds as a float.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Coordinate frame.
    pub frame_id: String,
}

/// `std_msgs/msg/String` (CDR-identical to a bare string).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}

/// `sensor_msgs/msg/JointState`: positions (rad or m), velocities, efforts by joint name.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions, rad or m.
    pub position: Vec<f64>,
    /// Velocities, rad/s or m/s.
    pub velocity: Vec<f64>,
    /// Efforts, N·m or N.
    pub effort: Vec<f64>,
}

/// `trajectory_msgs/msg/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions, rad or m.
    pub positions: Vec<f64>,
    /// Velocities, rad/s or m/s.
    pub velocities: Vec<f64>,
    /// Accelerations, rad/s² or m/s².
    pub accelerations: Vec<f64>,
    /// Efforts.
    pub effort: Vec<f64>,
    /// Time of the point from the trajectory's start.
    pub time_from_start: Duration,
}

/// `trajectory_msgs/msg/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Header (stamp = start time).
    pub header: Header,
    /// Joint names, the order of every point's vectors.
    pub joint_names: Vec<String>,
    /// The samples.
    pub points: Vec<JointTrajectoryPoint>,
}

impl JointTrajectory {
    /// The state at its first point (names, positions, velocities); empty without points.
    pub fn start_state(&self) -> JointState {
        let Some(first) = self.points.first() else { return JointState::default() };
        JointState {
            header: self.header.clone(),
            name: self.joint_names.clone(),
            position: first.positions.clone(),
            velocity: first.velocities.clone(),
            effort: Vec::new(),
        }
    }
}

/// `gcs_planner_msgs/msg/JointGoal`: a point (positions) or a box (lower, upper) in joint
/// space, rad or m; `stop` asks for zero velocity there.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointGoal {
    /// A point goal (empty for a box).
    pub positions: Vec<f64>,
    /// Box lower corner.
    pub lower: Vec<f64>,
    /// Box upper corner.
    pub upper: Vec<f64>,
    /// Zero velocity at this waypoint.
    pub stop: bool,
}

/// `gcs_planner_msgs/msg/BezierSegment`: `q(t) = r((t − t_start)/duration)`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BezierSegment {
    /// Start time from the trajectory's start.
    pub t_start: Duration,
    /// Duration of the segment.
    pub duration: Duration,
    /// Number of joints n.
    pub dimension: u32,
    /// Control points, point by point (n values each).
    pub control_points: Vec<f64>,
    /// Subgraph of the segment's region.
    pub subgraph: String,
    /// Index of the region in its subgraph.
    pub region: u32,
}

/// `gcs_planner_msgs/msg/BezierTrajectory`: the exact planned trajectory.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BezierTrajectory {
    /// Header (stamp = start time).
    pub header: Header,
    /// Joint names, the order of the control points' coordinates.
    pub joint_names: Vec<String>,
    /// Segments in time order.
    pub segments: Vec<BezierSegment>,
}

/// The request of `gcs_planner_msgs/srv/PlanTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PlanTrajectoryRequest {
    /// Echoed in the response.
    pub request_id: String,
    /// Start state (no names: the latest `/joint_states`).
    pub start: JointState,
    /// Order of the goal vectors (empty: the robot's joint order).
    pub joint_names: Vec<String>,
    /// Waypoints and the final goal.
    pub goals: Vec<JointGoal>,
    /// Scaling of the velocity limits in (0, 1]; 0 means 1.
    pub velocity_scaling: f64,
    /// Scaling of the acceleration limits in (0, 1]; 0 means 1.
    pub acceleration_scaling: f64,
    /// Weight of the duration, 1/s (0: the node's default; negative: off).
    pub time_weight: f64,
    /// Weight of the path length, 1/rad (0: the node's default; negative: off).
    pub path_length_weight: f64,
    /// Weight of the smoothness regularization (0: the node's default; negative: off).
    pub smoothness_weight: f64,
    /// Planning budget (zero: the node's default).
    pub allowed_planning_time: Duration,
}

/// The response of `gcs_planner_msgs/srv/PlanTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PlanTrajectoryResponse {
    /// The request's id.
    pub request_id: String,
    /// One of [`error_codes`].
    pub error_code: i32,
    /// One line on what happened.
    pub message: String,
    /// Sampled trajectory, exact at waypoints.
    pub trajectory: JointTrajectory,
    /// The exact trajectory.
    pub bezier: BezierTrajectory,
    /// Duration of the trajectory.
    pub duration: Duration,
    /// Cost of the trajectory.
    pub cost: f64,
    /// Wall time of the solve, seconds.
    pub planning_time: f64,
    /// Regions of the segments, as `subgraph[index]`.
    pub region_path: Vec<String>,
}

/// The response's error codes (the values of `moveit_msgs/MoveItErrorCodes`).
pub mod error_codes {
    /// Planned.
    pub const SUCCESS: i32 = 1;
    /// Any other failure.
    pub const FAILURE: i32 = 99999;
    /// No trajectory found.
    pub const PLANNING_FAILED: i32 = -1;
    /// The found trajectory failed the checker.
    pub const INVALID_MOTION_PLAN: i32 = -2;
    /// The planning budget ran out.
    pub const TIMED_OUT: i32 = -6;
    /// Malformed goals (lengths, NaN, empty).
    pub const INVALID_GOAL_CONSTRAINTS: i32 = -16;
    /// Malformed start state (unknown joints, lengths, NaN).
    pub const INVALID_ROBOT_STATE: i32 = -17;
    /// No recent joint state to start from.
    pub const ROBOT_STATE_STALE: i32 = -23;
    /// The start is outside every region.
    pub const START_STATE_INVALID: i32 = -26;
    /// A goal is outside every region.
    pub const GOAL_STATE_INVALID: i32 = -27;
    /// The planning group is not the node's.
    pub const INVALID_GROUP_NAME: i32 = -15;
    /// A constraint names a link the robot does not have.
    pub const INVALID_LINK_NAME: i32 = -18;
    /// A constraint's frame is not one the node knows.
    pub const FRAME_TRANSFORM_FAILURE: i32 = -21;
    /// No configuration in the regions reaches a pose goal.
    pub const NO_IK_SOLUTION: i32 = -31;
}

interface!(Time, "builtin_interfaces/msg/Time");
interface!(Duration, "builtin_interfaces/msg/Duration");
interface!(Header, "std_msgs/msg/Header");
interface!(StringMsg, "std_msgs/msg/String");
interface!(JointState, "sensor_msgs/msg/JointState");
interface!(JointTrajectoryPoint, "trajectory_msgs/msg/JointTrajectoryPoint");
interface!(JointTrajectory, "trajectory_msgs/msg/JointTrajectory");
interface!(JointGoal, "gcs_planner_msgs/msg/JointGoal");
interface!(BezierSegment, "gcs_planner_msgs/msg/BezierSegment");
interface!(BezierTrajectory, "gcs_planner_msgs/msg/BezierTrajectory");
interface!(PlanTrajectoryRequest, "gcs_planner_msgs/srv/PlanTrajectory_Request");
interface!(PlanTrajectoryResponse, "gcs_planner_msgs/srv/PlanTrajectory_Response");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_round_trip_and_saturate() {
        for s in [0.0, 1.5, 12.602184, 1e-9, -0.25] {
            let d = Duration::from_secs_f64(s);
            assert!(d.nanosec < 1_000_000_000);
            assert!((d.as_secs_f64() - s).abs() < 1e-9, "{s} -> {d:?}");
        }
        assert_eq!(Duration::from_secs_f64(f64::NAN), Duration::default());
        assert_eq!(Duration::from_secs_f64(1e30).sec, i32::MAX);
    }
}
