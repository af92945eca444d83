//! Nonlinear refinement of one rounded path (NGCS, thesis 3.1-3.2): the path's trajectory
//! program with the exact constraints, solved by SCP from the convex restriction.
//!
//! The convex part is exact and shared with the restriction: control points in regions,
//! duration bounds, exact velocity bounds, C0, subspaces, zero derivatives, joint velocity
//! bounds and every cost. The surrogates (eq. 3.10, 3.14) are replaced by the true
//! derivative bounds and continuity ([`terms`](super::rows::terms)), and obstacles the
//! regions don't know add minimum-distance rows at sample points.

use super::constraints as cons;
use super::costs::segment_costs;
use super::layout::Layout;
use super::problem::Problem;
use super::result::RefineStatus;
use super::rows::{
    ContinuityTerm, DerivativeBoundTerm, DistanceModel, DistanceSample, DistanceTerm, PointObstacles,
    TaskTerm,
};
use super::transcribe::{Transcription, VertexKind};
use crate::conic::{ConicProgram, ConicSettings, Var};
use crate::gcs::restriction::LAZY_TOL;
use crate::gcs::{AffineExpr, ConeType, Constraint, Cost, Emitter, VertexId};
use crate::geometry::{estimate_extent, ConvexSet};
use crate::nonlinear::{
    solve_scp_with, LinearizedRow, NonlinearProgram, RowKind, ScpResult, ScpSettings, ScpStatus,
};

/// H-polytope regions with at least this many faces have their rows added lazily
/// ([`LARGE_REGION_FACES`]).
pub use super::transcribe::LARGE_REGION_FACES as LAZY_REGION_FACES;

/// Distance samples per segment when the problem gives no `sample_step`.
pub const DEFAULT_DISTANCE_SAMPLES: usize = 16;

/// The trajectory program on a fixed vertex path.
pub struct PathProgram<'m> {
    n_vars: usize,
    /// First variable of each path vertex.
    pub offsets: Vec<usize>,
    constraints: Vec<Constraint>,
    /// Rows `e(x) ≥ 0` added lazily (when a model solution violates them or the warm start
    /// nearly meets them): those of H-polytope regions with many faces, and velocity bounds.
    lazy_rows: Vec<AffineExpr>,
    lazy_active: Vec<bool>,
    costs: Vec<Cost>,
    durations: Vec<usize>,
    /// Per coordinate: the span of the warm start's control points (trust-region scale).
    span: Vec<f64>,
    /// Control-point variables: (index, coordinate).
    points: Vec<(usize, usize)>,
    bounds: Vec<DerivativeBoundTerm>,
    continuity: Vec<ContinuityTerm>,
    distance: Vec<DistanceTerm>,
    /// Samples added by [`Self::add_dense_distance_samples`] (or carried over), by segment.
    dense_added: Vec<(Layout, f64)>,
    model: Option<&'m dyn DistanceModel>,
    min_distance: f64,
    /// Task-space constraints of the robot, if any.
    tasks: Vec<TaskTerm>,
    robot: Option<&'m super::robot_setup::RobotSetup>,
}

/// Number of distance samples on a segment in `region` (thesis Algorithm 1: the region's
/// extent over the sample step), at least 2 intervals.
pub(crate) fn sample_count(region: &ConvexSet, step: Option<f64>) -> usize {
    let Some(step) = step.filter(|s| *s > 0.0) else {
        return DEFAULT_DISTANCE_SAMPLES;
    };
    let extent = match region {
        ConvexSet::Point(_) => 0.0,
        ConvexSet::Box(b) => (&b.ub - &b.lb).norm(),
        ConvexSet::HPolytope(h) => estimate_extent(h, 16, 0).unwrap_or(0.0),
    };
    ((extent / step).ceil() as usize).clamp(2, 1000)
}

impl<'m> PathProgram<'m> {
    /// The program of `problem` on the vertex path `vertices` of `tr`; `model` supplies
    /// distances for minimum-distance rows (none: no such rows).
    pub fn new(
        problem: &'m Problem,
        tr: &Transcription,
        vertices: &[VertexId],
        model: Option<&'m dyn DistanceModel>,
    ) -> Self {
        let mut offsets = Vec::with_capacity(vertices.len());
        let mut n_vars = 0;
        for &v in vertices {
            offsets.push(n_vars);
            n_vars += tr.layouts[v].dim();
        }
        let mut p = PathProgram {
            n_vars,
            offsets: offsets.clone(),
            constraints: Vec::new(),
            lazy_rows: Vec::new(),
            lazy_active: Vec::new(),
            costs: Vec::new(),
            durations: Vec::new(),
            span: vec![0.0; problem.dimension],
            points: Vec::new(),
            bounds: Vec::new(),
            continuity: Vec::new(),
            distance: Vec::new(),
            dense_added: Vec::new(),
            model,
            min_distance: problem.min_distance,
            tasks: Vec::new(),
            robot: problem.robot.as_deref(),
        };
        if let Some(robot) = &problem.robot {
            p.min_distance = robot.min_distance.unwrap_or(p.min_distance);
        }
        let place = |k: usize| tr.layouts[vertices[k]].shifted(offsets[k]);
        let region_of = |k: usize| match tr.kinds[vertices[k]] {
            VertexKind::Region { subgraph, region } => Some((subgraph, region)),
            VertexKind::Dummy => None,
        };
        for k in 0..vertices.len() {
            if let Some((gi, ri)) = region_of(k) {
                p.add_segment(problem, place(k), gi, ri);
            }
        }
        for k in 1..vertices.len() {
            if let (Some((gu, _)), Some((gv, _))) = (region_of(k - 1), region_of(k)) {
                p.add_joint(problem, (place(k - 1), gu), (place(k), gv));
            }
        }
        p
    }

    /// The rows and costs of one segment, with variables `l`, in region `ri` of subgraph `gi`.
    fn add_segment(&mut self, problem: &Problem, l: Layout, gi: usize, ri: usize) {
        let g = &problem.subgraphs[gi];
        let region = &g.regions[ri];
        let many = matches!(region, ConvexSet::HPolytope(h) if h.num_faces() >= LAZY_REGION_FACES);
        if let Some(robot) = &problem.robot {
            for (ti, t) in robot.tasks.iter().enumerate().filter(|(_, t)| t.subgraph == gi) {
                self.tasks.extend(t.s.iter().map(|&s| TaskTerm { seg: l, s, task: ti }));
            }
            if robot.released.contains(&gi) {
                return; // the point is free: its task constraints hold instead
            }
        }
        for c in cons::control_points_in_region(&l, region) {
            if many && c.cone == ConeType::Nonneg {
                self.lazy_rows.extend(c.rows);
            } else {
                self.constraints.push(c);
            }
        }
        if !l.has_h() {
            return;
        }
        self.durations.push(l.h());
        for c in 0..=l.order {
            self.points.extend((0..l.n).map(|j| (l.r(c, j), j)));
        }
        self.constraints.push(cons::duration_bounds(&l, g.h_min, g.h_max));
        if let Some(v) = &g.velocity_bounds {
            // Lazy, like the rows of large regions: most are far from active.
            self.lazy_rows.extend(cons::velocity_bounds(&l, v).rows);
        }
        self.costs.extend(segment_costs(&l, &g.costs));
        for d in &g.derivative_bounds {
            self.bounds.push(DerivativeBoundTerm::new(l, d.order, d.bounds.clone()));
        }
        if self.model.is_some() {
            let m = sample_count(region, problem.sample_step);
            self.distance.extend((0..=m).map(|i| DistanceTerm::new(l, i as f64 / m as f64)));
        }
    }

    /// The rows of the joint between segment `u` (of subgraph `gu`) and the next, `v` (of
    /// `gv`): C0, the connection's subspace, zero derivatives and velocity bounds, and exact
    /// continuity above the orders that are zero on both sides.
    fn add_joint(&mut self, problem: &Problem, (u, gu): (Layout, usize), (v, gv): (Layout, usize)) {
        self.constraints.push(cons::position_continuity(&u, &v));
        let (order, zero) = if gu == gv {
            (problem.subgraphs[gu].continuity_order, 0)
        } else {
            let Some(c) = problem.connections.iter().find(|c| c.from == gu && c.to == gv) else {
                return;
            };
            if let Some(s) = &c.subspace {
                self.constraints.extend(cons::point_in_set(s, |j| u.endpoint(true, j)));
            }
            for (l, at_end) in [(&u, true), (&v, false)] {
                if l.has_h() {
                    self.constraints.extend(cons::zero_derivatives(l, at_end, c.zero_derivatives));
                    if let Some(b) = &c.velocity_bounds {
                        self.constraints.push(cons::endpoint_velocity_bounds(l, at_end, b));
                    }
                }
            }
            (c.continuity_order, c.zero_derivatives)
        };
        let top = order.min(u.order).min(v.order);
        self.continuity.extend((zero + 1..=top).map(|n| ContinuityTerm::new(u, v, n)));
    }

    /// Activates the lazy region rows that `x` violates or nearly meets (within 2 % of the
    /// trajectory's span).
    pub fn activate_near(&mut self, x: &[f64]) {
        let margin = 0.02 * self.span.iter().copied().fold(0.0, f64::max);
        for (r, a) in self.lazy_rows.iter().zip(self.lazy_active.iter_mut()) {
            *a = *a || r.eval(x) < margin;
        }
    }

    /// Sets the trust-region scale of control points from the spread of `x`'s.
    pub fn set_span(&mut self, x: &[f64]) {
        let n = self.span.len();
        let (mut lo, mut hi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
        for &(i, j) in &self.points {
            lo[j] = lo[j].min(x[i]);
            hi[j] = hi[j].max(x[i]);
        }
        let top = (0..n).map(|j| hi[j] - lo[j]).filter(|d| d.is_finite()).fold(0.0, f64::max);
        // A coordinate that the warm start leaves constant may still have to move (around an
        // obstacle): at least 3 % of the widest span, small enough that the steps of a
        // minimum-distance run do not oscillate.
        self.span = (0..n).map(|j| (hi[j] - lo[j]).max(0.03 * top).max(1e-9)).collect();
    }

    /// Robots only: checks the clearance of `x` every `check_dt` s along each segment and adds
    /// a distance sample at the worst point of every stretch where it is below
    /// `dense_fraction · min_distance` (the rounding's samples alone can let the robot touch an
    /// obstacle between them). Returns the number of samples added.
    pub fn add_dense_distance_samples(&mut self, x: &[f64]) -> usize {
        let Some(robot) = self.robot else { return 0 };
        let Some(d_min) = robot.min_distance else { return 0 };
        let mut segments: Vec<Layout> = self.distance.iter().map(|t| t.seg).collect();
        segments.dedup();
        let mut added = Vec::new();
        for l in segments {
            let n = ((x[l.h()] / robot.check_dt_s).ceil() as usize).clamp(2, 100_000);
            let mut worst: Option<(f64, f64)> = None; // (distance, s) in the current stretch
            for i in 0..=n {
                let s = i as f64 / n as f64;
                let q = DistanceTerm::new(l, s).point(x);
                let d = robot.clearance(q.as_slice()).unwrap_or(f64::INFINITY);
                if d < robot.dense_fraction * d_min {
                    worst = Some(worst.map_or((d, s), |w| if d < w.0 { (d, s) } else { w }));
                } else if let Some((_, s_worst)) = worst.take() {
                    added.push(DistanceTerm::new(l, s_worst));
                }
            }
            if let Some((_, s_worst)) = worst {
                added.push(DistanceTerm::new(l, s_worst));
            }
        }
        let count = added.len();
        self.dense_added.extend(added.iter().map(|t| (t.seg, t.s)));
        self.distance.extend(added);
        count
    }

    /// Adds distance samples `(segment, s)` found by an earlier run on the same path.
    pub fn add_distance_samples(&mut self, samples: &[(Layout, f64)]) {
        self.dense_added.extend_from_slice(samples);
        self.distance.extend(samples.iter().map(|&(l, s)| DistanceTerm::new(l, s)));
    }

    /// Stretches every duration of `x` by one factor α ≥ 1, the smallest that satisfies
    /// every derivative bound (q⁽ᴺ⁾ scales by α⁻ᴺ; zero derivatives, positions and the
    /// relative size of continuity gaps are unchanged), capped by the duration bounds.
    pub fn stretch_to_bounds(&self, x: &mut [f64], h_max: f64) {
        let mut alpha: f64 = 1.0;
        for t in &self.bounds {
            let (l, n) = (&t.seg, t.order);
            if n > l.order {
                continue;
            }
            let h = x[l.h()];
            for i in 0..=l.order - n {
                for j in 0..l.n {
                    let e = l.derivative_cp(n, i, j, 1.0).eval(x) / h.powi(n as i32);
                    let (lb, ub) = (t.bounds.lb[j], t.bounds.ub[j]);
                    let ratio = if e > 0.0 && ub > 0.0 {
                        e / ub
                    } else if e < 0.0 && lb < 0.0 {
                        e / lb
                    } else {
                        1.0
                    };
                    alpha = alpha.max(ratio.powf(1.0 / n as f64));
                }
            }
        }
        let h_top = self.durations.iter().map(|&i| x[i]).fold(0.0, f64::max);
        if h_top > 0.0 {
            alpha = alpha.min((h_max / h_top).max(1.0));
        }
        if alpha.is_finite() && alpha > 1.0 {
            for &i in &self.durations {
                x[i] *= alpha;
            }
        }
    }
}

/// The families of nonconvex rows of a path program, in the order they are linearized.
const FAMILIES: [&str; 4] = ["derivative bounds", "continuity", "distance", "task space"];

impl PathProgram<'_> {
    /// Appends the linearized rows at `x` of family `k` of [`FAMILIES`].
    fn linearize_family(&self, k: usize, x: &[f64], rows: &mut Vec<LinearizedRow>) {
        match k {
            0 => self.bounds.iter().for_each(|t| t.linearize(x, rows)),
            1 => self.continuity.iter().for_each(|t| t.linearize(x, rows)),
            2 => {
                if let Some(model) = self.model {
                    let mut buf: Vec<DistanceSample> = Vec::new();
                    for t in &self.distance {
                        t.linearize(x, model, self.min_distance, &mut buf, rows);
                    }
                }
            }
            _ => {
                if let Some(robot) = self.robot {
                    self.tasks.iter().for_each(|t| t.linearize(x, robot, rows));
                }
            }
        }
    }

    /// The largest row violation at `x` of each of [`FAMILIES`], for diagnostics.
    fn worst_by_family(&self, x: &[f64]) -> Vec<(&'static str, f64)> {
        let mut rows = Vec::new();
        (0..FAMILIES.len())
            .map(|k| {
                rows.clear();
                self.linearize_family(k, x, &mut rows);
                (FAMILIES[k], rows.iter().map(LinearizedRow::violation).fold(0.0, f64::max))
            })
            .collect()
    }
}

impl NonlinearProgram for PathProgram<'_> {
    fn num_vars(&self) -> usize {
        self.n_vars
    }

    fn emit_convex(&self, prog: &mut ConicProgram, first: Var) {
        let map = |i: usize| first + i;
        let mut em = Emitter::new(prog);
        for c in &self.constraints {
            em.constraint(c, &map, None);
        }
        let mut terms = Vec::new();
        for (r, _) in self.lazy_rows.iter().zip(&self.lazy_active).filter(|(_, a)| **a) {
            terms.clear();
            terms.extend(r.terms.iter().map(|&(i, c)| (first + i, c)));
            em.prog.add_ge0(&terms, r.constant);
        }
        for c in &self.costs {
            em.cost(c, &map, None);
        }
    }

    fn objective(&self, x: &[f64]) -> f64 {
        self.costs.iter().map(|c| c.eval(x)).sum()
    }

    fn linearize(&self, x: &[f64], rows: &mut Vec<LinearizedRow>) {
        for k in 0..FAMILIES.len() {
            self.linearize_family(k, x, rows);
        }
    }

    fn trust_radii(&self, x: &[f64]) -> Vec<(usize, f64)> {
        let h = self.durations.iter().map(|&i| (i, x[i].abs().max(1e-9)));
        if self.distance.is_empty() && self.tasks.is_empty() {
            // Every other row is linear in r at fixed h, or bilinear (continuity), where the
            // duration step alone bounds the model error.
            return h.collect();
        }
        h.chain(self.points.iter().map(|&(i, j)| (i, self.span[j]))).collect()
    }

    fn add_violated(&mut self, x: &[f64]) -> bool {
        let mut added = false;
        for (r, a) in self.lazy_rows.iter().zip(self.lazy_active.iter_mut()) {
            if !*a && r.eval(x) < -LAZY_TOL {
                *a = true;
                added = true;
            }
        }
        added
    }

    fn rescale(&mut self, x: &[f64]) {
        self.bounds.iter_mut().for_each(|t| t.rescale(x));
        self.continuity.iter_mut().for_each(|t| t.rescale(x));
    }

    /// The control points, at the spans of their coordinates (no proximal term on the
    /// durations, which would only slow the convergence).
    fn proximal_scales(&self, _x: &[f64]) -> Vec<(usize, f64)> {
        self.points.iter().map(|&(i, j)| (i, self.span[j])).collect()
    }
}

/// The heuristics of the nonlinear refinement: every candidate is refined with `scp` (loose
/// tolerances, to rank the candidates), then the best one again from its result with
/// `tighten` (tight tolerances, for the final digits). Only the two tolerances come from
/// [`PlannerSettings`](super::PlannerSettings); the rest are fixed choices.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineSettings {
    /// The SCP of every candidate: violation and improvement tolerances 1e-4 and at most 25
    /// iterations, because the polish step makes the result exact and the best candidate is
    /// tightened afterwards; a tail proximal weight of 0.1 steadies the last iterations.
    pub scp: ScpSettings,
    /// The SCP of the best candidate: tolerances 1e-6 and at most 120 iterations, enough to
    /// settle the last digits from a nearly converged start (None: skip).
    pub tighten: Option<ScpSettings>,
    /// Largest accepted violation of a bound or distance row, in its scaled units.
    pub violation_tol: f64,
    /// Largest accepted continuity row (a C^k jump relative to `max(1, |q⁽ᴺ⁾|)`, the checker's
    /// measure). Only reached when the polish at fixed durations fails; polished results are
    /// continuous to solver precision.
    pub continuity_tol: f64,
    /// Wall-clock budget, seconds (default: none).
    pub time_limit_s: f64,
    /// Only candidates whose convex-restriction cost is at most this times the best one's are
    /// refined, and the guessed path (1.25); the others only if none of those is feasible.
    /// The winner's convex cost is rarely far above the best one's, and each refinement costs
    /// far more than a restriction.
    pub candidate_cost_ratio: f64,
    /// The candidates refined first and never abandoned: this many cheapest by convex cost
    /// (2), and the guessed path; the likely winners.
    pub leads: usize,
    /// A candidate's SCP stops once it is nearly feasible (violation ≤ `abandon_violation`)
    /// with an objective more than this fraction above the best lead (0.02). A heuristic, not a
    /// bound: a nearly feasible iterate can still fall in cost, so a winner that is not a lead
    /// could be lost; the leads are never abandoned for this reason.
    pub abandon_margin: f64,
    /// Largest scaled violation at which a candidate may be abandoned (0.1): losing candidates
    /// hover below it for many iterations without catching up.
    pub abandon_violation: f64,
    /// Initial trust size of the SCP runs after distance samples were added between the
    /// default ones (None: `scp.trust_init`). The new rows sit where the converged trajectory
    /// dips a little between samples, so small steps fix them; a full-size first step is
    /// mostly rejected.
    pub dense_trust_init: Option<f64>,
}

impl Default for RefineSettings {
    fn default() -> Self {
        let mut scp = ScpSettings {
            violation_tol: 1e-4,
            improvement_tol: 1e-4,
            max_iterations: 25,
            tail_proximal: 0.1,
            ..ScpSettings::default()
        };
        let t = 1e-8;
        (scp.conic.tol_gap_abs, scp.conic.tol_gap_rel, scp.conic.tol_feas) = (t, t, t);
        let tighten =
            ScpSettings { violation_tol: 1e-6, improvement_tol: 1e-6, max_iterations: 120, ..scp.clone() };
        Self {
            scp,
            tighten: Some(tighten),
            violation_tol: 1e-6,
            continuity_tol: 5e-5,
            time_limit_s: f64::INFINITY,
            candidate_cost_ratio: 1.25,
            leads: 2,
            abandon_margin: 0.02,
            abandon_violation: 0.1,
            dense_trust_init: None,
        }
    }
}

/// Outcome of refining one candidate.
#[derive(Debug, Clone)]
pub struct Refined {
    /// True when every constraint holds within `violation_tol` at `values`.
    pub feasible: bool,
    /// True when the method finished (not cut short by the time limit).
    pub finished: bool,
    /// Cost of the result.
    pub objective: f64,
    /// Largest scaled violation of a nonconvex row.
    pub violation: f64,
    /// Vertex values, per path vertex.
    pub values: Vec<Vec<f64>>,
    /// Convex solves made.
    pub solves: usize,
    /// What happened.
    pub status: RefineStatus,
    /// How the nonlinear solve went, for people.
    pub detail: String,
    /// Wall time, seconds.
    pub time_s: f64,
    /// Distance samples added between the default ones (segment, s): a later run on the same
    /// path starts with them instead of finding them again.
    pub dense: Vec<(Layout, f64)>,
}

/// Makes `x` feasible to solver precision: durations stretched by `1 + ε`, then the control
/// points re-solved at those durations with every constraint exact (at fixed h each row is
/// linear in r: distance rows are linearized at `x`, conservatively for convex models).
/// Tries ε = 0, 1e-7, 1e-6, …, 1e-2 and returns the first feasible result.
fn polish(
    prog: &mut PathProgram,
    x: &[f64],
    conic: &ConicSettings,
    deadline: Option<std::time::Instant>,
) -> Option<Vec<f64>> {
    for (k, eps) in [0.0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2].into_iter().enumerate() {
        if k > 0 && deadline.is_some_and(|d| std::time::Instant::now() > d) {
            return None;
        }
        let mut xbar = x.to_vec();
        for &i in &prog.durations {
            xbar[i] *= 1.0 + eps;
        }
        prog.rescale(&xbar);
        let mut rows = Vec::new();
        prog.linearize(&xbar, &mut rows);
        let mut cp = ConicProgram::new();
        let first = cp.add_vars(prog.n_vars);
        prog.emit_convex(&mut cp, first);
        let mut terms = Vec::new();
        for r in &rows {
            r.add_hard(&mut cp, &xbar, first, &mut terms);
        }
        for &i in &prog.durations {
            cp.add_eq(&[(first + i, 1.0)], -xbar[i]);
        }
        let sol = cp.solve(conic);
        if sol.is_solved() {
            let x = sol.x[first..first + prog.n_vars].to_vec();
            if prog.add_violated(&x) {
                // Lazy region rows were missing: solve this ε again with them.
                return polish(prog, &x, conic, deadline);
            }
            return Some(x);
        }
    }
    None
}

impl Refined {
    /// A candidate that was not refined.
    pub(crate) fn skipped(status: RefineStatus) -> Self {
        Refined {
            feasible: false,
            finished: true,
            objective: f64::INFINITY,
            violation: f64::INFINITY,
            values: Vec::new(),
            solves: 0,
            status,
            detail: String::new(),
            time_s: 0.0,
            dense: Vec::new(),
        }
    }
}

/// Largest violation at `x` of a nonconvex row (scaled) or a lazy region row (absolute).
fn max_violation(prog: &mut PathProgram, x: &[f64]) -> f64 {
    let (eq, le) = violations(prog, x);
    eq.max(le)
}

/// Largest violations at `x`: of continuity rows, and of bound, distance and region rows.
fn violations(prog: &mut PathProgram, x: &[f64]) -> (f64, f64) {
    prog.rescale(x);
    let mut rows = Vec::new();
    prog.linearize(x, &mut rows);
    let lazy = prog.lazy_rows.iter().map(|r| (-r.eval(x)).max(0.0)).fold(0.0, f64::max);
    let worst = |kind| rows.iter().filter(|r| r.kind == kind).map(|r| r.violation()).fold(0.0, f64::max);
    (worst(RowKind::Eq), worst(RowKind::Le).max(lazy))
}

/// An SCP run that ends with its largest scaled violation at or below this is not polished:
/// the polish's own convex solve reaches about this precision, so it would be a solve for
/// nothing. After a tightening the violation is usually there already, and the polish would be
/// the plan's last solve.
const POLISHED: f64 = 1e-8;

/// A candidate within this violation of its rows may still reach feasibility with the
/// longer `tighten` run.
pub const NEARLY_FEASIBLE: f64 = 1e-3;

/// The problem's obstacles as a point-robot distance model (none without obstacles).
pub fn point_obstacles(problem: &Problem) -> Option<PointObstacles> {
    (!problem.obstacles.is_empty()).then(|| PointObstacles::new(&problem.obstacles))
}

/// What every refinement of one problem shares: the problem, its graph, the distance model.
#[derive(Clone, Copy)]
pub struct RefineContext<'a> {
    /// The problem.
    pub problem: &'a Problem,
    /// Its transcription.
    pub tr: &'a Transcription,
    /// Distances for minimum-distance rows (none: no such rows).
    pub model: Option<&'a dyn DistanceModel>,
}

impl<'a> RefineContext<'a> {
    /// The context of `problem`: its robot's distances when the robot has a `min_distance`,
    /// else the point obstacles `obstacles` (made by [`point_obstacles`]).
    pub fn new(problem: &'a Problem, tr: &'a Transcription, obstacles: &'a Option<PointObstacles>) -> Self {
        let model = match &problem.robot {
            Some(r) if r.min_distance.is_some() => Some(r.as_ref() as &dyn DistanceModel),
            _ => obstacles.as_ref().map(|m| m as &dyn DistanceModel),
        };
        RefineContext { problem, tr, model }
    }
}

/// Refines the path `vertices` from the vertex values `warm` (e.g. its convex restriction).
pub fn refine_path(
    ctx: &RefineContext,
    vertices: &[VertexId],
    warm: &[Vec<f64>],
    settings: &RefineSettings,
    scp: &ScpSettings,
    dense: &[(Layout, f64)],
    abandon: &dyn Fn(f64, f64) -> bool,
) -> Refined {
    let (problem, tr, model) = (ctx.problem, ctx.tr, ctx.model);
    let _span = tracing::debug_span!("refine", vertices = vertices.len(), tol = scp.violation_tol).entered();
    let start = std::time::Instant::now();
    let deadline = settings
        .time_limit_s
        .is_finite()
        .then(|| start + std::time::Duration::from_secs_f64(settings.time_limit_s.max(0.0)));
    if deadline.is_some_and(|d| std::time::Instant::now() > d) {
        let mut r = Refined::skipped(RefineStatus::OutOfTime);
        r.finished = false;
        return r;
    }
    let mut prog = PathProgram::new(problem, tr, vertices, model);
    prog.add_distance_samples(dense);
    let mut x0: Vec<f64> = warm.iter().flatten().copied().collect();
    let h_max =
        problem.subgraphs.iter().filter(|g| g.order > 0).map(|g| g.h_max).fold(f64::INFINITY, f64::min);
    prog.stretch_to_bounds(&mut x0, h_max);
    prog.set_span(&x0);
    prog.lazy_active = vec![false; prog.lazy_rows.len()];
    prog.activate_near(&x0);
    let mut scp = scp.clone();
    scp.time_limit_s = scp.time_limit_s.min(settings.time_limit_s);
    let r = scp_with_dense_samples(&mut prog, &x0, &scp, settings.dense_trust_init, abandon);
    if r.status == ScpStatus::Abandoned {
        let mut out = Refined::skipped(RefineStatus::Abandoned {
            objective: r.objective,
            iterations: r.iterations,
            margin: settings.abandon_margin,
        });
        out.solves = r.iterations;
        out.time_s = start.elapsed().as_secs_f64();
        return out;
    }
    let finished = r.status != ScpStatus::TimeLimit;
    let mut what = format!("SCP {:?}", r.status);
    let mut x = r.x;
    let mut solves = r.iterations;
    let before = max_violation(&mut prog, &x);
    if x.iter().all(|v| v.is_finite()) && before > POLISHED {
        solves += 1;
        match polish(&mut prog, &x, &scp.conic, deadline) {
            Some(p) if max_violation(&mut prog, &p) <= before => {
                x = p;
                what.push_str(", polished");
            }
            _ => what.push_str(", polish failed"),
        }
    }
    let values = (vertices.iter().enumerate())
        .map(|(k, &v)| x[prog.offsets[k]..prog.offsets[k] + tr.layouts[v].dim()].to_vec())
        .collect();
    let out = verdict(&mut prog, &x, settings, finished);
    if !out.feasible {
        tracing::debug!(worst = ?prog.worst_by_family(&x), "refinement infeasible");
    }
    Refined {
        values,
        solves,
        detail: format!("{what}, {solves} convex solves"),
        time_s: start.elapsed().as_secs_f64(),
        ..out
    }
}

/// SCP from `x0`, then again from its result with denser distance samples where the robot
/// comes too close between samples (at most 3 rounds, from trust size `dense_trust`).
fn scp_with_dense_samples(
    prog: &mut PathProgram,
    x0: &[f64],
    scp: &ScpSettings,
    dense_trust: Option<f64>,
    abandon: &dyn Fn(f64, f64) -> bool,
) -> ScpResult {
    let mut r = solve_scp_with(prog, x0, scp, abandon);
    let dense = ScpSettings { trust_init: dense_trust.unwrap_or(scp.trust_init), ..scp.clone() };
    for _ in 0..3 {
        if matches!(r.status, ScpStatus::Abandoned | ScpStatus::TimeLimit)
            || !r.x.iter().all(|v| v.is_finite())
        {
            break;
        }
        if prog.add_dense_distance_samples(&r.x) == 0 {
            break;
        }
        let (from, done) = (r.x.clone(), r.iterations);
        r = solve_scp_with(prog, &from, &dense, abandon);
        r.iterations += done;
    }
    r
}

/// Whether `x` is feasible (every row within the tolerances), its objective and violation;
/// the caller fills in the values, counts and times.
fn verdict(prog: &mut PathProgram, x: &[f64], settings: &RefineSettings, finished: bool) -> Refined {
    let (eq, le) = violations(prog, x);
    let violation = eq.max(le);
    let feasible =
        le <= settings.violation_tol && eq <= settings.continuity_tol && x.iter().all(|v| v.is_finite());
    let objective = prog.objective(x);
    let status = match (feasible, finished) {
        (true, true) => RefineStatus::Solved,
        (true, false) => RefineStatus::BestSoFar,
        (false, _) => RefineStatus::Infeasible { violation },
    };
    Refined {
        feasible,
        finished,
        objective,
        violation,
        values: Vec::new(),
        solves: 0,
        status,
        detail: String::new(),
        time_s: 0.0,
        dense: prog.dense_added.clone(),
    }
}
