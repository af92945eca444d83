//! `gcs-planner plan`.

use gcs_planner::io::{read_problem_file, write_samples_csv, write_trajectory_json};
use gcs_planner::trajopt::{plan, PlanResult, PlanStatus, PlannerSettings};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

/// Exit code: solved.
pub const EXIT_OK: u8 = 0;
/// Exit code: the solver found no trajectory (infeasible, time limit, solver error).
pub const EXIT_NOT_SOLVED: u8 = 1;
/// Exit code: the input could not be read or is invalid.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code: an output file could not be written.
pub const EXIT_OUTPUT: u8 = 3;
/// Exit code: solved, but the checker rejected the trajectory (only with `--strict`).
pub const EXIT_CHECK_FAILED: u8 = 4;

/// Arguments of `plan`.
pub struct PlanArgs {
    pub problem: PathBuf,
    pub out: Option<PathBuf>,
    pub svg: Option<PathBuf>,
    pub samples: Option<f64>,
    pub csv: Option<PathBuf>,
    pub strict: bool,
}

fn write_json(path: &Option<PathBuf>, value: &serde_json::Value) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).map_err(|e| format!("serializing the trajectory: {e}"))?;
    match path {
        Some(p) => std::fs::write(p, text + "\n").map_err(|e| format!("{}: {e}", p.display())),
        None => {
            println!("{text}");
            Ok(())
        }
    }
}

/// Runs `plan`; returns the exit code.
pub fn run(a: &PlanArgs) -> u8 {
    if let Some(dt) = a.samples {
        if !(dt.is_finite() && dt > 0.0) {
            eprintln!("--samples: {dt} is not a positive number of seconds");
            return EXIT_BAD_INPUT;
        }
    }
    if a.samples.is_some() && a.csv.is_none() && a.out.is_none() {
        eprintln!("--samples: give --csv FILE (or --out FILE) so that the samples and the trajectory do not both go to stdout");
        return EXIT_BAD_INPUT;
    }
    let problem = match read_problem_file(&a.problem) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}", super::file_error(&a.problem, &e));
            return EXIT_BAD_INPUT;
        }
    };
    if !problem.solver.nonlinear && !problem.obstacles.is_empty() {
        eprintln!("warning: obstacles are only used by nonlinear rounding (solver.nonlinear: true); this convex GCS result ignores them");
    }
    let result = plan(&problem, &PlannerSettings::default());
    let json = write_trajectory_json(&result, &problem);
    if let Err(e) = write_json(&a.out, &json) {
        eprintln!("{e}");
        return EXIT_OUTPUT;
    }
    if let Some(svg) = &a.svg {
        if let Err(e) = gcs_planner::plot::render_svg(&problem, &result, svg) {
            eprintln!("{e}");
            return EXIT_OUTPUT;
        }
    }
    if result.status != PlanStatus::Solved {
        eprintln!("{}", result.error.as_deref().unwrap_or(result.status.as_str()));
        return EXIT_NOT_SOLVED;
    }
    if let (Some(dt), Some(traj)) = (a.samples, &result.trajectory) {
        let written = match &a.csv {
            Some(p) => File::create(p).map_err(|e| format!("{}: {e}", p.display())).and_then(|f| {
                let mut w = BufWriter::new(f);
                write_samples_csv(traj, dt, &mut w).map_err(|e| e.to_string())?;
                w.flush().map_err(|e| e.to_string())
            }),
            None => write_samples_csv(traj, dt, &mut std::io::stdout().lock()).map_err(|e| e.to_string()),
        };
        if let Err(e) = written {
            eprintln!("samples: {e}");
            return EXIT_OUTPUT;
        }
    }
    eprintln!("{}", summary_line(&result));
    if let Some(check) = &result.check {
        if !check.passed {
            eprintln!("warning: the independent checker rejected the trajectory: {}", check.summary());
            if a.strict {
                return EXIT_CHECK_FAILED;
            }
        }
    }
    EXIT_OK
}

/// The line `plan` prints to stderr for a solved problem, e.g.
/// `solved: cost 24.2959, duration 12.60 s, solve 0.093 s, check passed`. A rejected
/// trajectory ends in `check FAILED (N violations)`; the reasons follow on a `warning:` line.
fn summary_line(result: &PlanResult) -> String {
    let number =
        |x: Option<f64>, digits: usize| x.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"));
    let verdict = match &result.check {
        Some(c) if c.passed => "check passed".to_string(),
        Some(c) => {
            let n = c.violations.len();
            format!("check FAILED ({n} violation{})", if n == 1 { "" } else { "s" })
        }
        None => "not checked".to_string(),
    };
    format!(
        "{}: cost {}, duration {} s, solve {:.3} s, {verdict}",
        result.status,
        number(result.cost, 4),
        number(result.trajectory.as_ref().map(|t| t.duration()), 2),
        result.timing.total,
    )
}
