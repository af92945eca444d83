//! A generic graph of convex sets (GCS), independent of trajectories: the convex
//! relaxation of the shortest-path problem, randomized rounding of its flows into paths,
//! and the convex restriction on a fixed path.

mod aggregate;
mod emit;
pub(crate) use emit::Emitter;
pub mod graph;
pub mod local_search;
pub mod paths;
pub mod relaxation;
pub mod restriction;
pub mod rounding;

pub use graph::{AffineExpr, ConeType, Constraint, Cost, Edge, EdgeId, Graph, Vertex, VertexId};
pub use local_search::improve_path;
pub use paths::{k_shortest_paths, shortest_path};
pub use relaxation::{solve_relaxation, Formulation, Relaxation, RelaxationSettings};
pub use restriction::{
    build_restriction, cannot_beat, path_cost, path_vertices, solve_restriction, Restriction,
};
pub use rounding::{round_paths, round_paths_with_costs, RoundingSettings};
