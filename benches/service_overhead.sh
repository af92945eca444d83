#!/usr/bin/env bash
# Service overhead of the node over both service framings: round trip minus the node's own
# planning_time, from real rclpy over rmw_fastrtps_cpp (the bundled configuration) and from
# Cyclone DDS's Python binding framing as rmw_cyclonedds (service_mapping: cyclone). Prints a
# Markdown table. Runs confined (launch_scripts/netns.sh).
#   benches/service_overhead.sh [REJECTED=200] [PLANNED=10]
set -euo pipefail
cd "$(dirname "$0")/.."
REJECTED="${1:-200}" PLANNED="${2:-10}"
cargo build --release --quiet
CYCLONE_PY="$(launch_scripts/install_interop_deps.sh | tail -1)"
eval "$(launch_scripts/install_ros.sh)"
out=()
out+=("$(launch_scripts/netns.sh "$GCS_ROS_PYTHON" benches/service_overhead.py --client rclpy \
  --rejected "$REJECTED" --planned "$PLANNED")")
out+=("$(launch_scripts/netns.sh "$CYCLONE_PY" benches/service_overhead.py --client cyclone \
  --rejected "$REJECTED" --planned "$PLANNED")")
printf '%s\n' "${out[@]}" | python3 benches/service_overhead.py --table
