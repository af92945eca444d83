//! `gcs-planner view PROBLEM TRAJECTORY --out PAGE.html [--urdf U [--scene S] [--ghosts]]`: the 3-D page of
//! a plan (see [`gcs_planner::view`]).

use super::file_error;
use super::plan::{EXIT_BAD_INPUT, EXIT_OUTPUT};
use super::robot::{load_with, SceneArgs};
use gcs_planner::io::{read_problem_file, read_trajectory_file};
use gcs_planner::view::{curve_view, ghost_poses, link_trace, page, robot_view, visited_region_centres};
use std::path::PathBuf;

/// Arguments of `view`.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// The problem the trajectory was planned for (its bounds scale the plots).
    pub problem: PathBuf,
    /// The trajectory file written by `plan`.
    pub trajectory: PathBuf,
    /// Where to write the page (one self-contained HTML file).
    #[arg(long)]
    pub out: PathBuf,
    /// The robot's URDF: without it, the page shows the curve in its first three coordinates.
    #[arg(long)]
    pub urdf: Option<PathBuf>,
    /// The robot's scene (`--scene`, `--mesh-root`, `--package`).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The link whose origin is traced (default: the link deepest in the tree).
    #[arg(long)]
    pub tool_link: Option<String>,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 50.0)]
    pub fps: f64,
    /// Obstacles of the scene drawn in red (by name; repeatable).
    #[arg(long, value_name = "NAME")]
    pub highlight: Vec<String>,
    /// Also trace this link's origin (repeatable), such as a mobile base's.
    #[arg(long, value_name = "LINK")]
    pub trace: Vec<String>,
    /// Also draw the robot, translucent, at the Chebyshev centre of every region the plan passes
    /// through.
    #[arg(long)]
    pub ghosts: bool,
}

/// Writes the page; the exit code (2: bad input, nothing written; 3: the page not written).
pub fn run(a: &ViewArgs) -> u8 {
    match build(a) {
        Ok(html) => match std::fs::write(&a.out, html) {
            Ok(()) => {
                eprintln!("wrote {}", a.out.display());
                0
            }
            Err(e) => {
                eprintln!("{}: {e}", a.out.display());
                EXIT_OUTPUT
            }
        },
        Err(e) => {
            eprintln!("{e}");
            EXIT_BAD_INPUT
        }
    }
}

fn build(a: &ViewArgs) -> Result<String, String> {
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
        return Err(format!("--fps: {} is not in (0, 1000]", a.fps));
    }
    let problem = read_problem_file(&a.problem).map_err(|e| file_error(&a.problem, &e))?;
    let traj = read_trajectory_file(&a.trajectory, &problem).map_err(|e| file_error(&a.trajectory, &e))?;
    let title = a.trajectory.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let view = match &a.urdf {
        None => curve_view(&traj, &problem, a.fps),
        Some(urdf) => {
            let scene = load_with(urdf, &a.scene).map_err(|e| format!("{}: {e}", urdf.display()))?;
            if scene.model.dof() != traj.dim() {
                return Err(format!(
                    "{}: {} coordinates, but the robot of {} has {}",
                    a.trajectory.display(),
                    traj.dim(),
                    urdf.display(),
                    scene.model.dof()
                ));
            }
            let link = match &a.tool_link {
                Some(name) => scene.model.link(name).map_err(|e| format!("--tool-link: {e}"))?,
                None => scene.model.deepest_link(),
            };
            if let Some(h) = a.highlight.iter().find(|h| !scene.obstacles.iter().any(|o| &o.name == *h)) {
                return Err(format!("--highlight: the scene has no obstacle `{h}`"));
            }
            let mut view = robot_view(&scene, &traj, &problem, link, a.fps);
            for o in view.obstacles.iter_mut().filter(|o| a.highlight.contains(&o.name)) {
                o.color = [0.85, 0.15, 0.1, 0.9];
            }
            for name in &a.trace {
                let link = scene.model.link(name).map_err(|e| format!("--trace: {e}"))?;
                view.traces.push(link_trace(&scene.model, link, &traj));
            }
            if a.ghosts {
                view.ghosts = ghost_poses(&scene, &visited_region_centres(&traj, &problem));
            }
            view
        }
    };
    page(&title, &view).map_err(|e| format!("the page's scene: {e}"))
}
