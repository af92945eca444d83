"""ROS 2 interface types as Eclipse Cyclone DDS (Python binding) IDL structs.

Each struct mirrors, field for field and in order, the ROS 2 message of the same name, under the
DDS type name that ROS 2's rosidl typesupport gives it (`pkg::msg::dds_::Name_`). On the wire
ROS 2 (rmw_cyclonedds) uses plain XCDR1 ("classic" CDR, encapsulation CDR_LE/CDR_BE) with final
extensibility, which is what these default to; writers and readers in client.py pin the data
representation to XCDR1 to match.

Sources of the field lists: tests/data/ros_interfaces/ (builtin_interfaces, std_msgs,
sensor_msgs, trajectory_msgs, geometry_msgs, shape_msgs, object_recognition_msgs, moveit_msgs)
and msg/ (gcs_planner_msgs). ROS `T[N]` is an IDL array (no length on the wire), `T[<=N]` a
bounded sequence, `byte` an octet.

Services: rmw_cyclonedds frames each request and each response with a 16-byte header, written
before the message's own fields (rmw_cyclonedds_cpp/src/serdata.hpp `cdds_request_header_t
{ uint64_t guid; int64_t seq; }`, Serialization.cpp `serialize_top_level(cursor, const
cdds_request_wrapper_t &)`: after the 4-byte encapsulation header it puts the guid's 8 bytes, then
the seq's 8 bytes, then the request or response fields). In XCDR1 two leading 8-byte members at
offset 0 and 8 serialize to exactly those bytes (no padding), and the message fields that follow
keep the same alignment, so the header is modelled as two leading fields `guid`, `seq`.
"""

from dataclasses import dataclass, field
from typing import List

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, byte, float32, float64, int32, int64, sequence, uint8, uint32, uint64

# ---------------------------------------------------------------------------------------------
# builtin_interfaces


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: int32 = 0
    nanosec: uint32 = 0


def duration_from_seconds(s: float) -> Duration:
    """A Duration from seconds (floor for the seconds, nanoseconds in [0, 1e9))."""
    ns = int(round(s * 1e9))
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def duration_to_seconds(d) -> float:
    return d.sec + d.nanosec * 1e-9


def time_now() -> Time:
    import time as _time

    ns = _time.time_ns()
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


# ---------------------------------------------------------------------------------------------
# std_msgs


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str = ""


# ---------------------------------------------------------------------------------------------
# sensor_msgs


@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header = field(default_factory=Header)
    name: sequence[str] = field(default_factory=list)
    position: sequence[float64] = field(default_factory=list)
    velocity: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# trajectory_msgs


@dataclass
class JointTrajectoryPoint(IdlStruct, typename="trajectory_msgs::msg::dds_::JointTrajectoryPoint_"):
    positions: sequence[float64] = field(default_factory=list)
    velocities: sequence[float64] = field(default_factory=list)
    accelerations: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)
    time_from_start: Duration = field(default_factory=Duration)


@dataclass
class JointTrajectory(IdlStruct, typename="trajectory_msgs::msg::dds_::JointTrajectory_"):
    header: Header = field(default_factory=Header)
    joint_names: sequence[str] = field(default_factory=list)
    points: sequence[JointTrajectoryPoint] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# geometry_msgs, shape_msgs, object_recognition_msgs, moveit_msgs


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Point32(IdlStruct, typename="geometry_msgs::msg::dds_::Point32_"):
    x: float32 = 0.0
    y: float32 = 0.0
    z: float32 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class Polygon(IdlStruct, typename="geometry_msgs::msg::dds_::Polygon_"):
    points: sequence[Point32] = field(default_factory=list)


BOX, SPHERE, CYLINDER, CONE, PRISM = 1, 2, 3, 4, 5


@dataclass
class SolidPrimitive(IdlStruct, typename="shape_msgs::msg::dds_::SolidPrimitive_"):
    type: uint8 = 0
    dimensions: sequence[float64, 3] = field(default_factory=list)
    polygon: Polygon = field(default_factory=Polygon)


@dataclass
class MeshTriangle(IdlStruct, typename="shape_msgs::msg::dds_::MeshTriangle_"):
    vertex_indices: array[uint32, 3] = field(default_factory=lambda: [0, 0, 0])


@dataclass
class Mesh(IdlStruct, typename="shape_msgs::msg::dds_::Mesh_"):
    triangles: sequence[MeshTriangle] = field(default_factory=list)
    vertices: sequence[Point] = field(default_factory=list)


@dataclass
class Plane(IdlStruct, typename="shape_msgs::msg::dds_::Plane_"):
    coef: array[float64, 4] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])


@dataclass
class ObjectType(IdlStruct, typename="object_recognition_msgs::msg::dds_::ObjectType_"):
    key: str = ""
    db: str = ""


ADD, REMOVE, APPEND, MOVE = 0, 1, 2, 3


@dataclass
class CollisionObject(IdlStruct, typename="moveit_msgs::msg::dds_::CollisionObject_"):
    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)
    id: str = ""
    type: ObjectType = field(default_factory=ObjectType)
    primitives: sequence[SolidPrimitive] = field(default_factory=list)
    primitive_poses: sequence[Pose] = field(default_factory=list)
    meshes: sequence[Mesh] = field(default_factory=list)
    mesh_poses: sequence[Pose] = field(default_factory=list)
    planes: sequence[Plane] = field(default_factory=list)
    plane_poses: sequence[Pose] = field(default_factory=list)
    subframe_names: sequence[str] = field(default_factory=list)
    subframe_poses: sequence[Pose] = field(default_factory=list)
    operation: byte = 0


# ---------------------------------------------------------------------------------------------
# gcs_planner_msgs (msg/)


@dataclass
class JointGoal(IdlStruct, typename="gcs_planner_msgs::msg::dds_::JointGoal_"):
    positions: sequence[float64] = field(default_factory=list)
    lower: sequence[float64] = field(default_factory=list)
    upper: sequence[float64] = field(default_factory=list)
    stop: bool = False


@dataclass
class BezierSegment(IdlStruct, typename="gcs_planner_msgs::msg::dds_::BezierSegment_"):
    t_start: Duration = field(default_factory=Duration)
    duration: Duration = field(default_factory=Duration)
    dimension: uint32 = 0
    control_points: sequence[float64] = field(default_factory=list)
    subgraph: str = ""
    region: uint32 = 0


@dataclass
class BezierTrajectory(IdlStruct, typename="gcs_planner_msgs::msg::dds_::BezierTrajectory_"):
    header: Header = field(default_factory=Header)
    joint_names: sequence[str] = field(default_factory=list)
    segments: sequence[BezierSegment] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# gcs_planner_msgs/srv/PlanTrajectory, as rmw_cyclonedds frames it (header first)

# Response constants (PlanTrajectory.srv, after moveit_msgs/MoveItErrorCodes).
SUCCESS = 1
FAILURE = 99999
PLANNING_FAILED = -1
INVALID_MOTION_PLAN = -2
TIMED_OUT = -6
START_STATE_INVALID = -26
GOAL_STATE_INVALID = -27
INVALID_ROBOT_STATE = -17
INVALID_GOAL_CONSTRAINTS = -16
ROBOT_STATE_STALE = -23

ERROR_CODE_NAMES = {
    SUCCESS: "SUCCESS",
    FAILURE: "FAILURE",
    PLANNING_FAILED: "PLANNING_FAILED",
    INVALID_MOTION_PLAN: "INVALID_MOTION_PLAN",
    TIMED_OUT: "TIMED_OUT",
    START_STATE_INVALID: "START_STATE_INVALID",
    GOAL_STATE_INVALID: "GOAL_STATE_INVALID",
    INVALID_ROBOT_STATE: "INVALID_ROBOT_STATE",
    INVALID_GOAL_CONSTRAINTS: "INVALID_GOAL_CONSTRAINTS",
    ROBOT_STATE_STALE: "ROBOT_STATE_STALE",
}


@dataclass
class PlanTrajectory_Request(IdlStruct, typename="gcs_planner_msgs::srv::dds_::PlanTrajectory_Request_"):
    # rmw_cyclonedds request header (cdds_request_header_t): the client's request-writer id
    # (its instance handle in rmw_cyclonedds) and the request's sequence number.
    guid: uint64 = 0
    seq: int64 = 0
    # PlanTrajectory.srv request fields.
    request_id: str = ""
    start: JointState = field(default_factory=JointState)
    joint_names: sequence[str] = field(default_factory=list)
    goals: sequence[JointGoal] = field(default_factory=list)
    velocity_scaling: float64 = 0.0
    acceleration_scaling: float64 = 0.0
    time_weight: float64 = 0.0
    path_length_weight: float64 = 0.0
    smoothness_weight: float64 = 0.0
    allowed_planning_time: Duration = field(default_factory=Duration)


@dataclass
class PlanTrajectory_Response(IdlStruct, typename="gcs_planner_msgs::srv::dds_::PlanTrajectory_Response_"):
    # rmw_cyclonedds reply header: echoes the request's guid and seq.
    guid: uint64 = 0
    seq: int64 = 0
    # PlanTrajectory.srv response fields.
    request_id: str = ""
    error_code: int32 = 0
    message: str = ""
    trajectory: JointTrajectory = field(default_factory=JointTrajectory)
    bezier: BezierTrajectory = field(default_factory=BezierTrajectory)
    duration: Duration = field(default_factory=Duration)
    cost: float64 = 0.0
    planning_time: float64 = 0.0
    region_path: sequence[str] = field(default_factory=list)


# Field lists (name order) of the ROS messages above, without the service header; selftest.py
# checks them against the .msg/.srv files so that a change there is noticed.
SERVICE_HEADER_FIELDS = ("guid", "seq")

ALL_TYPES: List[type] = [
    Time,
    Duration,
    Header,
    String,
    JointState,
    JointTrajectoryPoint,
    JointTrajectory,
    JointGoal,
    BezierSegment,
    BezierTrajectory,
    PlanTrajectory_Request,
    PlanTrajectory_Response,
]
