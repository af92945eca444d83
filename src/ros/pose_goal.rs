//! A MoveIt pose goal (the position and orientation constraints of one link) as a joint
//! configuration: inverse kinematics from the start and from each region's centre, keeping the
//! solutions that lie in a region and meet the constraints by forward kinematics, the nearest
//! to the start.

use super::moveit_msgs::{BoundingVolume, Constraints};
use super::msgs::error_codes as codes;
use super::request::{reject, Rejection};
use super::scene_msgs::{primitive, Pose};
use crate::geometry::ConvexSet;
use crate::robot::{fk, solve_ik, RobotModel};
use nalgebra::{DVector, Isometry3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Where a link's point must be: inside a box (half-widths, m) or a ball (radius, m) posed in
/// the base frame.
#[derive(Debug, Clone, PartialEq)]
pub enum PositionRegion {
    /// A box of these half-widths (m) about the pose's origin, along its axes.
    Box(Isometry3<f64>, Vector3<f64>),
    /// A ball of this radius (m) about the pose's origin.
    Ball(Isometry3<f64>, f64),
}

/// The pose a goal asks of one link, in the base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseTarget {
    /// The link's index in the robot model.
    pub link: usize,
    /// The constrained point in the link's frame (m).
    pub offset: Vector3<f64>,
    /// Where the point must be.
    pub position: Option<PositionRegion>,
    /// The link's orientation and the tolerances (rad) of the error's rotation vector.
    pub orientation: Option<(UnitQuaternion<f64>, Vector3<f64>)>,
}

fn finite(values: &[f64], field: &str) -> Result<(), Rejection> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => {
            Err(reject(codes::INVALID_GOAL_CONSTRAINTS, format!("{field}: {v} is not a finite number")))
        }
        None => Ok(()),
    }
}

fn rotation(q: &super::scene_msgs::Quaternion, field: &str) -> Result<UnitQuaternion<f64>, Rejection> {
    finite(&[q.x, q.y, q.z, q.w], field)?;
    let q = Quaternion::new(q.w, q.x, q.y, q.z);
    if q.norm() < 1e-9 {
        return Err(reject(codes::INVALID_GOAL_CONSTRAINTS, format!("{field}: a zero quaternion")));
    }
    Ok(UnitQuaternion::from_quaternion(q))
}

fn pose(p: &Pose, field: &str) -> Result<Isometry3<f64>, Rejection> {
    finite(&[p.position.x, p.position.y, p.position.z], field)?;
    let t = Translation3::new(p.position.x, p.position.y, p.position.z);
    Ok(Isometry3::from_parts(t, rotation(&p.orientation, &format!("{field}.orientation"))?))
}

fn region(v: &BoundingVolume, frame: Isometry3<f64>, field: &str) -> Result<PositionRegion, Rejection> {
    let bad = |why: String| reject(codes::INVALID_GOAL_CONSTRAINTS, format!("{field}: {why}"));
    if !v.meshes.is_empty() {
        return Err(bad("meshes are not supported (one box or sphere primitive is)".into()));
    }
    if v.primitives.len() != 1 || v.primitive_poses.len() != 1 {
        return Err(bad(format!(
            "{} primitives and {} poses; one of each is supported",
            v.primitives.len(),
            v.primitive_poses.len()
        )));
    }
    let (p, at) =
        (&v.primitives[0], frame * pose(&v.primitive_poses[0], &format!("{field}.primitive_poses[0]"))?);
    let d = &p.dimensions;
    finite(d, &format!("{field}.primitives[0].dimensions"))?;
    match (p.kind, d.len()) {
        (primitive::BOX, 3) if d.iter().all(|&x| x >= 0.0) => {
            Ok(PositionRegion::Box(at, Vector3::new(d[0], d[1], d[2]) / 2.0))
        }
        (primitive::SPHERE, 1) if d[0] >= 0.0 => Ok(PositionRegion::Ball(at, d[0])),
        (kind, n) => Err(bad(format!(
            "primitive type {kind} with {n} dimensions; a box (3) or a sphere (1) of sizes ≥ 0 is supported"
        ))),
    }
}

/// The pose target of goal `c` (`goal_constraints[k]`), or `None` when it has no position or
/// orientation constraint; `to_base` gives a frame's pose in the base frame.
pub fn pose_target(
    c: &Constraints,
    k: usize,
    model: &RobotModel,
    to_base: impl Fn(&str) -> Option<Isometry3<f64>>,
) -> Result<Option<PoseTarget>, Rejection> {
    let at = format!("goal_constraints[{k}]");
    let (pos, ori) = (&c.position_constraints, &c.orientation_constraints);
    if pos.is_empty() && ori.is_empty() {
        return Ok(None);
    }
    if pos.len() > 1 || ori.len() > 1 {
        return Err(reject(
            codes::INVALID_GOAL_CONSTRAINTS,
            format!(
                "{at}: {} position and {} orientation constraints; one of each is supported",
                pos.len(),
                ori.len()
            ),
        ));
    }
    let links: Vec<&str> =
        pos.iter().map(|p| p.link_name.as_str()).chain(ori.iter().map(|o| o.link_name.as_str())).collect();
    if links.windows(2).any(|w| w[0] != w[1]) {
        return Err(reject(
            codes::INVALID_GOAL_CONSTRAINTS,
            format!("{at}: the position and orientation constraints name different links {links:?}"),
        ));
    }
    let link = model.link(links[0]).map_err(|_| {
        reject(codes::INVALID_LINK_NAME, format!("{at}: link_name `{}` is not a link of the robot", links[0]))
    })?;
    let frame = |frame: &str, field: String| {
        let frame = if frame.is_empty() { None } else { Some(frame) };
        match frame {
            None => Ok(Isometry3::identity()),
            Some(f) => to_base(f).ok_or_else(|| {
                reject(
                    codes::FRAME_TRANSFORM_FAILURE,
                    format!("{field}.header.frame_id: unknown frame `{f}`"),
                )
            }),
        }
    };
    let mut target = PoseTarget { link, offset: Vector3::zeros(), position: None, orientation: None };
    if let Some(p) = pos.first() {
        let f = format!("{at}.position_constraints[0]");
        let o = &p.target_point_offset;
        finite(&[o.x, o.y, o.z], &format!("{f}.target_point_offset"))?;
        target.offset = Vector3::new(o.x, o.y, o.z);
        let base = frame(&p.header.frame_id, f.clone())?;
        target.position = Some(region(&p.constraint_region, base, &format!("{f}.constraint_region"))?);
    }
    if let Some(o) = ori.first() {
        let f = format!("{at}.orientation_constraints[0]");
        let tol = [o.absolute_x_axis_tolerance, o.absolute_y_axis_tolerance, o.absolute_z_axis_tolerance];
        finite(&tol, &format!("{f}.absolute_*_axis_tolerance"))?;
        if tol.iter().any(|&t| t < 0.0) {
            return Err(reject(
                codes::INVALID_GOAL_CONSTRAINTS,
                format!("{f}: a negative tolerance {tol:?}"),
            ));
        }
        let base = frame(&o.header.frame_id, f.clone())?;
        let r = base.rotation * rotation(&o.orientation, &format!("{f}.orientation"))?;
        target.orientation = Some((r, Vector3::from(tol)));
    }
    Ok(Some(target))
}

/// Why configuration `q` (model order) misses `t`, by forward kinematics; `None` when it
/// meets it (1e-6 m and rad of slack for the solver's residual).
pub fn misses(t: &PoseTarget, model: &RobotModel, q: &[f64]) -> Option<String> {
    let link = fk(model, q).link_poses[t.link];
    let p = link * nalgebra::Point3::from(t.offset);
    let slack = 1e-6;
    match &t.position {
        Some(PositionRegion::Box(at, half)) => {
            let local = at.inverse_transform_point(&p);
            if (0..3).any(|i| local[i].abs() > half[i] + slack) {
                return Some(format!(
                    "the point is at {:?} in the box's frame, outside ±{:?} m",
                    local.coords, half
                ));
            }
        }
        Some(PositionRegion::Ball(at, r)) => {
            let d = (p - at.translation.vector).coords.norm();
            if d > r + slack {
                return Some(format!("the point is {d:.6} m from the sphere's centre, beyond {r} m"));
            }
        }
        None => {}
    }
    if let Some((r, tol)) = &t.orientation {
        let e = (r.inverse() * link.rotation).scaled_axis();
        if (0..3).any(|i| e[i].abs() > tol[i] + slack) {
            return Some(format!("the orientation error {:?} rad exceeds {:?}", e, tol));
        }
    }
    None
}

/// A configuration (model order) in one of `regions` that meets `t`: the nearest to `start` of
/// the inverse-kinematics solutions from `start` and from each region's centre.
pub fn solve_pose(
    t: &PoseTarget,
    model: &RobotModel,
    start: &DVector<f64>,
    regions: &[ConvexSet],
    link_name: &str,
) -> Result<DVector<f64>, Rejection> {
    let target = match &t.position {
        Some(PositionRegion::Box(at, _)) | Some(PositionRegion::Ball(at, _)) => at.translation.vector,
        None => Vector3::from_element(f64::NAN),
    };
    let rot: Option<Rotation3<f64>> = t.orientation.as_ref().map(|(r, _)| r.to_rotation_matrix());
    let offset = Isometry3::from_parts(Translation3::from(t.offset), UnitQuaternion::identity());
    let mut seeds = vec![start.clone()];
    seeds.extend(regions.iter().filter_map(|r| r.chebyshev_center().ok().flatten().map(|(c, _)| c)));
    let best = seeds
        .iter()
        .filter_map(|s| solve_ik(model, t.link, &offset, &target, rot.as_ref(), s.as_slice()))
        .map(DVector::from_vec)
        .filter(|q| regions.iter().any(|r| r.contains(q, 1e-9)) && misses(t, model, q.as_slice()).is_none())
        .min_by(|a, b| (a - start).norm().total_cmp(&(b - start).norm()));
    best.ok_or_else(|| {
        reject(
            codes::NO_IK_SOLUTION,
            format!("no configuration in the regions reaches the pose asked of `{link_name}`"),
        )
    })
}
