//! GCS trajectory optimization: problems made of subgraphs and connections, transcribed
//! into a graph of convex sets and solved by relaxation, rounding and restriction.

pub mod check;
pub mod problem;
pub mod result;
pub mod trajectory;

pub use check::{CheckReport, Metric, Violation, ViolationKind};
pub use problem::{
    Bounds, Connection, CostWeights, DerivativeBound, DerivativeSurrogate, EdgeRule, Obstacle, Problem,
    SolverOptions, Subgraph,
};
pub use result::{
    Candidate, CandidateStatus, GraphStats, PathSource, PlanResult, PlanStatus, RefineStatus, RegionRef,
    Timing,
};
pub use trajectory::{Segment, Trajectory};
pub mod candidates;
mod chord;
pub mod constraints;
pub mod costs;
pub mod decompose;
pub mod layout;
mod prefetch;
pub mod refine;
mod restrictions;
pub mod solve;
mod speculate;
pub mod task_terms;
pub mod transcribe;
pub mod wraparound;

pub use solve::{plan, PlannerSettings};
