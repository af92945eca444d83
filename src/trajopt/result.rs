//! What a solve returns.

use super::check::CheckReport;
use super::trajectory::Trajectory;
use crate::conic::ConicStatus;
use std::fmt;

/// Overall outcome of a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStatus {
    /// A trajectory was found.
    Solved,
    /// No feasible trajectory (no path in the graph, or every candidate infeasible).
    Infeasible,
    /// The time limit ran out before a feasible trajectory was found.
    TimeLimit,
    /// The solver failed.
    Error,
}

impl PlanStatus {
    /// The name used in trajectory files.
    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStatus::Solved => "solved",
            PlanStatus::Infeasible => "infeasible",
            PlanStatus::TimeLimit => "time_limit",
            PlanStatus::Error => "error",
        }
    }
}

/// A region of the problem: `(subgraph index, region index)`.
pub type RegionRef = (usize, usize);

/// One rounded path and what its restriction gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Regions of its non-point segments, in order.
    pub path: Vec<RegionRef>,
    /// Cost of its trajectory, when solved.
    pub cost: Option<f64>,
    /// What became of it.
    pub status: CandidateStatus,
    /// More about it for people: for refined candidates, how the nonlinear solve went.
    pub detail: String,
    /// `(k, n)`: it belongs to stage k of n of a problem planned in stages (1-based).
    pub stage: Option<(usize, usize)>,
    /// Solve wall time, seconds.
    pub time_s: f64,
}

impl Candidate {
    /// A candidate of no stage and no detail.
    pub fn new(path: Vec<RegionRef>, cost: Option<f64>, status: CandidateStatus, time_s: f64) -> Self {
        Candidate { path, cost, status, detail: String::new(), stage: None, time_s }
    }

    /// The status line for people and trajectory files: status, detail, stage.
    pub fn describe(&self) -> String {
        let mut out = self.status.to_string();
        if !self.detail.is_empty() {
            out.push_str(&format!(" [{}]", self.detail));
        }
        if let Some((k, n)) = self.stage {
            out.push_str(&format!(" (stage {k} of {n})"));
        }
        out
    }
}

/// How a candidate's path was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathSource {
    /// Drawn by the rounding from the relaxation's flows.
    Rounded,
    /// The path guessed through the regions' centers, not drawn.
    Guessed,
    /// Found by local search from the best rounded path.
    LocalSearch {
        /// Neighbouring paths evaluated.
        evaluated: usize,
        /// Of them, skipped by their chord bounds.
        skipped: usize,
    },
}

/// What became of one candidate path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CandidateStatus {
    /// Its convex restriction is solved.
    Solved(PathSource),
    /// Its convex restriction has no solution.
    Infeasible,
    /// The conic solver ended without a solution, with this status.
    Failed(ConicStatus),
    /// Not solved: its chord bound (a lower bound on its cost) is above `upper`, the guessed
    /// path's convex cost.
    Pruned {
        /// The chord bound.
        chord_bound: f64,
        /// The cost it was compared with.
        upper: f64,
    },
    /// The outcome of its nonlinear refinement.
    Refined(RefineStatus),
}

/// The outcome of the nonlinear refinement of one candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RefineStatus {
    /// Feasible, and the method finished.
    Solved,
    /// Feasible, the best iterate when the time limit stopped the method.
    BestSoFar,
    /// Its rows are still violated by `violation` (scaled).
    Infeasible {
        /// Largest scaled violation.
        violation: f64,
    },
    /// Stopped early: its objective stayed more than `margin` above the best refined
    /// candidate's.
    Abandoned {
        /// Objective when stopped.
        objective: f64,
        /// SCP iterations made.
        iterations: usize,
        /// The relative margin.
        margin: f64,
    },
    /// Not refined: its convex cost is above `ratio` × the best convex cost `best`.
    Outranked {
        /// Its convex cost.
        convex_cost: f64,
        /// The ratio.
        ratio: f64,
        /// The best convex cost.
        best: f64,
    },
    /// Not refined: the time limit ran out first.
    OutOfTime,
    /// The refinement panicked (a bug; the plan goes on with the other candidates).
    Panicked,
}

impl fmt::Display for PathSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PathSource::Rounded => f.write_str("rounded"),
            PathSource::Guessed => f.write_str("the guessed path, not drawn"),
            PathSource::LocalSearch { evaluated, skipped } => write!(
                f,
                "local search, {evaluated} paths tried, {skipped} of them skipped by their chord bounds"
            ),
        }
    }
}

impl fmt::Display for CandidateStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CandidateStatus::Solved(PathSource::Rounded) => f.write_str("solved"),
            CandidateStatus::Solved(source) => write!(f, "solved ({source})"),
            CandidateStatus::Infeasible => f.write_str("infeasible"),
            CandidateStatus::Failed(s) => write!(f, "failed: {s}"),
            CandidateStatus::Pruned { chord_bound, upper } => write!(
                f,
                "pruned (chord bound {chord_bound:.4} above {upper:.4}, the guessed path's convex cost)"
            ),
            CandidateStatus::Refined(r) => r.fmt(f),
        }
    }
}

impl fmt::Display for RefineStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RefineStatus::Solved => f.write_str("solved (nonlinear)"),
            RefineStatus::BestSoFar => f.write_str("time_limit (nonlinear: best feasible so far)"),
            RefineStatus::Infeasible { violation } => {
                write!(f, "infeasible (nonlinear: violation {violation:.2e})")
            }
            RefineStatus::Abandoned { objective, iterations, margin } => write!(
                f,
                "abandoned (nonlinear: objective {objective:.4} after {iterations} SCP iterations, more than {:.0} % above the best refined candidate)",
                100.0 * margin
            ),
            RefineStatus::Outranked { convex_cost, ratio, best } => {
                write!(f, "not refined (convex cost {convex_cost:.4} above {ratio:.2} × the best, {best:.4})")
            }
            RefineStatus::OutOfTime => f.write_str("time_limit (not refined: solver.time_limit_s ran out first)"),
            RefineStatus::Panicked => f.write_str("failed (the refinement panicked)"),
        }
    }
}

impl fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Wall times, seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Everything from problem to checked trajectory (file I/O excluded).
    pub total: f64,
    /// Transcription into a graph of convex sets, including intersection tests.
    pub transcription: f64,
    /// Relaxation: build and solve.
    pub relaxation: f64,
    /// Rounding: path draws and all restriction solves.
    pub rounding: f64,
    /// Nonlinear refinement of the rounded paths (SCP), when asked for.
    pub nonlinear: f64,
    /// The independent check.
    pub check: f64,
}

/// Sizes, for reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GraphStats {
    /// Vertices of the graph of convex sets (regions and dummies).
    pub vertices: usize,
    /// Edges before preprocessing.
    pub edges: usize,
    /// Edges that lie on some source–target walk.
    pub active_edges: usize,
    /// Relaxation program: variables.
    pub conic_vars: usize,
    /// Relaxation program: constraint rows.
    pub conic_rows: usize,
    /// Relaxation program: second-order cones.
    pub conic_socs: usize,
    /// Interior-point iterations of the relaxation.
    pub relaxation_iterations: u32,
    /// Clarabel's time for the relaxation, seconds.
    pub relaxation_solver_s: f64,
    /// Time to build the relaxation's conic program, seconds.
    pub relaxation_build_s: f64,
    /// Clarabel's time for all restrictions together (they run in parallel), seconds.
    pub restriction_solver_s: f64,
    /// Time to draw and rank the rounded paths, seconds.
    pub rounding_draw_s: f64,
    /// SCP iterations (convex solves) over all refined candidates.
    pub scp_iterations: usize,
    /// Whether the restriction of a path guessed beside the relaxation was one of the
    /// rounded paths, and so was not solved again (for convex plans this depends on thread
    /// timing: whether the spare core got to it before the rounding).
    pub guess_reused: bool,
    /// How many of the rounded paths' restrictions were started before the rounding, on a
    /// spare core beside the relaxation, and so not solved again (depends on thread timing).
    pub restrictions_reused: usize,
    /// Rounded paths not solved because their chord bound is above the guessed path's
    /// cost (convex plans).
    pub paths_pruned: usize,
}

/// The result of planning.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// Outcome.
    pub status: PlanStatus,
    /// Why, when not solved.
    pub error: Option<String>,
    /// The trajectory, when solved.
    pub trajectory: Option<Trajectory>,
    /// Its cost.
    pub cost: Option<f64>,
    /// Lower bound from the relaxation.
    pub relaxation_cost: Option<f64>,
    /// Regions of the chosen path's non-point segments.
    pub path: Vec<RegionRef>,
    /// Every candidate tried.
    pub candidates: Vec<Candidate>,
    /// Wall times.
    pub timing: Timing,
    /// Sizes.
    pub stats: GraphStats,
    /// The independent checker's verdict on the trajectory.
    pub check: Option<CheckReport>,
}

impl PlanResult {
    /// A result carrying only a failure.
    pub fn failure(status: PlanStatus, error: impl Into<String>) -> Self {
        Self {
            status,
            error: Some(error.into()),
            trajectory: None,
            cost: None,
            relaxation_cost: None,
            path: Vec::new(),
            candidates: Vec::new(),
            timing: Timing::default(),
            stats: GraphStats::default(),
            check: None,
        }
    }
}
