//! Removal of redundant half-spaces.

use super::lp;
use super::{check_tol, GeometryError, HPolytope};
use crate::conic::{ConicProgram, ConicStatus};
use std::cmp::Ordering;

/// Normals closer than this (max-norm, after scaling rows to unit norm) count as equal.
const SAME_NORMAL: f64 = 1e-12;

impl HPolytope {
    /// The same set with redundant rows dropped, the kept rows unchanged and in their
    /// original order. First a cheap pass: rows are scaled to unit norm and, of rows with
    /// the same normal, only the one with the smallest offset is kept (this removes exact
    /// duplicates). Then one LP per remaining row: row `i` is dropped when
    /// `max a_i·x` over the other kept rows is at most `b_i + tol·‖a_i‖` (a row whose LP
    /// fails to solve is kept). Errors: [`GeometryError::Empty`] for an empty set.
    pub fn remove_redundant(&self, tol: f64) -> Result<HPolytope, GeometryError> {
        self.validate()?;
        check_tol(tol)?;
        if self.is_empty()? {
            return Err(GeometryError::Empty);
        }
        let unit = self.normalized();
        let mut alive = same_normal_pass(&unit);
        let n = self.dim();
        let mut buf = Vec::with_capacity(n);
        let mut k = 0;
        while k < alive.len() {
            let i = alive[k];
            let mut p = ConicProgram::new();
            let x = p.add_vars(n);
            for &j in &alive {
                buf.clear();
                buf.extend((0..n).filter(|&c| unit.a[(j, c)] != 0.0).map(|c| (x + c, unit.a[(j, c)])));
                // Row i itself is relaxed by one unit so that the LP stays bounded.
                p.add_le(&buf, if j == i { unit.b[j] + 1.0 } else { unit.b[j] });
            }
            for c in 0..n {
                p.add_linear_cost(x + c, -unit.a[(i, c)]);
            }
            let s = lp::solve(&p);
            // A row whose LP does not solve is kept: keeping a row is always correct.
            if s.status == ConicStatus::Solved && -s.objective <= unit.b[i] + tol {
                alive.remove(k);
            } else {
                k += 1;
            }
        }
        alive.sort_unstable();
        Ok(self.select_rows(&alive))
    }
}

/// Indices (ascending) of the rows of `unit` (unit-norm rows) left after dropping every row
/// whose normal repeats that of a row with a smaller or equal offset.
fn same_normal_pass(unit: &HPolytope) -> Vec<usize> {
    let (m, n) = (unit.num_faces(), unit.dim());
    let mut order: Vec<usize> = (0..m).collect();
    let cmp = |&i: &usize, &j: &usize| -> Ordering {
        for c in 0..n {
            match unit.a[(i, c)].total_cmp(&unit.a[(j, c)]) {
                Ordering::Equal => {}
                o => return o,
            }
        }
        unit.b[i].total_cmp(&unit.b[j]).then(i.cmp(&j))
    };
    order.sort_unstable_by(cmp);
    let mut kept: Vec<usize> = Vec::with_capacity(m);
    for &i in &order {
        if let Some(last) = kept.last_mut() {
            let same = (0..n).all(|c| (unit.a[(i, c)] - unit.a[(*last, c)]).abs() <= SAME_NORMAL);
            if same {
                if unit.b[i] < unit.b[*last] {
                    *last = i;
                }
                continue;
            }
        }
        kept.push(i);
    }
    kept.sort_unstable();
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn poly(rows: &[&[f64]], b: &[f64]) -> HPolytope {
        let n = rows[0].len();
        let a = DMatrix::from_row_iterator(rows.len(), n, rows.iter().flat_map(|r| r.iter().copied()));
        HPolytope::new(a, DVector::from_column_slice(b)).unwrap()
    }

    #[test]
    fn drops_duplicate_and_dominated_rows() {
        // Unit square, plus: a scaled duplicate of x ≤ 1, the dominated x + y ≤ 3, and a
        // parallel looser copy of y ≤ 1.
        let p = poly(
            &[&[1.0, 0.0], &[-1.0, 0.0], &[0.0, 1.0], &[0.0, -1.0], &[2.0, 0.0], &[1.0, 1.0], &[0.0, 1.0]],
            &[1.0, 0.0, 1.0, 0.0, 2.0, 3.0, 1.5],
        );
        let r = p.remove_redundant(1e-9).unwrap();
        assert_eq!(r.num_faces(), 4);
        let sq = poly(&[&[1.0, 0.0], &[-1.0, 0.0], &[0.0, 1.0], &[0.0, -1.0]], &[1.0, 0.0, 1.0, 0.0]);
        for i in 0..4 {
            let row = r.a.row(i).normalize();
            let found = (0..4).any(|j| (sq.a.row(j) - &row).norm() < 1e-12);
            assert!(found, "row {i} of the result is not a square side");
        }
    }

    #[test]
    fn keeps_irredundant_cut() {
        // A corner cut x + y ≤ 1.5 of the unit square is kept.
        let p = poly(
            &[&[1.0, 0.0], &[-1.0, 0.0], &[0.0, 1.0], &[0.0, -1.0], &[1.0, 1.0]],
            &[1.0, 0.0, 1.0, 0.0, 1.5],
        );
        assert_eq!(p.remove_redundant(1e-9).unwrap().num_faces(), 5);
    }

    #[test]
    fn empty_set_is_an_error() {
        let p = poly(&[&[1.0], &[-1.0]], &[0.0, -1.0]);
        assert_eq!(p.remove_redundant(1e-9), Err(GeometryError::Empty));
        assert!(matches!(p.remove_redundant(f64::NAN), Err(GeometryError::InvalidTolerance { .. })));
    }
}
