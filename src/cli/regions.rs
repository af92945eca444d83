//! `gcs-planner regions build|check|show|carve`: the region graph from the command line.

use gcs_planner::geometry::HPolytope;
use gcs_planner::regions::cache::{read_cache, CACHE_FORMAT};
use gcs_planner::regions::config::LoadedRobot;
use gcs_planner::regions::verify::{check_region, free_space_coverage};
use gcs_planner::regions::{
    load_or_build, BuildConfig, BuildProgress, CacheOutcome, CollisionChecker, RegionError,
};
use gcs_planner::robot::RobotScene;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Region subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum RegionsCommand {
    /// Load the region graph of a build configuration from its cache, or build it (and the
    /// cache); print a summary.
    Build(BuildArgs),
    /// Verify regions by fresh samples: collision fraction per region, coverage of free space.
    Check(CheckArgs),
    /// Draw a 2-D slice of regions into an SVG file.
    Show(ShowArgs),
    /// Carve a scene's obstacles out of regions: the regions they reach are regrown inside
    /// themselves.
    Carve(super::regions_carve::CarveArgs),
}

/// Arguments of `regions build`.
#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// The build configuration (YAML; see config/iiwa_regions_build.yaml).
    #[arg(long)]
    pub config: PathBuf,
    /// Also write the regions in the region-file format (like config/iiwa_regions.json).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Build even when the cache is valid.
    #[arg(long)]
    pub rebuild: bool,
}

/// Arguments of `regions check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// A region file (config/iiwa_regions.json format) or a cache file.
    pub file: PathBuf,
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Samples per region.
    #[arg(long, default_value_t = 10_000)]
    pub samples: usize,
    /// Collision-free samples of the coverage estimate.
    #[arg(long, default_value_t = 10_000)]
    pub coverage_samples: usize,
    /// Seed of the verification samples.
    #[arg(long, default_value_t = 2024)]
    pub seed: u64,
}

/// Arguments of `regions show`.
#[derive(Debug, clap::Args)]
pub struct ShowArgs {
    /// A region file or a cache file.
    pub file: PathBuf,
    /// The SVG to write.
    #[arg(long)]
    pub svg: PathBuf,
    /// The two coordinates of the slice.
    #[arg(
        long,
        value_name = "I,J",
        allow_hyphen_values = true,
        value_delimiter = ',',
        default_value = "0,1"
    )]
    pub dims: Vec<usize>,
    /// The other coordinates of the slice (default: the first region's seed or centre).
    #[arg(long, value_name = "Q1,Q2,…", allow_hyphen_values = true, value_delimiter = ',')]
    pub at: Vec<f64>,
    /// The robot (optional): draws the colliding configurations of the slice in gray.
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// The robot and scene that check regions: a build configuration, or a URDF and a scene.
#[derive(Debug, clap::Args)]
pub struct RobotArgs {
    /// A build configuration (its urdf, scene, mesh_roots and packages are used).
    #[arg(long, conflicts_with = "urdf")]
    pub config: Option<PathBuf>,
    /// The robot's URDF (instead of --config).
    #[arg(long)]
    pub urdf: Option<PathBuf>,
    /// The scene (with --urdf).
    #[arg(long, requires = "urdf")]
    pub scene: Option<PathBuf>,
}

impl RobotArgs {
    /// The robot, when one was given.
    fn load(&self) -> Result<Option<LoadedRobot>, RegionError> {
        if let Some(c) = &self.config {
            return Ok(Some(load_config(c)?.1));
        }
        let Some(urdf) = &self.urdf else { return Ok(None) };
        let v = serde_json::json!({"urdf": urdf, "scene": self.scene});
        let c: BuildConfig =
            serde_json::from_value(v).map_err(|e| RegionError::invalid("--urdf", e.to_string()))?;
        Ok(Some(c.load_robot()?))
    }
}

/// Named regions of a file, with their joint order.
pub struct RegionsFile {
    /// Joint order.
    pub joint_order: Vec<String>,
    /// Names.
    pub names: Vec<String>,
    /// Polytopes.
    pub polytopes: Vec<HPolytope>,
    /// Seeds (cache files only).
    pub seeds: Vec<Option<Vec<f64>>>,
}

/// Reads a cache file (by its format string) or a region file.
pub fn read_regions(path: &Path) -> Result<RegionsFile, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if text.contains(CACHE_FORMAT) {
        let (g, _) = read_cache(path, None).map_err(|e| format!("{}: {e}", path.display()))?;
        return Ok(RegionsFile {
            joint_order: g.joint_order,
            names: g.regions.iter().map(|r| r.name.clone()).collect(),
            seeds: g.regions.iter().map(|r| Some(r.seed.iter().copied().collect())).collect(),
            polytopes: g.regions.into_iter().map(|r| r.polytope).collect(),
        });
    }
    let set = gcs_planner::ros::regions::read_region_file(path).map_err(|e| e.to_string())?;
    Ok(RegionsFile {
        joint_order: set.joint_order,
        seeds: vec![None; set.names.len()],
        names: set.names,
        polytopes: set.regions.iter().map(|r| r.to_hpolytope()).collect(),
    })
}

/// A progress reporter on stderr: a redrawn bar on a terminal, one line per region otherwise.
pub fn progress_bar() -> impl Fn(&BuildProgress) + Sync {
    let tty = std::io::stderr().is_terminal();
    move |p: &BuildProgress| {
        let width = 30;
        let filled = ((p.coverage / p.target.max(1e-9)).min(1.0) * width as f64) as usize;
        let bar: String = "#".repeat(filled) + &"-".repeat(width - filled);
        let line = format!(
            "[{bar}] {:>3}/{} regions, coverage {:5.1} % (target {:.0} %), last {}",
            p.regions,
            p.max_regions,
            100.0 * p.coverage,
            100.0 * p.target,
            p.last
        );
        if tty {
            eprint!("\r{line}\x1b[K");
        } else {
            eprintln!("{line}");
        }
    }
}

fn load_config(path: &Path) -> Result<(BuildConfig, LoadedRobot), RegionError> {
    let c = BuildConfig::read(path)?;
    let robot = c.load_robot()?;
    Ok((c, robot))
}

/// Runs `regions build`. Exit 0, 1 on a build failure, 2 on bad input.
pub fn build(args: &BuildArgs) -> u8 {
    let run = || -> Result<(), RegionError> {
        let (config, robot) = load_config(&args.config)?;
        if args.rebuild {
            std::fs::remove_file(config.cache_path()).ok();
        }
        let bar = progress_bar();
        let (graph, outcome) = load_or_build(&config, &robot, &bar)?;
        if std::io::stderr().is_terminal() {
            eprintln!();
        }
        let faces: usize = graph.regions.iter().map(|r| r.polytope.num_faces()).sum();
        let m = graph.regions.len();
        match &outcome {
            CacheOutcome::Loaded { path } => println!("loaded {} ({m} regions)", path.display()),
            CacheOutcome::Built { reason, seconds, coverage } => println!(
                "built {m} regions in {seconds:.1} s ({reason}), coverage {:.1} % of the collision-free samples, cache {}",
                100.0 * coverage,
                config.cache_path().display()
            ),
        }
        let uncertified: Vec<&str> =
            graph.regions.iter().filter(|r| !r.certified).map(|r| r.name.as_str()).collect();
        println!(
            "{m} regions, {:.1} hyperplanes per region, {} edges (overlap ≥ {} rad){}",
            faces as f64 / m.max(1) as f64,
            graph.edges.len(),
            graph.min_overlap,
            if uncertified.is_empty() {
                String::new()
            } else {
                format!(", not certified: {}", uncertified.join(" "))
            }
        );
        if let Some(out) = &args.out {
            let v = graph.to_region_file(&format!(
                "IRIS-ZO regions built by gcs-planner from {}",
                args.config.display()
            ));
            let text = serde_json::to_vec(&v).map_err(|e| RegionError::io(out, e))?;
            gcs_planner::regions::cache::write_atomic(out, &text)?;
            println!("wrote {}", out.display());
        }
        Ok(())
    };
    report(run())
}

fn report(r: Result<(), RegionError>) -> u8 {
    match r {
        Ok(()) => 0,
        Err(e @ (RegionError::Solver { .. } | RegionError::NoFreeSpace { .. })) => {
            eprintln!("{e}");
            1
        }
        Err(e) => {
            eprintln!("{e}");
            2
        }
    }
}

fn checker_for(file: &RegionsFile, scene: &RobotScene) -> Result<(), RegionError> {
    let names = scene.coordinate_names();
    if names != file.joint_order {
        return Err(RegionError::invalid(
            "joint_order",
            format!("the file's [{}] is not the robot's [{}]", file.joint_order.join(", "), names.join(", ")),
        ));
    }
    Ok(())
}

/// Runs `regions check`: prints a table. Exit 0, 2 on bad input.
pub fn check(args: &CheckArgs) -> u8 {
    let run = || -> Result<(), RegionError> {
        let file = read_regions(&args.file).map_err(|e| RegionError::invalid("FILE", e))?;
        let robot =
            args.robot.load()?.ok_or_else(|| RegionError::invalid("--config", "give --config or --urdf"))?;
        checker_for(&file, &robot.scene)?;
        println!("| region | hyperplanes | Chebyshev radius (rad) | samples | in collision | fraction | 95 % upper bound |");
        println!("|---|---|---|---|---|---|---|");
        let mut worst: f64 = 0.0;
        for (k, (name, p)) in file.names.iter().zip(&file.polytopes).enumerate() {
            let c = check_region(&robot.scene, p, args.samples, args.seed.wrapping_add(k as u64))?;
            worst = worst.max(c.fraction());
            println!(
                "| {name} | {} | {:.4} | {} | {} | {:.4} | {:.4} |",
                c.faces,
                c.chebyshev_radius,
                c.samples,
                c.colliding,
                c.fraction(),
                c.upper95
            );
        }
        let refs: Vec<&HPolytope> = file.polytopes.iter().collect();
        let (cov, free) = free_space_coverage(&robot.scene, &refs, args.coverage_samples, args.seed)?;
        println!(
            "coverage: {:.2} % of {} uniform collision-free samples lie in a region (free fraction of the joint box {:.1} %); worst collision fraction {:.4}",
            100.0 * cov,
            args.coverage_samples,
            100.0 * free,
            worst
        );
        Ok(())
    };
    report(run())
}

/// Runs `regions show`. Exit 0, 2 on bad input.
pub fn show(args: &ShowArgs) -> u8 {
    let run = || -> Result<(), RegionError> {
        let file = read_regions(&args.file).map_err(|e| RegionError::invalid("FILE", e))?;
        let robot = args.robot.load()?;
        if let Some(r) = &robot {
            checker_for(&file, &r.scene)?;
        }
        super::regions_svg::write(&file, robot.as_ref().map(|r| &r.scene as &dyn CollisionChecker), args)
    };
    report(run())
}
