//! The nonconvex rows of nonlinear rounding, linearized for the SCP of
//! [`nonlinear`](crate::nonlinear): exact derivative bounds and continuity ([`terms`]),
//! minimum distances at samples through the [`DistanceModel`] interface ([`distance`]), and
//! task-space constraints ([`task`]).

pub mod distance;
pub mod task;
pub mod terms;

pub use distance::{DistanceModel, DistanceSample, PointObstacles};
pub use task::TaskTerm;
pub use terms::{ContinuityTerm, DerivativeBoundTerm, DistanceTerm};
