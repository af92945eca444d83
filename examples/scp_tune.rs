//! Runs the nonlinear benchmarks with SCP settings from the command line, for tuning:
//! `cargo run --release --example scp_tune -- FILE... [--penalty X] [--trust X] [--grow X] [--iters N]`.

use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::{plan, PlannerSettings};

fn main() {
    let mut settings = PlannerSettings::default();
    let mut files = Vec::new();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let val = || args.get(i + 1).and_then(|v| v.parse::<f64>().ok()).expect("a number");
        match args[i].as_str() {
            "--viol" => settings.nonlinear.scp.violation_tol = val(),
            "--ratio" => settings.nonlinear.candidate_cost_ratio = val(),
            "--penalty" => settings.nonlinear.scp.penalty_init = val(),
            "--trust" => settings.nonlinear.scp.trust_init = val(),
            "--grow" => settings.nonlinear.scp.grow_ratio = val(),
            "--accept" => settings.nonlinear.scp.accept_ratio = val(),
            "--shrink" => settings.nonlinear.scp.trust_shrink = val(),
            "--iters" => settings.nonlinear.scp.max_iterations = val() as usize,
            "--improve" => settings.nonlinear.scp.improvement_tol = val(),
            "--tol" => {
                let t = val();
                settings.nonlinear.scp.conic.tol_gap_abs = t;
                settings.nonlinear.scp.conic.tol_gap_rel = t;
                settings.nonlinear.scp.conic.tol_feas = t;
            }
            f => {
                files.push(f.to_string());
                i += 1;
                continue;
            }
        }
        i += 2;
    }
    for f in files {
        let p = read_problem_file(std::path::Path::new(&f)).expect("problem");
        let r = plan(&p, &settings);
        let check = r.check.as_ref().map(|c| c.passed).unwrap_or(false);
        println!(
            "{f}: {:?} cost {:?} total {:.3} s nonlinear {:.3} s scp its {} check {check}",
            r.status, r.cost, r.timing.total, r.timing.nonlinear, r.stats.scp_iterations
        );
        for c in &r.candidates {
            println!("    {:?} {} ({:.3} s)", c.cost, c.status, c.time_s);
        }
    }
}
