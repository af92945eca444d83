//! Sequential convex programming in the manner of TrajOpt (Schulman et al. 2014): the convex
//! part of a problem is kept exact, its nonconvex constraints are linearized at the iterate
//! with an ℓ1 penalty on their violation (slack variables), a trust region limits the step,
//! steps are accepted when the merit `f + μ·Σ viol` drops by a fair share of what the model
//! predicted, and the penalty μ grows until the violation is within tolerance.

use crate::conic::{ConicProgram, ConicSettings, ConicSolution, ConicStatus, Var};
use std::time::Instant;

/// Whether a linearized row is an equality `g = 0` or an inequality `g ≤ 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// `g(x) = 0`.
    Eq,
    /// `g(x) ≤ 0`.
    Le,
}

/// A nonconvex constraint row at a point: its (scaled) value and sparse gradient.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearizedRow {
    /// Equality or inequality.
    pub kind: RowKind,
    /// `g(x̄)`.
    pub value: f64,
    /// `∇g(x̄)` as `(variable, coefficient)` pairs.
    pub grad: Vec<(usize, f64)>,
    /// The linearization implies the true constraint (e.g. `g` concave for `g ≤ 0`: its
    /// tangent lies above it). Such a row, when satisfied at x̄, enters the model as a hard
    /// constraint without slack: x̄ itself satisfies it, so the model stays feasible.
    pub conservative: bool,
}

impl LinearizedRow {
    /// Violation of the row at its own point: `|g|` for equalities, `max(g, 0)` otherwise.
    pub fn violation(&self) -> f64 {
        violation(self.kind, self.value)
    }

    /// The constant `k` of the linearization at `x̄`: `lin(x) = ∇g·x + k`.
    fn constant(&self, x: &[f64]) -> f64 {
        self.value - self.grad.iter().map(|&(j, c)| c * x[j]).sum::<f64>()
    }

    /// Adds the linearization at `x̄` as a hard row of `prog` over variables `first + j`:
    /// `lin(x) = 0` or `lin(x) ≤ 0` (`terms` is scratch space).
    pub fn add_hard(&self, prog: &mut ConicProgram, x: &[f64], first: Var, terms: &mut Vec<(Var, f64)>) {
        let k = self.constant(x);
        terms.clear();
        match self.kind {
            RowKind::Eq => {
                terms.extend(self.grad.iter().map(|&(j, c)| (first + j, c)));
                prog.add_eq(terms, k);
            }
            RowKind::Le => {
                terms.extend(self.grad.iter().map(|&(j, c)| (first + j, -c)));
                prog.add_ge0(terms, -k);
            }
        }
    }
}

fn violation(kind: RowKind, v: f64) -> f64 {
    match kind {
        RowKind::Eq => v.abs(),
        RowKind::Le => v.max(0.0),
    }
}

/// A problem `min f(x)` over a convex set with extra nonconvex constraints, as SCP sees it.
pub trait NonlinearProgram {
    /// Number of variables.
    fn num_vars(&self) -> usize;
    /// Adds the convex constraints and the convex objective `f` on variables
    /// `first .. first + num_vars()` of `prog`.
    fn emit_convex(&self, prog: &mut ConicProgram, first: Var);
    /// `f(x)`, the convex objective, evaluated directly.
    fn objective(&self, x: &[f64]) -> f64;
    /// The nonconvex constraints linearized at `x` (values in the program's own scaled units).
    fn linearize(&self, x: &[f64], rows: &mut Vec<LinearizedRow>);
    /// Trust-region radii at `x` for a unit trust size: `(variable, radius)`; variables not
    /// listed are free (their constraints are linear in them or conservatively linearized).
    fn trust_radii(&self, x: &[f64]) -> Vec<(usize, f64)>;
    /// Lazy convex constraints: adds those violated at `x` (a model solution) and returns
    /// true if it added any, so that the model is solved again. The default has none.
    fn add_violated(&mut self, _x: &[f64]) -> bool {
        false
    }
    /// Re-chooses the row scaling at `x` (called at the start and whenever the penalty
    /// changes, never between a model and its trial point).
    fn rescale(&mut self, _x: &[f64]) {}
    /// Variables and their scales for the proximal term of the tail (see
    /// `ScpSettings::tail_proximal`); the default has none.
    fn proximal_scales(&self, _x: &[f64]) -> Vec<(usize, f64)> {
        Vec::new()
    }
}

/// SCP settings. The defaults suit trajectory problems whose rows are scaled to relative
/// units (a violation of 1 = 100 % of the bound).
#[derive(Debug, Clone, PartialEq)]
pub struct ScpSettings {
    /// Convex solves at most (default 80).
    pub max_iterations: usize,
    /// Largest accepted constraint violation, in row units (default 1e-7).
    pub violation_tol: f64,
    /// Stop for the current penalty when the model predicts less than this relative merit
    /// decrease (default 1e-6).
    pub improvement_tol: f64,
    /// Initial trust size (default 0.5; for durations: ±50 % of h).
    pub trust_init: f64,
    /// Trust size below which the penalty round ends (default 1e-6).
    pub trust_min: f64,
    /// Largest trust size (default 2).
    pub trust_max: f64,
    /// Factor on the trust size after a very good step (default 2).
    pub trust_grow: f64,
    /// Factor on the trust size after a rejected step (default 0.3).
    pub trust_shrink: f64,
    /// Accept a step when actual / predicted merit decrease exceeds this (default 0.1).
    pub accept_ratio: f64,
    /// Grow the trust region when the ratio exceeds this (default 0.3: the models of curved
    /// equality constraints under a large penalty rarely do better, and a stricter rule
    /// freezes the trust region small).
    pub grow_ratio: f64,
    /// Initial penalty μ, relative to `max(1, |f(x₀)|)` (default 10).
    pub penalty_init: f64,
    /// Factor on μ when a round ends infeasible (default 10).
    pub penalty_growth: f64,
    /// Largest μ, relative like `penalty_init` (default 1e8).
    pub penalty_max: f64,
    /// Wall-clock budget in seconds (default: none).
    pub time_limit_s: f64,
    /// Try a second-order correction before rejecting a step (default true).
    pub second_order_correction: bool,
    /// A run that already holds a feasible point stops (status `Stalled`, that point
    /// returned) after this many convex models in a row that could not be solved, each at a
    /// smaller trust size (default 2; `usize::MAX`: shrink down to `trust_min`). Models near
    /// a C⁴-continuous optimum are badly conditioned and can fail at every trust size, so
    /// shrinking further would only spend time.
    pub failures_with_feasible: usize,
    /// Weight of a proximal term `w·|f(x₀)|·Σ((x − x̄)/scale)²` on the variables of
    /// [`NonlinearProgram::proximal_scales`], added to the models once the objective has
    /// settled with the violation below 1e-2 (default 0: none). Without it the models are
    /// flat along the settled objective and each step wanders there, so the last violation of
    /// curved equalities shrinks only linearly.
    pub tail_proximal: f64,
    /// Inexact models far from feasibility: a model at an iterate of largest violation v is
    /// solved to tolerances `clamp(subproblem_tol_per_violation · v, conic tol,
    /// subproblem_tol_max)` (gap and feasibility alike), so the first, rough steps take fewer
    /// interior-point iterations while the last ones, at small v, keep the full accuracy
    /// (default 1e-2; 0: always `conic`'s tolerances).
    pub subproblem_tol_per_violation: f64,
    /// Loosest tolerance of an inexact model (default 1e-4; looser models give steps poor
    /// enough to cost extra convex solves).
    pub subproblem_tol_max: f64,
    /// Settings of every convex subproblem (default tolerances 1e-9, no iterative refinement
    /// until a subproblem is troubled — reduced accuracy or solved only on the repeat with
    /// refinement —, then refinement for the rest of the run, since most subproblems need none
    /// and a troubled one signals that the run's later subproblems will need it too).
    pub conic: ConicSettings,
}

impl Default for ScpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 80,
            violation_tol: 1e-7,
            improvement_tol: 1e-6,
            trust_init: 0.5,
            trust_min: 1e-6,
            trust_max: 2.0,
            trust_grow: 2.0,
            trust_shrink: 0.3,
            accept_ratio: 0.1,
            grow_ratio: 0.3,
            penalty_init: 10.0,
            penalty_growth: 10.0,
            penalty_max: 1e8,
            time_limit_s: f64::INFINITY,
            second_order_correction: true,
            failures_with_feasible: 2,
            tail_proximal: 0.0,
            subproblem_tol_per_violation: 1e-2,
            subproblem_tol_max: 1e-4,
            conic: ConicSettings {
                tol_gap_abs: 1e-9,
                tol_gap_rel: 1e-9,
                tol_feas: 1e-9,
                refinement_max_iter: 0,
                ..Default::default()
            },
        }
    }
}

/// How an SCP run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScpStatus {
    /// Converged to a point within `violation_tol`.
    Converged,
    /// The penalty reached its maximum with the violation still above tolerance.
    Infeasible,
    /// `max_iterations` convex solves were used.
    IterationLimit,
    /// `time_limit_s` ran out.
    TimeLimit,
    /// A convex subproblem could not be solved at any trust size.
    SolverFailed,
    /// Convex subproblems failed `failures_with_feasible` times in a row after a feasible
    /// point was found; that point is returned.
    Stalled,
    /// The caller's `abandon` test said the run cannot win (see [`solve_scp_with`]).
    Abandoned,
}

/// Result of [`solve_scp`].
#[derive(Debug, Clone)]
pub struct ScpResult {
    /// How the run ended.
    pub status: ScpStatus,
    /// The final iterate, or the best feasible one when the run was cut short.
    pub x: Vec<f64>,
    /// `f(x)`.
    pub objective: f64,
    /// Largest row violation at `x`.
    pub violation: f64,
    /// Convex solves made.
    pub iterations: usize,
    /// Final penalty μ.
    pub penalty: f64,
    /// Interior-point iterations over all subproblems.
    pub conic_iterations: u32,
}

impl ScpResult {
    /// True when `x` satisfies every constraint within tolerance.
    pub fn is_feasible(&self, tol: f64) -> bool {
        self.violation <= tol && self.x.iter().all(|v| v.is_finite())
    }
}

#[derive(Clone)]
struct Eval {
    objective: f64,
    rows: Vec<LinearizedRow>,
    total_violation: f64,
    max_violation: f64,
}

fn evaluate(p: &impl NonlinearProgram, x: &[f64]) -> Eval {
    let mut rows = Vec::new();
    p.linearize(x, &mut rows);
    let total_violation = rows.iter().map(|r| r.violation()).sum();
    let max_violation = rows.iter().map(|r| r.violation()).fold(0.0, f64::max);
    Eval { objective: p.objective(x), rows, total_violation, max_violation }
}

/// The model rows at `x̄` shifted so that each passes through its true value at the trial
/// point `xt`: `g(xt) + ∇g(x̄)·(x − xt)`.
fn shift_rows(at: &Eval, trial: &Eval, x: &[f64], xt: &[f64]) -> Eval {
    let rows = at
        .rows
        .iter()
        .zip(&trial.rows)
        .map(|(r, t)| {
            let lin = r.value + r.grad.iter().map(|&(j, c)| c * (xt[j] - x[j])).sum::<f64>();
            LinearizedRow { value: r.value + (t.value - lin), ..r.clone() }
        })
        .collect();
    Eval { rows, ..*at }
}

/// Solves the convex model at `x̄`; returns the new point and the model's merit there.
/// How a convex model is built and solved: trust size, penalty μ, proximal weight, solver.
struct ModelParams<'a> {
    trust: f64,
    mu: f64,
    prox: f64,
    settings: &'a ConicSettings,
}

fn solve_model(p: &impl NonlinearProgram, x: &[f64], ev: &Eval, m: &ModelParams) -> Option<Step> {
    let ModelParams { trust, mu, prox, settings } = *m;
    let n = p.num_vars();
    let mut prog = ConicProgram::new();
    let first = prog.add_vars(n);
    p.emit_convex(&mut prog, first);
    add_penalized_rows(&mut prog, &ev.rows, x, first, mu);
    for (j, r) in p.trust_radii(x) {
        prog.add_bounds(first + j, x[j] - trust * r, x[j] + trust * r);
    }
    if prox > 0.0 {
        // prox·((x − x̄)/scale)²: ½·P = prox/scale², q = −2·prox·x̄/scale².
        for (j, sc) in p.proximal_scales(x) {
            let w = prox / (sc * sc);
            prog.add_quadratic_cost(first + j, first + j, 2.0 * w);
            prog.add_linear_cost(first + j, -2.0 * w * x[j]);
            prog.add_objective_offset(w * x[j] * x[j]);
        }
    }
    let sol = solve_model_program(&prog, settings)?;
    let xn = sol.x[first..first + n].to_vec();
    let model_violation: f64 = ev
        .rows
        .iter()
        .map(|r| {
            let lin = r.value + r.grad.iter().map(|&(j, c)| c * (xn[j] - x[j])).sum::<f64>();
            violation(r.kind, lin)
        })
        .sum();
    let model = p.objective(&xn) + mu * model_violation;
    Some(Step { x: xn, model, conic_iterations: sol.iterations, troubled: sol.troubled })
}

/// Adds the linearized `rows` at `x` (variables from `first`): conservative satisfied rows as
/// hard rows, the others with a slack penalized by `mu`.
fn add_penalized_rows(prog: &mut ConicProgram, rows: &[LinearizedRow], x: &[f64], first: Var, mu: f64) {
    let mut terms = Vec::new();
    for r in rows {
        if r.grad.is_empty() && r.violation() == 0.0 {
            continue; // constant and satisfied (e.g. a pair beyond the influence distance)
        }
        if r.conservative && r.kind == RowKind::Le && r.value <= 0.0 {
            r.add_hard(prog, x, first, &mut terms);
            continue;
        }
        // lin(x) = g + ∇g·(x − x̄); rows t − lin ≥ 0 (and t + lin ≥ 0 for equalities).
        let k = r.constant(x);
        terms.clear();
        let t = prog.add_vars(1);
        terms.push((t, 1.0));
        terms.extend(r.grad.iter().map(|&(j, c)| (first + j, -c)));
        prog.add_ge0(&terms, -k);
        if r.kind == RowKind::Eq {
            terms.clear();
            terms.push((t, 1.0));
            terms.extend(r.grad.iter().map(|&(j, c)| (first + j, c)));
            prog.add_ge0(&terms, k);
        } else {
            prog.add_ge0(&[(t, 1.0)], 0.0);
        }
        prog.add_linear_cost(t, mu);
    }
}

/// Solves a model (once more with looser tolerances on numerical trouble); none unsolved.
fn solve_model_program(prog: &ConicProgram, settings: &ConicSettings) -> Option<ConicSolution> {
    let mut sol = prog.solve(settings);
    if matches!(sol.status, ConicStatus::Failed | ConicStatus::IterationLimit) {
        // Numerical trouble (short segments make rows of very different sizes): once more
        // with 100× looser tolerances before the trust region is shrunk.
        let loose = ConicSettings {
            tol_gap_abs: settings.tol_gap_abs * 100.0,
            tol_gap_rel: settings.tol_gap_rel * 100.0,
            tol_feas: settings.tol_feas * 100.0,
            ..settings.clone()
        };
        sol = prog.solve(&loose);
    }
    tracing::trace!(
        vars = prog.num_vars(),
        rows = prog.num_rows(),
        socs = prog.num_socs(),
        iterations = sol.iterations,
        solve_s = sol.solve_time_s,
        assembly_s = sol.assembly_time_s,
        status = %sol.status,
        "scp subproblem"
    );
    sol.is_solved().then_some(sol)
}

/// A solved convex model: the new point, the model's merit there, the interior-point
/// iterations, and whether a subproblem was troubled (`ConicSolution::troubled`).
struct Step {
    x: Vec<f64>,
    model: f64,
    conic_iterations: u32,
    troubled: bool,
}

/// [`solve_model`], repeated while the program adds lazy constraints the solution violates
/// (at most 10 rounds; each counts as an iteration).
fn solve_lazily(
    p: &mut impl NonlinearProgram,
    x: &[f64],
    ev: &Eval,
    m: &ModelParams,
    iterations: &mut usize,
) -> Option<Step> {
    let (mut its, mut troubled) = (0, false);
    for round in 0..10 {
        let step = solve_model(p, x, ev, m)?;
        its += step.conic_iterations;
        troubled |= step.troubled;
        if round == 9 || !p.add_violated(&step.x) {
            return Some(Step { conic_iterations: its, troubled, ..step });
        }
        *iterations += 1;
    }
    None
}

/// Largest (scaled) violation at which a settled objective starts the tail
/// (`ScpSettings::tail_proximal`).
const TAIL_BELOW: f64 = 1e-2;

/// Refinement steps of the subproblems after one without refinement was troubled.
const REFINEMENT_AFTER_TROUBLE: u32 = 10;

/// The convex solver's settings for a model at an iterate of largest violation `violation`
/// (see `ScpSettings::subproblem_tol_per_violation`): never tighter than `s.conic`.
fn model_settings(s: &ScpSettings, violation: f64) -> ConicSettings {
    let mut conic = s.conic.clone();
    let loose = s.subproblem_tol_per_violation * violation;
    if loose.is_finite() && loose > conic.tol_feas {
        let t = loose.min(s.subproblem_tol_max.max(conic.tol_feas));
        conic.tol_gap_abs = conic.tol_gap_abs.max(t);
        conic.tol_gap_rel = conic.tol_gap_rel.max(t);
        conic.tol_feas = t;
    }
    conic
}

/// Runs SCP from `x0`.
pub fn solve_scp(p: &mut impl NonlinearProgram, x0: &[f64], s: &ScpSettings) -> ScpResult {
    solve_scp_with(p, x0, s, &|_, _| false)
}

/// Runs SCP from `x0`; after every accepted step `abandon(f(x), max violation)` may stop the
/// run (status [`ScpStatus::Abandoned`]), e.g. when another run already found a better point.
pub fn solve_scp_with(
    p: &mut impl NonlinearProgram,
    x0: &[f64],
    s: &ScpSettings,
    abandon: &dyn Fn(f64, f64) -> bool,
) -> ScpResult {
    let mut run = Run::new(p, x0, s);
    let status = loop {
        if let Some(status) = run.iterate(abandon) {
            break status;
        }
    };
    run.finish(status)
}

/// The state of one SCP run.
struct Run<'a, P> {
    p: &'a mut P,
    s: &'a ScpSettings,
    start: Instant,
    /// The iterate and its evaluation.
    x: Vec<f64>,
    ev: Eval,
    /// Objective magnitude at the start, which scales the penalties.
    scale: f64,
    mu: f64,
    mu_max: f64,
    trust: f64,
    /// The best feasible point so far: (x, objective, violation).
    best: Option<(Vec<f64>, f64, f64)>,
    conic_iterations: u32,
    iterations: usize,
    /// Once a subproblem without iterative refinement is troubled, the rest of the run refines.
    troubled: bool,
    /// The objective has settled with little violation left: a proximal term steadies the end.
    tail: bool,
    /// Convex models in a row that could not be solved.
    failures: usize,
}

impl<'a, P: NonlinearProgram> Run<'a, P> {
    fn new(p: &'a mut P, x0: &[f64], s: &'a ScpSettings) -> Self {
        let x = x0.to_vec();
        p.rescale(&x);
        let ev = evaluate(p, &x);
        let scale = ev.objective.abs().max(1.0);
        let mut run = Run {
            p,
            s,
            start: Instant::now(),
            x,
            ev,
            scale,
            mu: s.penalty_init * scale,
            mu_max: s.penalty_max * scale,
            trust: s.trust_init,
            best: None,
            conic_iterations: 0,
            iterations: 0,
            troubled: false,
            tail: false,
            failures: 0,
        };
        run.note_feasible();
        run
    }

    /// Keeps the iterate as the best feasible point when it is one and is cheaper.
    fn note_feasible(&mut self) {
        let ev = &self.ev;
        if ev.max_violation <= self.s.violation_tol && self.best.as_ref().is_none_or(|b| ev.objective < b.1) {
            self.best = Some((self.x.clone(), ev.objective, ev.max_violation));
        }
    }

    /// The convex solver's settings for the next model.
    fn conic_settings(&self) -> ConicSettings {
        let mut conic = model_settings(self.s, self.ev.max_violation);
        if self.troubled {
            conic.refinement_max_iter = conic.refinement_max_iter.max(REFINEMENT_AFTER_TROUBLE);
        }
        let left = self.s.time_limit_s - self.start.elapsed().as_secs_f64();
        conic.time_limit_s = conic.time_limit_s.min(left.max(1e-3));
        conic
    }

    /// One model solved and its step tried; the run's status when it ends here.
    fn iterate(&mut self, abandon: &dyn Fn(f64, f64) -> bool) -> Option<ScpStatus> {
        let s = self.s;
        if self.iterations >= s.max_iterations {
            return Some(ScpStatus::IterationLimit);
        }
        if self.start.elapsed().as_secs_f64() > s.time_limit_s {
            return Some(ScpStatus::TimeLimit);
        }
        let merit = self.ev.objective + self.mu * self.ev.total_violation;
        let prox = if self.tail { s.tail_proximal * self.scale } else { 0.0 };
        self.iterations += 1;
        let conic = self.conic_settings();
        let params = ModelParams { trust: self.trust, mu: self.mu, prox, settings: &conic };
        let Some(step) = solve_lazily(self.p, &self.x, &self.ev, &params, &mut self.iterations) else {
            self.troubled = true;
            self.failures += 1;
            self.trust *= s.trust_shrink;
            if self.best.is_some() && self.failures >= s.failures_with_feasible {
                return Some(ScpStatus::Stalled);
            }
            return (self.trust < s.trust_min).then_some(ScpStatus::SolverFailed);
        };
        self.failures = 0;
        self.conic_iterations += step.conic_iterations;
        self.troubled |= step.troubled;
        let predicted = merit - step.model;
        let round_done = if predicted <= s.improvement_tol * merit.abs().max(1.0) {
            true
        } else {
            match self.try_step(step, merit, predicted, &params, abandon) {
                Ok(done) => done,
                Err(status) => return Some(status),
            }
        };
        if round_done {
            self.end_round()
        } else {
            None
        }
    }

    /// Accepts or rejects `step` by the ratio of actual to predicted merit decrease (after a
    /// second-order correction when the ratio is poor). Ok(true): the round at this penalty
    /// is done; Err: the run ends.
    fn try_step(
        &mut self,
        step: Step,
        merit: f64,
        predicted: f64,
        params: &ModelParams,
        abandon: &dyn Fn(f64, f64) -> bool,
    ) -> Result<bool, ScpStatus> {
        let s = self.s;
        let mu = self.mu;
        let its = step.conic_iterations;
        let mut xn = step.x;
        let mut evn = evaluate(self.p, &xn);
        let mut actual = merit - (evn.objective + mu * evn.total_violation);
        if actual / predicted <= s.accept_ratio && s.second_order_correction {
            // Second-order correction: the same model with each row shifted to its true
            // value at the trial point pulls the step back onto curved constraints.
            let shifted = shift_rows(&self.ev, &evn, &self.x, &xn);
            self.iterations += 1;
            if let Some(c) = solve_lazily(self.p, &self.x, &shifted, params, &mut self.iterations) {
                self.conic_iterations += c.conic_iterations;
                self.troubled |= c.troubled;
                let xc = c.x;
                let evc = evaluate(self.p, &xc);
                let actual_c = merit - (evc.objective + mu * evc.total_violation);
                if actual_c > actual {
                    (xn, evn, actual) = (xc, evc, actual_c);
                }
            }
        }
        let ratio = actual / predicted;
        tracing::debug!(
            iteration = self.iterations,
            merit,
            predicted,
            actual,
            trust = self.trust,
            mu,
            objective = evn.objective,
            violation = evn.max_violation,
            conic_iterations = its,
            "scp step"
        );
        if ratio <= s.accept_ratio {
            self.trust *= s.trust_shrink;
            return Ok(self.trust < s.trust_min);
        }
        let change = (evn.objective - self.ev.objective).abs();
        self.x = xn;
        self.ev = evn;
        self.note_feasible();
        if ratio > s.grow_ratio {
            self.trust = (self.trust * s.trust_grow).min(s.trust_max);
        }
        if abandon(self.ev.objective, self.ev.max_violation) {
            return Err(ScpStatus::Abandoned);
        }
        // Feasible and the objective has settled: done (the penalty's share of the
        // predicted decrease is only the last bit of violation).
        let settled = change <= s.improvement_tol * self.ev.objective.abs().max(1.0);
        self.tail |= settled && self.ev.max_violation <= TAIL_BELOW;
        if self.ev.max_violation <= s.violation_tol && settled {
            self.p.rescale(&self.x);
            self.ev = evaluate(self.p, &self.x);
            if self.ev.max_violation <= s.violation_tol {
                return Err(ScpStatus::Converged);
            }
        }
        Ok(false)
    }

    /// The model sees no more progress at this penalty: stop if feasible (under scales
    /// re-chosen at x), else raise the penalty.
    fn end_round(&mut self) -> Option<ScpStatus> {
        let s = self.s;
        self.p.rescale(&self.x);
        self.ev = evaluate(self.p, &self.x);
        self.note_feasible();
        tracing::debug!(
            iteration = self.iterations,
            violation = self.ev.max_violation,
            mu = self.mu,
            "scp round ends"
        );
        if self.ev.max_violation <= s.violation_tol {
            return Some(ScpStatus::Converged);
        }
        if self.mu >= self.mu_max {
            return Some(ScpStatus::Infeasible);
        }
        self.mu = (self.mu * s.penalty_growth).min(self.mu_max);
        self.trust = self.trust.max(s.trust_init * 0.1);
        None
    }

    fn finish(self, status: ScpStatus) -> ScpResult {
        tracing::debug!(?status, iterations = self.iterations, "scp ends");
        let (x, objective, violation) = match (status, self.best) {
            (ScpStatus::Converged, _) | (_, None) => (self.x, self.ev.objective, self.ev.max_violation),
            (_, Some(b)) => b,
        };
        ScpResult {
            status,
            x,
            objective,
            violation,
            iterations: self.iterations,
            penalty: self.mu,
            conic_iterations: self.conic_iterations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min (x−2)² + (y−2)² s.t. x² + y² = 1 (nonconvex equality); optimum (1/√2, 1/√2).
    struct Circle;

    impl NonlinearProgram for Circle {
        fn num_vars(&self) -> usize {
            2
        }
        fn emit_convex(&self, prog: &mut ConicProgram, first: Var) {
            for j in 0..2 {
                prog.add_quadratic_cost(first + j, first + j, 2.0);
                prog.add_linear_cost(first + j, -4.0);
                prog.add_bounds(first + j, -5.0, 5.0);
            }
            prog.add_objective_offset(8.0);
        }
        fn objective(&self, x: &[f64]) -> f64 {
            (x[0] - 2.0).powi(2) + (x[1] - 2.0).powi(2)
        }
        fn linearize(&self, x: &[f64], rows: &mut Vec<LinearizedRow>) {
            rows.push(LinearizedRow {
                kind: RowKind::Eq,
                value: x[0] * x[0] + x[1] * x[1] - 1.0,
                grad: vec![(0, 2.0 * x[0]), (1, 2.0 * x[1])],
                conservative: false,
            });
        }
        fn trust_radii(&self, _x: &[f64]) -> Vec<(usize, f64)> {
            vec![(0, 1.0), (1, 1.0)]
        }
    }

    #[test]
    fn converges_to_the_known_optimum_of_a_nonconvex_problem() {
        let r = solve_scp(&mut Circle, &[-1.0, 0.3], &ScpSettings::default());
        assert_eq!(r.status, ScpStatus::Converged, "{r:?}");
        let opt = std::f64::consts::FRAC_1_SQRT_2;
        // Along the circle the objective is flat to second order: the point is found to
        // ~1e-4, its value to ~1e-8.
        assert!((r.x[0] - opt).abs() < 1e-3 && (r.x[1] - opt).abs() < 1e-3, "{:?}", r.x);
        let f_opt = 2.0 * (2.0 - opt).powi(2);
        assert!((r.objective - f_opt).abs() < 1e-6, "{} vs {f_opt}", r.objective);
        assert!(r.violation <= 1e-7);
    }

    #[test]
    fn models_far_from_feasibility_are_solved_loosely_and_near_it_exactly() {
        let s = ScpSettings::default();
        let tol = |v: f64| model_settings(&s, v).tol_feas;
        assert_eq!(tol(0.0), s.conic.tol_feas);
        assert_eq!(tol(1e-7), s.conic.tol_feas, "near feasibility the conic tolerance stays");
        assert!((tol(1e-4) - 1e-6).abs() < 1e-18);
        assert_eq!(tol(0.5), s.subproblem_tol_max);
        assert_eq!(tol(f64::INFINITY), s.conic.tol_feas, "no finite scale: exact");
        let exact = ScpSettings { subproblem_tol_per_violation: 0.0, ..s.clone() };
        assert_eq!(model_settings(&exact, 0.5).tol_feas, s.conic.tol_feas);
        // Inexact early models change neither the optimum nor the feasibility of the result.
        let (a, b) = (solve_scp(&mut Circle, &[-1.0, 0.3], &s), solve_scp(&mut Circle, &[-1.0, 0.3], &exact));
        assert_eq!((a.status, b.status), (ScpStatus::Converged, ScpStatus::Converged));
        assert!((a.objective - b.objective).abs() < 1e-7, "{} vs {}", a.objective, b.objective);
    }

    /// min x over [−10, 10], no nonconvex rows: flat but for its slope, like a settled tail.
    struct Slope;

    impl NonlinearProgram for Slope {
        fn num_vars(&self) -> usize {
            1
        }
        fn emit_convex(&self, prog: &mut ConicProgram, first: Var) {
            prog.add_linear_cost(first, 1.0);
            prog.add_bounds(first, -10.0, 10.0);
        }
        fn objective(&self, x: &[f64]) -> f64 {
            x[0]
        }
        fn linearize(&self, _x: &[f64], _rows: &mut Vec<LinearizedRow>) {}
        fn trust_radii(&self, _x: &[f64]) -> Vec<(usize, f64)> {
            Vec::new()
        }
        fn proximal_scales(&self, _x: &[f64]) -> Vec<(usize, f64)> {
            vec![(0, 2.0)]
        }
    }

    #[test]
    fn the_proximal_term_pulls_the_model_toward_the_iterate() {
        // min x + ρ·((x − x̄)/2)² has its minimum at x̄ − 2/ρ; without the term, at the bound.
        let (x, conic) = ([3.0], ScpSettings::default().conic);
        let ev = evaluate(&Slope, &x);
        let model = |prox| ModelParams { trust: 1.0, mu: 1.0, prox, settings: &conic };
        let with = solve_model(&Slope, &x, &ev, &model(0.5)).expect("solved");
        assert!((with.x[0] - (3.0 - 4.0)).abs() < 1e-6, "{:?}", with.x);
        let without = solve_model(&Slope, &x, &ev, &model(0.0)).expect("solved");
        assert!((without.x[0] + 10.0).abs() < 1e-6, "{:?}", without.x);
    }

    /// min −x s.t. x³ ≤ 8 with x ≥ 0 from far outside: the penalty must grow to reach x = 2.
    struct Cubic;

    impl NonlinearProgram for Cubic {
        fn num_vars(&self) -> usize {
            1
        }
        fn emit_convex(&self, prog: &mut ConicProgram, first: Var) {
            prog.add_linear_cost(first, -1.0);
            prog.add_bounds(first, 0.0, 100.0);
        }
        fn objective(&self, x: &[f64]) -> f64 {
            -x[0]
        }
        fn linearize(&self, x: &[f64], rows: &mut Vec<LinearizedRow>) {
            rows.push(LinearizedRow {
                kind: RowKind::Le,
                value: (x[0].powi(3) - 8.0) / 8.0,
                grad: vec![(0, 3.0 * x[0] * x[0] / 8.0)],
                conservative: false,
            });
        }
        fn trust_radii(&self, x: &[f64]) -> Vec<(usize, f64)> {
            vec![(0, x[0].abs().max(0.1))]
        }
    }

    #[test]
    fn an_infeasible_start_is_pulled_onto_the_constraint() {
        let r = solve_scp(&mut Cubic, &[9.0], &ScpSettings::default());
        assert_eq!(r.status, ScpStatus::Converged, "{r:?}");
        assert!((r.x[0] - 2.0).abs() < 1e-6, "{:?}", r.x);
    }

    /// The circle's problem, but every convex model carries a non-finite coefficient, so no
    /// model can be solved (the start is feasible: on the circle).
    struct Unsolvable;

    impl NonlinearProgram for Unsolvable {
        fn num_vars(&self) -> usize {
            Circle.num_vars()
        }
        fn emit_convex(&self, prog: &mut ConicProgram, first: Var) {
            Circle.emit_convex(prog, first);
            prog.add_linear_cost(first, f64::NAN);
        }
        fn objective(&self, x: &[f64]) -> f64 {
            Circle.objective(x)
        }
        fn linearize(&self, x: &[f64], rows: &mut Vec<LinearizedRow>) {
            Circle.linearize(x, rows);
        }
        fn trust_radii(&self, x: &[f64]) -> Vec<(usize, f64)> {
            Circle.trust_radii(x)
        }
    }

    #[test]
    fn a_feasible_run_stops_after_a_few_failed_models() {
        let start = [0.6, 0.8];
        let s = ScpSettings::default();
        let r = solve_scp(&mut Unsolvable, &start, &s);
        assert_eq!(r.status, ScpStatus::Stalled, "{r:?}");
        assert_eq!(r.iterations, s.failures_with_feasible, "{r:?}");
        assert_eq!(r.x, start.to_vec(), "the feasible start is returned");
        // Without the limit the trust region shrinks down to trust_min first.
        let all = ScpSettings { failures_with_feasible: usize::MAX, ..s.clone() };
        let r = solve_scp(&mut Unsolvable, &start, &all);
        let shrinks = (s.trust_min / s.trust_init).ln() / s.trust_shrink.ln();
        assert_eq!(r.iterations, shrinks.floor() as usize + 1, "{r:?}");
        // An infeasible start has no point to fall back on: the limit does not apply.
        let r = solve_scp(&mut Unsolvable, &[2.0, 0.0], &s);
        assert_eq!(r.status, ScpStatus::SolverFailed);
        assert!(r.iterations > s.failures_with_feasible, "{r:?}");
    }
}
