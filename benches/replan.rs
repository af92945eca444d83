//! Replanning benchmark, in process: the node's own code path (state, watch, replan or stop)
//! on the bundled iiwa configuration while the tour AS -> CS -> LB -> AS runs.
//!
//! Cases (seeded): the fallen bin (thesis 4.3.2), `--blocking` random boxes, spheres and
//! cylinders of 5-30 cm that each intersect the robot somewhere along the tour (near one of its
//! links at a random time) but leave the goals reachable, sent a random 0.5-3 s before the
//! robot would come within `min_distance` of them, and `--free` random ones that block nothing
//! (at least 5 cm from the robot all along the tour). With `latency_s` 1 s, a case sent less
//! than about 1 s ahead can only be stopped. Each case's result is checked
//! independently: a robot scene built here with the obstacle, its clearance sampled every
//! millisecond, and the URDF's velocity and acceleration limits.
//!
//! `cargo bench --bench replan -- [--seed N] [--blocking N] [--free N] [--cases-out FILE] [--explain]`
//! prints one line per case and the summary table (`--explain`: for each case not replanned, whether
//! a replan exists at all, planned with no time limit); `--cases-out` writes the cases for the DDS
//! run (`benches/replan_dds.py`).

use gcs_planner::robot::kinematics::fk;
use gcs_planner::robot::{MeshResolver, RobotModel, RobotScene, SceneFile};
use gcs_planner::ros::config::{read_config, NodeConfig, RegionSource};
use gcs_planner::ros::jobs::{build_problem, plan_problem, PlanContext};
use gcs_planner::ros::msgs::{error_codes, Header, JointGoal, JointState, PlanTrajectoryRequest};
use gcs_planner::ros::regions::read_region_file;
use gcs_planner::ros::replan::{replan_request, ActivePlan};
use gcs_planner::ros::scene_msgs::{operation, primitive, CollisionObject, Point, Pose, SolidPrimitive};
use gcs_planner::ros::state::State;
use gcs_planner::ros::watch::{watch, Watch};
use gcs_planner::ros::world::node_scene;
use gcs_planner::trajopt::Trajectory;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use std::path::PathBuf;
use std::time::{Duration, Instant};

const AS: [f64; 7] = [6.42e-05, 0.471953, -0.000149, -0.671673, 0.000185, 0.426170, 1.570692];
const CS: [f64; 7] = [-0.000176, 0.683028, 0.000245, -1.647823, 2.09e-05, -0.759055, 1.570626];
const LB: [f64; 7] = [1.332666, 0.786593, 0.362338, -1.491653, -0.319251, 0.921732, 1.791190];
const BIN_XYZ: [f64; 3] = [0.338, 0.353, 0.343];
const LINKS: [&str; 5] = ["iiwa_link_3", "iiwa_link_4", "iiwa_link_5", "iiwa_link_6", "iiwa_link_7"];

fn here(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// An obstacle shape (m).
#[derive(Debug, Clone, Copy)]
enum Shape {
    Box([f64; 3]),
    Sphere(f64),
    Cylinder { radius: f64, length: f64 },
}

/// One case: an obstacle, when it is sent (s of the tour), and what it should do.
#[derive(Debug, Clone)]
struct Case {
    name: String,
    shape: Shape,
    xyz: [f64; 3],
    send_s: f64,
    /// The first time the tour comes within min_distance of it (s), if it blocks.
    hit_s: Option<f64>,
}

impl Case {
    fn message(&self, op: u8) -> CollisionObject {
        let (kind, dimensions) = match self.shape {
            Shape::Box(s) => (primitive::BOX, s.to_vec()),
            Shape::Sphere(r) => (primitive::SPHERE, vec![r]),
            Shape::Cylinder { radius, length } => (primitive::CYLINDER, vec![length, radius]),
        };
        CollisionObject {
            header: Header { frame_id: "base".into(), ..Header::default() },
            pose: Pose {
                position: Point { x: self.xyz[0], y: self.xyz[1], z: self.xyz[2] },
                ..Pose::default()
            },
            id: self.name.clone(),
            primitives: vec![SolidPrimitive { kind, dimensions, ..Default::default() }],
            primitive_poses: vec![Pose::default()],
            operation: op,
            ..CollisionObject::default()
        }
    }

    fn scene_json(&self) -> serde_json::Value {
        let shape = match self.shape {
            Shape::Box(s) => json!({"box": {"size": s}}),
            Shape::Sphere(r) => json!({"sphere": {"radius": r}}),
            Shape::Cylinder { radius, length } => json!({"cylinder": {"radius": radius, "length": length}}),
        };
        json!({"name": self.name, "shape": shape, "pose": {"xyz": self.xyz}})
    }
}

/// The robot with its gripper and `obstacles` (scene-file JSON), built independently of the node.
fn scene_with(urdf: &str, obstacles: serde_json::Value) -> RobotScene {
    let scene = std::fs::read_to_string(here("config/iiwa_scene.json")).expect("scene");
    let mut v: serde_json::Value = serde_json::from_str(&scene).expect("json");
    v["obstacles"] = obstacles;
    v["allowed_collisions"] = json!([]);
    let scene = SceneFile::parse(&v.to_string(), "bench scene").expect("scene parses");
    RobotScene::new(RobotModel::from_urdf_str(urdf).expect("urdf"), &scene, &MeshResolver::default())
        .expect("scene")
}

/// Clearance (m) of `traj` to the scene's obstacles every `dt` s from `t0`: the minimum, and
/// the first time below `below`.
fn clearance(scene: &RobotScene, traj: &Trajectory, t0: f64, dt: f64, below: f64) -> (f64, Option<f64>) {
    let (mut m, mut first) = (f64::INFINITY, None);
    let mut t = t0.max(traj.start_time());
    loop {
        let q = traj.position(t).expect("inside");
        let posed = scene.pose_unchecked(q.as_slice());
        if let Some(d) = scene.closest_of(&posed, scene.pairs.iter().filter(|p| !p.self_pair)) {
            m = m.min(d.distance);
            if d.distance < below && first.is_none() {
                first = Some(t);
            }
        }
        if t >= traj.end_time() {
            return (m, first);
        }
        t = (t + dt).min(traj.end_time());
    }
}

fn random_shape(rng: &mut ChaCha8Rng) -> Shape {
    match rng.random_range(0..3) {
        0 => Shape::Box([
            rng.random_range(0.05..0.30),
            rng.random_range(0.05..0.30),
            rng.random_range(0.05..0.30),
        ]),
        1 => Shape::Sphere(rng.random_range(0.025..0.15)),
        _ => Shape::Cylinder { radius: rng.random_range(0.025..0.15), length: rng.random_range(0.05..0.30) },
    }
}

/// The bin, `blocking` random obstacles on the tour and `free` ones off it.
fn cases(urdf: &str, tour: &Trajectory, seed: u64, blocking: usize, free: usize, min_d: f64) -> Vec<Case> {
    let model = RobotModel::from_urdf_str(urdf).expect("urdf");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let bin = Case {
        name: "fallen_bin".into(),
        shape: Shape::Box([0.2, 0.2, 0.1]),
        xyz: BIN_XYZ,
        send_s: 0.0,
        hit_s: None,
    };
    let mut out = vec![bin];
    let d = tour.duration();
    let (mut made_blocking, mut made_free, mut tries) = (0, 0, 0);
    while (made_blocking < blocking || made_free < free) && tries < 100_000 {
        tries += 1;
        let want_free = made_blocking >= blocking;
        let t = rng.random_range(0.2..d - 0.2);
        let q = tour.position(t).expect("inside");
        let link = LINKS[rng.random_range(0..LINKS.len())];
        let p = fk(&model, q.as_slice()).link_poses[model.link(link).expect("link")].translation.vector;
        let off = if want_free { 0.25 } else { 0.05 };
        let mut o = || rng.random_range(-off..off);
        let xyz = [p.x + o(), p.y + o(), p.z + o()];
        let shape = random_shape(&mut rng);
        let mut case = Case { name: format!("obstacle{}", out.len()), shape, xyz, send_s: 0.0, hit_s: None };
        let scene = scene_with(urdf, json!([case.scene_json()]));
        let (m, first) = clearance(&scene, tour, 0.0, 0.005, min_d);
        if want_free {
            if m >= 0.05 {
                case.name = format!("free{}", made_free);
                case.send_s = rng.random_range(0.0..d - 0.5);
                out.push(case);
                made_free += 1;
            }
            continue;
        }
        let Some(hit) = first.filter(|_| m < 0.0) else { continue };
        // The goals stay reachable (an obstacle at a goal is a request that cannot be planned).
        let at_goal = [AS, CS, LB].iter().any(|g| {
            let posed = scene.pose_unchecked(g);
            scene
                .closest_of(&posed, scene.pairs.iter().filter(|p| !p.self_pair))
                .is_some_and(|d| d.distance < 2.0 * min_d)
        });
        if at_goal {
            continue;
        }
        let send = (hit - rng.random_range(0.5..3.0)).max(0.0);
        // Not already at the robot when it is sent (nothing could be done).
        let (_, near_start) = clearance(&scene, &tour.window(send, send + 0.2), send, 0.005, min_d);
        if near_start.is_some() {
            continue;
        }
        case.send_s = send;
        case.hit_s = Some(hit);
        out.push(case);
        made_blocking += 1;
    }
    out
}

/// What one case gave.
struct Outcome {
    kind: &'static str,
    latency_s: f64,
    /// Seconds between the result being ready and the new trajectory's start (> 0: in time).
    ahead_s: f64,
    clearance_m: f64,
    duration_ratio: f64,
    limits_ok: bool,
    why: String,
}

fn within_limits(state: &State, traj: &Trajectory) -> bool {
    let l = state.limits.as_ref().expect("limits");
    traj.sample_times(1e-3).into_iter().all(|t| {
        let (v, a) = (traj.velocity(t).unwrap(), traj.acceleration(t).unwrap());
        (0..v.len()).all(|i| {
            v[i].abs() <= l.velocity[i] * (1.0 + 1e-6) && a[i].abs() <= l.acceleration[i] * (1.0 + 1e-6)
        })
    })
}

fn run_case(
    case: &Case,
    state: &mut State,
    cfg: &NodeConfig,
    ctx: &PlanContext,
    tour: (&PlanTrajectoryRequest, &Trajectory),
    urdf: &str,
    explain: bool,
) -> Outcome {
    let (req, old) = tour;
    // The tour started send_s ago.
    let origin = Instant::now() - Duration::from_secs_f64(case.send_s);
    state.activate(req.clone(), old.clone(), origin, 0);
    let sent = Instant::now();
    state.apply_object(&case.message(operation::ADD));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    let plan = state.active.clone().expect("active");
    let w = watch(&plan, state.setup.as_ref(), ctx, &cfg.obstacles, None, Instant::now());
    let latency_s = sent.elapsed().as_secs_f64();
    let scene = scene_with(urdf, json!([case.scene_json()]));
    let min_d = cfg.obstacles.min_distance_m;
    let out = |kind, traj: Option<(&Trajectory, f64)>, why: String| {
        let (clearance_m, duration_ratio, limits_ok, ahead_s) = match traj {
            Some((t, from_s)) => {
                let (c, _) = clearance(&scene, t, t.start_time(), 1e-3, min_d);
                let ahead =
                    (origin + Duration::from_secs_f64(from_s)).saturating_duration_since(sent).as_secs_f64()
                        - latency_s;
                (c, (from_s + t.duration()) / old.duration(), within_limits(state, t), ahead)
            }
            None => (f64::NAN, f64::NAN, true, f64::NAN),
        };
        let duration_ratio = if kind == "replanned" { duration_ratio } else { f64::NAN };
        Outcome { kind, latency_s, ahead_s, clearance_m, duration_ratio, limits_ok, why }
    };
    let o = match &w {
        Watch::Clear(_) => out("clear", None, String::new()),
        Watch::Blocked(_, why) => out("unsafe", None, why.clone()),
        Watch::Replanned { planned, from_s, .. } => {
            let t = planned.trajectory.as_ref().expect("a trajectory");
            out("replanned", Some((t, *from_s)), String::new())
        }
        Watch::Stopped { trajectory, from_s, why, .. } => {
            out("stopped", Some((trajectory, *from_s)), why.clone())
        }
    };
    let mut o = o;
    // A case reached before a replan could start has no replan in time by definition.
    if explain && o.kind != "clear" && o.kind != "replanned" && !o.why.contains("before a replan could start")
    {
        if let Some(from_s) = case.hit_s.map(|_| case.send_s + cfg.obstacles.latency_s) {
            o.why = format!(
                "{}; untimed replan from t = {from_s:.3} s: {}",
                o.why,
                untimed_replan(&plan, state, ctx, from_s)
            );
        }
    }
    state.apply_object(&case.message(operation::REMOVE));
    assert!(state.settle(0.0, Instant::now() + Duration::from_millis(1)));
    o
}

/// Whether a replan from `from_s` exists at all: the whole rest planned with the default
/// (tight) settings and no time limit.
fn untimed_replan(plan: &ActivePlan, state: &State, ctx: &PlanContext, from_s: f64) -> String {
    let Some(req) = replan_request(plan, from_s, None) else { return "the tour is over".into() };
    let t = Instant::now();
    match build_problem(&req, ctx, None, state.setup.as_ref()) {
        Ok(p) => {
            let planned = plan_problem(&req, &p, ctx, Header::default());
            match planned.response.error_code {
                error_codes::SUCCESS => {
                    format!("a replan exists, found in {:.3} s", t.elapsed().as_secs_f64())
                }
                code => format!("none ({code}: {})", planned.response.message),
            }
        }
        Err(r) => format!("none ({})", r.message),
    }
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned()
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed = arg(&args, "--seed").and_then(|s| s.parse().ok()).unwrap_or(7);
    let blocking = arg(&args, "--blocking").and_then(|s| s.parse().ok()).unwrap_or(50);
    let free = arg(&args, "--free").and_then(|s| s.parse().ok()).unwrap_or(10);
    let explain = args.iter().any(|a| a == "--explain");
    let cfg = read_config(&here("config/iiwa.yaml")).expect("bundled config");
    let urdf = std::fs::read_to_string(here("urdf/iiwa14.urdf")).expect("urdf");
    let RegionSource::File(file) = &cfg.regions else { panic!("the bundled config names a region file") };
    let mut state = State::new(
        read_region_file(file).expect("regions"),
        node_scene(cfg.scene_file.as_deref(), false).expect("scene"),
    );
    state.set_robot(&urdf, "bench", &cfg);
    let names = state.limits.as_ref().expect("limits").names.clone();
    let goal = |q: &[f64; 7]| JointGoal { positions: q.to_vec(), stop: true, ..JointGoal::default() };
    let req = PlanTrajectoryRequest {
        request_id: "tour".into(),
        start: JointState { name: names, position: AS.to_vec(), ..JointState::default() },
        goals: vec![goal(&CS), goal(&LB), goal(&AS)],
        ..PlanTrajectoryRequest::default()
    };
    let ctx = state.context(&cfg).expect("context");
    let problem = state.prepare(&req, &cfg).expect("a problem");
    let first = plan_problem(&req, &problem, &ctx, Header::default());
    assert_eq!(first.response.error_code, error_codes::SUCCESS, "{}", first.response.message);
    let tour = first.trajectory.expect("trajectory");
    let min_d = cfg.obstacles.min_distance_m;
    let all = cases(&urdf, &tour, seed, blocking, free, min_d);
    println!("tour AS -> CS -> LB -> AS: {:.3} s; {} cases (seed {seed})", tour.duration(), all.len());
    println!(
        "{:<12} {:>6} {:>6} {:>10} {:>9} {:>9} {:>10} {:>6}  why",
        "case", "send", "hit", "outcome", "latency", "ahead", "clear_m", "dur"
    );
    let mut rows = Vec::new();
    for case in &all {
        let o = run_case(case, &mut state, &cfg, &ctx, (&req, &tour), &urdf, explain);
        let hit = case.hit_s.map_or("-".into(), |h| format!("{h:.2}"));
        println!(
            "{:<12} {:>6.2} {:>6} {:>10} {:>8.3}s {:>8.3}s {:>10.4} {:>6.3}  {}",
            case.name,
            case.send_s,
            hit,
            o.kind,
            o.latency_s,
            o.ahead_s,
            o.clearance_m,
            o.duration_ratio,
            o.why
        );
        rows.push((case.clone(), o));
    }
    summary(&rows, min_d);
    if let Some(path) = arg(&args, "--cases-out") {
        write_cases(&path, seed, &rows);
    }
}

/// The cases and their in-process outcomes, for `benches/replan_dds.py`.
fn write_cases(path: &str, seed: u64, rows: &[(Case, Outcome)]) {
    let finite = |v: f64| v.is_finite().then_some(v);
    let v: Vec<_> = rows
        .iter()
        .map(|(c, o)| {
            json!({"name": c.name, "object": c.scene_json(), "send_s": c.send_s, "hit_s": c.hit_s,
                "in_process": {"kind": o.kind, "latency_s": o.latency_s, "ahead_s": finite(o.ahead_s),
                    "clearance_m": finite(o.clearance_m), "duration_ratio": finite(o.duration_ratio),
                    "limits_ok": o.limits_ok, "why": o.why}})
        })
        .collect();
    std::fs::write(path, serde_json::to_string_pretty(&json!({"seed": seed, "cases": v})).expect("json"))
        .expect("write cases");
}

fn summary(rows: &[(Case, Outcome)], min_d: f64) {
    println!();
    println!("| set | cases | replanned, clear | stopped | unsafe | no replan | closer than min_distance or over a limit, published | latency median | p95 | replans' latency median | published after its start | duration / unobstructed (median) |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    type Pick = Box<dyn Fn(&Case) -> bool>;
    let sets: [(&str, Pick); 3] = [
        ("fallen bin", Box::new(|c: &Case| c.name == "fallen_bin")),
        ("random, blocking", Box::new(|c: &Case| c.name != "fallen_bin" && c.hit_s.is_some())),
        ("random, blocking nothing", Box::new(|c: &Case| c.name.starts_with("free"))),
    ];
    for (name, pick) in sets {
        let set: Vec<&(Case, Outcome)> = rows.iter().filter(|(c, _)| pick(c)).collect();
        let count = |k: &str| set.iter().filter(|(_, o)| o.kind == k).count();
        let close = set
            .iter()
            .filter(|(_, o)| {
                (o.kind == "replanned" || o.kind == "stopped") && (o.clearance_m < min_d || !o.limits_ok)
            })
            .count();
        let clear_replans = set
            .iter()
            .filter(|(_, o)| o.kind == "replanned" && o.clearance_m >= min_d && o.limits_ok)
            .count();
        let published = |o: &Outcome| o.kind == "replanned" || o.kind == "stopped";
        let mut lat: Vec<f64> = set.iter().filter(|(_, o)| published(o)).map(|(_, o)| o.latency_s).collect();
        let mut lat_replans: Vec<f64> =
            set.iter().filter(|(_, o)| o.kind == "replanned").map(|(_, o)| o.latency_s).collect();
        let late = set.iter().filter(|(_, o)| o.ahead_s < 0.0).count();
        let mut dur: Vec<f64> =
            set.iter().filter(|(_, o)| o.kind == "replanned").map(|(_, o)| o.duration_ratio).collect();
        println!(
            "| {name} | {} | {clear_replans} | {} | {} | {} | {close} | {:.3} s | {:.3} s | {:.3} s | {late} | {:.3} |",
            set.len(),
            count("stopped"),
            count("unsafe"),
            count("clear"),
            percentile(&mut lat.clone(), 0.5),
            percentile(&mut lat, 0.95),
            percentile(&mut lat_replans, 0.5),
            percentile(&mut dur, 0.5),
        );
    }
}
