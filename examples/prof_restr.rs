use gcs_planner::gcs::*;
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::transcribe::transcribe;
use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let p = read_problem_file(Path::new(&args[1])).unwrap();
    let tr = transcribe(&p).unwrap();
    let g = &tr.graph;
    let active = g.edges_on_source_target_walks(tr.source, tr.target);
    let r = solve_relaxation(g, tr.source, tr.target, &active, &RelaxationSettings::default());
    let paths = round_paths(g, &r.flows, tr.source, tr.target, &RoundingSettings::default());
    let (pr, _) = build_restriction(g, &paths[0]);
    println!("vars {} rows {} socs {} fill {:?}", pr.num_vars(), pr.num_rows(), pr.num_socs(), pr.kkt_fill());
    let t = std::time::Instant::now();
    let mut it = 0;
    let mut st = 0.0;
    for _ in 0..40 {
        for p in &paths {
            let res = solve_restriction(g, p, &gcs_planner::conic::ConicSettings::default());
            it += res.solution.iterations;
            st += res.solution.solve_time_s;
        }
    }
    println!(
        "{:.3} ms per restriction, {:.3} ms clarabel, {} iters avg",
        t.elapsed().as_secs_f64() * 1e3 / (40.0 * paths.len() as f64),
        st * 1e3 / (40.0 * paths.len() as f64),
        it as f64 / (40.0 * paths.len() as f64)
    );
}
