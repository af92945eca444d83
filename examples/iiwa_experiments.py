#!/usr/bin/env python3
"""The thesis's manipulation experiments (4.3) on the bundled iiwa + shelves scene.

Usage: python3 examples/iiwa_experiments.py [--out DIR] [--only NAME ...] [--reps N]

Builds problem files from tests/data/benchmarks/iiwa_tour_{gcs,ngcs}.json with a `robot` section
(urdf/iiwa14.urdf, config/iiwa_scene.json) and runs `target/release/gcs-planner plan` on:
  tour_gcs        convex GCS tour (velocity limits only), regions alone
  tour_ngcs       NGCS tour (velocity + acceleration limits, C2), regions alone
  tour_ngcs_d5    NGCS tour + minimum distance 0.05 m to the static scene
  fallen_bin      NGCS tour with a box (a fallen bin) that the regions don't know, placed on the
                  NGCS tour's path in leg 4, + minimum distance 0.01 m (thesis 4.3.2)
  fallen_bin_free the same scene without minimum-distance constraints (what the regions alone do)
  fallen_bin_learned  the regions after they learned the bin (`gcs-planner regions carve`, as the
                  node does for an obstacle that stays), no minimum-distance constraints
  task_goal_ik    right bin -> above the shelf (gripper at (0.75, 0, 0.9)), planned to an IK
                  solution of position and orientation (thesis 4.3.1, Figure 4.6b)
  task_goal_joint the same goal as a task-space position constraint planned jointly (4.6c)
Prints a markdown table: status, trajectory duration, solve time, peak |q''|/limit, clearance at
1 ms samples (the checker's), and writes each trajectory's SVG (joint velocities and
accelerations) next to the problem files.
"""
import argparse
import csv
import json
import os
from math import comb
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BENCH = os.path.join(REPO, "tests", "data", "benchmarks")
BIN = os.path.join(REPO, "target", "release", "gcs-planner")
ACC = [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72]


def robot(scene, min_distance=None):
    r = {"urdf": os.path.join(REPO, "urdf", "iiwa14.urdf"), "scene": scene}
    if min_distance is not None:
        r["min_distance"] = min_distance
    return r


REPS = 1


def run(name, problem, out_dir):
    """Plans `problem` REPS times; the solve time is the median."""
    times = []
    for _ in range(REPS):
        r = run_once(name, problem, out_dir)
        times.append(r["solve_s"])
    if None not in times:
        r["solve_s"] = sorted(times)[len(times) // 2]
    return r


def run_once(name, problem, out_dir):
    path = os.path.join(out_dir, name + ".json")
    with open(path, "w") as f:
        json.dump(problem, f)
    out = os.path.join(out_dir, name + ".traj.json")
    samples = os.path.join(out_dir, name + ".csv")
    cmd = [BIN, "plan", path, "--out", out, "--svg", os.path.join(out_dir, name + ".svg"),
           "--samples", "0.001", "--csv", samples]
    p = subprocess.run(cmd, capture_output=True, text=True)
    t = json.load(open(out)) if os.path.exists(out) else {}
    peak = 0.0
    if os.path.exists(samples) and t.get("status") == "solved":
        with open(samples) as f:
            rows = list(csv.reader(f))
        cols = [i for i, h in enumerate(rows[0]) if h[:1] == "a" and h[1:].isdigit()]
        for r in rows[1:]:
            for k, i in enumerate(cols[:7]):
                peak = max(peak, abs(float(r[i])) / ACC[k])
    m = (t.get("check") or {}).get("metrics", {})
    return {
        "name": name,
        "status": t.get("status", "error: " + p.stderr.strip()[:120]),
        "duration_s": t.get("duration"),
        "solve_s": t.get("timing_s", {}).get("total"),
        "peak_acc_ratio": peak,
        "clearance_1ms_m": m.get("min_robot_distance_m"),
        "clearance_samples_m": m.get("min_robot_distance_at_samples_m"),
        "check": (t.get("check") or {}).get("passed"),
        "traj": out,
    }


def gripper_position(traj, t_query):
    """Gripper-body position of the trajectory at time t (via `robot check`)."""
    tr = json.load(open(traj))
    for seg in tr["segments"]:
        if seg["t_start"] <= t_query <= seg["t_start"] + seg["duration"]:
            s = (t_query - seg["t_start"]) / seg["duration"]
            cps = seg["control_points"]
            d = len(cps) - 1
            q = [sum(comb(d, c) * s ** c * (1 - s) ** (d - c) * cps[c][j] for c in range(d + 1)) for j in range(7)]
            out = subprocess.run([BIN, "robot", "check", "--urdf", os.path.join(REPO, "urdf", "iiwa14.urdf"),
                                  "--scene", os.path.join(REPO, "config", "iiwa_scene.json"),
                                  "--q=" + ",".join(map(str, q))], capture_output=True, text=True, check=True)
            return json.loads(out.stdout)["frames"]["gripper_body"]["xyz"], seg
    raise SystemExit(f"t={t_query} outside the trajectory")


def fallen_bin_scene(traj, scene, out_dir):
    """Writes `scene` plus a 0.2 x 0.2 x 0.1 m box whose top is 1 cm below the gripper frame a
    third of the way through leg 4 (LB -> RB, away from the shelf milestones) of the trajectory
    file `traj`; returns the scene file and its JSON."""
    tr = json.load(open(traj))
    legs = {}
    for seg in tr["segments"]:
        legs.setdefault(seg["subgraph"], []).append(seg)
    leg4 = [s for name, segs in legs.items() if "leg4" in str(name) for s in segs] or tr["segments"][len(tr["segments"]) * 3 // 5:]
    t0, t1 = leg4[0]["t_start"], leg4[-1]["t_start"] + leg4[-1]["duration"]
    t_mid = t0 + (t1 - t0) / 3.0
    p, _ = gripper_position(traj, t_mid)
    sc = json.load(open(scene))
    sc["obstacles"].append({"name": "fallen_bin", "shape": {"box": {"size": [0.2, 0.2, 0.1]}},
                            "pose": {"xyz": [p[0], p[1], p[2] - 0.01 - 0.05]}})
    fallen = os.path.join(out_dir, "scene_fallen_bin.json")
    json.dump(sc, open(fallen, "w"))
    print(f"fallen bin at {[round(v, 3) for v in (p[0], p[1], p[2] - 0.06)]} (t = {t_mid:.2f} s of tour_ngcs)", file=sys.stderr)
    return fallen, sc


def carved_problem(problem, scene, margin, out_dir):
    """`problem` with every region replaced by its pieces after the scene's fallen bin is carved
    out of config/iiwa_regions.json (`gcs-planner regions carve`, margin in m)."""
    regions = os.path.join(REPO, "config", "iiwa_regions.json")
    carved = os.path.join(out_dir, "regions_learned.json")
    # The tour's start and goals stay in regions (the node keeps those of its recent plans).
    keep = ["--keep=" + ",".join(map(str, r["point"])) for sg in problem["subgraphs"] for r in sg["regions"] if "point" in r]
    p = subprocess.run([BIN, "regions", "carve", regions, "--urdf", os.path.join(REPO, "urdf", "iiwa14.urdf"),
                        "--scene", scene, "--only", "fallen_bin", "--margin", str(margin), "--out", carved] + keep,
                       capture_output=True, text=True, check=True)
    print(p.stdout, file=sys.stderr)
    before = json.load(open(regions))["regions"]
    after = json.load(open(carved))["regions"]
    pieces = {r["name"]: [{"A": q["A"], "b": q["b"]} for q in after
                          if q["name"] == r["name"] or q["name"].startswith(r["name"] + "/")] for r in before}

    def name_of(region):
        for r in before:
            if len(r["b"]) == len(region["b"]) and all(abs(x - y) < 1e-9 for x, y in zip(r["b"], region["b"])):
                return r["name"]
        return None

    out = json.loads(json.dumps(problem))
    for sg in out["subgraphs"]:
        new = []
        for region in sg["regions"]:
            name = name_of(region) if "A" in region else None
            new.extend(pieces[name] if name else [region])
        sg["regions"] = new
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=None)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--reps", type=int, default=1, help="plans per case; the solve time is the median")
    a = ap.parse_args()
    global REPS
    REPS = max(1, a.reps)
    out_dir = a.out or tempfile.mkdtemp(prefix="gcs-iiwa-")
    os.makedirs(out_dir, exist_ok=True)
    if not os.path.exists(BIN):
        subprocess.check_call(["cargo", "build", "--release"], cwd=REPO)
    scene = os.path.join(REPO, "config", "iiwa_scene.json")
    gcs = json.load(open(os.path.join(BENCH, "iiwa_tour_gcs.json")))
    ngcs = json.load(open(os.path.join(BENCH, "iiwa_tour_ngcs.json")))
    results = []
    want = lambda n: not a.only or n in a.only
    if want("tour_gcs"):
        results.append(run("tour_gcs", {**gcs, "robot": robot(scene)}, out_dir))
    base = run("tour_ngcs", {**ngcs, "robot": robot(scene)}, out_dir)
    results.append(base)
    if want("tour_ngcs_d5"):
        results.append(run("tour_ngcs_d5", {**ngcs, "robot": robot(scene, 0.05)}, out_dir))
    if want("fallen_bin") or want("fallen_bin_free"):
        fallen, _ = fallen_bin_scene(base["traj"], scene, out_dir)
        results.append(run("fallen_bin_free", {**ngcs, "robot": robot(fallen)}, out_dir))
        results.append(run("fallen_bin", {**ngcs, "robot": robot(fallen, 0.01)}, out_dir))
        if want("fallen_bin_learned"):
            learned = carved_problem(ngcs, fallen, 0.01 * 1.05, out_dir)
            results.append(run("fallen_bin_learned", {**learned, "robot": robot(fallen)}, out_dir))
    milestones = json.load(open(os.path.join(BENCH, "..", "iiwa", "milestones.json")))["milestones_iris_seeds"]
    for name, goal in [("task_goal_ik", "ik"), ("task_goal_joint", "task")]:
        if not want(name):
            continue
        free = dict(ngcs["subgraphs"][5], name="free")  # leg5_RB_AS: the 9 regions, limits, C2
        task = {"subgraph": "goal", "frame": "gripper_body", "goal": goal,
                "position": {"point": milestones["AS"]["ee_target_xyz"], "tolerance": 0.005}}
        if goal == "ik":
            task["orientation"] = {"rpy": milestones["AS"]["ee_target_rpy"], "tolerance": 0.01}
        problem = {"format": "gcs-planner/problem@1", "dimension": 7,
                   "subgraphs": [{"name": "start", "order": 0, "regions": [{"point": milestones["RB"]["q"]}]}, free,
                                 {"name": "goal", "order": 0, "regions": [{"point": milestones["AS"]["q"]}]}],
                   "connections": [{"from": "start", "to": "free", "zero_derivatives": 2},
                                   {"from": "free", "to": "goal", "zero_derivatives": 2}],
                   "source": "start", "target": "goal", "solver": ngcs["solver"],
                   "robot": {**robot(scene), "task_space": [task]}}
        results.append(run(name, problem, out_dir))
    print(f"results in {out_dir}\n")
    print("| problem | status | check | duration s | solve s | peak abs(q'')/limit | clearance at 1 ms, m | clearance at samples, m |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    f = lambda v, d=3: "-" if v is None else f"{v:.{d}f}"
    for r in results:
        print(f"| {r['name']} | {r['status']} | {r['check']} | {f(r['duration_s'])} | {f(r['solve_s'], 2)} | "
              f"{f(r['peak_acc_ratio'], 2)} | {f(r['clearance_1ms_m'], 4)} | {f(r['clearance_samples_m'], 4)} |")


if __name__ == "__main__":
    main()
