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
mod candidates;
mod chord;
pub mod constraints;
pub mod costs;
pub mod decompose;
pub mod goals;
pub mod layout;
mod prefetch;
mod refine;
mod restrictions;
pub mod robot_adapter;
pub mod robot_body;
pub mod robot_setup;
pub mod rows;
pub mod settings;
pub mod solve;
mod speculate;
mod stages;
pub mod task;
pub mod transcribe;
pub mod wraparound;

pub use robot_body::{Closest, CoordinateInfo, Frame, FrameMotion, RobotBody};
pub use robot_setup::RobotSetup;
pub use settings::{PlannerSettings, Refinement, SettingsError};
pub use solve::plan;
pub use task::TaskConstraint;
