//! Assembly into CSC and the Clarabel call.

use super::program::{ConeKind, ConicProgram};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// A flag that stops a solve under way: once [`raise`](AbortFlag::raise)d, the solve ends at
/// its next interior-point iteration with status [`ConicStatus::Aborted`]. Clones share the
/// flag.
#[derive(Debug, Clone, Default)]
pub struct AbortFlag(Arc<AtomicBool>);

impl AbortFlag {
    /// Asks every solve holding this flag to stop.
    pub fn raise(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag has been raised.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl PartialEq for AbortFlag {
    /// Two flags are equal when they are the same flag.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Solver settings. The defaults are chosen for GCS relaxations and restrictions, where
/// 1e-7 relative accuracy is ample (the rounding only needs flows to a few digits, and every
/// result is re-checked by the independent checker).
#[derive(Debug, Clone, PartialEq)]
pub struct ConicSettings {
    /// Absolute duality-gap tolerance (default 1e-7).
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance (default 1e-7).
    pub tol_gap_rel: f64,
    /// Primal/dual feasibility tolerance (default 1e-7).
    pub tol_feas: f64,
    /// Iteration limit (default 100).
    pub max_iter: u32,
    /// Wall-clock limit for one solve in seconds (default: none).
    pub time_limit_s: f64,
    /// Let Clarabel print its log (default false).
    pub verbose: bool,
    /// Ruiz equilibration of the data (default true).
    pub equilibrate: bool,
    /// Accept Clarabel's reduced-accuracy `AlmostSolved` as solved (default true).
    pub accept_almost_solved: bool,
    /// Relative and absolute tolerance of the iterative refinement of each KKT solve
    /// (default 1e-10, looser than Clarabel's own 1e-13, which costs more time without
    /// changing the results).
    pub refinement_tol: f64,
    /// Iterative refinement steps per KKT solve at most (default 10); 0 turns refinement off.
    /// Off, each interior-point iteration is cheaper (one residual product and one triangular
    /// solve less per KKT solve); a solve that then fails or hits the iteration limit is
    /// repeated once with 10 steps.
    pub refinement_max_iter: u32,
    /// Stops the solve when raised (default none).
    pub abort: Option<AbortFlag>,
}

impl Default for ConicSettings {
    fn default() -> Self {
        Self {
            tol_gap_abs: 1e-7,
            tol_gap_rel: 1e-7,
            tol_feas: 1e-7,
            max_iter: 100,
            time_limit_s: f64::INFINITY,
            verbose: false,
            equilibrate: true,
            accept_almost_solved: true,
            refinement_tol: 1e-10,
            refinement_max_iter: 10,
            abort: None,
        }
    }
}

/// Outcome of a conic solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConicStatus {
    /// Solved to the requested accuracy (or reduced accuracy, when accepted).
    Solved,
    /// Certified primal infeasible.
    Infeasible,
    /// Certified dual infeasible (the objective is unbounded below).
    Unbounded,
    /// The iteration limit was reached.
    IterationLimit,
    /// The wall-clock limit was reached.
    TimeLimit,
    /// Stopped by an [`AbortFlag`].
    Aborted,
    /// Numerical trouble or bad data.
    Failed,
}

impl ConicStatus {
    /// True when the solve was cut short from outside (time limit or abort) rather than by
    /// the problem or the numerics.
    pub fn is_interrupted(self) -> bool {
        matches!(self, ConicStatus::TimeLimit | ConicStatus::Aborted)
    }
}

impl std::fmt::Display for ConicStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ConicStatus::Solved => "solved",
            ConicStatus::Infeasible => "infeasible",
            ConicStatus::Unbounded => "unbounded",
            ConicStatus::IterationLimit => "iteration limit",
            ConicStatus::TimeLimit => "time limit",
            ConicStatus::Aborted => "aborted",
            ConicStatus::Failed => "failed",
        })
    }
}

/// Result of [`ConicProgram::solve`].
#[derive(Debug, Clone)]
pub struct ConicSolution {
    /// Solver verdict.
    pub status: ConicStatus,
    /// Clarabel's own status, or why the solve could not start, for people.
    pub detail: String,
    /// Primal values, one per variable (meaningful only when solved).
    pub x: Vec<f64>,
    /// Dual values, one per row in the order rows were added (meaningful only when solved):
    /// `∇f(x) = Σᵣ zᵣ·∇eᵣ(x)` for rows `eᵣ(x) ∈ K`, so `zᵣ ≥ 0` on inequality rows and
    /// `−zᵣ` is the sensitivity of the optimum to the row's constant.
    pub z: Vec<f64>,
    /// Objective value including the constant offset.
    pub objective: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's solve time including its setup, in seconds.
    pub solve_time_s: f64,
    /// Time spent assembling CSC matrices, in seconds.
    pub assembly_time_s: f64,
    /// True when the result is not a clean first solve: any Clarabel status but `Solved`
    /// (reduced accuracy, a certificate, a limit, failure), or a result of the repeat with
    /// iterative refinement.
    pub troubled: bool,
}

impl ConicSolution {
    /// True when the primal values can be used.
    pub fn is_solved(&self) -> bool {
        self.status == ConicStatus::Solved
    }
}

/// Builds a CSC matrix from triplets; duplicates are summed.
fn csc_from_triplets(m: usize, n: usize, trip: &[(usize, usize, f64)], negate: bool) -> CscMatrix<f64> {
    let mut count = vec![0usize; n + 1];
    for &(_, c, _) in trip {
        count[c + 1] += 1;
    }
    for j in 0..n {
        count[j + 1] += count[j];
    }
    let nnz = trip.len();
    let mut rowval = vec![0usize; nnz];
    let mut nzval = vec![0f64; nnz];
    let mut next = count.clone();
    for &(r, c, v) in trip {
        let p = next[c];
        rowval[p] = r;
        nzval[p] = if negate { -v } else { v };
        next[c] += 1;
    }
    // Sort each column by row and merge duplicates.
    let mut colptr = Vec::with_capacity(n + 1);
    let mut out_r = Vec::with_capacity(nnz);
    let mut out_v = Vec::with_capacity(nnz);
    colptr.push(0);
    let mut scratch: Vec<(usize, f64)> = Vec::new();
    for j in 0..n {
        scratch.clear();
        scratch.extend((count[j]..count[j + 1]).map(|p| (rowval[p], nzval[p])));
        scratch.sort_unstable_by_key(|e| e.0);
        let mut last: Option<usize> = None;
        for &(r, v) in &scratch {
            if last == Some(r) {
                if let Some(x) = out_v.last_mut() {
                    *x += v;
                }
            } else {
                out_r.push(r);
                out_v.push(v);
                last = Some(r);
            }
        }
        colptr.push(out_r.len());
    }
    CscMatrix::new(m, n, colptr, out_r, out_v)
}

impl ConicProgram {
    /// Row permutation that puts all equality rows first, then all inequality rows, then the
    /// second-order cones, so Clarabel sees two big cones instead of hundreds of small ones
    /// (fewer cone blocks make each interior-point iteration cheaper).
    fn grouped_rows(&self) -> (Vec<usize>, Vec<SupportedConeT<f64>>) {
        let count = |kind| self.blocks.iter().filter(|b| b.kind == kind).map(|b| b.rows).sum::<usize>();
        let (n_zero, n_nonneg) = (count(ConeKind::Zero), count(ConeKind::Nonneg));
        let mut next = [0, n_zero, n_zero + n_nonneg];
        let mut perm = Vec::with_capacity(self.k.len());
        let mut cones = Vec::new();
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if n_nonneg > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
        }
        for b in &self.blocks {
            let slot = match b.kind {
                ConeKind::Zero => 0,
                ConeKind::Nonneg => 1,
                ConeKind::Soc => {
                    cones.push(SupportedConeT::SecondOrderConeT(b.rows));
                    2
                }
            };
            perm.extend(next[slot]..next[slot] + b.rows);
            next[slot] += b.rows;
        }
        (perm, cones)
    }

    /// Checks that every coefficient is finite; returns a description of the first bad one.
    pub fn check_finite(&self) -> Result<(), String> {
        if let Some(&(r, c, v)) = self.a.iter().find(|t| !t.2.is_finite()) {
            return Err(format!("constraint row {r}, variable {c}: coefficient {v}"));
        }
        if let Some((r, v)) = self.k.iter().enumerate().find(|t| !t.1.is_finite()) {
            return Err(format!("constraint row {r}: constant {v}"));
        }
        if let Some((i, v)) = self.q.iter().enumerate().find(|t| !t.1.is_finite()) {
            return Err(format!("objective variable {i}: coefficient {v}"));
        }
        if let Some(&(i, j, v)) = self.p.iter().find(|t| !t.2.is_finite()) {
            return Err(format!("quadratic objective ({i},{j}): coefficient {v}"));
        }
        Ok(())
    }

    /// Solves the program with Clarabel (direct LDLᵀ by qdldl). Without iterative refinement
    /// (`refinement_max_iter` 0), a solve that fails or reaches the iteration limit is repeated
    /// once with it.
    pub fn solve(&self, settings: &ConicSettings) -> ConicSolution {
        let first = self.solve_once(settings);
        let retry = settings.refinement_max_iter == 0
            && matches!(first.status, ConicStatus::Failed | ConicStatus::IterationLimit);
        if !retry {
            return first;
        }
        tracing::debug!(
            status = %first.status,
            detail = first.detail.as_str(),
            "conic solve without refinement failed; again with it"
        );
        let mut again = self.solve_once(&ConicSettings { refinement_max_iter: 10, ..settings.clone() });
        again.troubled = true;
        again.solve_time_s += first.solve_time_s;
        again.assembly_time_s += first.assembly_time_s;
        again.iterations += first.iterations;
        again
    }

    fn solve_once(&self, settings: &ConicSettings) -> ConicSolution {
        let t0 = Instant::now();
        let n = self.n_vars;
        let m = self.k.len();
        let fail = |why: String, assembly: f64| ConicSolution {
            status: ConicStatus::Failed,
            detail: why,
            x: vec![f64::NAN; n],
            z: vec![f64::NAN; m],
            objective: f64::NAN,
            iterations: 0,
            solve_time_s: 0.0,
            assembly_time_s: assembly,
            troubled: true,
        };
        if let Err(e) = self.check_finite() {
            return fail(format!("non-finite data: {e}"), 0.0);
        }
        let p = csc_from_triplets(n, n, &self.p, false);
        let (perm, cones) = self.grouped_rows();
        let trip: Vec<(usize, usize, f64)> = self.a.iter().map(|&(r, c, v)| (perm[r], c, v)).collect();
        let a = csc_from_triplets(m, n, &trip, true);
        let mut b = vec![0.0; m];
        for (r, &k) in self.k.iter().enumerate() {
            b[perm[r]] = k;
        }
        let assembly = t0.elapsed().as_secs_f64();
        if n == 0 {
            // Nothing to optimize: feasible iff every constant row is in its cone.
            return self.solve_empty(assembly);
        }
        let built = DefaultSettingsBuilder::default()
            .tol_gap_abs(settings.tol_gap_abs)
            .tol_gap_rel(settings.tol_gap_rel)
            .tol_feas(settings.tol_feas)
            .max_iter(settings.max_iter)
            .time_limit(settings.time_limit_s)
            .verbose(settings.verbose)
            .equilibrate_enable(settings.equilibrate)
            .direct_solve_method("qdldl".to_string())
            .max_threads(1)
            .iterative_refinement_enable(settings.refinement_max_iter > 0)
            .iterative_refinement_max_iter(settings.refinement_max_iter)
            .iterative_refinement_reltol(settings.refinement_tol)
            .iterative_refinement_abstol(settings.refinement_tol)
            .build();
        let cl_settings = match built {
            Ok(s) => s,
            Err(e) => return fail(format!("bad solver settings: {e}"), assembly),
        };
        let mut solver = match DefaultSolver::new(&p, &self.q, &a, &b, &cones, cl_settings) {
            Ok(s) => s,
            Err(e) => return fail(format!("solver setup: {e}"), assembly),
        };
        if let Some(flag) = &settings.abort {
            let flag = flag.clone();
            solver.set_termination_callback(move |_| flag.is_raised());
        }
        solver.solve();
        let sol = &solver.solution;
        tracing::trace!(
            n,
            m,
            iterations = sol.iterations,
            solve_s = sol.solve_time,
            assembly_s = assembly,
            "conic solve"
        );
        let status = match sol.status {
            SolverStatus::Solved => ConicStatus::Solved,
            SolverStatus::AlmostSolved if settings.accept_almost_solved => ConicStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => ConicStatus::Infeasible,
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => ConicStatus::Unbounded,
            SolverStatus::MaxIterations => ConicStatus::IterationLimit,
            SolverStatus::MaxTime => ConicStatus::TimeLimit,
            SolverStatus::CallbackTerminated => ConicStatus::Aborted,
            _ => ConicStatus::Failed,
        };
        let out = ConicSolution {
            status,
            detail: format!("{:?}", sol.status),
            x: sol.x.clone(),
            z: perm.iter().map(|&r| sol.z[r]).collect(),
            objective: sol.obj_val + self.objective_offset,
            iterations: sol.iterations,
            solve_time_s: sol.solve_time,
            assembly_time_s: assembly,
            troubled: sol.status != SolverStatus::Solved,
        };
        out
    }

    fn solve_empty(&self, assembly: f64) -> ConicSolution {
        let tol = 1e-9;
        let mut row = 0;
        let mut ok = true;
        for b in &self.blocks {
            let vals = &self.k[row..row + b.rows];
            ok &= match b.kind {
                ConeKind::Zero => vals.iter().all(|v| v.abs() <= tol),
                ConeKind::Nonneg => vals.iter().all(|v| *v >= -tol),
                ConeKind::Soc => vals[0] + tol >= vals[1..].iter().map(|v| v * v).sum::<f64>().sqrt(),
            };
            row += b.rows;
        }
        ConicSolution {
            status: if ok { ConicStatus::Solved } else { ConicStatus::Infeasible },
            detail: "no variables".into(),
            x: Vec::new(),
            z: vec![0.0; self.k.len()],
            objective: self.objective_offset,
            iterations: 0,
            solve_time_s: 0.0,
            assembly_time_s: assembly,
            troubled: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lp_with_bounds() {
        // min -x - y  s.t. x + 2y ≤ 4, 0 ≤ x ≤ 3, y ≥ 0  → x = 3, y = 0.5
        let mut p = ConicProgram::new();
        let x = p.add_vars(2);
        p.add_le(&[(x, 1.0), (x + 1, 2.0)], 4.0);
        p.add_bounds(x, 0.0, 3.0);
        p.add_bounds(x + 1, 0.0, f64::INFINITY);
        p.add_linear_cost(x, -1.0);
        p.add_linear_cost(x + 1, -1.0);
        let s = p.solve(&ConicSettings::default());
        assert!(s.is_solved(), "{}", s.detail);
        assert!((s.x[0] - 3.0).abs() < 1e-6 && (s.x[1] - 0.5).abs() < 1e-6);
        assert!((s.objective + 3.5).abs() < 1e-6);
    }

    #[test]
    fn soc_distance_to_point() {
        // min t s.t. t ≥ ‖(x - 3, y - 4)‖, x = 0, y = 0 → t = 5
        let mut p = ConicProgram::new();
        let v = p.add_vars(3);
        p.add_eq(&[(v, 1.0)], 0.0);
        p.add_eq(&[(v + 1, 1.0)], 0.0);
        p.add_soc(&[(&[(v + 2, 1.0)], 0.0), (&[(v, 1.0)], -3.0), (&[(v + 1, 1.0)], -4.0)]);
        p.add_linear_cost(v + 2, 1.0);
        let s = p.solve(&ConicSettings::default());
        assert!(s.is_solved());
        assert!((s.objective - 5.0).abs() < 1e-6);
    }

    #[test]
    fn rotated_cone_quad_over_lin() {
        // min t + h s.t. t·h ≥ 4 (i.e. 2·(t/2)·h ≥ 2²)  → t = h = 2, objective 4
        let mut p = ConicProgram::new();
        let v = p.add_vars(2);
        let (t, h) = (v, v + 1);
        p.add_rotated_soc((&[(t, 0.5)], 0.0), (&[(h, 1.0)], 0.0), &[(&[], 2.0)]);
        p.add_linear_cost(t, 1.0);
        p.add_linear_cost(h, 1.0);
        let s = p.solve(&ConicSettings::default());
        assert!(s.is_solved());
        assert!((s.objective - 4.0).abs() < 1e-5, "{}", s.objective);
    }

    /// min t s.t. t ≥ ‖(x − 3, y − 4)‖, x + y ≤ 1: optimum 6/√2 at (0, 1).
    fn distance_to_half_plane() -> ConicProgram {
        let mut p = ConicProgram::new();
        let v = p.add_vars(3);
        p.add_le(&[(v, 1.0), (v + 1, 1.0)], 1.0);
        p.add_soc(&[(&[(v + 2, 1.0)], 0.0), (&[(v, 1.0)], -3.0), (&[(v + 1, 1.0)], -4.0)]);
        p.add_linear_cost(v + 2, 1.0);
        p
    }

    #[test]
    fn refinement_off_reaches_the_same_optimum() {
        // Solved with and without refinement.
        let p = distance_to_half_plane();
        let on = p.solve(&ConicSettings::default());
        let off = p.solve(&ConicSettings { refinement_max_iter: 0, ..ConicSettings::default() });
        assert!(on.is_solved() && off.is_solved(), "{} {}", on.detail, off.detail);
        // Distance from (3, 4) to the half-plane x + y ≤ 1 is 6/√2.
        let exact = 6.0 / 2f64.sqrt();
        assert!((on.objective - exact).abs() < 1e-6 && (off.objective - exact).abs() < 1e-6);
        assert!((off.x[0] - 0.0).abs() < 1e-5 && (off.x[1] - 1.0).abs() < 1e-5, "{:?}", off.x);
    }

    #[test]
    fn a_limited_solve_without_refinement_is_repeated_with_it() {
        // Two interior-point iterations are not enough: the solve without refinement stops at
        // the limit, is repeated once with refinement (stopping there too), and says so.
        let p = distance_to_half_plane();
        let limited = ConicSettings { max_iter: 2, ..ConicSettings::default() };
        let on = p.solve(&limited);
        let off = p.solve(&ConicSettings { refinement_max_iter: 0, ..limited });
        assert_eq!(on.status, ConicStatus::IterationLimit);
        assert_eq!(off.status, ConicStatus::IterationLimit);
        assert!(on.troubled && off.troubled);
        assert_eq!(on.iterations, 2, "with refinement: one solve");
        assert_eq!(off.iterations, 4, "without: the solve and its repeat");
    }

    #[test]
    fn a_raised_abort_flag_stops_the_solve() {
        // A raised flag ends the solve at once, with a limit and no repeat; an unraised one
        // changes nothing.
        let p = distance_to_half_plane();
        let flag = AbortFlag::default();
        let free = p.solve(&ConicSettings { abort: Some(flag.clone()), ..ConicSettings::default() });
        assert_eq!(free.status, ConicStatus::Solved);
        assert_eq!(free.x, p.solve(&ConicSettings::default()).x);
        flag.raise();
        for refinement_max_iter in [0, 10] {
            let settings =
                ConicSettings { abort: Some(flag.clone()), refinement_max_iter, ..ConicSettings::default() };
            let stopped = p.solve(&settings);
            assert_eq!(stopped.status, ConicStatus::Aborted);
            assert!(stopped.iterations <= 1, "{} iterations", stopped.iterations);
        }
    }

    #[test]
    fn infeasible_is_reported() {
        let mut p = ConicProgram::new();
        let x = p.add_vars(1);
        p.add_le(&[(x, 1.0)], -1.0);
        p.add_ge0(&[(x, 1.0)], 0.0);
        let s = p.solve(&ConicSettings::default());
        assert_eq!(s.status, ConicStatus::Infeasible);
    }

    #[test]
    fn quadratic_objective() {
        // min ½·2·(x−1)² = x² − 2x + 1 → x = 1
        let mut p = ConicProgram::new();
        let x = p.add_vars(1);
        p.add_quadratic_cost(x, x, 2.0);
        p.add_linear_cost(x, -2.0);
        p.add_objective_offset(1.0);
        let s = p.solve(&ConicSettings::default());
        assert!(s.is_solved());
        assert!((s.x[0] - 1.0).abs() < 1e-6 && s.objective.abs() < 1e-6);
    }

    #[test]
    fn duals_give_the_sensitivity_of_the_optimum() {
        // min x² − 2x·0 s.t. x ≥ c: optimum c², dF/dc = 2c; row e = x − c ≥ 0, −z·∂e/∂c = z.
        let c = 1.5;
        let mut p = ConicProgram::new();
        let x = p.add_vars(1);
        p.add_quadratic_cost(x, x, 2.0);
        p.add_bounds(x, -10.0, 10.0);
        p.add_ge0(&[(x, 1.0)], -c);
        let s = p.solve(&ConicSettings::default());
        assert!(s.is_solved());
        assert_eq!(s.z.len(), 3);
        assert!((s.z[2] - 2.0 * c).abs() < 1e-6, "{:?}", s.z);
        assert!(s.z[0].abs() < 1e-6 && s.z[1].abs() < 1e-6);
    }

    #[test]
    fn nan_data_is_rejected() {
        let mut p = ConicProgram::new();
        let x = p.add_vars(1);
        p.add_le(&[(x, f64::NAN)], 1.0);
        assert_eq!(p.solve(&ConicSettings::default()).status, ConicStatus::Failed);
    }
}
