//! MoveIt's motion-planning messages as CDR-exact Rust types (fields in `.msg` order, the same
//! primitive types), for `moveit_msgs/srv/GetMotionPlan` (MoveIt 2, `ros2` branch) and the
//! `geometry_msgs`, `sensor_msgs` and `trajectory_msgs` types they hold. `tests/ros_msgs.rs`
//! checks them against the definitions in `tests/data/ros_interfaces/`.

use super::msgs::{interface, Duration, Header, JointState, JointTrajectory};
use super::scene_msgs::{CollisionObject, Mesh, Pose, Quaternion, SolidPrimitive};
use serde::{Deserialize, Serialize};

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Transform` (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/Twist` (m/s, rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear (m/s).
    pub linear: Vector3,
    /// Angular (rad/s).
    pub angular: Vector3,
}

/// `geometry_msgs/msg/Wrench` (N, N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Wrench {
    /// Force (N).
    pub force: Vector3,
    /// Torque (N·m).
    pub torque: Vector3,
}

/// `geometry_msgs/msg/Accel` (m/s², rad/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Accel {
    /// Linear (m/s²).
    pub linear: Vector3,
    /// Angular (rad/s²).
    pub angular: Vector3,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Frame and time.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// `sensor_msgs/msg/MultiDOFJointState`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MultiDofJointState {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Joint transforms.
    pub transforms: Vec<Transform>,
    /// Joint twists.
    pub twist: Vec<Twist>,
    /// Joint wrenches.
    pub wrench: Vec<Wrench>,
}

/// `trajectory_msgs/msg/MultiDOFJointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MultiDofJointTrajectoryPoint {
    /// Transforms.
    pub transforms: Vec<Transform>,
    /// Velocities.
    pub velocities: Vec<Twist>,
    /// Accelerations.
    pub accelerations: Vec<Twist>,
    /// Time from the trajectory's start.
    pub time_from_start: Duration,
}

/// `trajectory_msgs/msg/MultiDOFJointTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MultiDofJointTrajectory {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// The samples.
    pub points: Vec<MultiDofJointTrajectoryPoint>,
}

/// `moveit_msgs/msg/AttachedCollisionObject`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct AttachedCollisionObject {
    /// The link it is attached to.
    pub link_name: String,
    /// The object.
    pub object: CollisionObject,
    /// Links it may touch.
    pub touch_links: Vec<String>,
    /// Posture for detaching.
    pub detach_posture: JointTrajectory,
    /// Weight (kg).
    pub weight: f64,
}

/// `moveit_msgs/msg/RobotState`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// Single-DOF joints.
    pub joint_state: JointState,
    /// Multi-DOF joints.
    pub multi_dof_joint_state: MultiDofJointState,
    /// Attached objects.
    pub attached_collision_objects: Vec<AttachedCollisionObject>,
    /// Whether this is a difference to the current state.
    pub is_diff: bool,
}

/// `moveit_msgs/msg/RobotTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotTrajectory {
    /// The single-DOF joints' trajectory.
    pub joint_trajectory: JointTrajectory,
    /// The multi-DOF joints' trajectory.
    pub multi_dof_joint_trajectory: MultiDofJointTrajectory,
}

/// `moveit_msgs/msg/JointConstraint`: `position` within `[-tolerance_below, +tolerance_above]`
/// (rad or m).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointConstraint {
    /// The joint.
    pub joint_name: String,
    /// Target (rad or m).
    pub position: f64,
    /// Allowed excess (rad or m).
    pub tolerance_above: f64,
    /// Allowed shortfall (rad or m).
    pub tolerance_below: f64,
    /// Weight.
    pub weight: f64,
}

/// `moveit_msgs/msg/BoundingVolume`: a union of primitives and meshes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BoundingVolume {
    /// Primitives.
    pub primitives: Vec<SolidPrimitive>,
    /// Their poses.
    pub primitive_poses: Vec<Pose>,
    /// Meshes.
    pub meshes: Vec<Mesh>,
    /// Their poses.
    pub mesh_poses: Vec<Pose>,
}

/// `moveit_msgs/msg/PositionConstraint`: a point of a link (`target_point_offset` in the
/// link's frame, m) inside `constraint_region` (in `header.frame_id`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PositionConstraint {
    /// The region's frame.
    pub header: Header,
    /// The link.
    pub link_name: String,
    /// The point in the link's frame (m).
    pub target_point_offset: Vector3,
    /// Where the point must be.
    pub constraint_region: BoundingVolume,
    /// Weight.
    pub weight: f64,
}

/// `moveit_msgs/msg/OrientationConstraint`: a link's orientation within tolerances (rad).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OrientationConstraint {
    /// The orientation's frame.
    pub header: Header,
    /// Target orientation.
    pub orientation: Quaternion,
    /// The link.
    pub link_name: String,
    /// Tolerance about x (rad).
    pub absolute_x_axis_tolerance: f64,
    /// Tolerance about y (rad).
    pub absolute_y_axis_tolerance: f64,
    /// Tolerance about z (rad).
    pub absolute_z_axis_tolerance: f64,
    /// 0: XYZ Euler angles, 1: rotation vector.
    pub parameterization: u8,
    /// Weight.
    pub weight: f64,
}

/// `moveit_msgs/msg/VisibilityConstraint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct VisibilityConstraint {
    /// Target disc radius (m).
    pub target_radius: f64,
    /// Target pose.
    pub target_pose: PoseStamped,
    /// Sides of the cone's polygon.
    pub cone_sides: i32,
    /// Sensor pose.
    pub sensor_pose: PoseStamped,
    /// Largest view angle (rad).
    pub max_view_angle: f64,
    /// Largest range angle (rad).
    pub max_range_angle: f64,
    /// Sensor axis: 0 z, 1 y, 2 x.
    pub sensor_view_direction: u8,
    /// Weight.
    pub weight: f64,
}

/// `moveit_msgs/msg/Constraints`: all of them at once.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Constraints {
    /// Name.
    pub name: String,
    /// Joint constraints.
    pub joint_constraints: Vec<JointConstraint>,
    /// Position constraints.
    pub position_constraints: Vec<PositionConstraint>,
    /// Orientation constraints.
    pub orientation_constraints: Vec<OrientationConstraint>,
    /// Visibility constraints.
    pub visibility_constraints: Vec<VisibilityConstraint>,
}

impl Constraints {
    /// Whether it constrains nothing.
    pub fn is_empty(&self) -> bool {
        self.joint_constraints.is_empty()
            && self.position_constraints.is_empty()
            && self.orientation_constraints.is_empty()
            && self.visibility_constraints.is_empty()
    }
}

/// `moveit_msgs/msg/WorkspaceParameters` (m).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WorkspaceParameters {
    /// Frame.
    pub header: Header,
    /// Lower corner (m).
    pub min_corner: Vector3,
    /// Upper corner (m).
    pub max_corner: Vector3,
}

/// `moveit_msgs/msg/TrajectoryConstraints`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrajectoryConstraints {
    /// Constraints along the trajectory.
    pub constraints: Vec<Constraints>,
}

/// `moveit_msgs/msg/CartesianPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CartesianPoint {
    /// Pose.
    pub pose: Pose,
    /// Velocity.
    pub velocity: Twist,
    /// Acceleration.
    pub acceleration: Accel,
}

/// `moveit_msgs/msg/CartesianTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CartesianTrajectoryPoint {
    /// The point.
    pub point: CartesianPoint,
    /// Time from the start.
    pub time_from_start: Duration,
}

/// `moveit_msgs/msg/CartesianTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CartesianTrajectory {
    /// Header.
    pub header: Header,
    /// The tracked frame.
    pub tracked_frame: String,
    /// The samples.
    pub points: Vec<CartesianTrajectoryPoint>,
}

/// `moveit_msgs/msg/GenericTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GenericTrajectory {
    /// Header.
    pub header: Header,
    /// Joint trajectories.
    pub joint_trajectory: Vec<JointTrajectory>,
    /// Cartesian trajectories.
    pub cartesian_trajectory: Vec<CartesianTrajectory>,
}

/// `moveit_msgs/msg/MotionPlanRequest`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MotionPlanRequest {
    /// Workspace bounds.
    pub workspace_parameters: WorkspaceParameters,
    /// Start state (`is_diff`: relative to the current state).
    pub start_state: RobotState,
    /// Alternative goals: any one of them.
    pub goal_constraints: Vec<Constraints>,
    /// Constraints along the path.
    pub path_constraints: Constraints,
    /// Constraints on the trajectory.
    pub trajectory_constraints: TrajectoryConstraints,
    /// Reference trajectories.
    pub reference_trajectories: Vec<GenericTrajectory>,
    /// Planning pipeline.
    pub pipeline_id: String,
    /// Planner.
    pub planner_id: String,
    /// Planning group.
    pub group_name: String,
    /// Attempts.
    pub num_planning_attempts: i32,
    /// Planning budget (s).
    pub allowed_planning_time: f64,
    /// Velocity scaling in (0, 1].
    pub max_velocity_scaling_factor: f64,
    /// Acceleration scaling in (0, 1].
    pub max_acceleration_scaling_factor: f64,
    /// Link of the Cartesian speed limit.
    pub cartesian_speed_limited_link: String,
    /// Cartesian speed limit (m/s).
    pub max_cartesian_speed: f64,
}

/// `moveit_msgs/msg/MoveItErrorCodes`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MoveItErrorCodes {
    /// The code (the values of [`error_codes`](super::msgs::error_codes)).
    pub val: i32,
    /// What happened.
    pub message: String,
    /// Who says so.
    pub source: String,
}

/// `moveit_msgs/msg/MotionPlanResponse`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MotionPlanResponse {
    /// The state the trajectory starts from.
    pub trajectory_start: RobotState,
    /// Planning group.
    pub group_name: String,
    /// The trajectory.
    pub trajectory: RobotTrajectory,
    /// Wall time of the solve (s).
    pub planning_time: f64,
    /// Outcome.
    pub error_code: MoveItErrorCodes,
}

/// The request of `moveit_msgs/srv/GetMotionPlan`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetMotionPlanRequest {
    /// The request.
    pub motion_plan_request: MotionPlanRequest,
}

/// The response of `moveit_msgs/srv/GetMotionPlan`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetMotionPlanResponse {
    /// The response.
    pub motion_plan_response: MotionPlanResponse,
}

/// `moveit_msgs/msg/DisplayTrajectory`: what RViz animates.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DisplayTrajectory {
    /// The robot's name.
    pub model_id: String,
    /// Trajectories, played in order.
    pub trajectory: Vec<RobotTrajectory>,
    /// The state they start from.
    pub trajectory_start: RobotState,
}

interface!(Vector3, "geometry_msgs/msg/Vector3");
interface!(Transform, "geometry_msgs/msg/Transform");
interface!(Twist, "geometry_msgs/msg/Twist");
interface!(Wrench, "geometry_msgs/msg/Wrench");
interface!(Accel, "geometry_msgs/msg/Accel");
interface!(PoseStamped, "geometry_msgs/msg/PoseStamped");
interface!(MultiDofJointState, "sensor_msgs/msg/MultiDOFJointState");
interface!(MultiDofJointTrajectoryPoint, "trajectory_msgs/msg/MultiDOFJointTrajectoryPoint");
interface!(MultiDofJointTrajectory, "trajectory_msgs/msg/MultiDOFJointTrajectory");
interface!(AttachedCollisionObject, "moveit_msgs/msg/AttachedCollisionObject");
interface!(RobotState, "moveit_msgs/msg/RobotState");
interface!(RobotTrajectory, "moveit_msgs/msg/RobotTrajectory");
interface!(JointConstraint, "moveit_msgs/msg/JointConstraint");
interface!(BoundingVolume, "moveit_msgs/msg/BoundingVolume");
interface!(PositionConstraint, "moveit_msgs/msg/PositionConstraint");
interface!(OrientationConstraint, "moveit_msgs/msg/OrientationConstraint");
interface!(VisibilityConstraint, "moveit_msgs/msg/VisibilityConstraint");
interface!(Constraints, "moveit_msgs/msg/Constraints");
interface!(WorkspaceParameters, "moveit_msgs/msg/WorkspaceParameters");
interface!(TrajectoryConstraints, "moveit_msgs/msg/TrajectoryConstraints");
interface!(CartesianPoint, "moveit_msgs/msg/CartesianPoint");
interface!(CartesianTrajectoryPoint, "moveit_msgs/msg/CartesianTrajectoryPoint");
interface!(CartesianTrajectory, "moveit_msgs/msg/CartesianTrajectory");
interface!(GenericTrajectory, "moveit_msgs/msg/GenericTrajectory");
interface!(MotionPlanRequest, "moveit_msgs/msg/MotionPlanRequest");
interface!(MoveItErrorCodes, "moveit_msgs/msg/MoveItErrorCodes");
interface!(MotionPlanResponse, "moveit_msgs/msg/MotionPlanResponse");
interface!(GetMotionPlanRequest, "moveit_msgs/srv/GetMotionPlan_Request");
interface!(GetMotionPlanResponse, "moveit_msgs/srv/GetMotionPlan_Response");
interface!(DisplayTrajectory, "moveit_msgs/msg/DisplayTrajectory");
