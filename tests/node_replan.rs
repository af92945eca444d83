//! The node's obstacle handling without DDS, on the bundled iiwa configuration: a plan
//! becomes active, a fallen bin the regions don't know is reported as a
//! `moveit_msgs/CollisionObject`, the watch finds the trajectory within `min_distance` and
//! replans the rest of it from the state `latency_s` ahead (thesis 4.3.2). The replanned
//! trajectory is verified independently: a robot scene built here from the URDF, the gripper
//! and the bin, its clearance sampled every millisecond, and the joint limits.

use gcs_planner::robot::kinematics::fk;
use gcs_planner::robot::{MeshResolver, RobotModel, RobotScene, SceneFile};
use gcs_planner::ros::config::{read_config, NodeConfig, RegionSource};
use gcs_planner::ros::jobs::{clearance_failure, plan_problem, PlanContext};
use gcs_planner::ros::msgs::{error_codes, Header, JointGoal, JointState, PlanTrajectoryRequest};
use gcs_planner::ros::regions::read_region_file;
use gcs_planner::ros::scene_msgs::{operation, primitive, CollisionObject, Point, Pose, SolidPrimitive};
use gcs_planner::ros::state::State;
use gcs_planner::ros::watch::{watch, Watch};
use gcs_planner::ros::world::node_scene;
use gcs_planner::trajopt::Trajectory;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn here(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

// The tour's milestones (rad), as in tests/interop/run_interop.py.
const AS: [f64; 7] = [6.42e-05, 0.471953, -0.000149, -0.671673, 0.000185, 0.426170, 1.570692];
const CS: [f64; 7] = [-0.000176, 0.683028, 0.000245, -1.647823, 2.09e-05, -0.759055, 1.570626];
const LB: [f64; 7] = [1.332666, 0.786593, 0.362338, -1.491653, -0.319251, 0.921732, 1.791190];
const BIN_XYZ: [f64; 3] = [0.338, 0.353, 0.343];
const BIN_SIZE: [f64; 3] = [0.2, 0.2, 0.1];

/// A ball of radius `r` (m) named `id` at `xyz` (m, base frame).
fn ball(id: &str, xyz: [f64; 3], r: f64) -> CollisionObject {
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
fn link_at(urdf: &str, traj: &Trajectory, t: f64, link: &str) -> [f64; 3] {
    let model = RobotModel::from_urdf_str(urdf).expect("urdf");
    let q = traj.position(t).expect("inside");
    let k = fk(&model, q.as_slice());
    let p = k.link_poses[model.link(link).expect("link")].translation.vector;
    [p.x, p.y, p.z]
}

/// Velocity and acceleration limits at every 1 ms sample.
fn assert_within_limits(state: &State, traj: &Trajectory) {
    let limits = state.limits.as_ref().unwrap();
    for t in traj.sample_times(1e-3) {
        let (v, a) = (traj.velocity(t).unwrap(), traj.acceleration(t).unwrap());
        for i in 0..7 {
            assert!(v[i].abs() <= limits.velocity[i] * (1.0 + 1e-6), "velocity of joint {i} at {t}");
            assert!(a[i].abs() <= limits.acceleration[i] * (1.0 + 1e-6), "acceleration of joint {i} at {t}");
        }
    }
}

fn bin(op: u8, xyz: [f64; 3]) -> CollisionObject {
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
fn independent_scene(urdf: &str) -> RobotScene {
    scene_with(
        urdf,
        serde_json::json!([{"name": "bin", "shape": {"box": {"size": BIN_SIZE}}, "pose": {"xyz": BIN_XYZ}}]),
    )
}

/// The robot with its gripper and `obstacles` (scene-file JSON), built independently of the node.
fn scene_with(urdf: &str, obstacles: serde_json::Value) -> RobotScene {
    let scene = std::fs::read_to_string(here("config/iiwa_scene.json")).expect("scene");
    let mut v: serde_json::Value = serde_json::from_str(&scene).expect("json");
    v["obstacles"] = obstacles;
    v["allowed_collisions"] = serde_json::json!([]);
    let scene = SceneFile::parse(&v.to_string(), "test scene").expect("scene parses");
    RobotScene::new(RobotModel::from_urdf_str(urdf).expect("urdf"), &scene, &MeshResolver::default())
        .expect("scene")
}

fn min_clearance(scene: &RobotScene, traj: &Trajectory, dt: f64) -> f64 {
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
fn planned_tour() -> (NodeConfig, State, PlanContext, Trajectory, PlanTrajectoryRequest, String) {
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

#[test]
fn a_fallen_bin_on_the_active_trajectory_is_replanned_around() {
    let (cfg, mut state, ctx, old, req, urdf) = planned_tour();
    let check = independent_scene(&urdf);
    let before = min_clearance(&check, &old, 1e-3);
    assert!(
        before < cfg.obstacles.min_distance_m,
        "the bin must block the regions' plan (clearance {before})"
    );
    // The robot starts the tour in 8 s: tests share the two cores (and CI machines may be
    // busier still), and the replan must be ready before the robot reaches its start. This
    // test is about the replan's result; its speed is measured by benches/replan.sh.
    let origin = Instant::now() + Duration::from_secs(8);
    state.activate(req, old.clone(), origin, 0);

    // The bin arrives; after the coalescing window the watch replans.
    state.apply_object(&bin(operation::ADD, BIN_XYZ));
    assert_eq!(state.updates, (1, 0), "{}", state.last_error);
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    let setup = state.setup.clone();
    assert!(setup.is_some());
    let plan = state.active.clone().expect("active");
    let t0 = Instant::now();
    let w = watch(&plan, setup.as_ref(), &ctx, &cfg.obstacles, None, t0);
    let Watch::Replanned { clearance, planned, from_s, request } = w else { panic!("not replanned: {w:?}") };
    eprintln!(
        "old clearance {:.4} m at t = {:.3} s; replanned from t = {from_s:.3} s in {:.3} s (solve {:.3} s), {} goals left",
        clearance.min_m,
        clearance.at_s,
        t0.elapsed().as_secs_f64(),
        planned.response.planning_time,
        request.goals.len()
    );
    let new = planned.trajectory.expect("a new trajectory");
    // It starts in the old trajectory's state at from_s and ends at the tour's end, at rest.
    let gap = (new.position(new.start_time()).unwrap() - old.position(from_s).unwrap()).amax();
    let vgap = (new.velocity(new.start_time()).unwrap() - old.velocity(from_s).unwrap()).amax();
    assert!(gap < 1e-6 && vgap < 1e-5, "start: position gap {gap:.2e}, velocity gap {vgap:.2e}");
    let end = new.position(new.end_time()).unwrap();
    assert!((0..7).all(|i| (end[i] - AS[i]).abs() < 1e-6), "ends at AS");
    assert!(new.velocity(new.end_time()).unwrap().amax() < 1e-6);
    let after = min_clearance(&check, &new, 1e-3);
    eprintln!("clearance of the replanned trajectory at 1 ms samples: {after:.4} m (was {before:.4})");
    // min_distance at 1 ms samples (planned to 5 % more at the rounding's samples).
    assert!(after >= cfg.obstacles.min_distance_m, "clearance {after}");
    assert_within_limits(&state, &new);

    // The new plan is active and clear of the bin; moved far away and removed, the bin
    // leaves it clear.
    state.activate(*request, new.clone(), origin + Duration::from_secs_f64(from_s), 1);
    let plan = state.active.clone().unwrap();
    assert!(matches!(
        watch(&plan, state.setup.as_ref(), &ctx, &cfg.obstacles, None, Instant::now()),
        Watch::Clear(_)
    ));
    state.apply_object(&bin(operation::MOVE, [2.0, 2.0, 0.5]));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    let plan = state.active.clone().unwrap();
    assert!(matches!(
        watch(&plan, state.setup.as_ref(), &ctx, &cfg.obstacles, None, Instant::now()),
        Watch::Clear(_)
    ));
    state.apply_object(&bin(operation::REMOVE, BIN_XYZ));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    assert!(state.setup.is_none());
    assert!(matches!(watch(&plan, None, &ctx, &cfg.obstacles, None, Instant::now()), Watch::Clear(None)));
}

#[test]
fn a_replan_that_cannot_succeed_leaves_the_plan_blocked_and_says_why() {
    let (cfg, mut state, ctx, old, req, _) = planned_tour();
    state.activate(req, old, Instant::now(), 0);
    // A block around the shoulder: every configuration of the arm is within min_distance.
    let mut pillar = bin(operation::ADD, [0.0, 0.0, 0.4]);
    pillar.id = "pillar".into();
    pillar.primitives[0].dimensions = vec![0.4, 0.4, 0.3];
    state.apply_object(&pillar);
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    let plan = state.active.clone().expect("active");
    match watch(&plan, state.setup.as_ref(), &ctx, &cfg.obstacles, None, Instant::now()) {
        Watch::Blocked(c, why) => {
            assert!(c.min_m < cfg.obstacles.min_distance_m, "{c:?}");
            // Already within min_distance: too late for a replan, and for a stop.
            assert!(why.contains("`pillar#0`") && why.contains("no time to stop"), "{why}");
            eprintln!("blocked: {why}");
        }
        other => panic!("expected a block with nothing published, got {other:?}"),
    }
    // A new request from there is refused at once, naming the pair.
    let refused = state.prepare(&plan.request, &cfg).expect_err("start within min_distance");
    assert_eq!(refused.error_code, error_codes::START_STATE_INVALID, "{}", refused.message);
    assert!(refused.message.contains("pillar"), "{}", refused.message);
    // With replanning off the watch reports the block without trying.
    let (request, trajectory) = (plan.request.clone(), plan.trajectory.clone());
    state.activate(request, trajectory, Instant::now(), 0);
    let plan = state.active.clone().expect("active");
    let mut off = cfg.obstacles.clone();
    off.replan = false;
    let w = watch(&plan, state.setup.as_ref(), &ctx, &off, None, Instant::now());
    assert!(matches!(&w, Watch::Blocked(_, why) if why.contains("off")), "{w:?}");
}

#[test]
fn objects_that_arrive_before_the_robot_description_are_applied_when_it_comes() {
    let cfg = read_config(&here("config/iiwa.yaml")).expect("bundled config");
    let RegionSource::File(file) = &cfg.regions else { panic!("the bundled config names a region file") };
    let regions = read_region_file(file).expect("regions");
    let mut state = State::new(regions, node_scene(cfg.scene_file.as_deref(), false).expect("scene file"));
    state.apply_object(&bin(operation::ADD, BIN_XYZ));
    let mut bad = bin(operation::ADD, BIN_XYZ);
    bad.id = "bad".into();
    bad.pose.position.x = f64::NAN;
    state.apply_object(&bad);
    assert_eq!((state.pending_objects.len(), state.updates), (2, (0, 0)));
    let urdf = std::fs::read_to_string(here("urdf/iiwa14.urdf")).expect("urdf");
    state.set_robot(&urdf, "test", &cfg);
    // Applied in order once there is a model: the bin kept, the NaN one refused.
    assert!(state.pending_objects.is_empty());
    assert_eq!(state.updates, (1, 1), "{}", state.last_error);
    assert_eq!(state.objects().map(|o| o.len()), Some(1));
}

#[test]
fn an_obstacle_reached_before_a_replan_could_start_brings_a_stop_before_it() {
    let (cfg, mut state, ctx, old, req, urdf) = planned_tour();
    // A 6 cm ball on link 7's path 0.7 s into the tour: reached before a replan could start
    // (latency_s = 1 s), so the node stops along the path instead.
    let xyz = link_at(&urdf, &old, 0.7, "iiwa_link_7");
    let origin = Instant::now();
    state.activate(req, old.clone(), origin, 0);
    state.apply_object(&ball("ball", xyz, 0.06));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    let plan = state.active.clone().expect("active");
    let w = watch(&plan, state.setup.as_ref(), &ctx, &cfg.obstacles, None, Instant::now());
    let Watch::Stopped { trajectory: stop, from_s, rest_at_s, why, message, .. } = w else {
        panic!("not stopped: {w:?}")
    };
    eprintln!("stopped from t = {from_s:.3} s, at rest at t = {rest_at_s:.3} s: {why}");
    assert!(why.contains("before a replan could start"), "{why}");
    assert!(rest_at_s < 0.7 && from_s < rest_at_s, "{from_s} {rest_at_s}");
    // Checked independently: it leaves the old trajectory in its state at from_s, keeps the
    // limits, ends at rest, and stays min_distance clear of the ball at 1 ms samples.
    let at = |t: &Trajectory, k: usize, s: f64| t.derivative(k, s).unwrap();
    assert!((at(&stop, 0, 0.0) - at(&old, 0, from_s)).amax() < 1e-9);
    assert!((at(&stop, 1, 0.0) - at(&old, 1, from_s)).amax() < 1e-9);
    assert!(at(&stop, 1, stop.end_time()).amax() < 1e-9, "at rest");
    assert_within_limits(&state, &stop);
    let check = scene_with(
        &urdf,
        serde_json::json!([{"name": "ball", "shape": {"sphere": {"radius": 0.06}}, "pose": {"xyz": xyz}}]),
    );
    let d = min_clearance(&check, &stop, 1e-3);
    assert!(d >= cfg.obstacles.min_distance_m, "the stop comes within {d} m");
    assert!(min_clearance(&check, &old, 1e-3) < 0.0, "the ball blocks the old trajectory");
    assert_eq!(message.points.last().map(|p| p.velocities.iter().all(|v| v.abs() < 1e-9)), Some(true));
}

#[test]
fn obstacles_that_block_nothing_are_not_replanned() {
    let (cfg, mut state, ctx, old, req, urdf) = planned_tour();
    state.activate(req, old.clone(), Instant::now(), 0);
    // Balls of 5-10 cm near link 7's path, kept only where an independent check finds them
    // at least 5 cm from the robot all along the tour, and one far away.
    let mut placed = Vec::new();
    let mut json = Vec::new();
    for (k, t) in [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0].into_iter().enumerate() {
        let p = link_at(&urdf, &old, t, "iiwa_link_7");
        for (dx, dy, dz) in
            [(0.3, 0.0, 0.0), (-0.3, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, -0.3, 0.0), (0.0, 0.0, 0.3)]
        {
            let (xyz, r) = ([p[0] + dx, p[1] + dy, p[2] + dz], 0.05 + 0.01 * (k % 6) as f64);
            let one =
                serde_json::json!([{"name": "b", "shape": {"sphere": {"radius": r}}, "pose": {"xyz": xyz}}]);
            if min_clearance(&scene_with(&urdf, one.clone()), &old, 1e-3) >= 0.05 {
                placed.push(ball(&format!("near{k}"), xyz, r));
                json.push(one[0].clone());
                break;
            }
        }
    }
    assert!(placed.len() >= 4, "only {} balls near the path", placed.len());
    placed.push(ball("far", [2.0, 2.0, 0.5], 0.2));
    for b in &placed {
        state.apply_object(b);
    }
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    assert_eq!(state.objects().map(|o| o.len()), Some(placed.len()));
    let plan = state.active.clone().expect("active");
    let w = watch(&plan, state.setup.as_ref(), &ctx, &cfg.obstacles, None, Instant::now());
    match w {
        Watch::Clear(Some(c)) => assert!(c.min_m >= cfg.obstacles.min_distance_m, "{c:?}"),
        Watch::Clear(None) => {}
        other => panic!("a replan or stop for obstacles that block nothing: {other:?}"),
    }
}

#[test]
fn a_plan_closer_than_min_distance_at_1_ms_samples_is_not_solved() {
    let (mut cfg, mut state, _, old, req, _) = planned_tour();
    // With the bin reported, plans keep 0.021 m at the rounding's samples: a node that
    // promises 0.03 m must refuse them, while one that promises 0.02 m accepts them.
    state.apply_object(&bin(operation::ADD, BIN_XYZ));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    let setup = state.setup.clone().expect("a setup");
    let why = clearance_failure(&old, &setup, 0.02).expect("the old tour hits the bin");
    assert!(why.contains("1 ms"), "{why}");
    let problem = state.prepare(&req, &cfg).expect("a problem");
    let ctx = state.context(&cfg).expect("context");
    let ok = plan_problem(&req, &problem, &ctx, Header::default());
    assert_eq!(ok.response.error_code, error_codes::SUCCESS, "{}", ok.response.message);
    let traj = ok.trajectory.expect("solved");
    assert!(clearance_failure(&traj, &setup, 0.02).is_none());
    cfg.obstacles.min_distance_m = 0.03;
    let strict = PlanContext { min_distance_m: 0.03, ..ctx };
    let refused = plan_problem(&req, &problem, &strict, Header::default());
    assert_eq!(refused.response.error_code, error_codes::INVALID_MOTION_PLAN, "{}", refused.response.message);
    assert!(refused.response.message.contains("1 ms"), "{}", refused.response.message);
    assert!(refused.trajectory.is_none());
}

#[test]
fn a_bin_that_stays_is_carved_into_the_regions_and_plans_past_it_need_no_rows() {
    let (cfg, mut state, ctx, old, req, urdf) = planned_tour();
    let check = independent_scene(&urdf);
    let configured = state.regions.regions.len();
    // The active tour's start and goals are what the carve keeps in regions.
    state.activate(req.clone(), old, Instant::now() + Duration::from_secs(3600), 0);
    state.apply_object(&bin(operation::ADD, BIN_XYZ));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    // Not yet unchanged for learn_after_s: nothing to carve.
    assert!(state.learn_job(&cfg, Instant::now()).is_none());
    let t0 = Instant::now();
    let problem = state.prepare(&req, &cfg).expect("a problem");
    assert!(problem.robot.is_some(), "before learning, plans keep rows to the bin");
    let rows = plan_problem(&req, &problem, &state.context(&cfg).unwrap(), Header::default());
    let rows_s = t0.elapsed().as_secs_f64();
    assert_eq!(rows.response.error_code, error_codes::SUCCESS, "{}", rows.response.message);

    let later = Instant::now() + Duration::from_secs_f64(cfg.obstacles.learn_after_s + 1.0);
    let job = state.learn_job(&cfg, later).expect("the bin stayed: a carve is due");
    assert!(state.learn_job(&cfg, later).is_none(), "one carve at a time");
    let t0 = Instant::now();
    let (key, result) = job();
    let carve_s = t0.elapsed().as_secs_f64();
    let (set, summary) = result.clone().expect("carved");
    eprintln!("carved: {summary:?} in {carve_s:.2} s");
    assert!(summary.cut >= 1);
    // Independent check of every piece: fresh samples in collision with the bin.
    for (name, r) in set.names.iter().zip(&set.regions) {
        let p = r.to_hpolytope();
        let (c, _) = p.chebyshev_center().unwrap().expect("not empty");
        let how = gcs_planner::regions::sampling::HitAndRun { burn_in: 200, thin: 10, chains: 10 };
        let qs = gcs_planner::regions::sampling::hit_and_run(&p, &c, None, 1000, &how, 99).unwrap();
        let bad = qs.iter().filter(|q| check.in_collision(q.as_slice()).unwrap().0).count();
        assert!(bad <= 10, "{name}: {bad} of {} samples collide with the bin", qs.len());
    }
    state.learned(key, result);
    assert!(state.regions_learned(), "{}", state.last_error);
    assert!(state.regions.regions.len() > configured);

    // Planned again: on the learned regions, with no rows to the bin, and clear at 1 ms.
    let problem = state.prepare(&req, &cfg).expect("a problem");
    assert!(problem.robot.is_none(), "the learned regions stand for the bin");
    let fallback = state.prepare_fallback(&req, &cfg).expect("a fallback");
    let t0 = Instant::now();
    let ctx_now = state.context(&cfg).unwrap();
    let planned = gcs_planner::ros::jobs::plan_or_fall_back(
        &req,
        &problem,
        Some(&fallback),
        &ctx_now,
        Header::default(),
    );
    let learned_s = t0.elapsed().as_secs_f64();
    assert_eq!(planned.response.error_code, error_codes::SUCCESS, "{}", planned.response.message);
    let traj = planned.trajectory.expect("trajectory");
    let clearance = min_clearance(&check, &traj, 1e-3);
    eprintln!(
        "tour past the bin: rows {rows_s:.2} s, learned regions {learned_s:.2} s; clearance at 1 ms {clearance:.4} m"
    );
    assert!(clearance >= cfg.obstacles.min_distance_m, "clearance {clearance}");
    assert_within_limits(&state, &traj);
    assert!(ctx.regions.regions.len() == configured);

    // Removed: the configured regions at once; back at the same place: the learned ones.
    state.apply_object(&bin(operation::REMOVE, BIN_XYZ));
    assert!(state.settle(0.0, Instant::now() + Duration::from_secs(1)));
    assert!(!state.regions_learned());
    assert_eq!(state.regions.regions.len(), configured);
    state.apply_object(&bin(operation::ADD, BIN_XYZ));
    assert!(state.settle(0.0, Instant::now() + Duration::from_secs(2)));
    assert!(state.regions_learned(), "the learned graph is kept for the bin");
}
