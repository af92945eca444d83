//! What the node tests share: the bundled iiwa node state, the tour, the fallen bin, and the
//! independent checks (a robot scene built here, clearance at samples, the joint limits).
#![allow(dead_code, unused_imports)]

pub use gcs_planner::robot::kinematics::fk;
pub use gcs_planner::robot::{MeshResolver, RobotModel, RobotScene, SceneFile};
pub use gcs_planner::ros::config::{read_config, NodeConfig, RegionSource};
pub use gcs_planner::ros::jobs::{clearance_failure, plan_problem, PlanContext};
pub use gcs_planner::ros::msgs::{error_codes, Header, JointGoal, JointState, PlanTrajectoryRequest};
pub use gcs_planner::ros::regions::read_region_file;
pub use gcs_planner::ros::scene_msgs::{operation, primitive, CollisionObject, Point, Pose, SolidPrimitive};
pub use gcs_planner::ros::state::State;
pub use gcs_planner::ros::watch::{watch, Watch};
pub use gcs_planner::ros::world::node_scene;
pub use gcs_planner::trajopt::Trajectory;
pub use std::path::PathBuf;
pub use std::time::{Duration, Instant};

pub fn here(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

// The tour's milestones (rad), as in tests/interop/run_interop.py.
pub const AS: [f64; 7] = [6.42e-05, 0.471953, -0.000149, -0.671673, 0.000185, 0.426170, 1.570692];
pub const CS: [f64; 7] = [-0.000176, 0.683028, 0.000245, -1.647823, 2.09e-05, -0.759055, 1.570626];
pub const LB: [f64; 7] = [1.332666, 0.786593, 0.362338, -1.491653, -0.319251, 0.921732, 1.791190];
pub const BIN_XYZ: [f64; 3] = [0.338, 0.353, 0.343];
pub const BIN_SIZE: [f64; 3] = [0.2, 0.2, 0.1];

/// A ball of radius `r` (m) named `id` at `xyz` (m, base frame).
pub fn ball(id: &str, xyz: [f64; 3], r: f64) -> CollisionObject {
    CollisionObject {
        header: Header { frame_id: "base".into(), ..Header::default() },
        pose: Pose { position: Point { x: xyz[0], y: xyz[1], z: xyz[2] }, ..Pose::default() },
        id: id.into(),
        primitives: vec![SolidPrimitive {
            kind: primitive::SPHERE,
            dimensions: vec![r],
            ..Default::default()
        }],
        primitive_poses: vec![Pose::default()],
        operation: operation::ADD,
        ..CollisionObject::default()
    }
}

/// Where the origin of link `link` is (m, base frame) at time `t` (s) of `traj`.
pub fn link_at(urdf: &str, traj: &Trajectory, t: f64, link: &str) -> [f64; 3] {
    let model = RobotModel::from_urdf_str(urdf).expect("urdf");
    let q = traj.position(t).expect("inside");
    let k = fk(&model, q.as_slice());
    let p = k.link_poses[model.link(link).expect("link")].translation.vector;
    [p.x, p.y, p.z]
}

/// Velocity and acceleration limits at every 1 ms sample.
pub fn assert_within_limits(state: &State, traj: &Trajectory) {
    let limits = state.limits.as_ref().unwrap();
    for t in traj.sample_times(1e-3) {
        let (v, a) = (traj.velocity(t).unwrap(), traj.acceleration(t).unwrap());
        for i in 0..7 {
            assert!(v[i].abs() <= limits.velocity[i] * (1.0 + 1e-6), "velocity of joint {i} at {t}");
            assert!(a[i].abs() <= limits.acceleration[i] * (1.0 + 1e-6), "acceleration of joint {i} at {t}");
        }
    }
}

pub fn bin(op: u8, xyz: [f64; 3]) -> CollisionObject {
    CollisionObject {
        header: Header { frame_id: "base".into(), ..Header::default() },
        pose: Pose { position: Point { x: xyz[0], y: xyz[1], z: xyz[2] }, ..Pose::default() },
        id: "fallen_bin".into(),
        primitives: vec![SolidPrimitive {
            kind: primitive::BOX,
            dimensions: BIN_SIZE.to_vec(),
            ..Default::default()
        }],
        primitive_poses: vec![Pose::default()],
        operation: op,
        ..CollisionObject::default()
    }
}

/// The robot with its gripper and the bin, built independently of the node.
pub fn independent_scene(urdf: &str) -> RobotScene {
    scene_with(
        urdf,
        serde_json::json!([{"name": "bin", "shape": {"box": {"size": BIN_SIZE}}, "pose": {"xyz": BIN_XYZ}}]),
    )
}

/// The robot with its gripper and `obstacles` (scene-file JSON), built independently of the node.
pub fn scene_with(urdf: &str, obstacles: serde_json::Value) -> RobotScene {
    let scene = std::fs::read_to_string(here("config/iiwa_scene.json")).expect("scene");
    let mut v: serde_json::Value = serde_json::from_str(&scene).expect("json");
    v["obstacles"] = obstacles;
    v["allowed_collisions"] = serde_json::json!([]);
    let scene = SceneFile::parse(&v.to_string(), "test scene").expect("scene parses");
    RobotScene::new(RobotModel::from_urdf_str(urdf).expect("urdf"), &scene, &MeshResolver::default())
        .expect("scene")
}

pub fn min_clearance(scene: &RobotScene, traj: &Trajectory, dt: f64) -> f64 {
    let mut m = f64::INFINITY;
    for t in traj.sample_times(dt).into_iter().chain([traj.end_time()]) {
        let q = traj.position(t).expect("inside");
        let posed = scene.pose_unchecked(q.as_slice());
        let d = scene.closest_of(&posed, scene.pairs.iter().filter(|p| !p.self_pair)).expect("a pair");
        m = m.min(d.distance);
    }
    m
}

/// The bundled node state with the robot, and the tour AS -> CS -> LB -> AS planned without
/// obstacles.
pub fn planned_tour() -> (NodeConfig, State, PlanContext, Trajectory, PlanTrajectoryRequest, String) {
    let cfg = read_config(&here("config/iiwa.yaml")).expect("bundled config");
    let urdf = std::fs::read_to_string(here("urdf/iiwa14.urdf")).expect("urdf");
    let RegionSource::File(file) = &cfg.regions else { panic!("the bundled config names a region file") };
    let regions = read_region_file(file).expect("regions");
    let mut state = State::new(regions, node_scene(cfg.scene_file.as_deref(), false).expect("scene file"));
    state.set_robot(&urdf, "test", &cfg);
    assert!(state.world.is_some(), "collision model: {}", state.last_error);
    let names = state.limits.as_ref().expect("limits").names.clone();
    let goal = |q: &[f64; 7]| JointGoal { positions: q.to_vec(), stop: true, ..JointGoal::default() };
    let req = PlanTrajectoryRequest {
        request_id: "tour".into(),
        start: JointState { name: names.clone(), position: AS.to_vec(), ..JointState::default() },
        goals: vec![goal(&CS), goal(&LB), goal(&AS)],
        time_weight: 0.0,
        path_length_weight: 0.0,
        smoothness_weight: 0.0,
        ..PlanTrajectoryRequest::default()
    };
    let ctx = state.context(&cfg).expect("context");
    let problem = state.prepare(&req, &cfg).expect("a problem");
    let first = plan_problem(&req, &problem, &ctx, Header::default());
    assert_eq!(first.response.error_code, error_codes::SUCCESS, "{}", first.response.message);
    let old = first.trajectory.expect("trajectory");
    (cfg, state, ctx, old, req, urdf)
}
