"""The node from real rclpy over rmw_fastrtps_cpp (ROS 2 Jazzy's default middleware).

Run confined to loopback (launch_scripts/netns.sh) with the environment that
launch_scripts/install_ros.sh prints. Starts the node on the bundled config/iiwa.yaml, unchanged,
then:
  - plans AS -> CS and the tour AS -> TS -> CS -> LB -> RB -> AS, and checks each trajectory
    independently against the URDF: start and goals reached, times increasing, positions within
    the joint limits, velocities within the velocity limits (by finite differences too);
  - receives the same trajectory on /gcs_planner/trajectory, and RViz's DisplayTrajectory and
    markers, with a collision object sent from rclpy (rclpy_display.py);
  - sends a NaN goal and expects INVALID_GOAL_CONSTRAINTS (-16) with a message, and then that
    the node still serves;
  - has 20 fresh participants call at once after discovering the service, and expects every
    reply (rclpy_race.py);
  - calls MoveIt's GetMotionPlan on /plan_kinematic_path with a joint goal and a pose goal, and
    with unsupported fields (rclpy_moveit.py);
  - reads, describes and sets the node's parameters with rclpy's parameter client, and starts a
    second node with a ROS parameter file and -p overrides (rclpy_params.py);
  - runs examples/rclpy_plan.py (the README's example) and the demo client against it;
  - sends SIGTERM and expects the node to exit 0, log it, and log no ERROR line.
Prints one line per check and `N passed, M failed`; exits 1 on a failure.
"""
import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from gcs_planner_msgs.msg import JointGoal
from gcs_planner_msgs.srv import PlanTrajectory
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rclpy_display import check_displays, subscribe_displays  # noqa: E402
from rclpy_moveit import check_motion_plan  # noqa: E402
from rclpy_params import check_parameters, started_with_params  # noqa: E402
from rclpy_race import immediate_calls, nan_request  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NAMES = [f"iiwa_joint_{i}" for i in range(1, 8)]
results = []


def check(name, ok, detail=""):
    results.append(ok)
    print(f"{'PASS' if ok else 'FAIL'} {name}{': ' + detail if detail else ''}", flush=True)


def urdf_limits():
    """(lower, upper, velocity) of each joint, read from the URDF."""
    root = ET.parse(os.path.join(REPO, "urdf", "iiwa14.urdf")).getroot()
    limits = {}
    for joint in root.iter("joint"):
        lim = joint.find("limit")
        if lim is not None and joint.get("name") in NAMES:
            limits[joint.get("name")] = tuple(float(lim.get(k)) for k in ("lower", "upper", "velocity"))
    return [limits[n] for n in NAMES]


def t_of(p):
    return p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec


def check_trajectory(name, traj, start, goals, limits):
    pts = traj.points
    check(f"{name}: joint names", list(traj.joint_names) == NAMES, str(list(traj.joint_names)))
    check(f"{name}: points", len(pts) >= 2, f"{len(pts)} points")
    if len(pts) < 2:
        return
    times = [t_of(p) for p in pts]
    check(f"{name}: times increase", all(b > a for a, b in zip(times, times[1:])), f"T = {times[-1]:.3f} s")
    first = max(abs(a - b) for a, b in zip(pts[0].positions, start))
    check(f"{name}: starts at the start", first < 1e-6, f"{first:.2e} rad")
    last = max(abs(a - b) for a, b in zip(pts[-1].positions, goals[-1]))
    check(f"{name}: ends at the goal", last < 1e-6, f"{last:.2e} rad")
    for g in goals[:-1]:
        near = min(max(abs(a - b) for a, b in zip(p.positions, g)) for p in pts)
        check(f"{name}: passes a waypoint", near < 1e-3, f"closest sample {near:.2e} rad")
    eps = 1e-6
    bad_q = [(i, j) for i, p in enumerate(pts) for j, (lo, hi, _) in enumerate(limits)
             if not lo - eps <= p.positions[j] <= hi + eps]
    check(f"{name}: positions within joint limits", not bad_q, str(bad_q[:3]))
    worst_v = max(abs(p.velocities[j]) / limits[j][2] for p in pts for j in range(7))
    check(f"{name}: velocities within limits", worst_v <= 1 + 1e-6, f"worst {worst_v:.4f} of the limit")
    # Independently of the sampled velocities: finite differences of the positions.
    worst_fd = max(abs(b.positions[j] - a.positions[j]) / (t_of(b) - t_of(a)) / limits[j][2]
                   for a, b in zip(pts, pts[1:]) for j in range(7))
    check(f"{name}: finite-difference speeds within limits", worst_fd <= 1 + 1e-3, f"worst {worst_fd:.4f}")


def request(start, goals):
    """Start, joint names and goals; every other field left at its ROS default."""
    req = PlanTrajectory.Request()
    req.joint_names = NAMES
    req.start = JointState(name=NAMES, position=list(start))
    req.goals = [JointGoal(positions=list(g), stop=True) for g in goals]
    return req


def planner_defaults():
    """The `planner:` weights of config/iiwa.yaml, as written there."""
    text = open(os.path.join(REPO, "config", "iiwa.yaml")).read()
    section = text.split("\nplanner:", 1)[1]
    value = lambda key: float(re.search(rf"^\s+{key}:\s*([-0-9.e]+)", section, re.M).group(1))
    return value("time_weight"), value("path_length_weight"), value("smoothness_weight")


def call(node, client, req, timeout):
    fut = client.call_async(req)
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    return fut.result()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True, help="the gcs-planner binary")
    args = ap.parse_args()
    milestones = json.load(open(os.path.join(REPO, "tests", "data", "iiwa", "milestones.json")))
    q = {k: v["q"] for k, v in milestones["milestones_iris_seeds"].items()}
    limits = urdf_limits()
    with tempfile.TemporaryDirectory() as tmp:
        log = open(os.path.join(tmp, "node.log"), "w")
        env = dict(os.environ, RUST_LOG="warn,gcs_planner=info")
        bundled = os.path.join(REPO, "config", "iiwa.yaml")
        proc = subprocess.Popen([args.node, "node", "--config", bundled], stdout=log, stderr=log, env=env)
        try:
            rclpy.init()
            node = Node("gcs_planner_rclpy_test")
            client = node.create_client(PlanTrajectory, "/gcs_planner/plan")
            received = []
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)
            node.create_subscription(JointTrajectory, "/gcs_planner/trajectory", received.append, qos)
            displays = subscribe_displays(node)
            check("service visible", client.wait_for_service(timeout_sec=30.0))
            start, goal = q["AS"], q["CS"]
            r = call(node, client, request(start, [goal]), 60.0)
            check("AS -> CS answered", r is not None)
            if r is not None:
                check("AS -> CS solved", r.error_code == 1, f"{r.error_code}: {r.message}")
                check_trajectory("AS -> CS", r.trajectory, start, [goal], limits)
                deadline = time.time() + 10.0
                while not received and time.time() < deadline:
                    rclpy.spin_once(node, timeout_sec=0.1)
                same = bool(received) and [list(p.positions) for p in received[-1].points] == \
                    [list(p.positions) for p in r.trajectory.points]
                check("the trajectory topic carries the plan", same, f"{len(received)} message(s)")
                check_displays(check, node, displays, r, start)
            tour = [q[k] for k in ("TS", "CS", "LB", "RB", "AS")]
            r = call(node, client, request(start, tour), 90.0)
            check("tour answered", r is not None)
            if r is not None:
                check("tour solved", r.error_code == 1, f"{r.error_code}: {r.message}")
                check_trajectory("tour", r.trajectory, start, tour, limits)
            # Only goals set (start from /joint_states, every weight, scaling and time at its ROS
            # default): the same plan as with the node's defaults written out.
            js = node.create_publisher(JointState, "/joint_states", 10)
            only = PlanTrajectory.Request()
            only.goals = [JointGoal(positions=list(goal), stop=True)]
            for _ in range(20):
                js.publish(JointState(name=NAMES, position=list(start)))
                rclpy.spin_once(node, timeout_sec=0.05)
            bare = call(node, client, only, 60.0)
            full = request(start, [goal])
            full.time_weight, full.path_length_weight, full.smoothness_weight = planner_defaults()
            full.velocity_scaling = full.acceleration_scaling = 1.0
            written = call(node, client, full, 60.0)
            same = bare is not None and written is not None and bare.error_code == written.error_code == 1 \
                and abs(bare.cost - written.cost) <= 1e-9 * written.cost \
                and bare.duration == written.duration
            check("a request with only goals plans with the node's defaults", same,
                  "" if bare is None or written is None else
                  f"{bare.error_code}/{written.error_code}, cost {bare.cost:.6f} vs {written.cost:.6f}")
            nan_goal = list(goal)
            nan_goal[2] = math.nan
            r = call(node, client, request(start, [nan_goal]), 30.0)
            check("NaN goal refused", r is not None and r.error_code == -16 and bool(r.message),
                  "" if r is None else f"{r.error_code}: {r.message}")
            r = call(node, client, request(start, [goal]), 60.0)
            check("still serving after the refusal", r is not None and r.error_code == 1)
            # No lost replies: fresh clients that call at once after discovery.
            immediate_calls(check, nan_request(request, start, goal), PlanTrajectory)
            # MoveIt's planning service.
            check_motion_plan(check, node, lambda c, req: call(node, c, req, 60.0), start, goal, limits,
                              check_trajectory)
            # The node's configuration as ROS parameters.
            check_parameters(check, node, lambda req: call(node, client, req, 60.0), request, start, goal)
            started_with_params(check, node, args.node, bundled, env)
            # The README's example, as a user runs it.
            example = subprocess.run([sys.executable, os.path.join(REPO, "examples", "rclpy_plan.py")],
                                     capture_output=True, text=True, timeout=120)
            line = example.stdout.strip().splitlines()[-1:] or [example.stderr.strip()[-300:]]
            check("examples/rclpy_plan.py plans", example.returncode == 0 and line[0].startswith("error_code 1 "),
                  line[0])
            # The demo client (launch_scripts/demo.sh runs it), as a user runs it.
            demo = subprocess.run([sys.executable, os.path.join(REPO, "launch_scripts", "demo_tour.py")],
                                  capture_output=True, text=True, timeout=150)
            try:
                answer = json.loads(demo.stdout)
            except ValueError:
                answer = {"error_code": None, "message": demo.stderr.strip()[-300:]}
            check("launch_scripts/demo_tour.py plans the tour", answer["error_code"] == 1, answer["message"])
            # SIGTERM ends the node as Ctrl-C does.
            proc.send_signal(signal.SIGTERM)
            t0 = time.time()
            try:
                code = proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                code = None
            check("SIGTERM ends the node", code == 0, f"exit {code} after {time.time() - t0:.2f} s")
            log.flush()
            text = open(log.name).read()
            check("the node logs the SIGTERM", "SIGTERM: shutting down" in text)
            errors = [line for line in text.splitlines() if " ERROR " in line or "ERROR\x1b" in line]
            check("no ERROR line in the node's log", not errors, "; ".join(errors[:3])[-400:])
            node.destroy_node()
            rclpy.shutdown()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=10)
    failed = results.count(False)
    print(f"{len(results) - failed} passed, {failed} failed", flush=True)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
