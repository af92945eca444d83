//! The stages of planning on one transcribed graph, each a function of one [`Context`]:
//! [`relax`] → [`round`] → [`restrict`] (with local search) → [`refine`] → [`select`].
//! Transcription comes before them and the check after, in [`plan`](super::plan).

use super::candidates::{refine_all, Lead};
use super::prefetch::Prefetch;
use super::problem::Problem;
use super::restrictions::{rounded_restrictions, Drawn, Inputs};
use super::result::{
    Candidate, CandidateStatus, GraphStats, PathSource, PlanResult, PlanStatus, RegionRef, Timing,
};
use super::solve::{nonlinear_settings, remaining, restriction_settings, trajectory_of, Tuning};
use super::speculate::{guess_path, Speculation};
use super::transcribe::{IntersectionCache, Transcription, VertexKind};
use crate::conic::ConicStatus;
use crate::gcs::{
    improve_path, local_search::LowerBound, path_vertices, round_paths_with_costs, solve_relaxation, EdgeId,
    Graph, Relaxation, Restriction, RoundingSettings,
};
use std::time::Instant;

/// What the stages of one graph's plan share: the inputs, and the times and sizes they
/// record.
pub struct Context<'a> {
    /// The problem (or one stage of it).
    pub problem: &'a Problem,
    /// The planner's choices.
    pub(crate) settings: &'a Tuning,
    /// When the time limit runs out.
    pub end: Option<Instant>,
    /// The problem's graph.
    pub tr: &'a Transcription,
    /// The intersection tests made for it.
    pub cache: &'a IntersectionCache,
    /// The edges on source–target walks.
    pub active: &'a [bool],
    /// Wall times so far.
    pub timing: Timing,
    /// Sizes so far.
    pub stats: GraphStats,
    /// When planning this graph started.
    pub started: Instant,
}

impl Context<'_> {
    /// `result` with this context's times and sizes.
    pub fn finish(&self, mut result: PlanResult) -> PlanResult {
        result.timing = self.timing;
        result.timing.total = self.started.elapsed().as_secs_f64();
        result.stats = self.stats;
        result
    }

    fn graph(&self) -> &Graph {
        &self.tr.graph
    }
}

/// The relaxation's outcome and the guessed path that leads the nonlinear refinement.
pub struct Relaxed {
    /// The solved relaxation.
    pub relaxation: Relaxation,
    /// The guessed path's restriction, when speculated beside the relaxation.
    pub guessed: Option<Restriction>,
    /// The guessed path's edges, when there is one.
    pub guess: Option<Vec<EdgeId>>,
}

/// The candidate paths' restrictions and what became of them.
pub struct Restricted {
    /// Restrictions, one per solved-or-tried path (in `candidates` order).
    pub restrictions: Vec<Restriction>,
    /// The candidates: one per restriction, then the pruned paths.
    pub candidates: Vec<Candidate>,
    /// The cheapest solved restriction.
    pub best: Option<usize>,
    /// Paths the rounding drew.
    pub drawn: usize,
}

/// Regions of the non-point segments of a vertex path.
pub fn region_path(t: &Transcription, vertices: &[usize]) -> Vec<RegionRef> {
    vertices
        .iter()
        .filter(|&&v| t.layouts[v].has_h())
        .filter_map(|&v| match t.kinds[v] {
            VertexKind::Region { subgraph, region } => Some((subgraph, region)),
            VertexKind::Dummy => None,
        })
        .collect()
}

/// Logs (at trace level) the relaxation's cost and the flows the rounding may take: those above
/// `tolerance`, by region name.
fn trace_flows(g: &Graph, relax: &Relaxation, tolerance: f64) {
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

/// Relax: solves the convex relaxation (looser for nonlinear problems, whose flows only rank
/// candidates), and takes the guessed path from `spec` or guesses it. A relaxation without a
/// solution ends the plan.
pub fn relax(ctx: &mut Context, spec: Option<&Speculation>) -> Result<Relaxed, Box<PlanResult>> {
    let (problem, settings) = (ctx.problem, ctx.settings);
    let t = Instant::now();
    let mut relax_settings = settings.relaxation.clone();
    if problem.solver.nonlinear {
        let tol = settings.nonlinear_relaxation_tol;
        let c = &mut relax_settings.conic;
        (c.tol_gap_abs, c.tol_gap_rel, c.tol_feas) = (tol, tol, tol);
        relax_settings.copy_rows_max = relax_settings.copy_rows_max.min(settings.nonlinear_copy_rows_max);
    }
    relax_settings.conic.time_limit_s = relax_settings.conic.time_limit_s.min(remaining(ctx.end));
    let relaxation = solve_relaxation(ctx.graph(), ctx.tr.source, ctx.tr.target, ctx.active, &relax_settings);
    trace_flows(ctx.graph(), &relaxation, settings.rounding.flow_tolerance);
    let guessed = spec.and_then(|s| s.restriction());
    // The guessed path leads the nonlinear refinement whether speculated or not.
    let guess = match &guessed {
        Some(r) => Some(r.edges.clone()),
        None if spec.is_none() && problem.solver.nonlinear => guess_path(problem, ctx.tr, ctx.active),
        None => None,
    };
    ctx.timing.relaxation = t.elapsed().as_secs_f64();
    (ctx.stats.conic_vars, ctx.stats.conic_rows, ctx.stats.conic_socs) = relaxation.size;
    ctx.stats.relaxation_iterations = relaxation.solution.iterations;
    ctx.stats.relaxation_solver_s = relaxation.solution.solve_time_s;
    ctx.stats.relaxation_build_s = relaxation.build_time_s;
    let failure = match relaxation.status {
        ConicStatus::Solved => return Ok(Relaxed { relaxation, guessed, guess }),
        ConicStatus::Infeasible => PlanResult::failure(
            PlanStatus::Infeasible,
            "infeasible: the convex relaxation has no solution (no trajectory satisfies the constraints on any path)",
        ),
        ConicStatus::TimeLimit => PlanResult::failure(
            PlanStatus::TimeLimit,
            format!(
                "time_limit: solver.time_limit_s reached during the relaxation ({:.3} s)",
                ctx.timing.relaxation
            ),
        ),
        s => PlanResult::failure(
            PlanStatus::Error,
            format!("relaxation failed: {s} ({})", relaxation.solution.detail),
        ),
    };
    Err(Box::new(ctx.finish(failure)))
}

/// Round: draws distinct paths from the relaxation's flows (more than wanted, then those that
/// only swap identical regions are dropped), each vertex costed at its relaxed values.
pub fn round(ctx: &mut Context, relaxed: &Relaxed) -> Vec<Vec<EdgeId>> {
    let (g, relax, solver) = (ctx.graph(), &relaxed.relaxation, &ctx.problem.solver);
    let rounding = RoundingSettings {
        max_rounded_paths: solver.max_rounded_paths,
        max_rounding_trials: solver.max_rounding_trials,
        seed: solver.seed,
        ..ctx.settings.rounding.clone()
    };
    let vertex_costs: Vec<f64> = (g.vertices.iter().enumerate())
        .map(|(v, vert)| {
            let f = relax.vertex_flows[v];
            if f <= rounding.flow_tolerance {
                return f64::INFINITY;
            }
            let x: Vec<f64> = relax.vertex_sums[v].iter().map(|s| s / f).collect();
            vert.costs.iter().map(|c| c.eval(&x)).sum::<f64>()
        })
        .collect();
    let t = Instant::now();
    let wanted = rounding.max_rounded_paths;
    let ask = RoundingSettings { max_rounded_paths: wanted.saturating_mul(4), ..rounding };
    let mut seen = std::collections::HashSet::new();
    let tr = ctx.tr;
    let paths = round_paths_with_costs(g, &relax.flows, Some(&vertex_costs), tr.source, tr.target, &ask)
        .into_iter()
        .filter(|p| seen.insert(path_vertices(g, p).iter().map(|&v| tr.twin[v]).collect::<Vec<_>>()))
        .take(wanted)
        .collect();
    ctx.stats.rounding_draw_s = t.elapsed().as_secs_f64();
    paths
}

/// The candidate of a solved or failed restriction.
fn candidate(tr: &Transcription, r: &Restriction, added_guess: Option<&Vec<EdgeId>>) -> Candidate {
    let status = match r.status {
        ConicStatus::Solved if added_guess == Some(&r.edges) => CandidateStatus::Solved(PathSource::Guessed),
        ConicStatus::Solved => CandidateStatus::Solved(PathSource::Rounded),
        ConicStatus::Infeasible => CandidateStatus::Infeasible,
        s => CandidateStatus::Failed(s),
    };
    let cost = r.solution.is_solved().then_some(r.cost);
    Candidate::new(region_path(tr, &r.vertices), cost, status, r.time_s)
}

/// Restrict: solves the convex restriction of every drawn path (reusing those solved beside
/// the relaxation; convex plans skip the paths their chord bound rules out), then local search
/// from the cheapest when the problem asks for it.
pub fn restrict(
    ctx: &mut Context,
    paths: Vec<Vec<EdgeId>>,
    guessed: Option<&Restriction>,
    prefetch: Option<&Prefetch>,
) -> Restricted {
    let t = Instant::now();
    let (problem, tr) = (ctx.problem, ctx.tr);
    let rs = restriction_settings(ctx.settings, ctx.end);
    let inputs = Inputs { problem, tr, cache: ctx.cache, active: ctx.active, settings: &rs };
    let prune = ctx.settings.prune && !problem.solver.nonlinear;
    let drawn = paths.len();
    let Drawn { restrictions, pruned, upper, added_guess, bound } =
        rounded_restrictions(&inputs, paths, guessed, prefetch, prune, &mut ctx.stats);
    ctx.timing.rounding = t.elapsed().as_secs_f64();
    ctx.stats.restriction_solver_s = restrictions.iter().map(|r| r.solution.solve_time_s).sum();
    let mut candidates: Vec<Candidate> =
        restrictions.iter().map(|r| candidate(tr, r, added_guess.as_ref())).collect();
    let best = (restrictions.iter().enumerate())
        .filter(|(_, r)| r.solution.is_solved())
        .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
        .map(|(i, _)| i);
    candidates.extend(pruned.iter().map(|(p, b)| {
        let status = CandidateStatus::Pruned { chord_bound: *b, upper };
        Candidate::new(region_path(tr, &path_vertices(ctx.graph(), p)), None, status, 0.0)
    }));
    let mut out = Restricted { restrictions, candidates, best, drawn };
    if problem.solver.local_search > 0 {
        local_search(ctx, &mut out, bound.as_deref());
    }
    out
}

/// Local search from the cheapest restriction: a cheaper neighbouring path replaces it and
/// joins the candidates.
fn local_search(ctx: &mut Context, out: &mut Restricted, bound: Option<&super::chord::ChordBound>) {
    let Some(i) = out.best else { return };
    let t = Instant::now();
    let rs = &ctx.settings.restriction;
    let lower = |p: &[usize]| bound.and_then(|b| b.lower_bound(p, rs));
    let lower: Option<LowerBound> = bound.is_some().then_some(&lower);
    let start = out.restrictions[i].clone();
    let (improved, evaluated, skipped) =
        improve_path(ctx.graph(), ctx.active, start, ctx.problem.solver.local_search, rs, lower);
    if improved.cost < out.restrictions[i].cost {
        let status = CandidateStatus::Solved(PathSource::LocalSearch { evaluated, skipped });
        let path = region_path(ctx.tr, &improved.vertices);
        out.candidates.push(Candidate::new(path, Some(improved.cost), status, t.elapsed().as_secs_f64()));
        out.restrictions[i] = improved;
    }
    ctx.timing.rounding += t.elapsed().as_secs_f64();
}

/// Refine (nonlinear problems): every solved restriction is refined by SCP, the guessed path
/// first (continuing its speculative refinement when `spec` started one); the cheapest feasible
/// refined candidate becomes the best. Returns whether its refinement finished.
pub fn refine(
    ctx: &mut Context,
    out: &mut Restricted,
    guess: Option<&Vec<EdgeId>>,
    spec: Option<Speculation>,
) -> bool {
    let t = Instant::now();
    let scp = nonlinear_settings(ctx.settings, ctx.end);
    let rs = &out.restrictions;
    let solved: Vec<usize> = (0..rs.len()).filter(|&i| rs[i].solution.is_solved()).collect();
    let inputs: Vec<(&[usize], &[Vec<f64>])> =
        solved.iter().map(|&i| (&rs[i].vertices[..], &rs[i].values[..])).collect();
    let costs: Vec<f64> = solved.iter().map(|&i| rs[i].cost).collect();
    tracing::debug!(?costs, "convex restriction costs of the candidates");
    let index = guess.and_then(|e| solved.iter().position(|&i| &rs[i].edges == e));
    let lead = match (index, spec) {
        (Some(index), spec) => Some(Lead { index, started: spec.map(Speculation::into_started) }),
        (None, Some(spec)) => {
            spec.cancel();
            None
        }
        (None, None) => None,
    };
    let refined = refine_all(ctx.problem, ctx.tr, &inputs, &costs, &scp, lead);
    ctx.timing.nonlinear = t.elapsed().as_secs_f64();
    ctx.stats.scp_iterations = refined.iter().map(|r| r.solves).sum();
    let (mut best, mut best_cost, mut finished) = (None, f64::INFINITY, false);
    for (&i, rf) in solved.iter().zip(refined) {
        let c = &mut out.candidates[i];
        c.status = CandidateStatus::Refined(rf.status);
        c.detail = rf.detail;
        c.time_s += rf.time_s;
        c.cost = rf.feasible.then_some(rf.objective);
        if rf.feasible && rf.objective < best_cost {
            (best, best_cost, finished) = (Some(i), rf.objective, rf.finished);
        }
        if rf.feasible {
            out.restrictions[i].values = rf.values;
            out.restrictions[i].cost = rf.objective;
        }
    }
    out.best = best;
    finished
}

/// Select: the plan's result from the best candidate, or why there is none. `finished`: the
/// best candidate's nonlinear refinement finished (convex plans: true).
pub fn select(ctx: &Context, out: Restricted, relaxation_cost: f64, finished: bool) -> PlanResult {
    let nonlinear = ctx.problem.solver.nonlinear;
    let timed_out = out.restrictions.iter().any(|r| r.solution.status == ConicStatus::TimeLimit);
    let mut result = PlanResult::failure(PlanStatus::Infeasible, "");
    result.relaxation_cost = Some(relaxation_cost);
    match out.best {
        None if timed_out || (nonlinear && remaining(ctx.end) <= 1e-6) => {
            result.status = PlanStatus::TimeLimit;
            result.error =
                Some("time_limit: solver.time_limit_s reached before any rounded path was solved".into());
        }
        None => {
            let n = out.drawn;
            result.error = Some(if n == 0 {
                "infeasible: rounding found no source-target path among the relaxed flows".into()
            } else if nonlinear {
                format!("infeasible: nonlinear rounding found no feasible trajectory on any of the {n} rounded paths")
            } else {
                format!("infeasible: none of the {n} rounded paths has a feasible trajectory")
            });
        }
        Some(i) => {
            let r = &out.restrictions[i];
            result.status = PlanStatus::Solved;
            result.error = None;
            if nonlinear && !finished {
                result.status = PlanStatus::TimeLimit;
                result.error = Some(
                    "time_limit: returning the best feasible iterate of an unfinished nonlinear solve".into(),
                );
            }
            result.cost = Some(r.cost);
            result.path = region_path(ctx.tr, &r.vertices);
            result.trajectory = Some(trajectory_of(ctx.tr, r));
        }
    }
    result.candidates = out.candidates;
    ctx.finish(result)
}
