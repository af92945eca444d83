"""Service overhead of the node: round trip minus the node's own planning_time, from one client.

  --client rclpy    real rclpy over rmw_fastrtps_cpp (the bundled configuration)
  --client cyclone  Cyclone DDS's Python binding framing as rmw_cyclonedds (service_mapping: cyclone)

Starts the node, then times N requests answered without planning (a goal outside every region)
and M planned ones (AS -> TS); prints one JSON line: medians and p95 in ms. Run confined
(benches/service_overhead.sh does).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tests", "interop"))
NAMES = [f"iiwa_joint_{i}" for i in range(1, 8)]
SEEDS = json.load(open(os.path.join(REPO, "tests", "data", "iiwa", "milestones.json")))["milestones_iris_seeds"]
AS, TS = SEEDS["AS"]["q"], SEEDS["TS"]["q"]
OUTSIDE = [2.9] * 7


def p95(xs):
    return sorted(xs)[min(len(xs) - 1, int(0.95 * len(xs)))]


def rclpy_calls(n, m):
    import rclpy
    from gcs_planner_msgs.msg import JointGoal
    from gcs_planner_msgs.srv import PlanTrajectory
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    rclpy.init()
    node = Node("gcs_planner_overhead")
    client = node.create_client(PlanTrajectory, "/gcs_planner/plan")
    if not client.wait_for_service(timeout_sec=30):
        raise SystemExit("service not discovered")

    def call(goal):
        req = PlanTrajectory.Request()
        req.joint_names = NAMES
        req.start = JointState(name=NAMES, position=list(AS))
        req.goals = [JointGoal(positions=list(goal), stop=True)]
        t0 = time.monotonic()
        fut = client.call_async(req)
        rclpy.spin_until_future_complete(node, fut, timeout_sec=60)
        r = fut.result()
        return time.monotonic() - t0 - r.planning_time, r.error_code

    out = ([call(OUTSIDE) for _ in range(n)], [call(TS) for _ in range(m)])
    rclpy.shutdown()
    return out


def cyclone_calls(n, m):
    from client import Client
    c = Client()
    if not c.wait_for_service(30):
        raise SystemExit("service not discovered")

    def call(goal):
        t0 = time.monotonic()
        r = c.call_plan([goal], start=AS, start_names=NAMES, timeout_s=60)
        return time.monotonic() - t0 - r.planning_time, r.error_code

    out = ([call(OUTSIDE) for _ in range(n)], [call(TS) for _ in range(m)])
    c.close()
    return out


NAMES_OF = {"rclpy": "rclpy 7.1 over rmw_fastrtps_cpp (`enhanced`)",
            "cyclone": "Cyclone DDS binding as rmw_cyclonedds (`cyclone`)"}


def table(lines):
    """The Markdown table of this script's JSON lines."""
    print("| client | answered without planning: median / p95 ms (n) | planned: median / p95 ms (n) |")
    print("|---|---:|---:|")
    for line in lines:
        if not line.strip():
            continue
        r = json.loads(line)
        a, p = r["rejected"], r["planned"]
        print("| %s | %.2f / %.2f (%d) | %.2f / %.2f (%d) |" % (
            NAMES_OF[r["client"]], a["median_ms"], a["p95_ms"], a["n"], p["median_ms"], p["p95_ms"], p["n"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--client", choices=["rclpy", "cyclone"])
    ap.add_argument("--table", action="store_true", help="print the table of JSON lines read from stdin")
    ap.add_argument("--node", default=os.path.join(REPO, "target", "release", "gcs-planner"))
    ap.add_argument("--rejected", type=int, default=200)
    ap.add_argument("--planned", type=int, default=10)
    a = ap.parse_args()
    if a.table:
        return table(sys.stdin)
    if a.client is None:
        ap.error("--client or --table")
    args = [a.node, "node", "--config", os.path.join(REPO, "config", "iiwa.yaml")]
    if a.client == "cyclone":
        args += ["-p", "service_mapping:=cyclone"]
    with tempfile.TemporaryFile() as log:
        node = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT)
        try:
            rejected, planned = (rclpy_calls if a.client == "rclpy" else cyclone_calls)(a.rejected, a.planned)
        finally:
            node.terminate()
            node.wait(timeout=15)
    codes = sorted({c for _, c in rejected}), sorted({c for _, c in planned})
    ms = lambda xs: [1e3 * x for x, _ in xs]
    print(json.dumps({
        "client": a.client, "codes": codes,
        "rejected": {"n": len(rejected), "median_ms": statistics.median(ms(rejected)), "p95_ms": p95(ms(rejected))},
        "planned": {"n": len(planned), "median_ms": statistics.median(ms(planned)), "p95_ms": p95(ms(planned))},
    }))


if __name__ == "__main__":
    main()
