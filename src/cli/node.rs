//! `gcs-planner node --config FILE [--params-file FILE]… [-p NAME:=VALUE]… [--ros-args …]`:
//! the ROS 2 node, its configuration overridden by ROS parameter files and `-p` overrides.

use gcs_planner::ros::config::{read_config, NodeConfig};
use gcs_planner::ros::node::run_node;
use gcs_planner::ros::params::{self, ParamError};
use std::path::PathBuf;

/// The node's command-line arguments.
pub struct NodeArgs {
    /// The configuration file.
    pub config: PathBuf,
    /// ROS parameter files, in order.
    pub params_files: Vec<PathBuf>,
    /// `name:=value` overrides, in order.
    pub params: Vec<String>,
    /// What followed `--ros-args`.
    pub ros_args: Vec<String>,
}

/// The configuration with the parameter files and overrides applied: the node name first (from
/// `-r __node:=`), then the files, then the `-p` overrides, as ROS applies them.
fn configure(args: &NodeArgs) -> Result<NodeConfig, String> {
    let mut cfg = read_config(&args.config).map_err(|e| e.to_string())?;
    let (mut files, mut overrides, mut node) = (args.params_files.clone(), args.params.clone(), None);
    let mut it = args.ros_args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or_else(|| format!("--ros-args: {a} needs a value"));
        match a.as_str() {
            "--params-file" => files.push(PathBuf::from(value()?)),
            "-p" | "--param" => overrides.push(value()?),
            "-r" | "--remap" => {
                let rule = value()?;
                let name =
                    rule.strip_prefix("__node:=").or_else(|| rule.strip_prefix("__name:=")).ok_or_else(
                        || format!("--ros-args: remapping `{rule}` is not supported (only __node:=NAME)"),
                    )?;
                node = Some(name.to_string());
            }
            "--ros-args" | "--" => {}
            other => {
                return Err(format!(
                    "--ros-args: `{other}` is not supported (--params-file, -p, -r __node:=)"
                ))
            }
        }
    }
    let apply = |cfg: &mut NodeConfig, changes: Vec<(String, _)>| {
        params::set(cfg, &changes, true).map_err(|e: ParamError| e.to_string())
    };
    if let Some(name) = node {
        apply(&mut cfg, vec![("node_name".to_string(), params::Value::String(name))])?;
    }
    for f in &files {
        let changes = params::read_params_file(f, &cfg.node_name).map_err(|e| e.to_string())?;
        apply(&mut cfg, changes).map_err(|e| format!("{}: {e}", f.display()))?;
    }
    let changes = overrides.iter().map(|o| params::parse_override(o)).collect::<Result<Vec<_>, _>>();
    apply(&mut cfg, changes.map_err(|e| e.to_string())?)?;
    Ok(cfg)
}

/// Runs the node; returns the exit code (2: bad configuration or parameters, 1: the node failed).
pub fn run(args: &NodeArgs) -> u8 {
    let cfg = match configure(args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    match run_node(&cfg) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("{e}");
            1
        }
    }
}
