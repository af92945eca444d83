#!/usr/bin/env python3
"""End-to-end test of the gcs-planner node from an independent DDS (Eclipse Cyclone DDS's
Python binding, speaking as rclpy over rmw_cyclonedds would). Run confined:

    launch_scripts/netns.sh <interop venv python> tests/interop/run_interop.py --node target/release/gcs-planner

It publishes the iiwa URDF *before* the node starts (transient local), publishes joint states,
calls /gcs_planner/plan with 1 and 5 goals, checks the responses and the trajectory topic with
an independent check (ends, rest at stops, URDF velocity/acceleration limits at every sample),
sends malformed requests (each must get its error code while the node keeps serving), sends
concurrent requests, and measures the service overhead and the node's memory over 1,000
requests. Prints "N passed, M failed"; exits non-zero on any failure.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

from client import Client  # noqa: E402
import ros_types as T  # noqa: E402

JOINTS = ["iiwa_joint_%d" % i for i in range(1, 8)]
# The iiwa tour's milestones (AS, TS, CS, LB, RB), rad: IK solutions of the GCS paper's IRIS seed
# poses (tests/data/iiwa/milestones.json).
with open(os.path.join(REPO, "tests", "data", "iiwa", "milestones.json")) as _f:
    _SEEDS = json.load(_f)["milestones_iris_seeds"]
AS, TS, CS, LB, RB = (_SEEDS[k]["q"] for k in ("AS", "TS", "CS", "LB", "RB"))
VMAX = [1.4835298641951802, 1.4835298641951802, 1.7453292519943295, 1.3089969389957472,
        2.2689280275926285, 2.356194490192345, 2.356194490192345]
AMAX = [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72]

results = []


def check(name, ok, detail=""):
    results.append((name, bool(ok)))
    print("%s %s%s" % ("PASS" if ok else "FAIL", name, (": " + detail) if detail else ""), flush=True)
    return ok


def rss_kib(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return -1


def secs(d):
    return d.sec + d.nanosec * 1e-9


def check_trajectory(traj, start, goal, what):
    """Independent checks of a JointTrajectory message."""
    pts = traj.points
    if not check(what + ": has points", len(pts) >= 2, "%d points" % len(pts)):
        return
    check(what + ": joint names", list(traj.joint_names) == JOINTS)
    d0 = max(abs(a - b) for a, b in zip(pts[0].positions, start))
    d1 = max(abs(a - b) for a, b in zip(pts[-1].positions, goal))
    check(what + ": starts at the start and ends at the goal", d0 < 1e-6 and d1 < 1e-6, "%.1e, %.1e" % (d0, d1))
    rest = max(abs(v) for v in list(pts[0].velocities) + list(pts[-1].velocities))
    check(what + ": at rest at both ends", rest < 1e-6, "%.1e" % rest)
    ts = [secs(p.time_from_start) for p in pts]
    check(what + ": times increase", all(b > a for a, b in zip(ts, ts[1:])))
    vr = max(abs(v) / m for p in pts for v, m in zip(p.velocities, VMAX))
    ar = max(abs(a) / m for p in pts for a, m in zip(p.accelerations, AMAX))
    check(what + ": URDF velocity and acceleration limits at every sample", vr <= 1 + 1e-6 and ar <= 1 + 1e-6,
          "worst |v|/vmax %.4f, |a|/amax %.4f" % (vr, ar))
    # Positions agree with the integral of the sampled velocities and accelerations (the
    # Hermite rule, exact for cubics), a consistency check of the message without the planner.
    err = 0.0
    for a, b in zip(pts, pts[1:]):
        dt = secs(b.time_from_start) - secs(a.time_from_start)
        for j in range(7):
            step = 0.5 * dt * (a.velocities[j] + b.velocities[j]) + dt * dt / 12 * (a.accelerations[j] - b.accelerations[j])
            err = max(err, abs(b.positions[j] - a.positions[j] - step))
    check(what + ": positions match the integrated velocities and accelerations", err < 1e-4,
          "max %.1e rad per step" % err)


def start_node(binary, cfg, log_path):
    """Starts `binary node --config cfg`, logging to log_path."""
    log = open(log_path, "w")
    node = subprocess.Popen([binary, "node", "--config", cfg], stdout=log, stderr=subprocess.STDOUT,
                            env=dict(os.environ, RUST_LOG="gcs_planner=info"))
    node.log_file = log
    return node


def stop_node(node, log_path):
    """Stops the node; returns its log."""
    node.terminate()
    try:
        node.wait(5)
    except subprocess.TimeoutExpired:
        node.kill()
    node.log_file.close()
    return open(log_path).read()


def goal(q, stop=True):
    return T.JointGoal(positions=list(q), stop=stop)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True, help="the gcs-planner binary")
    ap.add_argument("--requests", type=int, default=1000, help="requests of the memory run")
    args = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="gcs-interop-")
    cfg = os.path.join(tmp, "node.yaml")
    with open(cfg, "w") as f:
        # No robot_description_file: the URDF must come over /robot_description.
        # The Cyclone binding speaks rmw_cyclonedds's service framing.
        f.write("node_name: gcs_planner\nregions_file: %s\ntrajectory_period_s: 0.01\nservice_mapping: cyclone\n"
                % os.path.join(REPO, "config", "iiwa_regions.json"))
    client = Client()
    with open(os.path.join(REPO, "urdf", "iiwa14.urdf")) as f:
        client.publish_urdf(f.read())
    log_path = os.path.join(tmp, "node.log")
    node = start_node(args.node, cfg, log_path)
    try:
        run(client, node)
    finally:
        text = stop_node(node, log_path)
        check("the node logged the wrong-CDR requests as unreadable", text.count("unreadable request") >= 3,
              "%d logged" % text.count("unreadable request"))
        failed = [n for n, ok in results if not ok]
        if failed:
            print("--- node log ---")
            print(open(os.path.join(tmp, "node.log")).read()[-4000:])
    passed = sum(1 for _, ok in results if ok)
    print("%d passed, %d failed" % (passed, len(results) - passed))
    return 0 if passed == len(results) else 1


def run(client, node):
    # The node reports ready once it has the URDF that was published before it started.
    ready, status = False, None
    end = time.monotonic() + 20
    while time.monotonic() < end and not ready:
        s = client.wait_status(1.0)
        if s:
            status = s
            ready = json.loads(s).get("ready", False)
    check("the URDF published before the node started reaches it (transient local)", ready, status or "no status")

    # The start comes from /joint_states (with a joint the robot does not have).
    for _ in range(5):
        client.publish_joint_states(JOINTS + ["gripper_joint"], AS + [0.01])
        time.sleep(0.05)
    t0 = time.monotonic()
    r = client.call_plan([TS], request_id="one", timeout_s=60)
    rtt = time.monotonic() - t0
    check("one goal: SUCCESS", r.error_code == T.SUCCESS, "%d %s" % (r.error_code, r.message))
    check("one goal: request id echoed", r.request_id == "one")
    check("one goal: exact trajectory has segments", len(r.bezier.segments) >= 1 and len(r.region_path) >= 1,
          "%d segments, path %s" % (len(r.bezier.segments), list(r.region_path)))
    check_trajectory(r.trajectory, AS, TS, "one goal (response)")
    published = client.wait_trajectory(5.0)
    check("one goal: the trajectory is published on /gcs_planner/trajectory", published is not None
          and len(published.points) == len(r.trajectory.points))
    print("  one goal: duration %.3f s, cost %.4f, solve %.3f s, round trip %.3f s"
          % (secs(r.duration), r.cost, r.planning_time, rtt))

    tour = [goal(TS), goal(CS), goal(LB), goal(RB), goal(AS)]
    req = client.make_request(tour, start=AS, start_names=JOINTS, request_id="tour")
    req.goals = tour
    t0 = time.monotonic()
    r = client.call(req, timeout_s=120)
    rtt = time.monotonic() - t0
    check("five goals: SUCCESS", r.error_code == T.SUCCESS, "%d %s" % (r.error_code, r.message))
    check("five goals: cost at or below Drake + SNOPT's 23.355", 0 < r.cost <= 23.355, "%.4f" % r.cost)
    check_trajectory(r.trajectory, AS, AS, "five goals")
    # Stops at every waypoint: a sample exactly there, at rest.
    for name, q in [("TS", TS), ("CS", CS), ("LB", LB), ("RB", RB)]:
        at = [p for p in r.trajectory.points if max(abs(a - b) for a, b in zip(p.positions, q)) < 1e-6]
        check("five goals: a sample exactly at %s, at rest" % name,
              bool(at) and max(abs(v) for v in at[0].velocities) < 1e-6)
    print("  five goals: duration %.3f s, cost %.4f, solve %.3f s, round trip %.3f s"
          % (secs(r.duration), r.cost, r.planning_time, rtt))

    # Malformed requests: each gets its code; the node keeps serving.
    bad = [
        ("NaN in a goal", [goal(TS[:6] + [float("nan")])], {}, T.INVALID_GOAL_CONSTRAINTS),
        ("mismatched goal length", [goal(TS[:5])], {}, T.INVALID_GOAL_CONSTRAINTS),
        ("empty goals", [], {}, T.INVALID_GOAL_CONSTRAINTS),
        ("unknown joint names", [goal(TS)], {"joint_names": JOINTS[:6] + ["elbow"]}, T.INVALID_GOAL_CONSTRAINTS),
        ("a goal outside every region", [goal([2.9] * 7)], {}, T.GOAL_STATE_INVALID),
        ("a start outside every region", [goal(TS)], {"start": [2.9] * 7, "start_names": JOINTS},
         T.START_STATE_INVALID),
        ("a start with NaN", [goal(TS)], {"start": AS[:6] + [float("nan")], "start_names": JOINTS},
         T.INVALID_ROBOT_STATE),
    ]
    for name, goals, kw, code in bad:
        req = client.make_request([], request_id=name, **kw)
        req.goals = goals
        r = client.call(req, timeout_s=30)
        check("rejected: %s (code %d)" % (name, code), r.error_code == code, "%d %s" % (r.error_code, r.message))
    r = client.call_plan([TS], request_id="after", timeout_s=60)
    check("still serving after the malformed requests", r.error_code == T.SUCCESS, r.message)

    # A URDF that does not parse: logged and reported on ~/status; the robot is kept.
    client.publish_urdf("<robot name='broken'><joint")
    seen = None
    end = time.monotonic() + 10
    while time.monotonic() < end:
        st = client.wait_status(1.0)
        if st and "robot_description" in json.loads(st).get("last_error", ""):
            seen = json.loads(st)
            break
    check("a URDF that does not parse is reported on ~/status and ignored",
          seen is not None and seen.get("ready"), json.dumps(seen) if seen else "no such status")
    r = client.call_plan([TS], start=AS, start_names=JOINTS, request_id="after-urdf", timeout_s=60)
    check("still planning with the previous robot after the bad URDF", r.error_code == T.SUCCESS, r.message)

    # A request whose CDR is not a PlanTrajectory request (a shorter type under the same type
    # name, from another participant): the node cannot read it, logs it, and keeps serving.
    from dataclasses import dataclass
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.topic import Topic
    from cyclonedds.pub import DataWriter
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl.types import uint64, int64, uint32

    @dataclass
    class Garbage(IdlStruct, typename="gcs_planner_msgs::srv::dds_::PlanTrajectory_Request_"):
        guid: uint64 = 0
        seq: int64 = 0
        junk: uint32 = 0xFFFFFFFF

    dp2 = DomainParticipant(client.domain_id)
    w = DataWriter(dp2, Topic(dp2, "rq/gcs_planner/planRequest", Garbage), client.request_writer.get_qos())
    time.sleep(0.5)
    for k in range(3):
        w.write(Garbage(guid=1, seq=1000 + k))
    time.sleep(0.3)
    r = client.call_plan([TS], start=AS, start_names=JOINTS, request_id="after-garbage", timeout_s=60)
    check("still serving after requests with wrong CDR", r.error_code == T.SUCCESS and node.poll() is None, r.message)

    # Concurrent requests: sent together, each answered.
    seqs = {}
    for k, q in enumerate([TS, CS, AS]):
        req = client.make_request([q], start=AS if k == 2 else TS, start_names=JOINTS, request_id="c%d" % k)
        seqs["c%d" % k] = client.send_request(req)
    answers = {}
    end = time.monotonic() + 120
    by_seq = {s: k for k, s in seqs.items()}
    while len(answers) < len(seqs) and time.monotonic() < end:
        for a in client.reply_reader.take(N=16):
            if getattr(a, "guid", None) == client.guid and a.seq in by_seq:
                answers[by_seq[a.seq]] = a
        time.sleep(0.005)
    ok = all(a.request_id == k for k, a in answers.items())
    codes = {k: a.error_code for k, a in answers.items()}
    check("three concurrent requests are each answered", ok and len(answers) == 3, str(codes))

    # Service overhead: round trip minus solve time, on requests the node answers without
    # planning (a goal outside every region), median over 100.
    over = []
    for k in range(100):
        t0 = time.monotonic()
        r = client.call_plan([[2.9] * 7], request_id="o%d" % k, timeout_s=10)
        over.append(time.monotonic() - t0 - r.planning_time)
    med = statistics.median(over) * 1e3
    # A measurement, not a pass/fail check (timings belong to benchmarks; target ≤ 5 ms).
    print("  service round trip minus solve time, median of 100 rejected requests: %.2f ms" % med)
    # And on planned requests (5 calls).
    planned = []
    for k in range(5):
        t0 = time.monotonic()
        r = client.call_plan([TS], start=AS, start_names=JOINTS, request_id="p%d" % k, timeout_s=60)
        planned.append(time.monotonic() - t0 - r.planning_time)
    print("  planned requests: round trip minus solve time, median of 5: %.2f ms" % (statistics.median(planned) * 1e3))

    # Memory over many requests.
    before = rss_kib(node.pid)
    for k in range(client_requests()):
        client.call_plan([[2.9] * 7], request_id="m%d" % k, timeout_s=10)
    after = rss_kib(node.pid)
    check("%d requests in a row: RSS stable (grows < 10 MiB)" % client_requests(), after - before < 10 * 1024,
          "RSS %d KiB -> %d KiB" % (before, after))
    check("the node is still running", node.poll() is None)


_REQUESTS = [1000]


def client_requests():
    return _REQUESTS[0]


if __name__ == "__main__":
    a = [x for x in sys.argv]
    if "--requests" in a:
        _REQUESTS[0] = int(a[a.index("--requests") + 1])
    sys.exit(main())
