//! Semantic checks of a parsed problem file and its conversion into [`Problem`].
//!
//! Decisions where the format spec is silent:
//! - `h_min`/`h_max` default to 1e-6 s and 20 s (Drake's `h_max`; `h_min > 0` keeps `q' = r'/h`
//!   defined); `0 < h_min ≤ h_max` is required.
//! - Point subgraphs (order 0) have duration 0 and take no defaults; their own `h_min`,
//!   `h_max`, `costs`, bounds and `continuity_order` are checked for form (finite, lengths,
//!   signs, `lb ≤ ub`) but have no effect: h_min = h_max = 0, no bounds, zero costs, C⁰.
//! - `defaults` may hold `h_min`, `h_max`, `costs`, `velocity_bounds`, `derivative_bounds`,
//!   `continuity_order`; each key replaces as a whole (a subgraph's `costs` replaces all of
//!   `defaults.costs`). Defaults are checked on their own even when no subgraph uses them.
//! - Absent cost weights are 0; weights must be ≥ 0. Regularization order n needs 1 ≤ n ≤ d.
//! - `derivative_bounds` orders N need 2 ≤ N ≤ d (order 1 is `velocity_bounds`); `h0 > 0`,
//!   default 1 s. `continuity_order` k needs k ≤ d (0 = plain C⁰, always imposed).
//! - Bézier orders are at most [`MAX_ORDER`] (64).
//! - Regions must be nonempty and bounded; subspaces and obstacles must be nonempty.
//! - Explicit `edges` must be in range, without self-loops or duplicates.
//! - Subgraph names must be nonempty and unique; `source ≠ target`; connections join two
//!   different subgraphs; `zero_derivatives` ≤ the order of every non-point side (0 if both
//!   are points); connection `velocity_bounds` need a non-point side; connection
//!   `continuity_order` k ≤ the order of every non-point side (0 if both are points; the
//!   spec's own example sets 2 on a joint into a point target: only the non-point side
//!   is constrained there).
//! - `min_distance ≥ 0` (default 0), `sample_step > 0` (optional), solver counts ≥ 1,
//!   `time_limit_s > 0` (optional).

use super::error::ProblemError;
use super::problem_file::{ConnectionFile, Num, ProblemFile, SolverFile, PROBLEM_FORMAT};
use super::sets::{self, SetUse};
use super::subgraph::{defaults, subgraph, Defaults};
use crate::trajopt::problem::{DerivativeSurrogate, RelaxationKind};
use crate::trajopt::{Connection, Problem, SolverOptions, Subgraph};

/// Default smallest segment duration, seconds.
pub const DEFAULT_H_MIN: f64 = 1e-6;
/// Default largest segment duration, seconds (as in Drake).
pub const DEFAULT_H_MAX: f64 = 20.0;
/// Largest Bézier order accepted (a guard against absurd allocations; practical orders
/// are below 15).
pub const MAX_ORDER: usize = 64;
/// Default characteristic time of derivative-bound surrogates, seconds.
pub const DEFAULT_H0: f64 = 1.0;

/// Checks a parsed file and builds the [`Problem`].
pub(crate) fn to_problem(f: &ProblemFile, base: Option<&std::path::Path>) -> Result<Problem, ProblemError> {
    if f.format != PROBLEM_FORMAT {
        return Err(ProblemError::Format { found: f.format.clone(), expected: PROBLEM_FORMAT });
    }
    let n = f.dimension;
    if n == 0 {
        return Err(ProblemError::invalid("dimension", "0 must be ≥ 1"));
    }
    let defaults = match &f.defaults {
        Some(d) => defaults(d, n)?,
        None => Defaults::default(),
    };
    if f.subgraphs.is_empty() {
        return Err(ProblemError::invalid("subgraphs", "is empty; a problem needs at least one subgraph"));
    }
    let mut subgraphs: Vec<Subgraph> = Vec::with_capacity(f.subgraphs.len());
    for (i, s) in f.subgraphs.iter().enumerate() {
        let sg = subgraph(i, s, &defaults, n)?;
        if let Some(j) = subgraphs.iter().position(|o| o.name == sg.name) {
            return Err(ProblemError::invalid(
                format!("subgraphs[{i}].name"),
                format!("`{}` is already the name of subgraphs[{j}]", sg.name),
            ));
        }
        subgraphs.push(sg);
    }
    let connections = f
        .connections
        .iter()
        .enumerate()
        .map(|(i, c)| connection(i, c, &subgraphs, n))
        .collect::<Result<Vec<_>, _>>()?;
    let source = lookup("source", &f.source, &subgraphs)?;
    let target = lookup("target", &f.target, &subgraphs)?;
    if source == target {
        return Err(ProblemError::invalid("target", format!("`{}` is also the source", f.target)));
    }
    let obstacles = f
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| sets::obstacle(&format!("obstacles[{i}]"), o, n))
        .collect::<Result<Vec<_>, _>>()?;
    let min_distance = match f.min_distance {
        Some(Num(d)) if d < 0.0 => {
            return Err(ProblemError::invalid("min_distance", format!("{d} must be ≥ 0")))
        }
        Some(Num(d)) => d,
        None => 0.0,
    };
    let sample_step = match f.sample_step {
        Some(Num(s)) if s <= 0.0 => {
            return Err(ProblemError::invalid("sample_step", format!("{s} must be > 0")))
        }
        s => s.map(|s| s.0),
    };
    let solver = solver(f.solver.as_ref())?;
    let robot = match &f.robot {
        Some(r) => Some(super::robot::robot_setup(r, base, n, &mut subgraphs, &connections, target)?),
        None => None,
    };
    Ok(Problem {
        dimension: n,
        subgraphs,
        connections,
        source,
        target,
        obstacles,
        min_distance,
        sample_step,
        solver,
        robot,
    })
}

/// Index of the subgraph called `name`, or an error at `path` listing the known names.
fn lookup(path: &str, name: &str, subgraphs: &[Subgraph]) -> Result<usize, ProblemError> {
    subgraphs.iter().position(|s| s.name == name).ok_or_else(|| ProblemError::UnknownSubgraph {
        path: path.to_string(),
        name: name.to_string(),
        known: subgraphs.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "),
    })
}

/// One connection, resolved against the subgraphs.
fn connection(
    i: usize,
    c: &ConnectionFile,
    subgraphs: &[Subgraph],
    n: usize,
) -> Result<Connection, ProblemError> {
    let p = format!("connections[{i}]");
    let from = lookup(&format!("{p}.from"), &c.from, subgraphs)?;
    let to = lookup(&format!("{p}.to"), &c.to, subgraphs)?;
    if from == to {
        return Err(ProblemError::invalid(
            &p,
            format!("from and to are both `{}`; a connection joins two different subgraphs", c.from),
        ));
    }
    let sides = [&subgraphs[from], &subgraphs[to]];
    let zero_derivatives = c.zero_derivatives.unwrap_or(0);
    if zero_derivatives > 0 {
        if sides.iter().all(|s| s.order == 0) {
            return Err(ProblemError::invalid(
                format!("{p}.zero_derivatives"),
                format!("{zero_derivatives}: both `{}` and `{}` are point subgraphs (order 0)", c.from, c.to),
            ));
        }
        if let Some(s) = sides.iter().find(|s| s.order > 0 && zero_derivatives > s.order) {
            return Err(ProblemError::invalid(
                format!("{p}.zero_derivatives"),
                format!("{zero_derivatives} exceeds the order {} of subgraph `{}`", s.order, s.name),
            ));
        }
    }
    let subspace = c
        .subspace
        .as_ref()
        .map(|r| sets::region(&format!("{p}.subspace"), r, n, SetUse::Constraint))
        .transpose()?;
    let velocity_bounds = match &c.velocity_bounds {
        Some(b) => {
            let path = format!("{p}.velocity_bounds");
            if sides.iter().all(|s| s.order == 0) {
                return Err(ProblemError::invalid(
                    path,
                    format!("both `{}` and `{}` are point subgraphs (order 0)", c.from, c.to),
                ));
            }
            Some(sets::bounds(&path, &b.lb, &b.ub, n)?)
        }
        None => None,
    };
    let continuity_order = c.continuity_order.unwrap_or(0);
    if continuity_order > 0 {
        if sides.iter().all(|s| s.order == 0) {
            return Err(ProblemError::invalid(
                format!("{p}.continuity_order"),
                format!("{continuity_order}: both `{}` and `{}` are point subgraphs (order 0)", c.from, c.to),
            ));
        }
        if let Some(s) = sides.iter().find(|s| s.order > 0 && continuity_order > s.order) {
            return Err(ProblemError::invalid(
                format!("{p}.continuity_order"),
                format!("{continuity_order} exceeds the order {} of subgraph `{}`", s.order, s.name),
            ));
        }
    }
    Ok(Connection { from, to, zero_derivatives, subspace, velocity_bounds, continuity_order })
}

/// Solver options with their defaults.
fn solver(s: Option<&SolverFile>) -> Result<SolverOptions, ProblemError> {
    let mut o = SolverOptions::default();
    let Some(s) = s else { return Ok(o) };
    let count = |key: &str, v: Option<usize>, default: usize| match v {
        Some(0) => Err(ProblemError::invalid(format!("solver.{key}"), "0 must be ≥ 1")),
        Some(v) => Ok(v),
        None => Ok(default),
    };
    o.nonlinear = s.nonlinear.unwrap_or(o.nonlinear);
    o.max_rounded_paths = count("max_rounded_paths", s.max_rounded_paths, o.max_rounded_paths)?;
    o.max_rounding_trials = count("max_rounding_trials", s.max_rounding_trials, o.max_rounding_trials)?;
    o.seed = s.seed.unwrap_or(o.seed);
    o.time_limit_s = match s.time_limit_s {
        Some(Num(t)) if t <= 0.0 => {
            return Err(ProblemError::invalid("solver.time_limit_s", format!("{t} must be > 0")))
        }
        t => t.map(|t| t.0),
    };
    o.local_search = s.local_search.unwrap_or(0);
    o.relaxation = match s.relaxation.as_deref() {
        None => o.relaxation,
        Some("fast") => RelaxationKind::Fast,
        Some("tight") => RelaxationKind::Tight,
        Some(other) => {
            return Err(ProblemError::invalid(
                "solver.relaxation",
                format!("`{other}` is not one of `fast`, `tight`"),
            ))
        }
    };
    let pieces = match s.mccormick_pieces {
        Some(0) => return Err(ProblemError::invalid("solver.mccormick_pieces", "0 must be ≥ 1")),
        Some(k) if k > 16 => {
            return Err(ProblemError::invalid("solver.mccormick_pieces", format!("{k} is more than 16")))
        }
        k => k.unwrap_or(3),
    };
    o.derivative_surrogate = match (s.derivative_surrogate.as_deref(), s.mccormick_pieces) {
        (None | Some("h0"), None) => DerivativeSurrogate::H0,
        (None | Some("h0"), Some(_)) => {
            return Err(ProblemError::invalid(
                "solver.mccormick_pieces",
                "given without `derivative_surrogate: mccormick`",
            ))
        }
        (Some("mccormick"), _) => DerivativeSurrogate::McCormick { pieces },
        (Some(other), _) => {
            return Err(ProblemError::invalid(
                "solver.derivative_surrogate",
                format!("`{other}` is not one of `h0`, `mccormick`"),
            ))
        }
    };
    Ok(o)
}
