//! Unit tests: trajectory files round trip, sample tables.

use super::*;
use crate::bezier::BezierCurve;
use crate::trajopt::{
    Candidate, CandidateStatus, CheckReport, Metric, PathSource, PlanResult, PlanStatus, Segment, Timing,
    Trajectory,
};
use nalgebra::DMatrix;
use serde_json::json;

/// A problem with a point source, a 2-region order-2 subgraph and a point target.
fn problem() -> crate::trajopt::Problem {
    let text = json!({
        "format": "gcs-planner/problem@1", "dimension": 2,
        "subgraphs": [
            { "name": "s", "order": 0, "regions": [ { "point": [0, 0] } ] },
            { "name": "m", "order": 2, "h_min": 0.01, "h_max": 10,
              "regions": [ { "lb": [0, 0], "ub": [1, 1] }, { "lb": [1, 0], "ub": [2, 1] } ] },
            { "name": "t", "order": 0, "regions": [ { "point": [2, 1] } ] }
        ],
        "connections": [ { "from": "s", "to": "m" }, { "from": "m", "to": "t" } ],
        "source": "s", "target": "t"
    });
    parse_problem_str(&text.to_string(), FileFormat::Json).unwrap()
}

/// Two back-to-back segments of order 2.
fn trajectory() -> Trajectory {
    let seg = |region, t_start, duration, pts: &[f64]| Segment {
        subgraph: 1,
        region,
        t_start,
        duration,
        curve: BezierCurve::new(DMatrix::from_column_slice(2, 3, pts)),
    };
    Trajectory {
        segments: vec![
            seg(0, 0.0, 1.25, &[0.0, 0.0, 0.5, 0.1, 1.0, 0.5]),
            seg(1, 1.25, 0.1 + 0.2, &[1.0, 0.5, 1.5, 0.9, 2.0, 1.0]),
        ],
    }
}

/// A solved result around [`trajectory`].
fn result() -> PlanResult {
    PlanResult {
        status: PlanStatus::Solved,
        error: None,
        trajectory: Some(trajectory()),
        cost: Some(3.5),
        relaxation_cost: Some(3.0),
        path: vec![(1, 0), (1, 1)],
        candidates: vec![
            Candidate::new(
                vec![(1, 0), (1, 1)],
                Some(3.5),
                CandidateStatus::Solved(PathSource::Rounded),
                0.01,
            ),
            Candidate::new(vec![(1, 1)], None, CandidateStatus::Infeasible, 0.02),
        ],
        timing: Timing {
            total: 0.1,
            transcription: 0.01,
            relaxation: 0.05,
            rounding: 0.03,
            nonlinear: 0.0,
            check: 0.01,
        },
        stats: Default::default(),
        check: Some(CheckReport {
            passed: true,
            violations: vec![],
            metrics: vec![(Metric::RegionViolation, 0.5)],
        }),
    }
}

#[test]
fn trajectory_json_has_the_spec_fields() {
    let p = problem();
    let v = write_trajectory_json(&result(), &p);
    assert_eq!(v["format"], "gcs-planner/trajectory@1");
    assert_eq!(v["status"], "solved");
    assert_eq!(v["duration"].as_f64().unwrap(), 1.25 + 0.1 + 0.2);
    assert_eq!(v["cost"], 3.5);
    assert_eq!(v["relaxation_cost"], 3.0);
    assert_eq!(v["path"], json!([["m", 0], ["m", 1]]));
    assert_eq!(v["segments"][0]["subgraph"], "m");
    assert_eq!(v["segments"][0]["control_points"], json!([[0.0, 0.0], [0.5, 0.1], [1.0, 0.5]]));
    assert_eq!(v["segments"][1]["t_start"], 1.25);
    assert_eq!(
        v["candidates"][1],
        json!({ "path": [["m", 1]], "cost": null, "status": "infeasible", "time_s": 0.02 })
    );
    for k in ["total", "relaxation", "rounding", "transcription", "check"] {
        assert!(v["timing_s"][k].is_f64(), "{k}");
    }
    assert!(v.get("error").is_none());
    assert_eq!(v["check"]["passed"], true);
    assert_eq!(v["stats"]["vertices"], 0);
}

#[test]
fn failure_json_names_the_error() {
    let v = write_trajectory_json(
        &PlanResult::failure(PlanStatus::Infeasible, "infeasible: no path"),
        &problem(),
    );
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["error"], "infeasible: no path");
    assert_eq!(v["segments"], json!([]));
    assert!(v["cost"].is_null() && v["duration"].is_null() && v["check"].is_null());
}

#[test]
fn trajectory_round_trips() {
    let p = problem();
    let v = write_trajectory_json(&result(), &p);
    assert_eq!(read_trajectory_json(&v, &p).unwrap(), trajectory());
    let file = std::env::temp_dir().join(format!("gcs_planner_traj_{}.json", std::process::id()));
    write_trajectory_file(&file, &result(), &p).unwrap();
    let back = read_trajectory_file(&file, &p).unwrap();
    let _ = std::fs::remove_file(&file);
    for (a, b) in back.segments.iter().zip(trajectory().segments.iter()) {
        assert_eq!((a.subgraph, a.region), (b.subgraph, b.region));
        assert!((a.t_start - b.t_start).abs() < 1e-12 && (a.duration - b.duration).abs() < 1e-12);
        assert!((&a.curve.control_points - &b.curve.control_points).abs().max() < 1e-12);
    }
}

#[test]
fn bad_trajectory_files_name_the_field() {
    let p = problem();
    let good = write_trajectory_json(&result(), &p);
    let msg = |v: &serde_json::Value| read_trajectory_json(v, &p).unwrap_err().to_string();
    let mut v = good.clone();
    v["segments"][1]["subgraph"] = json!("x");
    assert_eq!(msg(&v), "segments[1].subgraph: unknown subgraph `x` (known: s, m, t)");
    let mut v = good.clone();
    v["segments"][0]["region"] = json!(5);
    assert!(msg(&v).starts_with("segments[0].region: 5 is out of range"));
    let mut v = good.clone();
    v["segments"][0]["control_points"][1] = json!([1.0]);
    assert_eq!(msg(&v), "segments[0].control_points[1]: has 1 entries, expected 2 (dimension)");
    let mut v = good.clone();
    v["segments"][0]["control_points"] = json!([[0, 0]]);
    assert_eq!(msg(&v), "segments[0].control_points: has 1 entries, expected 3 (order + 1 of the subgraph)");
    let mut v = good.clone();
    v["segments"][1]["t_start"] = json!(2.0);
    assert!(msg(&v).starts_with("segments[1].t_start: 2 does not continue segments[0]"));
    let mut v = good.clone();
    v["segments"][0]["duration"] = json!(0);
    assert_eq!(msg(&v), "segments[0].duration: 0 must be > 0");
    let mut v = good.clone();
    v["format"] = json!("gcs-planner/problem@1");
    assert!(msg(&v).starts_with("format: `gcs-planner/problem@1` is not supported"));
    let mut v = good.clone();
    v["segments"][0]["colour"] = json!(1);
    assert!(msg(&v).starts_with("segments[0].colour: unknown field"));
    let mut v = good;
    v["status"] = json!("great");
    assert!(msg(&v).starts_with("status: `great`"));
}

#[test]
fn samples_csv() {
    let t = trajectory();
    let mut out = Vec::new();
    write_samples_csv(&t, 0.5, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,q0,q1,v0,v1,a0,a1");
    // 0, 0.5, 1.0, 1.5 and the end time 1.55.
    assert_eq!(lines.len(), 1 + 5);
    assert!(lines[1].starts_with("0,0,0,"));
    let last: Vec<f64> = lines[5].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last.len(), 7);
    assert!((last[0] - 1.55).abs() < 1e-12 && (last[1] - 2.0).abs() < 1e-12 && (last[2] - 1.0).abs() < 1e-12);
    // v = r'(1)/h = 2 (r2 − r1)/h.
    assert!((last[3] - 2.0 * 0.5 / 0.3).abs() < 1e-9);
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = write_samples_csv(&t, dt, &mut Vec::new()).unwrap_err();
        assert!(e.to_string().starts_with("dt: "), "{e}");
    }
    let mut out = Vec::new();
    write_samples_csv(&Trajectory::default(), 0.1, &mut out).unwrap();
    assert_eq!(String::from_utf8(out).unwrap(), "t\n");
}
