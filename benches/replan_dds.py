#!/usr/bin/env python3
"""Replanning benchmark through DDS: the cases of `cargo bench --bench replan -- --cases-out FILE`
sent to the node from an independent client (Cyclone DDS's Python binding). Run confined:

    launch_scripts/netns.sh <interop venv python> benches/replan_dds.py --node target/release/gcs-planner --cases FILE

For each case the node plans the tour AS -> CS -> LB -> AS (config/iiwa.yaml with the Cyclone
service framing); the obstacle goes out as a moveit_msgs/CollisionObject `send_s` after the
tour's start (its header.stamp); then the script waits for a new trajectory on ~/trajectory and
the event on ~/status. Each trajectory received is checked here: clearance to the obstacle at
1 ms samples of the message (quintic Hermite between points) with `gcs-planner robot
clearance`, and the URDF limits at its points. Prints one line per case and one table with the
in-process rows of FILE beside the DDS ones.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "tests", "interop"))

from client import Client  # noqa: E402
import ros_types as T  # noqa: E402
import run_interop as R  # noqa: E402
from run_obstacles import dense, drain, status  # noqa: E402

MIN_DISTANCE = 0.02


def message(obj, op):
    """The CollisionObject of a scene-file obstacle ({name, shape, pose: {xyz}})."""
    shape = obj["shape"]
    if "box" in shape:
        prim = T.SolidPrimitive(type=T.BOX, dimensions=list(shape["box"]["size"]))
    elif "sphere" in shape:
        prim = T.SolidPrimitive(type=T.SPHERE, dimensions=[shape["sphere"]["radius"]])
    else:
        c = shape["cylinder"]
        prim = T.SolidPrimitive(type=T.CYLINDER, dimensions=[c["length"], c["radius"]])
    x, y, z = obj["pose"]["xyz"]
    return T.CollisionObject(header=T.Header(frame_id="base"), id=obj["name"],
                             pose=T.Pose(position=T.Point(x=x, y=y, z=z)),
                             primitives=[prim], primitive_poses=[T.Pose()], operation=op)


def clearance(node_bin, tmp, obj, traj):
    """Minimum distance (m) of the trajectory message to `obj`, at 1 ms samples."""
    scene = json.load(open(os.path.join(REPO, "config", "iiwa_scene.json")))
    scene["obstacles"], scene["allowed_collisions"] = [obj], []
    path, configs = os.path.join(tmp, "scene.json"), os.path.join(tmp, "configs.json")
    json.dump(scene, open(path, "w"))
    json.dump({"q": dense(traj)}, open(configs, "w"))
    out = subprocess.run([node_bin, "robot", "clearance", "--urdf", os.path.join(REPO, "urdf", "iiwa14.urdf"),
                          "--scene", path, "--configs", configs], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return json.loads(out.stdout)["min_scene_distance_m"]


def limit_ratio(traj):
    """The largest |v|/vmax or |a|/amax at the message's points (URDF limits)."""
    pts = traj.points
    return max([abs(v) / m for p in pts for v, m in zip(p.velocities, R.VMAX)]
               + [abs(a) / m for p in pts for a, m in zip(p.accelerations, R.AMAX)])


def wall(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def node_config(tmp):
    """config/iiwa.yaml with absolute paths and the Cyclone service framing."""
    text = open(os.path.join(REPO, "config", "iiwa.yaml")).read()
    for key in ["robot_description_file", "regions_file", "scene_file"]:
        text = re.sub(r"^(%s:\s*)(\S+)" % key,
                      lambda m: m.group(1) + os.path.normpath(os.path.join(REPO, "config", m.group(2))),
                      text, flags=re.M)
    text = re.sub(r"^service_mapping:.*$", "service_mapping: cyclone", text, flags=re.M)
    path = os.path.join(tmp, "node.yaml")
    open(path, "w").write(text)
    return path


def tour(client):
    goals = [R.goal(R.CS), R.goal(R.LB), R.goal(R.AS)]
    req = client.make_request(goals, start=R.AS, start_names=R.JOINTS, request_id="tour")
    req.goals = goals
    drain(client)
    r = client.call(req, timeout_s=120)
    pub = client.wait_trajectory(5.0)
    # A zero stamp means "starts when published", as the node takes it.
    start = time.time() if pub is None or wall(pub.header.stamp) == 0 else wall(pub.header.stamp)
    return r, pub, start


def run_case(client, args, tmp, case):
    """One case through DDS: its outcome as a dict like the in-process rows."""
    r, pub, t_start = tour(client)
    if r.error_code != T.SUCCESS or pub is None:
        return {"kind": "error", "why": "tour: %d %s" % (r.error_code, r.message)}
    t_end = R.secs(pub.points[-1].time_from_start)
    before = status(client, timeout=1.0) or {}
    delay = t_start + case["send_s"] - time.time()
    if delay > 0:
        time.sleep(delay)
    drain(client)
    obj = case["object"]
    sent, sent_wall = time.monotonic(), time.time()
    client.publish_collision_object(message(obj, T.ADD))
    wait = 10.0 if case["hit_s"] is not None or case["name"] == "fallen_bin" else 2.0
    traj = client.wait_trajectory(wait)
    latency = time.monotonic() - sent
    arrived = sent_wall + latency
    ev = status(client, lambda s: s.get("events", 0) > before.get("events", 0), timeout=1.0 if traj is None else 3.0)
    event = (ev or {}).get("event", "")
    out = {"latency_s": latency if traj is not None else float("nan"), "why": event}
    if traj is None:
        out["kind"] = "unsafe" if event.startswith("unsafe") else "clear"
    else:
        out["kind"] = "stopped" if "; stopped: plan" in event else "replanned"
        start = wall(traj.header.stamp)
        out["ahead_s"] = start - arrived
        out["clearance_m"] = clearance(args.node, tmp, obj, traj)
        out["limit_ratio"] = limit_ratio(traj)
        out["limits_ok"] = out["limit_ratio"] <= 1 + 1e-6
        if out["kind"] == "replanned":
            out["duration_ratio"] = (start - t_start + R.secs(traj.points[-1].time_from_start)) / t_end
    client.publish_collision_object(message(obj, T.REMOVE))
    status(client, lambda s: s.get("obstacles") == 0, timeout=5)
    time.sleep(0.1)
    return out


def median(v):
    return statistics.median(v) if v else float("nan")


def p95(v):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(0.95 * (len(v) - 1))))] if v else float("nan")


def table(rows):
    """rows: (path, case, outcome) -> one markdown table."""
    print("| set | path | cases | replanned | stopped | unsafe | no replan | closer than min_distance or over a limit, published "
          "| latency median | p95 | replans' latency median | published after its start "
          "| duration / unobstructed (median) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    sets = [("fallen bin", lambda c: c["name"] == "fallen_bin"),
            ("random, blocking", lambda c: c["name"] != "fallen_bin" and c["hit_s"] is not None),
            ("random, blocking nothing", lambda c: c["hit_s"] is None and c["name"] != "fallen_bin")]
    for name, pick in sets:
        for path in ["in process", "DDS"]:
            sel = [o for p, c, o in rows if p == path and pick(c)]
            if not sel:
                continue
            count = lambda k: sum(1 for o in sel if o.get("kind") == k)  # noqa: E731
            pub = [o for o in sel if o.get("kind") in ("replanned", "stopped")]
            close = sum(1 for o in pub if o.get("clearance_m", 1.0) < MIN_DISTANCE or not o.get("limits_ok", True))
            lat = [o["latency_s"] for o in pub]
            lat_replans = [o["latency_s"] for o in pub if o.get("kind") == "replanned"]
            late = sum(1 for o in pub if o.get("ahead_s", 1.0) < 0)
            dur = [o["duration_ratio"] for o in sel if o.get("kind") == "replanned" and "duration_ratio" in o]
            print("| %s | %s | %d | %d | %d | %d | %d | %d | %.3f s | %.3f s | %.3f s | %d | %.3f |" % (
                name, path, len(sel), count("replanned"), count("stopped"), count("unsafe"), count("clear"),
                close, median(lat), p95(lat), median(lat_replans), late, median(dur)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--cases", required=True, help="the file of `cargo bench --bench replan -- --cases-out`")
    args = ap.parse_args()
    data = json.load(open(args.cases))
    tmp = tempfile.mkdtemp(prefix="gcs-replan-dds-")
    client = Client()
    client.publish_urdf(open(os.path.join(REPO, "urdf", "iiwa14.urdf")).read())
    log_path = os.path.join(tmp, "node.log")
    node = R.start_node(args.node, node_config(tmp), log_path)
    rows = [("in process", c, {k: v for k, v in c["in_process"].items() if v is not None})
            for c in data["cases"] if "in_process" in c]
    try:
        st = status(client, lambda s: s.get("ready") and s.get("collision_model"), timeout=30)
        if st is None:
            print("the node did not become ready with a collision model in 30 s")
            return 1
        print("%-12s %6s %6s %10s %9s %9s %10s %6s %8s  event" % ("case", "send", "hit", "outcome", "latency",
                                                                  "ahead", "clear_m", "dur", "limits"))
        for case in data["cases"]:
            o = run_case(client, args, tmp, case)
            hit = "-" if case["hit_s"] is None else "%.2f" % case["hit_s"]
            print("%-12s %6.2f %6s %10s %8.3fs %8.3fs %10.4f %6.3f %8.5f  %s" % (
                case["name"], case["send_s"], hit, o["kind"], o.get("latency_s", float("nan")),
                o.get("ahead_s", float("nan")), o.get("clearance_m", float("nan")),
                o.get("duration_ratio", float("nan")), o.get("limit_ratio", float("nan")),
                o.get("why", "")[:160]), flush=True)
            rows.append(("DDS", case, o))
    finally:
        R.stop_node(node, log_path)
    print()
    table(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
