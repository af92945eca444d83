//! RViz's marker messages as CDR-exact Rust types (fields in `.msg` order, the same primitive
//! types): `visualization_msgs` Marker/MarkerArray/UVCoordinate/MeshFile, `std_msgs/ColorRGBA`
//! and `sensor_msgs/CompressedImage` (ROS 2 `common_interfaces`). `tests/ros_msgs.rs` checks
//! them against the definitions in `tests/data/ros_interfaces/`.

use super::moveit_msgs::Vector3;
use super::msgs::{interface, Duration, Header};
use super::scene_msgs::{Point, Pose};
use serde::{Deserialize, Serialize};

/// `std_msgs/msg/ColorRGBA` (components in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRgba {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}

/// `visualization_msgs/msg/UVCoordinate`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/msg/MeshFile`: a mesh sent inline.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// Its name (with the format's extension).
    pub filename: String,
    /// The file's bytes.
    pub data: Vec<u8>,
}

/// `sensor_msgs/msg/CompressedImage`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Header.
    pub header: Header,
    /// `jpeg` or `png`.
    pub format: String,
    /// The image's bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/msg/Marker`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Frame and time.
    pub header: Header,
    /// Namespace: with `id`, the marker's identity.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// One of [`marker`].
    #[serde(rename = "type")]
    pub kind: i32,
    /// ADD, DELETE or DELETEALL ([`marker`]).
    pub action: i32,
    /// Pose in the header's frame.
    pub pose: Pose,
    /// Size (m; for lines, `x` is the width).
    pub scale: Vector3,
    /// Colour.
    pub color: ColorRgba,
    /// How long it stays (zero: until replaced).
    pub lifetime: Duration,
    /// Whether it follows its frame.
    pub frame_locked: bool,
    /// Points of lines, lists and triangles (m).
    pub points: Vec<Point>,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<ColorRgba>,
    /// Texture resource.
    pub texture_resource: String,
    /// Texture image.
    pub texture: CompressedImage,
    /// Texture coordinates.
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text of TEXT_VIEW_FACING.
    pub text: String,
    /// Mesh of MESH_RESOURCE (`package://`, `file://`).
    pub mesh_resource: String,
    /// An inline mesh.
    pub mesh_file: MeshFile,
    /// Whether the mesh's own materials are used.
    pub mesh_use_embedded_materials: bool,
}

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers, applied in order.
    pub markers: Vec<Marker>,
}

/// Marker types and actions (the constants of `visualization_msgs/msg/Marker`).
pub mod marker {
    /// An arrow.
    pub const ARROW: i32 = 0;
    /// A box (`scale` = sides).
    pub const CUBE: i32 = 1;
    /// An ellipsoid (`scale` = diameters).
    pub const SPHERE: i32 = 2;
    /// A cylinder along z (`scale` = diameters and height).
    pub const CYLINDER: i32 = 3;
    /// A polyline through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Segments between pairs of `points`.
    pub const LINE_LIST: i32 = 5;
    /// Text facing the viewer.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// A mesh file.
    pub const MESH_RESOURCE: i32 = 10;
    /// Triangles of `points`, three at a time.
    pub const TRIANGLE_LIST: i32 = 11;
    /// Add or replace.
    pub const ADD: i32 = 0;
    /// Remove every marker (of the namespace, when given).
    pub const DELETEALL: i32 = 3;
}

interface!(ColorRgba, "std_msgs/msg/ColorRGBA");
interface!(UvCoordinate, "visualization_msgs/msg/UVCoordinate");
interface!(MeshFile, "visualization_msgs/msg/MeshFile");
interface!(CompressedImage, "sensor_msgs/msg/CompressedImage");
interface!(Marker, "visualization_msgs/msg/Marker");
interface!(MarkerArray, "visualization_msgs/msg/MarkerArray");
