//! What a solve returns.

use super::check::CheckReport;
use super::trajectory::Trajectory;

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
    /// `"solved"`, `"infeasible"`, `"failed"`, ….
    pub status: String,
    /// Solve wall time, seconds.
    pub time_s: f64,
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
