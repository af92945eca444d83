#!/usr/bin/env python3
"""Must-show figures of the region graph on the bundled iiwa (shelves and bins).

  python3 examples/iiwa_regions.py [--out DIR] [--samples N] [--skip-build]

1. `regions build --rebuild` on config/iiwa_regions_build.yaml: build time, regions,
   hyperplanes per region, coverage (the build's own estimate); then a second start that loads
   the cache (both timed).
2. `regions check` with N (default 10,000) fresh samples per region and 10,000 collision-free
   samples for coverage, for our regions and for the 9 shipped IRIS regions
   (config/iiwa_regions.json), side by side.
3. The 5-waypoint NGCS tour (tests/data/benchmarks/iiwa_tour_ngcs.json) with every leg's regions
   replaced by ours: regions alone, and with robot.min_distance 0.05 m; the shipped regions as
   the reference. Success, duration, solve time, clearance at 1 ms samples.
Needs `cargo build --release` first.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BIN = os.path.join(REPO, "target", "release", "gcs-planner")
CONFIG = os.path.join(REPO, "config", "iiwa_regions_build.yaml")
SHIPPED = os.path.join(REPO, "config", "iiwa_regions.json")
TOUR = os.path.join(REPO, "tests", "data", "benchmarks", "iiwa_tour_ngcs.json")


def timed(cmd):
    t = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return time.time() - t, p.stdout


def check(path, samples):
    _, out = timed([BIN, "regions", "check", path, "--config", CONFIG, "--samples", str(samples),
                    "--coverage-samples", "10000"])
    rows = [l.split("|")[1:-1] for l in out.splitlines() if l.startswith("| ") and not l.startswith("| region")]
    cov = re.search(r"coverage: ([0-9.]+) %", out).group(1)
    return [[c.strip() for c in r] for r in rows], float(cov), out


def tour(regions_file, name, out_dir, min_distance=None):
    problem = json.load(open(TOUR))
    if regions_file:
        regs = [{"A": r["A"], "b": r["b"]} for r in json.load(open(regions_file))["regions"]]
        for sg in problem["subgraphs"]:
            if sg["order"] > 0:
                sg["regions"] = regs
    problem["robot"] = {"urdf": os.path.join(REPO, "urdf", "iiwa14.urdf"),
                        "scene": os.path.join(REPO, "config", "iiwa_scene.json")}
    if min_distance:
        problem["robot"]["min_distance"] = min_distance
    path = os.path.join(out_dir, name + ".json")
    json.dump(problem, open(path, "w"))
    out = os.path.join(out_dir, name + ".traj.json")
    subprocess.run([BIN, "plan", path, "--out", out], capture_output=True, text=True)
    t = json.load(open(out)) if os.path.exists(out) else {}
    m = t.get("check", {}).get("metrics", {})
    return {"name": name, "status": t.get("status"), "duration_s": t.get("duration"),
            "solve_s": t.get("timing_s", {}).get("total"), "check_passed": t.get("check", {}).get("passed"),
            "clearance_1ms_m": m.get("min_robot_distance_m")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(REPO, "target", "iiwa_regions"))
    ap.add_argument("--samples", type=int, default=10000)
    ap.add_argument("--skip-build", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    ours = os.path.join(a.out, "iiwa_regions_ours.json")
    if not a.skip_build:
        t_build, out = timed([BIN, "regions", "build", "--config", CONFIG, "--rebuild", "--out", ours])
        print(out.strip())
        t_load, out2 = timed([BIN, "regions", "build", "--config", CONFIG])
        print(out2.strip().splitlines()[0])
        print("build (wall, process): %.1f s; second start loading the cache: %.2f s" % (t_build, t_load))
    rows_o, cov_o, _ = check(ours, a.samples)
    rows_s, cov_s, _ = check(SHIPPED, a.samples)
    print("\n| | ours (IRIS-ZO) | shipped (GCS paper IRIS) |\n|---|---|---|")
    print("| regions | %d | %d |" % (len(rows_o), len(rows_s)))
    mean = lambda rows: sum(int(r[1]) for r in rows) / len(rows)
    print("| mean hyperplanes | %.1f | %.1f |" % (mean(rows_o), mean(rows_s)))
    worst = lambda rows: max(float(r[5]) for r in rows)
    print("| worst collision fraction (%d samples each) | %.4f | %.4f |" % (a.samples, worst(rows_o), worst(rows_s)))
    print("| coverage of collision-free samples | %.2f %% | %.2f %% |" % (cov_o, cov_s))
    for label, rows in (("ours", rows_o), ("shipped", rows_s)):
        print("\n%s: region, hyperplanes, Chebyshev radius, colliding/samples, fraction, 95 %% upper bound" % label)
        for r in rows:
            print("  %-8s %4s %7s %6s/%-6s %7s %7s" % (r[0], r[1], r[2], r[4], r[3], r[5], r[6]))
    print("\n| tour | status | duration (s) | solve (s) | check | clearance at 1 ms (m) |\n|---|---|---|---|---|---|")
    for r in (tour(ours, "tour_ours", a.out), tour(ours, "tour_ours_d5", a.out, 0.05),
              tour(None, "tour_shipped", a.out), tour(None, "tour_shipped_d5", a.out, 0.05)):
        f = lambda v: "%.3f" % v if isinstance(v, float) else str(v)
        print("| %s | %s | %s | %s | %s | %s |" % (r["name"], r["status"], f(r["duration_s"]), f(r["solve_s"]),
                                                 r["check_passed"], f(r["clearance_1ms_m"])))


if __name__ == "__main__":
    main()
