//! A stop along a trajectory's own path: from trajectory time `τ₀` the robot keeps to the same
//! path under a time law `τ(t)` that slows from `τ' = 1` to rest in a stopping time `T`, at
//! `τ₀ + T/2`, before a given time on the path (the first point too close to an obstacle).
//! Velocities only shrink (`τ' ∈ [0, 1]`); accelerations become `q_ττ τ'² + τ'' q_τ` and are
//! checked against the limits at 1 ms samples for each stopping time tried, under two laws
//! ([`TimeLaw`]).
//!
//! Each piece of an old segment becomes an exact Bézier curve: the old curve composed with the
//! polynomial time law, of twice or four times its degree.

use crate::bezier::{binomial, BezierCurve};
use crate::trajopt::{Segment, Trajectory};
use nalgebra::DMatrix;

/// Why no stop was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StopError {
    /// The stop would have to begin after the point it must end before.
    #[error("no time to stop: the stop would begin at t = {from_s:.3} s, at or after t = {before_s:.3} s where it must end")]
    TooLate {
        /// Trajectory time where the stop would begin (s).
        from_s: f64,
        /// Trajectory time it must end before (s).
        before_s: f64,
    },
    /// Every deceleration that ends in time exceeds a limit.
    #[error("no stop within the limits before t = {before_s:.3} s: the gentlest one (at rest at t = {rest_s:.3} s) needs {ratio:.2}× the acceleration limit of joint {joint}")]
    Limits {
        /// Trajectory time it must end before (s).
        before_s: f64,
        /// Where the gentlest stop tried comes to rest (s).
        rest_s: f64,
        /// Its worst acceleration over the limit.
        ratio: f64,
        /// The joint.
        joint: usize,
    },
    /// Inputs that cannot be used (names the field).
    #[error("stop: {field}: {why}")]
    BadInput {
        /// The input.
        field: &'static str,
        /// What is wrong with it.
        why: String,
    },
}

/// How the path speed `τ'` falls from 1 to 0 over the stopping time `T`, with `s = t/T`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeLaw {
    /// `τ' = 1 − s`: a constant path deceleration `1/T`, from the first instant.
    Constant,
    /// `τ' = 1 − 3s² + 2s³`: the path deceleration rises from 0 and falls back to 0 at rest, so
    /// it adds nothing to the accelerations at the start, where the old trajectory's own may
    /// already be at a limit.
    Smooth,
}

impl TimeLaw {
    /// The monomial coefficients of `τ(t) − τ₀` in `t` for stopping time `t_stop` (s).
    fn coefficients(self, t_stop: f64) -> Vec<f64> {
        match self {
            TimeLaw::Constant => vec![0.0, 1.0, -0.5 / t_stop],
            TimeLaw::Smooth => vec![0.0, 1.0, 0.0, -1.0 / t_stop.powi(2), 0.5 / t_stop.powi(3)],
        }
    }
}

/// A stop that was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// The stopping trajectory, from time 0 (at the old trajectory's `from_s`) to rest.
    pub trajectory: Trajectory,
    /// The old trajectory's time where the robot comes to rest (s).
    pub rest_at_s: f64,
    /// The stopping time (s).
    pub stop_s: f64,
    /// The time law.
    pub law: TimeLaw,
}

/// Stopping times tried: from the longest that ends in time, each this factor shorter.
const STEP: f64 = 1.5;
/// Stopping times tried at most.
const TRIES: usize = 24;
/// Limits are checked at samples this far apart (s).
const CHECK_DT_S: f64 = 1e-3;

/// Stops `traj` along its path from time `from_s`, at rest before `before_s`, within the
/// per-joint `velocity` and `acceleration` limits (magnitudes). Of the stops that end in time and
/// keep the limits at 1 ms samples, the shortest is taken (at rest farthest from `before_s`),
/// under the constant law where both laws keep the limits.
pub fn stop_along(
    traj: &Trajectory,
    from_s: f64,
    before_s: f64,
    velocity: &[f64],
    acceleration: &[f64],
) -> Result<Stop, StopError> {
    search(traj, from_s, before_s, velocity, acceleration, true)
}

/// Whether [`stop_along`] would make a stop: the first stop found that keeps the limits, or why
/// there is none.
pub fn stop_exists(
    traj: &Trajectory,
    from_s: f64,
    before_s: f64,
    velocity: &[f64],
    acceleration: &[f64],
) -> Result<(), StopError> {
    search(traj, from_s, before_s, velocity, acceleration, false).map(|_| ())
}

/// The stops tried from the longest stopping time down: the shortest that keeps the limits
/// (`shortest`), or the first.
fn search(
    traj: &Trajectory,
    from_s: f64,
    before_s: f64,
    velocity: &[f64],
    acceleration: &[f64],
    shortest: bool,
) -> Result<Stop, StopError> {
    let n = traj.dim();
    let bad = |field, why: String| Err(StopError::BadInput { field, why });
    if traj.segments.is_empty() {
        return bad("trajectory", "no segments".into());
    }
    if velocity.len() != n || acceleration.len() != n {
        return bad("limits", format!("{} and {} values for {n} joints", velocity.len(), acceleration.len()));
    }
    if velocity.iter().chain(acceleration).any(|v| v.is_nan() || *v <= 0.0) {
        return bad("limits", "every limit must be > 0".into());
    }
    if !from_s.is_finite() || before_s.is_nan() {
        return bad("from_s", format!("{from_s} .. {before_s} is not a time span"));
    }
    let from_s = from_s.max(traj.start_time());
    let before_s = before_s.min(traj.end_time());
    if before_s <= from_s {
        return Err(StopError::TooLate { from_s, before_s });
    }
    let t_max = 2.0 * (before_s - from_s);
    // Stopping times from the longest down to 2 ms; the shortest first when that one is wanted.
    let mut times: Vec<f64> = (0..TRIES)
        .map(|k| t_max / STEP.powi(k as i32) / (1.0 + 1e-9))
        .take_while(|&t| t >= 2.0 * CHECK_DT_S)
        .collect();
    if times.is_empty() {
        times.push(t_max / (1.0 + 1e-9));
    }
    if shortest {
        times.reverse();
    }
    for &t_stop in &times {
        for law in [TimeLaw::Constant, TimeLaw::Smooth] {
            let stop = compose(traj, from_s, t_stop, law);
            if worst_ratio(&stop, velocity, acceleration, true).is_none() {
                return Ok(Stop { trajectory: stop, rest_at_s: from_s + 0.5 * t_stop, stop_s: t_stop, law });
            }
        }
    }
    // None: report the gentlest stop's worst ratio, under the better of the two laws.
    let t_stop = t_max / (1.0 + 1e-9);
    let ratios = [TimeLaw::Constant, TimeLaw::Smooth]
        .map(|law| worst_ratio(&compose(traj, from_s, t_stop, law), velocity, acceleration, false));
    let (ratio, joint) =
        ratios.into_iter().flatten().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap_or((f64::NAN, 0));
    Err(StopError::Limits { before_s, rest_s: from_s + 0.5 * t_stop, ratio, joint })
}

/// The worst limit ratio above 1 (with its joint) at 1 ms samples, or none within the limits;
/// with `first`, the first ratio above 1 found.
fn worst_ratio(
    stop: &Trajectory,
    velocity: &[f64],
    acceleration: &[f64],
    first: bool,
) -> Option<(f64, usize)> {
    let mut worst: Option<(f64, usize)> = None;
    for t in stop.sample_times(CHECK_DT_S) {
        let (Some(v), Some(a)) = (stop.velocity(t), stop.acceleration(t)) else { continue };
        for j in 0..v.len() {
            let r = (v[j].abs() / velocity[j]).max(a[j].abs() / acceleration[j]);
            if r > 1.0 + 1e-9 && worst.is_none_or(|w| r > w.0) {
                worst = Some((r, j));
            }
        }
        if first && worst.is_some() {
            break;
        }
    }
    worst
}

/// `traj` from `tau0` under `law` with stopping time `t_stop` until `τ' = 0`, exactly, from
/// t = 0.
fn compose(traj: &Trajectory, tau0: f64, t_stop: f64, law: TimeLaw) -> Trajectory {
    let coeffs = law.coefficients(t_stop);
    let tau = |t: f64| tau0 + coeffs.iter().rev().fold(0.0, |acc, a| acc * t + a);
    let tau_rest = tau(t_stop);
    // t(τ) on [0, t_stop], where τ rises.
    let time_at = |target: f64| {
        let (mut lo, mut hi) = (0.0, t_stop);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if tau(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let mut segments = Vec::new();
    for seg in &traj.segments {
        let (a, b) = (seg.t_start.max(tau0), seg.t_end().min(tau_rest));
        if b - a < 1e-12 {
            continue;
        }
        let ta = if a <= tau0 { 0.0 } else { time_at(a) };
        let tb = if b >= tau_rest { t_stop } else { time_at(b) };
        if tb - ta < 1e-12 {
            continue;
        }
        let curve = compose_segment(seg, tau0, &coeffs, ta, tb);
        segments.push(Segment { t_start: ta, duration: tb - ta, curve, ..seg.clone() });
    }
    Trajectory { segments }
}

/// The curve of `seg` on `t ∈ [ta, tb]` under the time law `τ₀ + Σ a_k t^k`, as a Bézier curve
/// in `u = (t − ta)/(tb − ta)` of the law's degree times the curve's.
fn compose_segment(seg: &Segment, tau0: f64, law: &[f64], ta: f64, tb: f64) -> BezierCurve {
    // σ(u) = (τ(ta + u·w) − t_start)/h as monomials in u, then in the Bernstein basis.
    let w = tb - ta;
    let p = law.len() - 1;
    let mut mono = vec![0.0; p + 1];
    for (k, a) in law.iter().enumerate() {
        for (j, m) in mono.iter_mut().enumerate().take(k + 1) {
            *m += a * binomial(k, j) * ta.powi((k - j) as i32) * w.powi(j as i32);
        }
    }
    mono[0] += tau0 - seg.t_start;
    for m in &mut mono {
        *m /= seg.duration;
    }
    let s: Vec<f64> =
        (0..=p).map(|i| (0..=i).map(|j| binomial(i, j) / binomial(p, j) * mono[j]).sum()).collect();
    let one_minus: Vec<f64> = s.iter().map(|v| 1.0 - v).collect();
    let d = seg.curve.order();
    // Powers σ^k and (1 − σ)^k in the Bernstein basis of degree p·k.
    let mut pow_s = vec![vec![1.0]];
    let mut pow_m = vec![vec![1.0]];
    for k in 1..=d {
        pow_s.push(multiply(&pow_s[k - 1], &s));
        pow_m.push(multiply(&pow_m[k - 1], &one_minus));
    }
    let cp = &seg.curve.control_points;
    let mut out = DMatrix::zeros(cp.nrows(), p * d + 1);
    for k in 0..=d {
        let basis = multiply(&pow_s[k], &pow_m[d - k]);
        let scale = binomial(d, k);
        for (l, b) in basis.iter().enumerate() {
            let mut col = out.column_mut(l);
            col.axpy(scale * b, &cp.column(k), 1.0);
        }
    }
    BezierCurve::new(out)
}

/// The product of two polynomials given by Bernstein coefficients (degrees m and n), in the
/// Bernstein basis of degree m + n.
fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
    let (m, n) = (a.len() - 1, b.len() - 1);
    let mut out = vec![0.0; m + n + 1];
    for (i, ai) in a.iter().enumerate() {
        for (j, bj) in b.iter().enumerate() {
            out[i + j] += ai * bj * binomial(m, i) * binomial(n, j) / binomial(m + n, i + j);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(a: f64, b: f64, t_start: f64, duration: f64) -> Segment {
        // A quintic Bézier of a straight line at constant speed.
        let cp = DMatrix::from_fn(1, 6, |_, k| a + (b - a) * k as f64 / 5.0);
        Segment { subgraph: 1, region: 0, t_start, duration, curve: BezierCurve::new(cp) }
    }

    #[test]
    fn the_composition_is_exact() {
        let traj = Trajectory { segments: vec![line(0.0, 1.0, 0.0, 1.0), line(1.0, 3.0, 1.0, 1.0)] };
        let (tau0, t_stop) = (0.4, 2.0);
        for law in [TimeLaw::Constant, TimeLaw::Smooth] {
            let stop = compose(&traj, tau0, t_stop, law);
            for k in 0..=100 {
                let t = k as f64 / 100.0 * t_stop;
                let s = t / t_stop;
                let (tau, rate) = match law {
                    TimeLaw::Constant => (tau0 + t - 0.5 * t * t / t_stop, 1.0 - s),
                    TimeLaw::Smooth => {
                        (tau0 + t - t * s * s + 0.5 * t * s * s * s, 1.0 - 3.0 * s * s + 2.0 * s * s * s)
                    }
                };
                let want = traj.position(tau).unwrap()[0];
                let got = stop.position(t).unwrap()[0];
                assert!((want - got).abs() < 1e-12, "{law:?}, t = {t}: {got} vs {want}");
                let v_want = traj.velocity(tau).unwrap()[0] * rate;
                assert!((stop.velocity(t).unwrap()[0] - v_want).abs() < 1e-9, "{law:?}, t = {t}");
            }
            assert!((stop.end_time() - t_stop).abs() < 1e-9);
            assert!(stop.velocity(stop.end_time()).unwrap()[0].abs() < 1e-12, "at rest");
        }
    }

    #[test]
    fn a_stop_keeps_the_limits_and_ends_in_time() {
        // 1 rad/s along a line; stop before t = 1.5 from t = 1.0 with a ≤ 4 rad/s².
        let traj = Trajectory { segments: vec![line(0.0, 1.0, 0.0, 1.0), line(1.0, 2.0, 1.0, 1.0)] };
        let s = stop_along(&traj, 1.0, 1.5, &[1.0], &[4.0]).expect("a stop");
        assert!(s.rest_at_s <= 1.5 && s.rest_at_s > 1.0);
        // Constant deceleration |q_τ|/T ≤ 4: the shortest stop within 1.5 of the limit.
        assert_eq!(s.law, TimeLaw::Constant);
        assert!(s.stop_s >= 0.25 - 1e-9 && s.stop_s < 0.25 * STEP, "{}", s.stop_s);
        let end = s.trajectory.end_time();
        assert!(s.trajectory.velocity(end).unwrap()[0].abs() < 1e-12);
        assert!((s.trajectory.position(0.0).unwrap()[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_smooth_law_stops_where_the_old_trajectory_already_decelerates_near_a_limit() {
        // Joint 0 decelerates at 0.95 of its limit (q = 0.2τ − 0.475τ²); joint 1 runs at 1 rad/s.
        let cp = DMatrix::from_row_slice(2, 3, &[0.0, 0.1, -0.275, 0.0, 0.5, 1.0]);
        let seg =
            Segment { subgraph: 1, region: 0, t_start: 0.0, duration: 1.0, curve: BezierCurve::new(cp) };
        let traj = Trajectory { segments: vec![seg] };
        // A constant law adds 0.2/T at once to joint 0's 0.95: over the limit for any T.
        let s = stop_along(&traj, 0.0, 0.5, &[2.0, 2.0], &[1.0, 100.0]).expect("a smooth stop");
        assert_eq!(s.law, TimeLaw::Smooth);
        assert!(s.rest_at_s <= 0.5);
        assert!(worst_ratio(&s.trajectory, &[2.0, 2.0], &[1.0, 100.0], false).is_none());
        let end = s.trajectory.end_time();
        let a = s.trajectory.acceleration(end).unwrap();
        assert!(s.trajectory.velocity(end).unwrap().norm() < 1e-12 && a.norm() < 1e-6, "at rest, {a}");
    }

    #[test]
    fn no_stop_is_made_when_none_fits() {
        let traj = Trajectory { segments: vec![line(0.0, 1.0, 0.0, 1.0)] };
        // 0.1 s at 1 rad/s needs 5 rad/s² at least.
        let e = stop_along(&traj, 0.5, 0.6, &[1.0], &[2.0]).expect_err("no stop");
        assert!(matches!(e, StopError::Limits { joint: 0, .. }), "{e}");
        let e = stop_along(&traj, 0.7, 0.6, &[1.0], &[2.0]).expect_err("too late");
        assert!(matches!(e, StopError::TooLate { .. }), "{e}");
        let e = stop_along(&traj, 0.1, 0.6, &[1.0], &[f64::NAN]).expect_err("bad limit");
        assert!(matches!(e, StopError::BadInput { field: "limits", .. }), "{e}");
    }
}
