#!/usr/bin/env bash
# Starts the gcs-planner node on a configuration (default: the bundled iiwa), confined to loopback
# in the named network namespace gcs_planner (launch_scripts/netns.sh), after building it if
# needed. Ctrl-C stops it. launch_scripts/demo.sh, in another terminal, asks it for a plan.
# Usage: launch_scripts/run_node.sh [CONFIG.yaml]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
config="${1:-$here/config/iiwa.yaml}"
cargo build --release --quiet --manifest-path "$here/Cargo.toml"
export RUST_LOG="${RUST_LOG:-gcs_planner=info}"
# A named namespace, so that launch_scripts/demo.sh can reach the node from another terminal.
export GCS_NETNS="${GCS_NETNS:-gcs_planner}"
exec "$here/launch_scripts/netns.sh" "$here/target/release/gcs-planner" node --config "$config"
