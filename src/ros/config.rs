//! The node's configuration file (YAML; unknown keys are errors). Relative paths are relative
//! to the file's directory.

use super::files::{read_yaml, FileError};
use super::request::PlannerDefaults;
use crate::robot::scene::PoseFile;
use crate::trajopt::SolverOptions;
use nalgebra::Isometry3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Where the node's regions come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RegionSource {
    /// A region file (`regions_file`, see [`super::regions`]).
    File(PathBuf),
    /// A region build configuration (`regions_build`, see [`crate::regions::config`]): loaded
    /// from its cache or built at start, grown at starts and goals no region holds.
    Build(PathBuf),
}

/// Where a replan starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ReplanFrom {
    /// The active trajectory's state `latency_s` ahead of now (default).
    #[default]
    Trajectory,
    /// The latest `/joint_states` (positions, and velocities if given).
    JointState,
}

/// Obstacles from `collision_object` and replanning around them.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSettings {
    /// Minimum signed distance (m) between the robot and reported obstacles, enforced at
    /// samples in the nonlinear rounding and checked along active trajectories (default 0.02).
    pub min_distance_m: f64,
    /// Pairs farther than `min_distance_m + influence_m` are left out of a linearization (m, 0.1).
    pub influence_m: f64,
    /// Sampling period of the clearance checks (s, default 0.005).
    pub check_dt_s: f64,
    /// Replan when an update brings an obstacle within `min_distance_m` of the active
    /// trajectory (default true).
    pub replan: bool,
    /// Where a replan starts.
    pub replan_from: ReplanFrom,
    /// How far ahead of the check a replan starts on the trajectory (s, default 1.0).
    pub latency_s: f64,
    /// Updates are handled at most once per this window, the first after a quiet spell at once
    /// (s, default 0.05).
    pub coalesce_s: f64,
    /// How far ahead of the check a stop starts on the trajectory, when no replan can be
    /// published in time (s, default 0.1).
    pub stop_latency_s: f64,
    /// The scene file's obstacles join the reported ones in the minimum-distance rows and the
    /// checks (default: with `regions_build`, whose regions are only probabilistically free;
    /// not with `regions_file`).
    pub scene_obstacles: bool,
    /// Reported obstacles that stay this long without a change are carved into the region
    /// graph in the background, so that later plans need no distance rows to them (s, default
    /// 5.0; 0 never).
    pub learn_after_s: f64,
}

impl Default for ObstacleSettings {
    fn default() -> Self {
        Self {
            min_distance_m: 0.02,
            influence_m: 0.1,
            check_dt_s: 0.005,
            replan: true,
            replan_from: ReplanFrom::Trajectory,
            latency_s: 1.0,
            coalesce_s: 0.05,
            stop_latency_s: 0.1,
            scene_obstacles: false,
            learn_after_s: 5.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ObstacleFile {
    min_distance_m: Option<f64>,
    influence_m: Option<f64>,
    check_dt_s: Option<f64>,
    replan: Option<bool>,
    replan_from: Option<ReplanFrom>,
    latency_s: Option<f64>,
    coalesce_s: Option<f64>,
    stop_latency_s: Option<f64>,
    scene_obstacles: Option<bool>,
    learn_after_s: Option<f64>,
}

/// Which request/reply framing of ROS 2 services to speak (ros2-client's service mappings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Mapping {
    /// rmw_cyclonedds.
    Cyclone,
    /// rmw_fastrtps_cpp, ROS 2 Jazzy's default middleware (the default).
    #[default]
    Enhanced,
    /// RTI Connext basic.
    Basic,
}

/// Planner settings of the file (every key optional; defaults of [`PlannerDefaults`]).
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlannerFile {
    order: Option<usize>,
    h_min: Option<f64>,
    h_max: Option<f64>,
    continuity_order: Option<usize>,
    time_weight: Option<f64>,
    path_length_weight: Option<f64>,
    smoothness_weight: Option<f64>,
    smoothness_order: Option<usize>,
    time_limit_s: Option<f64>,
    max_rounded_paths: Option<usize>,
    local_search: Option<usize>,
    nonlinear: Option<bool>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default = "default_node_name")]
    node_name: String,
    #[serde(default)]
    robot_description_file: Option<PathBuf>,
    #[serde(default)]
    regions_file: Option<PathBuf>,
    #[serde(default)]
    regions_build: Option<PathBuf>,
    #[serde(default)]
    service_mapping: Mapping,
    #[serde(default = "default_period")]
    trajectory_period_s: f64,
    #[serde(default = "default_max_points")]
    trajectory_max_points: usize,
    #[serde(default = "default_joint_states")]
    joint_states_topic: String,
    #[serde(default = "default_robot_description")]
    robot_description_topic: String,
    #[serde(default)]
    planner: PlannerFile,
    #[serde(default)]
    scene_file: Option<PathBuf>,
    #[serde(default)]
    mesh_roots: Vec<PathBuf>,
    #[serde(default = "default_collision_object")]
    collision_object_topic: String,
    #[serde(default)]
    base_frame: Option<String>,
    #[serde(default)]
    static_transforms: BTreeMap<String, PoseFile>,
    #[serde(default)]
    obstacles: ObstacleFile,
    #[serde(default = "default_planning_group")]
    planning_group: String,
    #[serde(default = "default_motion_plan_service")]
    motion_plan_service: String,
    #[serde(default = "default_display_topic")]
    display_topic: String,
    #[serde(default)]
    tool_link: String,
}

fn default_display_topic() -> String {
    "/display_planned_path".into()
}

fn default_planning_group() -> String {
    "manipulator".into()
}

fn default_motion_plan_service() -> String {
    "/plan_kinematic_path".into()
}

fn default_collision_object() -> String {
    "/collision_object".into()
}

fn default_node_name() -> String {
    "gcs_planner".into()
}
fn default_period() -> f64 {
    0.01
}
fn default_max_points() -> usize {
    200
}
fn default_joint_states() -> String {
    "/joint_states".into()
}
fn default_robot_description() -> String {
    "/robot_description".into()
}

/// The validated configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeConfig {
    /// Node name; its services and topics are `/<node_name>/plan`, `…/trajectory`, `…/status`.
    pub node_name: String,
    /// URDF to use until (or instead of) `/robot_description`.
    pub robot_description_file: Option<PathBuf>,
    /// Where the regions come from.
    pub regions: RegionSource,
    /// Service framing.
    pub service_mapping: Mapping,
    /// Sampling period of published trajectories, seconds.
    pub trajectory_period_s: f64,
    /// Most samples per trajectory message (the period grows for long trajectories; default
    /// 200). Measured: Cyclone DDS 11 rejects RustDDS 0.15's samples of ≥ 64 KiB as malformed
    /// packets, and 200 points of 7 joints with the exact trajectory stay near 45 KiB.
    pub trajectory_max_points: usize,
    /// Joint states topic.
    pub joint_states_topic: String,
    /// Robot description topic.
    pub robot_description_topic: String,
    /// Planner defaults.
    pub planner: PlannerDefaults,
    /// Scene file (`gcs-planner/scene@1`) whose attachments (e.g. the gripper), frames and
    /// allowed collisions complete the robot's collision model; its obstacles are left to the
    /// regions.
    pub scene_file: Option<PathBuf>,
    /// Directories searched for mesh files of the robot description (the URDF file's own
    /// directory is always searched).
    pub mesh_roots: Vec<PathBuf>,
    /// Topic of `moveit_msgs/CollisionObject` updates.
    pub collision_object_topic: String,
    /// Frame collision objects are posed in (default: the URDF's root link).
    pub base_frame: Option<String>,
    /// Other frames objects may be given in: their poses in the base frame.
    pub static_transforms: BTreeMap<String, Isometry3<f64>>,
    /// Minimum distance and replanning.
    pub obstacles: ObstacleSettings,
    /// The MoveIt planning group the node plans for (`group_name` of `GetMotionPlan`; an empty
    /// one also means it).
    pub planning_group: String,
    /// Where `moveit_msgs/srv/GetMotionPlan` is served (`/plan_kinematic_path`, as
    /// `move_group` does; empty: not served).
    pub motion_plan_service: String,
    /// Topic of `moveit_msgs/DisplayTrajectory` for RViz (`/display_planned_path`, as
    /// MoveIt's; empty: not published).
    pub display_topic: String,
    /// The link whose trace `~/markers` shows (empty: the link deepest in the tree).
    pub tool_link: String,
}

fn topic_ok(t: &str) -> bool {
    t.starts_with('/')
        && t.len() > 1
        && t[1..].split('/').all(|p| {
            !p.is_empty()
                && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && p.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        })
}

/// A setting out of its range, or at odds with another one.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field}: {why}")]
pub struct InvalidSetting {
    /// The setting's key (`planner.h_min`, as in the file and the ROS parameter's name).
    pub field: String,
    /// Why.
    pub why: String,
}

fn invalid(field: &str, why: String) -> Result<(), InvalidSetting> {
    Err(InvalidSetting { field: field.into(), why })
}

fn positive(field: &str, x: f64) -> Result<(), InvalidSetting> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        invalid(field, format!("{x} must be > 0"))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), InvalidSetting> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        invalid(field, format!("{x} must be ≥ 0"))
    }
}

fn within(field: &str, x: usize, range: std::ops::RangeInclusive<usize>) -> Result<(), InvalidSetting> {
    if range.contains(&x) {
        Ok(())
    } else {
        invalid(field, format!("{x} is not in {}..={}", range.start(), range.end()))
    }
}

impl NodeConfig {
    /// Checks every setting's range and the settings that depend on each other.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        if !topic_ok(&format!("/{}", self.node_name)) || self.node_name.contains('/') {
            return invalid("node_name", format!("`{}` is not a ROS 2 node name", self.node_name));
        }
        for (k, t) in [
            ("joint_states_topic", &self.joint_states_topic),
            ("robot_description_topic", &self.robot_description_topic),
            ("collision_object_topic", &self.collision_object_topic),
        ] {
            if !topic_ok(t) {
                return invalid(k, format!("`{t}` is not an absolute ROS 2 topic name"));
            }
        }
        if !self.display_topic.is_empty() && !topic_ok(&self.display_topic) {
            return invalid(
                "display_topic",
                format!("`{}` is not an absolute ROS 2 topic name (or empty)", self.display_topic),
            );
        }
        if !self.motion_plan_service.is_empty() && !topic_ok(&self.motion_plan_service) {
            return invalid(
                "motion_plan_service",
                format!("`{}` is not an absolute ROS 2 service name (or empty)", self.motion_plan_service),
            );
        }
        if self.planning_group.is_empty() {
            return invalid("planning_group", "empty".into());
        }
        within("trajectory_max_points", self.trajectory_max_points, 2..=100_000)?;
        positive("trajectory_period_s", self.trajectory_period_s)?;
        let p = &self.planner;
        within("planner.order", p.order, 1..=12)?;
        positive("planner.h_min", p.h_min)?;
        positive("planner.h_max", p.h_max)?;
        positive("planner.time_limit_s", p.time_limit_s)?;
        non_negative("planner.time_weight", p.time_weight)?;
        non_negative("planner.path_length_weight", p.path_length_weight)?;
        non_negative("planner.smoothness_weight", p.smoothness_weight)?;
        within("planner.smoothness_order", p.smoothness_order, 1..=12)?;
        within("planner.max_rounded_paths", p.solver.max_rounded_paths, 1..=1000)?;
        within("planner.local_search", p.solver.local_search, 0..=100)?;
        if p.h_min >= p.h_max {
            return invalid("planner.h_min", format!("{} is not below h_max {}", p.h_min, p.h_max));
        }
        if p.continuity_order >= p.order {
            return invalid(
                "planner.continuity_order",
                format!("{} must be below the order {}", p.continuity_order, p.order),
            );
        }
        if p.smoothness_weight > 0.0 && p.smoothness_order > p.order {
            return invalid(
                "planner.smoothness_order",
                format!("{} is above the order {}: that derivative is zero", p.smoothness_order, p.order),
            );
        }
        let o = &self.obstacles;
        positive("obstacles.min_distance_m", o.min_distance_m)?;
        positive("obstacles.influence_m", o.influence_m)?;
        positive("obstacles.check_dt_s", o.check_dt_s)?;
        non_negative("obstacles.latency_s", o.latency_s)?;
        non_negative("obstacles.coalesce_s", o.coalesce_s)?;
        non_negative("obstacles.stop_latency_s", o.stop_latency_s)?;
        non_negative("obstacles.learn_after_s", o.learn_after_s)
    }
}

/// Reads and validates the configuration at `path`.
pub fn read_config(path: &Path) -> Result<NodeConfig, FileError> {
    let f: File = read_yaml(path)?;
    let bad = |field: &str, why: String| FileError::invalid(path, field, why);
    let dir = path.parent().unwrap_or(Path::new("."));
    let resolve = |q: &Path| if q.is_absolute() { q.to_path_buf() } else { dir.join(q) };
    let d = PlannerDefaults::default();
    let pf = &f.planner;
    let planner = PlannerDefaults {
        order: pf.order.unwrap_or(d.order),
        h_min: pf.h_min.unwrap_or(d.h_min),
        h_max: pf.h_max.unwrap_or(d.h_max),
        continuity_order: pf.continuity_order.unwrap_or(d.continuity_order),
        time_weight: pf.time_weight.unwrap_or(d.time_weight),
        path_length_weight: pf.path_length_weight.unwrap_or(d.path_length_weight),
        smoothness_weight: pf.smoothness_weight.unwrap_or(d.smoothness_weight),
        smoothness_order: pf.smoothness_order.unwrap_or(d.smoothness_order),
        time_limit_s: pf.time_limit_s.unwrap_or(d.time_limit_s),
        solver: SolverOptions {
            nonlinear: pf.nonlinear.unwrap_or(true),
            max_rounded_paths: pf.max_rounded_paths.unwrap_or(d.solver.max_rounded_paths),
            local_search: pf.local_search.unwrap_or(d.solver.local_search),
            ..d.solver.clone()
        },
    };
    let regions = match (&f.regions_file, &f.regions_build) {
        (Some(p), None) => RegionSource::File(resolve(p)),
        (None, Some(p)) => RegionSource::Build(resolve(p)),
        (Some(_), Some(_)) => {
            return Err(bad("regions_build", "give regions_file or regions_build, not both".into()))
        }
        (None, None) => {
            return Err(bad("regions_file", "missing: give regions_file or regions_build".into()))
        }
    };
    let od = ObstacleSettings::default();
    let of = &f.obstacles;
    let obstacles = ObstacleSettings {
        min_distance_m: of.min_distance_m.unwrap_or(od.min_distance_m),
        influence_m: of.influence_m.unwrap_or(od.influence_m),
        check_dt_s: of.check_dt_s.unwrap_or(od.check_dt_s),
        replan: of.replan.unwrap_or(od.replan),
        replan_from: of.replan_from.unwrap_or(od.replan_from),
        latency_s: of.latency_s.unwrap_or(od.latency_s),
        coalesce_s: of.coalesce_s.unwrap_or(od.coalesce_s),
        stop_latency_s: of.stop_latency_s.unwrap_or(od.stop_latency_s),
        scene_obstacles: of.scene_obstacles.unwrap_or(matches!(regions, RegionSource::Build(_))),
        learn_after_s: of.learn_after_s.unwrap_or(od.learn_after_s),
    };
    let mut static_transforms = BTreeMap::new();
    for (frame, p) in &f.static_transforms {
        let x = p
            .to_isometry(&format!("static_transforms.{frame}"))
            .map_err(|e| bad(&format!("static_transforms.{frame}"), e.to_string()))?;
        static_transforms.insert(frame.clone(), x);
    }
    let cfg = NodeConfig {
        node_name: f.node_name,
        robot_description_file: f.robot_description_file.as_deref().map(resolve),
        regions,
        service_mapping: f.service_mapping,
        trajectory_period_s: f.trajectory_period_s,
        trajectory_max_points: f.trajectory_max_points,
        joint_states_topic: f.joint_states_topic,
        robot_description_topic: f.robot_description_topic,
        planner,
        scene_file: f.scene_file.as_deref().map(resolve),
        mesh_roots: f.mesh_roots.iter().map(|p| resolve(p)).collect(),
        collision_object_topic: f.collision_object_topic,
        base_frame: f.base_frame,
        static_transforms,
        obstacles,
        planning_group: f.planning_group,
        motion_plan_service: f.motion_plan_service,
        display_topic: f.display_topic,
        tool_link: f.tool_link,
    };
    cfg.validate().map_err(|e| bad(&e.field, e.why))?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_config_reads_and_points_at_bundled_files() {
        let c =
            read_config(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/config/iiwa.yaml"))).expect("config");
        assert_eq!(c.node_name, "gcs_planner");
        assert!(matches!(&c.regions, RegionSource::File(p) if p.exists()), "{:?}", c.regions);
        assert!(c.robot_description_file.as_ref().is_some_and(|p| p.exists()));
        assert_eq!(c.service_mapping, Mapping::Enhanced);
    }

    #[test]
    fn the_own_regions_config_builds_regions_and_keeps_the_scene_obstacles() {
        let c = read_config(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/config/iiwa_own_regions.yaml")))
            .expect("config");
        assert!(matches!(&c.regions, RegionSource::Build(p) if p.exists()), "{:?}", c.regions);
        assert!(c.obstacles.scene_obstacles);
        assert!(c.scene_file.as_ref().is_some_and(|p| p.exists()));
    }

    #[test]
    fn bad_configs_name_the_key() {
        let dir = std::env::temp_dir().join(format!("gcs-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let try_one = |text: &str| {
            let p = dir.join("c.yaml");
            std::fs::write(&p, text).expect("write");
            read_config(&p).map(|_| ()).map_err(|e| e.to_string())
        };
        assert!(try_one("regions_file: r.json\n").is_ok());
        assert!(try_one("regions_file: r.json\nbogus: 1\n").unwrap_err().contains("bogus"));
        assert!(try_one("regions_build: b.yaml\n").is_ok());
        assert!(try_one("regions_file: r.json\nregions_build: b.yaml\n").unwrap_err().contains("not both"));
        assert!(try_one("node_name: x\n").unwrap_err().contains("regions_file"));
        assert!(try_one("regions_file: r.json\ntrajectory_period_s: 0\n")
            .unwrap_err()
            .contains("trajectory_period_s"));
        assert!(try_one("regions_file: r.json\nobstacles: {min_distance_m: -0.1}\n")
            .unwrap_err()
            .contains("obstacles.min_distance_m"));
        assert!(try_one("regions_file: r.json\nobstacles: {replan_from: nowhere}\n")
            .unwrap_err()
            .contains("replan_from"));
        assert!(try_one("regions_file: r.json\nstatic_transforms: {cam: {xyz: [0, 0, .nan]}}\n")
            .unwrap_err()
            .contains("static_transforms.cam"));
        assert!(try_one("regions_file: r.json\nplanner: {h_min: -1}\n")
            .unwrap_err()
            .contains("planner.h_min"));
        assert!(try_one("regions_file: r.json\nmotion_plan_service: plan kinematic\n")
            .unwrap_err()
            .contains("motion_plan_service"));
        assert!(try_one("regions_file: r.json\nmotion_plan_service: ''\n").is_ok());
        assert!(try_one("regions_file: r.json\nplanning_group: ''\n")
            .unwrap_err()
            .contains("planning_group"));
        assert!(try_one("regions_file: r.json\nservice_mapping: zenoh\n")
            .unwrap_err()
            .contains("service_mapping"));
        assert!(try_one("regions_file: r.json\njoint_states_topic: joint states\n")
            .unwrap_err()
            .contains("joint_states_topic"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
