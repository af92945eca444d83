//! The convex benchmark problems of `tests/data/benchmarks`: each solves, passes the
//! independent checker, costs no more than 0.5 % above Drake's figure, and is reproducible.
//! (Times are measured by `gcs-planner bench` and `benches/compare_drake.py`, not here.)

use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::check::check_trajectory;
use gcs_planner::trajopt::{plan, Candidate, CandidateStatus, PathSource, PlanStatus, PlannerSettings};
use std::path::PathBuf;

/// A benchmark problem of `tests/data/benchmarks`; panics if it is missing.
fn benchmark(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/benchmarks").join(name);
    assert!(p.is_file(), "test data {} is missing", p.display());
    p
}

/// Drake 1.51.1's costs on this machine (`tests/data/benchmarks/README.md`).
const DRAKE: [(&str, f64); 4] =
    [("2d_gcs", 16.357), ("7d_boxes", 7.196), ("uav_gcs", 16.979), ("iiwa_tour_gcs", 19.873)];

#[test]
fn convex_benchmarks_match_or_beat_drake_and_pass_the_checker() {
    for (name, drake_cost) in DRAKE {
        let path = benchmark(&format!("{name}.json"));
        let problem = read_problem_file(&path).expect("benchmark parses");
        let r = plan(&problem, &PlannerSettings::default());
        assert_eq!(r.status, PlanStatus::Solved, "{name}: {:?}", r.error);
        let cost = r.cost.expect("cost");
        let lower = r.relaxation_cost.expect("relaxation cost");
        assert!(cost <= drake_cost * 1.005, "{name}: cost {cost} vs Drake {drake_cost}");
        assert!(lower <= cost * (1.0 + 1e-5), "{name}: relaxation {lower} above rounded cost {cost}");
        let traj = r.trajectory.as_ref().expect("trajectory");
        // The checker's verdict in the result, and a fresh run of it, both pass.
        assert!(r.check.as_ref().expect("check").passed, "{name}: {:?}", r.check);
        let again = check_trajectory(&problem, traj);
        assert!(again.passed, "{name}: {:?}", again.violations);
        // The reported cost is the cost of the returned trajectory (recomputed from the curves).
        let mut recomputed = 0.0;
        for seg in &traj.segments {
            let g = &problem.subgraphs[seg.subgraph];
            let cps = &seg.curve.control_points;
            let length: f64 = (0..cps.ncols() - 1).map(|k| (cps.column(k + 1) - cps.column(k)).norm()).sum();
            recomputed += g.costs.time * seg.duration + g.costs.path_length * length;
        }
        assert!(
            (recomputed - cost).abs() <= 1e-5 * cost.max(1.0),
            "{name}: cost {cost}, recomputed {recomputed}"
        );
    }
}

#[test]
fn rounding_with_a_fixed_seed_reproduces() {
    let path = benchmark("7d_boxes.json");
    let problem = read_problem_file(&path).expect("benchmark parses");
    let a = plan(&problem, &PlannerSettings::default());
    let b = plan(&problem, &PlannerSettings::default());
    let paths = |r: &gcs_planner::trajopt::PlanResult| {
        r.candidates.iter().map(|c| c.path.clone()).collect::<Vec<_>>()
    };
    assert_eq!(paths(&a), paths(&b));
    assert_eq!(a.path, b.path);
    let (ca, cb) = (a.cost.expect("cost"), b.cost.expect("cost"));
    assert!((ca - cb).abs() <= 1e-9 * ca, "{ca} vs {cb}");
}

#[test]
fn rounding_finds_a_path_below_drakes_on_7d_boxes() {
    // Drake's rounding returns 7.196 here; a 7.139 path exists (regions 0-1-6-7-13-19).
    let path = benchmark("7d_boxes.json");
    let problem = read_problem_file(&path).expect("benchmark parses");
    let r = plan(&problem, &PlannerSettings::default());
    let cost = r.cost.expect("cost");
    assert!(cost < 7.196, "cost {cost}");
    assert!(cost >= 7.139 - 1e-3, "cost {cost} is below the best path found by exhaustive search");
}

#[test]
fn series_decomposition_gives_the_whole_problems_answer() {
    // The iiwa tour splits at its five milestone connections; the relaxation of the whole
    // graph and the sum of the stage relaxations must agree.
    let path = benchmark("iiwa_tour_gcs.json");
    let problem = read_problem_file(&path).expect("benchmark parses");
    let stages = gcs_planner::trajopt::decompose::series_stages(&problem).expect("the tour splits");
    assert_eq!(stages.len(), 5);
    let tr = gcs_planner::trajopt::transcribe::transcribe(&problem).expect("transcription");
    let active = tr.graph.edges_on_source_target_walks(tr.source, tr.target);
    let whole =
        gcs_planner::gcs::solve_relaxation(&tr.graph, tr.source, tr.target, &active, &Default::default());
    let split = plan(&problem, &PlannerSettings::default()).relaxation_cost.expect("relaxation");
    assert!((whole.cost - split).abs() <= 1e-4 * split, "whole {} vs stages {split}", whole.cost);
}

#[test]
fn local_search_improves_the_rounded_path_on_7d_boxes() {
    // Off by default; with three rounds the best rounded path (7.161) is improved by
    // inserting and swapping regions, below the 7.139 of the exhaustive short-path search.
    let path = benchmark("7d_boxes.json");
    let mut problem = read_problem_file(&path).expect("benchmark parses");
    problem.solver.local_search = 3;
    let r = plan(&problem, &PlannerSettings::default());
    let cost = r.cost.expect("cost");
    assert!(cost <= 7.139 + 1e-3, "cost {cost}");
    assert!(cost >= r.relaxation_cost.expect("bound") - 1e-5);
    assert!(r.check.as_ref().expect("check").passed);
    let local_search = |c: &Candidate| match c.status {
        CandidateStatus::Solved(PathSource::LocalSearch { skipped, .. }) => Some(skipped),
        _ => None,
    };
    let skipped = r.candidates.iter().find_map(local_search).expect("a local search candidate");
    // Neighbours whose chord bound is above the best cost are skipped: the same result as
    // solving them all, with fewer solves.
    let all = plan(&problem, &PlannerSettings { prune: false, ..PlannerSettings::default() });
    assert_eq!((&r.path, r.cost), (&all.path, all.cost));
    assert!(skipped > 0, "no neighbour skipped by its chord bound");
    assert_eq!(all.candidates.iter().find_map(local_search), Some(0), "without pruning none is skipped");
}

#[test]
fn the_guessed_path_changes_nothing_but_the_work() {
    // Beside the relaxation a guessed path's restriction is solved; when the rounding draws
    // that path it is reused. Candidates, costs and the trajectory must be those without it.
    for name in ["2d_gcs", "uav_gcs", "7d_boxes"] {
        let path = benchmark(&format!("{name}.json"));
        let problem = read_problem_file(&path).expect("benchmark parses");
        let on = plan(&problem, &PlannerSettings::default());
        let off = plan(&problem, &PlannerSettings { speculate: false, ..PlannerSettings::default() });
        if rayon::current_num_threads() > 1 {
            assert!(on.stats.guess_reused, "{name}: the guess is one of the rounded paths");
            let drawn = on.candidates.len();
            assert!((1..=drawn).contains(&on.stats.restrictions_reused), "{name}: {:?}", on.stats);
        }
        assert!(!off.stats.guess_reused);
        assert_eq!(off.stats.restrictions_reused, 0);
        assert_eq!(on.status, PlanStatus::Solved, "{name}: {:?}", on.error);
        assert_eq!(on.path, off.path, "{name}");
        assert_eq!(on.cost, off.cost, "{name}");
        let cands = |r: &gcs_planner::trajopt::PlanResult| {
            r.candidates.iter().map(|c| (c.path.clone(), c.cost)).collect::<Vec<_>>()
        };
        assert_eq!(cands(&on), cands(&off), "{name}");
        let (a, b) = (on.trajectory.expect("trajectory"), off.trajectory.expect("trajectory"));
        for (x, y) in a.segments.iter().zip(&b.segments) {
            assert_eq!(x.curve.control_points, y.curve.control_points, "{name}");
            assert_eq!(x.duration, y.duration, "{name}");
        }
    }
}

#[test]
fn pruning_by_chord_bounds_changes_nothing_but_the_work() {
    // Rounded paths whose chord bound is above the guessed path's cost are not solved (and
    // the guessed path joins the candidates; on these problems the rounding draws it). The
    // winner and its trajectory must be those of solving every path, and every pruned path's
    // own restriction (solved without pruning) must cost more than the winner and at least
    // its bound.
    for name in ["2d_gcs", "uav_gcs", "7d_boxes"] {
        let path = benchmark(&format!("{name}.json"));
        let problem = read_problem_file(&path).expect("benchmark parses");
        let on = plan(&problem, &PlannerSettings::default());
        let off = plan(&problem, &PlannerSettings { prune: false, ..PlannerSettings::default() });
        assert_eq!(on.status, PlanStatus::Solved, "{name}: {:?}", on.error);
        assert_eq!((&on.path, on.cost), (&off.path, off.cost), "{name}");
        let (a, b) = (on.trajectory.expect("trajectory"), off.trajectory.expect("trajectory"));
        assert_eq!(a.segments.len(), b.segments.len(), "{name}");
        for (x, y) in a.segments.iter().zip(&b.segments) {
            assert_eq!(x.curve.control_points, y.curve.control_points, "{name}");
        }
        assert_eq!(off.stats.paths_pruned, 0);
        assert!(on.stats.paths_pruned >= 1, "{name}: nothing pruned");
        let winner = on.cost.expect("cost");
        let pruned: Vec<(&Candidate, f64)> = (on.candidates.iter())
            .filter_map(|c| match c.status {
                CandidateStatus::Pruned { chord_bound, .. } => Some((c, chord_bound)),
                _ => None,
            })
            .collect();
        assert_eq!(pruned.len(), on.stats.paths_pruned, "{name}");
        for (c, bound) in pruned {
            let solved = off.candidates.iter().find(|d| d.path == c.path).expect("drawn without pruning too");
            let cost = solved.cost.expect("solved without pruning");
            assert!(cost > winner, "{name}: pruned path of cost {cost} vs winner {winner}");
            assert!(cost >= bound - 1e-4 * cost, "{name}: cost {cost} below its chord bound {bound}");
        }
    }
}
