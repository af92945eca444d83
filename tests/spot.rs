//! Spot's pick, scan and drop task (thesis 4.4.1, `examples/spot/pick_scan_drop.yaml`), planned
//! by the CLI and checked here against the task's own definition: the stages in order, the tool
//! at the grasp pose (1 mm, 1e-3 rad; `tests/data/spot/named_configs.json`), the gripper's states, the tool
//! in the scan station and above the bin, the limits (a tenth in the scan stage) and C²
//! continuity at 1 ms samples, and rest at both ends.

use gcs_planner::bezier::BezierCurve;
use gcs_planner::robot::{fk, RobotModel};
use nalgebra::{DMatrix, DVector, Vector3};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Velocity (rad/s, m/s) and acceleration (rad/s², m/s²) limits of the task, per coordinate
/// `[x, y, yaw, sh0, sh1, el0, el1, wr0, wr1, f1x]` (the example's stated choices).
const VEL: [f64; 10] = [1.0, 1.0, 1.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0];
const ACC: [f64; 10] = [1.0, 1.0, 1.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0];
const F1X: usize = 9;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// One segment: its subgraph, duration (s) and path curve.
struct Seg {
    subgraph: String,
    h: f64,
    curve: BezierCurve,
}

impl Seg {
    fn q(&self, s: f64) -> DVector<f64> {
        self.curve.eval(s)
    }
    /// The k-th time derivative at s (k = 0: the position).
    fn d(&self, k: usize, s: f64) -> DVector<f64> {
        if k == 0 {
            return self.q(s);
        }
        self.curve.derivative(k).eval(s) / self.h.powi(k as i32)
    }
}

fn segments(t: &Value) -> Vec<Seg> {
    t["segments"]
        .as_array()
        .expect("segments")
        .iter()
        .map(|s| {
            let cps: Vec<Vec<f64>> = serde_json::from_value(s["control_points"].clone()).expect("points");
            Seg {
                subgraph: s["subgraph"].as_str().expect("subgraph").to_string(),
                h: s["duration"].as_f64().expect("duration"),
                curve: BezierCurve::new(DMatrix::from_fn(cps[0].len(), cps.len(), |j, c| cps[c][j])),
            }
        })
        .collect()
}

/// The tool point (world, m) and the gripper's x axis at `q`, from the named configurations'
/// definition: 0.2 m along and 0.02 m below `arm_link_wr1`'s origin.
fn tool(model: &RobotModel, q: &DVector<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let wr1 = fk(model, q.as_slice()).link_poses[model.link("arm_link_wr1").expect("wr1")];
    ((wr1 * nalgebra::Point3::new(0.2, 0.0, -0.02)).coords, wr1.rotation * Vector3::x())
}

fn vec3(v: &Value) -> Vector3<f64> {
    let a: Vec<f64> = serde_json::from_value(v.clone()).expect("3-vector");
    Vector3::new(a[0], a[1], a[2])
}

fn inside(p: &Vector3<f64>, lb: [f64; 3], ub: [f64; 3]) -> bool {
    (0..3).all(|i| p[i] >= lb[i] - 1e-6 && p[i] <= ub[i] + 1e-6)
}

#[test]
fn pick_scan_drop_meets_the_task() {
    let dir = std::env::temp_dir().join(format!("gcs-spot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    let out = dir.join("t.json");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .arg("plan")
        .arg(repo("examples/spot/pick_scan_drop.yaml"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    let text = std::fs::read_to_string(&out)
        .unwrap_or_else(|_| panic!("no trajectory: {}", String::from_utf8_lossy(&run.stderr)));
    let t: Value = serde_json::from_str(&text).expect("trajectory JSON");
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    assert_eq!(t["check"]["passed"], true, "{}", t["check"]);
    // Clear of the scene at 1 ms samples (the checker's own sweep; the regions are only
    // probably free, so the problem asks for distance rows).
    let clearance = t["check"]["metrics"]["min_robot_distance_m"].as_f64().expect("clearance");
    assert!(clearance > 0.0, "the robot penetrates the scene by {:.4} m", -clearance);
    let segs = segments(&t);
    let model = RobotModel::from_urdf_file(&repo("urdf/spot/spot_arm_planar_primitive.urdf")).expect("urdf");
    let named: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("tests/data/spot/named_configs.json")).expect("named configs"),
    )
    .expect("named JSON");
    let config = |name: &str| -> DVector<f64> {
        DVector::from_vec(serde_json::from_value(named["configs"][name]["q"].clone()).expect("q"))
    };

    // The stages in order.
    let mut stages: Vec<&str> = segs.iter().filter(|s| s.h > 0.0).map(|s| s.subgraph.as_str()).collect();
    stages.dedup();
    assert_eq!(stages, ["C1", "grasping", "lifting", "C2", "scanning", "C3", "dropoff"]);
    let moving: Vec<&Seg> = segs.iter().filter(|s| s.h > 0.0).collect();
    let of = |name: &str| moving.iter().copied().filter(|s| s.subgraph == name).collect::<Vec<_>>();

    // Rest at both ends, at the start configuration and at pre-drop with the gripper open.
    let (first, last) = (moving[0], moving[moving.len() - 1]);
    let mut goal = config("pre_drop_right_bin");
    goal[F1X] = -0.8;
    assert!((first.q(0.0) - config("start")).amax() < 1e-6, "start {}", first.q(0.0));
    assert!((last.q(1.0) - &goal).amax() < 1e-6, "goal {}", last.q(1.0));
    for (seg, s) in [(first, 0.0), (last, 1.0)] {
        assert!(seg.d(1, s).amax() < 1e-6 && seg.d(2, s).amax() < 1e-5, "not at rest at s = {s}");
    }

    // The grasp: the tool at Drake's grasp pose (1 mm, 1e-3 rad) when grasping starts and ends,
    // open on arrival and closed on leaving, at rest on arrival.
    // The grasp pose: forward kinematics of the named grasp, which is Drake's (its stored TCP and
    // gripper axis, rounded to 1e-5 and 1e-4).
    let checks = &named["configs"]["grasp_top_rack_left"]["checks"];
    let (grasp_p, grasp_x) = tool(&model, &config("grasp_top_rack_left"));
    assert!((grasp_p - vec3(&checks["tcp_world"])).norm() < 2e-5, "the grasp TCP differs from Drake's");
    assert!(
        grasp_x.angle(&vec3(&checks["gripper_x_axis_world"])) < 2e-4,
        "the gripper axis differs from Drake's"
    );
    let grasping = of("grasping");
    for (seg, s) in [(grasping[0], 0.0), (grasping[grasping.len() - 1], 1.0)] {
        let (p, x) = tool(&model, &seg.q(s));
        let angle = x.angle(&grasp_x);
        assert!(
            (p - grasp_p).norm() <= 1e-3,
            "tool {:.2e} m from the grasp at s = {s}",
            (p - grasp_p).norm()
        );
        assert!(angle <= 1e-3 + 1e-6, "gripper axis {angle:.2e} rad from the grasp's at s = {s}");
    }
    assert!(grasping[0].q(0.0)[F1X] <= -0.7 + 1e-6, "gripper open on arrival");
    assert!(grasping[0].d(1, 0.0).amax() < 1e-6, "at rest on arrival at the grasp");
    assert!(grasping[grasping.len() - 1].q(1.0)[F1X].abs() <= 1e-6, "gripper closed on leaving");

    // Lifting ends 5 cm above the grasp; the gripper stays closed from lifting to C3.
    let lifting = of("lifting");
    let (lift, _) = tool(&model, &lifting[lifting.len() - 1].q(1.0));
    assert!((lift - grasp_p - Vector3::new(0.0, 0.0, 0.05)).norm() <= 1e-3 + 4e-4, "lift ends at {lift}");
    for name in ["lifting", "C2", "scanning", "C3"] {
        for seg in of(name) {
            let cp = &seg.curve.control_points;
            let f = cp.row(F1X).amax();
            assert!(f <= 1e-6, "{name}: the gripper moves ({f})");
        }
    }

    // The scan station and the bin: the tool inside the boxes at s = 0, 0.5, 1 of each segment.
    for (name, lb, ub) in [
        ("scanning", [2.62, -0.06, 0.89], [2.78, 0.06, 1.01]),
        ("dropoff", [2.1, -0.95, 0.45], [2.3, -0.75, 0.75]),
    ] {
        for seg in of(name) {
            for s in [0.0, 0.5, 1.0] {
                let (p, _) = tool(&model, &seg.q(s));
                assert!(inside(&p, lb, ub), "{name}: tool at {p} at s = {s}");
            }
        }
    }

    // Limits at 1 ms samples (a tenth in the scan stage), and C² continuity at every junction.
    for seg in &moving {
        let scale = if seg.subgraph == "scanning" { 0.1 } else { 1.0 };
        let n = (seg.h / 1e-3).ceil().max(1.0) as usize;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let (v, a) = (seg.d(1, s), seg.d(2, s));
            for i in 0..10 {
                assert!(
                    v[i].abs() <= VEL[i] * scale * (1.0 + 1e-6) + 1e-9,
                    "{}: q̇{i} = {} at s = {s}",
                    seg.subgraph,
                    v[i]
                );
                assert!(
                    a[i].abs() <= ACC[i] * scale * (1.0 + 1e-4) + 1e-6,
                    "{}: q̈{i} = {} at s = {s}",
                    seg.subgraph,
                    a[i]
                );
            }
        }
    }
    for w in moving.windows(2) {
        for k in 0..3 {
            let (a, b) = (w[0].d(k, 1.0), w[1].d(k, 0.0));
            let gap = (&a - &b).amax() / (1.0 + a.amax());
            assert!(gap <= 1e-5, "{} → {}: derivative {k} jumps by {gap:.2e}", w[0].subgraph, w[1].subgraph);
        }
    }
    let duration = t["duration"].as_f64().expect("duration");
    eprintln!("pick, scan and drop: {} segments, {duration:.2} s", moving.len());
}

/// `gcs-planner plan` on the example with `edit` applied to its text: exit code and stderr.
fn plan_edited(edit: impl Fn(&str) -> String, name: &str) -> (i32, String) {
    let text = std::fs::read_to_string(repo("examples/spot/pick_scan_drop.yaml")).expect("example");
    let edited = edit(&text);
    assert_ne!(edited, text, "{name}: the edit changed nothing");
    // Beside the example, so that its relative paths resolve.
    let path = repo(&format!("examples/spot/.{name}.test.yaml"));
    std::fs::write(&path, edited).expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .args(["plan", path.to_str().unwrap(), "--out", "/dev/null"])
        .output()
        .expect("runs");
    let _ = std::fs::remove_file(&path);
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_stage_input_names_the_field() {
    let (code, err) = plan_edited(|t| t.replacen("    frame: tool", "    frame: no_such_frame", 1), "frame");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("robot.task_space[0].frame: `no_such_frame` is neither a scene frame nor a link"),
        "{err}"
    );
    let gripper_row = "    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n    b: [-0.7]";
    let (code, err) =
        plan_edited(|t| t.replacen(gripper_row, "    - [0.0, 0.0, 0.0, 1.0]\n    b: [-0.7]", 1), "subspace");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("connections[1].subspace.A[0]: has 4 entries, expected 10 (dimension)"), "{err}");
}
