//! The node's region graph learns an obstacle that stays, without DDS, on the bundled iiwa
//! configuration: the fallen bin is carved into the regions, a plan past it then needs no
//! distance rows and keeps `min_distance` at 1 ms samples (checked independently), and the
//! configured regions come back when the bin is removed. A test binary of its own: the carve
//! keeps both cores busy, which would slow the timed replans of `node_replan`.

mod node_common;

use node_common::*;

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
    let problem = state.prepare(&req, &cfg).expect("a problem");
    assert!(problem.robot.is_some(), "before learning, plans keep rows to the bin");

    let later = Instant::now() + Duration::from_secs_f64(cfg.obstacles.learn_after_s + 1.0);
    let job = state.learn_job(&cfg, later).expect("the bin stayed: a carve is due");
    assert!(state.learn_job(&cfg, later).is_none(), "one carve at a time");
    // A plan runs while the carve is under way, as in the node: the carve waits for it, and
    // the plan (on the shared worker threads) must not wait for the carve.
    let busy = state.busy.guard();
    let t0 = Instant::now();
    let carving = std::thread::spawn(job);
    std::thread::sleep(Duration::from_millis(300));
    let t1 = Instant::now();
    let rows = plan_problem(&req, &problem, &state.context(&cfg).unwrap(), Header::default());
    let rows_s = t1.elapsed().as_secs_f64();
    drop(busy);
    assert_eq!(rows.response.error_code, error_codes::SUCCESS, "{}", rows.response.message);
    let (key, result) = carving.join().expect("the carve");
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
    let (planned, fell_back) = gcs_planner::ros::jobs::plan_or_fall_back(
        &req,
        &problem,
        Some(&fallback),
        &ctx_now,
        Header::default(),
    );
    let learned_s = t0.elapsed().as_secs_f64();
    assert_eq!(planned.response.error_code, error_codes::SUCCESS, "{}", planned.response.message);
    assert!(!fell_back, "planned on the learned regions, not on the configured ones with rows");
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
