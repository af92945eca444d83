//! Subgraphs of a problem file: `defaults`, costs, bounds, edges, and the order checks.

use super::error::ProblemError;
use super::problem_file::{
    BoundsFile, CostsFile, DefaultsFile, DerivativeBoundFile, EdgesFile, Num, SubgraphFile,
};
use super::sets::{self, SetUse};
use super::validate::{DEFAULT_H0, DEFAULT_H_MAX, DEFAULT_H_MIN, MAX_ORDER};
use crate::trajopt::{Bounds, CostWeights, DerivativeBound, EdgeRule, Subgraph};

/// A value together with the JSON path it came from (a subgraph's own key or `defaults.…`).
#[derive(Debug, Clone)]
pub(crate) struct Sourced<T> {
    value: T,
    path: String,
}

/// `defaults`, checked on their own.
#[derive(Debug, Default)]
pub(crate) struct Defaults {
    h_min: Option<Sourced<f64>>,
    h_max: Option<Sourced<f64>>,
    costs: Option<Sourced<CostWeights>>,
    velocity_bounds: Option<Sourced<Bounds>>,
    derivative_bounds: Option<Sourced<Vec<DerivativeBound>>>,
    continuity_order: Option<Sourced<usize>>,
}

/// Checks `defaults` for what does not depend on a subgraph.
pub(crate) fn defaults(d: &DefaultsFile, n: usize) -> Result<Defaults, ProblemError> {
    let at = |k: &str| format!("defaults.{k}");
    Ok(Defaults {
        h_min: d.h_min.map(|v| Sourced { value: v.0, path: at("h_min") }),
        h_max: d.h_max.map(|v| Sourced { value: v.0, path: at("h_max") }),
        costs: d.costs.as_ref().map(|c| costs(&at("costs"), c)).transpose()?,
        velocity_bounds: d
            .velocity_bounds
            .as_ref()
            .map(|b| bounds(&at("velocity_bounds"), b, n))
            .transpose()?,
        derivative_bounds: d
            .derivative_bounds
            .as_ref()
            .map(|b| derivative_bounds(&at("derivative_bounds"), b, n))
            .transpose()?,
        continuity_order: d.continuity_order.map(|k| Sourced { value: k, path: at("continuity_order") }),
    })
}

/// Velocity-style bounds at `path`.
fn bounds(path: &str, b: &BoundsFile, n: usize) -> Result<Sourced<Bounds>, ProblemError> {
    Ok(Sourced { value: sets::bounds(path, &b.lb, &b.ub, n)?, path: path.to_string() })
}

/// Cost weights at `path`, checked for sign and regularization order ≥ 1.
fn costs(path: &str, c: &CostsFile) -> Result<Sourced<CostWeights>, ProblemError> {
    let weight = |key: &str, w: Option<Num>| -> Result<f64, ProblemError> {
        match w {
            Some(Num(w)) if w < 0.0 => {
                Err(ProblemError::invalid(format!("{path}.{key}"), format!("{w} must be ≥ 0")))
            }
            Some(Num(w)) => Ok(w),
            None => Ok(0.0),
        }
    };
    let mut reg = Vec::new();
    for (k, r) in c.derivative_regularization.iter().flatten().enumerate() {
        let p = format!("{path}.derivative_regularization[{k}]");
        if r.order == 0 {
            return Err(ProblemError::invalid(
                format!("{p}.order"),
                "0 must be ≥ 1 (use path_length for the path)",
            ));
        }
        reg.push((r.order, weight(&format!("derivative_regularization[{k}].weight"), Some(r.weight))?));
    }
    let value = CostWeights {
        time: weight("time", c.time)?,
        path_length: weight("path_length", c.path_length)?,
        derivative_regularization: reg,
    };
    Ok(Sourced { value, path: path.to_string() })
}

/// Derivative bounds at `path`: order ≥ 2, `lb ≤ ub`, `h0 > 0`.
fn derivative_bounds(
    path: &str,
    list: &[DerivativeBoundFile],
    n: usize,
) -> Result<Sourced<Vec<DerivativeBound>>, ProblemError> {
    let mut out = Vec::with_capacity(list.len());
    for (k, d) in list.iter().enumerate() {
        let p = format!("{path}[{k}]");
        if d.order < 2 {
            return Err(ProblemError::invalid(
                format!("{p}.order"),
                format!("{} must be ≥ 2 (bound the first derivative with velocity_bounds)", d.order),
            ));
        }
        let bounds = sets::bounds(&p, &d.lb, &d.ub, n)?;
        let h0 = match d.h0 {
            Some(Num(h)) if h <= 0.0 => {
                return Err(ProblemError::invalid(format!("{p}.h0"), format!("{h} must be > 0")))
            }
            Some(Num(h)) => h,
            None => DEFAULT_H0,
        };
        out.push(DerivativeBound { order: d.order, bounds, h0 });
    }
    Ok(Sourced { value: out, path: path.to_string() })
}

/// One subgraph, with defaults applied and order-dependent checks.
pub(crate) fn subgraph(
    i: usize,
    s: &SubgraphFile,
    defaults: &Defaults,
    n: usize,
) -> Result<Subgraph, ProblemError> {
    let p = format!("subgraphs[{i}]");
    if s.name.is_empty() {
        return Err(ProblemError::invalid(format!("{p}.name"), "must not be empty"));
    }
    if s.regions.is_empty() {
        return Err(ProblemError::invalid(
            format!("{p}.regions"),
            "is empty; a subgraph needs at least one region",
        ));
    }
    let regions = s
        .regions
        .iter()
        .enumerate()
        .map(|(r, reg)| sets::region(&format!("{p}.regions[{r}]"), reg, n, SetUse::Region))
        .collect::<Result<Vec<_>, _>>()?;
    let edges = edges(&p, s.edges.as_ref(), regions.len())?;
    let d = s.order;
    if d > MAX_ORDER {
        return Err(ProblemError::invalid(
            format!("{p}.order"),
            format!("{d} exceeds the largest supported order {MAX_ORDER}"),
        ));
    }
    let own_costs = s.costs.as_ref().map(|c| costs(&format!("{p}.costs"), c)).transpose()?;
    let own_vel =
        s.velocity_bounds.as_ref().map(|b| bounds(&format!("{p}.velocity_bounds"), b, n)).transpose()?;
    let own_der = s
        .derivative_bounds
        .as_ref()
        .map(|b| derivative_bounds(&format!("{p}.derivative_bounds"), b, n))
        .transpose()?;
    let mut sg = Subgraph {
        name: s.name.clone(),
        order: d,
        h_min: 0.0,
        h_max: 0.0,
        regions,
        edges,
        costs: CostWeights::default(),
        velocity_bounds: None,
        derivative_bounds: Vec::new(),
        continuity_order: 0,
    };
    if d == 0 {
        // Duration 0: the keys above were checked for form but have no effect.
        return Ok(sg);
    }
    let own = |v: Option<Num>, key: &str| v.map(|v| Sourced { value: v.0, path: format!("{p}.{key}") });
    let h_min = own(s.h_min, "h_min").or_else(|| defaults.h_min.clone());
    let h_max = own(s.h_max, "h_max").or_else(|| defaults.h_max.clone());
    sg.h_min = h_min.as_ref().map_or(DEFAULT_H_MIN, |h| h.value);
    sg.h_max = h_max.as_ref().map_or(DEFAULT_H_MAX, |h| h.value);
    if sg.h_min <= 0.0 {
        let path = h_min.map_or(format!("{p}.h_min"), |h| h.path);
        return Err(ProblemError::invalid(path, format!("{} must be > 0", sg.h_min)));
    }
    if sg.h_min > sg.h_max {
        return Err(ProblemError::invalid(&p, format!("h_min={} > h_max={}", sg.h_min, sg.h_max)));
    }
    if let Some(c) = own_costs.or_else(|| defaults.costs.clone()) {
        check_regularization(&c, &s.name, d)?;
        sg.costs = c.value;
    }
    sg.velocity_bounds = own_vel.or_else(|| defaults.velocity_bounds.clone()).map(|b| b.value);
    if let Some(list) = own_der.or_else(|| defaults.derivative_bounds.clone()) {
        for (k, b) in list.value.iter().enumerate() {
            if b.order > d {
                return Err(ProblemError::invalid(
                    format!("{}[{k}].order", list.path),
                    format!("{} exceeds the order {d} of subgraph `{}`", b.order, s.name),
                ));
            }
        }
        sg.derivative_bounds = list.value;
    }
    let own_k = s.continuity_order.map(|k| Sourced { value: k, path: format!("{p}.continuity_order") });
    if let Some(k) = own_k.or_else(|| defaults.continuity_order.clone()) {
        if k.value > d {
            return Err(ProblemError::invalid(
                k.path,
                format!("{} exceeds the order {d} of subgraph `{}`", k.value, s.name),
            ));
        }
        sg.continuity_order = k.value;
    }
    Ok(sg)
}

/// Regularization orders must not exceed the subgraph's order `d`.
fn check_regularization(c: &Sourced<CostWeights>, name: &str, d: usize) -> Result<(), ProblemError> {
    for (k, &(order, _)) in c.value.derivative_regularization.iter().enumerate() {
        if order > d {
            return Err(ProblemError::invalid(
                format!("{}.derivative_regularization[{k}].order", c.path),
                format!("{order} exceeds the order {d} of subgraph `{name}`"),
            ));
        }
    }
    Ok(())
}

/// The edge rule of subgraph `p` with `m` regions.
fn edges(p: &str, e: Option<&EdgesFile>, m: usize) -> Result<EdgeRule, ProblemError> {
    let pairs = match e {
        None | Some(EdgesFile::Intersecting) => return Ok(EdgeRule::Intersecting),
        Some(EdgesFile::Explicit(pairs)) => pairs,
    };
    let mut out: Vec<(usize, usize)> = Vec::with_capacity(pairs.len());
    for (k, pair) in pairs.iter().enumerate() {
        let at = format!("{p}.edges[{k}]");
        let &[i, j] = pair.as_slice() else {
            return Err(ProblemError::invalid(
                at,
                format!("{pair:?} is not a pair [i, j] of region indices"),
            ));
        };
        if let Some(bad) = [i, j].into_iter().find(|&x| x >= m) {
            return Err(ProblemError::invalid(
                at,
                format!("[{i}, {j}]: region index {bad} is out of range (the subgraph has {m} regions)"),
            ));
        }
        if i == j {
            return Err(ProblemError::invalid(at, format!("[{i}, {j}] joins a region to itself")));
        }
        if let Some(first) = out.iter().position(|&q| q == (i, j)) {
            return Err(ProblemError::invalid(at, format!("[{i}, {j}] repeats {p}.edges[{first}]")));
        }
        out.push((i, j));
    }
    Ok(EdgeRule::Explicit(out))
}
