//! The convex GCS pipeline: transcription, preprocessing, relaxation, rounding, restriction
//! of every rounded path in parallel, the cheapest feasible trajectory, the independent check.

use super::check::check_trajectory;
use super::decompose::{series_stages, Stage};
use super::prefetch::Prefetch;
use super::problem::{Problem, RelaxationKind};
use super::refine::RefineSettings;
use super::result::{GraphStats, PlanResult, PlanStatus, RegionRef, Timing};
use super::settings::{PlannerSettings, Refinement};
use super::speculate::Speculation;
use super::stages::{self, Context};
use super::trajectory::{Segment, Trajectory};
use super::transcribe::{
    transcribe_with, IntersectionCache, Transcription, TranscriptionSettings, VertexKind,
};
use crate::bezier::BezierCurve;
use crate::conic::ConicSettings;
use crate::gcs::{Formulation, RelaxationSettings, Restriction, RoundingSettings};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The planner's fixed choices, one per stage. They are not settings: [`PlannerSettings`]
/// sets the few values a user tunes, and `plan` builds these from them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tuning {
    /// The transcription into a graph.
    pub transcription: TranscriptionSettings,
    /// The relaxation.
    pub relaxation: RelaxationSettings,
    /// The restrictions of rounded paths and of the paths that warm-start the nonlinear
    /// refinement: without iterative refinement (the restrictions are re-solved or refined
    /// anyway, and a solve that fails without it is repeated with it).
    pub restriction: ConicSettings,
    /// Rounding; `max_rounded_paths`, `max_rounding_trials` and `seed` are taken from the problem.
    pub rounding: RoundingSettings,
    /// The nonlinear refinement of rounded paths (when the problem asks for it).
    pub nonlinear: RefineSettings,
    /// See [`PlannerSettings::speculate`].
    pub speculate: bool,
    /// See [`PlannerSettings::prune`].
    pub prune: bool,
    /// Tolerances of the relaxation of nonlinear problems: its flows only rank the
    /// candidates, and with the surrogates its value bounds no refined cost, so 1e-3 suffices.
    pub nonlinear_relaxation_tol: f64,
    /// [`RelaxationSettings::copy_rows_max`] for nonlinear problems with the fast relaxation:
    /// 0, no set rows on the edge copies (the flows rank the same candidates without them).
    pub nonlinear_copy_rows_max: usize,
}

impl Tuning {
    /// The choices for `settings` and a relaxation of kind `kind`.
    fn new(settings: &PlannerSettings, kind: RelaxationKind) -> Self {
        let mut nonlinear = RefineSettings {
            violation_tol: settings.violation_tol,
            continuity_tol: settings.continuity_tol,
            ..RefineSettings::default()
        };
        if settings.refinement == Refinement::Fast {
            nonlinear.tighten = None;
            nonlinear.scp.improvement_tol = 1e-2;
            nonlinear.scp.violation_tol = 1e-3;
            nonlinear.dense_trust_init = Some(0.05);
        }
        let mut t = Self {
            transcription: TranscriptionSettings::default(),
            relaxation: RelaxationSettings::default(),
            restriction: ConicSettings { refinement_max_iter: 0, ..ConicSettings::default() },
            rounding: RoundingSettings::default(),
            nonlinear,
            speculate: settings.speculate,
            prune: settings.prune,
            nonlinear_relaxation_tol: 1e-3,
            nonlinear_copy_rows_max: 0,
        };
        if kind == RelaxationKind::Tight {
            t.relaxation.formulation = Formulation::EdgeCopies;
            t.relaxation.copy_rows_max = usize::MAX;
            t.nonlinear_copy_rows_max = usize::MAX;
            t.transcription.interior_rows_min_faces = usize::MAX;
        }
        t
    }
}

/// The trajectory of a solved restriction.
pub fn trajectory_of(t: &Transcription, r: &Restriction) -> Trajectory {
    let mut segments = Vec::new();
    let mut time = 0.0;
    for (k, &v) in r.vertices.iter().enumerate() {
        let l = &t.layouts[v];
        let VertexKind::Region { subgraph, region } = t.kinds[v] else {
            continue;
        };
        if !l.has_h() {
            continue;
        }
        let x = &r.values[k];
        let cps = DMatrix::from_fn(l.n, l.order + 1, |j, c| x[l.r(c, j)]);
        let h = x[l.h()];
        segments.push(Segment { subgraph, region, t_start: time, duration: h, curve: BezierCurve::new(cps) });
        time += h;
    }
    Trajectory { segments }
}

/// Solves `problem` with convex GCS (relaxation, rounding, convex restriction). Problems
/// that split in series at pinned points (see [`series_stages`]) are solved stage by stage.
pub fn plan(problem: &Problem, settings: &PlannerSettings) -> PlanResult {
    if let Err(e) = settings.validate() {
        return PlanResult::failure(PlanStatus::Error, e.to_string());
    }
    match settings.threads {
        None => plan_validated(problem, settings),
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(|| plan_validated(problem, settings)),
            Err(e) => PlanResult::failure(PlanStatus::Error, format!("planner settings: threads = {n}: {e}")),
        },
    }
}

/// [`plan`] with valid settings, on the current thread pool.
fn plan_validated(problem: &Problem, settings: &PlannerSettings) -> PlanResult {
    let limit = problem.solver.time_limit_s.into_iter().chain(settings.time_limit_s).reduce(f64::min);
    plan_tuned(problem, &Tuning::new(settings, problem.solver.relaxation), limit)
}

/// [`plan`] with the choices `settings` and a time limit of `limit_s` seconds.
fn plan_tuned(problem: &Problem, settings: &Tuning, limit_s: Option<f64>) -> PlanResult {
    let t_all = Instant::now();
    let end = deadline(limit_s, t_all);
    let cache = IntersectionCache::default();
    let mut out = match series_stages(problem) {
        None => plan_whole(problem, settings, end, &cache),
        Some(stages) => {
            let results: Vec<PlanResult> =
                stages.par_iter().map(|s| plan_whole(&s.problem, settings, end, &cache)).collect();
            combine(&stages, results)
        }
    };
    // The checker runs once, on the whole trajectory against the original problem.
    if let Some(traj) = &out.trajectory {
        let t = Instant::now();
        out.check = Some(check_trajectory(problem, traj));
        out.timing.check = t.elapsed().as_secs_f64();
    }
    out.timing.total = t_all.elapsed().as_secs_f64();
    out
}

/// Joins the stage results into one result for the original problem.
fn combine(stages: &[Stage], results: Vec<PlanResult>) -> PlanResult {
    let map = |s: &Stage, path: &[RegionRef]| -> Vec<RegionRef> {
        path.iter().filter_map(|&(g, r)| s.origin[g].map(|o| (o, r))).collect()
    };
    let mut out = PlanResult::failure(PlanStatus::Solved, "");
    out.error = None;
    let (mut cost, mut lower, mut time) = (0.0, 0.0, 0.0);
    let mut segments = Vec::new();
    for (k, (s, r)) in stages.iter().zip(&results).enumerate() {
        out.timing.transcription += r.timing.transcription;
        out.timing.relaxation += r.timing.relaxation;
        out.timing.rounding += r.timing.rounding;
        out.timing.nonlinear += r.timing.nonlinear;
        out.stats.scp_iterations += r.stats.scp_iterations;
        out.stats.vertices += r.stats.vertices;
        out.stats.edges += r.stats.edges;
        out.stats.active_edges += r.stats.active_edges;
        out.stats.conic_vars += r.stats.conic_vars;
        out.stats.conic_rows += r.stats.conic_rows;
        out.stats.conic_socs += r.stats.conic_socs;
        out.stats.relaxation_iterations += r.stats.relaxation_iterations;
        out.stats.relaxation_solver_s += r.stats.relaxation_solver_s;
        out.stats.relaxation_build_s += r.stats.relaxation_build_s;
        out.stats.restriction_solver_s += r.stats.restriction_solver_s;
        out.stats.rounding_draw_s += r.stats.rounding_draw_s;
        out.stats.guess_reused |= r.stats.guess_reused;
        out.stats.restrictions_reused += r.stats.restrictions_reused;
        out.stats.paths_pruned += r.stats.paths_pruned;
        for c in &r.candidates {
            let mut c = c.clone();
            c.path = map(s, &c.path);
            c.stage = Some((k + 1, stages.len()));
            out.candidates.push(c);
        }
        if r.status != PlanStatus::Solved && out.status == PlanStatus::Solved {
            out.status = r.status;
            out.error =
                Some(format!("stage {} of {}: {}", k + 1, stages.len(), r.error.as_deref().unwrap_or("")));
        }
        cost += r.cost.unwrap_or(f64::NAN);
        lower += r.relaxation_cost.unwrap_or(f64::NAN);
        out.path.extend(map(s, &r.path));
        if let Some(t) = &r.trajectory {
            for seg in &t.segments {
                let mut seg = seg.clone();
                seg.subgraph = s.origin[seg.subgraph].unwrap_or(usize::MAX);
                seg.t_start += time;
                segments.push(seg);
            }
            time += t.duration();
        }
    }
    out.relaxation_cost = lower.is_finite().then_some(lower);
    if out.status == PlanStatus::Solved {
        out.cost = Some(cost);
        out.trajectory = Some(Trajectory { segments });
    } else {
        out.path.clear();
    }
    out
}

/// Names a source (target) subgraph none of whose regions has an edge out (in), e.g. a
/// start configuration outside every region it could enter.
fn isolated_terminal(problem: &Problem, tr: &Transcription) -> Option<String> {
    let g = &tr.graph;
    let mut out_deg = vec![0usize; g.vertices.len()];
    let mut in_deg = vec![0usize; g.vertices.len()];
    for e in &g.edges {
        if tr.kinds[e.u] != VertexKind::Dummy && tr.kinds[e.v] != VertexKind::Dummy {
            out_deg[e.u] += 1;
            in_deg[e.v] += 1;
        }
    }
    let regions_of = |gi: usize| {
        tr.kinds
            .iter()
            .enumerate()
            .filter(move |(_, k)| matches!(k, VertexKind::Region { subgraph, .. } if *subgraph == gi))
    };
    for (gi, deg, what, dir) in
        [(problem.source, &out_deg, "source", "leave"), (problem.target, &in_deg, "target", "reach")]
    {
        if regions_of(gi).all(|(v, _)| deg[v] == 0) {
            let sg = &problem.subgraphs[gi];
            return Some(format!(
                "{what} subgraph '{}': no edge can {dir} any of its {} region(s) (a start or goal outside every region it connects to?)",
                sg.name,
                sg.regions.len()
            ));
        }
    }
    None
}

/// When a time limit of `limit_s` seconds from `start` runs out.
fn deadline(limit_s: Option<f64>, start: Instant) -> Option<Instant> {
    limit_s.map(|s| start + std::time::Duration::from_secs_f64(s.clamp(0.0, 1e9)))
}

/// Seconds left before `deadline` (infinite without one, at least 1 µs otherwise).
pub(super) fn remaining(deadline: Option<Instant>) -> f64 {
    deadline
        .map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64().max(1e-6))
        .unwrap_or(f64::INFINITY)
}

/// Solves one problem as a single graph: transcription, then the [`stages`](super::stages).
fn plan_whole(
    problem: &Problem,
    settings: &Tuning,
    end: Option<Instant>,
    cache: &IntersectionCache,
) -> PlanResult {
    let started = Instant::now();
    let tr = match transcribe_with(problem, &settings.transcription, cache) {
        Ok(t) => t,
        Err(e) => return PlanResult::failure(PlanStatus::Error, format!("transcription: {e}")),
    };
    let timing = Timing { transcription: started.elapsed().as_secs_f64(), ..Timing::default() };
    let g = &tr.graph;
    let active = g.edges_on_source_target_walks(tr.source, tr.target);
    let stats = GraphStats {
        vertices: g.vertices.len(),
        edges: g.edges.len(),
        active_edges: active.iter().filter(|a| **a).count(),
        ..GraphStats::default()
    };
    let mut ctx = Context { problem, settings, end, tr: &tr, cache, active: &active, timing, stats, started };
    if stats.active_edges == 0 {
        let why = isolated_terminal(problem, &tr)
            .unwrap_or_else(|| "no path from source to target in the region graph".into());
        return ctx.finish(PlanResult::failure(PlanStatus::Infeasible, format!("infeasible: {why}")));
    }
    let cancel = AtomicBool::new(false);
    // With a spare core, the restriction of a guessed path (and for nonlinear problems its
    // refinement) is solved beside the relaxation. For convex problems planned alone (not as
    // one of the stages that share the cores), the restrictions of the few shortest paths
    // through the regions' centers are solved there.
    let speculate = settings.speculate && rayon::current_num_threads() > 1;
    let prefetch = speculate && !problem.solver.nonlinear && rayon::current_thread_index().is_none();
    std::thread::scope(|scope| {
        let rs = restriction_settings(settings, end);
        let spec = (speculate && !prefetch).then(|| {
            let refine = problem.solver.nonlinear.then(|| nonlinear_settings(settings, end));
            Speculation::start(scope, problem, &tr, &active, rs.clone(), refine, &cancel)
        });
        let k = problem.solver.max_rounded_paths;
        let chord = settings.prune.then_some(cache);
        let prefetch = prefetch.then(|| Prefetch::start(scope, (problem, &tr, &active), rs, k, chord));
        let out = plan_stages(&mut ctx, spec, prefetch.as_ref());
        // A speculative refinement still running is not wanted any more.
        cancel.store(true, Ordering::Relaxed);
        out
    })
}

/// relax → round → restrict → refine (nonlinear problems) → select, on one graph.
fn plan_stages(ctx: &mut Context, spec: Option<Speculation>, prefetch: Option<&Prefetch>) -> PlanResult {
    let relaxed = match stages::relax(ctx, spec.as_ref()) {
        Ok(r) => r,
        Err(failure) => return *failure,
    };
    let paths = stages::round(ctx, &relaxed);
    let mut restricted = stages::restrict(ctx, paths, relaxed.guessed.as_ref(), prefetch);
    let finished =
        !ctx.problem.solver.nonlinear || stages::refine(ctx, &mut restricted, relaxed.guess.as_ref(), spec);
    stages::select(ctx, restricted, relaxed.relaxation.cost, finished)
}

/// The restrictions' solver settings, with the time left.
pub(super) fn restriction_settings(settings: &Tuning, end: Option<Instant>) -> ConicSettings {
    let mut rs = settings.restriction.clone();
    rs.time_limit_s = rs.time_limit_s.min(remaining(end));
    rs
}

/// The nonlinear refinement's settings, with the time left.
pub(super) fn nonlinear_settings(settings: &Tuning, end: Option<Instant>) -> RefineSettings {
    let mut s = settings.nonlinear.clone();
    s.time_limit_s = s.time_limit_s.min(remaining(end));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ConvexSet, HPolytope};
    use crate::io::read_problem_file;
    use crate::trajopt::{Bounds, Connection, CostWeights, EdgeRule, SolverOptions, Subgraph};
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn the_tail_proximal_term_shortens_the_refinement_at_the_same_cost() {
        // Once the winner's objective settles, the ℓ1 models alone shrink the continuity
        // violation slowly; the proximal term gets there in fewer convex solves.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/problems/2d_ngcs.json");
        let problem = read_problem_file(&path).expect("the bundled example parses");
        let on = Tuning::new(&PlannerSettings::default(), problem.solver.relaxation);
        let mut off = on.clone();
        off.nonlinear.scp.tail_proximal = 0.0;
        if let Some(t) = off.nonlinear.tighten.as_mut() {
            t.tail_proximal = 0.0;
        }
        let (on, off) = (plan_tuned(&problem, &on, None), plan_tuned(&problem, &off, None));
        assert_eq!(on.status, PlanStatus::Solved, "{:?}", on.error);
        assert_eq!(off.status, PlanStatus::Solved, "{:?}", off.error);
        let (a, b) = (on.cost.expect("cost"), off.cost.expect("cost"));
        assert!((a - b).abs() <= 1e-6 * b, "{a} vs {b}");
        assert!(
            on.stats.scp_iterations < off.stats.scp_iterations,
            "{} vs {}",
            on.stats.scp_iterations,
            off.stats.scp_iterations
        );
    }

    /// A regular polygon with `faces` sides and circumradius `r` around `c`.
    fn polygon(c: [f64; 2], r: f64, faces: usize) -> ConvexSet {
        let apothem = r * (std::f64::consts::PI / faces as f64).cos();
        let mut a = DMatrix::zeros(faces, 2);
        let mut b = DVector::zeros(faces);
        for i in 0..faces {
            let t = 2.0 * std::f64::consts::PI * i as f64 / faces as f64;
            a[(i, 0)] = t.cos();
            a[(i, 1)] = t.sin();
            b[i] = apothem + t.cos() * c[0] + t.sin() * c[1];
        }
        ConvexSet::HPolytope(HPolytope::new(a, b).expect("valid polygon"))
    }

    fn subgraph(name: &str, order: usize, regions: Vec<ConvexSet>) -> Subgraph {
        Subgraph {
            name: name.into(),
            order,
            h_min: 1e-4,
            h_max: 20.0,
            regions,
            edges: EdgeRule::Intersecting,
            costs: CostWeights { time: 1.0, path_length: 1.0, ..CostWeights::default() },
            velocity_bounds: Some(Bounds::symmetric(DVector::from_vec(vec![1.0, 1.0]))),
            derivative_bounds: Vec::new(),
            continuity_order: 0,
        }
    }

    #[test]
    fn interior_rows_left_to_the_restriction_give_the_same_plan() {
        // Two overlapping 40-gons; the start and goal sit near the far rims, so the interior
        // control points press against the boundary.
        let regions = vec![polygon([0.0, 0.0], 1.0, 40), polygon([1.5, 0.3], 1.0, 40)];
        let point = |x: f64, y: f64| ConvexSet::Point(DVector::from_vec(vec![x, y]));
        let conn = |from, to| Connection {
            from,
            to,
            zero_derivatives: 1,
            subspace: None,
            velocity_bounds: None,
            continuity_order: 0,
        };
        let p = Problem {
            dimension: 2,
            subgraphs: vec![
                subgraph("start", 0, vec![point(-0.9, 0.1)]),
                subgraph("free", 5, regions),
                subgraph("goal", 0, vec![point(2.4, 0.5)]),
            ],
            connections: vec![conn(0, 1), conn(1, 2)],
            source: 0,
            target: 2,
            obstacles: Vec::new(),
            min_distance: 0.0,
            sample_step: None,
            solver: SolverOptions::default(),
            robot: None,
        };
        let run = |min_faces| {
            let mut s = Tuning::new(&PlannerSettings::default(), RelaxationKind::Fast);
            s.transcription.interior_rows_min_faces = min_faces;
            let r = plan_tuned(&p, &s, None);
            assert_eq!(r.status, PlanStatus::Solved, "{:?}", r.error);
            assert!(r.check.as_ref().expect("check").passed, "{:?}", r.check);
            (r.cost.expect("cost"), r.relaxation_cost.expect("bound"))
        };
        let (full_cost, full_bound) = run(usize::MAX);
        let (lazy_cost, lazy_bound) = run(16);
        assert!((full_cost - lazy_cost).abs() <= 1e-5 * full_cost, "{full_cost} vs {lazy_cost}");
        assert!(lazy_bound <= full_bound + 1e-5, "the looser relaxation's bound {lazy_bound} > {full_bound}");
        assert!(lazy_bound <= lazy_cost * (1.0 + 1e-5));
    }
}
