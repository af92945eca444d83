//! The node against an independent DDS: Eclipse Cyclone DDS's Python binding speaking as rclpy
//! over rmw_cyclonedds would (`tests/interop/`), confined to loopback in a private network
//! namespace (`launch_scripts/netns.sh`). Needs `unshare -n` (root, as in CI) and PyPI for the
//! binding (`launch_scripts/install_interop_deps.sh`, idempotent); skips with a message when
//! namespaces are not permitted.

use std::path::PathBuf;
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The interop venv's python, or None (with the reason printed) when the test cannot run here.
fn setup() -> Option<String> {
    let can = Command::new("unshare").args(["-n", "true"]).status().map(|s| s.success()).unwrap_or(false);
    if !can {
        eprintln!("skipping: `unshare -n` is not permitted (DDS tests must run confined to loopback)");
        return None;
    }
    let out = Command::new(repo().join("launch_scripts/install_interop_deps.sh"))
        .output()
        .expect("install_interop_deps.sh runs");
    assert!(
        out.status.success(),
        "installing the interop dependencies failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    Some(stdout.lines().last().expect("the venv's python").trim().to_string())
}

fn confined(python: &str, args: &[&str]) -> (bool, String) {
    let out = Command::new(repo().join("launch_scripts/netns.sh"))
        .arg(python)
        .args(args)
        .current_dir(repo())
        .output()
        .expect("netns.sh runs");
    // Cyclone's complaints about other vendors' packets go to stderr; the verdict is on stdout.
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    (out.status.success(), text)
}

#[test]
fn the_node_serves_plans_to_an_independent_dds_client() {
    let Some(python) = setup() else { return };
    let node = env!("CARGO_BIN_EXE_gcs-planner");
    let (ok, text) = confined(&python, &["tests/interop/run_interop.py", "--node", node]);
    eprintln!("{text}");
    assert!(ok && text.contains(" passed, 0 failed"), "interop test failed (ok = {ok}):\n{text}");
}

#[test]
fn the_interop_client_matches_the_interfaces_and_framing() {
    let Some(python) = setup() else { return };
    let (ok, text) = confined(&python, &["tests/interop/selftest.py"]);
    eprintln!("{text}");
    assert!(ok && text.contains(" passed, 0 failed"), "client self-test failed:\n{text}");
}

#[test]
fn the_node_replans_around_collision_objects_from_an_independent_dds_client() {
    let Some(python) = setup() else { return };
    let node = env!("CARGO_BIN_EXE_gcs-planner");
    let (ok, text) = confined(&python, &["tests/interop/run_obstacles.py", "--node", node, "--replans", "2"]);
    eprintln!("{text}");
    assert!(ok && text.contains(" passed, 0 failed"), "obstacle interop test failed (ok = {ok}):\n{text}");
}
