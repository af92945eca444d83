//! `gcs-planner bench`: solves problem files and prints a markdown table.

use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::{plan, PlanResult, PlannerSettings};
use std::path::{Path, PathBuf};

fn collect(paths: &[PathBuf]) -> Vec<PathBuf> {
    let default = [PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/benchmarks"))];
    let roots = if paths.is_empty() { &default[..] } else { paths };
    let mut files = Vec::new();
    for r in roots {
        if r.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(r)
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("json" | "yaml" | "yml")))
                .collect();
            found.sort();
            files.extend(found);
        } else {
            files.push(r.clone());
        }
    }
    files
}

/// Peak resident memory of this process so far, MiB (Linux; 0 elsewhere).
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        })
        .map(|kib| kib / 1024.0)
        .unwrap_or(0.0)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

fn fmt(x: Option<f64>, digits: usize) -> String {
    x.map(|v| format!("{v:.digits$}")).unwrap_or_else(|| "-".into())
}

fn name_of(p: &Path) -> String {
    p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Runs `bench`; returns the exit code (non-zero if any problem failed to solve or check).
/// With `json`, also writes every problem's status, cost and the `timing_s.total` of every
/// repetition there (the first repetition runs in a cold process, the later ones warm).
pub fn run(paths: &[PathBuf], reps: usize, all: bool, json: Option<&Path>) -> u8 {
    let files = collect(paths);
    if files.is_empty() {
        eprintln!("bench: no problem files found");
        return 2;
    }
    println!("| problem | regions | edges (active) | status | cost | relaxation | duration [s] | relaxation [s] | rounding [s] | total [s] | Clarabel relax [s] / iters | paths | check | peak RSS [MiB] |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut code = 0;
    let mut records = Vec::new();
    for f in files {
        let problem = match read_problem_file(&f) {
            Ok(p) => p,
            Err(e) => {
                println!("| {} | error: {e} |", name_of(&f));
                code = 1;
                continue;
            }
        };
        if problem.solver.nonlinear && !all {
            continue;
        }
        let settings = PlannerSettings::default();
        let mut runs: Vec<PlanResult> = (0..reps.max(1)).map(|_| plan(&problem, &settings)).collect();
        records.push(serde_json::json!({
            "problem": name_of(&f),
            "status": runs.last().map(|r| r.status.as_str()),
            "cost": runs.last().and_then(|r| r.cost),
            "totals_s": runs.iter().map(|r| r.timing.total).collect::<Vec<_>>(),
        }));
        let total = median(runs.iter().map(|r| r.timing.total).collect());
        let relax = median(runs.iter().map(|r| r.timing.relaxation).collect());
        let round = median(runs.iter().map(|r| r.timing.rounding).collect());
        let Some(r) = runs.pop() else { continue };
        let regions: usize = problem.subgraphs.iter().map(|s| s.regions.len()).sum();
        let check = match &r.check {
            Some(c) if c.passed => "pass".to_string(),
            Some(c) => format!("FAIL ({})", c.violations.len()),
            None => "-".into(),
        };
        if r.check.as_ref().map(|c| !c.passed).unwrap_or(true) {
            code = 1;
        }
        println!(
            "| {} | {} | {} ({}) | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} / {} | {} | {} | {:.0} |",
            name_of(&f),
            regions,
            r.stats.edges,
            r.stats.active_edges,
            r.status.as_str(),
            fmt(r.cost, 4),
            fmt(r.relaxation_cost, 4),
            fmt(r.trajectory.as_ref().map(|t| t.duration()), 3),
            relax,
            round,
            total,
            r.stats.relaxation_solver_s,
            r.stats.relaxation_iterations,
            r.candidates.len(),
            check,
            peak_rss_mib()
        );
    }
    if let Some(out) = json {
        let text = serde_json::Value::Array(records).to_string();
        if let Err(e) = std::fs::write(out, text) {
            eprintln!("bench: cannot write {}: {e}", out.display());
            code = 2;
        }
    }
    code
}
