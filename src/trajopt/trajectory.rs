//! The piecewise-Bézier trajectory `q(t)`: on segment i, `q(t) = rᵢ((t − t_start,i)/hᵢ)`.

use crate::bezier::BezierCurve;
use nalgebra::DVector;

/// One segment of duration `duration > 0` seconds in one region.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Index of the subgraph in the problem.
    pub subgraph: usize,
    /// Index of the region within the subgraph.
    pub region: usize,
    /// Start time, seconds.
    pub t_start: f64,
    /// Duration h, seconds.
    pub duration: f64,
    /// The path curve r(s), s ∈ [0, 1].
    pub curve: BezierCurve,
}

impl Segment {
    /// End time, seconds.
    pub fn t_end(&self) -> f64 {
        self.t_start + self.duration
    }

    /// `dᵏq/dtᵏ` at local parameter `s ∈ [0, 1]`: `r⁽ᵏ⁾(s) / hᵏ`.
    pub fn derivative_at(&self, k: usize, s: f64) -> DVector<f64> {
        let d = if k == 0 { self.curve.eval(s) } else { self.curve.derivative(k).eval(s) };
        d / self.duration.powi(k as i32)
    }
}

/// A piecewise-Bézier trajectory, segments back to back in time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Segments in time order.
    pub segments: Vec<Segment>,
}

impl Trajectory {
    /// Configuration-space dimension (0 for an empty trajectory).
    pub fn dim(&self) -> usize {
        self.segments.first().map(|s| s.curve.dim()).unwrap_or(0)
    }

    /// Start time, seconds.
    pub fn start_time(&self) -> f64 {
        self.segments.first().map(|s| s.t_start).unwrap_or(0.0)
    }

    /// End time, seconds.
    pub fn end_time(&self) -> f64 {
        self.segments.last().map(|s| s.t_end()).unwrap_or(0.0)
    }

    /// Total duration, seconds.
    pub fn duration(&self) -> f64 {
        self.end_time() - self.start_time()
    }

    /// Segment index and local parameter for time `t` (clamped to the time span).
    pub fn locate(&self, t: f64) -> Option<(usize, f64)> {
        if self.segments.is_empty() {
            return None;
        }
        let t = t.clamp(self.start_time(), self.end_time());
        let i = self.segments.partition_point(|s| s.t_end() < t).min(self.segments.len() - 1);
        let seg = &self.segments[i];
        Some((i, ((t - seg.t_start) / seg.duration).clamp(0.0, 1.0)))
    }

    /// `dᵏq/dtᵏ (t)` (k = 0 position, 1 velocity, 2 acceleration, 3 jerk, …).
    pub fn derivative(&self, k: usize, t: f64) -> Option<DVector<f64>> {
        self.locate(t).map(|(i, s)| self.segments[i].derivative_at(k, s))
    }

    /// Position at t.
    pub fn position(&self, t: f64) -> Option<DVector<f64>> {
        self.derivative(0, t)
    }
    /// Velocity at t.
    pub fn velocity(&self, t: f64) -> Option<DVector<f64>> {
        self.derivative(1, t)
    }
    /// Acceleration at t.
    pub fn acceleration(&self, t: f64) -> Option<DVector<f64>> {
        self.derivative(2, t)
    }
    /// Jerk at t.
    pub fn jerk(&self, t: f64) -> Option<DVector<f64>> {
        self.derivative(3, t)
    }

    /// The part of the trajectory between `t0` and `t1` (clamped to its span), with the
    /// segments cut there at the same times; empty when the stretch is shorter than 1 ns.
    pub fn window(&self, t0: f64, t1: f64) -> Trajectory {
        let (t0, t1) = (t0.max(self.start_time()), t1.min(self.end_time()));
        let mut segments = Vec::new();
        for seg in &self.segments {
            let (a, b) = (seg.t_start.max(t0), seg.t_end().min(t1));
            if b - a < 1e-9 {
                continue;
            }
            let mut curve = seg.curve.clone();
            let (s0, s1) = ((a - seg.t_start) / seg.duration, (b - seg.t_start) / seg.duration);
            if s1 < 1.0 {
                curve = curve.split(s1).0;
            }
            if s0 > 0.0 {
                curve = curve.split(s0 / s1).1;
            }
            segments.push(Segment { t_start: a, duration: b - a, curve, ..seg.clone() });
        }
        Trajectory { segments }
    }

    /// The same trajectory `dt_s` seconds later.
    pub fn shifted(mut self, dt_s: f64) -> Trajectory {
        for seg in &mut self.segments {
            seg.t_start += dt_s;
        }
        self
    }

    /// Appends `next`, shifted so that it starts where this one ends.
    pub fn append(&mut self, next: Trajectory) {
        let dt = self.end_time() - next.start_time();
        let empty = self.segments.is_empty();
        let next = if empty { next } else { next.shifted(dt) };
        self.segments.extend(next.segments);
    }

    /// Times `start, start + dt, …` up to and including the end time.
    pub fn sample_times(&self, dt: f64) -> Vec<f64> {
        let (t0, t1) = (self.start_time(), self.end_time());
        if self.segments.is_empty() || dt <= 0.0 || !dt.is_finite() {
            return Vec::new();
        }
        let n = ((t1 - t0) / dt).floor() as usize;
        let mut ts: Vec<f64> = (0..=n).map(|i| t0 + i as f64 * dt).collect();
        if t1 - ts[ts.len() - 1] > 1e-12 {
            ts.push(t1);
        }
        ts
    }
}
