//! The node with regions it builds itself (`regions_build`), without DDS: the planar arm's
//! build configuration is built at the first start and loaded from its cache at the second; a
//! request whose goal no region holds is answered by growing a region there (saved to the
//! cache) and planning on the grown graph.

use gcs_planner::geometry::ConvexSet;
use gcs_planner::regions::CacheOutcome;
use gcs_planner::ros::config::{read_config, RegionSource};
use gcs_planner::ros::grower::Grower;
use gcs_planner::ros::jobs::{build_problem, outside_points, plan_problem};
use gcs_planner::ros::msgs::{error_codes, Header, JointGoal, JointState, PlanTrajectoryRequest};
use gcs_planner::ros::state::State;
use gcs_planner::ros::world::node_scene;
use nalgebra::DVector;
use std::path::PathBuf;
use std::sync::Arc;

fn data(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/robot").join(p)
}

#[test]
fn a_goal_no_region_holds_gets_a_grown_region_and_is_planned() {
    let dir = std::env::temp_dir().join(format!("gcs-node-regions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["planar2.urdf", "planar2_boxes.json"] {
        std::fs::copy(data(f), dir.join(f)).unwrap();
    }
    // One hand region and no automatic seeds: most of the free space is uncovered.
    std::fs::write(
        dir.join("build.yaml"),
        "urdf: planar2.urdf\nscene: planar2_boxes.json\nseeds:\n  - {name: home, q: [0.0, 0.3]}\n\
         coverage: {target: 0.01, max_regions: 1}\ncache: regions.cache.json\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("node.yaml"),
        // The scene's boxes join the minimum-distance rows (the default with regions_build).
        "regions_build: build.yaml\nrobot_description_file: planar2.urdf\nscene_file: planar2_boxes.json\n",
    )
    .unwrap();
    let cfg = read_config(&dir.join("node.yaml")).expect("node config");
    let RegionSource::Build(build) = &cfg.regions else { panic!("{:?}", cfg.regions) };

    let (grower, outcome) = Grower::load(build).expect("built");
    assert!(matches!(outcome, CacheOutcome::Built { .. }), "{outcome:?}");
    let (_, again) = Grower::load(build).expect("loaded");
    assert!(matches!(again, CacheOutcome::Loaded { .. }), "the second start loads: {again:?}");
    let regions = grower.region_set();
    assert_eq!(regions.regions.len(), 1);

    assert!(cfg.obstacles.scene_obstacles);
    let scene = node_scene(cfg.scene_file.as_deref(), cfg.obstacles.scene_obstacles).unwrap();
    assert!(!scene.obstacles.is_empty());
    let mut state = State::new(regions, scene);
    state.grower = Some(Arc::new(std::sync::Mutex::new(grower)));
    state.set_robot(&std::fs::read_to_string(dir.join("planar2.urdf")).unwrap(), "test", &cfg);
    let names = state.limits.as_ref().expect("the planar arm's joints").names.clone();
    // A goal just outside the one region, toward the hand seed `up` of the full build (free
    // space there, so the region grown at it overlaps the first).
    let (home, up) = (DVector::from_vec(vec![0.0, 0.3]), DVector::from_vec(vec![1.6, 0.2]));
    let inside = |q: &DVector<f64>| state.regions.regions.iter().any(|r| r.contains(q, 1e-9));
    let t_out = (0..=100)
        .map(|k| k as f64 / 100.0)
        .find(|&t| !inside(&(&home + (&up - &home) * t)))
        .expect("up is outside");
    // ... and clear of the boxes by 0.03 m (the goal must keep min_distance).
    state.refresh_setup();
    let setup = state.setup.clone().expect("the boxes as minimum-distance obstacles");
    let clear = |q: &DVector<f64>| setup.clearance(q.as_slice()).unwrap_or(f64::INFINITY);
    let goal: Vec<f64> = (1..=30)
        .map(|k| &home + (&up - &home) * (t_out + 0.01 * k as f64).min(1.0))
        .find(|q| clear(q) >= 0.03)
        .expect("a free goal past the region's face")
        .iter()
        .copied()
        .collect();
    let req = PlanTrajectoryRequest {
        request_id: "far".into(),
        start: JointState { name: names, position: vec![0.0, 0.3], ..JointState::default() },
        goals: vec![JointGoal { positions: goal.clone(), stop: true, ..JointGoal::default() }],
        time_weight: 0.0,
        path_length_weight: 0.0,
        smoothness_weight: 0.0,
        ..PlanTrajectoryRequest::default()
    };
    let refused = state.prepare(&req, &cfg).expect_err("no region holds the goal");
    assert_eq!(refused.error_code, error_codes::GOAL_STATE_INVALID, "{}", refused.message);
    let mut ctx = state.context(&cfg).expect("context");
    let outside = outside_points(&req, &ctx, None);
    assert_eq!(outside, vec![DVector::from_vec(goal.clone())]);

    let grower = state.grower.clone().unwrap();
    let grown = grower.lock().unwrap().grow(&outside).expect("grown");
    assert_eq!(grown, 1);
    let regions = grower.lock().unwrap().region_set();
    assert!(regions.regions.len() >= 2);
    assert!(regions.regions.iter().any(|r| r.contains(&outside[0], 1e-9)));
    ctx.regions = Arc::new(regions);
    let problem = build_problem(&req, &ctx, None, Some(&setup)).expect("now plannable");
    let planned = plan_problem(&req, &problem, &ctx, Header::default());
    assert_eq!(planned.response.error_code, error_codes::SUCCESS, "{}", planned.response.message);
    let traj = planned.trajectory.expect("trajectory");
    let end = traj.position(traj.end_time()).unwrap();
    assert!((end[0] - goal[0]).abs() < 1e-6 && (end[1] - goal[1]).abs() < 1e-6);
    // Every control point lies in a region of the grown graph (the checker's verdict too).
    for s in &traj.segments {
        let region = &ctx.regions.regions[s.region];
        assert!(matches!(region, ConvexSet::HPolytope(_)));
        for c in s.curve.control_points.column_iter() {
            assert!(region.contains(&c.into_owned(), 1e-6), "a control point outside its region");
        }
    }
    let report = planned.response.message.clone();
    let clearance = (0..=1000)
        .map(|k| traj.start_time() + traj.duration() * k as f64 / 1000.0)
        .filter_map(|t| setup.clearance(traj.position(t).unwrap().as_slice()))
        .fold(f64::INFINITY, f64::min);
    assert!(clearance >= cfg.obstacles.min_distance_m, "clearance {clearance} ({report})");
    // The grown region was saved: the next start loads it.
    let (g, o) = Grower::load(build).expect("loaded");
    assert!(matches!(o, CacheOutcome::Loaded { .. }), "{o:?}");
    assert_eq!(g.region_set().regions.len(), ctx.regions.regions.len());
    std::fs::remove_dir_all(&dir).ok();
}
