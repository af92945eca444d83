use gcs_planner::gcs::*;
use gcs_planner::io::read_problem_file;
use gcs_planner::trajopt::transcribe::transcribe;
use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = read_problem_file(Path::new(&args[1])).unwrap();
    if let Some(st) = gcs_planner::trajopt::decompose::series_stages(&p) {
        p = st[0].problem.clone();
    }
    let tr = transcribe(&p).unwrap();
    let g = &tr.graph;
    let active = g.edges_on_source_target_walks(tr.source, tr.target);
    let mut s = RelaxationSettings::default();
    s.conic.verbose = args.len() > 2;
    for _ in 0..3 {
        let r = solve_relaxation(g, tr.source, tr.target, &active, &s);
        println!(
            "{:.5} it {} {:.1} ms size {:?}",
            r.cost,
            r.solution.iterations,
            r.solution.solve_time_s * 1e3,
            r.size
        );
    }
}
