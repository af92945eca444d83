//! `gcs-planner retime`: time-optimal retiming (TOPP-RA) of a planned trajectory's path.

use gcs_planner::io::{read_problem_file, read_trajectory_file};
use gcs_planner::retime::{
    bounds_from_problem, check_retimed, retime, Discretization, GeometricPath, JunctionMode, PathBounds,
    RetimeError, RetimeSettings,
};
use gcs_planner::trajopt::Bounds;
use nalgebra::DVector;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Format string of the files written by `retime`.
pub const RETIMED_FORMAT: &str = "gcs-planner/retimed@1";

/// Tolerance of the check written to the file: ratios up to 1 + this pass.
pub const CHECK_TOLERANCE: f64 = 1e-3;

const EXIT_OK: u8 = 0;
const EXIT_NOT_SOLVED: u8 = 1;
const EXIT_BAD_INPUT: u8 = 2;
const EXIT_OUTPUT: u8 = 3;

/// Arguments of `retime`.
#[derive(Debug, clap::Args)]
pub struct RetimeArgs {
    /// The problem the trajectory was planned for (bounds: each segment's subgraph's
    /// velocity_bounds and order-2 derivative_bounds).
    pub problem: PathBuf,
    /// The trajectory file written by `plan`.
    pub trajectory: PathBuf,
    /// Where to write the retimed trajectory (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Grid intervals on the path (default: 100 per segment).
    #[arg(long, value_name = "N")]
    pub grid: Option<usize>,
    /// Use |q̇_j| ≤ V for every joint instead of the problem's velocity bounds.
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub max_velocity: Option<f64>,
    /// Use |q̈_j| ≤ A for every joint instead of the problem's acceleration bounds.
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub max_acceleration: Option<f64>,
    /// Junctions: `continuous` (q̇ continuous, stop at corners) or `pointwise` (as toppra).
    #[arg(long, default_value = "continuous")]
    pub junctions: String,
    /// Discretization: `collocation` or `interpolation`.
    #[arg(long, default_value = "collocation")]
    pub scheme: String,
    /// Number of uniform time samples written.
    #[arg(long, default_value_t = 201)]
    pub samples: usize,
}

fn positive(flag: &str, v: Option<f64>) -> Result<Option<f64>, String> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(format!("{flag}: {x} is not a finite number > 0")),
        _ => Ok(v),
    }
}

fn numbers(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| json!(x)).collect())
}

fn vector(v: &DVector<f64>) -> Value {
    numbers(v.as_slice())
}

/// Runs `retime`; returns the exit code.
pub fn run(a: &RetimeArgs) -> u8 {
    let (vmax, amax) = match (
        positive("--max-velocity", a.max_velocity),
        positive("--max-acceleration", a.max_acceleration),
    ) {
        (Ok(v), Ok(acc)) => (v, acc),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("{e}");
            return EXIT_BAD_INPUT;
        }
    };
    let Some(junctions) = JunctionMode::parse(&a.junctions) else {
        eprintln!("--junctions: `{}` is not one of continuous, pointwise", a.junctions);
        return EXIT_BAD_INPUT;
    };
    let Some(scheme) = Discretization::parse(&a.scheme) else {
        eprintln!("--scheme: `{}` is not one of collocation, interpolation", a.scheme);
        return EXIT_BAD_INPUT;
    };
    if a.samples < 2 {
        eprintln!("--samples: {} is fewer than 2", a.samples);
        return EXIT_BAD_INPUT;
    }
    let problem = match read_problem_file(&a.problem) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}", super::file_error(&a.problem, &e));
            return EXIT_BAD_INPUT;
        }
    };
    let traj = match read_trajectory_file(&a.trajectory, &problem) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}", super::file_error(&a.trajectory, &e));
            return EXIT_BAD_INPUT;
        }
    };
    let path = match GeometricPath::from_trajectory(&traj) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}: {e}", a.trajectory.display());
            return EXIT_BAD_INPUT;
        }
    };
    let n = path.dim();
    let sym = |m: f64| Bounds::symmetric(DVector::from_element(n, m));
    let bounds: Vec<PathBounds> = bounds_from_problem(&problem, &traj)
        .into_iter()
        .map(|b| PathBounds {
            velocity: vmax.map(sym).or(b.velocity),
            acceleration: amax.map(sym).or(b.acceleration),
        })
        .collect();
    let settings = RetimeSettings { grid: a.grid, junctions, scheme, ..RetimeSettings::default() };
    let start = Instant::now();
    let retimed = match retime(&path, &bounds, &settings) {
        Ok(r) => r,
        Err(e @ RetimeError::Infeasible { .. }) => {
            eprintln!("{e}");
            return EXIT_NOT_SOLVED;
        }
        Err(e) => {
            eprintln!("{e}");
            return EXIT_BAD_INPUT;
        }
    };
    let solve_s = start.elapsed().as_secs_f64();
    let check = match check_retimed(&retimed, &bounds, 0, CHECK_TOLERANCE) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("check: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let samples: Vec<Value> = retimed
        .sample_uniform(a.samples)
        .iter()
        .map(|s| json!({ "t": s.t, "q": vector(&s.q), "qd": vector(&s.qd), "qdd": vector(&s.qdd) }))
        .collect();
    let out = json!({
        "format": RETIMED_FORMAT,
        "duration": retimed.duration,
        "planned_duration": traj.duration(),
        "segments": path.segments(),
        "junctions": junctions.as_str(),
        "scheme": scheme.as_str(),
        "stops": retimed.stops,
        "grid": { "s": numbers(&retimed.s), "sdot": numbers(&retimed.sdot), "t": numbers(&retimed.t) },
        "samples": samples,
        "check": {
            "max_velocity_ratio": check.max_velocity_ratio,
            "max_acceleration_ratio": check.max_acceleration_ratio,
            "max_fd_acceleration_ratio": check.max_fd_acceleration_ratio,
            "worst_time": check.worst_time,
            "samples": check.samples,
            "tolerance": check.tolerance,
            "passed": check.passed,
        },
        "timing_s": { "retime": solve_s },
    });
    let text = match serde_json::to_string_pretty(&out) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("serializing the retimed trajectory: {e}");
            return EXIT_OUTPUT;
        }
    };
    if let Err(e) = std::fs::write(&a.out, text + "\n") {
        eprintln!("{}: {e}", a.out.display());
        return EXIT_OUTPUT;
    }
    println!(
        "retimed: duration {:.4} s (planned {:.4} s), {} segments, {} grid points, {} stops, retimed in {:.4} s; check {} (max velocity ratio {:.4}, max acceleration ratio {:.4}, finite-difference {:.4})",
        retimed.duration,
        traj.duration(),
        path.segments(),
        retimed.s.len(),
        retimed.stops.len(),
        solve_s,
        if check.passed { "passed" } else { "FAILED" },
        check.max_velocity_ratio,
        check.max_acceleration_ratio,
        check.max_fd_acceleration_ratio,
    );
    if !check.passed {
        eprintln!(
            "warning: the retimed trajectory exceeds its bounds by more than {CHECK_TOLERANCE} (worst at t = {:.4} s)",
            check.worst_time
        );
    }
    EXIT_OK
}
