//! The node's configuration as ROS 2 parameters. A parameter's name is its key in the
//! configuration file, nested keys joined with `.` (`planner.time_weight`). The planner's
//! settings, the trajectory sampling and the obstacle settings can change while the node runs;
//! names, topics, files and the service framing are read-only (set at start by the file, a
//! standard ROS parameter file or `-p name:=value`). Every change is validated as a whole
//! configuration ([`NodeConfig::validate`]) and nothing changes when it is refused.

use super::config::{InvalidSetting, Mapping, NodeConfig, RegionSource, ReplanFrom};
pub use ros2_client::parameters::ParameterValue as Value;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A parameter's type and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// `true` or `false`.
    Bool,
    /// An integer in `min..=max`.
    Integer {
        /// Smallest value.
        min: i64,
        /// Largest value.
        max: i64,
    },
    /// A double in `min..=max`, or `(min, max]` when `min_open`.
    Double {
        /// Smallest value (excluded when `min_open`).
        min: f64,
        /// Largest value.
        max: f64,
        /// Whether `min` itself is refused (`> 0` settings).
        min_open: bool,
    },
    /// A string; one of `choices` unless they are empty.
    Text {
        /// The accepted values (empty: any).
        choices: &'static [&'static str],
    },
    /// A list of strings.
    TextList,
}

/// One parameter: its name, description, type and range, and how it reads and writes the
/// configuration.
pub struct Spec {
    /// Name (`planner.time_weight`).
    pub name: &'static str,
    /// What it sets, with its unit.
    pub description: &'static str,
    /// Type and range.
    pub kind: Kind,
    /// Set only at start; sets while the node runs are refused.
    pub read_only: bool,
    get: fn(&NodeConfig) -> Value,
    put: fn(&mut NodeConfig, &Value) -> Result<(), String>,
}

/// Why a parameter cannot be read or set.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// No parameter has this name.
    #[error("unknown parameter `{0}`")]
    Unknown(String),
    /// The parameter is read-only while the node runs.
    #[error("parameter `{0}` is read-only: it is set at start (configuration file, --params-file, -p)")]
    ReadOnly(String),
    /// The value has the wrong type or form.
    #[error("parameter `{name}`: {why}")]
    Value {
        /// The parameter.
        name: String,
        /// Why.
        why: String,
    },
    /// The configuration with the value is invalid.
    #[error("parameter {0}")]
    Invalid(InvalidSetting),
    /// A parameter file or override that cannot be read.
    #[error("{source_name}: {why}")]
    Source {
        /// The file or argument.
        source_name: String,
        /// Why.
        why: String,
    },
}

/// The value's type, as ROS names it.
pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::NotSet => "not set",
        Value::Boolean(_) => "bool",
        Value::Integer(_) => "integer",
        Value::Double(_) => "double",
        Value::String(_) => "string",
        Value::ByteArray(_) => "byte array",
        Value::BooleanArray(_) => "bool array",
        Value::IntegerArray(_) => "integer array",
        Value::DoubleArray(_) => "double array",
        Value::StringArray(_) => "string array",
    }
}

fn wrong(expected: &str, v: &Value) -> String {
    let shown = match v {
        Value::Boolean(b) => b.to_string(),
        Value::Integer(i) => i.to_string(),
        Value::Double(x) => x.to_string(),
        Value::String(s) => format!("{s:?}"),
        _ => String::new(),
    };
    format!("expects {expected}, got a {} {shown}", type_name(v)).trim_end().to_string()
}

fn double(v: &Value) -> Result<f64, String> {
    match v {
        Value::Double(x) => Ok(*x),
        // `ros2 param set … 2` sends an integer: as good as 2.0 for a double setting.
        Value::Integer(i) => Ok(*i as f64),
        _ => Err(wrong("a double", v)),
    }
}

fn count(v: &Value) -> Result<usize, String> {
    match v {
        Value::Integer(i) => usize::try_from(*i).map_err(|_| format!("{i} must be ≥ 0")),
        _ => Err(wrong("an integer", v)),
    }
}

fn boolean(v: &Value) -> Result<bool, String> {
    match v {
        Value::Boolean(b) => Ok(*b),
        _ => Err(wrong("a bool", v)),
    }
}

fn text(v: &Value) -> Result<String, String> {
    match v {
        Value::String(s) => Ok(s.clone()),
        _ => Err(wrong("a string", v)),
    }
}

/// A path setting: the empty string for none.
fn path_value(p: Option<&Path>) -> Value {
    Value::String(p.map(|p| p.display().to_string()).unwrap_or_default())
}

fn optional_path(v: &Value) -> Result<Option<PathBuf>, String> {
    let s = text(v)?;
    Ok((!s.is_empty()).then(|| PathBuf::from(s)))
}

fn mapping_name(m: Mapping) -> &'static str {
    match m {
        Mapping::Cyclone => "cyclone",
        Mapping::Enhanced => "enhanced",
        Mapping::Basic => "basic",
    }
}

fn replan_from_name(r: ReplanFrom) -> &'static str {
    match r {
        ReplanFrom::Trajectory => "trajectory",
        ReplanFrom::JointState => "joint_state",
    }
}

/// `x > 0`, with no upper bound.
const POSITIVE: Kind = Kind::Double { min: 0.0, max: f64::MAX, min_open: true };
/// `x ≥ 0`, with no upper bound.
const NON_NEGATIVE: Kind = Kind::Double { min: 0.0, max: f64::MAX, min_open: false };

macro_rules! double_field {
    ($name:literal, $desc:literal, $kind:expr, $($field:ident).+) => {
        Spec {
            name: $name,
            description: $desc,
            kind: $kind,
            read_only: false,
            get: |c| Value::Double(c.$($field).+),
            put: |c, v| {
                c.$($field).+ = double(v)?;
                Ok(())
            },
        }
    };
}

macro_rules! count_field {
    ($name:literal, $desc:literal, $min:literal ..= $max:literal, $($field:ident).+) => {
        Spec {
            name: $name,
            description: $desc,
            kind: Kind::Integer { min: $min, max: $max },
            read_only: false,
            get: |c| Value::Integer(c.$($field).+ as i64),
            put: |c, v| {
                c.$($field).+ = count(v)?;
                Ok(())
            },
        }
    };
}

macro_rules! text_field {
    ($name:literal, $desc:literal, $field:ident) => {
        Spec {
            name: $name,
            description: $desc,
            kind: Kind::Text { choices: &[] },
            read_only: true,
            get: |c| Value::String(c.$field.clone()),
            put: |c, v| {
                c.$field = text(v)?;
                Ok(())
            },
        }
    };
}

/// Every parameter of the node, in the order of the configuration file.
pub static SPECS: &[Spec] = &[
    Spec {
        name: "use_sim_time",
        description: "the node runs on the system clock (only false)",
        kind: Kind::Bool,
        read_only: true,
        get: |_| Value::Boolean(false),
        put: |_, v| match boolean(v)? {
            false => Ok(()),
            true => Err("the node runs on the system clock; simulated time is not supported".into()),
        },
    },
    text_field!("node_name", "the node's name; its service and topics are /<node_name>/…", node_name),
    Spec {
        name: "robot_description_file",
        description: "URDF used until /robot_description arrives (empty: none)",
        kind: Kind::Text { choices: &[] },
        read_only: true,
        get: |c| path_value(c.robot_description_file.as_deref()),
        put: |c, v| {
            c.robot_description_file = optional_path(v)?;
            Ok(())
        },
    },
    Spec {
        name: "regions_file",
        description: "region file of the graph (empty when regions_build is given)",
        kind: Kind::Text { choices: &[] },
        read_only: true,
        get: |c| path_value(match &c.regions {
            RegionSource::File(p) => Some(p),
            RegionSource::Build(_) => None,
        }),
        put: |c, v| match optional_path(v)? {
            Some(p) => {
                c.regions = RegionSource::File(p);
                Ok(())
            }
            None if matches!(c.regions, RegionSource::Build(_)) => Ok(()),
            None => Err("empty: give regions_file or regions_build".into()),
        },
    },
    Spec {
        name: "regions_build",
        description: "region build configuration, built or loaded from its cache at start (empty when regions_file is given)",
        kind: Kind::Text { choices: &[] },
        read_only: true,
        get: |c| path_value(match &c.regions {
            RegionSource::Build(p) => Some(p),
            RegionSource::File(_) => None,
        }),
        put: |c, v| match optional_path(v)? {
            Some(p) => {
                c.regions = RegionSource::Build(p);
                Ok(())
            }
            None if matches!(c.regions, RegionSource::File(_)) => Ok(()),
            None => Err("empty: give regions_file or regions_build".into()),
        },
    },
    Spec {
        name: "service_mapping",
        description: "request/reply framing of the services: enhanced (rmw_fastrtps_cpp), cyclone (rmw_cyclonedds) or basic",
        kind: Kind::Text { choices: &["enhanced", "cyclone", "basic"] },
        read_only: true,
        get: |c| Value::String(mapping_name(c.service_mapping).into()),
        put: |c, v| {
            let s = text(v)?;
            c.service_mapping = [Mapping::Enhanced, Mapping::Cyclone, Mapping::Basic]
                .into_iter()
                .find(|m| mapping_name(*m) == s)
                .ok_or_else(|| format!("`{s}` is not enhanced, cyclone or basic"))?;
            Ok(())
        },
    },
    double_field!("trajectory_period_s", "sampling period of published trajectories (s)", POSITIVE, trajectory_period_s),
    count_field!(
        "trajectory_max_points",
        "most points of a trajectory message (the period grows for long trajectories)",
        2..=100000,
        trajectory_max_points
    ),
    text_field!("joint_states_topic", "topic of sensor_msgs/JointState", joint_states_topic),
    text_field!("robot_description_topic", "topic of the URDF (std_msgs/String, transient local)", robot_description_topic),
    count_field!("planner.order", "Bézier order of the segments", 1..=12, planner.order),
    double_field!("planner.h_min", "shortest segment duration (s), below h_max", POSITIVE, planner.h_min),
    double_field!("planner.h_max", "longest segment duration (s)", POSITIVE, planner.h_max),
    count_field!(
        "planner.continuity_order",
        "C^k continuity inside legs and through waypoints that do not stop, below the order",
        0..=11,
        planner.continuity_order
    ),
    double_field!("planner.time_weight", "weight of the duration (1/s)", NON_NEGATIVE, planner.time_weight),
    double_field!(
        "planner.path_length_weight",
        "weight of the path length (1/rad)",
        NON_NEGATIVE,
        planner.path_length_weight
    ),
    double_field!(
        "planner.smoothness_weight",
        "weight of the regularization of the derivative smoothness_order",
        NON_NEGATIVE,
        planner.smoothness_weight
    ),
    count_field!(
        "planner.smoothness_order",
        "the derivative the smoothness weight regularizes (3: jerk), at most the order",
        1..=12,
        planner.smoothness_order
    ),
    double_field!(
        "planner.time_limit_s",
        "planning budget of a request that gives none (s)",
        POSITIVE,
        planner.time_limit_s
    ),
    count_field!(
        "planner.max_rounded_paths",
        "paths the rounding draws from the relaxation",
        1..=1000,
        planner.solver.max_rounded_paths
    ),
    count_field!(
        "planner.local_search",
        "rounds of local search around the best rounded path (0: off)",
        0..=100,
        planner.solver.local_search
    ),
    Spec {
        name: "planner.nonlinear",
        description: "nonlinear rounding (exact derivative bounds and distances) after the convex restriction",
        kind: Kind::Bool,
        read_only: false,
        get: |c| Value::Boolean(c.planner.solver.nonlinear),
        put: |c, v| {
            c.planner.solver.nonlinear = boolean(v)?;
            Ok(())
        },
    },
    Spec {
        name: "scene_file",
        description: "scene file whose attachments (e.g. the gripper) complete the robot's collision model (empty: none)",
        kind: Kind::Text { choices: &[] },
        read_only: true,
        get: |c| path_value(c.scene_file.as_deref()),
        put: |c, v| {
            c.scene_file = optional_path(v)?;
            Ok(())
        },
    },
    Spec {
        name: "mesh_roots",
        description: "directories searched for the robot description's mesh files",
        kind: Kind::TextList,
        read_only: true,
        get: |c| Value::StringArray(c.mesh_roots.iter().map(|p| p.display().to_string()).collect()),
        put: |c, v| match v {
            Value::StringArray(a) => {
                c.mesh_roots = a.iter().map(PathBuf::from).collect();
                Ok(())
            }
            _ => Err(wrong("a string array", v)),
        },
    },
    text_field!("collision_object_topic", "topic of moveit_msgs/CollisionObject updates", collision_object_topic),
    Spec {
        name: "base_frame",
        description: "frame collision objects are posed in (empty: the URDF's root link)",
        kind: Kind::Text { choices: &[] },
        read_only: true,
        get: |c| Value::String(c.base_frame.clone().unwrap_or_default()),
        put: |c, v| {
            let s = text(v)?;
            c.base_frame = (!s.is_empty()).then_some(s);
            Ok(())
        },
    },
    text_field!(
        "planning_group",
        "the MoveIt planning group of GetMotionPlan requests (an empty group_name also means it)",
        planning_group
    ),
    text_field!(
        "display_topic",
        "topic of moveit_msgs/DisplayTrajectory for RViz (empty: not published)",
        display_topic
    ),
    text_field!("tool_link", "the link whose trace ~/markers shows (empty: the deepest link)", tool_link),
    text_field!(
        "motion_plan_service",
        "where moveit_msgs/srv/GetMotionPlan is served (empty: not served)",
        motion_plan_service
    ),
    double_field!(
        "obstacles.min_distance_m",
        "minimum distance between the robot and reported obstacles (m)",
        POSITIVE,
        obstacles.min_distance_m
    ),
    double_field!(
        "obstacles.influence_m",
        "pairs farther than min_distance_m + influence_m are left out of a linearization (m)",
        POSITIVE,
        obstacles.influence_m
    ),
    double_field!("obstacles.check_dt_s", "sampling period of the clearance checks (s)", POSITIVE, obstacles.check_dt_s),
    Spec {
        name: "obstacles.replan",
        description: "replan when an update brings an obstacle within min_distance_m of the active trajectory",
        kind: Kind::Bool,
        read_only: false,
        get: |c| Value::Boolean(c.obstacles.replan),
        put: |c, v| {
            c.obstacles.replan = boolean(v)?;
            Ok(())
        },
    },
    Spec {
        name: "obstacles.replan_from",
        description: "where a replan starts: trajectory (its state latency_s ahead) or joint_state",
        kind: Kind::Text { choices: &["trajectory", "joint_state"] },
        read_only: false,
        get: |c| Value::String(replan_from_name(c.obstacles.replan_from).into()),
        put: |c, v| {
            let s = text(v)?;
            c.obstacles.replan_from = [ReplanFrom::Trajectory, ReplanFrom::JointState]
                .into_iter()
                .find(|r| replan_from_name(*r) == s)
                .ok_or_else(|| format!("`{s}` is not trajectory or joint_state"))?;
            Ok(())
        },
    },
    double_field!(
        "obstacles.latency_s",
        "how far ahead of the check a replan starts on the trajectory (s)",
        NON_NEGATIVE,
        obstacles.latency_s
    ),
    double_field!(
        "obstacles.coalesce_s",
        "obstacle updates are handled at most once per this window (s)",
        NON_NEGATIVE,
        obstacles.coalesce_s
    ),
    double_field!(
        "obstacles.stop_latency_s",
        "how far ahead of the check a stop starts when no replan can be published in time (s)",
        NON_NEGATIVE,
        obstacles.stop_latency_s
    ),
    double_field!(
        "obstacles.learn_after_s",
        "obstacles that stay this long unchanged are carved into the region graph (s; 0 never)",
        NON_NEGATIVE,
        obstacles.learn_after_s
    ),
    Spec {
        name: "obstacles.scene_obstacles",
        description: "the scene file's obstacles join the reported ones in the distance rows and checks",
        kind: Kind::Bool,
        read_only: true,
        get: |c| Value::Boolean(c.obstacles.scene_obstacles),
        put: |c, v| {
            c.obstacles.scene_obstacles = boolean(v)?;
            Ok(())
        },
    },
];

/// The parameter called `name`.
pub fn find(name: &str) -> Option<&'static Spec> {
    SPECS.iter().find(|s| s.name == name)
}

/// The value of parameter `name` in `cfg`.
pub fn get(cfg: &NodeConfig, name: &str) -> Option<Value> {
    find(name).map(|s| (s.get)(cfg))
}

/// Sets `changes` together: all of them or, on the first refusal, none. `at_start` allows the
/// read-only parameters (the configuration's overrides before the node starts).
pub fn set(cfg: &mut NodeConfig, changes: &[(String, Value)], at_start: bool) -> Result<(), ParamError> {
    let mut next = cfg.clone();
    for (name, value) in changes {
        let spec = find(name).ok_or_else(|| ParamError::Unknown(name.clone()))?;
        if spec.read_only && !at_start {
            return Err(ParamError::ReadOnly(name.clone()));
        }
        (spec.put)(&mut next, value).map_err(|why| ParamError::Value { name: name.clone(), why })?;
    }
    next.validate().map_err(ParamError::Invalid)?;
    *cfg = next;
    Ok(())
}

/// Names listed for `prefixes` up to `depth` levels below them (0: all), and the prefixes of
/// the listed names, as `rcl_interfaces/srv/ListParameters` answers.
pub fn list(prefixes: &[String], depth: u64) -> (Vec<String>, Vec<String>) {
    let dots = |s: &str| s.matches('.').count() as u64;
    let (mut names, mut found) = (Vec::new(), Vec::<String>::new());
    for s in SPECS {
        let all = prefixes.is_empty() && (depth == 0 || dots(s.name) < depth);
        let under = prefixes.iter().any(|p| {
            s.name == p
                || s.name
                    .strip_prefix(p.as_str())
                    .and_then(|rest| rest.strip_prefix('.'))
                    .is_some_and(|rest| depth == 0 || dots(rest) < depth)
        });
        if all || under {
            names.push(s.name.to_string());
            if let Some((prefix, _)) = s.name.rsplit_once('.') {
                if !found.iter().any(|f| f == prefix) {
                    found.push(prefix.to_string());
                }
            }
        }
    }
    (names, found)
}

/// The value of a YAML scalar or list, as ROS reads parameter files and `-p` overrides.
fn yaml_value(v: &serde_yaml_ng::Value) -> Result<Value, String> {
    use serde_yaml_ng::Value as Y;
    let scalar = |v: &Y| match v {
        Y::Bool(b) => Ok(Value::Boolean(*b)),
        Y::Number(n) if n.is_i64() => Ok(Value::Integer(n.as_i64().unwrap_or_default())),
        Y::Number(n) => n.as_f64().map(Value::Double).ok_or_else(|| format!("{n} is not a number ROS knows")),
        Y::String(s) => Ok(Value::String(s.clone())),
        other => Err(format!("{other:?} is not a parameter value")),
    };
    let Y::Sequence(items) = v else { return scalar(v) };
    let values = items.iter().map(scalar).collect::<Result<Vec<_>, _>>()?;
    let all = |f: fn(&Value) -> bool| values.iter().all(f);
    Ok(if all(|v| matches!(v, Value::String(_))) {
        Value::StringArray(
            values
                .into_iter()
                .filter_map(|v| if let Value::String(s) = v { Some(s) } else { None })
                .collect(),
        )
    } else if all(|v| matches!(v, Value::Boolean(_))) {
        Value::BooleanArray(
            values
                .into_iter()
                .filter_map(|v| if let Value::Boolean(b) = v { Some(b) } else { None })
                .collect(),
        )
    } else if all(|v| matches!(v, Value::Integer(_))) {
        Value::IntegerArray(
            values
                .into_iter()
                .filter_map(|v| if let Value::Integer(i) = v { Some(i) } else { None })
                .collect(),
        )
    } else if all(|v| matches!(v, Value::Integer(_) | Value::Double(_))) {
        Value::DoubleArray(values.iter().filter_map(|v| double(v).ok()).collect())
    } else {
        return Err("a list mixes types".into());
    })
}

/// Appends the leaves of `map` under `prefix` to `out`, nested keys joined with `.`.
fn flatten(prefix: &str, map: &serde_yaml_ng::Mapping, out: &mut Vec<(String, Value)>) -> Result<(), String> {
    for (k, v) in map {
        let key = k.as_str().ok_or_else(|| format!("{prefix}: key {k:?} is not a string"))?;
        let name = if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") };
        match v {
            serde_yaml_ng::Value::Mapping(m) => flatten(&name, m, out)?,
            v => out.push((name.clone(), yaml_value(v).map_err(|e| format!("{name}: {e}"))?)),
        }
    }
    Ok(())
}

/// Whether a parameter file's node key applies to the node `/node_name`.
fn matches_node(key: &str, node_name: &str) -> bool {
    let full = format!("/{node_name}");
    ["/**", "**", "/*", node_name, full.as_str()].contains(&key) || key == format!("/**{full}")
}

/// The parameters of a standard ROS 2 parameter file (`<node>: {ros__parameters: …}`) for the
/// node `node_name`, in file order; the sections of other nodes are skipped.
pub fn read_params_file(path: &Path, node_name: &str) -> Result<Vec<(String, Value)>, ParamError> {
    let fail = |why: String| ParamError::Source { source_name: path.display().to_string(), why };
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let serde_yaml_ng::Value::Mapping(nodes) = doc else {
        return Err(fail("expected a mapping of node names to {ros__parameters: …}".into()));
    };
    let mut out = Vec::new();
    for (key, section) in &nodes {
        let Some(key) = key.as_str() else { return Err(fail(format!("node key {key:?} is not a string"))) };
        if !matches_node(key, node_name) {
            continue;
        }
        let params = section
            .as_mapping()
            .and_then(|m| m.get("ros__parameters"))
            .and_then(|p| p.as_mapping())
            .ok_or_else(|| fail(format!("{key}: expected ros__parameters: {{…}}")))?;
        flatten("", params, &mut out).map_err(|e| fail(format!("{key}.ros__parameters.{e}")))?;
    }
    Ok(out)
}

/// A `name:=value` override (`-p`), its value read as YAML as ROS does.
pub fn parse_override(arg: &str) -> Result<(String, Value), ParamError> {
    let fail = |why: String| ParamError::Source { source_name: format!("-p {arg}"), why };
    let (name, value) = arg.split_once(":=").ok_or_else(|| fail("expected name:=value".into()))?;
    let y: serde_yaml_ng::Value = serde_yaml_ng::from_str(value).map_err(|e| fail(e.to_string()))?;
    Ok((name.to_string(), yaml_value(&y).map_err(fail)?))
}

#[cfg(test)]
mod tests;
