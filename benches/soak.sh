#!/usr/bin/env bash
# Soak of the node from real rclpy over rmw_fastrtps_cpp: plan requests and collision-object
# updates for MINUTES, RSS, latency and unanswered requests every minute, and the log's ERROR
# and `os error 11` lines (benches/soak.py). Runs confined (launch_scripts/netns.sh).
#   benches/soak.sh [MINUTES=10] [REQUESTS_PER_S=2] [UPDATES_PER_MIN=1000]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
eval "$(launch_scripts/install_ros.sh)"
launch_scripts/netns.sh "$GCS_ROS_PYTHON" benches/soak.py --minutes "${1:-10}" --rate "${2:-2}" \
  --updates "${3:-1000}"
