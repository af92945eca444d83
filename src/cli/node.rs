//! `gcs-planner node --config FILE`: the ROS 2 node.

use gcs_planner::ros::config::read_config;
use gcs_planner::ros::node::run_node;
use std::path::Path;

/// Runs the node; returns the exit code (2: bad configuration, 1: the node failed).
pub fn run(config: &Path) -> u8 {
    let cfg = match read_config(config) {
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
