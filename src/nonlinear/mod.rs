//! The nonlinear half of NGCS: sequential convex programming ([`scp`]), the exact trajectory
//! constraints it enforces ([`terms`]) and the distance interface of minimum-distance
//! constraints ([`distance`]).

pub mod distance;
pub mod scp;
pub mod terms;

pub use distance::{DistanceModel, DistanceSample, PointObstacles};
pub use scp::{
    solve_scp, solve_scp_with, LinearizedRow, NonlinearProgram, RowKind, ScpResult, ScpSettings, ScpStatus,
};
pub use terms::{ContinuityTerm, DerivativeBoundTerm, DistanceTerm};
