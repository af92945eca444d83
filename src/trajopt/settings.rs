//! What a user of the planner tunes. Everything else the planner chooses (relaxation
//! formulation, rounding draws, SCP trust regions, which candidates to refine, …) is a fixed,
//! documented heuristic of its own module, not a setting. The problem's `solver` section holds
//! the per-problem options (rounded paths, seed, time limit, relaxation kind).

/// Settings of [`plan`](super::plan). Build them with `..PlannerSettings::default()` and
/// check them with [`validate`](Self::validate) (planning does too).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// Wall-time limit of one plan (s). The smaller of this and the problem's
    /// `solver.time_limit_s` applies (default: none, the problem's alone).
    pub time_limit_s: Option<f64>,
    /// Feasibility tolerance of the nonlinear rounding: the largest accepted violation of a
    /// derivative-bound, distance or task row, relative to the bound (default 1e-6, the
    /// independent checker's bound tolerance).
    pub violation_tol: f64,
    /// The largest accepted jump of a continuous derivative at a joint, relative to
    /// `max(1, |q⁽ᴺ⁾|)` (default 5e-5, half the checker's 1e-4).
    pub continuity_tol: f64,
    /// Worker threads for the candidates and regions of one plan, 1 to 1024 (default: rayon's
    /// global pool, one per core).
    pub threads: Option<usize>,
    /// Solve the restriction (and refinement) of a path guessed through the regions' centres
    /// beside the relaxation, when there is a spare core (default true). Results are the same
    /// either way; off, a plan does less work at once.
    pub speculate: bool,
    /// Convex plans: skip rounded paths whose chord bound (a lower bound on their cost) is above
    /// the guessed path's cost (default true). The result is never worse; off, every path is
    /// solved, for comparison.
    pub prune: bool,
    /// How far the nonlinear refinement goes (default [`Refinement::Tight`]).
    pub refinement: Refinement,
}

/// How far the nonlinear refinement of the candidates goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Refinement {
    /// Every candidate until its cost improves by less than 1e-4 (relative) per step, then the
    /// best one again until 1e-6: the last digits of the cost.
    #[default]
    Tight,
    /// Every candidate until its cost improves by less than 1e-2 per step, at most 25 convex
    /// solves, and no second run: a feasible trajectory within about 0.1-1 % of the tight
    /// cost in a fraction of the time, for replanning while the robot moves. The result is
    /// exactly as feasible (the same tolerances and check).
    Fast,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            time_limit_s: None,
            violation_tol: 1e-6,
            continuity_tol: 5e-5,
            threads: None,
            speculate: true,
            prune: true,
            refinement: Refinement::Tight,
        }
    }
}

/// Most worker threads a plan may ask for.
const MAX_THREADS: usize = 1024;

/// An invalid [`PlannerSettings`] value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("planner settings: {field} = {value}: {why}")]
pub struct SettingsError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// Why it is refused.
    pub why: &'static str,
}

impl PlannerSettings {
    /// Checks every value: tolerances finite and in (0, 1), a time limit ≥ 0, 1 to 1024
    /// threads.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let bad = |field, value: String, why| Err(SettingsError { field, value, why });
        if let Some(t) = self.time_limit_s.filter(|t| t.is_nan() || *t < 0.0) {
            return bad("time_limit_s", t.to_string(), "must be ≥ 0 s");
        }
        for (field, v) in [("violation_tol", self.violation_tol), ("continuity_tol", self.continuity_tol)] {
            if !(v > 0.0 && v < 1.0) {
                return bad(field, v.to_string(), "must be in (0, 1)");
            }
        }
        if let Some(n) = self.threads.filter(|n| !(1..=MAX_THREADS).contains(n)) {
            return bad("threads", n.to_string(), "must be in 1 ..= 1024");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_bad_values_are_named() {
        assert_eq!(PlannerSettings::default().validate(), Ok(()));
        let cases = [
            (PlannerSettings { time_limit_s: Some(f64::NAN), ..Default::default() }, "time_limit_s"),
            (PlannerSettings { time_limit_s: Some(-1.0), ..Default::default() }, "time_limit_s"),
            (PlannerSettings { violation_tol: 0.0, ..Default::default() }, "violation_tol"),
            (PlannerSettings { continuity_tol: f64::INFINITY, ..Default::default() }, "continuity_tol"),
            (PlannerSettings { threads: Some(0), ..Default::default() }, "threads"),
            (PlannerSettings { threads: Some(1 << 30), ..Default::default() }, "threads"),
        ];
        for (s, field) in cases {
            let e = s.validate().expect_err(field);
            assert_eq!(e.field, field);
            assert!(e.to_string().starts_with(&format!("planner settings: {field} = ")), "{e}");
        }
    }
}
