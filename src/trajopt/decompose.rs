//! Series decomposition: a connection through a single point, with nothing coupling its two
//! sides but that point, that every source–target route must take, splits the problem into
//! independent stages (e.g. the legs of a multi-waypoint tour). Solving the stages one by one
//! gives exactly the optimum of the whole, with much smaller relaxations.

use super::problem::{Connection, CostWeights, EdgeRule, Problem, Subgraph};
use crate::geometry::ConvexSet;
use nalgebra::DVector;

/// One stage: a problem of its own, and where its subgraphs came from.
#[derive(Debug, Clone)]
pub struct Stage {
    /// The stage's problem (its source/target may be synthetic point subgraphs).
    pub problem: Problem,
    /// For each subgraph of the stage, its index in the original problem (None if synthetic).
    pub origin: Vec<Option<usize>>,
}

/// The connection's pinned point, when it decouples its two sides: a point subspace, and any
/// continuity across it implied by zero derivatives on both sides.
fn pinned_point(c: &Connection) -> Option<&DVector<f64>> {
    match &c.subspace {
        Some(ConvexSet::Point(x)) if c.continuity_order <= c.zero_derivatives => Some(x),
        _ => None,
    }
}

/// Subgraphs reachable from the source without using connection `skip`.
fn reachable(p: &Problem, skip: Option<usize>) -> Vec<bool> {
    let mut seen = vec![false; p.subgraphs.len()];
    let mut stack = vec![p.source];
    seen[p.source] = true;
    while let Some(g) = stack.pop() {
        for (ci, c) in p.connections.iter().enumerate() {
            if Some(ci) != skip && c.from == g && !seen[c.to] {
                seen[c.to] = true;
                stack.push(c.to);
            }
        }
    }
    seen
}

fn point_subgraph(name: String, x: &DVector<f64>) -> Subgraph {
    Subgraph {
        name,
        order: 0,
        h_min: 0.0,
        h_max: 0.0,
        regions: vec![ConvexSet::Point(x.clone())],
        edges: EdgeRule::Intersecting,
        costs: CostWeights::default(),
        velocity_bounds: None,
        derivative_bounds: Vec::new(),
        continuity_order: 0,
    }
}

/// Splits `p` at every decoupling bridge; None when there is none.
pub fn series_stages(p: &Problem) -> Option<Vec<Stage>> {
    // Bridges: pinned connections whose removal disconnects the target, and whose "before"
    // side is never re-entered from the "after" side.
    let mut cuts: Vec<(usize, Vec<bool>)> = Vec::new();
    for (ci, c) in p.connections.iter().enumerate() {
        if pinned_point(c).is_none() || p.subgraphs[c.from].order == 0 || p.subgraphs[c.to].order == 0 {
            continue;
        }
        let before = reachable(p, Some(ci));
        if before[p.target] || !before[c.from] {
            continue;
        }
        let reenters = p.connections.iter().any(|d| !before[d.from] && before[d.to]);
        // No other connection can leave the "before" side: its head would be reachable.
        if !reenters {
            cuts.push((ci, before));
        }
    }
    if cuts.is_empty() {
        return None;
    }
    cuts.sort_by_key(|(_, before)| before.iter().filter(|b| **b).count());
    let n = p.subgraphs.len();
    let mut stages = Vec::with_capacity(cuts.len() + 1);
    let mut prev: Option<(usize, Vec<bool>)> = None;
    for k in 0..=cuts.len() {
        let inside: Vec<bool> = (0..n)
            .map(|g| {
                let in_upper = k == cuts.len() || cuts[k].1[g];
                let in_lower = prev.as_ref().map(|(_, b)| b[g]).unwrap_or(false);
                in_upper && !in_lower
            })
            .collect();
        stages.push(make_stage(p, &inside, prev.as_ref().map(|(c, _)| *c), cuts.get(k).map(|(c, _)| *c)));
        if k < cuts.len() {
            prev = Some(cuts[k].clone());
        }
    }
    Some(stages)
}

/// The stage made of the subgraphs marked `inside`, entered through connection `entry`
/// (or starting at the source) and left through `exit` (or ending at the target).
fn make_stage(p: &Problem, inside: &[bool], entry: Option<usize>, exit: Option<usize>) -> Stage {
    let mut subgraphs = Vec::new();
    let mut origin = Vec::new();
    let mut index = vec![usize::MAX; p.subgraphs.len()];
    for (g, sg) in p.subgraphs.iter().enumerate().filter(|(g, _)| inside[*g]) {
        index[g] = subgraphs.len();
        subgraphs.push(sg.clone());
        origin.push(Some(g));
    }
    let mut connections: Vec<Connection> = p
        .connections
        .iter()
        .filter(|c| inside[c.from] && inside[c.to])
        .map(|c| Connection { from: index[c.from], to: index[c.to], ..c.clone() })
        .collect();
    let mut side = |ci: usize, is_entry: bool| -> usize {
        let c = &p.connections[ci];
        let x = pinned_point(c).cloned().unwrap_or_else(|| DVector::zeros(p.dimension));
        let name = format!("{}@{}", if is_entry { "entry" } else { "exit" }, ci);
        let g = subgraphs.len();
        subgraphs.push(point_subgraph(name, &x));
        origin.push(None);
        let (from, to) = if is_entry { (g, index[c.to]) } else { (index[c.from], g) };
        connections.push(Connection { from, to, subspace: None, continuity_order: 0, ..c.clone() });
        g
    };
    let source = match entry {
        Some(ci) => side(ci, true),
        None => index[p.source],
    };
    let target = match exit {
        Some(ci) => side(ci, false),
        None => index[p.target],
    };
    let problem = Problem { subgraphs, connections, source, target, ..p.clone() };
    Stage { problem, origin }
}
