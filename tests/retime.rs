//! GCS + TOPP baseline end to end: plan `2d_gcs` with convex GCS, retime its geometric path with
//! TOPP-RA under |v| ≤ 2, |a| ≤ 1 per axis, compare with the thesis figure (GCS + TOPP 16.75 s,
//! toppra 0.6.10), and the `retime` subcommand's handling of bad files.
//!
//! The convex GCS path of 2d_gcs is a polyline: every segment is a straight Bézier (up to the
//! solver's tolerance), and six of the eight junctions are corners. A trajectory with bounded
//! acceleration must stop at a corner, so the exact optimum is a sum of rest-to-rest bang-bang
//! runs along the straight stretches between corners ([`polyline_optimum`], computed here from
//! the control points alone). Our continuous-junction TOPP-RA reproduces it to 1e-4 relative; the
//! figure of 16.75 s is 2.1 % lower (see the report in the test).

use gcs_planner::io::read_problem_file;
use gcs_planner::retime::{
    bounds_from_problem, check_retimed, retime, GeometricPath, JunctionMode, PathBounds, RetimeSettings,
};
use gcs_planner::trajopt::{plan, Bounds, PlanStatus, PlannerSettings, Trajectory};
use nalgebra::DVector;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Duration of GCS + TOPP on 2d_gcs in the thesis (toppra 0.6.10, |v| ≤ 2, |a| ≤ 1).
const THESIS_GCS_TOPP_S: f64 = 16.75;

/// `tests/data/benchmarks/2d_gcs.json`; panics if it is missing.
fn benchmark() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/benchmarks/2d_gcs.json");
    assert!(p.is_file(), "test data {} is missing", p.display());
    p
}

/// Rest-to-rest time along a straight displacement `d` with |v_j| ≤ v, |a_j| ≤ a per axis:
/// with m = max_j |d_j| it is a triangle (2·sqrt(m/a)) when sqrt(a·m) ≤ v, else a trapezoid.
fn rest_to_rest(d: &DVector<f64>, v: f64, a: f64) -> f64 {
    let m = d.amax();
    if (a * m).sqrt() <= v {
        2.0 * (m / a).sqrt()
    } else {
        m / v + v / a
    }
}

/// The time-optimal duration of a polyline trajectory: splits it at corners (tangent direction
/// changes) and sums rest-to-rest times of the straight stretches (in the continuum the
/// optimum does not depend on how a straight segment is parameterized). Panics if a segment is
/// not a straight Bézier.
fn polyline_optimum(traj: &Trajectory, v: f64, a: f64) -> (f64, usize) {
    let mut runs: Vec<DVector<f64>> = Vec::new();
    let mut last_dir: Option<DVector<f64>> = None;
    for (k, s) in traj.segments.iter().enumerate() {
        let cp = &s.curve.control_points;
        let d = cp.column(cp.ncols() - 1) - cp.column(0);
        let dir = d.normalize();
        for j in 1..cp.ncols() - 1 {
            // Distance of control point j from the chord: ≈ 1e-9 on most segments, but segment 5
            // bows by 5e-5 m (the length cost barely sees it), which changes its optimum by far
            // less than the 1e-4 tolerance below.
            let w = cp.column(j) - cp.column(0);
            let off = (&w - &dir * w.dot(&dir)).norm();
            assert!(off < 1e-4, "segment {k} is not a straight line ({off})");
        }
        match (&last_dir, runs.last_mut()) {
            (Some(prev), Some(run)) if (prev - &dir).norm() < 1e-6 => *run += &d,
            _ => runs.push(d.clone()),
        }
        last_dir = Some(dir);
    }
    (runs.iter().map(|d| rest_to_rest(d, v, a)).sum(), runs.len())
}

#[test]
fn retime_2d_gcs_path_under_velocity_and_acceleration_bounds() {
    let problem = read_problem_file(&benchmark()).expect("2d_gcs reads");
    let result = plan(&problem, &PlannerSettings::default());
    assert_eq!(result.status, PlanStatus::Solved, "{:?}", result.error);
    let traj = result.trajectory.expect("a trajectory");
    let path = GeometricPath::from_trajectory(&traj).expect("a path");
    assert_eq!(path.segments(), 9);
    // The benchmark's velocity bounds, plus |a| ≤ 1 per axis.
    let bounds: Vec<PathBounds> = bounds_from_problem(&problem, &traj)
        .into_iter()
        .map(|mut b| {
            let v = b.velocity.as_ref().expect("2d_gcs has velocity bounds");
            assert!(v.ub.iter().all(|&x| x == 2.0) && v.lb.iter().all(|&x| x == -2.0));
            b.acceleration = Some(Bounds::symmetric(DVector::from_element(2, 1.0)));
            b
        })
        .collect();
    let r = retime(&path, &bounds, &RetimeSettings::default()).expect("retimed");
    // Tolerance 1e-4: on straight segments collocation is exact (analytic ratios 1 + 1e-12), but
    // at the collinear junctions the planner's tangents agree only to ≈ 1e-8 in direction, a
    // velocity jump of ≈ 2e-8 m/s that the second differences (h ≈ 2 ms) see as 1 + 4e-6.
    let check = check_retimed(&r, &bounds, 0, 1e-4).expect("checked");
    assert!(check.passed, "{check:?}");
    assert!(check.max_acceleration_ratio < 1.0 + 1e-9 && check.max_velocity_ratio <= 1.0, "{check:?}");

    let (optimum, runs) = polyline_optimum(&traj, 2.0, 1.0);
    let gap = (r.duration - THESIS_GCS_TOPP_S) / THESIS_GCS_TOPP_S;
    println!(
        "2d_gcs GCS + TOPP-RA: {:.4} s over {} grid points ({} stops); polyline optimum {:.4} s over {runs} \
         straight runs; thesis {THESIS_GCS_TOPP_S} s ({:+.2} %); check {check:?}",
        r.duration,
        r.s.len(),
        r.stops.len(),
        optimum,
        100.0 * gap
    );
    // Our grid reproduces the exact optimum of this path (the only discretization loss is one
    // bang-bang switch that falls between grid points).
    assert!((r.duration - optimum).abs() < 1e-4 * optimum, "{} vs {optimum}", r.duration);
    assert_eq!(r.stops.len(), runs - 1);
    // Within a few percent of the thesis figure (measured: 17.095 s, +2.06 %).
    assert!(gap.abs() < 0.03, "{} s is {:+.2} % from {THESIS_GCS_TOPP_S} s", r.duration, 100.0 * gap);

    // Pointwise (toppra's) discretization of the same path passes the corners at speed: much
    // faster, and the second differences of its positions show the velocity jumps.
    let p =
        retime(&path, &bounds, &RetimeSettings { junctions: JunctionMode::Pointwise, ..Default::default() })
            .expect("retimed pointwise");
    let pc = check_retimed(&p, &bounds, 0, 1e-3).expect("checked");
    println!("pointwise: {:.4} s, {pc:?}", p.duration);
    assert!(p.duration < r.duration && !pc.passed && pc.max_fd_acceleration_ratio > 10.0);
}

/// Runs the binary; returns (exit code, stdout, stderr).
fn run(args: &[&std::ffi::OsStr]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("the gcs-planner binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gcs_planner_retime_{test}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn assert_one_line_error(code: Option<i32>, stderr: &str, want: i32) {
    assert_eq!(code, Some(want), "stderr: {stderr}");
    let line = stderr.strip_suffix('\n').unwrap_or(stderr);
    assert!(!line.is_empty() && !line.contains('\n'), "stderr is not one line: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn retime_cli_rejects_bad_files_with_exit_2() {
    let dir = scratch("bad");
    let problem = benchmark();
    let out = dir.join("out.json");
    let cases: Vec<(&str, String)> = vec![
        ("garbage", "this is not json {".into()),
        ("empty", String::new()),
        ("wrong_format", r#"{"format": "something/else@1", "status": "solved", "segments": []}"#.into()),
        (
            "no_segments",
            r#"{"format": "gcs-planner/trajectory@1", "status": "infeasible", "segments": []}"#.into(),
        ),
        (
            "nan_control_point",
            r#"{"format": "gcs-planner/trajectory@1", "status": "solved", "segments": [
                {"subgraph": "main", "region": 0, "t_start": 0, "duration": 1,
                 "control_points": [[0,0],[0,"nan"],[0,0],[0,0],[0,0],[0,0],[0,1]]}]}"#
                .into(),
        ),
        (
            "wrong_dimension",
            r#"{"format": "gcs-planner/trajectory@1", "status": "solved", "segments": [
                {"subgraph": "main", "region": 0, "t_start": 0, "duration": 1,
                 "control_points": [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,1]]}]}"#
                .into(),
        ),
    ];
    for (name, text) in &cases {
        let f = dir.join(format!("{name}.json"));
        std::fs::write(&f, text).expect("write");
        let (code, _, stderr) =
            run(&["retime".as_ref(), problem.as_os_str(), f.as_os_str(), "--out".as_ref(), out.as_os_str()]);
        assert_one_line_error(code, &stderr, 2);
        assert!(!out.exists(), "{name}: wrote output");
    }
    // A missing trajectory file, a missing problem file, a bad flag value.
    let missing = dir.join("missing.json");
    let (code, _, stderr) = run(&[
        "retime".as_ref(),
        problem.as_os_str(),
        missing.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_one_line_error(code, &stderr, 2);
    let (code, _, stderr) = run(&[
        "retime".as_ref(),
        missing.as_os_str(),
        missing.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_one_line_error(code, &stderr, 2);
    let good = dir.join("good.json");
    let (code, _, stderr) = run(&["plan".as_ref(), problem.as_os_str(), "--out".as_ref(), good.as_os_str()]);
    assert_eq!(code, Some(0), "{stderr}");
    for extra in [["--grid", "0"], ["--max-acceleration", "-1"], ["--junctions", "sideways"], ["--grid", "x"]]
    {
        let (code, _, stderr) = run(&[
            "retime".as_ref(),
            problem.as_os_str(),
            good.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            extra[0].as_ref(),
            extra[1].as_ref(),
        ]);
        assert_one_line_error(code, &stderr, 2);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn retime_cli_writes_the_retimed_file() {
    let dir = scratch("good");
    let problem = benchmark();
    let traj = dir.join("traj.json");
    let out = dir.join("retimed.json");
    let (code, _, stderr) = run(&["plan".as_ref(), problem.as_os_str(), "--out".as_ref(), traj.as_os_str()]);
    assert_eq!(code, Some(0), "{stderr}");
    let (code, stdout, stderr) = run(&[
        "retime".as_ref(),
        problem.as_os_str(),
        traj.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--max-acceleration".as_ref(),
        "1".as_ref(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.contains("duration") && stdout.contains("check passed"), "{stdout}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("json");
    assert_eq!(v["format"], "gcs-planner/retimed@1");
    let d = v["duration"].as_f64().expect("duration");
    assert!((d - 17.095).abs() < 0.01, "{d}");
    let samples = v["samples"].as_array().expect("samples");
    assert!(samples.len() >= 200);
    assert_eq!(samples[0]["q"].as_array().map(Vec::len), Some(2));
    assert!((samples[samples.len() - 1]["t"].as_f64().unwrap_or(0.0) - d).abs() < 1e-9);
    let grid = &v["grid"];
    let n = grid["s"].as_array().map(Vec::len).unwrap_or(0);
    assert!(
        n > 900
            && grid["sdot"].as_array().map(Vec::len) == Some(n)
            && grid["t"].as_array().map(Vec::len) == Some(n)
    );
    assert_eq!(v["check"]["passed"], true);
    assert!(v["check"]["max_velocity_ratio"].as_f64().is_some());
    assert!(v["check"]["max_acceleration_ratio"].as_f64().is_some());
    let _ = std::fs::remove_dir_all(&dir);
}
