//! The independent checker: verifies a trajectory against the problem's constraints from
//! the problem and the curves alone (it never looks at the solver's program). Bounds are
//! checked twice: on the control points of the derivative curves, which bound the curve for
//! all t (convex-hull property), and on dense samples.

mod robot;
use super::problem::{Bounds, Connection, Obstacle, Problem};
use super::trajectory::{Segment, Trajectory};
use crate::geometry::ConvexSet;
use nalgebra::DVector;

/// Absolute tolerance for sets and subspaces, in configuration units.
pub const SET_TOL: f64 = 1e-6;
/// Relative tolerance for derivative bounds and zero derivatives.
pub const BOUND_TOL: f64 = 1e-6;
/// Relative tolerance for C^k gaps at joints.
pub const CONTINUITY_TOL: f64 = 1e-4;
/// Samples per segment for the dense checks.
pub const SAMPLES_PER_SEGMENT: usize = 64;

/// The checker's verdict.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CheckReport {
    /// True when every constraint holds within tolerance.
    pub passed: bool,
    /// One per violated constraint.
    pub violations: Vec<Violation>,
    /// Worst observed values, e.g. the worst bound ratio, the worst C^k gap.
    pub metrics: Vec<(Metric, f64)>,
}

impl CheckReport {
    /// The worst value of `metric`, if it was measured.
    pub fn metric(&self, metric: Metric) -> Option<f64> {
        self.metrics.iter().find(|m| m.0 == metric).map(|m| m.1)
    }

    /// The violations' messages on one line, separated by `; `.
    pub fn summary(&self) -> String {
        self.violations.iter().map(|v| v.message.as_str()).collect::<Vec<_>>().join("; ")
    }
}

/// Which constraint a [`Violation`] breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViolationKind {
    /// The trajectory does not fit the problem: unknown subgraph or region, wrong order or
    /// dimension, non-finite values, no segments.
    Structure,
    /// A segment's duration outside `[h_min, h_max]`.
    Duration,
    /// A control point outside its region.
    Region,
    /// A bound on the `order`-th derivative (1: velocity).
    DerivativeBound {
        /// Derivative order.
        order: usize,
    },
    /// A jump of the `order`-th derivative at a joint (0: position).
    Continuity {
        /// Derivative order.
        order: usize,
    },
    /// A derivative a connection asks to be zero is not.
    ZeroDerivative {
        /// Derivative order.
        order: usize,
    },
    /// A connection's velocity bound at a joint.
    JointVelocity,
    /// A joint point outside its connection's subspace.
    Subspace,
    /// Segments that do not meet in time.
    Timing,
    /// Consecutive segments with no edge or connection between them.
    Edge,
    /// The trajectory does not start (end) in the source (target) subgraph.
    Terminal,
    /// Too close to an obstacle of a point-robot problem.
    Obstacle,
    /// The robot collides or comes closer than `min_distance` to the scene.
    RobotClearance,
    /// A task-space constraint.
    TaskSpace,
}

/// One violated constraint: what it is, and a line for people naming segment, quantity and
/// amount.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// The constraint.
    pub kind: ViolationKind,
    /// What happened, where and by how much.
    pub message: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// A measured quantity of a [`CheckReport`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Largest relative excess over the bound of the `order`-th derivative (1: velocity).
    BoundExcess {
        /// Derivative order.
        order: usize,
    },
    /// Largest distance of a control point outside its region.
    RegionViolation,
    /// Largest jump of the `order`-th derivative at a joint: absolute for the position
    /// (order 0), relative above.
    ContinuityGap {
        /// Derivative order.
        order: usize,
    },
    /// Largest relative value of a derivative that a connection asks to be zero.
    ZeroDerivative {
        /// Derivative order.
        order: usize,
    },
    /// Smallest distance to an obstacle (point robots).
    MinObstacleDistance,
    /// Smallest robot-scene signed distance every `check_dt` (m).
    MinRobotDistance,
    /// Smallest robot-scene signed distance at the distance samples (m).
    MinRobotDistanceAtSamples,
    /// Largest task-space row.
    TaskSpaceViolation,
}

impl Metric {
    /// The key in trajectory files.
    pub fn name(&self) -> String {
        match *self {
            Metric::BoundExcess { order: 1 } => "velocity_bound_excess_rel".into(),
            Metric::BoundExcess { order } => format!("derivative{order}_bound_excess_rel"),
            Metric::RegionViolation => "region_violation".into(),
            Metric::ContinuityGap { order: 0 } => "C0_gap".into(),
            Metric::ContinuityGap { order } => format!("C{order}_gap_rel"),
            Metric::ZeroDerivative { order } => format!("zero_derivative{order}_rel"),
            Metric::MinObstacleDistance => "min_obstacle_distance".into(),
            Metric::MinRobotDistance => "min_robot_distance_m".into(),
            Metric::MinRobotDistanceAtSamples => "min_robot_distance_at_samples_m".into(),
            Metric::TaskSpaceViolation => "task_space_violation".into(),
        }
    }
}

struct Checker<'a> {
    p: &'a Problem,
    report: CheckReport,
}

/// Violation of `x ∈ set` (0 inside), as a distance-like amount.
pub fn set_violation(set: &ConvexSet, x: &DVector<f64>) -> f64 {
    match set {
        ConvexSet::Point(p) => (x - p).amax(),
        ConvexSet::Box(b) => (0..x.len()).map(|j| (b.lb[j] - x[j]).max(x[j] - b.ub[j])).fold(0.0, f64::max),
        ConvexSet::HPolytope(h) => (0..h.a.nrows())
            .map(|i| {
                let row = h.a.row(i);
                (row.dot(&x.transpose()) - h.b[i]) / row.norm().max(1e-300)
            })
            .fold(0.0, f64::max),
    }
}

/// Largest violation of `lb ≤ x ≤ ub` relative to [`Bounds::scale`].
fn bound_violation(b: &Bounds, x: &DVector<f64>) -> f64 {
    (0..x.len())
        .map(|j| {
            let scale = b.scale(j);
            ((b.lb[j] - x[j]).max(x[j] - b.ub[j]) / scale).max(0.0)
        })
        .fold(0.0, f64::max)
}

impl Checker<'_> {
    fn fail(&mut self, kind: ViolationKind, message: String) {
        self.report.violations.push(Violation { kind, message });
    }

    /// Records `v` for `metric`, keeping the largest.
    fn metric(&mut self, metric: Metric, v: f64) {
        match self.report.metrics.iter_mut().find(|m| m.0 == metric) {
            Some(m) => m.1 = m.1.max(v),
            None => self.report.metrics.push((metric, v)),
        }
    }

    /// Checks `q⁽ᵏ⁾` of a segment against bounds: on control points and on samples.
    fn derivative_bounds(&mut self, i: usize, seg: &Segment, k: usize, b: &Bounds, what: &str) {
        let d = seg.curve.derivative(k);
        let scale = seg.duration.powi(k as i32);
        let mut worst_cp: f64 = 0.0;
        for c in 0..d.control_points.ncols() {
            worst_cp = worst_cp.max(bound_violation(b, &(d.control_points.column(c) / scale)));
        }
        let mut worst_sample: f64 = 0.0;
        for s in 0..=SAMPLES_PER_SEGMENT {
            let x = d.eval(s as f64 / SAMPLES_PER_SEGMENT as f64) / scale;
            worst_sample = worst_sample.max(bound_violation(b, &x));
        }
        self.metric(Metric::BoundExcess { order: k }, worst_cp.max(worst_sample));
        if worst_sample > BOUND_TOL {
            self.fail(
                ViolationKind::DerivativeBound { order: k },
                format!("segment {i}: {what} exceeds its bound by {worst_sample:.3e} (relative) at a sample"),
            );
        } else if worst_cp > BOUND_TOL {
            self.fail(
                ViolationKind::DerivativeBound { order: k },
                format!("segment {i}: {what} control points exceed the bound by {worst_cp:.3e} (relative)"),
            );
        }
    }

    fn segment(&mut self, i: usize, seg: &Segment) {
        let Some(g) = self.p.subgraphs.get(seg.subgraph) else {
            return self.fail(
                ViolationKind::Structure,
                format!("segment {i}: subgraph index {} does not exist", seg.subgraph),
            );
        };
        let Some(region) = g.regions.get(seg.region) else {
            return self.fail(
                ViolationKind::Structure,
                format!("segment {i}: region {} not in subgraph '{}'", seg.region, g.name),
            );
        };
        if seg.curve.order() != g.order || seg.curve.dim() != self.p.dimension {
            return self.fail(
                ViolationKind::Structure,
                format!(
                    "segment {i}: curve of order {} in dimension {}, expected {} and {}",
                    seg.curve.order(),
                    seg.curve.dim(),
                    g.order,
                    self.p.dimension
                ),
            );
        }
        if !seg.curve.control_points.iter().all(|v| v.is_finite()) || !seg.duration.is_finite() {
            return self.fail(
                ViolationKind::Structure,
                format!("segment {i}: non-finite control points or duration"),
            );
        }
        let h_tol = 1e-7 * g.h_max.max(1.0);
        if seg.duration < g.h_min - h_tol || seg.duration > g.h_max + h_tol || seg.duration <= 0.0 {
            self.fail(
                ViolationKind::Duration,
                format!("segment {i}: duration {} outside [{}, {}]", seg.duration, g.h_min, g.h_max),
            );
        }
        let worst = (0..=g.order)
            .map(|c| set_violation(region, &seg.curve.control_points.column(c).clone_owned()))
            .fold(0.0, f64::max);
        self.metric(Metric::RegionViolation, worst);
        if worst > SET_TOL {
            self.fail(
                ViolationKind::Region,
                format!(
                    "segment {i}: a control point is {worst:.3e} outside region {} of '{}'",
                    seg.region, g.name
                ),
            );
        }
        if let Some(v) = &g.velocity_bounds {
            self.derivative_bounds(i, seg, 1, v, "velocity");
        }
        for db in &g.derivative_bounds {
            self.derivative_bounds(i, seg, db.order, &db.bounds, &format!("derivative{}", db.order));
        }
    }

    /// C^k gap between the end of `a` and the start of `b`, relative.
    fn gap(a: &Segment, b: &Segment, k: usize) -> f64 {
        let (x, y) = (a.derivative_at(k, 1.0), b.derivative_at(k, 0.0));
        let scale = x.amax().max(y.amax()).max(1.0);
        (x - y).amax() / scale
    }

    fn continuity(&mut self, i: usize, a: &Segment, b: &Segment, k: usize) {
        for order in 1..=k {
            let gap = Self::gap(a, b, order);
            self.metric(Metric::ContinuityGap { order }, gap);
            if gap > CONTINUITY_TOL {
                self.fail(
                    ViolationKind::Continuity { order },
                    format!("joint {i}: derivative {order} jumps by {gap:.3e} (relative)"),
                );
            }
        }
    }

    /// Zero derivatives and joint velocity bounds of a connection at one end of a segment.
    fn joint_end(&mut self, what: &str, seg: &Segment, at_end: bool, c: &Connection) {
        let s = if at_end { 1.0 } else { 0.0 };
        for k in 1..=c.zero_derivatives.min(seg.curve.order()) {
            let d = seg.derivative_at(k, s);
            let scale = seg.curve.control_points.amax().max(1.0) / seg.duration.powi(k as i32);
            let rel = d.amax() / scale;
            self.metric(Metric::ZeroDerivative { order: k }, rel);
            if rel > BOUND_TOL {
                self.fail(
                    ViolationKind::ZeroDerivative { order: k },
                    format!("{what}: derivative {k} is {:.3e}, not zero", d.amax()),
                );
            }
        }
        if let Some(b) = &c.velocity_bounds {
            let v = seg.derivative_at(1, s);
            let ex = bound_violation(b, &v);
            if ex > BOUND_TOL {
                self.fail(
                    ViolationKind::JointVelocity,
                    format!("{what}: joint velocity exceeds the bound by {ex:.3e} (relative)"),
                );
            }
        }
    }

    fn in_subspace(&mut self, what: &str, c: &Connection, x: &DVector<f64>) {
        if let Some(s) = &c.subspace {
            let v = set_violation(s, x);
            if v > SET_TOL {
                self.fail(
                    ViolationKind::Subspace,
                    format!("{what}: joint point is {v:.3e} outside the connection's subspace"),
                );
            }
        }
    }

    /// Connections usable to go from subgraph `a` to subgraph `b` through `x`: direct, or via a
    /// point subgraph that contains `x`.
    fn route<'p>(p: &'p Problem, a: usize, b: usize, x: &DVector<f64>) -> Option<Vec<&'p Connection>> {
        if let Some(c) = p.connections.iter().find(|c| c.from == a && c.to == b) {
            return Some(vec![c]);
        }
        for c1 in p.connections.iter().filter(|c| c.from == a) {
            let mid = &p.subgraphs[c1.to];
            if mid.order != 0 || Self::point_violation(p, c1.to, x) > SET_TOL {
                continue;
            }
            if let Some(c2) = p.connections.iter().find(|c| c.from == c1.to && c.to == b) {
                return Some(vec![c1, c2]);
            }
        }
        None
    }

    fn joint(&mut self, i: usize, a: &Segment, b: &Segment) {
        let what = format!("joint {i}");
        if (b.t_start - a.t_end()).abs() > 1e-9 * a.t_end().abs().max(1.0) {
            self.fail(
                ViolationKind::Timing,
                format!(
                    "{what}: segment {} starts at t={} but segment {i} ends at t={}",
                    i + 1,
                    b.t_start,
                    a.t_end()
                ),
            );
        }
        let (x, y) = (a.curve.eval(1.0), b.curve.eval(0.0));
        let c0 = (&x - &y).amax();
        self.metric(Metric::ContinuityGap { order: 0 }, c0);
        if c0 > SET_TOL {
            self.fail(ViolationKind::Continuity { order: 0 }, format!("{what}: position jumps by {c0:.3e}"));
        }
        if a.subgraph == b.subgraph {
            let g = &self.p.subgraphs[a.subgraph];
            if let super::problem::EdgeRule::Explicit(pairs) = &g.edges {
                if !pairs.contains(&(a.region, b.region)) {
                    self.fail(
                        ViolationKind::Edge,
                        format!("{what}: no edge {} -> {} in subgraph '{}'", a.region, b.region, g.name),
                    );
                }
            }
            self.continuity(i, a, b, g.continuity_order);
            return;
        }
        let p = self.p;
        let Some(route) = Self::route(p, a.subgraph, b.subgraph, &x) else {
            let (na, nb) = (&p.subgraphs[a.subgraph].name, &p.subgraphs[b.subgraph].name);
            return self.fail(ViolationKind::Edge, format!("{what}: no connection from '{na}' to '{nb}'"));
        };
        let (first, last) = (route[0], route[route.len() - 1]);
        self.joint_end(&what, a, true, first);
        self.joint_end(&what, b, false, last);
        for c in &route {
            self.in_subspace(&what, c, &x);
        }
        if route.len() == 1 {
            self.continuity(i, a, b, first.continuity_order);
        }
    }

    /// How far `x` is from point subgraph `gi`: from its points, or for a task-space goal
    /// the nonlinear rounding frees, its largest task row.
    fn point_violation(p: &Problem, gi: usize, x: &DVector<f64>) -> f64 {
        if let Some(robot) = p.robot.as_deref().filter(|r| r.released.contains(&gi)) {
            return Self::task_goal_violation(robot, gi, x).max(0.0);
        }
        p.subgraphs[gi].regions.iter().map(|r| set_violation(r, x)).fold(f64::INFINITY, f64::min)
    }

    /// The start (or end) of the trajectory must be reachable from (to) the source (target).
    fn terminal(&mut self, seg: &Segment, is_start: bool) {
        let p = self.p;
        let (gi, s, what) = if is_start { (p.source, 0.0, "start") } else { (p.target, 1.0, "end") };
        let x = seg.curve.eval(s);
        if seg.subgraph == gi {
            return;
        }
        let g = &p.subgraphs[gi];
        let inside = Self::point_violation(p, gi, &x);
        if g.order != 0 || inside > SET_TOL {
            return self.fail(
                ViolationKind::Terminal,
                format!(
                    "{what}: trajectory {what} is not in the {what} subgraph '{}' (distance {inside:.3e})",
                    g.name
                ),
            );
        }
        let conn = p.connections.iter().find(|c| {
            if is_start {
                c.from == gi && c.to == seg.subgraph
            } else {
                c.from == seg.subgraph && c.to == gi
            }
        });
        match conn {
            Some(c) => {
                self.joint_end(what, seg, !is_start, c);
                self.in_subspace(what, c, &x);
            }
            None => self.fail(
                ViolationKind::Terminal,
                format!("{what}: no connection between '{}' and the first/last segment's subgraph", g.name),
            ),
        }
    }

    fn obstacles(&mut self, traj: &Trajectory) {
        if self.p.obstacles.is_empty() {
            return;
        }
        let mut worst = f64::INFINITY;
        for seg in &traj.segments {
            let n = match self.p.sample_step {
                Some(step) if step > 0.0 => {
                    let len: f64 = (0..seg.curve.order())
                        .map(|k| {
                            (seg.curve.control_points.column(k + 1) - seg.curve.control_points.column(k))
                                .norm()
                        })
                        .sum();
                    ((len / step).ceil() as usize).clamp(2, 10_000)
                }
                _ => SAMPLES_PER_SEGMENT,
            };
            for s in 0..=n {
                let x = seg.curve.eval(s as f64 / n as f64);
                for o in &self.p.obstacles {
                    worst = worst.min(obstacle_distance_lower_bound(o, &x));
                }
            }
        }
        self.metric(Metric::MinObstacleDistance, worst);
        if worst < self.p.min_distance - SET_TOL {
            self.fail(
                ViolationKind::Obstacle,
                format!(
                    "obstacles: trajectory comes within {worst:.4} of an obstacle (minimum {})",
                    self.p.min_distance
                ),
            );
        }
    }
}

/// A lower bound on the distance from `x` to an obstacle (exact for balls; for polytopes the
/// largest face separation, exact when the nearest point lies on a face's interior; negative inside).
pub fn obstacle_distance_lower_bound(o: &Obstacle, x: &DVector<f64>) -> f64 {
    match o {
        Obstacle::Ball { center, radius } => (x - center).norm() - radius,
        Obstacle::Polytope(set) => match set {
            ConvexSet::Point(p) => (x - p).norm(),
            ConvexSet::Box(b) => {
                let out = DVector::from_fn(x.len(), |j, _| (b.lb[j] - x[j]).max(x[j] - b.ub[j]).max(0.0));
                if out.amax() > 0.0 {
                    out.norm()
                } else {
                    set_violation(set, x)
                }
            }
            ConvexSet::HPolytope(_) => set_violation(set, x),
        },
    }
}

/// Checks `traj` against every constraint of `p`.
pub fn check_trajectory(p: &Problem, traj: &Trajectory) -> CheckReport {
    let mut c = Checker { p, report: CheckReport::default() };
    let direct = p.connections.iter().any(|k| k.from == p.source && k.to == p.target);
    if traj.segments.is_empty() && !direct {
        c.fail(ViolationKind::Structure, "trajectory has no segments".into());
    }
    for (i, seg) in traj.segments.iter().enumerate() {
        c.segment(i, seg);
    }
    if c.report.violations.is_empty() {
        for i in 1..traj.segments.len() {
            c.joint(i - 1, &traj.segments[i - 1], &traj.segments[i]);
        }
        if let (Some(first), Some(last)) = (traj.segments.first(), traj.segments.last()) {
            c.terminal(first, true);
            c.terminal(last, false);
        }
        c.obstacles(traj);
        c.robot(traj);
    }
    c.report.passed = c.report.violations.is_empty();
    c.report
}

#[cfg(test)]
mod tests {
    use super::{bound_violation, Bounds};
    use nalgebra::DVector;

    #[test]
    fn bounds_of_zero_measure_the_excess_absolutely() {
        // A joint held still (velocity bounds [0, 0]) and one bounded by ±2.
        let b = Bounds { lb: DVector::from_vec(vec![0.0, -2.0]), ub: DVector::from_vec(vec![0.0, 2.0]) };
        let v = |a: f64, c: f64| bound_violation(&b, &DVector::from_vec(vec![a, c]));
        assert!(v(1e-9, 0.0) <= 1e-8, "solver noise on a still joint is not a violation: {}", v(1e-9, 0.0));
        assert!((v(1e-3, 0.0) - 1e-3).abs() < 1e-12, "1e-3 on a still joint is 1e-3");
        assert!((v(0.0, 3.0) - 0.5).abs() < 1e-12, "3 against 2 is 50 % over");
    }
}
