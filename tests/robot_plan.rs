//! Planning with a robot model: minimum-distance constraints to obstacles the regions don't
//! know, a task-space goal through its IK surrogate, the iiwa tour with clearance to the
//! shelves, and bad `robot` sections.

use gcs_planner::io::read_problem_file;
use gcs_planner::robot::{fk, MeshResolver, RobotModel, RobotScene, SceneFile};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The robot of problem file `p`, read here from its URDF and scene (not through the planner).
fn robot_of(p: &Path) -> RobotScene {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let dir = p.parent().unwrap();
    let urdf = dir.join(v["robot"]["urdf"].as_str().unwrap());
    let model = RobotModel::from_urdf_file(&urdf).unwrap();
    let scene = match v["robot"]["scene"].as_str() {
        Some(s) => SceneFile::read(&dir.join(s)).unwrap(),
        None => SceneFile::empty(),
    };
    let meshes =
        MeshResolver { roots: vec![urdf.parent().unwrap().to_path_buf()], ..MeshResolver::default() };
    RobotScene::new(model, &scene, &meshes).unwrap()
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The text of a file of `tests/data`; panics if it is missing.
fn data(rel: &str) -> String {
    let p = repo("tests/data").join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("test data {}: {e}", p.display()))
}

fn planar(min_distance: Option<f64>) -> Value {
    let mut robot = json!({
        "urdf": repo("tests/data/robot/planar2.urdf"),
        "scene": repo("tests/data/robot/planar2_scene.json"),
        "task_space": [{"subgraph": "goal", "frame": "tool", "position": {"point": [0, 0.9, 0], "tolerance": 0.001}}]
    });
    if let Some(d) = min_distance {
        robot["min_distance"] = json!(d);
    }
    json!({
        "format": "gcs-planner/problem@1", "dimension": 2,
        "subgraphs": [
            {"name": "start", "order": 0, "regions": [{"point": [0, 0.4]}]},
            {"name": "free", "order": 5, "h_min": 0.001, "h_max": 20,
             "regions": [{"lb": [-3, -2.5], "ub": [0.6, 2.5]}, {"lb": [0.4, -2.5], "ub": [1.2, 2.5]}, {"lb": [1.0, -2.5], "ub": [3, 2.5]}],
             "costs": {"time": 1, "path_length": 1},
             "velocity_bounds": {"lb": [-2, -2], "ub": [2, 2]},
             "derivative_bounds": [{"order": 2, "lb": [-5, -5], "ub": [5, 5]}],
             "continuity_order": 2},
            {"name": "goal", "order": 0, "regions": [{"point": [1.4, 0.4]}]}],
        "connections": [{"from": "start", "to": "free", "zero_derivatives": 2}, {"from": "free", "to": "goal", "zero_derivatives": 2}],
        "source": "start", "target": "goal",
        "sample_step": 0.05,
        "solver": {"nonlinear": true},
        "robot": robot
    })
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p
}

fn plan(problem: &Path) -> Value {
    let out = problem.with_extension("out.json");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .arg("plan")
        .arg(problem)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let text =
        std::fs::read_to_string(&out).unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&st.stderr)));
    serde_json::from_str(&text).unwrap()
}

/// The trajectory's last control point (its final configuration).
fn final_configuration(t: &Value) -> Vec<f64> {
    let last = t["segments"].as_array().unwrap().last().unwrap();
    serde_json::from_value(last["control_points"].as_array().unwrap().last().unwrap().clone()).unwrap()
}

fn metric(t: &Value, name: &str) -> f64 {
    t["check"]["metrics"][name].as_f64().unwrap_or_else(|| panic!("no metric {name}: {}", t["check"]))
}

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gcs-robot-plan-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn minimum_distance_keeps_the_arm_off_an_obstacle_the_regions_do_not_know() {
    let dir = tempdir("planar");
    // Regions alone: the arm sweeps through the ball.
    let free = plan(&write(&dir, "free.json", &planar(None)));
    assert_eq!(free["status"], "solved", "{}", free["error"]);
    assert!(metric(&free, "min_robot_distance_m") < 0.0, "the test scene should be in the way");
    // With min_distance 0.03 m: clear at the rounding's samples (checked) and at 1 ms.
    let p = write(&dir, "clear.json", &planar(Some(0.03)));
    let t = plan(&p);
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    assert_eq!(t["check"]["passed"], true, "{}", t["check"]);
    assert!(metric(&t, "min_robot_distance_at_samples_m") >= 0.03 - 1e-6);
    assert!(metric(&t, "min_robot_distance_m") > 0.0);
    // The task-space goal, independently: the tool ends within 1 mm of (0, 0.9, 0).
    let robot = robot_of(&p);
    let q = final_configuration(&t);
    let tool = robot.model.link("tool").unwrap();
    let p_tool = fk(&robot.model, &q).link_poses[tool].translation.vector;
    assert!((p_tool - nalgebra::Vector3::new(0.0, 0.9, 0.0)).amax() <= 1e-3 + 1e-6, "tool at {p_tool}");
}

#[test]
fn iiwa_tour_keeps_min_distance_to_the_shelves() {
    let text = data("benchmarks/iiwa_tour_ngcs.json");
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["robot"] = json!({"urdf": repo("urdf/iiwa14.urdf"), "scene": repo("config/iiwa_scene.json"), "min_distance": 0.05});
    let dir = tempdir("iiwa");
    let t = plan(&write(&dir, "tour.json", &v));
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    assert_eq!(t["check"]["passed"], true, "{}", t["check"]);
    assert!(metric(&t, "min_robot_distance_at_samples_m") >= 0.05 - 1e-6);
    assert!(metric(&t, "min_robot_distance_m") > 0.0, "collision-free at 1 ms samples");
}

#[test]
fn bad_robot_sections_are_refused_with_the_field() {
    let dir = tempdir("bad");
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "frame",
            Box::new(|v| v["robot"]["task_space"][0]["frame"] = json!("nope")),
            "robot.task_space[0].frame",
        ),
        (
            "subgraph",
            Box::new(|v| v["robot"]["task_space"][0]["subgraph"] = json!("nope")),
            "robot.task_space[0].subgraph",
        ),
        (
            "dimension",
            Box::new(|v| v["robot"]["urdf"] = json!(repo("urdf/iiwa14.urdf"))),
            "the problem's dimension is 2",
        ),
        ("min_distance", Box::new(|v| v["robot"]["min_distance"] = json!(-1.0)), "robot.min_distance"),
        ("key", Box::new(|v| v["robot"]["mindist"] = json!(1.0)), "mindist"),
        (
            "unreachable",
            Box::new(|v| v["robot"]["task_space"][0]["position"]["point"] = json!([0, 5.0, 0])),
            "no IK solution",
        ),
        ("urdf", Box::new(|v| v["robot"]["urdf"] = json!("/nonexistent.urdf")), "robot.urdf"),
    ];
    for (name, change, want) in cases {
        let mut v = planar(Some(0.03));
        change(&mut v);
        let p = write(&dir, &format!("{name}.json"), &v);
        let e = read_problem_file(&p).expect_err(name).to_string();
        assert!(e.contains(want), "{name}: {e}");
    }
}

/// Thesis 4.3.1: from the right bin to a position above the shelf, planned to an IK solution
/// (position and orientation) or jointly with the task-space position constraint.
fn iiwa_to_task_goal(goal: &str) -> Value {
    let tour: Value = serde_json::from_str(&data("benchmarks/iiwa_tour_ngcs.json")).unwrap();
    let m: Value = serde_json::from_str(&data("iiwa/milestones.json")).unwrap();
    let seeds = &m["milestones_iris_seeds"];
    let mut free = tour["subgraphs"][5].clone(); // leg5_RB_AS: the 9 regions, limits, C²
    free["name"] = json!("free");
    let mut task = json!({"subgraph": "goal", "frame": "gripper_body", "goal": goal,
                          "position": {"point": seeds["AS"]["ee_target_xyz"], "tolerance": 0.005}});
    if goal == "ik" {
        task["orientation"] = json!({"rpy": seeds["AS"]["ee_target_rpy"], "tolerance": 0.01});
    }
    json!({
        "format": "gcs-planner/problem@1", "dimension": 7,
        "subgraphs": [{"name": "start", "order": 0, "regions": [{"point": seeds["RB"]["q"]}]}, free,
                      {"name": "goal", "order": 0, "regions": [{"point": seeds["AS"]["q"]}]}],
        "connections": [{"from": "start", "to": "free", "zero_derivatives": 2}, {"from": "free", "to": "goal", "zero_derivatives": 2}],
        "source": "start", "target": "goal", "solver": tour["solver"],
        "robot": {"urdf": repo("urdf/iiwa14.urdf"), "scene": repo("config/iiwa_scene.json"), "task_space": [task]}
    })
}

#[test]
fn iiwa_task_space_goal_jointly_or_through_ik() {
    let (ik, joint) = (iiwa_to_task_goal("ik"), iiwa_to_task_goal("task"));
    let dir = tempdir("task");
    let mut costs = Vec::new();
    for (name, v) in [("ik", ik), ("task", joint)] {
        let p = write(&dir, &format!("{name}.json"), &v);
        let t = plan(&p);
        assert_eq!(t["status"], "solved", "{name}: {}", t["error"]);
        assert_eq!(t["check"]["passed"], true, "{name}: {}", t["check"]);
        // Independently: the gripper frame ends within 5 mm of the target.
        let robot = robot_of(&p);
        let q = final_configuration(&t);
        let (link, offset) = robot.frames["gripper_body"];
        let x = fk(&robot.model, &q).link_poses[link] * offset;
        assert!(
            (x.translation.vector - nalgebra::Vector3::new(0.75, 0.0, 0.9)).amax() <= 0.005 + 1e-6,
            "{name}: {}",
            x.translation.vector
        );
        costs.push(t["cost"].as_f64().unwrap());
    }
    // Freeing the goal configuration (only the position is required) should not need more
    // time and path length than going to one IK solution of position and orientation (the
    // thesis: 1.3 s against 1.5 s). Not guaranteed for a local method; it holds here.
    assert!(costs[1] <= costs[0] + 1e-6, "joint {} vs IK goal {}", costs[1], costs[0]);
}

fn wrap_problem(shoulder: &str, dir: &Path, r1_lb: f64) -> PathBuf {
    let urdf = std::fs::read_to_string(repo("tests/data/robot/planar2.urdf")).unwrap().replace(
        r#"<joint name="shoulder" type="revolute">"#,
        &format!(r#"<joint name="shoulder" type="{shoulder}">"#),
    );
    let urdf_path = dir.join(format!("{shoulder}.urdf"));
    std::fs::write(&urdf_path, urdf).unwrap();
    let v = json!({
        "format": "gcs-planner/problem@1", "dimension": 2,
        "subgraphs": [
            {"name": "start", "order": 0, "regions": [{"point": [3.0, 0.0]}]},
            {"name": "free", "order": 5, "h_min": 0.001, "h_max": 20,
             "regions": [{"lb": [r1_lb, -1], "ub": [std::f64::consts::PI, 1]}, {"lb": [-std::f64::consts::PI, -1], "ub": [-2.0, 1]}],
             "costs": {"time": 1}, "velocity_bounds": {"lb": [-2, -2], "ub": [2, 2]}, "continuity_order": 2},
            {"name": "goal", "order": 0, "regions": [{"point": [-3.0, 0.0]}]}],
        "connections": [{"from": "start", "to": "free", "zero_derivatives": 1}, {"from": "free", "to": "goal", "zero_derivatives": 1}],
        "source": "start", "target": "goal",
        "robot": {"urdf": urdf_path}
    });
    write(dir, &format!("wrap_{shoulder}_{r1_lb}.json"), &v)
}

#[test]
fn continuous_joints_wrap_around() {
    let dir = tempdir("wrap");
    // Limited joint: the two regions at +3 and −3 rad do not meet; no path.
    let t = plan(&wrap_problem("revolute", &dir, 2.0));
    assert_eq!(t["status"], "infeasible", "{}", t["status"]);
    // Continuous joint: through +π, the short way (0.28 rad, not 6 rad).
    let t = plan(&wrap_problem("continuous", &dir, 2.0));
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    assert_eq!(t["check"]["passed"], true, "{}", t["check"]);
    let shoulder: Vec<f64> = t["segments"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| {
            s["control_points"].as_array().unwrap().iter().map(|p| p[0].as_f64().unwrap()).collect::<Vec<_>>()
        })
        .collect();
    let (lo, hi) =
        shoulder.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(hi - lo < 0.3, "shoulder travels {lo}..{hi}");
    let end = *shoulder.last().unwrap();
    assert!((end - (-3.0 + std::f64::consts::TAU)).abs() < 1e-6, "ends at {end}");
    assert!(t["duration"].as_f64().unwrap() < 1.0);
    // A region as wide as π on the continuous joint is refused.
    let e = read_problem_file(&wrap_problem("continuous", &dir, 0.0)).unwrap_err().to_string();
    assert!(e.contains("narrower than π") && e.contains("shoulder"), "{e}");
}

#[test]
fn task_space_speed_and_acceleration_bounds_hold_where_asked() {
    let dir = tempdir("speed");
    let s = [0.0, 0.25, 0.5, 0.75, 1.0];
    let base = |task: Option<Value>| {
        let mut v = planar(None);
        v["robot"].as_object_mut().unwrap().remove("scene");
        v["robot"]["task_space"] = json!(task.into_iter().collect::<Vec<_>>());
        v
    };
    // The tool's speed (m/s) and acceleration (m/s²) at the given s of every segment, computed
    // here from the trajectory with the model's Jacobian and J̇q̇.
    let tool_motion = |t: &Value, p: &Path| -> Vec<(f64, f64)> {
        let model = &robot_of(p).model;
        let tool = model.link("tool").unwrap();
        let mut out = Vec::new();
        for seg in t["segments"].as_array().unwrap() {
            let cps: Vec<Vec<f64>> = serde_json::from_value(seg["control_points"].clone()).unwrap();
            let h = seg["duration"].as_f64().unwrap();
            let curve =
                gcs_planner::bezier::BezierCurve::new(nalgebra::DMatrix::from_fn(2, cps.len(), |j, c| {
                    cps[c][j]
                }));
            for &si in &s {
                let q = curve.eval(si);
                let qd = curve.derivative(1).eval(si) / h;
                let qdd = curve.derivative(2).eval(si) / (h * h);
                let k = fk(model, q.as_slice());
                let x = k.link_poses[tool].translation.vector;
                let j = k.point_jacobian(tool, &x);
                let a = &j * &qdd + k.jacobian_dot_qdot(tool, &x, &qd).fixed_rows::<3>(3).into_owned();
                out.push(((&j * &qd).norm(), a.norm()));
            }
        }
        out
    };
    let free = write(&dir, "free.json", &base(None));
    let t = plan(&free);
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    let fastest = tool_motion(&t, &free).iter().map(|m| m.0).fold(0.0, f64::max);
    assert!(fastest > 0.6, "the unconstrained tool should move faster than the bound ({fastest})");
    let task =
        json!({"subgraph": "free", "s": s, "frame": "tool", "max_speed": 0.6, "max_acceleration": 3.0});
    let bounded = write(&dir, "bounded.json", &base(Some(task)));
    let t = plan(&bounded);
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    assert_eq!(t["check"]["passed"], true, "{}", t["check"]);
    for (v, a) in tool_motion(&t, &bounded) {
        assert!(v <= 0.6 + 1e-5 && a <= 3.0 + 1e-5, "tool speed {v} m/s, acceleration {a} m/s²");
    }
}

/// Thesis 4.3.2: a fallen bin on the tour's path that the regions don't know.
#[test]
fn iiwa_tour_clears_a_fallen_bin_by_minimum_distance_alone() {
    let text = data("benchmarks/iiwa_tour_ngcs.json");
    let dir = tempdir("fallen");
    let mut scene: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("config/iiwa_scene.json")).unwrap()).unwrap();
    scene["obstacles"].as_array_mut().unwrap().push(json!({
        "name": "fallen_bin", "shape": {"box": {"size": [0.2, 0.2, 0.1]}}, "pose": {"xyz": [0.338, 0.353, 0.343]}}));
    let scene_path = write(&dir, "scene.json", &scene);
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["robot"] = json!({"urdf": repo("urdf/iiwa14.urdf"), "scene": scene_path});
    let free = plan(&write(&dir, "free.json", &v));
    assert!(metric(&free, "min_robot_distance_m") < 0.0, "the bin should be in the way of the regions' plan");
    v["robot"]["min_distance"] = json!(0.01);
    let t = plan(&write(&dir, "clear.json", &v));
    assert_eq!(t["status"], "solved", "{}", t["error"]);
    assert_eq!(t["check"]["passed"], true, "{}", t["check"]);
    assert!(metric(&t, "min_robot_distance_at_samples_m") >= 0.01 - 1e-6);
    assert!(metric(&t, "min_robot_distance_m") >= 0.005 - 1e-6, "clear at 1 ms samples too");
}
