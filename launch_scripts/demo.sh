#!/usr/bin/env bash
# The demo client: asks the running node (launch_scripts/run_node.sh, in the shared network
# namespace gcs_planner) for the five-goal tour of the iiwa's shelves-and-bins scene, from an
# independent DDS (Cyclone DDS's Python binding, as rclpy would), and prints the response.
# Usage: launch_scripts/demo.sh [--trajectory]   (waypoints are passed without stopping; the last is a stop)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
python="$("$here/launch_scripts/install_interop_deps.sh" | tail -n1)"
AS=6.419508211272042e-05,0.4719532635404484,-0.00014931824257976518,-0.6716734535552046,0.00018536819261431408,0.42616959925912756,1.570692151284395
TS=-0.0001550384571645123,0.39727258734959187,0.00021957610920813976,-1.3674755943179309,0.00024715284963914744,-0.1929518235991527,1.5704687938607644
CS=-0.00017598469465545993,0.6830279468036374,0.0002449957000754521,-1.647822929403075,2.0908713898641205e-05,-0.7590545349273856,1.5706262680253429
LB=1.332665621278444,0.7865931535552143,0.3623384325817236,-1.4916529057569243,-0.3192508799261576,0.9217324736477441,1.7911904059232397
RB=-1.3324623614633198,0.7866477608198901,-0.3626561851892869,-1.4916528087915655,0.3195340404911275,0.9217833227125202,1.350209001593693
J=iiwa_joint_1,iiwa_joint_2,iiwa_joint_3,iiwa_joint_4,iiwa_joint_5,iiwa_joint_6,iiwa_joint_7
export GCS_NETNS="${GCS_NETNS:-gcs_planner}"
exec "$here/launch_scripts/netns.sh" "$python" "$here/tests/interop/client.py" plan --start "$AS" --joint-names "$J" \
  --goal "$TS" --goal "$CS" --goal "$LB" --goal "$RB" --goal "$AS" --timeout 60 "$@"
