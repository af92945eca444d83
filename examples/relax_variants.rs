//! Compares relaxation variants on problems: rounded cost, bound, median total time.
//! Usage: cargo run --release --example relax_variants -- PROBLEM.json...
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::{plan, PlannerSettings};
use std::path::Path;

fn main() {
    for arg in std::env::args().skip(1) {
        let p = match read_problem_file(Path::new(&arg)) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("{arg}: {e}");
                continue;
            }
        };
        for copy_rows_max in [usize::MAX, 32] {
            let mut s = PlannerSettings::default();
            s.relaxation.copy_rows_max = copy_rows_max;
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..5 {
                let r = plan(&p, &s);
                times.push(r.timing.total);
                last = Some(r);
            }
            times.sort_by(f64::total_cmp);
            let Some(r) = last else { continue };
            println!(
                "{arg}: copy rows ≤ {copy_rows_max}: cost {:.4} bound {:.4} total {:.4} s relaxation iters {} check {}",
                r.cost.unwrap_or(f64::NAN),
                r.relaxation_cost.unwrap_or(f64::NAN),
                times[2],
                r.stats.relaxation_iterations,
                r.check.map(|c| c.passed).unwrap_or(false)
            );
        }
    }
}
