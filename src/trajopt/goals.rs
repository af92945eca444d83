//! Task-space goals on point subgraphs, made convex (thesis 3.2.5): the goal's points become
//! IK solutions found from the Chebyshev centres of the regions next to it, and then the
//! wrapped copies of regions on continuous joints are added. A problem reader calls
//! [`prepare_robot`] once, after parsing.

use super::check::set_violation;
use super::problem::{Connection, Subgraph};
use super::robot_setup::RobotSetup;
use super::wraparound::wrap_continuous;
use crate::geometry::ConvexSet;
use nalgebra::DVector;

/// A task on a point subgraph whose points are to be replaced by IK solutions.
#[derive(Debug, Clone, PartialEq)]
pub struct IkGoal {
    /// Index into [`RobotSetup::tasks`].
    pub task: usize,
    /// True: the nonlinear rounding frees the point and enforces the task instead
    /// (`"goal": "task"`); false: the trajectory ends at the IK solution (`"ik"`).
    pub release: bool,
}

/// Why a robot problem could not be prepared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrepareError {
    /// No IK solution of a goal's task lies in a region next to its subgraph.
    #[error("no IK solution of this task lies in a region next to subgraph '{subgraph}' ({seeds} seeds tried: the Chebyshev centres of {regions} regions and the subgraph's own points)")]
    NoIkSolution {
        /// Index of the task.
        task: usize,
        /// Name of its subgraph.
        subgraph: String,
        /// Seeds tried.
        seeds: usize,
        /// Regions next to the subgraph.
        regions: usize,
    },
    /// The regions cannot be wrapped around the continuous joints.
    #[error("{0}")]
    Wraparound(String),
}

/// Replaces the points of every goal's subgraph by IK solutions (releasing the subgraph when
/// asked), then adds the wrapped copies of regions on continuous joints.
pub fn prepare_robot(
    setup: &mut RobotSetup,
    goals: &[IkGoal],
    subgraphs: &mut [Subgraph],
    connections: &[Connection],
    target: usize,
) -> Result<(), PrepareError> {
    for goal in goals {
        let gi = setup.tasks[goal.task].subgraph;
        let points = ik_surrogate(setup, goal.task, subgraphs, connections)?;
        subgraphs[gi].regions = points.into_iter().map(ConvexSet::Point).collect();
        if goal.release && !setup.released.contains(&gi) {
            setup.released.push(gi);
        }
    }
    let coordinates = setup.body.coordinates();
    let continuous: Vec<usize> = (0..coordinates.len()).filter(|&c| coordinates[c].continuous).collect();
    let names: Vec<String> = coordinates.into_iter().map(|c| c.name).collect();
    wrap_continuous(subgraphs, &continuous, &names, target).map_err(PrepareError::Wraparound)
}

/// IK solutions for task `ti` (on a point subgraph) from the Chebyshev centres of the regions
/// next to it and from its own points, kept when inside such a region.
fn ik_surrogate(
    setup: &RobotSetup,
    ti: usize,
    subgraphs: &[Subgraph],
    connections: &[Connection],
) -> Result<Vec<DVector<f64>>, PrepareError> {
    let task = &setup.tasks[ti];
    let gi = task.subgraph;
    let neighbours = connections.iter().filter_map(|c| {
        if c.to == gi {
            Some(c.from)
        } else if c.from == gi {
            Some(c.to)
        } else {
            None
        }
    });
    let regions: Vec<&ConvexSet> = neighbours.flat_map(|n| subgraphs[n].regions.iter()).collect();
    let mut seeds: Vec<DVector<f64>> =
        regions.iter().filter_map(|r| r.chebyshev_center().ok().flatten().map(|(c, _)| c)).collect();
    seeds.extend(subgraphs[gi].regions.iter().filter_map(|r| match r {
        ConvexSet::Point(p) => Some(p.clone()),
        _ => None,
    }));
    let target = task.position_target();
    let orientation = task.orientation.as_ref().map(|(r, _)| r);
    let mut out: Vec<DVector<f64>> = Vec::new();
    for seed in &seeds {
        let Some(q) = target.and_then(|t| setup.body.solve_ik(&task.frame, &t, orientation, seed.as_slice()))
        else {
            continue;
        };
        let q = DVector::from_vec(q);
        let inside = regions.iter().any(|r| set_violation(r, &q) <= 1e-9);
        if inside && !out.iter().any(|o| (o - &q).amax() < 1e-6) {
            out.push(q);
        }
    }
    if out.is_empty() {
        return Err(PrepareError::NoIkSolution {
            task: ti,
            subgraph: subgraphs[gi].name.clone(),
            seeds: seeds.len(),
            regions: regions.len(),
        });
    }
    Ok(out)
}
