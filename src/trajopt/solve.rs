//! The convex GCS pipeline: transcription, preprocessing, relaxation, rounding, restriction
//! of every rounded path in parallel, the cheapest feasible trajectory, the independent check.

use super::check::check_trajectory;
use super::decompose::{series_stages, Stage};
use super::prefetch::Prefetch;
use super::problem::{Problem, RelaxationKind};
use super::refine::RefineSettings;
use super::result::{GraphStats, PlanResult, PlanStatus, RegionRef, Timing};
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

/// Settings of the convex pipeline.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// The transcription into a graph.
    pub transcription: TranscriptionSettings,
    /// The relaxation.
    pub relaxation: RelaxationSettings,
    /// The restrictions of rounded paths, and of the paths that warm-start the nonlinear
    /// refinement (default: [`ConicSettings::default`] without iterative refinement, 30 %
    /// faster on the convex benchmarks with the same costs; tolerances 1e-6 would save another
    /// 10 %, but leave the optimum's flat directions unsettled: a straight `2d_gcs` segment
    /// then bows by 1.1e-4 m instead of 5e-5). For nonlinear problems the restrictions took
    /// half as long without refinement (`2d_ngcs`: 19-28 → 10-15 ms for four), CPU −7 % on
    /// `2d_ngcs`, `2d_multi` and `uav_ngcs`, and every NGCS benchmark's cost the same or
    /// lower (the refinement's SCP with inexact early models; interleaved medians).
    pub restriction: ConicSettings,
    /// Rounding; `max_rounded_paths`, `max_rounding_trials` and `seed` are taken from the problem.
    pub rounding: RoundingSettings,
    /// The nonlinear refinement of rounded paths (when the problem asks for it).
    pub nonlinear: RefineSettings,
    /// Solve the restriction of a path guessed from the regions' centers beside the
    /// relaxation, when there is more than one thread, and for nonlinear problems refine it
    /// there too; reused if the rounding draws that path (default true; results are the same
    /// either way).
    pub speculate: bool,
    /// Convex plans: skip the rounded paths whose chord bound (a lower bound on their
    /// restriction cost, `trajopt/chord.rs`) is above the guessed path's restriction cost,
    /// which then joins the candidates; they cannot win (default true; the result is never
    /// worse, the pruned candidates are listed as such).
    pub prune: bool,
    /// Tolerances of the relaxation of nonlinear problems (default 1e-3). Its flows only
    /// rank the candidates, and with the surrogates its value bounds no refined cost; every
    /// NGCS benchmark rounds to the same paths as at 1e-5, `uav_ngcs` 15 % faster.
    pub nonlinear_relaxation_tol: f64,
    /// [`RelaxationSettings::copy_rows_max`] for nonlinear problems with the fast relaxation
    /// (default 0: no set rows on the edge copies). Every NGCS benchmark rounds to the same
    /// paths and costs as with 32; the relaxation takes 8 instead of 18 interior-point
    /// iterations on `2d_ngcs`, `uav_ngcs` 38 % and `uav_minsnap` 19 % less time.
    pub nonlinear_copy_rows_max: usize,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            transcription: TranscriptionSettings::default(),
            relaxation: RelaxationSettings::default(),
            restriction: ConicSettings { refinement_max_iter: 0, ..ConicSettings::default() },
            rounding: RoundingSettings::default(),
            nonlinear: RefineSettings::default(),
            speculate: true,
            prune: true,
            nonlinear_relaxation_tol: 1e-3,
            nonlinear_copy_rows_max: 0,
        }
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
    let t_all = Instant::now();
    let tight;
    let settings = match problem.solver.relaxation {
        RelaxationKind::Fast => settings,
        RelaxationKind::Tight => {
            let mut s = settings.clone();
            s.relaxation.formulation = Formulation::EdgeCopies;
            s.relaxation.copy_rows_max = usize::MAX;
            s.nonlinear_copy_rows_max = usize::MAX;
            s.transcription.interior_rows_min_faces = usize::MAX;
            tight = s;
            &tight
        }
    };
    let end = deadline(problem, t_all);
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

/// When the problem's `time_limit_s` runs out.
fn deadline(problem: &Problem, start: Instant) -> Option<Instant> {
    problem.solver.time_limit_s.map(|s| start + std::time::Duration::from_secs_f64(s.clamp(0.0, 1e9)))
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
    settings: &PlannerSettings,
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
pub(super) fn restriction_settings(settings: &PlannerSettings, end: Option<Instant>) -> ConicSettings {
    let mut rs = settings.restriction.clone();
    rs.time_limit_s = rs.time_limit_s.min(remaining(end));
    rs
}

/// The nonlinear refinement's settings, with the time left.
pub(super) fn nonlinear_settings(settings: &PlannerSettings, end: Option<Instant>) -> RefineSettings {
    let mut s = settings.nonlinear.clone();
    s.time_limit_s = s.time_limit_s.min(remaining(end));
    s
}
