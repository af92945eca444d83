//! GCS + TOPP baseline: time-optimal retiming of a trajectory's geometric path.
//!
//! A planned [`Trajectory`] is reduced to its geometric path ([`GeometricPath`]): its segments
//! back to back, segment `k` covering the path parameter `s ∈ [k, k+1]` with the local
//! parameter `σ = s − k`, so `q(s) = r_k(σ)`, `q'(s) = r_k'(σ)`, `q''(s) = r_k''(σ)` (the old
//! segment durations play no part). [`retime`] then finds the time-optimal `s(t)` under
//! per-joint velocity and acceleration bounds ([`PathBounds`]) by TOPP-RA (Pham & Pham 2018,
//! reachability analysis), see [`toppra`]. [`check_retimed`] samples the result densely and
//! reports the worst bound ratios, using only the path and the retimed output.
//!
//! Units: time in seconds; q in the configuration units of the problem (m or rad), so
//! velocities are in units/s and accelerations in units/s²; the path parameter `s` is
//! dimensionless (one unit per segment).

pub mod stop;
pub mod toppra;

pub use stop::{stop_along, stop_exists, Stop, StopError};
pub use toppra::{retime, Discretization, JunctionMode, RetimeSettings, Retimed, Sample};

use crate::bezier::BezierCurve;
use crate::trajopt::{Bounds, Problem, Trajectory};
use nalgebra::DVector;

/// Why a retiming could not be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetimeError {
    /// The trajectory (or list of curves) has no segment.
    #[error("empty path: the trajectory has no segments to retime")]
    EmptyPath,
    /// A value is not usable (NaN, lb > ub, grid size 0, …).
    #[error("bad input: {what}: {why}")]
    BadInput {
        /// Which input.
        what: String,
        /// What is wrong with it.
        why: String,
    },
    /// A vector or list has the wrong length.
    #[error("dimension mismatch: {what} has {found} entries, expected {expected}")]
    Dimension {
        /// Which input.
        what: String,
        /// The length required.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// The controllable set is empty at a grid point: no admissible motion passes there.
    #[error(
        "infeasible: empty controllable set at grid point {index} of 0..={last} (s = {s}, segment {segment}): {why}"
    )]
    Infeasible {
        /// Index of the grid point.
        index: usize,
        /// Index of the last grid point.
        last: usize,
        /// Its path parameter.
        s: f64,
        /// Its segment.
        segment: usize,
        /// What failed there.
        why: String,
    },
}

fn bad(what: impl Into<String>, why: impl Into<String>) -> RetimeError {
    RetimeError::BadInput { what: what.into(), why: why.into() }
}

/// Per-joint bounds on one stretch of the path; `None` leaves that quantity unconstrained.
/// Components may be infinite (unconstrained on that side) but not NaN, and `lb ≤ ub`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathBounds {
    /// Bounds on the joint velocities `q̇ = q'(s)·ṡ`, units/s.
    pub velocity: Option<Bounds>,
    /// Bounds on the joint accelerations `q̈ = q'(s)·s̈ + q''(s)·ṡ²`, units/s².
    pub acceleration: Option<Bounds>,
}

impl PathBounds {
    /// `|q̇_j| ≤ vmax` and `|q̈_j| ≤ amax` for each of the `dim` joints (units/s, units/s²).
    pub fn uniform(dim: usize, vmax: Option<f64>, amax: Option<f64>) -> Self {
        let sym = |m: f64| Bounds::symmetric(DVector::from_element(dim, m));
        PathBounds { velocity: vmax.map(sym), acceleration: amax.map(sym) }
    }

    /// The bounds of subgraph `index` of `problem`: its `velocity_bounds` and the intersection
    /// of its order-2 `derivative_bounds` (none if the index is out of range).
    pub fn of_subgraph(problem: &Problem, index: usize) -> Self {
        let Some(sg) = problem.subgraphs.get(index) else {
            return PathBounds::default();
        };
        let mut acceleration: Option<Bounds> = None;
        for d in sg.derivative_bounds.iter().filter(|d| d.order == 2) {
            acceleration = Some(match acceleration {
                None => d.bounds.clone(),
                Some(a) if a.lb.len() == d.bounds.lb.len() && a.ub.len() == d.bounds.ub.len() => Bounds {
                    lb: a.lb.zip_map(&d.bounds.lb, f64::max),
                    ub: a.ub.zip_map(&d.bounds.ub, f64::min),
                },
                Some(a) => a,
            });
        }
        PathBounds { velocity: sg.velocity_bounds.clone(), acceleration }
    }

    /// Checks lengths (`dim`), NaN, `lb ≤ ub`, `lb < +∞`, `ub > −∞`; `what` names the input.
    pub fn validate(&self, dim: usize, what: &str) -> Result<(), RetimeError> {
        for (name, b) in [("velocity", &self.velocity), ("acceleration", &self.acceleration)] {
            let Some(b) = b else { continue };
            for (side, v) in [("lb", &b.lb), ("ub", &b.ub)] {
                if v.len() != dim {
                    return Err(RetimeError::Dimension {
                        what: format!("{what}.{name}.{side}"),
                        expected: dim,
                        found: v.len(),
                    });
                }
            }
            for j in 0..dim {
                let (lb, ub) = (b.lb[j], b.ub[j]);
                let at = format!("{what}.{name}[{j}]");
                if lb.is_nan() || ub.is_nan() {
                    return Err(bad(at, "NaN bound"));
                }
                if lb > ub {
                    return Err(bad(at, format!("lb = {lb} > ub = {ub}")));
                }
                if lb == f64::INFINITY || ub == f64::NEG_INFINITY {
                    return Err(bad(at, format!("[{lb}, {ub}] admits no value")));
                }
            }
        }
        Ok(())
    }
}

/// The bounds of each segment of `trajectory` from its subgraph in `problem`
/// ([`PathBounds::of_subgraph`]), one entry per segment.
pub fn bounds_from_problem(problem: &Problem, trajectory: &Trajectory) -> Vec<PathBounds> {
    trajectory.segments.iter().map(|s| PathBounds::of_subgraph(problem, s.subgraph)).collect()
}

/// `q`, `q' = dq/ds` and `q'' = d²q/ds²` at one point of a [`GeometricPath`].
#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    /// Position, configuration units.
    pub q: DVector<f64>,
    /// First derivative w.r.t. the path parameter, units per unit of s.
    pub dq: DVector<f64>,
    /// Second derivative w.r.t. the path parameter, units per unit of s².
    pub ddq: DVector<f64>,
}

/// One Bézier piece with its derivative curves.
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    r: BezierCurve,
    d1: BezierCurve,
    d2: BezierCurve,
}

/// The geometric path of a piecewise-Bézier trajectory: `K` segments, segment `k` on
/// `s ∈ [k, k+1]` with `q(s) = r_k(s − k)`. At an interior integer `s = k` the plain
/// evaluation ([`GeometricPath::eval`]) takes segment `k` (right-continuous), at `s = K` the
/// last segment; [`GeometricPath::eval_in`] picks the side explicitly.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricPath {
    pieces: Vec<Piece>,
    dim: usize,
}

impl GeometricPath {
    /// A path from Bézier curves (same dimension ≥ 1, at least one control point each,
    /// finite control points).
    pub fn new(curves: Vec<BezierCurve>) -> Result<Self, RetimeError> {
        let Some(first) = curves.first() else {
            return Err(RetimeError::EmptyPath);
        };
        let dim = first.dim();
        if dim == 0 {
            return Err(bad("segments[0].control_points", "dimension 0"));
        }
        let mut pieces = Vec::with_capacity(curves.len());
        for (k, c) in curves.into_iter().enumerate() {
            let at = format!("segments[{k}].control_points");
            if c.dim() != dim {
                return Err(RetimeError::Dimension { what: at, expected: dim, found: c.dim() });
            }
            if c.control_points.ncols() == 0 {
                return Err(bad(at, "no control points"));
            }
            if c.control_points.iter().any(|v| !v.is_finite()) {
                return Err(bad(at, "non-finite control point"));
            }
            let (d1, d2) = (c.derivative(1), c.derivative(2));
            pieces.push(Piece { r: c, d1, d2 });
        }
        Ok(GeometricPath { pieces, dim })
    }

    /// The geometric path of `trajectory` (every segment, in order; durations are ignored).
    pub fn from_trajectory(trajectory: &Trajectory) -> Result<Self, RetimeError> {
        Self::new(trajectory.segments.iter().map(|s| s.curve.clone()).collect())
    }

    /// Number of segments `K`; the path parameter runs over `[0, K]`.
    pub fn segments(&self) -> usize {
        self.pieces.len()
    }

    /// Configuration-space dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// End of the path parameter interval, `K`.
    pub fn s_end(&self) -> f64 {
        self.pieces.len() as f64
    }

    /// The segment plain evaluation uses at `s` (clamped to `[0, K]`): `⌊s⌋`, the last one at `K`.
    pub fn segment_of(&self, s: f64) -> usize {
        let k = if s.is_nan() || s <= 0.0 { 0.0 } else { s.floor() };
        (k as usize).min(self.pieces.len().saturating_sub(1))
    }

    /// `q`, `q'`, `q''` on segment `k` (clamped to the last) at local parameter `σ`
    /// (clamped to `[0, 1]`).
    pub fn eval_in(&self, k: usize, sigma: f64) -> PathPoint {
        let p = &self.pieces[k.min(self.pieces.len() - 1)];
        let sigma = if sigma.is_nan() { 0.0 } else { sigma.clamp(0.0, 1.0) };
        PathPoint { q: p.r.eval(sigma), dq: p.d1.eval(sigma), ddq: p.d2.eval(sigma) }
    }

    /// Position only on segment `k` at `σ` (cheaper than [`Self::eval_in`]).
    pub fn position_in(&self, k: usize, sigma: f64) -> DVector<f64> {
        let p = &self.pieces[k.min(self.pieces.len() - 1)];
        p.r.eval(if sigma.is_nan() { 0.0 } else { sigma.clamp(0.0, 1.0) })
    }

    /// `q`, `q'`, `q''` at `s ∈ [0, K]` (clamped), on segment [`Self::segment_of`]`(s)`.
    pub fn eval(&self, s: f64) -> PathPoint {
        let k = self.segment_of(s);
        self.eval_in(k, s - k as f64)
    }

    /// `(r_{k−1}'(1), r_k'(0))`: the one-sided derivatives at the interior junction `s = k`.
    pub fn junction_derivatives(&self, k: usize) -> Option<(DVector<f64>, DVector<f64>)> {
        if k == 0 || k >= self.pieces.len() {
            return None;
        }
        Some((self.pieces[k - 1].d1.eval(1.0), self.pieces[k].d1.eval(0.0)))
    }
}

/// What [`check_retimed`] found. Ratios are `|value| / bound` on the side the value lies
/// (1 = on the bound; a value outside a bound that excludes it counts as `1 + excess/|bound|`);
/// 0 when a quantity has no bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct RetimeCheck {
    /// Worst velocity ratio over the samples, from `q̇ = q'ṡ`.
    pub max_velocity_ratio: f64,
    /// Worst acceleration ratio over the samples, from `q̈ = q's̈ + q''ṡ²`.
    pub max_acceleration_ratio: f64,
    /// Worst acceleration ratio of second differences of the sampled positions,
    /// `(q(t+h) − 2q(t) + q(t−h))/h²` with `h` the sample spacing: a weighted mean of `q̈`
    /// over `[t−h, t+h]` when `q̇` is continuous, so it only exceeds the analytic ratio where the
    /// velocity jumps (a hidden infinite acceleration, e.g. at a corner passed at speed).
    pub max_fd_acceleration_ratio: f64,
    /// Time of the worst of the three ratios, seconds.
    pub worst_time: f64,
    /// Number of sample times.
    pub samples: usize,
    /// The tolerance used: passes when every ratio is ≤ 1 + tolerance.
    pub tolerance: f64,
    /// Whether every ratio is ≤ 1 + tolerance.
    pub passed: bool,
}

/// Ratio of `v` to the bound `[lb, ub]` on its side (see [`RetimeCheck`]).
fn bound_ratio(v: f64, lb: f64, ub: f64) -> f64 {
    let side = if v > 0.0 {
        if ub > 0.0 {
            v / ub
        } else {
            f64::INFINITY
        }
    } else if v < 0.0 {
        if lb < 0.0 {
            v / lb
        } else {
            f64::INFINITY
        }
    } else if lb <= 0.0 && ub >= 0.0 {
        0.0
    } else {
        f64::INFINITY
    };
    let excess = (lb - v).max(v - ub);
    if excess > 0.0 {
        let scale = lb.abs().max(ub.abs());
        let outside = if scale.is_finite() && scale > 0.0 { 1.0 + excess / scale } else { f64::INFINITY };
        side.max(outside)
    } else {
        side
    }
}

/// Worst ratio of the vector `v` to `b` (0 without bounds); NaN counts as infinitely bad.
fn vector_ratio(v: &DVector<f64>, b: Option<&Bounds>) -> f64 {
    let Some(b) = b else { return 0.0 };
    let mut worst = 0.0f64;
    for j in 0..v.len().min(b.lb.len()).min(b.ub.len()) {
        let r = bound_ratio(v[j], b.lb[j], b.ub[j]);
        worst = if r.is_nan() { f64::INFINITY } else { worst.max(r) };
    }
    worst
}

/// The bounds that apply to segment `k` (one shared entry or one per segment).
fn bounds_of(bounds: &[PathBounds], k: usize) -> &PathBounds {
    if bounds.len() == 1 {
        &bounds[0]
    } else {
        &bounds[k.min(bounds.len() - 1)]
    }
}

/// Validates a bounds list for `path`: one shared entry or one per segment.
pub(crate) fn validate_bounds(path: &GeometricPath, bounds: &[PathBounds]) -> Result<(), RetimeError> {
    if bounds.len() != 1 && bounds.len() != path.segments() {
        return Err(RetimeError::Dimension {
            what: "bounds (one shared entry, or one per segment)".into(),
            expected: path.segments(),
            found: bounds.len(),
        });
    }
    for (k, b) in bounds.iter().enumerate() {
        b.validate(path.dim(), &format!("bounds[{k}]"))?;
    }
    Ok(())
}

/// Segments whose bounds apply at path parameter `s`: both neighbours within 1e-9 of an
/// interior junction, else the one containing `s`.
fn segments_at(path: &GeometricPath, s: f64) -> Vec<usize> {
    let k = path.segment_of(s);
    let near = s.round();
    if (s - near).abs() <= 1e-9 && near >= 1.0 && near < path.s_end() {
        let j = near as usize;
        vec![j - 1, j]
    } else {
        vec![k]
    }
}

/// Independent check of a retimed trajectory against `bounds` (one shared [`PathBounds`] or
/// one per segment): samples `samples` (at least 2; 0 picks `max(2000, 8·grid intervals)`)
/// uniform times plus every grid time, evaluates `q̇`, `q̈` from the retimed `s(t)` and the path,
/// and second differences of the positions (see [`RetimeCheck`]). At a junction the stricter of
/// the two segments' bounds applies to the analytic values; for the second differences the
/// loosest bound of the segments touched by `[t−h, t+h]`. It uses only [`Retimed::state_at`],
/// [`Retimed::position_at`] and [`Retimed::path_parameter_at`], not the solver's internals.
pub fn check_retimed(
    retimed: &Retimed,
    bounds: &[PathBounds],
    samples: usize,
    tolerance: f64,
) -> Result<RetimeCheck, RetimeError> {
    let path = retimed.path();
    validate_bounds(path, bounds)?;
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(bad("tolerance", format!("{tolerance} is not a finite number ≥ 0")));
    }
    let intervals = retimed.s.len().saturating_sub(1);
    let m = if samples == 0 { 2000.max(8 * intervals) } else { samples.max(2) };
    let total = retimed.duration;
    let h = total / (m - 1) as f64;
    let mut times: Vec<f64> = (0..m).map(|i| total * i as f64 / (m - 1) as f64).collect();
    times.extend(retimed.t.iter().copied());
    let (mut vmax, mut amax, mut fdmax, mut worst_t, mut worst) = (0.0f64, 0.0f64, 0.0f64, 0.0, 0.0f64);
    for (idx, &t) in times.iter().enumerate() {
        let (s, _, _) = retimed.path_parameter_at(t);
        let (_, qd, qdd) = retimed.state_at(t);
        let segs = segments_at(path, s);
        let vr = segs
            .iter()
            .map(|&k| vector_ratio(&qd, bounds_of(bounds, k).velocity.as_ref()))
            .fold(0.0, f64::max);
        let ar = segs
            .iter()
            .map(|&k| vector_ratio(&qdd, bounds_of(bounds, k).acceleration.as_ref()))
            .fold(0.0, f64::max);
        vmax = vmax.max(vr);
        amax = amax.max(ar);
        let mut here = vr.max(ar);
        // Second differences on the uniform samples only (their spacing is h).
        if idx < m && h > 0.0 {
            let (tm, tp) = ((t - h).max(0.0), (t + h).min(total));
            let (qm, q0, qp) = (retimed.position_at(tm), retimed.position_at(t), retimed.position_at(tp));
            // Before the start and after the end the trajectory rests, so a clamped neighbour
            // is the right value for the full step h.
            let fd = (qp - 2.0 * q0 + qm) / (h * h);
            let mut touched: Vec<usize> = Vec::new();
            for tt in [tm, t, tp] {
                for k in segments_at(path, retimed.path_parameter_at(tt).0) {
                    if !touched.contains(&k) {
                        touched.push(k);
                    }
                }
            }
            let fr = touched
                .iter()
                .map(|&k| vector_ratio(&fd, bounds_of(bounds, k).acceleration.as_ref()))
                .fold(f64::INFINITY, f64::min);
            fdmax = fdmax.max(fr);
            here = here.max(fr);
        }
        if here > worst {
            worst = here;
            worst_t = t;
        }
    }
    let passed = [vmax, amax, fdmax].iter().all(|&r| r <= 1.0 + tolerance);
    Ok(RetimeCheck {
        max_velocity_ratio: vmax,
        max_acceleration_ratio: amax,
        max_fd_acceleration_ratio: fdmax,
        worst_time: worst_t,
        samples: times.len(),
        tolerance,
        passed,
    })
}
