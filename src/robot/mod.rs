//! The robot: kinematic tree from a URDF ([`model`]), forward kinematics and Jacobians
//! ([`kinematics`]), collision shapes, the static scene and signed distances with gradients
//! ([`collision`]). Knows nothing of ROS; the planner uses it through
//! [`DistanceModel`](crate::nonlinear::DistanceModel).

pub mod collision;
pub mod error;
mod filters;
pub mod kinematics;
pub mod mesh;
pub mod model;
pub mod scene;
pub mod setup;
pub mod task;

pub use collision::{Pair, PairDistance, Posed, RobotScene, Witness};
pub use error::RobotError;
pub use kinematics::{fk, forward_kinematics, Kinematics};
pub use mesh::MeshResolver;
pub use model::{Coordinate, Geometry, JointKind, Link, Motion, RobotModel, ShapeSpec};
pub use scene::SceneFile;
pub use setup::RobotSetup;
pub use task::{solve_ik, TaskConstraint};
