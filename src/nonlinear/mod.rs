//! Generic sequential convex programming over [`conic`](crate::conic) ([`scp`]): a nonlinear
//! program states its convex part, its objective and its nonconvex rows linearized at a point;
//! the method solves trust-region models with ℓ1-penalized slacks until the rows hold. It
//! knows nothing of trajectories.

pub mod scp;

pub use scp::{
    solve_scp, solve_scp_with, LinearizedRow, NonlinearProgram, RowKind, ScpResult, ScpSettings, ScpStatus,
};
