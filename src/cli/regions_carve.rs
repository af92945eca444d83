//! `gcs-planner regions carve`: a scene's obstacles carved out of a region file.

use super::regions::read_regions;
use gcs_planner::regions::carve::{carve, CarveOutcome, CarveSettings, ClearanceChecker};
use gcs_planner::regions::{CollisionChecker, RegionError};
use gcs_planner::robot::{MeshResolver, RobotModel, RobotScene, SceneFile};
use std::path::PathBuf;

/// Arguments of `regions carve`.
#[derive(Debug, clap::Args)]
pub struct CarveArgs {
    /// A region file (config/iiwa_regions.json format) or a cache file.
    pub file: PathBuf,
    /// The robot's URDF.
    #[arg(long)]
    pub urdf: PathBuf,
    /// The scene whose obstacles are carved out (gcs-planner/scene@1).
    #[arg(long)]
    pub scene: PathBuf,
    /// Carve only these obstacles of the scene (default: all).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Clearance (m) the carved regions keep from the obstacles.
    #[arg(long, default_value_t = 0.0)]
    pub margin: f64,
    /// Samples per region that tell whether the obstacles reach it.
    #[arg(long, default_value_t = CarveSettings::default().samples)]
    pub samples: usize,
    /// Pieces per cut region at most.
    #[arg(long, default_value_t = CarveSettings::default().max_pieces)]
    pub max_pieces: usize,
    /// Configurations to keep in a region where they are free (rad or m, comma-separated,
    /// repeatable): the starts and goals plans use.
    #[arg(long, value_name = "Q1,Q2,…", allow_hyphen_values = true, value_parser = parse_q)]
    pub keep: Vec<nalgebra::DVector<f64>>,
    /// Admissible collision fraction of a piece (IRIS-ZO's ε).
    #[arg(long, default_value_t = CarveSettings::default().iris.epsilon)]
    pub epsilon: f64,
    /// The region file to write.
    #[arg(long)]
    pub out: PathBuf,
}

fn parse_q(s: &str) -> Result<nalgebra::DVector<f64>, String> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    let v = v.map_err(|e| format!("`{s}`: {e}"))?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("`{s}`: not finite"));
    }
    Ok(nalgebra::DVector::from_vec(v))
}

/// The robot among the scene's obstacles that `args.only` keeps.
fn robot_scene(args: &CarveArgs) -> Result<RobotScene, RegionError> {
    let text = std::fs::read_to_string(&args.urdf).map_err(|e| RegionError::io(&args.urdf, e))?;
    let model = RobotModel::from_urdf_str(&text)?;
    let mut scene = SceneFile::read(&args.scene)?;
    if let Some(name) = args.only.iter().find(|n| !scene.obstacles.iter().any(|o| &o.name == *n)) {
        return Err(RegionError::invalid(
            "--only",
            format!("`{name}` is no obstacle of {}", args.scene.display()),
        ));
    }
    if !args.only.is_empty() {
        scene.obstacles.retain(|o| args.only.contains(&o.name));
    }
    let mut meshes = MeshResolver::default();
    meshes.roots.extend(args.urdf.parent().map(PathBuf::from));
    meshes.roots.extend(args.scene.parent().map(PathBuf::from));
    Ok(RobotScene::new(model, &scene, &meshes)?)
}

/// Runs `regions carve`: prints what became of each region. Exit 0, 1 on a solver failure,
/// 2 on bad input.
pub fn run(args: &CarveArgs) -> u8 {
    let go = || -> Result<(), RegionError> {
        if !(args.margin.is_finite() && args.margin >= 0.0) {
            return Err(RegionError::invalid("--margin", format!("{} m is not a distance", args.margin)));
        }
        let file = read_regions(&args.file).map_err(|e| RegionError::invalid("FILE", e))?;
        let scene = robot_scene(args)?;
        let checker = ClearanceChecker { scene: &scene, margin_m: args.margin };
        let names = checker.coordinate_names();
        if names != file.joint_order {
            return Err(RegionError::invalid(
                "joint_order",
                format!(
                    "the file's [{}] is not the robot's [{}]",
                    file.joint_order.join(", "),
                    names.join(", ")
                ),
            ));
        }
        let regions: Vec<_> = file.names.iter().cloned().zip(file.polytopes.iter().cloned()).collect();
        let d = CarveSettings::default();
        let iris = gcs_planner::regions::IrisZoSettings { epsilon: args.epsilon, ..d.iris.clone() };
        let settings = CarveSettings { samples: args.samples, max_pieces: args.max_pieces, iris, ..d };
        let t0 = std::time::Instant::now();
        let carved = carve(&checker, &regions, &args.keep, &settings)?;
        let secs = t0.elapsed().as_secs_f64();
        println!("| region | outcome | sampled fraction in reach | pieces | free samples the pieces hold |");
        println!("|---|---|---:|---:|---:|");
        for (name, o) in file.names.iter().zip(&carved.outcomes) {
            match o {
                CarveOutcome::Kept => println!("| {name} | kept | 0 | - | - |"),
                CarveOutcome::Cut { pieces, colliding, covered } => {
                    println!("| {name} | cut | {colliding:.3} | {pieces} | {covered:.3} |")
                }
            }
        }
        println!(
            "{} of {} regions cut, {} regions now, in {secs:.2} s; every piece certified: {}",
            carved.cut(),
            regions.len(),
            carved.regions.len(),
            carved.certified
        );
        let out = serde_json::json!({
            "description": format!("{} with {} carved out (margin {} m)", args.file.display(), args.scene.display(), args.margin),
            "dimension": names.len(),
            "joint_order": names,
            "regions": carved.regions.iter().map(|(name, p)| {
                let a: Vec<Vec<f64>> = (0..p.num_faces()).map(|i| p.a.row(i).iter().copied().collect()).collect();
                serde_json::json!({"name": name, "num_halfspaces": p.num_faces(), "A": a, "b": p.b.as_slice()})
            }).collect::<Vec<_>>(),
        });
        let text =
            serde_json::to_string_pretty(&out).map_err(|e| RegionError::invalid("--out", e.to_string()))?;
        std::fs::write(&args.out, text).map_err(|e| RegionError::io(&args.out, e))
    };
    match go() {
        Ok(()) => 0,
        Err(e @ RegionError::Solver { .. }) => {
            eprintln!("{e}");
            1
        }
        Err(e) => {
            eprintln!("{e}");
            2
        }
    }
}
