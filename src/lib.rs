//! gcs-planner: trajectory optimization over graphs of convex sets (GCS).
//!
//! Layers, lowest first: [`conic`] (every convex solve), [`geometry`] (convex sets),
//! [`bezier`] (curves), [`gcs`] (generic graph of convex sets: relaxation, rounding,
//! restriction), [`trajopt`] (trajectory optimization on top of GCS), [`io`] (problem and
//! trajectory files).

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
