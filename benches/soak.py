"""Soak of the node from real rclpy: plan requests and collision-object updates for MINUTES,
with the node's RSS, the requests' latency and the unanswered ones reported every minute, and
the node's log counted (ERROR lines, RustDDS's `PollEventSender.send … os error 11` lines).
Ends with SIGTERM and counts the ERROR lines of the shutdown. Run confined
(benches/soak.sh does).

  --minutes M    duration (default 10)
  --rate R       plan requests a second (default 2): AS -> CS and back, each checked
  --updates U    collision-object updates a minute (default 1000): a box MOVEd about, away
                 from the robot's path
"""
import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import rclpy
from geometry_msgs.msg import Pose
from gcs_planner_msgs.msg import JointGoal
from gcs_planner_msgs.srv import PlanTrajectory
from moveit_msgs.msg import CollisionObject
from rclpy.node import Node
from sensor_msgs.msg import JointState
from shape_msgs.msg import SolidPrimitive

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAMES = [f"iiwa_joint_{i}" for i in range(1, 8)]
SEEDS = json.load(open(os.path.join(REPO, "tests", "data", "iiwa", "milestones.json")))["milestones_iris_seeds"]
AS, CS = SEEDS["AS"]["q"], SEEDS["CS"]["q"]


def rss_mib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def obstacle(k):
    """A 10 cm box circling far behind the robot (x < -0.6 m), so no plan is blocked."""
    o = CollisionObject()
    o.header.frame_id = "base"
    o.id = "soak_box"
    o.operation = CollisionObject.ADD if k == 0 else CollisionObject.MOVE
    p = Pose()
    a = 2 * math.pi * (k % 360) / 360
    p.position.x, p.position.y, p.position.z = -0.9 + 0.1 * math.cos(a), 0.1 * math.sin(a), 0.5
    o.pose = p
    if k == 0:
        o.primitives = [SolidPrimitive(type=SolidPrimitive.BOX, dimensions=[0.1, 0.1, 0.1])]
        o.primitive_poses = [Pose()]
    return o


def request(k):
    req = PlanTrajectory.Request()
    req.request_id = f"soak-{k}"
    a, b = (AS, CS) if k % 2 == 0 else (CS, AS)
    req.joint_names = NAMES
    req.start = JointState(name=NAMES, position=list(a))
    req.goals = [JointGoal(positions=list(b), stop=True)]
    return req, b


def count(path, needle):
    with open(path, errors="replace") as f:
        return sum(needle in line for line in f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", default=os.path.join(REPO, "target", "release", "gcs-planner"))
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=2.0)
    ap.add_argument("--updates", type=float, default=1000.0)
    ap.add_argument("--timeout", type=float, default=30.0, help="a request unanswered after this is counted (s)")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="gcs-soak-")
    log_path = os.path.join(tmp, "node.log")
    log = open(log_path, "w")
    env = dict(os.environ, RUST_LOG=os.environ.get("RUST_LOG", "info"))
    node_proc = subprocess.Popen([a.node, "node", "--config", os.path.join(REPO, "config", "iiwa.yaml")],
                                 stdout=log, stderr=subprocess.STDOUT, env=env)
    rclpy.init()
    node = Node("gcs_planner_soak")
    client = node.create_client(PlanTrajectory, "/gcs_planner/plan")
    objects = node.create_publisher(CollisionObject, "/collision_object", 100)
    if not client.wait_for_service(timeout_sec=30):
        raise SystemExit("service not discovered")
    pending = {}  # k -> (future, sent_at, goal)
    rows, minute = [], []
    unanswered = bad = sent = 0
    t0 = time.monotonic()
    next_req = next_obj = t0
    k_req = k_obj = 0
    minute_end = t0 + 60.0
    end = t0 + 60.0 * a.minutes
    while True:
        now = time.monotonic()
        if now >= next_req and now < end:
            req, goal = request(k_req)
            pending[k_req] = (client.call_async(req), now, goal)
            k_req += 1
            sent += 1
            next_req += 1.0 / a.rate
        if now >= next_obj and now < end:
            objects.publish(obstacle(k_obj))
            k_obj += 1
            next_obj += 60.0 / a.updates
        rclpy.spin_once(node, timeout_sec=0.002)
        for k, (fut, at, goal) in list(pending.items()):
            if fut.done():
                r = fut.result()
                minute.append(time.monotonic() - at)
                last = r.trajectory.points[-1].positions if r.trajectory.points else []
                if r.error_code != 1 or not last or max(abs(x - y) for x, y in zip(last, goal)) > 1e-6:
                    bad += 1
                del pending[k]
            elif time.monotonic() - at > a.timeout:
                unanswered += 1
                del pending[k]
        if now >= minute_end:
            rows.append({
                "minute": len(rows) + 1, "rss_mib": rss_mib(node_proc.pid), "answered": len(minute),
                "median_s": statistics.median(minute) if minute else float("nan"),
                "p95_s": sorted(minute)[int(0.95 * (len(minute) - 1))] if minute else float("nan"),
                "unanswered": unanswered, "wrong": bad, "updates": k_obj,
            })
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
            minute = []
            minute_end += 60.0
        if now >= end and not pending:
            break
        if now >= end + a.timeout:
            unanswered += len(pending)
            break
    log.flush()
    eagain = count(log_path, "Resource temporarily unavailable")
    errors_running = count(log_path, "ERROR")
    node_proc.send_signal(signal.SIGTERM)
    try:
        code = node_proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        node_proc.kill()
        code = None
    log.close()
    errors_total = count(log_path, "ERROR")
    lines = count(log_path, "")
    print("| minute | node RSS MiB | answered | median s | p95 s | unanswered (total) | wrong (total) | object updates (total) |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print("| %d | %.1f | %d | %.3f | %.3f | %d | %d | %d |" % (
            r["minute"], r["rss_mib"], r["answered"], r["median_s"], r["p95_s"], r["unanswered"], r["wrong"], r["updates"]))
    print()
    print(f"{sent} requests sent, {unanswered} unanswered, {bad} wrong; {k_obj} object updates; "
          f"log: {lines} lines, {eagain} `os error 11` lines, {errors_running} ERROR lines while running, "
          f"{errors_total - errors_running} on SIGTERM; exit {code}; log in {log_path}")
    rclpy.shutdown()


if __name__ == "__main__":
    main()
