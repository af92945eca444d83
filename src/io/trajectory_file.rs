//! Trajectory files (format 1): writing a [`PlanResult`], reading the trajectory back.
//!
//! Written keys: `format`, `status`, `duration`, `cost`, `relaxation_cost`, `path`,
//! `segments`, `candidates`, `timing_s` (`total`, `transcription`, `relaxation`,
//! `rounding`, `check`), `error` (only when the status is not `solved`), `check`
//! (`passed`, `violations`, `metrics`) and `stats` (the [`GraphStats`] fields). Absent values
//! (`duration`, `cost`, `relaxation_cost` without a trajectory; a candidate's cost; `check`
//! when no check ran) are written as `null`, so every file has the same keys; non-finite
//! numbers become `null` too (JSON has no NaN).

use super::error::{parse_error, ProblemError};
use super::problem_file::Num;
use super::FileFormat;
use crate::bezier::BezierCurve;
use crate::trajopt::{
    CheckReport, GraphStats, PlanResult, PlanStatus, Problem, RegionRef, Segment, Trajectory,
};
use nalgebra::DMatrix;
use serde::de::IgnoredAny;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::path::Path;

/// The only trajectory format string written and accepted.
pub const TRAJECTORY_FORMAT: &str = "gcs-planner/trajectory@1";

/// The checker's verdict as written in trajectory files: `passed`, `violations` (one line
/// each), `metrics` (by name).
pub fn check_json(c: &CheckReport) -> Value {
    let metrics: Map<String, Value> = c.metrics.iter().map(|(k, v)| (k.name(), json!(v))).collect();
    let violations: Vec<&str> = c.violations.iter().map(|v| v.message.as_str()).collect();
    json!({ "passed": c.passed, "violations": violations, "metrics": metrics })
}

/// Name of subgraph `i` (a placeholder if the index is out of range).
fn subgraph_name(problem: &Problem, i: usize) -> String {
    problem.subgraphs.get(i).map_or_else(|| format!("#{i}"), |s| s.name.clone())
}

/// `[[subgraph name, region index], …]`.
fn path_json(path: &[RegionRef], problem: &Problem) -> Value {
    Value::Array(path.iter().map(|&(s, r)| json!([subgraph_name(problem, s), r])).collect())
}

/// One segment: subgraph name, region, times, control points as a list of points.
fn segment_json(s: &Segment, problem: &Problem) -> Value {
    let cp = &s.curve.control_points;
    let points: Vec<Value> =
        (0..cp.ncols()).map(|j| json!((0..cp.nrows()).map(|i| cp[(i, j)]).collect::<Vec<_>>())).collect();
    json!({
        "subgraph": subgraph_name(problem, s.subgraph),
        "region": s.region,
        "t_start": s.t_start,
        "duration": s.duration,
        "control_points": points,
    })
}

/// The [`GraphStats`] as an object.
fn stats_json(s: &GraphStats) -> Value {
    json!({
        "vertices": s.vertices,
        "edges": s.edges,
        "active_edges": s.active_edges,
        "conic_vars": s.conic_vars,
        "conic_rows": s.conic_rows,
        "conic_socs": s.conic_socs,
        "relaxation_iterations": s.relaxation_iterations,
        "relaxation_solver_s": s.relaxation_solver_s,
        "relaxation_build_s": s.relaxation_build_s,
        "restriction_solver_s": s.restriction_solver_s,
        "rounding_draw_s": s.rounding_draw_s,
        "guess_reused": s.guess_reused,
        "restrictions_reused": s.restrictions_reused,
        "paths_pruned": s.paths_pruned,
        "scp_iterations": s.scp_iterations,
    })
}

/// The trajectory file of `result` for `problem`, as JSON.
pub fn write_trajectory_json(result: &PlanResult, problem: &Problem) -> Value {
    let segments: Vec<Value> = result
        .trajectory
        .iter()
        .flat_map(|t| t.segments.iter())
        .filter(|s| s.duration > 0.0)
        .map(|s| segment_json(s, problem))
        .collect();
    let candidates: Vec<Value> = result
        .candidates
        .iter()
        .map(|c| json!({ "path": path_json(&c.path, problem), "cost": c.cost, "status": c.describe(), "time_s": c.time_s }))
        .collect();
    let t = &result.timing;
    let mut out = Map::new();
    out.insert("format".into(), json!(TRAJECTORY_FORMAT));
    out.insert("status".into(), json!(result.status.as_str()));
    out.insert("duration".into(), json!(result.trajectory.as_ref().map(Trajectory::duration)));
    out.insert("cost".into(), json!(result.cost));
    out.insert("relaxation_cost".into(), json!(result.relaxation_cost));
    out.insert("path".into(), path_json(&result.path, problem));
    out.insert("segments".into(), Value::Array(segments));
    out.insert("candidates".into(), Value::Array(candidates));
    out.insert(
        "timing_s".into(),
        json!({ "total": t.total, "transcription": t.transcription, "relaxation": t.relaxation,
                "rounding": t.rounding, "nonlinear": t.nonlinear, "check": t.check }),
    );
    if result.status != PlanStatus::Solved {
        let why = result.error.clone().unwrap_or_else(|| result.status.as_str().to_string());
        out.insert("error".into(), json!(why));
    }
    out.insert("check".into(), json!(result.check.as_ref().map(check_json)));
    out.insert("stats".into(), stats_json(&result.stats));
    Value::Object(out)
}

/// Writes [`write_trajectory_json`] to `path`, pretty-printed.
pub fn write_trajectory_file(
    path: &Path,
    result: &PlanResult,
    problem: &Problem,
) -> Result<(), super::OutputError> {
    let err = |message: String| super::OutputError::Write { file: path.display().to_string(), message };
    let mut text = serde_json::to_string_pretty(&write_trajectory_json(result, problem))
        .map_err(|e| err(e.to_string()))?;
    text.push('\n');
    std::fs::write(path, text).map_err(|e| err(e.to_string()))
}

/// The keys of a trajectory file; only `format` and `segments` are used when reading back.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct TrajectoryFile {
    format: String,
    status: String,
    #[serde(default)]
    duration: Option<IgnoredAny>,
    #[serde(default)]
    cost: Option<IgnoredAny>,
    #[serde(default)]
    relaxation_cost: Option<IgnoredAny>,
    #[serde(default)]
    path: Option<IgnoredAny>,
    #[serde(default)]
    segments: Vec<SegmentFile>,
    #[serde(default)]
    candidates: Option<IgnoredAny>,
    #[serde(default)]
    timing_s: Option<IgnoredAny>,
    #[serde(default)]
    error: Option<IgnoredAny>,
    #[serde(default)]
    check: Option<IgnoredAny>,
    #[serde(default)]
    stats: Option<IgnoredAny>,
}

/// One segment as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentFile {
    subgraph: String,
    region: usize,
    t_start: Num,
    duration: Num,
    control_points: Vec<Vec<Num>>,
}

/// Reads the trajectory of a trajectory file back, checked against `problem`: known subgraph
/// names, regions in range, `order + 1` control points of the problem's dimension, positive
/// durations, segments back to back in time.
pub fn read_trajectory_json(value: &Value, problem: &Problem) -> Result<Trajectory, ProblemError> {
    if let Some(Value::String(found)) = value.get("format") {
        if found != TRAJECTORY_FORMAT {
            return Err(ProblemError::Format { found: found.clone(), expected: TRAJECTORY_FORMAT });
        }
    }
    let file: TrajectoryFile = serde_path_to_error::deserialize(value)
        .map_err(|e| parse_error(FileFormat::Json, e.path().to_string(), e.inner()))?;
    if !["solved", "infeasible", "time_limit", "error"].contains(&file.status.as_str()) {
        return Err(ProblemError::invalid(
            "status",
            format!("`{}` is not one of solved, infeasible, time_limit, error", file.status),
        ));
    }
    let n = problem.dimension;
    let mut segments: Vec<Segment> = Vec::with_capacity(file.segments.len());
    for (k, s) in file.segments.iter().enumerate() {
        let p = format!("segments[{k}]");
        let si = problem.subgraph_index(&s.subgraph).ok_or_else(|| ProblemError::UnknownSubgraph {
            path: format!("{p}.subgraph"),
            name: s.subgraph.clone(),
            known: problem.subgraphs.iter().map(|g| g.name.as_str()).collect::<Vec<_>>().join(", "),
        })?;
        let sg = &problem.subgraphs[si];
        if s.region >= sg.regions.len() {
            return Err(ProblemError::invalid(
                format!("{p}.region"),
                format!(
                    "{} is out of range (subgraph `{}` has {} regions)",
                    s.region,
                    sg.name,
                    sg.regions.len()
                ),
            ));
        }
        if s.duration.0 <= 0.0 {
            return Err(ProblemError::invalid(
                format!("{p}.duration"),
                format!("{} must be > 0", s.duration.0),
            ));
        }
        if let Some(prev) = segments.last() {
            let end = prev.t_end();
            if (s.t_start.0 - end).abs() > 1e-9 * (1.0 + end.abs()) {
                return Err(ProblemError::invalid(
                    format!("{p}.t_start"),
                    format!("{} does not continue segments[{}], which ends at {end}", s.t_start.0, k - 1),
                ));
            }
        }
        if s.control_points.len() != sg.order + 1 {
            return Err(ProblemError::Dimension {
                path: format!("{p}.control_points"),
                expected: sg.order + 1,
                found: s.control_points.len(),
                what: "order + 1 of the subgraph",
            });
        }
        let mut cp = DMatrix::zeros(n, s.control_points.len());
        for (j, pt) in s.control_points.iter().enumerate() {
            let v = super::sets::vector(&format!("{p}.control_points[{j}]"), pt, n)?;
            cp.set_column(j, &v);
        }
        segments.push(Segment {
            subgraph: si,
            region: s.region,
            t_start: s.t_start.0,
            duration: s.duration.0,
            curve: BezierCurve::new(cp),
        });
    }
    Ok(Trajectory { segments })
}

/// Reads a trajectory file (JSON) and its trajectory, checked against `problem`.
pub fn read_trajectory_file(path: &Path, problem: &Problem) -> Result<Trajectory, ProblemError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ProblemError::Read { file: path.display().to_string(), message: e.to_string() })?;
    let mut de = serde_json::Deserializer::from_str(&text);
    let value =
        Value::deserialize(&mut de).map_err(|e| parse_error(FileFormat::Json, ".".to_string(), &e))?;
    de.end().map_err(|e| parse_error(FileFormat::Json, ".".to_string(), &e))?;
    read_trajectory_json(&value, problem)
}
