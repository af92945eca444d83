//! A stop along a trajectory's own path: from trajectory time `τ₀` the robot keeps to the same
//! path under the time law `τ(t) = τ₀ + t − c t²/2` and is at rest at `τ₀ + 1/(2c)`, before a
//! given time on the path (the first point too close to an obstacle). Velocities only shrink
//! (`τ' = 1 − c t ∈ [0, 1]`); accelerations become `q_ττ τ'² − c q_τ` and are checked against
//! the limits at 1 ms samples for each deceleration `c` tried.
//!
//! Each piece of an old segment becomes an exact Bézier curve of twice its degree: the old
//! curve composed with the quadratic time law.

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

/// A stop that was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// The stopping trajectory, from time 0 (at the old trajectory's `from_s`) to rest.
    pub trajectory: Trajectory,
    /// The old trajectory's time where the robot comes to rest (s).
    pub rest_at_s: f64,
    /// The path deceleration c (1/s).
    pub deceleration: f64,
}

/// Decelerations tried: from the gentlest that ends in time, each this factor stronger.
const STEP: f64 = 1.5;
/// Decelerations tried at most.
const TRIES: usize = 24;
/// Limits are checked at samples this far apart (s).
const CHECK_DT_S: f64 = 1e-3;

/// Stops `traj` along its path from time `from_s`, at rest before `before_s`, within the
/// per-joint `velocity` and `acceleration` limits (magnitudes). Of the decelerations that end in
/// time and keep the limits at 1 ms samples, the strongest is taken (at rest farthest from
/// `before_s`).
pub fn stop_along(
    traj: &Trajectory,
    from_s: f64,
    before_s: f64,
    velocity: &[f64],
    acceleration: &[f64],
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
    let c_min = 1.0 / (2.0 * (before_s - from_s));
    let mut gentlest: Option<StopError> = None;
    let mut best = None;
    for k in 0..TRIES {
        let c = c_min * STEP.powi(k as i32) * (1.0 + 1e-9);
        let stop = compose(traj, from_s, c);
        match worst_ratio(&stop, velocity, acceleration) {
            None => best = Some(Stop { trajectory: stop, rest_at_s: from_s + 0.5 / c, deceleration: c }),
            Some((ratio, joint)) if k == 0 => {
                gentlest = Some(StopError::Limits { before_s, rest_s: from_s + 0.5 / c, ratio, joint })
            }
            Some(_) => {}
        }
        if 0.5 / c < CHECK_DT_S {
            break;
        }
    }
    best.ok_or_else(|| gentlest.unwrap_or(StopError::TooLate { from_s, before_s }))
}

/// The worst limit ratio above 1 (with its joint) at 1 ms samples, or none within the limits.
fn worst_ratio(stop: &Trajectory, velocity: &[f64], acceleration: &[f64]) -> Option<(f64, usize)> {
    let mut worst: Option<(f64, usize)> = None;
    for t in stop.sample_times(CHECK_DT_S) {
        let (Some(v), Some(a)) = (stop.velocity(t), stop.acceleration(t)) else { continue };
        for j in 0..v.len() {
            let r = (v[j].abs() / velocity[j]).max(a[j].abs() / acceleration[j]);
            if r > 1.0 + 1e-9 && worst.is_none_or(|w| r > w.0) {
                worst = Some((r, j));
            }
        }
    }
    worst
}

/// `traj` from `tau0` under `τ(t) = τ₀ + t − c t²/2` until `τ' = 0`, exactly, from t = 0.
fn compose(traj: &Trajectory, tau0: f64, c: f64) -> Trajectory {
    let t_rest = 1.0 / c;
    let tau_rest = tau0 + 0.5 * t_rest;
    // t(τ) on the rising branch.
    let time_at = |tau: f64| (1.0 - (1.0 - 2.0 * c * (tau - tau0)).max(0.0).sqrt()) / c;
    let mut segments = Vec::new();
    for seg in &traj.segments {
        let (a, b) = (seg.t_start.max(tau0), seg.t_end().min(tau_rest));
        if b - a < 1e-12 {
            continue;
        }
        let (ta, tb) = (time_at(a), if b >= tau_rest { t_rest } else { time_at(b) });
        if tb - ta < 1e-12 {
            continue;
        }
        let curve = compose_segment(seg, tau0, c, ta, tb);
        segments.push(Segment { t_start: ta, duration: tb - ta, curve, ..seg.clone() });
    }
    Trajectory { segments }
}

/// The curve of `seg` on `t ∈ [ta, tb]` under the time law, as a Bézier curve in
/// `u = (t − ta)/(tb − ta)` of twice the degree.
fn compose_segment(seg: &Segment, tau0: f64, c: f64, ta: f64, tb: f64) -> BezierCurve {
    // σ(u) = (τ(ta + u·w) − t_start)/h, quadratic in u, in the Bernstein basis of degree 2.
    let w = tb - ta;
    let sigma = |t: f64| (tau0 + t - 0.5 * c * t * t - seg.t_start) / seg.duration;
    let (s0, s2) = (sigma(ta), sigma(tb));
    let ds0 = (1.0 - c * ta) * w / seg.duration; // dσ/du at u = 0
    let s1 = s0 + ds0 / 2.0;
    let s = [s0, s1, s2];
    let one_minus = [1.0 - s0, 1.0 - s1, 1.0 - s2];
    let d = seg.curve.order();
    // Powers σ^k and (1 − σ)^k in the Bernstein basis of degree 2k.
    let mut pow_s = vec![vec![1.0]];
    let mut pow_m = vec![vec![1.0]];
    for k in 1..=d {
        pow_s.push(multiply(&pow_s[k - 1], &s));
        pow_m.push(multiply(&pow_m[k - 1], &one_minus));
    }
    let cp = &seg.curve.control_points;
    let mut out = DMatrix::zeros(cp.nrows(), 2 * d + 1);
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
        let (tau0, c) = (0.4, 0.5);
        let stop = compose(&traj, tau0, c);
        for k in 0..=100 {
            let t = k as f64 / 100.0 / c;
            let tau = tau0 + t - 0.5 * c * t * t;
            let want = traj.position(tau).unwrap()[0];
            let got = stop.position(t).unwrap()[0];
            assert!((want - got).abs() < 1e-12, "t = {t}: {got} vs {want}");
            let v_want = traj.velocity(tau).unwrap()[0] * (1.0 - c * t);
            assert!((stop.velocity(t).unwrap()[0] - v_want).abs() < 1e-9);
        }
        assert!(stop.velocity(stop.end_time()).unwrap()[0].abs() < 1e-12, "at rest");
    }

    #[test]
    fn a_stop_keeps_the_limits_and_ends_in_time() {
        // 1 rad/s along a line; stop before t = 1.5 from t = 1.0 with a ≤ 4 rad/s².
        let traj = Trajectory { segments: vec![line(0.0, 1.0, 0.0, 1.0), line(1.0, 2.0, 1.0, 1.0)] };
        let s = stop_along(&traj, 1.0, 1.5, &[1.0], &[4.0]).expect("a stop");
        assert!(s.rest_at_s <= 1.5 && s.rest_at_s > 1.0);
        // Constant deceleration c·|q_τ| = c ≤ 4: the strongest stop within 1.5 of the limit.
        assert!(s.deceleration <= 4.0 + 1e-9 && s.deceleration > 4.0 / STEP, "{}", s.deceleration);
        let end = s.trajectory.end_time();
        assert!(s.trajectory.velocity(end).unwrap()[0].abs() < 1e-12);
        assert!((s.trajectory.position(0.0).unwrap()[0] - 1.0).abs() < 1e-12);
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
