//! The convex GCS pipeline: transcription, preprocessing, relaxation, rounding, restriction
//! of every rounded path in parallel, the cheapest feasible trajectory, the independent check.

use super::candidates::{refine_all, Lead};
use super::check::check_trajectory;
use super::decompose::{series_stages, Stage};
use super::prefetch::Prefetch;
use super::problem::{Problem, RelaxationKind};
use super::refine::RefineSettings;
use super::restrictions::{rounded_restrictions, Drawn, Inputs};
use super::result::{
    Candidate, CandidateStatus, GraphStats, PathSource, PlanResult, PlanStatus, RegionRef, Timing,
};
use super::speculate::{guess_path, Speculation};
use super::trajectory::{Segment, Trajectory};
use super::transcribe::{
    transcribe_with, IntersectionCache, Transcription, TranscriptionSettings, VertexKind,
};
use crate::bezier::BezierCurve;
use crate::conic::{ConicSettings, ConicStatus};
use crate::gcs::{
    improve_path, local_search::LowerBound, path_vertices, round_paths_with_costs, solve_relaxation,
    Formulation, RelaxationSettings, Restriction, RoundingSettings,
};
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

/// Regions of the non-point segments of a vertex path.
fn region_path(t: &Transcription, vertices: &[usize]) -> Vec<RegionRef> {
    vertices
        .iter()
        .filter(|&&v| t.layouts[v].has_h())
        .filter_map(|&v| match t.kinds[v] {
            VertexKind::Region { subgraph, region } => Some((subgraph, region)),
            VertexKind::Dummy => None,
        })
        .collect()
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
fn remaining(deadline: Option<Instant>) -> f64 {
    deadline
        .map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64().max(1e-6))
        .unwrap_or(f64::INFINITY)
}

/// Solves one problem as a single graph.
fn plan_whole(
    problem: &Problem,
    settings: &PlannerSettings,
    end: Option<Instant>,
    cache: &IntersectionCache,
) -> PlanResult {
    let t_all = Instant::now();
    let mut timing = Timing::default();
    let t0 = Instant::now();
    let tr = match transcribe_with(problem, &settings.transcription, cache) {
        Ok(t) => t,
        Err(e) => return PlanResult::failure(PlanStatus::Error, format!("transcription: {e}")),
    };
    timing.transcription = t0.elapsed().as_secs_f64();
    let g = &tr.graph;
    let active = g.edges_on_source_target_walks(tr.source, tr.target);
    let stats = GraphStats {
        vertices: g.vertices.len(),
        edges: g.edges.len(),
        active_edges: active.iter().filter(|a| **a).count(),
        ..GraphStats::default()
    };
    let finish = |mut r: PlanResult, timing: Timing, stats: GraphStats| {
        r.timing = timing;
        r.timing.total = t_all.elapsed().as_secs_f64();
        r.stats = stats;
        r
    };
    if stats.active_edges == 0 {
        let why = isolated_terminal(problem, &tr)
            .unwrap_or_else(|| "no path from source to target in the region graph".into());
        let r = PlanResult::failure(PlanStatus::Infeasible, format!("infeasible: {why}"));
        return finish(r, timing, stats);
    }

    let cancel = AtomicBool::new(false);
    // With a spare core, the restriction of a guessed path (and for nonlinear problems its
    // refinement) is solved beside the relaxation.
    // For convex problems planned alone (not as one of the stages that share the cores), the
    // restrictions of the few shortest paths through the regions' centers are solved there.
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
        let beside = (spec, prefetch);
        let out = plan_graph(problem, settings, end, (&tr, cache), &active, (timing, stats), beside, &finish);
        // A speculative refinement still running is not wanted any more.
        cancel.store(true, Ordering::Relaxed);
        out
    })
}

/// The restrictions' solver settings.
fn restriction_settings(settings: &PlannerSettings, end: Option<Instant>) -> ConicSettings {
    let mut rs = settings.restriction.clone();
    rs.time_limit_s = rs.time_limit_s.min(remaining(end));
    rs
}

/// The nonlinear refinement's settings, with the time left.
fn nonlinear_settings(settings: &PlannerSettings, end: Option<Instant>) -> RefineSettings {
    let mut s = settings.nonlinear.clone();
    s.time_limit_s = s.time_limit_s.min(remaining(end));
    s
}

/// Logs (at trace level) the relaxation's cost and the flows the rounding may take: those above
/// `tolerance`, by region name.
fn trace_flows(g: &crate::gcs::Graph, relax: &crate::gcs::Relaxation, tolerance: f64) {
    if !tracing::enabled!(tracing::Level::TRACE) {
        return;
    }
    let name = |v: usize| &g.vertices[v].name;
    let flows: Vec<String> = (g.edges.iter().zip(&relax.flows))
        .filter(|(_, &f)| f > tolerance)
        .map(|(e, f)| format!("{}->{} {f:.4}", name(e.u), name(e.v)))
        .collect();
    tracing::trace!(cost = relax.cost, tolerance, ?flows, "relaxation flows the rounding may take");
}

/// Relaxation, rounding, restrictions and refinement on a transcribed graph with edges
/// `active`; `spec` is the guessed path's speculation, if started.
#[allow(clippy::too_many_arguments)]
fn plan_graph(
    problem: &Problem,
    settings: &PlannerSettings,
    end: Option<Instant>,
    (tr, cache): (&Transcription, &IntersectionCache),
    active: &[bool],
    (mut timing, mut stats): (Timing, GraphStats),
    (spec, prefetch): (Option<Speculation>, Option<Prefetch>),
    finish: &dyn Fn(PlanResult, Timing, GraphStats) -> PlanResult,
) -> PlanResult {
    let g = &tr.graph;
    let t1 = Instant::now();
    let mut relax_settings = settings.relaxation.clone();
    if problem.solver.nonlinear {
        let t = settings.nonlinear_relaxation_tol;
        let c = &mut relax_settings.conic;
        (c.tol_gap_abs, c.tol_gap_rel, c.tol_feas) = (t, t, t);
        relax_settings.copy_rows_max = relax_settings.copy_rows_max.min(settings.nonlinear_copy_rows_max);
    }
    relax_settings.conic.time_limit_s = relax_settings.conic.time_limit_s.min(remaining(end));
    let relax = solve_relaxation(g, tr.source, tr.target, active, &relax_settings);
    trace_flows(g, &relax, settings.rounding.flow_tolerance);
    let guessed = spec.as_ref().and_then(|s| s.restriction());
    // The guessed path leads the nonlinear refinement whether speculated or not.
    let guess = match &guessed {
        Some(r) => Some(r.edges.clone()),
        None if spec.is_none() && problem.solver.nonlinear => guess_path(problem, tr, active),
        None => None,
    };
    timing.relaxation = t1.elapsed().as_secs_f64();
    (stats.conic_vars, stats.conic_rows, stats.conic_socs) = relax.size;
    stats.relaxation_iterations = relax.solution.iterations;
    stats.relaxation_solver_s = relax.solution.solve_time_s;
    stats.relaxation_build_s = relax.build_time_s;
    match relax.status {
        ConicStatus::Solved => {}
        ConicStatus::Infeasible => {
            let r = PlanResult::failure(PlanStatus::Infeasible, "infeasible: the convex relaxation has no solution (no trajectory satisfies the constraints on any path)");
            return finish(r, timing, stats);
        }
        ConicStatus::TimeLimit => {
            let r = PlanResult::failure(
                PlanStatus::TimeLimit,
                format!(
                    "time_limit: solver.time_limit_s reached during the relaxation ({:.3} s)",
                    timing.relaxation
                ),
            );
            return finish(r, timing, stats);
        }
        s => {
            let r = PlanResult::failure(
                PlanStatus::Error,
                format!("relaxation failed: {s} ({})", relax.solution.detail),
            );
            return finish(r, timing, stats);
        }
    }

    let t2 = Instant::now();
    let rounding = RoundingSettings {
        max_rounded_paths: problem.solver.max_rounded_paths,
        max_rounding_trials: problem.solver.max_rounding_trials,
        seed: problem.solver.seed,
        ..settings.rounding.clone()
    };
    let vertex_costs: Vec<f64> = g
        .vertices
        .iter()
        .enumerate()
        .map(|(v, vert)| {
            let f = relax.vertex_flows[v];
            if f <= rounding.flow_tolerance {
                return f64::INFINITY;
            }
            let x: Vec<f64> = relax.vertex_sums[v].iter().map(|s| s / f).collect();
            vert.costs.iter().map(|c| c.eval(&x)).sum::<f64>()
        })
        .collect();
    // Ask for more paths than needed, then drop those that only swap identical regions.
    let t_draw = Instant::now();
    let wanted = rounding.max_rounded_paths;
    let ask = RoundingSettings { max_rounded_paths: wanted.saturating_mul(4), ..rounding.clone() };
    let mut seen = std::collections::HashSet::new();
    let paths: Vec<Vec<usize>> =
        round_paths_with_costs(g, &relax.flows, Some(&vertex_costs), tr.source, tr.target, &ask)
            .into_iter()
            .filter(|p| seen.insert(path_vertices(g, p).iter().map(|&v| tr.twin[v]).collect::<Vec<_>>()))
            .take(wanted)
            .collect();
    stats.rounding_draw_s = t_draw.elapsed().as_secs_f64();
    let inputs = Inputs { problem, tr, cache, active, settings: &restriction_settings(settings, end) };
    let prune = settings.prune && !problem.solver.nonlinear;
    let drawn_paths = paths.len();
    let drawn = rounded_restrictions(&inputs, paths, guessed.as_ref(), prefetch.as_ref(), prune, &mut stats);
    let Drawn { restrictions, pruned, upper, added_guess, bound } = drawn;
    timing.rounding = t2.elapsed().as_secs_f64();
    stats.restriction_solver_s = restrictions.iter().map(|r| r.solution.solve_time_s).sum();

    let candidates: Vec<Candidate> = restrictions
        .iter()
        .map(|r| Candidate {
            path: region_path(tr, &r.vertices),
            cost: r.solution.is_solved().then_some(r.cost),
            status: match r.status {
                ConicStatus::Solved if added_guess.as_ref() == Some(&r.edges) => {
                    CandidateStatus::Solved(PathSource::Guessed)
                }
                ConicStatus::Solved => CandidateStatus::Solved(PathSource::Rounded),
                ConicStatus::Infeasible => CandidateStatus::Infeasible,
                s => CandidateStatus::Failed(s),
            },
            detail: String::new(),
            stage: None,
            time_s: r.time_s,
        })
        .collect();
    let best = restrictions
        .iter()
        .enumerate()
        .filter(|(_, r)| r.solution.is_solved())
        .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
        .map(|(i, _)| i);
    let mut restrictions = restrictions;
    let mut candidates = candidates;
    for (p, b) in &pruned {
        candidates.push(Candidate {
            path: region_path(tr, &path_vertices(g, p)),
            cost: None,
            status: CandidateStatus::Pruned { chord_bound: *b, upper },
            detail: String::new(),
            stage: None,
            time_s: 0.0,
        });
    }
    if let (Some(i), true) = (best, problem.solver.local_search > 0) {
        let t_ls = Instant::now();
        let start = restrictions[i].clone();
        let rs = &settings.restriction;
        let lower = |p: &[usize]| bound.as_ref().and_then(|b| b.lower_bound(p, rs));
        let lower: Option<LowerBound> = bound.is_some().then_some(&lower);
        let (improved, evaluated, skipped) =
            improve_path(g, active, start, problem.solver.local_search, rs, lower);
        if improved.cost < restrictions[i].cost {
            candidates.push(Candidate {
                path: region_path(tr, &improved.vertices),
                cost: Some(improved.cost),
                status: CandidateStatus::Solved(PathSource::LocalSearch { evaluated, skipped }),
                detail: String::new(),
                stage: None,
                time_s: t_ls.elapsed().as_secs_f64(),
            });
            restrictions[i] = improved;
        }
        timing.rounding += t_ls.elapsed().as_secs_f64();
    }
    let mut result = PlanResult::failure(PlanStatus::Infeasible, "");
    result.relaxation_cost = Some(relax.cost);
    let timed_out = restrictions.iter().any(|r| r.solution.status == ConicStatus::TimeLimit);
    let mut best = best;
    let mut refined_ok = false;
    if problem.solver.nonlinear {
        let t3 = Instant::now();
        let scp = nonlinear_settings(settings, end);
        let solved: Vec<usize> =
            (0..restrictions.len()).filter(|&i| restrictions[i].solution.is_solved()).collect();
        let inputs: Vec<(&[usize], &[Vec<f64>])> =
            solved.iter().map(|&i| (&restrictions[i].vertices[..], &restrictions[i].values[..])).collect();
        let costs: Vec<f64> = solved.iter().map(|&i| restrictions[i].cost).collect();
        tracing::debug!(?costs, "convex restriction costs of the candidates");
        let index = guess.as_ref().and_then(|e| solved.iter().position(|&i| &restrictions[i].edges == e));
        let lead = match (index, spec) {
            (Some(index), spec) => Some(Lead { index, started: spec.map(Speculation::into_started) }),
            (None, Some(spec)) => {
                spec.cancel();
                None
            }
            (None, None) => None,
        };
        let refined = refine_all(problem, tr, &inputs, &costs, &scp, lead);
        timing.nonlinear = t3.elapsed().as_secs_f64();
        stats.scp_iterations = refined.iter().map(|r| r.solves).sum();
        best = None;
        let mut best_cost = f64::INFINITY;
        for (&i, rf) in solved.iter().zip(&refined) {
            let c = &mut candidates[i];
            c.status = CandidateStatus::Refined(rf.status);
            c.detail.clone_from(&rf.detail);
            c.time_s += rf.time_s;
            c.cost = rf.feasible.then_some(rf.objective);
            if rf.feasible && rf.objective < best_cost {
                best_cost = rf.objective;
                best = Some(i);
                refined_ok = rf.finished;
            }
        }
        for (&i, rf) in solved.iter().zip(refined) {
            if rf.feasible {
                restrictions[i].values = rf.values;
                restrictions[i].cost = rf.objective;
            }
        }
    }
    result.candidates = candidates;
    match best {
        None if timed_out || (problem.solver.nonlinear && remaining(end) <= 1e-6) => {
            result.status = PlanStatus::TimeLimit;
            result.error =
                Some("time_limit: solver.time_limit_s reached before any rounded path was solved".into());
        }
        None => {
            result.error = Some(if drawn_paths == 0 {
                "infeasible: rounding found no source-target path among the relaxed flows".into()
            } else if problem.solver.nonlinear {
                format!(
                    "infeasible: nonlinear rounding found no feasible trajectory on any of the {} rounded paths",
                    drawn_paths
                )
            } else {
                format!("infeasible: none of the {} rounded paths has a feasible trajectory", drawn_paths)
            });
        }
        Some(i) => {
            let r = &restrictions[i];
            let traj = trajectory_of(tr, r);
            result.status = PlanStatus::Solved;
            if problem.solver.nonlinear && !refined_ok {
                result.status = PlanStatus::TimeLimit;
                result.error = Some(
                    "time_limit: returning the best feasible iterate of an unfinished nonlinear solve".into(),
                );
            } else {
                result.error = None;
            }
            result.cost = Some(r.cost);
            result.path = region_path(tr, &r.vertices);
            result.trajectory = Some(traj);
        }
    }
    finish(result, timing, stats)
}
