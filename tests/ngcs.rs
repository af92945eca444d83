//! Nonlinear rounding (NGCS): the nonlinear benchmarks of `tests/data/benchmarks` solve, pass
//! the independent checker and cost no more than Drake + SNOPT; the nonlinear stage repairs
//! what the convex surrogates leave; minimum-distance constraints clear obstacles the regions
//! don't know. (Times are measured by `benches/compare_drake.py --all`, not here.)

use gcs_planner::io::{parse_problem_str, read_problem_file, FileFormat};
use gcs_planner::trajopt::check::{check_trajectory, obstacle_distance_lower_bound};
use gcs_planner::trajopt::{
    plan, CandidateStatus, DerivativeSurrogate, Metric, PlanResult, PlanStatus, PlannerSettings, Problem,
    RefineStatus, Trajectory,
};
use std::path::PathBuf;

/// A benchmark problem of `tests/data/benchmarks`; panics if it is missing.
fn benchmark(name: &str) -> Problem {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/benchmarks").join(name);
    assert!(p.is_file(), "test data {} is missing", p.display());
    read_problem_file(&p).expect("benchmark parses")
}

fn solved(problem: &Problem) -> (PlanResult, Trajectory) {
    let r = plan(problem, &PlannerSettings::default());
    assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
    let traj = r.trajectory.clone().expect("trajectory");
    let check = check_trajectory(problem, &traj);
    assert!(check.passed, "{:?}", check.violations);
    (r, traj)
}

/// Largest |q⁽ᵏ⁾| over dense samples of every segment, per coordinate maximum.
fn peak_derivative(traj: &Trajectory, k: usize) -> f64 {
    let mut peak: f64 = 0.0;
    for seg in &traj.segments {
        let d = seg.curve.derivative(k);
        for i in 0..=400 {
            let v = d.eval(i as f64 / 400.0) / seg.duration.powi(k as i32);
            peak = peak.max(v.amax());
        }
    }
    peak
}

/// Drake 1.51.1 + SNOPT's costs on this machine (`tests/data/benchmarks/README.md`).
const DRAKE: [(&str, f64); 4] =
    [("2d_ngcs", 24.296), ("2d_passage", 25.545), ("2d_multi", 10.989), ("iiwa_tour_ngcs", 23.355)];

#[test]
fn nonlinear_benchmarks_pass_the_checker_at_or_below_drakes_cost() {
    for (name, drake) in DRAKE {
        let problem = benchmark(&format!("{name}.json"));
        let (r, traj) = solved(&problem);
        let cost = r.cost.expect("cost");
        // Drake's figures are rounded to 3 decimals.
        assert!(cost <= drake + 5e-4, "{name}: cost {cost} vs Drake + SNOPT {drake}");
        for g in problem.subgraphs.iter().filter(|g| g.order > 0) {
            for b in &g.derivative_bounds {
                let bound = b.bounds.ub.amax().max(b.bounds.lb.abs().amax());
                let peak = peak_derivative(&traj, b.order);
                assert!(peak <= bound * (1.0 + 1e-6), "{name}: |q^({})| {peak} > {bound}", b.order);
            }
        }
    }
}

#[test]
fn uav_trajectories_keep_c4_continuity_with_short_segments() {
    // Drake + SNOPT breaks C⁴ here (relative gap 1.07 at a 1 ms segment); h_min = 1e-3 s.
    for name in ["uav_ngcs", "uav_minsnap"] {
        let problem = benchmark(&format!("{name}.json"));
        let (r, traj) = solved(&problem);
        let check = r.check.expect("check");
        let gap = check
            .metrics
            .iter()
            .filter(|m| matches!(m.0, Metric::ContinuityGap { .. }))
            .map(|m| m.1)
            .fold(0.0, f64::max);
        assert!(gap <= 1e-4, "{name}: C^k gap {gap}");
        assert!(peak_derivative(&traj, 2) <= 10.0 * (1.0 + 1e-6), "{name}: acceleration above 10 m/s²");
        assert!(traj.segments.iter().all(|s| s.duration >= 1e-3 * (1.0 - 1e-9)));
    }
}

#[test]
fn the_nonlinear_stage_repairs_the_acceleration_bound() {
    let mut problem = benchmark("2d_ngcs.json");
    problem.solver.nonlinear = false;
    let convex = plan(&problem, &PlannerSettings::default());
    let traj = convex.trajectory.expect("convex trajectory");
    // The surrogate (h0 = 1 s) does not bound the true acceleration.
    assert!(peak_derivative(&traj, 2) > 1.0 + 1e-3, "convex result already within the bound");
    assert!(!check_trajectory(&problem, &traj).passed);
    problem.solver.nonlinear = true;
    let (_, fixed) = solved(&problem);
    assert!(peak_derivative(&fixed, 2) <= 1.0 + 1e-6);
}

/// A corridor box with an obstacle ball slightly off its center line.
fn corridor(min_distance: f64) -> Problem {
    let text = format!(
        r#"{{
        "format": "gcs-planner/problem@1", "dimension": 2,
        "subgraphs": [
            {{ "name": "start", "order": 0, "regions": [ {{ "point": [0.2, 1.0] }} ] }},
            {{ "name": "free", "order": 5, "h_min": 1e-3, "h_max": 20,
               "regions": [ {{ "lb": [0, 0], "ub": [4, 2] }} ],
               "costs": {{ "time": 1.0, "path_length": 1.0 }},
               "velocity_bounds": {{ "lb": [-1, -1], "ub": [1, 1] }},
               "derivative_bounds": [ {{ "order": 2, "lb": [-2, -2], "ub": [2, 2], "h0": 1.0 }} ] }},
            {{ "name": "goal", "order": 0, "regions": [ {{ "point": [3.8, 1.0] }} ] }}
        ],
        "connections": [ {{ "from": "start", "to": "free", "zero_derivatives": 1 }},
                         {{ "from": "free", "to": "goal", "zero_derivatives": 1 }} ],
        "source": "start", "target": "goal",
        "obstacles": [ {{ "center": [2.0, 1.05], "radius": 0.3 }} ],
        "min_distance": {min_distance}, "sample_step": 0.05,
        "solver": {{ "nonlinear": true }}
    }}"#
    );
    parse_problem_str(&text, FileFormat::Json).expect("corridor parses")
}

#[test]
fn min_distance_pushes_the_path_off_an_obstacle_the_regions_dont_know() {
    let mut problem = corridor(0.1);
    problem.solver.nonlinear = false;
    let convex = plan(&problem, &PlannerSettings::default()).trajectory.expect("convex");
    let clearance = |traj: &Trajectory| {
        let mut worst = f64::INFINITY;
        for seg in &traj.segments {
            for i in 0..=2000 {
                let q = seg.curve.eval(i as f64 / 2000.0);
                worst = worst.min(obstacle_distance_lower_bound(&problem.obstacles[0], &q));
            }
        }
        worst
    };
    assert!(clearance(&convex) < 0.0, "the convex path should cross the ball");
    problem.solver.nonlinear = true;
    let (r, traj) = solved(&problem);
    let c = clearance(&traj);
    // Constraints hold at the samples (every 0.05 m of the region's extent); between them the
    // curve may dip by a little.
    assert!(c >= 0.1 - 5e-3, "clearance {c}, candidates {:?}", r.candidates);
}

#[test]
fn a_time_limit_returns_in_time_with_the_best_feasible_trajectory_or_none() {
    let mut problem = benchmark("2d_ngcs.json");
    for limit in [0.01, 0.08, 0.3] {
        problem.solver.time_limit_s = Some(limit);
        let t = std::time::Instant::now();
        let r = plan(&problem, &PlannerSettings::default());
        let took = t.elapsed().as_secs_f64();
        // One convex solve may finish after the deadline; nothing waits much longer.
        assert!(took < limit + 0.25, "limit {limit} s, took {took} s");
        match r.status {
            PlanStatus::Solved | PlanStatus::TimeLimit => {}
            s => panic!("limit {limit}: status {s:?} ({:?})", r.error),
        }
        if let Some(traj) = &r.trajectory {
            assert!(check_trajectory(&problem, traj).passed, "limit {limit}: an infeasible trajectory");
        } else {
            assert_eq!(r.status, PlanStatus::TimeLimit);
        }
    }
}

#[test]
fn the_piecewise_mccormick_relaxation_bounds_and_solves() {
    let mut problem = benchmark("2d_ngcs.json");
    problem.solver.derivative_surrogate = DerivativeSurrogate::McCormick { pieces: 3 };
    let (r, _) = solved(&problem);
    let (lower, cost) = (r.relaxation_cost.expect("bound"), r.cost.expect("cost"));
    assert!(lower <= cost, "relaxation {lower} above the refined cost {cost}");
    // Within 1 % of Drake + SNOPT (the copies change which paths are rounded).
    assert!(cost <= 24.296 * 1.01, "cost {cost}");
}

#[test]
fn the_bundled_ngcs_example_solves() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/problems/2d_ngcs.json");
    let problem = read_problem_file(&path).expect("bundled example parses");
    let (r, traj) = solved(&problem);
    assert!(r.cost.expect("cost") <= 24.296 + 5e-4, "cost {:?}", r.cost);
    assert!(peak_derivative(&traj, 2) <= 1.0 + 1e-6);
    assert!((traj.duration() - 12.60).abs() < 0.01, "duration {}", traj.duration());
}

#[test]
fn refinement_results_do_not_depend_on_thread_timing() {
    // Candidates are abandoned only against the lead candidates, never abandoned themselves,
    // so repeated runs, here with other work competing for the threads, give the same result.
    let problem = benchmark("2d_multi.json");
    let busy = std::thread::spawn(|| {
        let t = std::time::Instant::now();
        let mut x = 0u64;
        while t.elapsed().as_secs_f64() < 1.0 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        x
    });
    let a = plan(&problem, &PlannerSettings::default());
    let b = plan(&problem, &PlannerSettings::default());
    let _ = busy.join();
    assert_eq!(a.cost, b.cost);
    assert_eq!(a.path, b.path);
    let status = |r: &PlanResult| {
        r.candidates.iter().map(|c| (c.cost, c.status, c.detail.clone())).collect::<Vec<_>>()
    };
    assert_eq!(status(&a), status(&b));
}

#[test]
fn neither_speculation_nor_the_thread_count_changes_the_refinement() {
    // The guessed path is refined beside the relaxation and leads the abandonment; without a
    // spare core (or with speculation off) it is refined with the others instead. On 2d_ngcs
    // the guess is the runner-up and three candidates are abandoned; on 2d_multi the guess
    // is not the winner either. In one stage of the iiwa tour the guess is 48 % above the
    // cheapest convex cost: it must be refined, as a lead, whether speculated or not.
    for name in ["2d_ngcs.json", "2d_multi.json", "iiwa_tour_ngcs.json"] {
        let problem = benchmark(name);
        let on = plan(&problem, &PlannerSettings::default());
        let off = plan(&problem, &PlannerSettings { speculate: false, ..PlannerSettings::default() });
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
        let single = pool.install(|| plan(&problem, &PlannerSettings::default()));
        assert_eq!(on.status, PlanStatus::Solved, "{name}: {:?}", on.error);
        let status = |r: &PlanResult| {
            r.candidates.iter().map(|c| (c.cost, c.status, c.detail.clone())).collect::<Vec<_>>()
        };
        assert!(
            status(&on)
                .iter()
                .any(|c| matches!(c.1, CandidateStatus::Refined(RefineStatus::Abandoned { .. }))),
            "{name}: {:?}",
            status(&on)
        );
        for other in [&off, &single] {
            assert_eq!(on.cost, other.cost, "{name}");
            assert_eq!(on.path, other.path, "{name}");
            assert_eq!(status(&on), status(other), "{name}");
        }
    }
}
