#!/usr/bin/env python3
"""The node's obstacle handling from an independent DDS (Cyclone DDS's Python binding). Run
confined:

    launch_scripts/netns.sh <interop venv python> tests/interop/run_obstacles.py --node target/release/gcs-planner

A tour AS -> CS -> LB -> AS is planned on the bundled iiwa regions; a fallen bin the regions
don't know (thesis 4.3.2) arrives as a moveit_msgs/CollisionObject; a replanned trajectory must
arrive on /gcs_planner/trajectory that clears the bin by min_distance, checked here with the
robot model (`gcs-planner robot clearance`, the URDF, the gripper and the bin) at 1 ms samples
of the message (quintic Hermite between its points), and the URDF limits. Then: MOVE (far: no
replan; back: replan), REMOVE, malformed objects (each refused, nothing changes), and a flood
of updates while plan requests keep being answered. `--replans N` repeats the add/replan cycle
and prints the median latency from the obstacle message to the new trajectory message.
Prints "N passed, M failed".
"""
import argparse
import json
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
import run_interop as R  # noqa: E402  (shared checks and the milestones)

check = R.check
BIN_XYZ = (0.338, 0.353, 0.343)
BIN_SIZE = (0.2, 0.2, 0.1)
FAR = (2.0, 2.0, 0.5)
MIN_DISTANCE = 0.02


def pose(xyz):
    return T.Pose(position=T.Point(x=xyz[0], y=xyz[1], z=xyz[2]))


def box(oid, xyz, op=T.ADD, size=BIN_SIZE, frame="base"):
    return T.CollisionObject(
        header=T.Header(frame_id=frame), pose=pose(xyz), id=oid,
        primitives=[T.SolidPrimitive(type=T.BOX, dimensions=list(size))],
        primitive_poses=[T.Pose()], operation=op)


def hermite(p0, v0, a0, p1, v1, a1, h, s):
    """Quintic Hermite interpolation on [0, h] at s in [0, 1]."""
    s2, s3, s4, s5 = s * s, s ** 3, s ** 4, s ** 5
    h00 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h10 = s - 6 * s3 + 8 * s4 - 3 * s5
    h20 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h01 = 10 * s3 - 15 * s4 + 6 * s5
    h11 = -4 * s3 + 7 * s4 - 3 * s5
    h21 = 0.5 * s3 - s4 + 0.5 * s5
    return [h00 * a + h10 * h * b + h20 * h * h * c + h01 * d + h11 * h * e + h21 * h * h * f
            for a, b, c, d, e, f in zip(p0, v0, a0, p1, v1, a1)]


def dense(traj, dt=1e-3):
    out = []
    pts = traj.points
    for a, b in zip(pts, pts[1:]):
        h = R.secs(b.time_from_start) - R.secs(a.time_from_start)
        n = max(1, int(round(h / dt)))
        for k in range(n):
            out.append(hermite(a.positions, a.velocities, a.accelerations,
                               b.positions, b.velocities, b.accelerations, h, k / n))
    out.append(list(pts[-1].positions))
    return out


class Clearance:
    """The robot (URDF + the gripper of the bundled scene) and the bin, as an independent
    scene for `gcs-planner robot clearance`."""

    def __init__(self, node_bin, tmp):
        self.node_bin, self.tmp = node_bin, tmp
        scene = json.load(open(os.path.join(REPO, "config", "iiwa_scene.json")))
        scene["obstacles"] = [{"name": "bin", "shape": {"box": {"size": list(BIN_SIZE)}},
                               "pose": {"xyz": list(BIN_XYZ)}}]
        scene["allowed_collisions"] = []
        self.scene = os.path.join(tmp, "bin_scene.json")
        json.dump(scene, open(self.scene, "w"))

    def of(self, traj):
        configs = os.path.join(self.tmp, "configs.json")
        json.dump({"q": dense(traj)}, open(configs, "w"))
        out = subprocess.run([self.node_bin, "robot", "clearance", "--urdf",
                              os.path.join(REPO, "urdf", "iiwa14.urdf"), "--scene", self.scene,
                              "--configs", configs], capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(out.stderr)
        return json.loads(out.stdout)["min_scene_distance_m"]


def status(client, want=None, timeout=10.0):
    """The latest status (or the first for which want(status) holds)."""
    end, last = time.monotonic() + timeout, None
    while time.monotonic() < end:
        s = client.wait_status(0.5)
        if s:
            last = json.loads(s)
            if want is None or want(last):
                return last
    return None if want else last


def drain(client):
    while client.trajectory_reader.take(N=100):
        pass


def tour_plan(client, rid):
    goals = [R.goal(R.CS), R.goal(R.LB), R.goal(R.AS)]
    req = client.make_request(goals, start=R.AS, start_names=R.JOINTS, request_id=rid)
    req.goals = goals
    drain(client)
    r = client.call(req, timeout_s=120)
    pub = client.wait_trajectory(5.0)
    return r, pub


def check_moving(traj, goal, what):
    """A trajectory that starts moving: limits at every sample, times increasing, ends at
    `goal` at rest."""
    pts = traj.points
    if not check(what + ": has points", len(pts) >= 2, "%d points" % len(pts)):
        return
    ts = [R.secs(p.time_from_start) for p in pts]
    check(what + ": times increase", all(b > a for a, b in zip(ts, ts[1:])))
    d1 = max(abs(a - b) for a, b in zip(pts[-1].positions, goal))
    check(what + ": ends at the goal at rest", d1 < 1e-6 and max(abs(v) for v in pts[-1].velocities) < 1e-6,
          "%.1e" % d1)
    vr = max(abs(v) / m for p in pts for v, m in zip(p.velocities, R.VMAX))
    ar = max(abs(a) / m for p in pts for a, m in zip(p.accelerations, R.AMAX))
    check(what + ": URDF velocity and acceleration limits at every sample", vr <= 1 + 1e-6 and ar <= 1 + 1e-6,
          "worst |v|/vmax %.4f, |a|/amax %.4f" % (vr, ar))
    v0 = max(abs(v) for v in pts[0].velocities)
    check(what + ": starts moving (from the old trajectory's state)", v0 > 1e-3, "|v0| %.3f rad/s" % v0)


def replan_cycle(client, clear, obj, label, first=False):
    """Sends `obj`, waits for the replanned trajectory; returns the latency (s) or None."""
    drain(client)
    before = status(client, timeout=2.0) or {}
    t0 = time.monotonic()
    client.publish_collision_object(obj)
    traj = client.wait_trajectory(90.0)
    latency = time.monotonic() - t0
    if not check(label + ": a replanned trajectory arrives", traj is not None):
        return None
    ev = status(client, lambda s: s.get("events", 0) > before.get("events", 0)
                and s.get("event", "").startswith("replanned"), timeout=5.0)
    check(label + ": ~/status reports the replan", ev is not None, ev.get("event", "") if ev else "no event")
    if first:
        check_moving(traj, R.AS, label + " (replanned)")
    d = clear.of(traj)
    check(label + ": the replanned trajectory clears the bin by min_distance at 1 ms samples",
          d >= MIN_DISTANCE, "%.4f m" % d)
    return latency


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--replans", type=int, default=3, help="add/replan cycles for the latency median")
    ap.add_argument("--flood", type=int, default=1000)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="gcs-obstacles-")
    cfg = os.path.join(tmp, "node.yaml")
    with open(cfg, "w") as f:
        f.write("node_name: gcs_planner\nregions_file: %s\nscene_file: %s\ntrajectory_period_s: 0.01\n"
                "service_mapping: cyclone\n"
                "obstacles: {min_distance_m: %g, latency_s: 1.0, coalesce_s: 0.05, check_dt_s: 0.005}\n"
                % (os.path.join(REPO, "config", "iiwa_regions.json"),
                   os.path.join(REPO, "config", "iiwa_scene.json"), MIN_DISTANCE))
    client = Client()
    client.publish_urdf(open(os.path.join(REPO, "urdf", "iiwa14.urdf")).read())
    log_path = os.path.join(tmp, "node.log")
    node = R.start_node(args.node, cfg, log_path)
    try:
        run(client, node, args, Clearance(args.node, tmp))
    finally:
        text = R.stop_node(node, log_path)
        for why in ["pose: NaN is not a finite number", "dimensions[1]: -0.2 must be finite",
                    "primitives[0].type: 9 is not", "meshes[0]: 0 vertices", "unknown frame `camera`"]:
            check("the node logged the refusal: " + why, why in text)
        if any(not ok for _, ok in R.results):
            print("--- node log ---")
            print(text[-6000:])
    passed = sum(1 for _, ok in R.results if ok)
    print("%d passed, %d failed" % (passed, len(R.results) - passed))
    return 0 if passed == len(R.results) else 1


def run(client, node, args, clear):
    st = status(client, lambda s: s.get("ready") and s.get("collision_model"), timeout=20)
    check("ready with a collision model from /robot_description", st is not None)
    r, pub = tour_plan(client, "tour")
    check("tour: SUCCESS", r.error_code == T.SUCCESS, "%d %s" % (r.error_code, r.message))
    check("tour: published", pub is not None)

    # Add: a replan that clears the bin. The bin is sent at once: the tour reaches it 2.5 s
    # after its start, and the replan starts from the state latency_s (1 s) after receipt,
    # so slow checks before the ADD (on a loaded machine) could let the tour pass the bin.
    latencies = []
    lat = replan_cycle(client, clear, box("fallen_bin", BIN_XYZ), "ADD fallen bin", first=True)
    if lat is not None:
        latencies.append(lat)
    d0 = clear.of(r.trajectory)
    check("the bin blocks the tour planned without it (the test means something)", d0 < MIN_DISTANCE, "%.4f m" % d0)
    # More cycles for the latency median: remove, plan the tour again, add.
    for k in range(1, args.replans):
        client.publish_collision_object(box("fallen_bin", BIN_XYZ, op=T.REMOVE))
        status(client, lambda s: s.get("obstacles") == 0, timeout=5)
        tour_plan(client, "tour%d" % k)
        lat = replan_cycle(client, clear, box("fallen_bin", BIN_XYZ), "cycle %d" % k)
        if lat is not None:
            latencies.append(lat)
    if latencies:
        print("  replan latency, obstacle message -> new trajectory message: median %.3f s over %d (min %.3f, max %.3f)"
              % (statistics.median(latencies), len(latencies), min(latencies), max(latencies)))

    # MOVE far: the active plan stays; MOVE back after a fresh plan: replanned.
    client.publish_collision_object(box("fallen_bin", FAR, op=T.MOVE))
    st = status(client, lambda s: s.get("obstacles") == 1 and s.get("obstacle_updates", 0) >= 1, timeout=5)
    drain(client)
    r, _ = tour_plan(client, "tour-moved")
    check("with the bin moved away the tour plans", r.error_code == T.SUCCESS, r.message)
    check("MOVE back: replanned", replan_cycle(client, clear, box("fallen_bin", BIN_XYZ, op=T.MOVE), "MOVE back") is not None)
    client.publish_collision_object(box("fallen_bin", BIN_XYZ, op=T.REMOVE))
    st = status(client, lambda s: s.get("obstacles") == 0, timeout=5)
    check("REMOVE: no obstacles left", st is not None)

    # Malformed objects: refused, nothing changes, no new trajectory.
    before = status(client, timeout=2) or {}
    nan = box("bad", BIN_XYZ)
    nan.pose.position.x = float("nan")
    neg = box("bad", BIN_XYZ, size=(0.1, -0.2, 0.1))
    unknown = box("bad", BIN_XYZ)
    unknown.primitives[0].type = 9
    empty = box("bad", BIN_XYZ)
    empty.primitives, empty.primitive_poses = [], []
    empty.meshes, empty.mesh_poses = [T.Mesh()], [T.Pose()]
    frame = box("bad", BIN_XYZ, frame="camera")
    drain(client)
    for m in [nan, neg, unknown, empty, frame]:
        client.publish_collision_object(m)
    st = status(client, lambda s: s.get("obstacle_updates_refused", 0) >= before.get("obstacle_updates_refused", 0) + 5,
                timeout=10)
    check("five malformed objects refused", st is not None, json.dumps(st) if st else "no status")
    check("... and nothing changed (no obstacles, no trajectory)",
          st is not None and st.get("obstacles") == 0 and client.wait_trajectory(1.0) is None)

    # A flood of updates (far away, ADD/MOVE) while plan requests are served.
    before = status(client, timeout=2) or {}
    answered, t0 = [], time.monotonic()
    for k in range(args.flood):
        op = T.ADD if k == 0 else T.MOVE
        client.publish_collision_object(box("flood", (2.0 + 0.001 * (k % 100), 2.0, 0.5), op=op, size=(0.1, 0.1, 0.1)))
        if k % 250 == 125:
            r = client.call_plan([R.TS], start=R.AS, start_names=R.JOINTS, request_id="flood%d" % k, timeout_s=60)
            answered.append(r.error_code == T.SUCCESS)
        time.sleep(0.005)
    took = time.monotonic() - t0
    st = status(client, lambda s: s.get("obstacle_updates", 0) >= before.get("obstacle_updates", 0) + args.flood,
                timeout=20)
    check("flood: %d updates in %.1f s all applied" % (args.flood, took), st is not None,
          json.dumps(st) if st else "no status")
    checks = (st or {}).get("checks", 0) - before.get("checks", 0)
    check("flood: coalesced (%d checks for %d updates)" % (checks, args.flood), st is not None and checks < args.flood / 4)
    check("flood: plan requests answered during it", answered and all(answered), str(answered))
    check("the node is still running", node.poll() is None)


if __name__ == "__main__":
    sys.exit(main())
