//! Collision objects (`moveit_msgs/CollisionObject`) as the node keeps them: ADD, REMOVE,
//! APPEND and MOVE as MoveIt's planning scene applies them, every message checked in full
//! before anything changes (a rejected message changes nothing), and the objects as scene
//! obstacles posed in the robot's base frame.
//!
//! Shapes: `SolidPrimitive` BOX, SPHERE, CYLINDER, CONE (along z, as in `shape_msgs`) and
//! PRISM (the convex hull of the polygon extruded along z); meshes as the convex hull of
//! their vertices. Planes are refused (an unbounded half-space would rule out regions; send a
//! box). Poses are in `header.frame_id`, which must be the base frame or a frame with a
//! configured static transform. As in MoveIt, an all-zero quaternion means the identity and
//! any other is normalized.

use super::scene_msgs::{operation, primitive, CollisionObject, Pose};
use crate::robot::collision::check_shape;
use crate::robot::scene::{PoseFile, ShapeEntry};
use crate::robot::{MeshResolver, ShapeSpec};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use std::collections::{BTreeMap, HashSet};
use thiserror::Error;

/// Why a collision object was refused (the message changed nothing).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("collision object `{id}`: {field}: {why}")]
pub struct ObjectError {
    /// The object's id.
    pub id: String,
    /// The offending field, e.g. `primitives[0].dimensions`.
    pub field: String,
    /// Why.
    pub why: String,
}

/// Frames collision objects may be given in: the base frame and static transforms.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectFrames {
    /// The robot's base frame (its URDF root link unless configured).
    pub base: String,
    /// Pose of each other frame in the base frame.
    pub statics: BTreeMap<String, Isometry3<f64>>,
}

impl ObjectFrames {
    /// The pose of `frame` in the base frame (a leading `/` is ignored).
    pub fn to_base(&self, frame: &str) -> Option<Isometry3<f64>> {
        let frame = frame.strip_prefix('/').unwrap_or(frame);
        if frame == self.base {
            return Some(Isometry3::identity());
        }
        self.statics.get(frame).copied()
    }
}

/// One kept object: its pose in the base frame and its shapes relative to it.
#[derive(Debug, Clone, PartialEq)]
struct Kept {
    pose: Isometry3<f64>,
    shapes: Vec<(ShapeSpec, Isometry3<f64>)>,
}

/// What a message did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ObjectChange {
    /// Added (or replaced) an object with this many shapes.
    Added(usize),
    /// Removed this many objects.
    Removed(usize),
    /// Appended this many shapes.
    Appended(usize),
    /// Moved the object.
    Moved,
}

/// The collision objects the node knows, by id.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WorldObjects {
    objects: BTreeMap<String, Kept>,
}

fn pose_of(p: &Pose, id: &str, field: &str) -> Result<Isometry3<f64>, ObjectError> {
    let (t, o) = (&p.position, &p.orientation);
    let values = [t.x, t.y, t.z, o.x, o.y, o.z, o.w];
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(err(id, field, format!("{v} is not a finite number")));
    }
    let q = Quaternion::new(o.w, o.x, o.y, o.z);
    let rot = if q.norm() < 1e-12 { UnitQuaternion::identity() } else { UnitQuaternion::from_quaternion(q) };
    Ok(Isometry3::from_parts(Translation3::new(t.x, t.y, t.z), rot))
}

fn err(id: &str, field: &str, why: impl Into<String>) -> ObjectError {
    ObjectError { id: id.to_string(), field: field.to_string(), why: why.into() }
}

/// The shape of primitive `k` of `msg`.
fn primitive_shape(msg: &CollisionObject, k: usize) -> Result<ShapeSpec, ObjectError> {
    let p = &msg.primitives[k];
    let field = format!("primitives[{k}]");
    let d = &p.dimensions;
    let need = match p.kind {
        primitive::BOX => 3,
        primitive::SPHERE | primitive::PRISM => 1,
        primitive::CYLINDER | primitive::CONE => 2,
        t => {
            return Err(err(&msg.id, &format!("{field}.type"), format!("{t} is not a shape_msgs type (1-5)")))
        }
    };
    if d.len() != need {
        return Err(err(
            &msg.id,
            &format!("{field}.dimensions"),
            format!("{} values for type {}; it needs {need}", d.len(), p.kind),
        ));
    }
    if let Some((i, v)) = d.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
        return Err(err(
            &msg.id,
            &format!("{field}.dimensions[{i}]"),
            format!("{v} must be finite and > 0 (m)"),
        ));
    }
    Ok(match p.kind {
        primitive::BOX => ShapeSpec::Box { size: [d[0], d[1], d[2]] },
        primitive::SPHERE => ShapeSpec::Sphere { radius: d[0] },
        primitive::CYLINDER => ShapeSpec::Cylinder { radius: d[1], length: d[0] },
        primitive::CONE => ShapeSpec::Cone { radius: d[1], length: d[0] },
        _ => {
            let pts = &p.polygon.points;
            if pts.len() < 3 {
                return Err(err(
                    &msg.id,
                    &format!("{field}.polygon"),
                    format!("{} points; a prism needs ≥ 3", pts.len()),
                ));
            }
            let h = d[0] / 2.0;
            let points = pts
                .iter()
                .flat_map(|q| [[f64::from(q.x), f64::from(q.y), -h], [f64::from(q.x), f64::from(q.y), h]])
                .collect();
            ShapeSpec::Convex { points }
        }
    })
}

/// The shape of mesh `k` of `msg` (its vertices' convex hull).
fn mesh_shape(msg: &CollisionObject, k: usize) -> Result<ShapeSpec, ObjectError> {
    let m = &msg.meshes[k];
    let field = format!("meshes[{k}]");
    if m.vertices.len() < 4 || m.triangles.is_empty() {
        return Err(err(
            &msg.id,
            &field,
            format!(
                "{} vertices and {} triangles: an empty or flat mesh has no volume",
                m.vertices.len(),
                m.triangles.len()
            ),
        ));
    }
    if let Some((t, i)) = m.triangles.iter().enumerate().find_map(|(t, tri)| {
        tri.vertex_indices.iter().find(|&&i| i as usize >= m.vertices.len()).map(|&i| (t, i))
    }) {
        return Err(err(
            &msg.id,
            &format!("{field}.triangles[{t}]"),
            format!("vertex index {i} is out of range ({} vertices)", m.vertices.len()),
        ));
    }
    Ok(ShapeSpec::Convex { points: m.vertices.iter().map(|p| [p.x, p.y, p.z]).collect() })
}

/// The shapes of `msg` with their poses relative to the object, checked.
fn shapes_of(
    msg: &CollisionObject,
    meshes: &MeshResolver,
) -> Result<Vec<(ShapeSpec, Isometry3<f64>)>, ObjectError> {
    let id = msg.id.as_str();
    for (what, a, b) in [
        ("primitive_poses", msg.primitives.len(), msg.primitive_poses.len()),
        ("mesh_poses", msg.meshes.len(), msg.mesh_poses.len()),
        ("plane_poses", msg.planes.len(), msg.plane_poses.len()),
        ("subframe_poses", msg.subframe_names.len(), msg.subframe_poses.len()),
    ] {
        if a != b {
            return Err(err(id, what, format!("{b} poses for {a} entries")));
        }
    }
    if !msg.planes.is_empty() {
        return Err(err(id, "planes", "planes are not supported (an unbounded half-space); send a box"));
    }
    let mut out = Vec::new();
    for k in 0..msg.primitives.len() {
        out.push((
            primitive_shape(msg, k)?,
            pose_of(&msg.primitive_poses[k], id, &format!("primitive_poses[{k}]"))?,
        ));
    }
    for k in 0..msg.meshes.len() {
        out.push((mesh_shape(msg, k)?, pose_of(&msg.mesh_poses[k], id, &format!("mesh_poses[{k}]"))?));
    }
    for (k, (s, _)) in out.iter().enumerate() {
        check_shape(&format!("shape {k}"), s, meshes)
            .map_err(|e| err(id, &format!("shape {k}"), e.to_string()))?;
    }
    Ok(out)
}

impl WorldObjects {
    /// Applies `msg`; `reserved` are names objects may not take (the robot's bodies). On
    /// error nothing changes.
    pub fn apply(
        &mut self,
        msg: &CollisionObject,
        frames: &ObjectFrames,
        reserved: &HashSet<String>,
        meshes: &MeshResolver,
    ) -> Result<ObjectChange, ObjectError> {
        let id = msg.id.as_str();
        if msg.operation == operation::REMOVE {
            if id.is_empty() {
                let n = self.objects.len();
                self.objects.clear();
                return Ok(ObjectChange::Removed(n));
            }
            return match self.objects.remove(id) {
                Some(_) => Ok(ObjectChange::Removed(1)),
                None => Err(err(id, "id", "no such object to remove")),
            };
        }
        if id.is_empty() {
            return Err(err(id, "id", "empty (only REMOVE may leave it empty)"));
        }
        if reserved.contains(id) || id.contains('/') {
            return Err(err(id, "id", "is a robot body's name or contains `/`"));
        }
        let op = msg.operation;
        if ![operation::ADD, operation::APPEND, operation::MOVE].contains(&op) {
            return Err(err(
                id,
                "operation",
                format!("{op} is not ADD (0), REMOVE (1), APPEND (2) or MOVE (3)"),
            ));
        }
        let frame = &msg.header.frame_id;
        let to_base = frames.to_base(frame).ok_or_else(|| {
            let known: Vec<&str> = std::iter::once(frames.base.as_str())
                .chain(frames.statics.keys().map(|s| s.as_str()))
                .collect();
            err(
                id,
                "header.frame_id",
                format!("unknown frame `{frame}` (known: {known:?}; configure a static transform)"),
            )
        })?;
        let pose = to_base * pose_of(&msg.pose, id, "pose")?;
        if op == operation::MOVE {
            let kept = self.objects.get_mut(id).ok_or_else(|| err(id, "id", "no such object to move"))?;
            kept.pose = pose;
            return Ok(ObjectChange::Moved);
        }
        let shapes = shapes_of(msg, meshes)?;
        if shapes.is_empty() {
            return Err(err(id, "primitives", "no primitives and no meshes"));
        }
        let n = shapes.len();
        match (op, self.objects.get_mut(id)) {
            (operation::APPEND, Some(kept)) => {
                // Shapes are relative to the message's pose; keep them relative to the object's.
                let rel = kept.pose.inverse() * pose;
                kept.shapes.extend(shapes.into_iter().map(|(s, p)| (s, rel * p)));
                Ok(ObjectChange::Appended(n))
            }
            _ => {
                self.objects.insert(id.to_string(), Kept { pose, shapes });
                Ok(ObjectChange::Added(n))
            }
        }
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// Every shape as a scene obstacle named `id#k`, posed in the base frame.
    pub fn obstacles(&self) -> Vec<ShapeEntry> {
        let mut out = Vec::new();
        for (id, kept) in &self.objects {
            for (k, (shape, rel)) in kept.shapes.iter().enumerate() {
                let x = kept.pose * rel;
                let m = x.rotation.to_rotation_matrix().into_inner();
                let t = x.translation.vector;
                out.push(ShapeEntry {
                    name: format!("{id}#{k}"),
                    shape: shape.clone(),
                    pose: PoseFile {
                        xyz: [t.x, t.y, t.z],
                        rpy: None,
                        r: Some(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))),
                    },
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;
