//! gcs-planner: trajectory optimization over graphs of convex sets (GCS), with nonlinear
//! rounding and hierarchical subgraphs, as a library, a command line and a ROS 2 node.
//!
//! Layers, lowest first: a module imports only from layers below its own (checked by
//! `.ci/layers.py`, which reads this list).
//!
//! 1. [`conic`]: every convex solve: sparse conic programs over Clarabel.
//! 2. [`geometry`], [`bezier`]: convex sets and their queries; Bézier curves.
//! 3. [`gcs`], [`nonlinear`]: a generic graph of convex sets (relaxation, rounding,
//!    restriction); generic sequential convex programming.
//! 4. [`robot`]: the robot model: URDF, kinematics, collision shapes, signed distances.
//! 5. [`trajopt`]: GCS trajectory optimization: problems, the planning pipeline, trajectories,
//!    the independent checker, and the adapter that plans with a [`robot`] model.
//! 6. [`regions`]: the region graph grown around the robot's collisions (IRIS-ZO), cached.
//! 7. [`io`], [`plot`], [`retime`], [`view`]: problem and trajectory files; SVG plots; TOPP-RA
//!    retiming; the 3-D page of a plan.
//! 8. [`ros`]: the ROS 2 node.
//! 9. `cli`: the `gcs-planner` command line (in the binary).

pub mod bezier;
pub mod conic;
pub mod gcs;
pub mod geometry;
pub mod io;
pub mod nonlinear;
pub mod plot;
pub mod regions;
pub mod retime;
pub mod robot;
pub mod ros;
pub mod trajopt;
pub mod view;
