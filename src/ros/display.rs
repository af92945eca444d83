//! What RViz shows of the node's plans: `moveit_msgs/DisplayTrajectory` (the Trajectory and
//! MotionPlanning displays animate it with the robot model of `/robot_description`) and a
//! `visualization_msgs/MarkerArray` of the tool point's trace coloured by segment, the known
//! obstacles (those the last check found closest in red) and the closest robot-obstacle pair
//! of the last check as a line with its distance.

use super::moveit_msgs::{DisplayTrajectory, RobotState, RobotTrajectory, Vector3 as Scale};
use super::msgs::{Header, JointTrajectory, Time};
use super::scene_msgs::{Point, Pose, Quaternion};
use super::viz_msgs::{marker, ColorRgba, Marker, MarkerArray};
use crate::robot::{RobotModel, ShapeEntry, ShapeSpec};
use crate::trajopt::{Closest, Trajectory};
use crate::view::link_positions;
use nalgebra::{Isometry3, Vector3};

/// `DisplayTrajectory` of the sampled trajectory `msg` of robot `model_id`, starting from its
/// first point.
pub fn display_trajectory(model_id: &str, msg: &JointTrajectory) -> DisplayTrajectory {
    DisplayTrajectory {
        model_id: model_id.to_string(),
        trajectory: vec![RobotTrajectory { joint_trajectory: msg.clone(), ..RobotTrajectory::default() }],
        trajectory_start: RobotState { joint_state: msg.start_state(), ..RobotState::default() },
    }
}

/// One sample of the tool point's trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// World position (m).
    pub position: Vector3<f64>,
    /// The trajectory segment it is on.
    pub segment: usize,
}

/// The origin of `link` along `traj`, every `dt_s` seconds or so and at both ends.
pub fn tool_trace(model: &RobotModel, link: usize, traj: &Trajectory, dt_s: f64) -> Vec<TracePoint> {
    link_positions(model, link, traj, 1.0 / dt_s.max(1e-6))
        .into_iter()
        .map(|(position, segment)| TracePoint { position, segment })
        .collect()
}

/// What the markers show.
#[derive(Debug, Clone, Copy)]
pub struct MarkerScene<'a> {
    /// Frame of every marker (the base frame).
    pub frame: &'a str,
    /// Time stamp.
    pub stamp: Time,
    /// The tool point's trace of the active trajectory.
    pub trace: &'a [TracePoint],
    /// The obstacles the node knows, posed in the base frame.
    pub obstacles: &'a [ShapeEntry],
    /// The closest robot-obstacle pair of the last check (with its witness points).
    pub closest: Option<&'a Closest>,
}

const PALETTE: [[f32; 3]; 6] = [
    [0.12, 0.47, 0.71],
    [1.0, 0.5, 0.05],
    [0.17, 0.63, 0.17],
    [0.58, 0.4, 0.74],
    [0.09, 0.75, 0.81],
    [0.84, 0.15, 0.16],
];

fn rgba([r, g, b]: [f32; 3], a: f32) -> ColorRgba {
    ColorRgba { r, g, b, a }
}

fn point(v: &Vector3<f64>) -> Point {
    Point { x: v.x, y: v.y, z: v.z }
}

fn pose(x: &Isometry3<f64>) -> Pose {
    let (t, q) = (x.translation.vector, x.rotation);
    Pose { position: point(&t), orientation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w } }
}

/// The object id of an obstacle shape named `id#k`.
fn object_id(shape: &str) -> &str {
    shape.rsplit_once('#').map_or(shape, |(id, _)| id)
}

/// A marker of `shape` at `at`, or none for a shape RViz cannot draw from it.
fn shape_marker(shape: &ShapeSpec, at: &Isometry3<f64>) -> Option<Marker> {
    let mut m = Marker { pose: pose(at), scale: Scale { x: 1.0, y: 1.0, z: 1.0 }, ..Marker::default() };
    let hull = |points: Vec<Vector3<f64>>, m: &mut Marker| {
        let pts: Vec<parry3d_f64::math::Vector> =
            points.iter().map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z)).collect();
        let (v, tris) = parry3d_f64::transformation::convex_hull(&pts);
        m.kind = marker::TRIANGLE_LIST;
        m.points = tris
            .iter()
            .flatten()
            .map(|&i| Point { x: v[i as usize].x, y: v[i as usize].y, z: v[i as usize].z })
            .collect();
    };
    match shape {
        ShapeSpec::Box { size } => {
            m.kind = marker::CUBE;
            m.scale = Scale { x: size[0], y: size[1], z: size[2] };
        }
        ShapeSpec::Sphere { radius } => {
            m.kind = marker::SPHERE;
            m.scale = Scale { x: 2.0 * radius, y: 2.0 * radius, z: 2.0 * radius };
        }
        ShapeSpec::Cylinder { radius, length } => {
            m.kind = marker::CYLINDER;
            m.scale = Scale { x: 2.0 * radius, y: 2.0 * radius, z: *length };
        }
        ShapeSpec::Capsule { radius, length } => {
            // Drawn as the cylinder that holds it.
            m.kind = marker::CYLINDER;
            m.scale = Scale { x: 2.0 * radius, y: 2.0 * radius, z: length + 2.0 * radius };
        }
        ShapeSpec::Cone { radius, length } => {
            let mut pts: Vec<Vector3<f64>> = (0..24)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 24.0;
                    Vector3::new(radius * a.cos(), radius * a.sin(), -length / 2.0)
                })
                .collect();
            pts.push(Vector3::new(0.0, 0.0, length / 2.0));
            hull(pts, &mut m);
        }
        ShapeSpec::Convex { points } => {
            hull(points.iter().map(|p| Vector3::new(p[0], p[1], p[2])).collect(), &mut m)
        }
        ShapeSpec::Mesh { filename, scale } => {
            m.kind = marker::MESH_RESOURCE;
            m.mesh_resource = filename.clone();
            m.scale = Scale { x: scale[0], y: scale[1], z: scale[2] };
        }
    }
    Some(m)
}

/// The markers of `s`: a DELETEALL first, so that markers of earlier plans go.
pub fn markers(s: &MarkerScene) -> MarkerArray {
    let header = Header { stamp: s.stamp, frame_id: s.frame.to_string() };
    let base = Marker { header: header.clone(), pose: pose(&Isometry3::identity()), ..Marker::default() };
    let mut out = vec![Marker { action: marker::DELETEALL, ..base.clone() }];
    if !s.trace.is_empty() {
        out.push(Marker {
            ns: "trace".into(),
            kind: marker::LINE_STRIP,
            scale: Scale { x: 0.006, y: 0.0, z: 0.0 },
            color: rgba(PALETTE[0], 1.0),
            points: s.trace.iter().map(|p| point(&p.position)).collect(),
            colors: s.trace.iter().map(|p| rgba(PALETTE[p.segment % PALETTE.len()], 1.0)).collect(),
            ..base.clone()
        });
    }
    let hit = s.closest.map(|c| object_id(&c.names.1));
    for (k, o) in s.obstacles.iter().enumerate() {
        let Ok(at) = o.pose.to_isometry(&o.name) else { continue };
        let Some(mut m) = shape_marker(&o.shape, &at) else { continue };
        let blocking = hit == Some(object_id(&o.name));
        m.header = header.clone();
        m.ns = if blocking { "obstacles (closest)".into() } else { "obstacles".into() };
        m.id = k as i32;
        m.text = o.name.clone();
        m.color = if blocking { rgba([0.9, 0.15, 0.1], 0.85) } else { rgba([0.55, 0.55, 0.6], 0.6) };
        out.push(m);
    }
    if let Some((c, (a, b))) = s.closest.and_then(|c| c.points.map(|p| (c, p))) {
        out.push(Marker {
            ns: "closest".into(),
            kind: marker::LINE_LIST,
            scale: Scale { x: 0.004, y: 0.0, z: 0.0 },
            color: rgba([1.0, 0.85, 0.1], 1.0),
            points: vec![point(&a), point(&b)],
            ..base.clone()
        });
        let mid = (a + b) / 2.0 + Vector3::new(0.0, 0.0, 0.04);
        out.push(Marker {
            ns: "closest".into(),
            id: 1,
            kind: marker::TEXT_VIEW_FACING,
            pose: pose(&Isometry3::translation(mid.x, mid.y, mid.z)),
            scale: Scale { x: 0.0, y: 0.0, z: 0.04 },
            color: rgba([1.0, 1.0, 1.0], 1.0),
            text: format!("{:.3} m: {} – {}", c.distance, c.names.0, c.names.1),
            ..base
        });
    }
    MarkerArray { markers: out }
}

#[cfg(test)]
mod tests;
