//! Small helpers that put polytope rows into a [`ConicProgram`] (internal).

use super::GeometryError;
use crate::conic::{ConicProgram, ConicSettings, ConicSolution, ConicStatus, Term, Var};
use nalgebra::DMatrix;

/// Accuracy the LP verdicts are trusted to (the conic layer's default tolerances).
pub(crate) const LP_TOL: f64 = 1e-7;

/// Euclidean norm of row `i` of `a`.
pub(crate) fn row_norm(a: &DMatrix<f64>, i: usize) -> f64 {
    (0..a.ncols()).map(|j| a[(i, j)] * a[(i, j)]).sum::<f64>().sqrt()
}

/// `a_i · x`, without allocating.
pub(crate) fn row_dot(a: &DMatrix<f64>, i: usize, x: &[f64]) -> f64 {
    (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum()
}

/// Adds the rows `a_i·x − ‖a_i‖·t ≤ b_i` with `x = x0 … x0+n−1` and, when `t` is given,
/// the relaxation variable `t`. Zero rows are skipped (callers check
/// [`has_infeasible_zero_row`] first). `buf` is reused to avoid per-row allocation.
pub(crate) fn add_rows(
    p: &mut ConicProgram,
    a: &DMatrix<f64>,
    b: &[f64],
    x0: Var,
    t: Option<Var>,
    buf: &mut Vec<Term>,
) {
    for i in 0..a.nrows() {
        buf.clear();
        buf.extend((0..a.ncols()).filter(|&j| a[(i, j)] != 0.0).map(|j| (x0 + j, a[(i, j)])));
        if buf.is_empty() {
            continue;
        }
        if let Some(t) = t {
            buf.push((t, -row_norm(a, i)));
        }
        p.add_le(buf, b[i]);
    }
}

/// True if some row is all zero with a negative right-hand side (`0 ≤ b_i < 0`).
pub(crate) fn has_infeasible_zero_row(a: &DMatrix<f64>, b: &[f64]) -> bool {
    (0..a.nrows()).any(|i| b[i] < 0.0 && (0..a.ncols()).all(|j| a[(i, j)] == 0.0))
}

/// Solves with the default settings.
pub(crate) fn solve(p: &ConicProgram) -> ConicSolution {
    p.solve(&ConicSettings::default())
}

/// Turns a non-solved status into an error naming the query.
pub(crate) fn failure(what: &'static str, s: &ConicSolution) -> GeometryError {
    match s.status {
        ConicStatus::Infeasible => GeometryError::Empty,
        ConicStatus::Unbounded => GeometryError::Unbounded { what: format!("(in the LP for {what})") },
        _ => GeometryError::Solver {
            what,
            detail: format!("status {} after {} iterations", s.detail, s.iterations),
        },
    }
}
