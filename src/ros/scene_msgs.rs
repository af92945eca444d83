//! The scene messages the node reads, as CDR-exact Rust types (fields in `.msg` order, the
//! same primitive types; fixed-size arrays as Rust arrays, which CDR writes without a
//! length): `geometry_msgs` Point/Point32/Quaternion/Pose/Polygon, `shape_msgs`
//! SolidPrimitive/MeshTriangle/Mesh/Plane, `object_recognition_msgs/ObjectType` and
//! `moveit_msgs/CollisionObject` (MoveIt 2, `ros2` branch). `tests/ros_msgs.rs` checks them
//! against the definitions in `tests/data/ros_interfaces/`.

use super::msgs::{interface, Header};
use serde::{Deserialize, Serialize};

/// `geometry_msgs/msg/Point` (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}

/// `geometry_msgs/msg/Point32` (m, single precision).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point32 {
    /// x (m).
    pub x: f32,
    /// y (m).
    pub y: f32,
    /// z (m).
    pub z: f32,
}

/// `geometry_msgs/msg/Quaternion` (x, y, z, w; identity by default as in ROS 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position (m).
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/Polygon`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Polygon {
    /// Its vertices.
    pub points: Vec<Point32>,
}

/// `shape_msgs/msg/SolidPrimitive`: `dimensions` (a `float64[<=3]`) by `type`: BOX x, y, z;
/// SPHERE radius; CYLINDER and CONE height, radius (along z); PRISM height (the polygon in
/// the xy-plane extruded along z).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SolidPrimitive {
    /// One of [`primitive`].
    #[serde(rename = "type")]
    pub kind: u8,
    /// Dimensions (m).
    pub dimensions: Vec<f64>,
    /// The prism's cross-section.
    pub polygon: Polygon,
}

/// Values of [`SolidPrimitive::kind`].
pub mod primitive {
    /// A box.
    pub const BOX: u8 = 1;
    /// A sphere.
    pub const SPHERE: u8 = 2;
    /// A cylinder.
    pub const CYLINDER: u8 = 3;
    /// A cone.
    pub const CONE: u8 = 4;
    /// A prism.
    pub const PRISM: u8 = 5;
}

/// `shape_msgs/msg/MeshTriangle`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MeshTriangle {
    /// Indices into the mesh's vertices.
    pub vertex_indices: [u32; 3],
}

/// `shape_msgs/msg/Mesh`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Mesh {
    /// Triangles.
    pub triangles: Vec<MeshTriangle>,
    /// Vertices (m).
    pub vertices: Vec<Point>,
}

/// `shape_msgs/msg/Plane`: `a x + b y + c z + d = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Plane {
    /// a, b, c, d.
    pub coef: [f64; 4],
}

/// `object_recognition_msgs/msg/ObjectType`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ObjectType {
    /// Object key in the database.
    pub key: String,
    /// The database.
    pub db: String,
}

/// `moveit_msgs/msg/CollisionObject`: shapes posed relative to `pose`, which is in
/// `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CollisionObject {
    /// Frame of `pose`.
    pub header: Header,
    /// The object's pose.
    pub pose: Pose,
    /// Its name.
    pub id: String,
    /// Database type (unused).
    #[serde(rename = "type")]
    pub object_type: ObjectType,
    /// Solid primitives.
    pub primitives: Vec<SolidPrimitive>,
    /// Their poses relative to `pose`.
    pub primitive_poses: Vec<Pose>,
    /// Meshes (used as convex hulls).
    pub meshes: Vec<Mesh>,
    /// Their poses.
    pub mesh_poses: Vec<Pose>,
    /// Planes.
    pub planes: Vec<Plane>,
    /// Their poses.
    pub plane_poses: Vec<Pose>,
    /// Named subframes (accepted, unused).
    pub subframe_names: Vec<String>,
    /// Their poses.
    pub subframe_poses: Vec<Pose>,
    /// One of [`operation`].
    pub operation: u8,
}

/// Values of [`CollisionObject::operation`].
pub mod operation {
    /// Add, replacing an object of the same id.
    pub const ADD: u8 = 0;
    /// Remove (an empty id removes all).
    pub const REMOVE: u8 = 1;
    /// Add shapes to an object.
    pub const APPEND: u8 = 2;
    /// Move an object to a new pose.
    pub const MOVE: u8 = 3;
}

interface!(Point, "geometry_msgs/msg/Point");
interface!(Point32, "geometry_msgs/msg/Point32");
interface!(Quaternion, "geometry_msgs/msg/Quaternion");
interface!(Pose, "geometry_msgs/msg/Pose");
interface!(Polygon, "geometry_msgs/msg/Polygon");
interface!(SolidPrimitive, "shape_msgs/msg/SolidPrimitive");
interface!(MeshTriangle, "shape_msgs/msg/MeshTriangle");
interface!(Mesh, "shape_msgs/msg/Mesh");
interface!(Plane, "shape_msgs/msg/Plane");
interface!(ObjectType, "object_recognition_msgs/msg/ObjectType");
interface!(CollisionObject, "moveit_msgs/msg/CollisionObject");
