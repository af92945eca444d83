//! The robot: kinematic tree from a URDF ([`model`]), forward kinematics and Jacobians
//! ([`kinematics`]), collision shapes, the static scene and signed distances with gradients
//! ([`collision`]), inverse kinematics ([`ik`]). Knows nothing of trajectories or ROS; the
//! planner uses it through the traits of `trajopt::robot_body`, which an adapter there
//! implements for [`RobotScene`].

pub mod collision;
pub mod error;
mod filters;
pub mod ik;
pub mod kinematics;
pub mod mesh;
pub mod model;
pub mod scene;

pub use collision::{Pair, PairDistance, PlacedShape, Posed, RobotScene, Witness};
pub use error::RobotError;
pub use ik::solve_ik;
pub use kinematics::{fk, forward_kinematics, Kinematics};
pub use mesh::MeshResolver;
pub use model::{Coordinate, Geometry, JointKind, Link, Motion, RobotModel, ShapeSpec};
pub use scene::{PoseFile, SceneFile, ShapeEntry};
