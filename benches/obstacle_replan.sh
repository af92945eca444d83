#!/usr/bin/env bash
# Replan latency of the node on the thesis's fallen-bin case (4.3.2), measured from an
# independent DDS client: REPLANS cycles of (plan the tour AS -> CS -> LB -> AS, add the bin as a
# moveit_msgs/CollisionObject, wait for the replanned trajectory), median printed, every
# replanned trajectory's clearance checked. Runs confined (launch_scripts/netns.sh).
#   benches/obstacle_replan.sh [REPLANS=20]
set -euo pipefail
cd "$(dirname "$0")/.."
REPLANS="${1:-20}"
cargo build --release --quiet
PY="$(launch_scripts/install_interop_deps.sh | tail -1)"
launch_scripts/netns.sh "$PY" tests/interop/run_obstacles.py --node target/release/gcs-planner \
    --replans "$REPLANS" 2>/dev/null
