//! A small sparse conic-program builder over Clarabel.
//!
//! Every convex solve in the crate goes through [`ConicProgram::solve`]. A program is
//! `min ½ xᵀPx + qᵀx` subject to affine expressions lying in cones: zero (equalities),
//! nonnegative (inequalities) and second-order cones (rotated cones are mapped onto them).
//! Rows are stored as triplets and assembled directly into CSC, so building a program with
//! 10⁵ rows costs a few milliseconds.

mod program;
mod solve;

pub use program::{ConicProgram, Term, Var};
pub use solve::{AbortFlag, ConicSettings, ConicSolution, ConicStatus};
