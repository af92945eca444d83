use super::*;
use crate::robot::fk;
use crate::ros::joints::joint_limits_from_urdf;
use crate::ros::moveit_msgs::{BoundingVolume, JointConstraint, OrientationConstraint, PositionConstraint};
use crate::ros::pose_goal::{misses, pose_target};
use crate::ros::regions::read_region_file;
use crate::ros::scene_msgs::{primitive, Point, Pose, Quaternion, SolidPrimitive};
use nalgebra::DVector;
use std::path::Path;

struct Iiwa {
    limits: JointLimits,
    model: RobotModel,
    regions: Vec<ConvexSet>,
}

fn iiwa() -> Iiwa {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/iiwa14.urdf")).expect("urdf");
    let regions =
        read_region_file(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/config/iiwa_regions.json")))
            .expect("regions");
    Iiwa {
        limits: joint_limits_from_urdf(&text).expect("limits"),
        model: RobotModel::from_urdf_str(&text).expect("model"),
        regions: regions.regions,
    }
}

fn base_only(f: &str) -> Option<Isometry3<f64>> {
    (f == "base").then(Isometry3::identity)
}

fn centre(r: &ConvexSet) -> DVector<f64> {
    r.chebyshev_center().expect("lp").expect("bounded").0
}

fn state_at(limits: &JointLimits, q: &DVector<f64>) -> JointState {
    JointState { name: limits.names.clone(), position: q.as_slice().to_vec(), ..JointState::default() }
}

fn joint_request(
    limits: &JointLimits,
    start: &DVector<f64>,
    goal: &DVector<f64>,
    tol: f64,
) -> MotionPlanRequest {
    let joint_constraints = limits
        .names
        .iter()
        .zip(goal.iter())
        .map(|(n, &p)| JointConstraint {
            joint_name: n.clone(),
            position: p,
            tolerance_above: tol,
            tolerance_below: tol,
            weight: 1.0,
        })
        .collect();
    MotionPlanRequest {
        start_state: RobotState { joint_state: state_at(limits, start), ..RobotState::default() },
        goal_constraints: vec![Constraints { joint_constraints, ..Constraints::default() }],
        group_name: "manipulator".into(),
        allowed_planning_time: 5.0,
        ..MotionPlanRequest::default()
    }
}

fn ctx<'a>(r: &'a Iiwa, latest: Option<&'a JointState>) -> MotionContext<'a> {
    MotionContext {
        group: "manipulator",
        limits: &r.limits,
        latest,
        model: Some(&r.model),
        regions: &r.regions,
        to_base: &base_only,
    }
}

#[test]
fn joint_constraints_become_a_point_or_a_box() {
    let r = iiwa();
    let (a, b) = (centre(&r.regions[0]), centre(&r.regions[1]));
    let exact = plan_request(&joint_request(&r.limits, &a, &b, 0.0), &ctx(&r, None)).expect("plannable");
    assert_eq!(exact.goals.len(), 1);
    assert_eq!(exact.goals[0].positions, b.as_slice());
    assert!(exact.goals[0].stop);
    assert_eq!(exact.start.position, a.as_slice());
    assert_eq!(exact.allowed_planning_time, Duration::from_secs_f64(5.0));
    let loose = plan_request(&joint_request(&r.limits, &a, &b, 0.01), &ctx(&r, None)).expect("plannable");
    let g = &loose.goals[0];
    assert!(g.positions.is_empty());
    for i in 0..7 {
        assert!((g.lower[i] - (b[i] - 0.01)).abs() < 1e-12 && (g.upper[i] - (b[i] + 0.01)).abs() < 1e-12);
    }
    // One joint constrained: the others range over their limits.
    let mut one = joint_request(&r.limits, &a, &b, 0.0);
    one.goal_constraints[0].joint_constraints.truncate(1);
    let g = plan_request(&one, &ctx(&r, None)).expect("plannable").goals.remove(0);
    assert_eq!((g.lower[0], g.upper[0]), (b[0], b[0]));
    assert_eq!((g.lower[3], g.upper[3]), (r.limits.lower[3], r.limits.upper[3]));
}

#[test]
fn a_partial_or_diff_start_is_applied_over_the_latest_joint_state() {
    let r = iiwa();
    let (a, b) = (centre(&r.regions[0]), centre(&r.regions[1]));
    let latest = state_at(&r.limits, &a);
    let mut req = joint_request(&r.limits, &a, &b, 0.0);
    req.start_state.joint_state =
        JointState { name: vec!["iiwa_joint_2".into()], position: vec![0.3], ..JointState::default() };
    let out = plan_request(&req, &ctx(&r, Some(&latest))).expect("plannable");
    let mut want = a.as_slice().to_vec();
    want[1] = 0.3;
    assert_eq!(out.start.position, want);
    assert_eq!(plan_request(&req, &ctx(&r, None)).map_err(|e| e.code), Err(codes::ROBOT_STATE_STALE));
    req.start_state.joint_state = JointState::default();
    assert!(plan_request(&req, &ctx(&r, None)).expect("empty start: the latest").start.name.is_empty());
}

#[test]
fn unsupported_fields_are_refused_with_moveits_code_and_the_field() {
    let r = iiwa();
    let (a, b) = (centre(&r.regions[0]), centre(&r.regions[1]));
    let base = joint_request(&r.limits, &a, &b, 0.0);
    let refused = |req: &MotionPlanRequest| plan_request(req, &ctx(&r, None)).expect_err("refused");
    let cases: Vec<(MotionPlanRequest, i32, &str)> = vec![
        (
            MotionPlanRequest { group_name: "arm".into(), ..base.clone() },
            codes::INVALID_GROUP_NAME,
            "group_name",
        ),
        (
            MotionPlanRequest { path_constraints: base.goal_constraints[0].clone(), ..base.clone() },
            codes::PLANNING_FAILED,
            "path_constraints",
        ),
        (
            MotionPlanRequest { max_cartesian_speed: 0.5, ..base.clone() },
            codes::PLANNING_FAILED,
            "max_cartesian_speed",
        ),
        (
            MotionPlanRequest { goal_constraints: vec![], ..base.clone() },
            codes::INVALID_GOAL_CONSTRAINTS,
            "empty",
        ),
        (
            MotionPlanRequest { goal_constraints: vec![base.goal_constraints[0].clone(); 2], ..base.clone() },
            codes::INVALID_GOAL_CONSTRAINTS,
            "alternatives",
        ),
        (
            MotionPlanRequest { allowed_planning_time: f64::NAN, ..base.clone() },
            codes::INVALID_GOAL_CONSTRAINTS,
            "allowed_planning_time",
        ),
    ];
    for (req, code, field) in cases {
        let e = refused(&req);
        assert_eq!(e.code, code, "{}", e.message);
        assert!(e.message.contains(field), "{}", e.message);
    }
    let mut vis = base.clone();
    vis.goal_constraints[0].visibility_constraints.push(Default::default());
    assert!(refused(&vis).message.contains("visibility_constraints"));
    let mut unknown = base.clone();
    unknown.goal_constraints[0].joint_constraints[2].joint_name = "gripper".into();
    let e = refused(&unknown);
    assert!(e.message.contains("joint_constraints[2]") && e.message.contains("gripper"), "{}", e.message);
    let mut nan = base.clone();
    nan.goal_constraints[0].joint_constraints[1].position = f64::NAN;
    assert_eq!(refused(&nan).code, codes::INVALID_GOAL_CONSTRAINTS);
    let mut attached = base;
    attached.start_state.attached_collision_objects.push(Default::default());
    assert_eq!(refused(&attached).code, codes::INVALID_ROBOT_STATE);
}

fn pose_constraints(link: &str, p: &Isometry3<f64>, frame: &str) -> Constraints {
    let t = p.translation.vector;
    let q = p.rotation;
    let header = crate::ros::msgs::Header { frame_id: frame.into(), ..Default::default() };
    Constraints {
        position_constraints: vec![PositionConstraint {
            header: header.clone(),
            link_name: link.into(),
            constraint_region: BoundingVolume {
                primitives: vec![SolidPrimitive {
                    kind: primitive::SPHERE,
                    dimensions: vec![1e-3],
                    ..Default::default()
                }],
                primitive_poses: vec![Pose { position: Point { x: t.x, y: t.y, z: t.z }, ..Pose::default() }],
                ..BoundingVolume::default()
            },
            ..PositionConstraint::default()
        }],
        orientation_constraints: vec![OrientationConstraint {
            header,
            link_name: link.into(),
            orientation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
            absolute_x_axis_tolerance: 1e-3,
            absolute_y_axis_tolerance: 1e-3,
            absolute_z_axis_tolerance: 1e-3,
            ..OrientationConstraint::default()
        }],
        ..Constraints::default()
    }
}

#[test]
fn a_pose_goal_becomes_a_configuration_in_a_region_that_reaches_the_pose() {
    let r = iiwa();
    let link = r.model.link("iiwa_link_7").expect("link");
    for (i, j) in [(0, 1), (8, 3), (2, 4)] {
        // A configuration in region j that is not a seed of the inverse kinematics.
        let (a, b) = (centre(&r.regions[i]), centre(&r.regions[j]).add_scalar(0.03));
        assert!(r.regions[j].contains(&b, 0.0), "region {j} holds its shifted centre");
        let pose = fk(&r.model, b.as_slice()).link_poses[link];
        let mut req = joint_request(&r.limits, &a, &b, 0.0);
        req.goal_constraints = vec![pose_constraints("iiwa_link_7", &pose, "base")];
        let out = plan_request(&req, &ctx(&r, None)).expect("reachable");
        let q = DVector::from_column_slice(&out.goals[0].positions);
        assert!(r.regions.iter().any(|g| g.contains(&q, 1e-9)), "goal outside the regions");
        // Checked by forward kinematics, apart from the solver.
        let got = fk(&r.model, q.as_slice()).link_poses[link];
        assert!((got.translation.vector - pose.translation.vector).norm() < 1e-3 + 1e-6);
        assert!(got.rotation.angle_to(&pose.rotation) < 2e-3);
        let t =
            pose_target(&req.goal_constraints[0], 0, &r.model, base_only).expect("valid").expect("a pose");
        assert_eq!(misses(&t, &r.model, q.as_slice()), None);
    }
}

#[test]
fn bad_pose_goals_name_the_field() {
    let r = iiwa();
    let (a, b) = (centre(&r.regions[0]), centre(&r.regions[1]));
    let pose = fk(&r.model, b.as_slice()).link_poses[r.model.link("iiwa_link_7").expect("link")];
    let req = joint_request(&r.limits, &a, &b, 0.0);
    let with = |c: Constraints| MotionPlanRequest { goal_constraints: vec![c], ..req.clone() };
    let e = plan_request(&with(pose_constraints("tool0", &pose, "base")), &ctx(&r, None))
        .expect_err("no such link");
    assert_eq!(e.code, codes::INVALID_LINK_NAME, "{}", e.message);
    assert!(e.message.contains("tool0"));
    let e = plan_request(&with(pose_constraints("iiwa_link_7", &pose, "camera")), &ctx(&r, None))
        .expect_err("frame");
    assert_eq!(e.code, codes::FRAME_TRANSFORM_FAILURE, "{}", e.message);
    assert!(e.message.contains("camera"));
    let far = Isometry3::translation(5.0, 0.0, 0.5);
    let e = plan_request(&with(pose_constraints("iiwa_link_7", &far, "base")), &ctx(&r, None))
        .expect_err("too far");
    assert_eq!(e.code, codes::NO_IK_SOLUTION, "{}", e.message);
    let mut zero = pose_constraints("iiwa_link_7", &pose, "base");
    zero.orientation_constraints[0].orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
    let e = plan_request(&with(zero), &ctx(&r, None)).expect_err("zero quaternion");
    assert!(e.message.contains("orientation_constraints[0].orientation"), "{}", e.message);
    let mut mixed = pose_constraints("iiwa_link_7", &pose, "base");
    mixed.joint_constraints = req.goal_constraints[0].joint_constraints.clone();
    assert_eq!(
        plan_request(&with(mixed), &ctx(&r, None)).map_err(|e| e.code),
        Err(codes::INVALID_GOAL_CONSTRAINTS)
    );
    let mut mesh = pose_constraints("iiwa_link_7", &pose, "base");
    mesh.position_constraints[0].constraint_region.meshes.push(Default::default());
    assert!(plan_request(&with(mesh), &ctx(&r, None)).expect_err("mesh").message.contains("meshes"));
}
