#!/usr/bin/env bash
# Replanning benchmark, one command: the in-process run (cargo bench --bench replan) writes its
# cases and outcomes, then the same cases go to the node through DDS from an independent client
# (benches/replan_dds.py, confined with launch_scripts/netns.sh); one table of both.
#   benches/replan.sh [BLOCKING=50] [FREE=10] [SEED=7]
set -euo pipefail
cd "$(dirname "$0")/.."
BLOCKING="${1:-50}" FREE="${2:-10}" SEED="${3:-7}"
CASES="$(mktemp -t replan-cases.XXXXXX.json)"
cargo build --release --quiet
cargo bench --quiet --bench replan -- --blocking "$BLOCKING" --free "$FREE" --seed "$SEED" --cases-out "$CASES"
PY="$(launch_scripts/install_interop_deps.sh | tail -1)"
echo
echo "through DDS:"
launch_scripts/netns.sh "$PY" benches/replan_dds.py --node target/release/gcs-planner --cases "$CASES" 2>/dev/null
