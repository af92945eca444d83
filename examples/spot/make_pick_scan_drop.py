#!/usr/bin/env python3
"""Writes examples/spot/pick_scan_drop.yaml: Spot's pick, scan and drop task (thesis 4.4.1) over
the regions of config/spot_regions.json, in the problem format 1 with a `robot` section.

Usage: python3 examples/spot/make_pick_scan_drop.py [--regions F] [--out F] [--binary B]

The stages: start -> C1 -> grasping -> lifting -> C2 -> scanning -> C3 -> dropoff -> goal.
- grasping has the grasp box (the grasp within 0.01 m or rad, the gripper open to closed), checked
  free by sampling; lifting, scanning and dropoff have the regions that hold their place's
  configurations (the grasp closed, the scan, pre-drop and the goal), cut to a box about the place
  (0.05-0.3 m or rad, the gripper free); C1, C2 and C3 have all the regions;
- every stage: at least 0.1 s long (grasping 1 s: the gripper closes at 5 rad/s^2; lifting
  0.5 s), and the robot at least 1 cm from the scene at the samples;
- grasping: the tool at the grasp pose at s = 0 and s = 1; the robot arrives at rest (q' = q'' = 0)
  with the gripper open (f1x <= -0.7) and leaves it closed (f1x = 0);
- lifting, C2, scanning, C3: the gripper stays closed (its velocity bound is 0); lifting ends
  with the tool 5 cm above the grasp (its position: the orientation is free there);
- scanning: the tool inside the scan station at s = 0, 0.5 and 1, at a tenth of the limits;
- C3 -> dropoff through S_pre-drop (near the pre-drop configuration, gripper closed); dropoff keeps
  the tool above the right bin while the gripper opens, and ends at rest at the goal.
Limits (none in the URDF for the base, none anywhere for accelerations): base 1 m/s, 1 rad/s,
1 m/s^2, 1 rad/s^2; arm 10 rad/s (the URDF's) and 5 rad/s^2; gripper 10 rad/s, 5 rad/s^2.
"""
import argparse
import json
import os
import subprocess
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
URDF = os.path.join(REPO, "urdf", "spot", "spot_arm_planar_primitive.urdf")
SCENE = os.path.join(REPO, "config", "spot_scene.json")
N = 10
F1X = 9
NAMED = {
    "start": [0, 0, 0, 0, -0.9, 1.8, 0, -0.9, 0, 0.0],
    "grasp": [1.099776, 0.19303, 1.570802, 2.8e-05, -1.400215, 1.463944, -1e-06, -0.072457, 1e-06, -0.8],
    "scan": [1.701276, 8.1e-05, 5.7e-05, -6e-06, -1.263388, 1.618441, 0.00014, -0.363782, 6.8e-05, 0.0],
    "pre_drop": [2.01081, -0.145206, -1.308581, 0.0, -1.214363, 2.000996, 4e-06, 0.775436, 0.0, 0.0],
}
# The grasp box: the arm and base within 0.01 (m, rad) of the grasp, the gripper anywhere from
# open (-0.85) to closed (0). The IRIS regions at the grasp hold the gripper over slices of
# 0.1-0.4 rad only, so none holds it closing there.
GRASP_REACH = 0.01
JOINTS = ["base_planar/x", "base_planar/y", "base_planar/yaw", "arm_sh0", "arm_sh1", "arm_el0",
          "arm_el1", "arm_wr0", "arm_wr1", "arm_f1x"]
VEL = [1.0, 1.0, 1.0] + [10.0] * 6 + [10.0]
ACC = [1.0, 1.0, 1.0] + [5.0] * 6 + [5.0]


def tool_pose(binary, q):
    out = subprocess.check_output([binary, "robot", "check", "--urdf", URDF, "--scene", SCENE,
                                   "--q=" + ",".join(repr(v) for v in q)], text=True)
    d = json.loads(out)
    return d["frames"]["tool"]["xyz"], d["link_poses"]["arm_link_wr1"]["R"]


def bounds(vel, scale=1.0, gripper_still=False):
    ub = [v * scale for v in vel]
    if gripper_still:
        ub[F1X] = 0.0
    return {"lb": [-v for v in ub], "ub": ub}


def limits(scale=1.0, gripper_still=False):
    acc = [a * scale for a in ACC]
    return {"velocity_bounds": bounds(VEL, scale, gripper_still),
            "derivative_bounds": [{"order": 2, "lb": [-a for a in acc], "ub": acc}]}


def contains(region, q, tol=1e-9):
    return all(sum(a * x for a, x in zip(row, q)) <= b + tol for row, b in zip(region["A"], region["b"]))


def check_free(binary, box):
    """Refuses a box region in which fresh samples collide (gcs-planner regions check)."""
    a = [row(i, 1.0) for i in range(N)] + [row(i, -1.0) for i in range(N)]
    b = box["ub"] + [-v for v in box["lb"]]
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump({"description": "the grasp box", "dimension": N, "joint_order": JOINTS,
                   "regions": [{"name": "grasp_box", "A": a, "b": b, "num_halfspaces": len(b)}]}, f)
    out = subprocess.run([binary, "regions", "check", f.name, "--urdf", URDF, "--scene", SCENE,
                          "--samples", "2000", "--coverage-samples", "100"],
                         capture_output=True, text=True)
    os.unlink(f.name)
    print(out.stdout.strip())
    if out.returncode != 0 or "grasp_box" not in out.stdout:
        raise SystemExit(f"regions check failed: {out.stderr.strip()}")


def around(region, centre, reach):
    """`region` cut to the box of half-width `reach` about `centre` (the gripper left free)."""
    a, b = list(region["A"]), list(region["b"])
    for i in range(F1X):
        a += [row(i, 1.0), row(i, -1.0)]
        b += [centre[i] + reach, reach - centre[i]]
    return {"A": a, "b": b}


def gripper(q, f1x):
    """`q` with the gripper at f1x."""
    return q[:F1X] + [f1x]


def row(i, sign):
    r = [0.0] * N
    r[i] = sign
    return r


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--regions", default=os.path.join(REPO, "config", "spot_regions.json"))
    a.add_argument("--out", default=os.path.join(HERE, "pick_scan_drop.yaml"))
    a.add_argument("--binary", default=os.path.join(REPO, "target", "release", "gcs-planner"))
    args = a.parse_args()
    regions = [{"A": r["A"], "b": r["b"]} for r in json.load(open(args.regions))["regions"]]
    grasp_p, grasp_r = tool_pose(args.binary, NAMED["grasp"])
    g = NAMED["grasp"]
    grasp_box = {"lb": [v - GRASP_REACH for v in g[:F1X]] + [-0.85], "ub": [v + GRASP_REACH for v in g[:F1X]] + [0.0]}
    check_free(args.binary, grasp_box)
    lift_p = [grasp_p[0], grasp_p[1], grasp_p[2] + 0.05]
    goal = NAMED["pre_drop"][:F1X] + [-0.8]
    closed = {"A": [row(F1X, 1.0), row(F1X, -1.0)], "b": [0.0, 0.0]}
    opened = {"A": [row(F1X, 1.0)], "b": [-0.7]}
    near_pre_drop = {"lb": [v - 0.15 for v in NAMED["pre_drop"][:F1X]] + [0.0],
                     "ub": [v + 0.15 for v in NAMED["pre_drop"][:F1X]] + [0.0]}

    def stage(name, scale=1.0, gripper_still=False, near=None, reach=None):
        # A stage at one place (the grasp, the scan, the drop) has the regions that hold one of
        # that place's configurations `near`, cut to within `reach` (m, rad) of the first of them
        # on every coordinate but the gripper: the convex restriction then starts close to the
        # place's task-space constraints. A transit stage has all the regions.
        if near is None:
            return {"name": name, "order": 5, "regions": regions, **limits(scale, gripper_still)}
        rs = [around(r, near[0], reach) for r in regions if any(contains(r, q) for q in near)]
        if not rs:
            raise SystemExit(f"{name}: no region holds any of {near}")
        return {"name": name, "order": 5, "regions": rs, **limits(scale, gripper_still)}

    def pose(subgraph, s, p, tol=0.0005, orientation=True):
        t = {"subgraph": subgraph, "frame": "tool", "s": s, "position": {"point": p, "tolerance": tol}}
        if orientation:
            t["orientation"] = {"R": grasp_r, "tolerance": 0.001}
        return t

    def inside(subgraph, s, lb, ub):
        return {"subgraph": subgraph, "frame": "tool", "s": s, "position": {"lb": lb, "ub": ub}}

    problem = {
        "format": "gcs-planner/problem@1",
        "dimension": N,
        "defaults": {"costs": {"time": 1.0, "path_length": 1.0}, "continuity_order": 2,
                     "h_min": 0.1, "h_max": 10.0},
        "subgraphs": [
            {"name": "start", "order": 0, "regions": [{"point": NAMED["start"]}]},
            stage("C1"),
            {"name": "grasping", "order": 5, "h_min": 1.0, "regions": [grasp_box], **limits()},
            {**stage("lifting", gripper_still=True, near=[gripper(NAMED["grasp"], 0.0)], reach=0.3),
             "h_min": 0.5},
            stage("C2", gripper_still=True),
            stage("scanning", 0.1, gripper_still=True, near=[NAMED["scan"]], reach=0.05),
            stage("C3", gripper_still=True),
            stage("dropoff", near=[NAMED["pre_drop"], goal], reach=0.1),
            {"name": "goal", "order": 0, "regions": [{"point": goal}]},
        ],
        "connections": [
            {"from": "start", "to": "C1", "zero_derivatives": 2},
            {"from": "C1", "to": "grasping", "zero_derivatives": 2, "subspace": opened},
            {"from": "grasping", "to": "lifting", "continuity_order": 2, "subspace": closed},
            {"from": "lifting", "to": "C2", "continuity_order": 2},
            {"from": "C2", "to": "scanning", "continuity_order": 2},
            {"from": "scanning", "to": "C3", "continuity_order": 2},
            {"from": "C3", "to": "dropoff", "continuity_order": 2, "subspace": near_pre_drop},
            {"from": "dropoff", "to": "goal", "zero_derivatives": 2},
        ],
        "source": "start",
        "target": "goal",
        "solver": {"nonlinear": True, "max_rounded_paths": 3, "time_limit_s": 900},
        "robot": {
            "urdf": os.path.relpath(URDF, os.path.dirname(args.out)),
            "scene": os.path.relpath(SCENE, os.path.dirname(args.out)),
            # The regions are probably, not certainly, free: distance rows keep the robot 1 cm
            # clear of the scene, and the checker fails a result that penetrates at 1 ms.
            "min_distance": 0.01,
            "check_dt": 0.001,
            "task_space": [
                pose("grasping", [0.0, 1.0], grasp_p),
                pose("lifting", [1.0], lift_p, orientation=False),
                inside("scanning", [0.0, 0.5, 1.0], [2.62, -0.06, 0.89], [2.78, 0.06, 1.01]),
                inside("dropoff", [0.0, 0.5, 1.0], [2.1, -0.95, 0.45], [2.3, -0.75, 0.75]),
            ],
        },
    }
    with open(args.out, "w") as f:
        f.write("# Spot's pick, scan and drop task (thesis 4.4.1); written by make_pick_scan_drop.py.\n")
        yaml.safe_dump(problem, f, default_flow_style=None, width=200, sort_keys=False)
    sizes = ", ".join(f"{g['name']} {len(g['regions'])}" for g in problem["subgraphs"])
    print(f"wrote {args.out}: regions per stage: {sizes}")


if __name__ == "__main__":
    main()
