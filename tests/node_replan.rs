//! The node's obstacle handling without DDS, on the bundled iiwa configuration: a plan
//! becomes active, a fallen bin the regions don't know is reported as a
//! `moveit_msgs/CollisionObject`, the watch finds the trajectory within `min_distance` and
//! replans the rest of it from the state `latency_s` ahead (thesis 4.3.2). The replanned
//! trajectory is verified independently: a robot scene built here from the URDF, the gripper
//! and the bin, its clearance sampled every millisecond, and the joint limits.

mod node_common;

use node_common::*;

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
