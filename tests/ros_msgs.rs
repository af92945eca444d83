//! The Rust message types of `src/ros/msgs.rs` have exactly the fields of their ROS 2
//! definitions, in order and with the same types: the `.msg`/`.srv` files of `msg/` (our
//! package) and `tests/data/ros_interfaces/` (the standard ones) are parsed, and each Rust
//! type is serialized through a serde serializer that records its shape (field names, order,
//! primitive kinds, element types), which is what a CDR encoder walks.

use gcs_planner::ros::moveit_msgs::*;
use gcs_planner::ros::msgs::*;
use gcs_planner::ros::scene_msgs::*;
use gcs_planner::ros::viz_msgs::*;
use serde::ser::{self, Serialize};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The shape of a serialized value.
#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Bool,
    U8,
    I32,
    U32,
    F32,
    F64,
    Str,
    /// A fixed-size array (CDR: no length) of `n` elements of a shape.
    Array(usize, Box<Shape>),
    /// A sequence and the shape of its first element (None: empty).
    Seq(Option<Box<Shape>>),
    Struct(Vec<(String, Shape)>),
}

#[derive(Debug)]
struct Unsupported(String);
impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for Unsupported {}
impl ser::Error for Unsupported {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Unsupported(msg.to_string())
    }
}

struct Rec;
struct SeqRec(Option<Shape>);
struct StructRec(Vec<(String, Shape)>);
/// A Rust array `[T; n]` (serde writes it as a tuple): its length and element shape.
struct TupleRec(usize, Option<Shape>);

impl ser::SerializeTuple for TupleRec {
    type Ok = Shape;
    type Error = Unsupported;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Unsupported> {
        let s = v.serialize(Rec)?;
        match &self.1 {
            Some(first) if *first != s => unsupported("a tuple of mixed types"),
            _ => {
                self.1 = Some(s);
                Ok(())
            }
        }
    }
    fn end(self) -> Result<Shape, Unsupported> {
        match self.1 {
            Some(e) => Ok(Shape::Array(self.0, Box::new(e))),
            None => unsupported("an empty array"),
        }
    }
}

fn unsupported<T>(what: &str) -> Result<T, Unsupported> {
    Err(Unsupported(format!("{what} is not a ROS 2 message type used here")))
}

impl ser::Serializer for Rec {
    type Ok = Shape;
    type Error = Unsupported;
    type SerializeSeq = SeqRec;
    type SerializeTuple = TupleRec;
    type SerializeTupleStruct = ser::Impossible<Shape, Unsupported>;
    type SerializeTupleVariant = ser::Impossible<Shape, Unsupported>;
    type SerializeMap = ser::Impossible<Shape, Unsupported>;
    type SerializeStruct = StructRec;
    type SerializeStructVariant = ser::Impossible<Shape, Unsupported>;
    fn serialize_bool(self, _: bool) -> Result<Shape, Unsupported> {
        Ok(Shape::Bool)
    }
    fn serialize_i8(self, _: i8) -> Result<Shape, Unsupported> {
        unsupported("i8")
    }
    fn serialize_i16(self, _: i16) -> Result<Shape, Unsupported> {
        unsupported("i16")
    }
    fn serialize_i32(self, _: i32) -> Result<Shape, Unsupported> {
        Ok(Shape::I32)
    }
    fn serialize_i64(self, _: i64) -> Result<Shape, Unsupported> {
        unsupported("i64")
    }
    fn serialize_u8(self, _: u8) -> Result<Shape, Unsupported> {
        Ok(Shape::U8)
    }
    fn serialize_u16(self, _: u16) -> Result<Shape, Unsupported> {
        unsupported("u16")
    }
    fn serialize_u32(self, _: u32) -> Result<Shape, Unsupported> {
        Ok(Shape::U32)
    }
    fn serialize_u64(self, _: u64) -> Result<Shape, Unsupported> {
        unsupported("u64")
    }
    fn serialize_f32(self, _: f32) -> Result<Shape, Unsupported> {
        Ok(Shape::F32)
    }
    fn serialize_f64(self, _: f64) -> Result<Shape, Unsupported> {
        Ok(Shape::F64)
    }
    fn serialize_char(self, _: char) -> Result<Shape, Unsupported> {
        unsupported("char")
    }
    fn serialize_str(self, _: &str) -> Result<Shape, Unsupported> {
        Ok(Shape::Str)
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<Shape, Unsupported> {
        unsupported("bytes")
    }
    fn serialize_none(self) -> Result<Shape, Unsupported> {
        unsupported("Option")
    }
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<Shape, Unsupported> {
        unsupported("Option")
    }
    fn serialize_unit(self) -> Result<Shape, Unsupported> {
        unsupported("unit")
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Shape, Unsupported> {
        unsupported("unit struct")
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<Shape, Unsupported> {
        unsupported("enum")
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Shape, Unsupported> {
        v.serialize(Rec)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Shape, Unsupported> {
        unsupported("enum")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<SeqRec, Unsupported> {
        Ok(SeqRec(None))
    }
    fn serialize_tuple(self, n: usize) -> Result<TupleRec, Unsupported> {
        Ok(TupleRec(n, None))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Unsupported> {
        unsupported("tuple struct")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Unsupported> {
        unsupported("enum")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Unsupported> {
        unsupported("map")
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<StructRec, Unsupported> {
        Ok(StructRec(Vec::new()))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Unsupported> {
        unsupported("enum")
    }
}

impl ser::SerializeSeq for SeqRec {
    type Ok = Shape;
    type Error = Unsupported;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Unsupported> {
        let s = v.serialize(Rec)?;
        if self.0.is_none() {
            self.0 = Some(s);
        }
        Ok(())
    }
    fn end(self) -> Result<Shape, Unsupported> {
        Ok(Shape::Seq(self.0.map(Box::new)))
    }
}

impl ser::SerializeStruct for StructRec {
    type Ok = Shape;
    type Error = Unsupported;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), Unsupported> {
        self.0.push((key.to_string(), v.serialize(Rec)?));
        Ok(())
    }
    fn end(self) -> Result<Shape, Unsupported> {
        Ok(Shape::Struct(self.0))
    }
}

fn shape_of<T: Serialize>(v: &T) -> Shape {
    v.serialize(Rec).expect("a message type")
}

/// Interface definitions by full name (`pkg/msg/Name`, `pkg/srv/Name_Request`, …): field lists.
type Defs = HashMap<String, Vec<(String, String)>>;

/// `type name` lines of a definition (comments, blank lines and constants skipped).
fn fields(text: &str) -> Vec<(String, String)> {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        // A constant is `type NAME=value` (the `=` of a bounded type `T[<=N]` is not one).
        .filter(|l| {
            !l.is_empty() && !l.split_once(char::is_whitespace).is_some_and(|(_, rest)| rest.contains('='))
        })
        .map(|l| {
            let mut it = l.split_whitespace();
            let ty = it.next().expect("type").to_string();
            let name = it.next().unwrap_or_else(|| panic!("no field name in `{l}`")).to_string();
            (ty, name)
        })
        .collect()
}

fn load(root: &Path, package: &str, defs: &mut Defs) {
    for kind in ["msg", "srv"] {
        let Ok(dir) = std::fs::read_dir(root.join(kind)) else { continue };
        for entry in dir.flatten() {
            let path = entry.path();
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
            let text = std::fs::read_to_string(&path).expect("readable definition");
            if kind == "srv" {
                let (req, resp) = text.split_once("\n---").expect("a service has ---");
                defs.insert(format!("{package}/srv/{stem}_Request"), fields(req));
                defs.insert(format!("{package}/srv/{stem}_Response"), fields(resp));
            } else if path.extension().is_some_and(|e| e == "msg") {
                defs.insert(format!("{package}/msg/{stem}"), fields(&text));
            }
        }
    }
}

fn all_definitions() -> Defs {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut defs = Defs::new();
    load(&here.join("msg"), "gcs_planner_msgs", &mut defs);
    let std = here.join("tests/data/ros_interfaces");
    for pkg in [
        "builtin_interfaces",
        "std_msgs",
        "sensor_msgs",
        "trajectory_msgs",
        "geometry_msgs",
        "shape_msgs",
        "object_recognition_msgs",
        "moveit_msgs",
        "visualization_msgs",
    ] {
        // The standard packages are stored flat: tests/data/ros_interfaces/<pkg>/<Name>.msg.
        for entry in std::fs::read_dir(std.join(pkg)).expect("standard definitions").flatten() {
            let path = entry.path();
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or_default();
            if ext != "msg" && ext != "srv" {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("readable");
            if ext == "srv" {
                let (req, resp) = text.split_once("\n---").expect("a service has ---");
                defs.insert(format!("{pkg}/srv/{stem}_Request"), fields(req));
                defs.insert(format!("{pkg}/srv/{stem}_Response"), fields(resp));
            } else {
                defs.insert(format!("{pkg}/msg/{stem}"), fields(&text));
            }
        }
    }
    defs
}

/// The expected shape of ROS type `ty` used inside package `pkg`; sequences of structs are
/// compared against the first element of the sample.
fn expected(defs: &Defs, pkg: &str, ty: &str) -> Shape {
    if let Some(elem) = ty.strip_suffix("[]") {
        return Shape::Seq(Some(Box::new(expected(defs, pkg, elem))));
    }
    // `T[<=N]` (bounded: a sequence in CDR) and `T[N]` (fixed: no length).
    if let Some((elem, rest)) = ty.strip_suffix(']').and_then(|t| t.split_once('[')) {
        let elem = Box::new(expected(defs, pkg, elem));
        return match rest.strip_prefix("<=") {
            Some(_) => Shape::Seq(Some(elem)),
            None => Shape::Array(rest.parse().unwrap_or_else(|_| panic!("array size in `{ty}`")), elem),
        };
    }
    match ty {
        "bool" => Shape::Bool,
        "uint8" | "byte" => Shape::U8,
        "float32" => Shape::F32,
        "int32" => Shape::I32,
        "uint32" => Shape::U32,
        "float64" => Shape::F64,
        "string" => Shape::Str,
        _ => {
            let full = match ty.split_once('/') {
                Some((p, name)) => format!("{p}/msg/{name}"),
                None => format!("{pkg}/msg/{ty}"),
            };
            struct_shape(defs, &full)
        }
    }
}

fn struct_shape(defs: &Defs, full: &str) -> Shape {
    let f = defs.get(full).unwrap_or_else(|| panic!("no definition of {full}"));
    let pkg = full.split('/').next().unwrap_or_default();
    Shape::Struct(f.iter().map(|(ty, name)| (name.clone(), expected(defs, pkg, ty))).collect())
}

/// Compares an actual shape (from a sample whose sequences have one element each) with the
/// expected one; returns the first difference as a path.
fn diff(actual: &Shape, expected: &Shape, at: &str) -> Option<String> {
    match (actual, expected) {
        (Shape::Struct(a), Shape::Struct(e)) => {
            let (an, en): (Vec<_>, Vec<_>) =
                (a.iter().map(|f| &f.0).collect(), e.iter().map(|f| &f.0).collect());
            if an != en {
                return Some(format!("{at}: fields {an:?}, definition {en:?}"));
            }
            a.iter().zip(e).find_map(|((n, sa), (_, se))| diff(sa, se, &format!("{at}.{n}")))
        }
        (Shape::Seq(Some(a)), Shape::Seq(Some(e))) => diff(a, e, &format!("{at}[]")),
        (Shape::Seq(None), Shape::Seq(_)) => Some(format!("{at}: the sample's sequence is empty")),
        (a, e) if a == e => None,
        (a, e) => Some(format!("{at}: {a:?} where the definition has {e:?}")),
    }
}

fn sample_state() -> JointState {
    JointState {
        header: Header::default(),
        name: vec![String::new()],
        position: vec![0.0],
        velocity: vec![0.0],
        effort: vec![0.0],
    }
}

fn sample_trajectory() -> JointTrajectory {
    JointTrajectory {
        header: Header::default(),
        joint_names: vec![String::new()],
        points: vec![JointTrajectoryPoint {
            positions: vec![0.0],
            velocities: vec![0.0],
            accelerations: vec![0.0],
            effort: vec![0.0],
            time_from_start: Duration::default(),
        }],
    }
}

fn sample_bezier() -> BezierTrajectory {
    BezierTrajectory {
        header: Header::default(),
        joint_names: vec![String::new()],
        segments: vec![BezierSegment { control_points: vec![0.0], ..BezierSegment::default() }],
    }
}

fn check<T: Serialize + Interface>(defs: &Defs, sample: &T) {
    let want = struct_shape(defs, T::NAME);
    if let Some(d) = diff(&shape_of(sample), &want, T::NAME) {
        panic!("{d}");
    }
}

#[test]
fn every_message_type_has_the_fields_of_its_definition() {
    let defs = all_definitions();
    check(&defs, &Time::default());
    check(&defs, &Duration::default());
    check(&defs, &Header::default());
    check(&defs, &StringMsg::default());
    check(&defs, &sample_state());
    check(&defs, &sample_trajectory().points[0]);
    check(&defs, &sample_trajectory());
    check(&defs, &JointGoal { positions: vec![0.0], lower: vec![0.0], upper: vec![0.0], stop: false });
    check(&defs, &sample_bezier().segments[0]);
    check(&defs, &sample_bezier());
    let goal = JointGoal { positions: vec![0.0], lower: vec![0.0], upper: vec![0.0], stop: true };
    check(
        &defs,
        &PlanTrajectoryRequest {
            start: sample_state(),
            joint_names: vec![String::new()],
            goals: vec![goal],
            ..PlanTrajectoryRequest::default()
        },
    );
    check(
        &defs,
        &PlanTrajectoryResponse {
            trajectory: sample_trajectory(),
            bezier: sample_bezier(),
            region_path: vec![String::new()],
            ..PlanTrajectoryResponse::default()
        },
    );
}

fn sample_object() -> CollisionObject {
    let pose = Pose::default();
    CollisionObject {
        primitives: vec![SolidPrimitive {
            kind: primitive::BOX,
            dimensions: vec![0.1],
            polygon: Polygon { points: vec![Point32::default()] },
        }],
        primitive_poses: vec![pose],
        meshes: vec![Mesh { triangles: vec![MeshTriangle::default()], vertices: vec![Point::default()] }],
        mesh_poses: vec![pose],
        planes: vec![Plane::default()],
        plane_poses: vec![pose],
        subframe_names: vec![String::new()],
        subframe_poses: vec![pose],
        ..CollisionObject::default()
    }
}

#[test]
fn every_scene_message_type_has_the_fields_of_its_definition() {
    let defs = all_definitions();
    let o = sample_object();
    check(&defs, &Point::default());
    check(&defs, &Point32::default());
    check(&defs, &Quaternion::default());
    check(&defs, &Pose::default());
    check(&defs, &o.primitives[0].polygon);
    check(&defs, &o.primitives[0]);
    check(&defs, &o.meshes[0].triangles[0]);
    check(&defs, &o.meshes[0]);
    check(&defs, &o.planes[0]);
    check(&defs, &ObjectType::default());
    check(&defs, &o);
}

#[test]
fn the_checker_catches_a_swapped_or_renamed_field() {
    // A type with JointState's fields in another order must not pass.
    #[derive(serde::Serialize)]
    struct Swapped {
        header: Header,
        position: Vec<f64>,
        name: Vec<String>,
        velocity: Vec<f64>,
        effort: Vec<f64>,
    }
    let defs = all_definitions();
    let s = Swapped {
        header: Header::default(),
        position: vec![0.0],
        name: vec![String::new()],
        velocity: vec![0.0],
        effort: vec![0.0],
    };
    let d = diff(&shape_of(&s), &struct_shape(&defs, "sensor_msgs/msg/JointState"), "JointState");
    assert!(d.is_some_and(|d| d.contains("fields")));
    // And a field of the wrong primitive type.
    #[derive(serde::Serialize)]
    struct WrongType {
        sec: u32,
        nanosec: u32,
    }
    let d = diff(&shape_of(&WrongType { sec: 0, nanosec: 0 }), &struct_shape(&defs, Time::NAME), "Time");
    assert!(d.is_some_and(|d| d.contains("U32")));
    // And a fixed array given as a sequence (CDR would add a length).
    #[derive(serde::Serialize)]
    struct SeqPlane {
        coef: Vec<f64>,
    }
    let d = diff(&shape_of(&SeqPlane { coef: vec![0.0] }), &struct_shape(&defs, Plane::NAME), "Plane");
    assert!(d.is_some_and(|d| d.contains("Array")));
}

#[test]
fn the_package_lists_every_interface_it_defines() {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("msg");
    let cmake = std::fs::read_to_string(here.join("CMakeLists.txt")).expect("CMakeLists.txt");
    let xml = std::fs::read_to_string(here.join("package.xml")).expect("package.xml");
    assert!(xml.contains("<name>gcs_planner_msgs</name>") && xml.contains("rosidl_interface_packages"));
    for kind in ["msg", "srv"] {
        for entry in std::fs::read_dir(here.join(kind)).expect("interface dir").flatten() {
            let name = format!("{kind}/{}", entry.file_name().to_string_lossy());
            assert!(cmake.contains(&format!("\"{name}\"")), "{name} missing from rosidl_generate_interfaces");
        }
    }
}

fn sample_robot_state() -> RobotState {
    RobotState {
        joint_state: sample_state(),
        multi_dof_joint_state: MultiDofJointState {
            joint_names: vec![String::new()],
            transforms: vec![Transform::default()],
            twist: vec![Twist::default()],
            wrench: vec![Wrench::default()],
            ..MultiDofJointState::default()
        },
        attached_collision_objects: vec![AttachedCollisionObject {
            object: sample_object(),
            touch_links: vec![String::new()],
            detach_posture: sample_trajectory(),
            ..AttachedCollisionObject::default()
        }],
        is_diff: false,
    }
}

fn sample_robot_trajectory() -> RobotTrajectory {
    RobotTrajectory {
        joint_trajectory: sample_trajectory(),
        multi_dof_joint_trajectory: MultiDofJointTrajectory {
            joint_names: vec![String::new()],
            points: vec![MultiDofJointTrajectoryPoint {
                transforms: vec![Transform::default()],
                velocities: vec![Twist::default()],
                accelerations: vec![Twist::default()],
                ..MultiDofJointTrajectoryPoint::default()
            }],
            ..MultiDofJointTrajectory::default()
        },
    }
}

fn sample_constraints() -> Constraints {
    let o = sample_object();
    Constraints {
        joint_constraints: vec![JointConstraint::default()],
        position_constraints: vec![PositionConstraint {
            constraint_region: BoundingVolume {
                primitives: o.primitives.clone(),
                primitive_poses: o.primitive_poses.clone(),
                meshes: o.meshes.clone(),
                mesh_poses: o.mesh_poses.clone(),
            },
            ..PositionConstraint::default()
        }],
        orientation_constraints: vec![OrientationConstraint::default()],
        visibility_constraints: vec![VisibilityConstraint::default()],
        ..Constraints::default()
    }
}

fn sample_motion_plan_request() -> MotionPlanRequest {
    MotionPlanRequest {
        start_state: sample_robot_state(),
        goal_constraints: vec![sample_constraints()],
        path_constraints: sample_constraints(),
        trajectory_constraints: TrajectoryConstraints { constraints: vec![sample_constraints()] },
        reference_trajectories: vec![GenericTrajectory {
            joint_trajectory: vec![sample_trajectory()],
            cartesian_trajectory: vec![CartesianTrajectory {
                points: vec![CartesianTrajectoryPoint::default()],
                ..CartesianTrajectory::default()
            }],
            ..GenericTrajectory::default()
        }],
        ..MotionPlanRequest::default()
    }
}

#[test]
fn every_moveit_message_type_has_the_fields_of_its_definition() {
    let defs = all_definitions();
    let req = sample_motion_plan_request();
    check(&defs, &Vector3::default());
    check(&defs, &Transform::default());
    check(&defs, &Twist::default());
    check(&defs, &Wrench::default());
    check(&defs, &Accel::default());
    check(&defs, &PoseStamped::default());
    check(&defs, &req.start_state.multi_dof_joint_state);
    let traj = sample_robot_trajectory();
    check(&defs, &traj.multi_dof_joint_trajectory.points[0]);
    check(&defs, &traj.multi_dof_joint_trajectory);
    check(&defs, &req.start_state.attached_collision_objects[0]);
    check(&defs, &req.start_state);
    check(&defs, &traj);
    let c = &req.goal_constraints[0];
    check(&defs, &c.joint_constraints[0]);
    check(&defs, &c.position_constraints[0].constraint_region);
    check(&defs, &c.position_constraints[0]);
    check(&defs, &c.orientation_constraints[0]);
    check(&defs, &c.visibility_constraints[0]);
    check(&defs, c);
    check(&defs, &WorkspaceParameters::default());
    check(&defs, &req.trajectory_constraints);
    let generic = &req.reference_trajectories[0];
    check(&defs, &generic.cartesian_trajectory[0].points[0].point);
    check(&defs, &generic.cartesian_trajectory[0].points[0]);
    check(&defs, &generic.cartesian_trajectory[0]);
    check(&defs, generic);
    check(&defs, &req);
    check(&defs, &MoveItErrorCodes::default());
    let resp = MotionPlanResponse {
        trajectory_start: sample_robot_state(),
        trajectory: sample_robot_trajectory(),
        ..MotionPlanResponse::default()
    };
    check(&defs, &resp);
    check(&defs, &GetMotionPlanRequest { motion_plan_request: req });
    check(&defs, &GetMotionPlanResponse { motion_plan_response: resp });
    check(
        &defs,
        &DisplayTrajectory {
            trajectory: vec![sample_robot_trajectory()],
            trajectory_start: sample_robot_state(),
            ..DisplayTrajectory::default()
        },
    );
}

#[test]
fn every_marker_message_type_has_the_fields_of_its_definition() {
    let defs = all_definitions();
    let m = Marker {
        points: vec![Point::default()],
        colors: vec![ColorRgba::default()],
        texture: CompressedImage { data: vec![0], ..CompressedImage::default() },
        uv_coordinates: vec![UvCoordinate::default()],
        mesh_file: MeshFile { data: vec![0], ..MeshFile::default() },
        ..Marker::default()
    };
    check(&defs, &ColorRgba::default());
    check(&defs, &UvCoordinate::default());
    check(&defs, &m.mesh_file);
    check(&defs, &m.texture);
    check(&defs, &m);
    check(&defs, &MarkerArray { markers: vec![m] });
}
