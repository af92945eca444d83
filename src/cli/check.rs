//! `gcs-planner check`: re-runs the independent checker on a trajectory file.

use gcs_planner::io::{read_problem_file, read_trajectory_json};
use gcs_planner::trajopt::check::check_trajectory;
use std::path::Path;

/// Runs `check`; prints the verdict as JSON; exit 0 when it passes.
pub fn run(trajectory: &Path, problem: &Path) -> u8 {
    let p = match read_problem_file(problem) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}: {e}", problem.display());
            return 2;
        }
    };
    let value: serde_json::Value = match std::fs::read_to_string(trajectory)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
    {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{}: {e}", trajectory.display());
            return 2;
        }
    };
    let traj = match read_trajectory_json(&value, &p) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", trajectory.display());
            return 2;
        }
    };
    let report = check_trajectory(&p, &traj);
    println!("{}", gcs_planner::io::check_json(&report));
    if report.passed {
        0
    } else {
        eprintln!("check failed: {}", report.summary());
        1
    }
}
