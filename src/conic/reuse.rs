//! Clarabel solvers kept across programs of one sparsity pattern (an SCP run's models): a
//! later program with the pattern of one of the last few overwrites that solver's data instead
//! of setting up a new solver, which saves the ordering (AMD), the symbolic factorization and
//! the allocations. Its data are equilibrated afresh, exactly as a new solver would, so the
//! result is the one a new solver gives, bit for bit. Models switch patterns when bound rows go
//! between violated (slack) and satisfied (hard) or lazy rows join, and often come back to an
//! earlier pattern, so several solvers are kept rather than one.

use clarabel::algebra::CscMatrix;
use clarabel::solver::traits::ProblemData;
use clarabel::solver::{
    DefaultEquilibrationData, DefaultProblemData, DefaultSettings, DefaultSolver, SupportedConeT,
};

/// Solvers kept for the next programs of the same patterns; see the module documentation.
pub struct SolverReuse {
    enabled: bool,
    /// Kept solvers with the cones they were set up for, the most recently used first.
    kept: Vec<(DefaultSolver<f64>, Vec<SupportedConeT<f64>>)>,
    /// Solves that reused the kept solver.
    pub reused: usize,
    /// Solves that set up a new solver.
    pub fresh: usize,
}

/// Solvers kept at most.
const KEPT: usize = 4;

/// Whether `solver`, set up for `cones`, can take `data`: the same cones and the same sparsity
/// of P and A. Its internal copies of P and A keep the input's pattern (presolve is off, zeros
/// are not dropped, the input P is upper triangular), so they are compared directly.
fn fits(solver: &DefaultSolver<f64>, cones: &[SupportedConeT<f64>], data: &Data) -> bool {
    let same = |kept: &CscMatrix<f64>, new: &CscMatrix<f64>| {
        kept.m == new.m && kept.colptr == new.colptr && kept.rowval == new.rowval
    };
    cones == data.cones && same(&solver.data.P, data.p) && same(&solver.data.A, data.a)
}

/// The problem data of one solve, as Clarabel takes them.
pub(super) struct Data<'a> {
    pub p: &'a CscMatrix<f64>,
    pub q: &'a [f64],
    pub a: &'a CscMatrix<f64>,
    pub b: &'a [f64],
    pub cones: &'a [SupportedConeT<f64>],
}

impl Default for SolverReuse {
    fn default() -> Self {
        Self::new(true)
    }
}

impl SolverReuse {
    /// Keeps solvers when `enabled`; otherwise every solve sets up a new solver (with the same
    /// settings, presolve off), for comparison.
    pub fn new(enabled: bool) -> Self {
        SolverReuse { enabled, kept: Vec::new(), reused: 0, fresh: 0 }
    }

    /// A solver for `data`: a kept one of the same sparsity pattern with its data overwritten
    /// (when Clarabel accepts the settings as an update), else a new one.
    pub(super) fn solver(
        &mut self,
        data: &Data,
        settings: DefaultSettings<f64>,
    ) -> Result<DefaultSolver<f64>, String> {
        if let Some(i) = self.kept.iter().position(|(s, cones)| fits(s, cones, data)) {
            let (mut solver, _) = self.kept.remove(i);
            if overwrite(&mut solver, data, settings.clone()) {
                self.reused += 1;
                return Ok(solver);
            }
        }
        self.fresh += 1;
        DefaultSolver::new(data.p, data.q, data.a, data.b, data.cones, settings).map_err(|e| e.to_string())
    }

    /// Keeps `solver` (just used for a program with `cones`) for the next solves.
    pub(super) fn keep(&mut self, solver: DefaultSolver<f64>, cones: &[SupportedConeT<f64>]) {
        if self.enabled {
            self.kept.insert(0, (solver, cones.to_vec()));
            self.kept.truncate(KEPT);
        }
    }
}

/// Puts `data` into `solver`, equilibrated as a new solver would equilibrate them: the scaled
/// data go in under an identity scaling (a product with 1, exact), then the new scaling is
/// installed. False when Clarabel refuses the settings or the data.
fn overwrite(solver: &mut DefaultSolver<f64>, data: &Data, settings: DefaultSettings<f64>) -> bool {
    let mut fresh = DefaultProblemData::new(data.p, data.q, data.a, data.b, data.cones, &settings);
    fresh.equilibrate(&solver.cones, &settings);
    if solver.update_settings(settings).is_err() {
        return false;
    }
    let (n, m) = (fresh.n, fresh.m);
    let scaling = std::mem::replace(&mut fresh.equilibration, DefaultEquilibrationData::new(n, m));
    solver.data.equilibration = DefaultEquilibrationData::new(n, m);
    if solver.update_data(&fresh.P, &fresh.q, &fresh.A, &fresh.b).is_err() {
        return false;
    }
    solver.data.equilibration = scaling;
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conic::{ConicProgram, ConicSettings};

    /// min (x−a)² + y s.t. y ≥ b·x, y ≥ −x, ‖(x, y)‖ ≤ 3: one pattern, data set by (a, b).
    fn program(a: f64, b: f64) -> ConicProgram {
        let mut p = ConicProgram::new();
        let v = p.add_vars(2);
        p.add_quadratic_cost(v, v, 2.0);
        p.add_linear_cost(v, -2.0 * a);
        p.add_linear_cost(v + 1, 1.0);
        p.add_ge0(&[(v + 1, 1.0), (v, -b)], 0.0);
        p.add_ge0(&[(v + 1, 1.0), (v, 1.0)], 0.0);
        p.add_soc(&[(&[], 3.0), (&[(v, 1.0)], 0.0), (&[(v + 1, 1.0)], 0.0)]);
        p
    }

    #[test]
    fn a_reused_solver_gives_a_new_solvers_result_bit_for_bit() {
        let s = ConicSettings::default();
        let mut reuse = SolverReuse::default();
        let first = program(1.0, 0.5).solve_reusing(&s, &mut reuse);
        let (second, third) = (program(2.0, 0.25), program(-1.0, 2.0));
        let reused = [second.solve_reusing(&s, &mut reuse), third.solve_reusing(&s, &mut reuse)];
        assert_eq!((reuse.fresh, reuse.reused), (1, 2));
        assert!(first.is_solved());
        for (prog, r) in [second, third].iter().zip(&reused) {
            // A new solver without presolve, as the reused one runs.
            let alone = prog.solve_reusing(&s, &mut SolverReuse::new(false));
            assert!(r.is_solved());
            assert_eq!(r.iterations, alone.iterations);
            assert_eq!(r.x, alone.x, "primal values differ");
            assert_eq!(r.z, alone.z, "dual values differ");
        }
        assert!((reused[0].x[0] - first.x[0]).abs() > 0.1, "the data did change");
    }

    #[test]
    fn another_pattern_gets_a_new_solver() {
        let s = ConicSettings::default();
        let mut reuse = SolverReuse::default();
        program(1.0, 0.5).solve_reusing(&s, &mut reuse);
        let mut other = program(1.0, 0.5);
        let w = other.add_vars(1);
        other.add_bounds(w, -1.0, 1.0);
        let r = other.solve_reusing(&s, &mut reuse);
        assert!(r.is_solved());
        assert_eq!((reuse.fresh, reuse.reused), (2, 0));
    }
}
