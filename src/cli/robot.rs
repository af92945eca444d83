//! `gcs-planner robot check|bench`: the robot model from outside: link poses, collision status
//! and the closest pairs at a configuration; query timings over many configurations.

use gcs_planner::robot::{forward_kinematics, MeshResolver, RobotError, RobotModel, RobotScene, SceneFile};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Robot subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum RobotCommand {
    /// Print, as JSON, link poses, collision status and the closest pairs at a configuration.
    Check(CheckArgs),
    /// Time collision checks and distance queries over configurations; print JSON.
    Bench(BenchArgs),
    /// The smallest robot-to-scene signed distance over configurations (e.g. the samples of
    /// a trajectory), exact; print JSON.
    Clearance(ClearanceArgs),
}

/// Arguments of `robot clearance`.
#[derive(Debug, clap::Args)]
pub struct ClearanceArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// JSON file `{"q": [[…], …]}` of configurations.
    #[arg(long)]
    pub configs: PathBuf,
}

/// The robot and its scene.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    /// The robot's URDF.
    #[arg(long)]
    pub urdf: PathBuf,
    /// Its scene and where its meshes are.
    #[command(flatten)]
    pub scene: SceneArgs,
}

/// The scene of a robot and where its mesh files are.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// A scene file (gcs-planner/scene@1); none: the robot alone (self-collision only).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Directories searched for mesh files (the URDF's own directory is always searched).
    #[arg(long = "mesh-root", value_name = "DIR")]
    pub mesh_roots: Vec<PathBuf>,
    /// `NAME=DIR`: where `package://NAME/` points.
    #[arg(long = "package", value_name = "NAME=DIR")]
    pub packages: Vec<String>,
}

/// Arguments of `robot check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The configuration: one value per coordinate (rad or m), comma-separated; values may
    /// be negative (`--q -0.5,0.3,…` or `--q=-0.5,0.3,…`).
    #[arg(long, value_name = "Q1,Q2,…", allow_hyphen_values = true, value_delimiter = ',')]
    pub q: Vec<f64>,
}

/// Arguments of `robot bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// JSON file `{"q": [[…], …]}` of configurations.
    #[arg(long)]
    pub configs: PathBuf,
    /// Repetitions per configuration (the median per configuration is used).
    #[arg(long, default_value_t = 5)]
    pub reps: usize,
}

/// Loads the robot and scene of `args`.
pub fn load(args: &ModelArgs) -> Result<RobotScene, RobotError> {
    load_with(&args.urdf, &args.scene)
}

/// Loads the robot of `urdf` in the scene of `args`.
pub fn load_with(urdf: &Path, args: &SceneArgs) -> Result<RobotScene, RobotError> {
    let model = RobotModel::from_urdf_file(urdf)?;
    let scene = match &args.scene {
        Some(p) => SceneFile::read(p)?,
        None => SceneFile::empty(),
    };
    let mut meshes = MeshResolver::default();
    if let Some(dir) = urdf.parent() {
        meshes.roots.push(dir.to_path_buf());
    }
    meshes.roots.extend(args.mesh_roots.iter().cloned());
    for p in &args.packages {
        let (name, dir) = p
            .split_once('=')
            .ok_or_else(|| RobotError::Scene(format!("--package '{p}': expected NAME=DIR")))?;
        meshes.packages.insert(name.to_string(), PathBuf::from(dir));
    }
    RobotScene::new(model, &scene, &meshes)
}

fn rounded(v: f64) -> Value {
    json!((v * 1e12).round() / 1e12)
}

fn pair_json(s: &RobotScene, d: Option<gcs_planner::robot::PairDistance>) -> Value {
    match d {
        None => Value::Null,
        Some(d) => {
            let (a, b) = s.pair_names(&d);
            let w = d.witness.as_ref();
            json!({
                "a": a, "b": b, "signed_distance_m": d.distance,
                "point_a": w.map(|w| w.point_a.iter().map(|v| rounded(*v)).collect::<Vec<_>>()),
                "point_b": w.map(|w| w.point_b.iter().map(|v| rounded(*v)).collect::<Vec<_>>()),
            })
        }
    }
}

/// Runs `robot check`; prints JSON on stdout. Exit 0, or 2 on bad input.
pub fn check(args: &CheckArgs) -> u8 {
    let run = || -> Result<Value, RobotError> {
        let s = load(&args.model)?;
        let k = forward_kinematics(&s.model, &args.q)?;
        let links: serde_json::Map<String, Value> = s
            .model
            .links
            .iter()
            .zip(&k.link_poses)
            .map(|(l, x)| {
                let r = x.rotation.to_rotation_matrix();
                let rows: Vec<Vec<Value>> = (0..3).map(|i| (0..3).map(|j| rounded(r[(i, j)])).collect()).collect();
                (l.name.clone(), json!({"xyz": x.translation.vector.iter().map(|v| rounded(*v)).collect::<Vec<_>>(), "R": rows}))
            })
            .collect();
        let frames: serde_json::Map<String, Value> = s
            .frames
            .iter()
            .map(|(name, (link, off))| {
                let x = k.link_poses[*link] * off;
                (
                    name.clone(),
                    json!({"xyz": x.translation.vector.iter().map(|v| rounded(*v)).collect::<Vec<_>>()}),
                )
            })
            .collect();
        let (scene_hit, self_hit) = s.in_collision(&args.q)?;
        let (cs, cc) = s.closest(&args.q)?;
        Ok(json!({
            "robot": s.model.name,
            "coordinates": s.model.coordinate_names(),
            "q": args.q,
            "link_poses": links,
            "frames": frames,
            "in_collision": scene_hit || self_hit,
            "in_collision_scene": scene_hit,
            "in_collision_self": self_hit,
            "closest_scene": pair_json(&s, cs),
            "closest_self": pair_json(&s, cc),
            "checked_pairs": {"scene": s.pairs.iter().filter(|p| !p.self_pair).count(),
                               "self": s.pairs.iter().filter(|p| p.self_pair).count()},
        }))
    };
    match run() {
        Ok(v) => {
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
            0
        }
        Err(e) => {
            eprintln!("robot check: {e}");
            2
        }
    }
}

fn read_configs(path: &Path) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    #[derive(serde::Deserialize)]
    struct Configs {
        q: Vec<Vec<f64>>,
    }
    let c: Configs = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(c.q)
}

fn median_p90(mut v: Vec<f64>) -> Value {
    v.sort_by(f64::total_cmp);
    let at = |f: f64| v.get(((v.len() as f64 - 1.0) * f).round() as usize).copied().unwrap_or(f64::NAN);
    json!({"median": at(0.5), "p90": at(0.9)})
}

/// Runs `robot bench`: per configuration the median over `reps` of (a) the collision check,
/// (b) the exact minimum signed distance, (c) the distance of every checked pair within
/// 0.1 m with its gradient (what one minimum-distance sample of the planner costs); µs.
pub fn bench(args: &BenchArgs) -> u8 {
    let s = match load(&args.model) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("robot bench: {e}");
            return 2;
        }
    };
    let configs = match read_configs(&args.configs) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("robot bench: {e}");
            return 2;
        }
    };
    if let Some(e) = configs.iter().find_map(|q| s.model.check_configuration(q).err()) {
        eprintln!("robot bench: {e}");
        return 2;
    }
    let setup = gcs_planner::trajopt::RobotSetup {
        min_distance: Some(0.0),
        self_collision: true,
        influence_m: 0.1,
        ..gcs_planner::trajopt::RobotSetup::new(std::sync::Arc::new(s.clone()))
    };
    let reps = args.reps.max(1);
    let time = |f: &mut dyn FnMut()| {
        let mut t: Vec<f64> = (0..reps)
            .map(|_| {
                let start = Instant::now();
                f();
                start.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let (mut tc, mut td, mut tg, mut results) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for q in &configs {
        let mut flag = false;
        tc.push(time(&mut || flag = s.in_collision(q).map(|(a, b)| a || b).unwrap_or(false)));
        let mut dist = f64::NAN;
        td.push(time(&mut || {
            let (a, b) = s.closest(q).unwrap_or((None, None));
            dist = a.map_or(f64::INFINITY, |d| d.distance).min(b.map_or(f64::INFINITY, |d| d.distance));
        }));
        let qv = nalgebra::DVector::from_column_slice(q);
        let mut buf = Vec::new();
        tg.push(time(&mut || {
            buf.clear();
            gcs_planner::trajopt::rows::DistanceModel::distances(&setup, &qv, &mut buf);
        }));
        results.push(json!({"in_collision": flag, "min_distance_m": dist}));
    }
    let out = json!({
        "configs": configs.len(),
        "reps": reps,
        "checked_pairs": s.pairs.len(),
        "collision_check_us": median_p90(tc),
        "min_distance_us": median_p90(td),
        "min_distance_gradient_us": median_p90(tg),
        "min_distance_gradient_note": "signed distance and gradient of every checked pair within 0.1 m (one planner sample)",
        "results": results,
    });
    println!("{out}");
    0
}

/// Runs `robot clearance`: over every configuration, the closest robot-scene pair.
pub fn clearance(args: &ClearanceArgs) -> u8 {
    let run = || -> Result<Value, String> {
        let s = load(&args.model).map_err(|e| e.to_string())?;
        let configs = read_configs(&args.configs)?;
        let mut worst: Option<(usize, gcs_planner::robot::PairDistance)> = None;
        for (i, q) in configs.iter().enumerate() {
            let (scene, _) = s.closest(q).map_err(|e| format!("configuration {i}: {e}"))?;
            if let Some(d) = scene {
                if worst.as_ref().is_none_or(|(_, w)| d.distance < w.distance) {
                    worst = Some((i, d));
                }
            }
        }
        Ok(match worst {
            Some((i, d)) => {
                let (a, b) = s.pair_names(&d);
                json!({"configs": configs.len(), "min_scene_distance_m": d.distance, "at": i, "pair": [a, b]})
            }
            None => json!({"configs": configs.len(), "min_scene_distance_m": null}),
        })
    };
    match run() {
        Ok(v) => {
            println!("{v}");
            0
        }
        Err(e) => {
            eprintln!("robot clearance: {e}");
            2
        }
    }
}
