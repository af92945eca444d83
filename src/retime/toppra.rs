//! TOPP-RA: time-optimal path parameterization by reachability analysis (Pham & Pham 2018).
//!
//! Along a [`GeometricPath`] the state is `x = ṡ²` and the control `u = s̈` (path parameter
//! per s²). On a grid `0 = s_0 < … < s_N = K` the constraints of grid point `i` hold at
//! `(u_i, x_i)` (the paper's collocation scheme), with `x_{i+1} = x_i + 2Δ_i u_i`:
//!
//! * velocity: `lb_j ≤ q'_j(s_i) ṡ ≤ ub_j` with `ṡ ≥ 0`, an interval of `x`;
//! * acceleration: `lb_j ≤ q'_j(s_i) u + q''_j(s_i) x ≤ ub_j`.
//!
//! The backward pass computes the controllable sets `K_i = [xlo_i, xhi_i]` from `K_N = {0}`
//! (rest at the end); each is the `x`-range of a polygon in `(u, x)`, found exactly by
//! enumerating its candidate vertices (every `x` where a lower and an upper bound on `u`
//! cross, plus the ends of the `x`-range): no LP solver. The forward pass starts at rest,
//! `x_0 = 0`, and takes at each step the largest `u_i` that keeps `x_{i+1}` in `K_{i+1}`.
//! Between grid points `s̈ = u_i` is constant, so the time of a step is
//! `Δt_i = 2Δ_i/(ṡ_i + ṡ_{i+1})` and `s(t)` is quadratic. [`Discretization::Interpolation`]
//! (the `toppra` package's default for acceleration constraints) also imposes the
//! acceleration bounds of grid point `i+1` on `(u_i, x_{i+1})`, which shrinks the excess
//! between grid points on curved paths from O(Δ) to O(Δ²); on straight segments both agree.
//!
//! Junctions. With one unit of `s` per segment, `q'` jumps at a junction wherever the old
//! segment durations differ, and changes direction at a corner. [`JunctionMode::Pointwise`]
//! is the textbook (and `toppra` package) discretization: the path is only looked at on the
//! grid (at `s = k` on segment k), so `ṡ` is continuous and `q̇ = q'ṡ` jumps at such a
//! junction. [`JunctionMode::Continuous`] (the default) makes `q̇` continuous: every junction
//! is a pair of grid points `k⁻` (end of segment k−1) and `k⁺` (start of segment k), both
//! constrained, joined by `x⁺ = (|q'⁻|/|q'⁺|)² x⁻` where `q'` keeps its direction, and by
//! `x⁻ = x⁺ = 0` (a stop) at a corner.

use super::{bad, bounds_of, validate_bounds, GeometricPath, PathBounds, RetimeError};
use nalgebra::DVector;

/// How the grid treats the junctions between segments (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JunctionMode {
    /// Junctions as pairs of grid points with `q̇` continuous; stops at corners.
    #[default]
    Continuous,
    /// A plain grid on `[0, K]`, the path only evaluated at the grid points (as `toppra`).
    Pointwise,
}

impl JunctionMode {
    /// `"continuous"` or `"pointwise"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            JunctionMode::Continuous => "continuous",
            JunctionMode::Pointwise => "pointwise",
        }
    }

    /// Parses [`Self::as_str`]'s names.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "continuous" => Some(JunctionMode::Continuous),
            "pointwise" => Some(JunctionMode::Pointwise),
            _ => None,
        }
    }
}

/// Where the constraints of a grid step are imposed (Pham & Pham 2018, section on
/// discretization; the `toppra` package's `DiscretizationType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Discretization {
    /// Constraints of grid point i on `(u_i, x_i)` only. Exact on straight segments; on curved
    /// paths the bounds can be exceeded between grid points by O(Δ).
    #[default]
    Collocation,
    /// Also the constraints of grid point i+1 on `(u_i, x_i + 2Δ_i u_i)`: O(Δ²) excess.
    Interpolation,
}

impl Discretization {
    /// `"collocation"` or `"interpolation"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Discretization::Collocation => "collocation",
            Discretization::Interpolation => "interpolation",
        }
    }

    /// Parses [`Self::as_str`]'s names.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "collocation" => Some(Discretization::Collocation),
            "interpolation" => Some(Discretization::Interpolation),
            _ => None,
        }
    }
}

/// Largest grid accepted (intervals).
pub const MAX_GRID: usize = 10_000_000;

/// Options of [`retime`].
#[derive(Debug, Clone, PartialEq)]
pub struct RetimeSettings {
    /// Number N of uniform grid intervals on `[0, K]`; `None`: `points_per_segment · K`.
    /// In continuous mode the junctions (and a midpoint in any segment left with fewer than
    /// two intervals) are added to the grid when they are not grid points already.
    pub grid: Option<usize>,
    /// Grid intervals per segment when `grid` is `None` (default 100).
    pub points_per_segment: usize,
    /// Junction handling (default [`JunctionMode::Continuous`]).
    pub junctions: JunctionMode,
    /// Discretization scheme (default [`Discretization::Collocation`]).
    pub scheme: Discretization,
    /// Cap on `ṡ` (segments per second, default 1e4) where no bound limits it, e.g. on a
    /// zero-length segment; such stretches then take about `1/max_sdot` s per segment.
    pub max_sdot: f64,
    /// Two one-sided tangents `q'⁻`, `q'⁺` at a junction count as the same direction when
    /// `‖q'⁻/|q'⁻| − q'⁺/|q'⁺|‖ ≤ parallel_tolerance` (default 1e-6); otherwise it is a corner.
    pub parallel_tolerance: f64,
}

impl Default for RetimeSettings {
    fn default() -> Self {
        RetimeSettings {
            grid: None,
            points_per_segment: 100,
            junctions: JunctionMode::Continuous,
            scheme: Discretization::Collocation,
            max_sdot: 1e4,
            parallel_tolerance: 1e-6,
        }
    }
}

/// One sample of a retimed trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, seconds from the start.
    pub t: f64,
    /// Position, configuration units.
    pub q: DVector<f64>,
    /// Velocity, units/s.
    pub qd: DVector<f64>,
    /// Acceleration, units/s².
    pub qdd: DVector<f64>,
}

/// A time-optimal parameterization `s(t)` of a path, rest to rest, starting at `t = 0`.
/// Grid point `i` is at path parameter `s[i]` with path speed `sdot[i]` (1/s) at time `t[i]`
/// (s); `sddot[i]` (1/s²) is the constant `s̈` from point `i` to `i + 1` (0 across a
/// junction pair, which takes no time).
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    /// Path parameter of each grid point (dimensionless, `[0, K]`; a junction appears twice
    /// in continuous mode).
    pub s: Vec<f64>,
    /// Path speed `ṡ` at each grid point, 1/s.
    pub sdot: Vec<f64>,
    /// Path acceleration `s̈` on each grid step (one fewer than grid points), 1/s².
    pub sddot: Vec<f64>,
    /// Time of each grid point, seconds.
    pub t: Vec<f64>,
    /// Total duration, seconds.
    pub duration: f64,
    /// Segment each grid point is evaluated on.
    pub segment: Vec<usize>,
    /// Interior junctions `k` (between segments k−1 and k) where the motion had to stop
    /// because `q'` changes direction (continuous mode only).
    pub stops: Vec<usize>,
    /// The junction handling used.
    pub junctions: JunctionMode,
    /// The discretization scheme used.
    pub scheme: Discretization,
    sigma: Vec<f64>,
    path: GeometricPath,
}

/// A constraint row `a·u + b·x ≤ c`.
#[derive(Debug, Clone, Copy)]
struct Row {
    a: f64,
    b: f64,
    c: f64,
}

/// How grid point `i` connects to `i + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    /// `x_{i+1} = x_i + 2Δ u_i`, `Δ > 0`.
    Interval(f64),
    /// A junction pair: `x_{i+1} = ρ x_i`.
    Scale(f64),
    /// A junction pair at a corner: `x_i = x_{i+1} = 0`.
    Stop,
    /// The last grid point.
    End,
}

#[derive(Debug, Clone)]
struct Node {
    s: f64,
    seg: usize,
    sigma: f64,
    step: Step,
}

/// The constraints of one grid point: rows in `(u, x)` and an `x`-range.
#[derive(Debug, Clone)]
struct Stage {
    rows: Vec<Row>,
    xlo: f64,
    xhi: f64,
    empty: Option<String>,
}

/// Relative tolerance of the vertex feasibility test.
const FEAS_TOL: f64 = 1e-9;
/// Absolute tolerance on `x = ṡ²` for "is 0 reachable".
const X_TOL: f64 = 1e-12;
/// `|q'|` below this is a zero tangent at a junction.
const ZERO_TANGENT: f64 = 1e-12;

/// `[lo, hi]` ∩ `[lo2, hi2]` without panicking on empty intersections.
fn meet(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0.max(b.0), a.1.min(b.1))
}

/// The `x`-range of `{(u, x) : rows, xlo ≤ x ≤ xhi}` (finite `xlo ≤ xhi` expected), or `None`
/// when empty. Exact up to the feasibility tolerance: the range's ends are among `xlo`, `xhi`
/// and the crossings of a lower and an upper bound on `u`.
fn x_range(rows: &[Row], xlo: f64, xhi: f64) -> Option<(f64, f64)> {
    // Also rejects NaN ends.
    if xlo.is_nan() || xhi.is_nan() || xlo > xhi + X_TOL {
        return None;
    }
    let xhi = xhi.max(xlo);
    let (ups, los): (Vec<Row>, Vec<Row>) =
        rows.iter().copied().filter(|r| r.a != 0.0).partition(|r| r.a > 0.0);
    let feasible = |x: f64| -> bool {
        let umax = ups.iter().map(|r| (r.c - r.b * x) / r.a).fold(f64::INFINITY, f64::min);
        let umin = los.iter().map(|r| (r.c - r.b * x) / r.a).fold(f64::NEG_INFINITY, f64::max);
        if umax.is_infinite() || umin.is_infinite() {
            return !(umax.is_nan() || umin.is_nan()) && umin <= umax;
        }
        umin <= umax + FEAS_TOL * (1.0 + umin.abs() + umax.abs())
    };
    let mut best: Option<(f64, f64)> = None;
    let mut take = |x: f64| {
        if x.is_finite() && feasible(x) {
            best = Some(match best {
                None => (x, x),
                Some((lo, hi)) => (lo.min(x), hi.max(x)),
            });
        }
    };
    take(xlo);
    take(xhi);
    for p in &ups {
        for q in &los {
            let den = q.b * p.a - p.b * q.a;
            if den == 0.0 {
                continue;
            }
            let x = (q.c * p.a - p.c * q.a) / den;
            if x > xlo && x < xhi {
                take(x);
            }
        }
    }
    best
}

/// Largest feasible `u` at state `x` (the minimum of the upper bounds), `None` if unbounded.
fn u_max(rows: &[Row], x: f64) -> Option<f64> {
    let u = rows.iter().filter(|r| r.a > 0.0).map(|r| (r.c - r.b * x) / r.a).fold(f64::INFINITY, f64::min);
    u.is_finite().then_some(u)
}

/// The stage constraints at `node`.
fn stage(path: &GeometricPath, node: &Node, bounds: &[PathBounds], x_cap: f64) -> Stage {
    let p = path.eval_in(node.seg, node.sigma);
    let b = bounds_of(bounds, node.seg);
    let mut st = Stage { rows: Vec::new(), xlo: 0.0, xhi: x_cap, empty: None };
    if p.dq.iter().chain(p.ddq.iter()).any(|v| !v.is_finite()) {
        st.empty = Some("the path derivatives are not finite here".into());
        return st;
    }
    if let Some(v) = &b.velocity {
        for j in 0..path.dim() {
            let (d, lb, ub) = (p.dq[j], v.lb[j], v.ub[j]);
            // ṡ ≥ 0 with lb ≤ d·ṡ ≤ ub.
            let (lo, hi) = if d > 0.0 {
                (lb / d, ub / d)
            } else if d < 0.0 {
                (ub / d, lb / d)
            } else if lb <= 0.0 && ub >= 0.0 {
                (0.0, f64::INFINITY)
            } else {
                (f64::INFINITY, f64::NEG_INFINITY)
            };
            let (lo, hi) = (lo.max(0.0), hi);
            if hi < lo || hi < 0.0 {
                st.empty =
                    Some(format!("velocity bound {j} [{lb}, {ub}] admits no ṡ ≥ 0 here (q'_{j} = {d})"));
                return st;
            }
            st.xlo = st.xlo.max(lo * lo);
            st.xhi = st.xhi.min(hi * hi);
        }
    }
    if let Some(a) = &b.acceleration {
        for j in 0..path.dim() {
            let (d, dd) = (p.dq[j], p.ddq[j]);
            for (sign, c) in [(1.0, a.ub[j]), (-1.0, -a.lb[j])] {
                if !c.is_finite() {
                    continue;
                }
                let row = Row { a: sign * d, b: sign * dd, c };
                if row.a != 0.0 {
                    st.rows.push(row);
                } else if row.b > 0.0 {
                    st.xhi = st.xhi.min(row.c / row.b);
                } else if row.b < 0.0 {
                    st.xlo = st.xlo.max(row.c / row.b);
                } else if row.c < 0.0 {
                    st.empty = Some(format!(
                        "acceleration bound {j} [{}, {}] excludes 0 where q'_{j} = q''_{j} = 0",
                        a.lb[j], a.ub[j]
                    ));
                    return st;
                }
            }
        }
    }
    if st.xlo > st.xhi + X_TOL {
        st.empty = Some(format!(
            "the bounds admit no path speed here (ṡ² must be in [{:.6e}, {:.6e}])",
            st.xlo, st.xhi
        ));
    }
    st
}

/// How junction `k` connects: same direction → scale, else a stop.
fn junction_step(path: &GeometricPath, k: usize, tol: f64) -> Step {
    let Some((a, b)) = path.junction_derivatives(k) else {
        return Step::Scale(1.0);
    };
    let (na, nb) = (a.norm(), b.norm());
    if na <= ZERO_TANGENT && nb <= ZERO_TANGENT {
        return Step::Scale(1.0);
    }
    if na <= ZERO_TANGENT || nb <= ZERO_TANGENT {
        return Step::Stop;
    }
    if (a / na - b / nb).norm() <= tol {
        Step::Scale((na / nb) * (na / nb))
    } else {
        Step::Stop
    }
}

/// The grid points with their steps.
fn build_grid(path: &GeometricPath, settings: &RetimeSettings) -> Result<Vec<Node>, RetimeError> {
    let k = path.segments();
    let n = match settings.grid {
        Some(0) => return Err(bad("grid", "0 intervals; need at least 1")),
        Some(n) => n,
        None => {
            if settings.points_per_segment == 0 {
                return Err(bad("points_per_segment", "0; need at least 1"));
            }
            settings.points_per_segment.saturating_mul(k)
        }
    };
    if n > MAX_GRID {
        return Err(bad("grid", format!("{n} intervals; at most {MAX_GRID}")));
    }
    let kf = k as f64;
    let mut ss: Vec<f64> = (0..=n).map(|i| (i as f64 * kf) / n as f64).collect();
    ss[n] = kf;
    let mut nodes = Vec::with_capacity(ss.len() + k);
    match settings.junctions {
        JunctionMode::Pointwise => {
            for (i, &s) in ss.iter().enumerate() {
                let seg = path.segment_of(s);
                let step = if i < n { Step::Interval(ss[i + 1] - s) } else { Step::End };
                nodes.push(Node { s, seg, sigma: s - seg as f64, step });
            }
        }
        JunctionMode::Continuous => {
            for s in ss.iter_mut() {
                if (*s - s.round()).abs() <= 1e-9 {
                    *s = s.round();
                }
            }
            ss.extend((0..=k).map(|j| j as f64));
            ss.sort_by(f64::total_cmp);
            ss.dedup();
            let mut extra = Vec::new();
            for j in 0..k {
                let inside = ss.iter().filter(|&&s| s > j as f64 && s < (j + 1) as f64).count();
                if inside == 0 {
                    extra.push(j as f64 + 0.5);
                }
            }
            ss.extend(extra);
            ss.sort_by(f64::total_cmp);
            for (i, &s) in ss.iter().enumerate() {
                let step = if i + 1 < ss.len() { Step::Interval(ss[i + 1] - s) } else { Step::End };
                let is_junction = s.fract() == 0.0 && s > 0.0 && s < kf;
                if is_junction {
                    let j = s as usize;
                    let left = Node {
                        s,
                        seg: j - 1,
                        sigma: 1.0,
                        step: junction_step(path, j, settings.parallel_tolerance),
                    };
                    nodes.push(left);
                    nodes.push(Node { s, seg: j, sigma: 0.0, step });
                } else {
                    let seg = path.segment_of(s);
                    nodes.push(Node { s, seg, sigma: s - seg as f64, step });
                }
            }
        }
    }
    Ok(nodes)
}

/// Time-optimal rest-to-rest parameterization of `path` under `bounds` (one [`PathBounds`]
/// for the whole path, or one per segment) by TOPP-RA on the grid of `settings`.
///
/// Errors: [`RetimeError::BadInput`] / [`RetimeError::Dimension`] for unusable bounds or
/// settings (also when no bound constrains anything: the optimum would be instantaneous),
/// [`RetimeError::Infeasible`] naming the first grid point (from the end) whose controllable
/// set is empty, or where the motion would have to stand still.
pub fn retime(
    path: &GeometricPath,
    bounds: &[PathBounds],
    settings: &RetimeSettings,
) -> Result<Retimed, RetimeError> {
    validate_bounds(path, bounds)?;
    if bounds.iter().all(|b| b.velocity.is_none() && b.acceleration.is_none()) {
        return Err(bad("bounds", "no velocity or acceleration bound: nothing limits the speed"));
    }
    if !((settings.max_sdot * settings.max_sdot).is_finite() && settings.max_sdot > 0.0) {
        return Err(bad(
            "max_sdot",
            format!("{} is not a number > 0 with a finite square", settings.max_sdot),
        ));
    }
    if !(settings.parallel_tolerance.is_finite() && settings.parallel_tolerance >= 0.0) {
        return Err(bad(
            "parallel_tolerance",
            format!("{} is not a finite number ≥ 0", settings.parallel_tolerance),
        ));
    }
    let nodes = build_grid(path, settings)?;
    let last = nodes.len() - 1;
    let x_cap = settings.max_sdot * settings.max_sdot;
    let stages: Vec<Stage> = nodes.iter().map(|n| stage(path, n, bounds, x_cap)).collect();
    let infeasible = |i: usize, why: String| RetimeError::Infeasible {
        index: i,
        last,
        s: nodes[i].s,
        segment: nodes[i].seg,
        why,
    };
    let alone = |i: usize| -> Result<(f64, f64), RetimeError> {
        let st = &stages[i];
        if let Some(why) = &st.empty {
            return Err(infeasible(i, why.clone()));
        }
        x_range(&st.rows, st.xlo, st.xhi).ok_or_else(|| {
            infeasible(i, "the acceleration bounds admit no s̈ at any admissible ṡ here".into())
        })
    };

    // The rows of grid step i (an Interval of length d) on (u_i, x_i), without K_{i+1}.
    let step_rows = |i: usize, d: f64| -> Vec<Row> {
        let mut rows = stages[i].rows.clone();
        if settings.scheme == Discretization::Interpolation && i < last {
            // a'u + b'(x + 2du) ≤ c' at the next grid point.
            rows.extend(stages[i + 1].rows.iter().map(|r| Row { a: r.a + 2.0 * d * r.b, b: r.b, c: r.c }));
        }
        rows
    };

    // Backward pass: controllable sets.
    let mut kset = vec![(0.0, 0.0); nodes.len()];
    let end = alone(last)?;
    if end.0 > X_TOL {
        return Err(infeasible(last, format!("the path cannot end at rest: ṡ² ≥ {:.6e} here", end.0)));
    }
    for i in (0..last).rev() {
        let (nlo, nhi) = kset[i + 1];
        let st = &stages[i];
        let own = alone(i)?;
        let set = match nodes[i].step {
            Step::Interval(d) => {
                let mut rows = step_rows(i, d);
                rows.push(Row { a: 2.0 * d, b: 1.0, c: nhi });
                rows.push(Row { a: -2.0 * d, b: -1.0, c: -nlo });
                x_range(&rows, st.xlo, st.xhi)
            }
            Step::Scale(rho) => {
                let m = meet(own, (nlo / rho, nhi / rho));
                (m.0 <= m.1 + X_TOL).then_some((m.0, m.1.max(m.0)))
            }
            Step::Stop => (own.0 <= X_TOL && nlo <= X_TOL).then_some((0.0, 0.0)),
            Step::End => Some(own),
        };
        kset[i] = set.ok_or_else(|| {
            let why = match nodes[i].step {
                Step::Stop => format!(
                    "q' changes direction at junction {}, so the motion must stop there, and it cannot",
                    nodes[i].s
                ),
                _ => format!("no admissible state here reaches the controllable set of grid point {}", i + 1),
            };
            infeasible(i, why)
        })?;
    }
    if kset[0].0 > X_TOL {
        return Err(infeasible(0, format!("the path cannot start at rest: ṡ² ≥ {:.6e} here", kset[0].0)));
    }

    // Forward pass: greedy largest s̈.
    let mut x = vec![0.0; nodes.len()];
    let mut u = vec![0.0; last];
    for i in 0..last {
        let (nlo, nhi) = kset[i + 1];
        let xi = x[i];
        let xn = match nodes[i].step {
            Step::Interval(d) => {
                let mut rows = step_rows(i, d);
                rows.push(Row { a: 2.0 * d, b: 1.0, c: nhi });
                let umax = u_max(&rows, xi).unwrap_or(0.0);
                let xn = (xi + 2.0 * d * umax).min(nhi).max(nlo).max(0.0);
                u[i] = (xn - xi) / (2.0 * d);
                xn
            }
            Step::Scale(rho) => (rho * xi).min(nhi).max(nlo).max(0.0),
            Step::Stop | Step::End => 0.0,
        };
        x[i + 1] = xn;
    }
    let sdot: Vec<f64> = x.iter().map(|v| v.max(0.0).sqrt()).collect();
    let mut t = vec![0.0; nodes.len()];
    for i in 0..last {
        let dt = match nodes[i].step {
            Step::Interval(d) => {
                let v = sdot[i] + sdot[i + 1];
                if v.is_nan() || v <= 0.0 {
                    return Err(infeasible(
                        i,
                        format!(
                            "ṡ = 0 at both ends of the step to grid point {}: the path cannot be traversed (refine the grid?)",
                            i + 1
                        ),
                    ));
                }
                let dt = 2.0 * d / v;
                if !dt.is_finite() {
                    return Err(infeasible(i, format!("ṡ ≈ {v:.3e} is too small: the step takes forever")));
                }
                dt
            }
            _ => 0.0,
        };
        t[i + 1] = t[i] + dt;
    }
    let stops = nodes.iter().filter(|n| n.step == Step::Stop).map(|n| n.s as usize).collect::<Vec<_>>();
    Ok(Retimed {
        s: nodes.iter().map(|n| n.s).collect(),
        sdot,
        sddot: u,
        duration: t[last],
        t,
        segment: nodes.iter().map(|n| n.seg).collect(),
        stops,
        junctions: settings.junctions,
        scheme: settings.scheme,
        sigma: nodes.iter().map(|n| n.sigma).collect(),
        path: path.clone(),
    })
}

impl Retimed {
    /// The geometric path that was retimed.
    pub fn path(&self) -> &GeometricPath {
        &self.path
    }

    /// Number of grid steps (grid points − 1).
    pub fn grid_steps(&self) -> usize {
        self.s.len().saturating_sub(1)
    }

    /// Grid step containing `t` (clamped to `[0, duration]`) and the time into it.
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.t.len();
        if n < 2 {
            return (0, 0.0);
        }
        let t = if t.is_nan() { 0.0 } else { t.max(0.0).min(self.duration) };
        let mut i = self.t.partition_point(|&ti| ti <= t).saturating_sub(1);
        while i > 0 && (i >= n - 1 || self.t[i + 1] <= self.t[i]) {
            i -= 1;
        }
        let i = i.min(n - 2);
        (i, (t - self.t[i]).max(0.0).min(self.t[i + 1] - self.t[i]))
    }

    /// `(s, ṡ, s̈)` at time `t` seconds (clamped to `[0, duration]`): `s̈` constant and `ṡ`
    /// linear in time on each grid step.
    pub fn path_parameter_at(&self, t: f64) -> (f64, f64, f64) {
        if self.t.len() < 2 {
            return (self.s.first().copied().unwrap_or(0.0), 0.0, 0.0);
        }
        let (i, tau) = self.locate(t);
        let (s0, v0, a) = (self.s[i], self.sdot[i], self.sddot[i]);
        let s = (s0 + v0 * tau + 0.5 * a * tau * tau).max(s0).min(self.s[i + 1]);
        (s, (v0 + a * tau).max(0.0), a)
    }

    /// Segment and local parameter of path parameter `s` reached on grid step `i`.
    fn where_on(&self, i: usize, s: f64) -> (usize, f64) {
        let sigma = self.sigma[i] + (s - self.s[i]);
        if sigma <= 1.0 + 1e-12 {
            (self.segment[i], sigma)
        } else {
            let k = self.path.segment_of(s);
            (k, s - k as f64)
        }
    }

    /// `(q, q̇, q̈)` at time `t` seconds (clamped to `[0, duration]`): `q̇ = q'ṡ` (units/s),
    /// `q̈ = q's̈ + q''ṡ²` (units/s²).
    pub fn state_at(&self, t: f64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let (i, _) = self.locate(t);
        let (s, sd, sdd) = self.path_parameter_at(t);
        let (k, sigma) = self.where_on(i, s);
        let p = self.path.eval_in(k, sigma);
        let qd = &p.dq * sd;
        let qdd = &p.dq * sdd + &p.ddq * (sd * sd);
        (p.q, qd, qdd)
    }

    /// Position at time `t` seconds (clamped to `[0, duration]`).
    pub fn position_at(&self, t: f64) -> DVector<f64> {
        let (i, _) = self.locate(t);
        let (s, _, _) = self.path_parameter_at(t);
        let (k, sigma) = self.where_on(i, s);
        self.path.position_in(k, sigma)
    }

    /// `count` samples at uniform times from 0 to `duration` (both included when
    /// `count ≥ 2`; one sample at 0 when `count = 1`).
    pub fn sample_uniform(&self, count: usize) -> Vec<Sample> {
        (0..count)
            .map(|i| {
                let t = if count < 2 { 0.0 } else { self.duration * i as f64 / (count - 1) as f64 };
                let (q, qd, qdd) = self.state_at(t);
                Sample { t, q, qd, qdd }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{check_retimed, GeometricPath, PathBounds, RetimeError};
    use super::*;
    use crate::bezier::BezierCurve;
    use crate::trajopt::Bounds;
    use nalgebra::{DMatrix, DVector};

    /// A straight Bézier of `order` from `a` to `b` with evenly spaced control points
    /// (constant `q'`).
    fn line(a: &[f64], b: &[f64], order: usize) -> BezierCurve {
        let n = a.len();
        BezierCurve::new(DMatrix::from_fn(n, order + 1, |i, j| {
            a[i] + (b[i] - a[i]) * j as f64 / order as f64
        }))
    }

    fn settings(grid: Option<usize>) -> RetimeSettings {
        RetimeSettings { grid, ..RetimeSettings::default() }
    }

    #[test]
    fn retime_line_velocity_only_is_length_over_vmax() {
        // L = 3 m at 2 m/s. With only velocity bounds u is free, so ṡ jumps to its bound after
        // the first step; the first and last steps take 2Δ/ṡ instead of Δ/ṡ, which is the
        // whole (exact) discretization error: T = (L/v)(1 + 2/N) → L/v as N → ∞.
        let path = GeometricPath::new(vec![line(&[0.0, 0.0], &[3.0, 0.0], 5)]).unwrap();
        let b = [PathBounds::uniform(2, Some(2.0), None)];
        for n in [100, 1000] {
            let r = retime(&path, &b, &settings(Some(n))).unwrap();
            let want = 1.5 * (1.0 + 2.0 / n as f64);
            assert!((r.duration - want).abs() < 1e-9, "N={n}: {} vs {want}", r.duration);
        }
    }

    #[test]
    fn retime_line_acceleration_only_is_bang_bang() {
        // L = 2 m, |a| ≤ 0.5: T = 2 sqrt(L/a) = 4 s. With an even N the switch falls on a grid
        // point and constant-s̈ steps are exact: agreement to rounding (1e-9 s).
        let path = GeometricPath::new(vec![line(&[0.0, 0.0], &[0.0, -2.0], 3)]).unwrap();
        let b = [PathBounds::uniform(2, None, Some(0.5))];
        let r = retime(&path, &b, &settings(Some(100))).unwrap();
        assert!((r.duration - 4.0).abs() < 1e-9, "{}", r.duration);
        let c = check_retimed(&r, &b, 0, 1e-6).unwrap();
        assert!(c.passed, "{c:?}");
        assert!((c.max_acceleration_ratio - 1.0).abs() < 1e-9, "{c:?}");
        // Ends at rest at the end point.
        let (q, qd, _) = r.state_at(r.duration);
        assert!((q - DVector::from_vec(vec![0.0, -2.0])).norm() < 1e-12);
        assert!(qd.norm() < 1e-12);
        assert_eq!(r.sample_uniform(201).len(), 201);
    }

    #[test]
    fn retime_asymmetric_acceleration_bounds() {
        // Accelerate at 1, brake at 0.25 over L = 1: peak v = sqrt(2L/(1/a1 + 1/a2)),
        // T = v/a1 + v/a2. Odd switching point: within 1 % at N = 200, 0.2 % at N = 2000.
        let path = GeometricPath::new(vec![line(&[0.0], &[1.0], 1)]).unwrap();
        let acc = Bounds { lb: DVector::from_vec(vec![-0.25]), ub: DVector::from_vec(vec![1.0]) };
        let b = [PathBounds { velocity: None, acceleration: Some(acc) }];
        let v = (2.0f64 / (1.0 + 4.0)).sqrt();
        let want = v / 1.0 + v / 0.25;
        for (n, tol) in [(200, 1e-2), (2000, 2e-3)] {
            let r = retime(&path, &b, &settings(Some(n))).unwrap();
            assert!((r.duration / want - 1.0).abs() < tol, "N={n}: {} vs {want}", r.duration);
            assert!(check_retimed(&r, &b, 0, 1e-6).unwrap().passed);
        }
    }

    #[test]
    fn retime_collinear_segments_keep_velocity_continuous() {
        // One straight run split into segments of 1 m and 3 m (so q' jumps by 3× at s = 1).
        // Continuous mode scales ṡ across the junction: same result as velocity-limited motion
        // along the whole line, T = (L1(1 + Δ) + L2(1 + Δ))/v with Δ = 1/100, and the second
        // differences see no velocity jump.
        let path =
            GeometricPath::new(vec![line(&[0.0, 0.0], &[1.0, 0.0], 4), line(&[1.0, 0.0], &[4.0, 0.0], 6)])
                .unwrap();
        let b = [PathBounds::uniform(2, Some(2.0), None)];
        let r = retime(&path, &b, &RetimeSettings::default()).unwrap();
        let want = (1.0 + 3.0) * 1.01 / 2.0;
        assert!((r.duration - want).abs() < 1e-9, "{} vs {want}", r.duration);
        assert!(r.stops.is_empty());
        let c = check_retimed(&r, &[PathBounds::uniform(2, Some(2.0), Some(1e3))], 0, 1e-6).unwrap();
        assert!(c.max_velocity_ratio <= 1.0 + 1e-9, "{c:?}");
    }

    #[test]
    fn retime_stops_at_corners_in_continuous_mode() {
        // An L: 1 m along x, then 1 m along y, |v| ≤ 10, |a| ≤ 1. Continuous: rest to rest
        // twice, T = 2·2·sqrt(1/1) = 4 s exactly. Pointwise passes the corner at speed and is
        // faster, but the second differences reveal the velocity jump.
        let path =
            GeometricPath::new(vec![line(&[0.0, 0.0], &[1.0, 0.0], 3), line(&[1.0, 0.0], &[1.0, 1.0], 3)])
                .unwrap();
        let b = [PathBounds::uniform(2, Some(10.0), Some(1.0))];
        let r = retime(&path, &b, &RetimeSettings::default()).unwrap();
        assert!((r.duration - 4.0).abs() < 1e-9, "{}", r.duration);
        assert_eq!(r.stops, vec![1]);
        assert!(check_retimed(&r, &b, 0, 1e-6).unwrap().passed);
        let p = retime(&path, &b, &RetimeSettings { junctions: JunctionMode::Pointwise, ..settings(None) })
            .unwrap();
        assert!(p.duration < 3.0, "{}", p.duration);
        let c = check_retimed(&p, &b, 0, 1e-2).unwrap();
        assert!(!c.passed && c.max_fd_acceleration_ratio > 10.0, "{c:?}");
        assert!(c.max_acceleration_ratio <= 1.0 + 1e-9, "{c:?}");
    }

    #[test]
    fn retime_curved_bezier_passes_check() {
        // A strongly curved cubic in 2-D (|q''| up to ≈ 30 per unit s²) with asymmetric velocity
        // bounds. Measured worst acceleration ratios (velocity ratios stay ≤ 1.0014):
        //   collocation   N = 100: 1.29, N = 1000: 1.032, N = 10000: 1.0033  (O(Δ) excess)
        //   interpolation N = 100: 1.0005, N = 1000: 1.000004             (O(Δ²) excess)
        // and durations 4.809 / 4.8236 / 4.8243 s (collocation), 4.877 / 4.8307 / 4.8250 s
        // (interpolation). Tolerances below: 5 % for collocation at N = 1000, 0.1 % for
        // interpolation at N = 100, 2 % on the durations against interpolation at N = 10000.
        let cp = DMatrix::from_column_slice(2, 4, &[0., 0., 1., 2., 3., -1., 4., 1.]);
        let path = GeometricPath::new(vec![BezierCurve::new(cp)]).unwrap();
        let b = [PathBounds {
            velocity: Some(Bounds {
                lb: DVector::from_vec(vec![-1.0, -0.8]),
                ub: DVector::from_vec(vec![1.5, 0.8]),
            }),
            acceleration: Some(Bounds::symmetric(DVector::from_vec(vec![2.0, 1.0]))),
        }];
        let run = |n: usize, scheme: Discretization| {
            retime(&path, &b, &RetimeSettings { grid: Some(n), scheme, ..RetimeSettings::default() }).unwrap()
        };
        let reference = run(10_000, Discretization::Interpolation).duration;
        let colloc = run(1000, Discretization::Collocation);
        let c = check_retimed(&colloc, &b, 0, 5e-2).unwrap();
        assert!(c.passed, "{c:?}");
        // Something is active: the ratios reach the bounds.
        assert!(c.max_velocity_ratio.max(c.max_acceleration_ratio) > 0.99, "{c:?}");
        let interp = run(100, Discretization::Interpolation);
        let ci = check_retimed(&interp, &b, 0, 1e-3).unwrap();
        assert!(ci.passed, "{ci:?}");
        for r in [&colloc, &interp, &run(100, Discretization::Collocation)] {
            assert!((r.duration / reference - 1.0).abs() < 2e-2, "{} vs {reference}", r.duration);
        }
        // The states at the grid times agree with the grid.
        for i in [0, 10, 50, interp.s.len() - 1] {
            let (s, sd, _) = interp.path_parameter_at(interp.t[i]);
            assert!((s - interp.s[i]).abs() < 1e-9 && (sd - interp.sdot[i]).abs() < 1e-9, "grid point {i}");
        }
    }

    #[test]
    fn retime_zero_length_segment_is_fine() {
        let point = BezierCurve::new(DMatrix::from_column_slice(2, 4, &[1., 0., 1., 0., 1., 0., 1., 0.]));
        let path = GeometricPath::new(vec![
            line(&[0.0, 0.0], &[1.0, 0.0], 3),
            point,
            line(&[1.0, 0.0], &[2.0, 0.0], 3),
        ])
        .unwrap();
        let b = [PathBounds::uniform(2, Some(1.0), Some(1.0))];
        let r = retime(&path, &b, &RetimeSettings::default()).unwrap();
        // Two rest-to-rest runs of 1 m (a stop on each side of the point) plus ≈ 0 s on it.
        assert!((r.duration - 4.0).abs() < 1e-2, "{}", r.duration);
        assert!(check_retimed(&r, &b, 0, 1e-6).unwrap().passed);
    }

    #[test]
    fn retime_bad_input_errors() {
        assert_eq!(GeometricPath::new(Vec::new()), Err(RetimeError::EmptyPath));
        let mut cp = DMatrix::zeros(2, 3);
        cp[(1, 1)] = f64::NAN;
        assert!(matches!(GeometricPath::new(vec![BezierCurve::new(cp)]), Err(RetimeError::BadInput { .. })));
        let path = GeometricPath::new(vec![line(&[0.0, 0.0], &[1.0, 0.0], 3)]).unwrap();
        let ok = [PathBounds::uniform(2, Some(1.0), Some(1.0))];
        let wrong_dim = [PathBounds::uniform(3, Some(1.0), None)];
        assert!(matches!(retime(&path, &wrong_dim, &settings(None)), Err(RetimeError::Dimension { .. })));
        let flipped = [PathBounds {
            velocity: Some(Bounds {
                lb: DVector::from_vec(vec![1.0, -1.0]),
                ub: DVector::from_vec(vec![-1.0, 1.0]),
            }),
            acceleration: None,
        }];
        assert!(matches!(retime(&path, &flipped, &settings(None)), Err(RetimeError::BadInput { .. })));
        let nan = [PathBounds::uniform(2, None, Some(f64::NAN))];
        assert!(matches!(retime(&path, &nan, &settings(None)), Err(RetimeError::BadInput { .. })));
        assert!(matches!(
            retime(&path, &[PathBounds::default()], &settings(None)),
            Err(RetimeError::BadInput { .. })
        ));
        assert!(matches!(retime(&path, &ok, &settings(Some(0))), Err(RetimeError::BadInput { .. })));
        assert!(matches!(retime(&path, &[], &settings(None)), Err(RetimeError::Dimension { .. })));
        let two = [ok[0].clone(), ok[0].clone()];
        assert!(matches!(retime(&path, &two, &settings(None)), Err(RetimeError::Dimension { .. })));
        let bad_cap = RetimeSettings { max_sdot: f64::INFINITY, ..settings(None) };
        assert!(matches!(retime(&path, &ok, &bad_cap), Err(RetimeError::BadInput { .. })));
        let huge = settings(Some(MAX_GRID + 1));
        assert!(matches!(retime(&path, &ok, &huge), Err(RetimeError::BadInput { .. })));
    }

    #[test]
    fn retime_infeasible_errors_say_where() {
        let path = GeometricPath::new(vec![line(&[0.0, 0.0], &[1.0, 0.0], 3)]).unwrap();
        // Must always move at ≥ 0.5 m/s along x: cannot end (or start) at rest.
        let fast = [PathBounds {
            velocity: Some(Bounds {
                lb: DVector::from_vec(vec![0.5, -1.0]),
                ub: DVector::from_vec(vec![1.0, 1.0]),
            }),
            acceleration: None,
        }];
        match retime(&path, &fast, &settings(Some(10))) {
            Err(RetimeError::Infeasible { index, last, .. }) => assert_eq!((index, last), (10, 10)),
            other => panic!("{other:?}"),
        }
        // Must always accelerate: cannot come to rest.
        let push = [PathBounds {
            velocity: None,
            acceleration: Some(Bounds {
                lb: DVector::from_vec(vec![0.5, -1.0]),
                ub: DVector::from_vec(vec![1.0, 1.0]),
            }),
        }];
        let e = retime(&path, &push, &settings(Some(10))).unwrap_err();
        assert!(matches!(e, RetimeError::Infeasible { .. }), "{e:?}");
        assert!(e.to_string().contains("grid point"), "{e}");
        // A velocity bound of 0 on a moving joint: no way through.
        let frozen = [PathBounds::uniform(2, Some(0.0), Some(1.0))];
        let e = retime(&path, &frozen, &settings(Some(10))).unwrap_err();
        assert!(matches!(e, RetimeError::Infeasible { .. }), "{e:?}");
    }

    #[test]
    fn retime_odd_inputs_do_not_panic() {
        let inf = f64::INFINITY;
        let curves: Vec<Vec<BezierCurve>> = vec![
            vec![BezierCurve::new(DMatrix::from_column_slice(2, 1, &[1.0, 2.0]))],
            vec![line(&[0.0, 0.0], &[1e300, -1e300], 2)],
            vec![line(&[0.0, 0.0], &[1e-300, 0.0], 2), line(&[1e-300, 0.0], &[1.0, 1.0], 1)],
            vec![line(&[0.0, 0.0], &[1.0, 0.0], 1), line(&[1.0, 0.0], &[0.0, 0.0], 1)],
        ];
        let bounds = [
            PathBounds {
                velocity: Some(Bounds {
                    lb: DVector::from_vec(vec![-inf, -inf]),
                    ub: DVector::from_vec(vec![inf, inf]),
                }),
                acceleration: None,
            },
            PathBounds {
                velocity: Some(Bounds {
                    lb: DVector::from_vec(vec![-inf, 0.0]),
                    ub: DVector::from_vec(vec![1.0, 0.0]),
                }),
                acceleration: Some(Bounds {
                    lb: DVector::from_vec(vec![0.0, -1.0]),
                    ub: DVector::from_vec(vec![0.0, inf]),
                }),
            },
            PathBounds::uniform(2, Some(1e-300), Some(1e300)),
            PathBounds::uniform(2, Some(1e300), Some(1e-300)),
            PathBounds::uniform(2, None, Some(1.0)),
        ];
        for c in &curves {
            let path = GeometricPath::new(c.clone()).unwrap();
            for b in &bounds {
                for junctions in [JunctionMode::Continuous, JunctionMode::Pointwise] {
                    for scheme in [Discretization::Collocation, Discretization::Interpolation] {
                        for grid in [Some(1), Some(3), None] {
                            let st = RetimeSettings { grid, junctions, scheme, ..RetimeSettings::default() };
                            if let Ok(r) = retime(&path, std::slice::from_ref(b), &st) {
                                assert!(r.duration.is_finite() && r.duration >= 0.0, "{r:?}");
                                let _ = r.sample_uniform(5);
                                let _ = r.state_at(f64::NAN);
                                let _ = check_retimed(&r, std::slice::from_ref(b), 100, 1e-3);
                            }
                        }
                    }
                }
            }
        }
    }
}
