//! The robot's kinematic tree read from a URDF (file or string, as it arrives on
//! `/robot_description`): links with their collision geometry, joints with their origins and
//! limits, and the configuration coordinates q (one per revolute, continuous or prismatic
//! joint; x, y and yaw for planar joints; x, y, z, roll, pitch and yaw for floating
//! joints), in URDF joint order.

use super::error::{finite, RobotError};
use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// One elementary motion of a coordinate, in the frame it acts in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Rotation by q rad about the unit axis.
    Revolute(Unit<Vector3<f64>>),
    /// Translation by q m along the unit axis.
    Prismatic(Unit<Vector3<f64>>),
}

impl Motion {
    /// The transform of this motion at coordinate value `q`.
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        match self {
            Motion::Revolute(a) => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(a, q))
            }
            Motion::Prismatic(a) => {
                Isometry3::from_parts(Translation3::from(a.into_inner() * q), UnitQuaternion::identity())
            }
        }
    }
}

/// One configuration coordinate with its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// The joint name, or `joint/x` etc. for multi-DOF joints.
    pub name: String,
    /// Index of its joint in [`RobotModel::joints`].
    pub joint: usize,
    /// Its motion.
    pub motion: Motion,
    /// Position limits (rad or m; infinite for continuous, planar and floating joints).
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s; infinite when the URDF gives none).
    pub velocity: f64,
    /// Acceleration limit (rad/s² or m/s²; from `drake:acceleration`, else infinite).
    pub acceleration: f64,
    /// Effort limit (N·m or N; infinite when none).
    pub effort: f64,
    /// True for continuous revolute joints (angle wraps around).
    pub continuous: bool,
}

/// Joint types of the URDF that the model represents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Welded: no coordinate.
    Fixed,
    /// One rotation with limits.
    Revolute,
    /// One rotation without limits.
    Continuous,
    /// One translation.
    Prismatic,
    /// Translation in the plane normal to the axis and rotation about it (3 coordinates).
    Planar,
    /// Free rigid motion: x, y, z, roll, pitch, yaw (6 coordinates).
    Floating,
}

/// A joint of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Its coordinates (indices into [`RobotModel::coordinates`]).
    pub coordinates: std::ops::Range<usize>,
}

impl Joint {
    /// Its coordinates in the order their motions compose from the parent side: the
    /// index order, except that a floating joint's x, y, z, roll, pitch, yaw apply as
    /// translation, then yaw, pitch and roll (R = Rz·Ry·Rx).
    pub fn motion_order(&self) -> impl Iterator<Item = usize> {
        const FLOATING: [usize; 6] = [0, 1, 2, 5, 4, 3];
        let (start, floating) = (self.coordinates.start, self.kind == JointKind::Floating);
        (0..self.coordinates.len()).map(move |k| start + if floating { FLOATING[k] } else { k })
    }
}

/// A collision shape (m), centred at its frame's origin. In scene files:
/// `{"box": {"size": [x, y, z]}}`, `{"sphere": {"radius": r}}`, `{"cylinder": {…}}`,
/// `{"capsule": {…}}`, `{"cone": {"radius": r, "length": l}}`,
/// `{"mesh": {"filename": …, "scale": [1, 1, 1]}}`, `{"convex": {"points": [[x, y, z], …]}}`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Full side lengths along x, y, z.
    Box {
        /// Side lengths.
        size: [f64; 3],
    },
    /// A ball.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full length.
        length: f64,
    },
    /// A capsule along z (`length` between the centres of its end caps).
    Capsule {
        /// Radius.
        radius: f64,
        /// Cylinder length.
        length: f64,
    },
    /// A cone along z, tip at `+length/2`, base of `radius` at `-length/2`
    /// (`shape_msgs/SolidPrimitive` CONE).
    Cone {
        /// Radius of the base.
        radius: f64,
        /// Height.
        length: f64,
    },
    /// The convex hull of points (a mesh or prism received as a message).
    Convex {
        /// The points (m).
        points: Vec<[f64; 3]>,
    },
    /// A mesh file (STL or OBJ), used as its convex hull.
    Mesh {
        /// The file name as written (`package://`, `file://` or a path).
        filename: String,
        /// Scale per axis.
        #[serde(default = "unit_scale")]
        scale: [f64; 3],
    },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl ShapeSpec {
    /// Checks the dimensions (finite, > 0).
    pub fn validate(&self, owner: &str) -> Result<(), RobotError> {
        let bad = |what: &str, v: f64| RobotError::BadGeometry {
            owner: owner.to_string(),
            why: format!("{what} {v} must be finite and > 0 (a zero-volume shape cannot be checked)"),
        };
        let pos = |what: &str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(bad(what, v)) };
        match self {
            ShapeSpec::Box { size } => size.iter().try_for_each(|&s| pos("box size", s)),
            ShapeSpec::Sphere { radius } => pos("sphere radius", *radius),
            ShapeSpec::Cylinder { radius, length } => {
                pos("cylinder radius", *radius).and(pos("cylinder length", *length))
            }
            ShapeSpec::Capsule { radius, length } => {
                pos("capsule radius", *radius)?;
                if length.is_finite() && *length >= 0.0 {
                    Ok(())
                } else {
                    Err(bad("capsule length", *length))
                }
            }
            ShapeSpec::Cone { radius, length } => {
                pos("cone radius", *radius).and(pos("cone length", *length))
            }
            ShapeSpec::Convex { points } => {
                if points.len() < 4 {
                    return Err(RobotError::BadGeometry {
                        owner: owner.to_string(),
                        why: format!("a convex hull needs at least 4 points, got {}", points.len()),
                    });
                }
                match points.iter().flatten().find(|v| !v.is_finite()) {
                    Some(v) => Err(RobotError::BadGeometry {
                        owner: owner.to_string(),
                        why: format!("a point coordinate is {v}"),
                    }),
                    None => Ok(()),
                }
            }
            ShapeSpec::Mesh { scale, .. } => scale.iter().try_for_each(|&s| pos("mesh scale", s)),
        }
    }
}

/// A collision shape posed in its link.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// `link[i]` (i-th collision element of the link) unless the file names it.
    pub name: String,
    /// The shape.
    pub shape: ShapeSpec,
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
}

/// A link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// The joint whose child it is (none for the root).
    pub parent_joint: Option<usize>,
    /// Its collision geometry.
    pub collisions: Vec<Geometry>,
}

/// A Drake collision filter group (`<drake:collision_filter_group>`): pairs between its
/// members and the members of every group it ignores (itself included if named) are not
/// checked.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterGroup {
    /// The group's name.
    pub name: String,
    /// Member link names.
    pub members: Vec<String>,
    /// Names of ignored groups.
    pub ignores: Vec<String>,
}

/// A robot's kinematic tree.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    /// The robot's name.
    pub name: String,
    /// Links; `links[root]` is the root (welded to the world at the identity).
    pub links: Vec<Link>,
    /// Joints in topological order (every joint after its parent link's joint).
    pub joints: Vec<Joint>,
    /// Configuration coordinates q, in URDF joint order.
    pub coordinates: Vec<Coordinate>,
    /// The root link.
    pub root: usize,
    /// Drake collision filter groups of the URDF.
    pub filter_groups: Vec<FilterGroup>,
    /// Per link: the coordinates that move it, root side first (fixed by the tree).
    link_coordinates: std::sync::Arc<Vec<Vec<usize>>>,
}

fn pose(field: &str, p: &urdf_rs::Pose) -> Result<Isometry3<f64>, RobotError> {
    let mut v = [0.0; 6];
    for i in 0..3 {
        v[i] = finite(|| format!("{field} origin xyz[{i}]"), p.xyz.0[i])?;
        v[3 + i] = finite(|| format!("{field} origin rpy[{i}]"), p.rpy.0[i])?;
    }
    Ok(pose_xyz_rpy(&[v[0], v[1], v[2]], &[v[3], v[4], v[5]]))
}

/// The pose with translation `xyz` (m) and fixed-axis roll-pitch-yaw `rpy` (rad),
/// R = Rz(yaw)·Ry(pitch)·Rx(roll) as in URDF.
pub fn pose_xyz_rpy(xyz: &[f64; 3], rpy: &[f64; 3]) -> Isometry3<f64> {
    let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), UnitQuaternion::from_rotation_matrix(&r))
}

fn shape_of(owner: &str, g: &urdf_rs::Geometry) -> Result<ShapeSpec, RobotError> {
    let s = match g {
        urdf_rs::Geometry::Box { size } => ShapeSpec::Box { size: size.0 },
        urdf_rs::Geometry::Sphere { radius } => ShapeSpec::Sphere { radius: *radius },
        urdf_rs::Geometry::Cylinder { radius, length } => {
            ShapeSpec::Cylinder { radius: *radius, length: *length }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            ShapeSpec::Capsule { radius: *radius, length: *length }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => ShapeSpec::Mesh {
            filename: filename.clone(),
            scale: scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]),
        },
    };
    s.validate(owner)?;
    Ok(s)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl RobotModel {
    /// Reads the URDF file at `path`.
    pub fn from_urdf_file(path: &Path) -> Result<Self, RobotError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| RobotError::Urdf(format!("cannot read {}: {e}", path.display())))?;
        Self::from_urdf_str(&text)
    }

    /// Reads a URDF document.
    pub fn from_urdf_str(text: &str) -> Result<Self, RobotError> {
        let robot =
            urdf_rs::read_from_string(text).map_err(|e| RobotError::Urdf(one_line(&e.to_string())))?;
        let filter_groups = super::filters::drake_filter_groups(text)?;
        Self::from_urdf(&robot, filter_groups)
    }

    fn from_urdf(robot: &urdf_rs::Robot, filter_groups: Vec<FilterGroup>) -> Result<Self, RobotError> {
        if robot.links.is_empty() {
            return Err(RobotError::Urdf("the robot has no <link>".into()));
        }
        let mut index = HashMap::new();
        let mut links = Vec::with_capacity(robot.links.len());
        for l in &robot.links {
            if index.insert(l.name.clone(), links.len()).is_some() {
                return Err(RobotError::NotATree { link: l.name.clone(), why: "is defined twice".into() });
            }
            let mut collisions = Vec::new();
            for (i, c) in l.collision.iter().enumerate() {
                let name = c.name.clone().unwrap_or_else(|| format!("{}[{i}]", l.name));
                let owner = format!("link '{}' collision {i}", l.name);
                collisions.push(Geometry {
                    shape: shape_of(&owner, &c.geometry)?,
                    origin: pose(&owner, &c.origin)?,
                    name,
                });
            }
            links.push(Link { name: l.name.clone(), parent_joint: None, collisions });
        }
        // Joints as read, with their links resolved.
        let mut raw = Vec::with_capacity(robot.joints.len());
        let mut child_of = vec![None; links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            let find = |role: &'static str, name: &str| {
                index.get(name).copied().ok_or_else(|| RobotError::MissingLink {
                    joint: j.name.clone(),
                    role,
                    link: name.to_string(),
                })
            };
            let (parent, child) = (find("parent", &j.parent.link)?, find("child", &j.child.link)?);
            if parent == child {
                return Err(RobotError::NotATree {
                    link: links[child].name.clone(),
                    why: "is its own parent".into(),
                });
            }
            if let Some(other) = child_of[child].replace(ji) {
                let other: usize = other;
                return Err(RobotError::NotATree {
                    link: links[child].name.clone(),
                    why: format!("is the child of joints '{}' and '{}'", robot.joints[other].name, j.name),
                });
            }
            raw.push((parent, child));
        }
        let roots: Vec<usize> = (0..links.len()).filter(|&l| child_of[l].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(RobotError::NotATree {
                    link: links[0].name.clone(),
                    why: "lies on a loop: every link has a parent joint".into(),
                })
            }
            many => {
                return Err(RobotError::NotATree {
                    link: links[many[1]].name.clone(),
                    why: format!(
                        "has no parent joint, like '{}': the links are not connected",
                        links[many[0]].name
                    ),
                })
            }
        };
        // Topological order from the root; links never reached lie on a loop.
        let mut order = Vec::with_capacity(raw.len());
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            for (ji, &(p, c)) in raw.iter().enumerate() {
                if p == l {
                    order.push(ji);
                    stack.push(c);
                }
            }
        }
        if order.len() != raw.len() {
            let lost = (0..raw.len()).find(|j| !order.contains(j)).map(|j| raw[j].1).unwrap_or(0);
            return Err(RobotError::NotATree {
                link: links[lost].name.clone(),
                why: "lies on a loop of joints".into(),
            });
        }
        let mut joints = Vec::with_capacity(raw.len());
        let mut coordinates = Vec::new();
        let mut joint_pos = vec![0; raw.len()];
        for &ji in &order {
            joint_pos[ji] = joints.len();
            joints.push(Joint {
                name: robot.joints[ji].name.clone(),
                kind: JointKind::Fixed,
                parent: raw[ji].0,
                child: raw[ji].1,
                origin: pose(&format!("joint '{}'", robot.joints[ji].name), &robot.joints[ji].origin)?,
                coordinates: 0..0,
            });
        }
        // Coordinates in URDF joint order.
        for (ji, j) in robot.joints.iter().enumerate() {
            let k = joint_pos[ji];
            let first = coordinates.len();
            let kind = add_coordinates(j, k, &mut coordinates)?;
            joints[k].kind = kind;
            joints[k].coordinates = first..coordinates.len();
            links[raw[ji].1].parent_joint = Some(k);
        }
        let mut link_coordinates = vec![Vec::new(); links.len()];
        for j in &joints {
            let mut c = link_coordinates[j.parent].clone();
            c.extend(j.motion_order());
            link_coordinates[j.child] = c;
        }
        let model = RobotModel {
            name: robot.name.clone(),
            links,
            joints,
            coordinates,
            root,
            filter_groups,
            link_coordinates: std::sync::Arc::new(link_coordinates),
        };
        for g in &model.filter_groups {
            for m in &g.members {
                model.link(m).map_err(|_| {
                    RobotError::unknown("link", m, model.links.iter().map(|l| l.name.as_str()))
                })?;
            }
        }
        Ok(model)
    }

    /// Number of configuration coordinates.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// The index of the link `name`.
    pub fn link(&self, name: &str) -> Result<usize, RobotError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| RobotError::unknown("link", name, self.links.iter().map(|l| l.name.as_str())))
    }

    /// Coordinate names in order.
    pub fn coordinate_names(&self) -> Vec<String> {
        self.coordinates.iter().map(|c| c.name.clone()).collect()
    }

    /// Per link: the coordinates that move it, root side first.
    pub fn link_coordinates(&self) -> &std::sync::Arc<Vec<Vec<usize>>> {
        &self.link_coordinates
    }

    /// The link moved by the most coordinates (the last such link: the tip of the longest
    /// chain, e.g. an arm's flange), or the root for a robot without joints.
    pub fn deepest_link(&self) -> usize {
        let depth = &self.link_coordinates;
        (0..self.links.len()).max_by_key(|&i| (depth[i].len(), i)).unwrap_or(self.root)
    }

    /// Checks that `q` has one finite entry per coordinate.
    pub fn check_configuration(&self, q: &[f64]) -> Result<(), RobotError> {
        if q.len() != self.dof() {
            return Err(RobotError::BadConfiguration(format!(
                "{} values given, the robot has {} coordinates ({})",
                q.len(),
                self.dof(),
                self.coordinate_names().join(", ")
            )));
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(RobotError::BadConfiguration(format!(
                "{} = {} is not finite",
                self.coordinates[i].name, q[i]
            )));
        }
        Ok(())
    }
}

/// Appends the coordinates of URDF joint `j` (at position `k` of the model's joints).
fn add_coordinates(j: &urdf_rs::Joint, k: usize, out: &mut Vec<Coordinate>) -> Result<JointKind, RobotError> {
    use urdf_rs::JointType as J;
    let unsupported =
        |why: &str| RobotError::UnsupportedJoint { joint: j.name.clone(), why: why.to_string() };
    if j.mimic.is_some() && j.joint_type != J::Fixed {
        return Err(unsupported(
            "mimic joints are not supported (declare the joint without <mimic> to plan it freely, or make it fixed)",
        ));
    }
    let axis = || -> Result<Unit<Vector3<f64>>, RobotError> {
        let a = j.axis.xyz.0;
        for (i, &v) in a.iter().enumerate() {
            finite(|| format!("joint '{}' axis xyz[{i}]", j.name), v)?;
        }
        Unit::try_new(Vector3::new(a[0], a[1], a[2]), 1e-12).ok_or_else(|| RobotError::BadNumber {
            field: format!("joint '{}' axis", j.name),
            value: format!("{a:?}"),
            why: "must not be zero".into(),
        })
    };
    let l = &j.limit;
    let positive_or_inf = |v: f64| if v.is_finite() && v > 0.0 { v } else { f64::INFINITY };
    let coordinate = |name: String, motion: Motion, lower: f64, upper: f64, continuous: bool| Coordinate {
        name,
        joint: k,
        motion,
        lower,
        upper,
        velocity: positive_or_inf(l.velocity),
        acceleration: positive_or_inf(l.acceleration),
        effort: positive_or_inf(l.effort),
        continuous,
    };
    let limited = || -> Result<(f64, f64), RobotError> {
        if !(l.lower.is_finite() && l.upper.is_finite() && l.lower <= l.upper) {
            return Err(RobotError::BadLimit {
                joint: j.name.clone(),
                why: format!("[{}, {}] must be a finite interval with lower ≤ upper", l.lower, l.upper),
            });
        }
        Ok((l.lower, l.upper))
    };
    let inf = f64::INFINITY;
    Ok(match j.joint_type {
        J::Fixed => JointKind::Fixed,
        J::Revolute => {
            let (lo, hi) = limited()?;
            out.push(coordinate(j.name.clone(), Motion::Revolute(axis()?), lo, hi, false));
            JointKind::Revolute
        }
        J::Continuous => {
            out.push(coordinate(j.name.clone(), Motion::Revolute(axis()?), -inf, inf, true));
            JointKind::Continuous
        }
        J::Prismatic => {
            let (lo, hi) = limited()?;
            out.push(coordinate(j.name.clone(), Motion::Prismatic(axis()?), lo, hi, false));
            JointKind::Prismatic
        }
        J::Planar => {
            let n = axis()?;
            let seed = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            let u = Unit::new_normalize(seed - n.into_inner() * n.dot(&seed));
            let v = Unit::new_normalize(n.cross(&u));
            out.push(coordinate(format!("{}/x", j.name), Motion::Prismatic(u), -inf, inf, false));
            out.push(coordinate(format!("{}/y", j.name), Motion::Prismatic(v), -inf, inf, false));
            out.push(coordinate(format!("{}/yaw", j.name), Motion::Revolute(n), -inf, inf, true));
            JointKind::Planar
        }
        J::Floating => {
            for (s, a) in [("x", Vector3::x_axis()), ("y", Vector3::y_axis()), ("z", Vector3::z_axis())] {
                out.push(coordinate(format!("{}/{s}", j.name), Motion::Prismatic(a), -inf, inf, false));
            }
            // R = Rz(yaw)·Ry(pitch)·Rx(roll); `Joint::motion_order` applies yaw first.
            for (s, a) in
                [("roll", Vector3::x_axis()), ("pitch", Vector3::y_axis()), ("yaw", Vector3::z_axis())]
            {
                out.push(coordinate(format!("{}/{s}", j.name), Motion::Revolute(a), -inf, inf, false));
            }
            JointKind::Floating
        }
        J::Spherical => return Err(unsupported("spherical joints are not supported")),
    })
}
