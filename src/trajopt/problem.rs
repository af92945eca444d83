//! The trajectory-optimization problem: subgraphs of convex regions joined by connections,
//! in the vocabulary of Drake's `GcsTrajectoryOptimization`.

use crate::geometry::ConvexSet;
use nalgebra::DVector;

/// Componentwise bounds `lb ≤ x ≤ ub` on a derivative of `q(t)` (units of q per sⁿ).
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lower bounds.
    pub lb: DVector<f64>,
    /// Upper bounds.
    pub ub: DVector<f64>,
}

impl Bounds {
    /// Symmetric bounds `−m ≤ x ≤ m`.
    pub fn symmetric(m: DVector<f64>) -> Self {
        Self { lb: -m.clone(), ub: m }
    }

    /// The scale that makes an excess over coordinate `j`'s bounds relative: the larger bound
    /// magnitude, or 1 (an absolute excess) where both bounds are zero, as for a joint held still.
    pub fn scale(&self, j: usize) -> f64 {
        let magnitude = self.lb[j].abs().max(self.ub[j].abs());
        if magnitude > 0.0 {
            magnitude
        } else {
            1.0
        }
    }
}

/// Bounds on the `order`-th time derivative of `q(t)`: exact in nonlinear rounding,
/// through the surrogate `r⁽ᴺ⁾ ∈ h0^{N−1}·h·D` (thesis eq. 3.10) in the convex program.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeBound {
    /// Derivative order N ≥ 2 (velocity bounds are exact and set separately).
    pub order: usize,
    /// The bounds D.
    pub bounds: Bounds,
    /// Characteristic time h0 in seconds.
    pub h0: f64,
}

/// Weights of the objective `a·T + b·L + Σ cₙ·Dₙ` (thesis eq. 3.2).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CostWeights {
    /// Weight a of the duration T (per second).
    pub time: f64,
    /// Weight b of the control-polygon length L (per configuration unit).
    pub path_length: f64,
    /// `(n, cₙ)`: regularization of the n-th derivative (thesis eq. 3.5).
    pub derivative_regularization: Vec<(usize, f64)>,
}

/// How the regions of a subgraph are joined.
#[derive(Debug, Clone, PartialEq)]
pub enum EdgeRule {
    /// Both directions between every pair of intersecting regions (touching counts).
    Intersecting,
    /// Exactly these directed `(from, to)` region-index pairs.
    Explicit(Vec<(usize, usize)>),
}

/// A set of regions sharing a Bézier order, duration bounds, costs and constraints
/// (Drake: `AddRegions`).
#[derive(Debug, Clone, PartialEq)]
pub struct Subgraph {
    /// Unique name.
    pub name: String,
    /// Bézier order d (0 = a point subgraph with no duration).
    pub order: usize,
    /// Smallest segment duration, seconds.
    pub h_min: f64,
    /// Largest segment duration, seconds.
    pub h_max: f64,
    /// The convex regions (vertices of the graph).
    pub regions: Vec<ConvexSet>,
    /// Edges among the regions.
    pub edges: EdgeRule,
    /// Cost weights.
    pub costs: CostWeights,
    /// Exact velocity bounds (Drake: `AddVelocityBounds`).
    pub velocity_bounds: Option<Bounds>,
    /// Higher derivative bounds (Drake: `AddNonlinearDerivativeBounds`).
    pub derivative_bounds: Vec<DerivativeBound>,
    /// C^k continuity of q(t) between segments of this subgraph.
    pub continuity_order: usize,
}

impl Subgraph {
    /// The characteristic time h0 of the subgraph's surrogates (first derivative bound's
    /// h0, else 1 s).
    pub fn h0(&self) -> f64 {
        self.derivative_bounds.first().map(|d| d.h0).unwrap_or(1.0)
    }
}

/// Directed edges between two subgraphs (Drake: `AddEdges`, `EdgesBetweenSubgraphs`).
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    /// Index of the subgraph the edges leave.
    pub from: usize,
    /// Index of the subgraph the edges enter.
    pub to: usize,
    /// Derivatives 1..=k of q(t) vanish at the joint.
    pub zero_derivatives: usize,
    /// The joining point must lie in this set.
    pub subspace: Option<ConvexSet>,
    /// Velocity bounds at the joint.
    pub velocity_bounds: Option<Bounds>,
    /// C^k continuity of q(t) across the joint.
    pub continuity_order: usize,
}

/// An obstacle for minimum-distance constraints (used by nonlinear rounding).
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// A convex polytope.
    Polytope(ConvexSet),
    /// A ball.
    Ball {
        /// Center.
        center: DVector<f64>,
        /// Radius.
        radius: f64,
    },
}

/// Which convex relaxation the planner solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RelaxationKind {
    /// Vertex-aggregate relaxation; for polytopes of many faces only the segment end points
    /// are in the relaxation's sets (interior control points are left to the restriction).
    /// Fastest; usually the same rounded paths as [`RelaxationKind::Tight`], with a looser lower bound.
    Fast,
    /// The textbook relaxation: per-edge copies of every vertex set in perspective.
    Tight,
}

/// How derivative bounds of order ≥ 2 enter the convex relaxation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeSurrogate {
    /// `r⁽ᴺ⁾ ∈ h0^{N−1}·h·D` (thesis eq. 3.10; the default).
    H0,
    /// Piecewise McCormick: each region of a subgraph with derivative bounds is copied
    /// `pieces` times, each copy with its own duration range and the secant of hᴺ over it
    /// (thesis eq. 3.9, Figure 3.1; `"derivative_surrogate": "mccormick"` in files).
    McCormick {
        /// Copies per region (`"mccormick_pieces"`, default 3: slow, normal, fast).
        pieces: usize,
    },
}

/// Solver options of a problem.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// Refine rounded paths by nonlinear optimization (later issue; convex GCS when false).
    pub nonlinear: bool,
    /// Distinct rounded paths to try.
    pub max_rounded_paths: usize,
    /// Random walks to draw them from.
    pub max_rounding_trials: usize,
    /// Seed of the rounding.
    pub seed: u64,
    /// Wall-clock budget, seconds.
    pub time_limit_s: Option<f64>,
    /// The convex relaxation (`"relaxation": "fast" | "tight"` in files).
    pub relaxation: RelaxationKind,
    /// Rounds of local search (insert / remove / substitute one region) on the best rounded
    /// path (`"local_search"` in files; default 0, off).
    pub local_search: usize,
    /// The derivative-bound surrogate of the relaxation (`"derivative_surrogate"`).
    pub derivative_surrogate: DerivativeSurrogate,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            nonlinear: false,
            max_rounded_paths: 5,
            max_rounding_trials: 100,
            seed: 0,
            time_limit_s: None,
            relaxation: RelaxationKind::Fast,
            local_search: 0,
            derivative_surrogate: DerivativeSurrogate::H0,
        }
    }
}

/// A complete problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Configuration-space dimension n.
    pub dimension: usize,
    /// Subgraphs.
    pub subgraphs: Vec<Subgraph>,
    /// Connections between subgraphs.
    pub connections: Vec<Connection>,
    /// Index of the source subgraph (several regions = multi-start).
    pub source: usize,
    /// Index of the target subgraph (several regions = multi-goal).
    pub target: usize,
    /// Obstacles unknown to the regions.
    pub obstacles: Vec<Obstacle>,
    /// Minimum distance to obstacles, meters.
    pub min_distance: f64,
    /// Spacing of distance samples along segments.
    pub sample_step: Option<f64>,
    /// Solver options.
    pub solver: SolverOptions,
    /// The robot, when the configuration is a robot's (minimum distance to its scene,
    /// task-space constraints); none: a point robot.
    pub robot: Option<std::sync::Arc<super::robot_setup::RobotSetup>>,
}

impl Problem {
    /// Index of the subgraph called `name`.
    pub fn subgraph_index(&self, name: &str) -> Option<usize> {
        self.subgraphs.iter().position(|s| s.name == name)
    }
}
