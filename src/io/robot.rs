//! The problem file's `robot` section: the URDF and scene it plans for, minimum-distance
//! settings, task-space constraints by frame name, and the IK surrogate of task-space goals.
//!
//! ```jsonc
//! "robot": {
//!   "urdf": "../urdf/iiwa14.urdf",          // relative to the problem file
//!   "scene": "../config/iiwa_scene.json",   // optional (gcs-planner/scene@1)
//!   "mesh_roots": [], "packages": { "pkg": "dir" },
//!   "min_distance": 0.01,                   // m; optional: minimum-distance rows in NGCS
//!   "self_collision": false,                // also constrain robot-robot pairs
//!   "influence_distance": 0.1,              // m beyond min_distance that pairs are linearized
//!   "check_dt": 0.001,                      // s, sampling of the checker's clearance
//!   "task_space": [ { "subgraph": "goal", "frame": "gripper_body",
//!                     "position": { "point": [0.75, 0, 0.5], "tolerance": 0.001 },
//!                     "orientation": { "rpy": [0, -3.14159, -1.5708], "tolerance": 0.01 },
//!                     "goal": "task" } ]      // point subgraphs: "task" (default) or "ik"
//! }
//! ```
//! A task on a point subgraph is a goal (or start): its regions are replaced by IK solutions
//! found from the Chebyshev centres of the regions of the subgraphs it connects to (and from
//! its own points), the convex surrogate of thesis 3.2.5. With `"goal": "task"` the nonlinear
//! rounding then frees the point and enforces the task constraint instead; with `"ik"` the
//! trajectory ends at the IK solution. On region subgraphs, tasks hold at the given `s` of
//! every segment, in the nonlinear rounding only.

use super::error::ProblemError;
use super::problem_file::{nums, Num};
use crate::robot::{MeshResolver, RobotModel, RobotScene, SceneFile};
use crate::trajopt::goals::{prepare_robot, IkGoal, PrepareError};
use crate::trajopt::robot_setup::{DEFAULT_CHECK_DT_S, DEFAULT_INFLUENCE_M};
use crate::trajopt::{Connection, Frame, RobotSetup, Subgraph, TaskConstraint};
use nalgebra::{Isometry3, Matrix3, Rotation3, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// `robot` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotFile {
    pub urdf: String,
    #[serde(default)]
    pub scene: Option<String>,
    #[serde(default)]
    pub mesh_roots: Vec<String>,
    #[serde(default)]
    pub packages: BTreeMap<String, String>,
    #[serde(default)]
    pub min_distance: Option<Num>,
    #[serde(default)]
    pub self_collision: Option<bool>,
    #[serde(default)]
    pub influence_distance: Option<Num>,
    #[serde(default)]
    pub check_dt: Option<Num>,
    #[serde(default)]
    pub task_space: Vec<TaskFile>,
}

/// One task-space constraint as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TaskFile {
    pub subgraph: String,
    #[serde(default)]
    pub s: Option<Vec<Num>>,
    pub frame: String,
    #[serde(default)]
    pub point: Option<Vec<Num>>,
    #[serde(default)]
    pub position: Option<PositionFile>,
    #[serde(default)]
    pub orientation: Option<OrientationFile>,
    #[serde(default)]
    pub max_speed: Option<Num>,
    #[serde(default)]
    pub max_acceleration: Option<Num>,
    #[serde(default)]
    pub goal: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PositionFile {
    #[serde(default)]
    pub lb: Option<Vec<Num>>,
    #[serde(default)]
    pub ub: Option<Vec<Num>>,
    #[serde(default)]
    pub point: Option<Vec<Num>>,
    #[serde(default)]
    pub tolerance: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OrientationFile {
    #[serde(default)]
    pub rpy: Option<Vec<Num>>,
    #[serde(default, rename = "R")]
    pub r: Option<Vec<Vec<Num>>>,
    pub tolerance: Num,
}

fn vec3(path: &str, v: &[Num]) -> Result<Vector3<f64>, ProblemError> {
    if v.len() != 3 {
        return Err(ProblemError::Dimension {
            path: path.into(),
            expected: 3,
            found: v.len(),
            what: "x, y, z",
        });
    }
    Ok(Vector3::new(v[0].0, v[1].0, v[2].0))
}

/// The robot of a problem (`base`: directory of the problem file, for relative paths), with
/// the IK surrogate applied to the point subgraphs that carry task-space goals.
pub(crate) fn robot_setup(
    f: &RobotFile,
    base: Option<&Path>,
    dimension: usize,
    subgraphs: &mut [Subgraph],
    connections: &[Connection],
    target: usize,
) -> Result<Arc<RobotSetup>, ProblemError> {
    let resolve = |p: &str| match base {
        Some(b) if Path::new(p).is_relative() => b.join(p),
        _ => Path::new(p).to_path_buf(),
    };
    let model = RobotModel::from_urdf_file(&resolve(&f.urdf))
        .map_err(|e| ProblemError::invalid("robot.urdf", e.to_string()))?;
    if model.dof() != dimension {
        return Err(ProblemError::invalid(
            "robot.urdf",
            format!(
                "the robot has {} coordinates ({}), the problem's dimension is {dimension}",
                model.dof(),
                model.coordinate_names().join(", ")
            ),
        ));
    }
    let scene = match &f.scene {
        Some(s) => {
            SceneFile::read(&resolve(s)).map_err(|e| ProblemError::invalid("robot.scene", e.to_string()))?
        }
        None => SceneFile::empty(),
    };
    let mut meshes = MeshResolver::default();
    if let Some(dir) = resolve(&f.urdf).parent() {
        meshes.roots.push(dir.to_path_buf());
    }
    meshes.roots.extend(f.mesh_roots.iter().map(|r| resolve(r)));
    meshes.packages.extend(f.packages.iter().map(|(k, v)| (k.clone(), resolve(v))));
    let scene =
        RobotScene::new(model, &scene, &meshes).map_err(|e| ProblemError::invalid("robot", e.to_string()))?;
    let positive = |path: &str, v: Option<Num>, default: f64| match v {
        Some(Num(x)) if x <= 0.0 => Err(ProblemError::invalid(path, format!("{x} must be > 0"))),
        Some(Num(x)) => Ok(x),
        None => Ok(default),
    };
    let min_distance = match f.min_distance {
        Some(Num(d)) if d < 0.0 => {
            return Err(ProblemError::invalid("robot.min_distance", format!("{d} must be ≥ 0")))
        }
        d => d.map(|d| d.0),
    };
    let mut tasks = Vec::new();
    let mut ik_goals = Vec::new();
    for (i, t) in f.task_space.iter().enumerate() {
        let (task, release) = task(&format!("robot.task_space[{i}]"), t, &scene, subgraphs)?;
        if subgraphs[task.subgraph].order == 0 {
            ik_goals.push(IkGoal { task: tasks.len(), release });
        }
        tasks.push(task);
    }
    let mut setup = RobotSetup {
        min_distance,
        self_collision: f.self_collision.unwrap_or(false),
        influence_m: positive("robot.influence_distance", f.influence_distance, DEFAULT_INFLUENCE_M)?,
        check_dt_s: positive("robot.check_dt", f.check_dt, DEFAULT_CHECK_DT_S)?,
        tasks,
        ..RobotSetup::new(Arc::new(scene))
    };
    prepare_robot(&mut setup, &ik_goals, subgraphs, connections, target).map_err(|e| match e {
        PrepareError::NoIkSolution { task, .. } => {
            ProblemError::invalid(format!("robot.task_space[{task}]"), e.to_string())
        }
        PrepareError::Wraparound(why) => ProblemError::invalid("robot", why),
    })?;
    Ok(Arc::new(setup))
}

/// One task, resolved; the flag is true for `"goal": "task"` (the default).
fn task(
    path: &str,
    t: &TaskFile,
    scene: &RobotScene,
    subgraphs: &[Subgraph],
) -> Result<(TaskConstraint, bool), ProblemError> {
    let subgraph =
        subgraphs.iter().position(|g| g.name == t.subgraph).ok_or_else(|| ProblemError::UnknownSubgraph {
            path: format!("{path}.subgraph"),
            name: t.subgraph.clone(),
            known: subgraphs.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "),
        })?;
    let (link, mut offset) = match scene.frames.get(&t.frame) {
        Some((l, x)) => (*l, *x),
        None => match scene.model.link(&t.frame) {
            Ok(l) => (l, Isometry3::identity()),
            Err(_) => {
                let known: Vec<&str> = scene
                    .frames
                    .keys()
                    .map(|s| s.as_str())
                    .chain(scene.model.links.iter().map(|l| l.name.as_str()))
                    .collect();
                return Err(ProblemError::invalid(
                    format!("{path}.frame"),
                    format!(
                        "`{}` is neither a scene frame nor a link (known: {})",
                        t.frame,
                        known.join(", ")
                    ),
                ));
            }
        },
    };
    if let Some(p) = &t.point {
        offset *= nalgebra::Translation3::from(vec3(&format!("{path}.point"), p)?);
    }
    let order = subgraphs[subgraph].order;
    let s = match (&t.s, order) {
        (_, 0) => vec![0.0],
        (None, _) => {
            return Err(ProblemError::invalid(
                format!("{path}.s"),
                "is required on a subgraph of order ≥ 1 (curve parameters in [0, 1])",
            ))
        }
        (Some(s), _) => {
            if let Some(v) = s.iter().find(|v| !(0.0..=1.0).contains(&v.0)) {
                return Err(ProblemError::invalid(format!("{path}.s"), format!("{} is outside [0, 1]", v.0)));
            }
            nums(s)
        }
    };
    let position = match &t.position {
        None => None,
        Some(p) => {
            let pp = format!("{path}.position");
            Some(match (&p.point, &p.lb, &p.ub) {
                (Some(c), None, None) => {
                    let c = vec3(&format!("{pp}.point"), c)?;
                    let tol = p.tolerance.map_or(0.0, |t| t.0);
                    if tol < 0.0 {
                        return Err(ProblemError::invalid(
                            format!("{pp}.tolerance"),
                            format!("{tol} must be ≥ 0"),
                        ));
                    }
                    (c.add_scalar(-tol), c.add_scalar(tol))
                }
                (None, Some(lb), Some(ub)) if p.tolerance.is_none() => {
                    let (lb, ub) = (vec3(&format!("{pp}.lb"), lb)?, vec3(&format!("{pp}.ub"), ub)?);
                    if let Some(i) = (0..3).find(|&i| lb[i] > ub[i]) {
                        return Err(ProblemError::invalid(
                            format!("{pp}.lb[{i}]"),
                            format!("{} is above ub {}", lb[i], ub[i]),
                        ));
                    }
                    (lb, ub)
                }
                _ => {
                    return Err(ProblemError::invalid(
                        pp,
                        "give either `point` (with optional `tolerance`, m) or both `lb` and `ub`",
                    ))
                }
            })
        }
    };
    let orientation = match &t.orientation {
        None => None,
        Some(o) => {
            let op = format!("{path}.orientation");
            let r = match (&o.rpy, &o.r) {
                (Some(rpy), None) => {
                    let v = vec3(&format!("{op}.rpy"), rpy)?;
                    Rotation3::from_euler_angles(v[0], v[1], v[2])
                }
                (None, Some(rows)) => {
                    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
                        return Err(ProblemError::invalid(format!("{op}.R"), "must be 3 rows of 3"));
                    }
                    let m = Matrix3::from_fn(|i, j| rows[i][j].0);
                    if (m.transpose() * m - Matrix3::identity()).amax() > 1e-6 || m.determinant() < 0.0 {
                        return Err(ProblemError::invalid(format!("{op}.R"), "is not a rotation matrix"));
                    }
                    Rotation3::from_matrix_unchecked(m)
                }
                _ => return Err(ProblemError::invalid(op, "give one of `rpy` (rad) or `R`")),
            };
            if !(0.0..std::f64::consts::PI).contains(&o.tolerance.0) {
                return Err(ProblemError::invalid(
                    format!("{op}.tolerance"),
                    format!("{} must be in [0, π) rad", o.tolerance.0),
                ));
            }
            Some((r, o.tolerance.0))
        }
    };
    let bound = |name: &str, v: Option<Num>| match v {
        Some(Num(x)) if x <= 0.0 => {
            Err(ProblemError::invalid(format!("{path}.{name}"), format!("{x} must be > 0")))
        }
        v => Ok(v.map(|v| v.0)),
    };
    let goal = match t.goal.as_deref() {
        None | Some("task") => true,
        Some("ik") => false,
        Some(other) => {
            return Err(ProblemError::invalid(
                format!("{path}.goal"),
                format!("`{other}` is not `task` or `ik`"),
            ))
        }
    };
    let c = TaskConstraint {
        subgraph,
        s,
        frame: Frame { link, offset },
        position,
        orientation,
        max_speed: bound("max_speed", t.max_speed)?,
        max_acceleration: bound("max_acceleration", t.max_acceleration)?,
    };
    if c.num_rows() == 0 {
        return Err(ProblemError::invalid(
            path,
            "constrains nothing (give position, orientation, max_speed or max_acceleration)",
        ));
    }
    if order == 0 && (c.is_dynamic() || c.position.is_none()) {
        return Err(ProblemError::invalid(
            path,
            "on a point subgraph a task needs a position (and no speed or acceleration bound)",
        ));
    }
    Ok((c, goal))
}
