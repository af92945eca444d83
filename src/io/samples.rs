//! Uniform samples of a trajectory as CSV.

use super::error::OutputError;
use crate::trajopt::Trajectory;
use std::io::Write;

/// Writes `t,q0,…,v0,…,a0,…` (position, velocity, acceleration per coordinate) with one row
/// per time of [`Trajectory::sample_times`]`(dt)`; `dt` must be finite and > 0. An empty
/// trajectory gives the header `t` alone.
pub fn write_samples_csv(traj: &Trajectory, dt: f64, out: &mut impl Write) -> Result<(), OutputError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(OutputError::InvalidStep { dt });
    }
    let n = traj.dim();
    let mut header = vec!["t".to_string()];
    for prefix in ["q", "v", "a"] {
        header.extend((0..n).map(|i| format!("{prefix}{i}")));
    }
    writeln!(out, "{}", header.join(","))?;
    let mut row: Vec<String> = Vec::with_capacity(1 + 3 * n);
    for t in traj.sample_times(dt) {
        row.clear();
        row.push(t.to_string());
        for k in 0..3 {
            match traj.derivative(k, t) {
                Some(v) => row.extend(v.iter().map(|x| x.to_string())),
                None => row.extend((0..n).map(|_| String::new())),
            }
        }
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}
