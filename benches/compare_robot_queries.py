#!/usr/bin/env python3
"""Compare collision checking and signed-distance queries of gcs-planner with Drake for the KUKA
iiwa14 + welded WSG-50 gripper in the shelves/bins scene (tests/data/iiwa, urdf/).

Usage:
  python3 benches/compare_robot_queries.py [--random 1000] [--seed 0] [--reps 5] [--data DIR]
                                           [--drake-only] [--ours PATH] [--timeout 600]
                                           [--json OUT.json] [--write-configs FILE.json]

Configurations: the 50 of drake_reference.json, then --random N drawn uniformly within the URDF joint
limits, q = lower + (upper - lower) * numpy.random.default_rng(--seed).random((N, 7)). They are
written to a temporary JSON file {"q": [[7 floats], ...]} (kept with --write-configs) that both sides
read, so both see the same configurations in the same order.

Drake side: the script creates, if missing, a venv at ${GCS_DRAKE_VENV:-~/.cache/gcs-planner/drake-venv}
with `pip install drake==1.51.1` (override with GCS_DRAKE_PIP_SPEC) and re-executes itself inside it.
The plant is built from DIR/scene.json and DIR/iiwa14.urdf the way drake_reference.json says: visual
elements stripped from the URDF, `base` welded to the world, the gripper a separate body welded to
iiwa_link_7 (the 3 boxes of gripper.collision_shapes), the 16 static_obstacles boxes registered on the
world body, default collision filtering (checked: 324 candidate geometry pairs, 27 self body pairs).
Timed with time.perf_counter around each single query, SetPositions included, as a user would call it:
  collision check     plant.SetPositions(ctx, q); query port Eval; QueryObject.HasCollisions()
  min signed distance SetPositions; Eval; ComputeSignedDistancePairwiseClosestPoints() (max_distance
                      inf), min over all pairs (robot-scene and self together)
  ... max_distance 0.1 the same with max_distance=0.1 (Drake only; +inf if no pair is within 0.1 m)
  distance + gradient Drake analog of ours: the inf query, then for the minimising pair
                      nhat_BA_W . (J_v(Ca) - J_v(Cb)) with CalcJacobianTranslationalVelocity (kQDot)
Each configuration is queried --reps times (outer loop over reps, inner over configurations, after one
warm-up pass); its time is the median of its reps. The table gives the median and the p90 of these
per-configuration times over all configurations, in microseconds.

Our side: `target/release/gcs-planner robot bench --urdf urdf/iiwa14.urdf --scene config/iiwa_scene.json
--configs FILE.json --reps R`, run from the repository root (--ours overrides the binary; it is not
built by this script). It prints one JSON object with collision_check_us, min_distance_us and
min_distance_gradient_us ({median, p90}) and per-configuration results {in_collision, min_distance_m}.
If the binary is missing or the subcommand fails, the Drake column is still printed.

Agreement: our in_collision vs Drake's HasCollisions and our min_distance_m vs Drake's min signed
distance (inf query), per configuration. Drake itself is checked against drake_reference.json on the 50
reference configurations (a warning is printed if the flags or distances do not match).

Prints a markdown table on stdout (progress on stderr); --json dumps the raw numbers.
"""
import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEFAULT_DATA = os.path.join(REPO, "tests", "data", "iiwa")
JOINTS = [f"iiwa_joint_{i}" for i in range(1, 8)]
# Relative to REPO (the binary runs with cwd=REPO).
OURS_URDF = "urdf/iiwa14.urdf"
OURS_SCENE = "config/iiwa_scene.json"
EXPECTED_GEOMETRY_PAIRS = 324
EXPECTED_SELF_BODY_PAIRS = 27
BROAD_MAX_DISTANCE = 0.1


def log(*args):
    print(*args, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------------------------------
# venv bootstrap (benches/drake_venv.py)


from drake_venv import DEFAULT_VENV, DRAKE_PIP_SPEC, ensure_drake_venv, venv_dir  # noqa: E402,F401


# --------------------------------------------------------------------------------------------------
# configurations


def urdf_limits(urdf_path):
    root = ET.parse(urdf_path).getroot()
    lim = {}
    for j in root.findall("joint"):  # direct children only (<transmission> has <joint> too)
        if j.get("name") in JOINTS:
            el = j.find("limit")
            lim[j.get("name")] = (float(el.get("lower")), float(el.get("upper")))
    missing = [n for n in JOINTS if n not in lim]
    if missing:
        sys.exit(f"{urdf_path}: no <limit> for {missing}")
    return [lim[n][0] for n in JOINTS], [lim[n][1] for n in JOINTS]


def make_configs(reference, lower, upper, n_random, seed):
    import numpy as np

    q = [list(map(float, e["q"])) for e in reference]
    names = [e["name"] for e in reference]
    if n_random > 0:
        lo, hi = np.asarray(lower), np.asarray(upper)
        Q = lo + (hi - lo) * np.random.default_rng(seed).random((n_random, 7))
        q += [list(map(float, row)) for row in Q]
        names += [f"random_seed{seed}_{i}" for i in range(n_random)]
    return names, q


# --------------------------------------------------------------------------------------------------
# Drake


def _pose(p):
    import numpy as np
    from pydrake.math import RigidTransform, RotationMatrix

    return RigidTransform(RotationMatrix(np.asarray(p["R"], dtype=float)), np.asarray(p["xyz"], dtype=float))


def _shape(s):
    from pydrake.geometry import Box, Cylinder, Sphere

    if s["shape"] == "box":
        return Box(*map(float, s["size"]))
    if s["shape"] == "sphere":
        return Sphere(float(s["radius"]))
    if s["shape"] == "cylinder":
        return Cylinder(float(s["radius"]), float(s["length"]))
    raise SystemExit(f"unknown shape {s['shape']!r}")


class DrakeScene:
    """The plant of drake_reference.json's description, with a context ready for queries."""

    def __init__(self, data_dir, extra=()):
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.tree import SpatialInertia
        from pydrake.systems.framework import DiagramBuilder

        with open(os.path.join(data_dir, "scene.json")) as f:
            scene = json.load(f)
        with open(os.path.join(REPO, "urdf", "iiwa14.urdf")) as f:
            urdf = f.read()
        urdf, n_visual = re.subn(r"<visual\b.*?</visual>", "", urdf, flags=re.S)
        self.notes = [f"{n_visual} <visual> elements stripped from iiwa14.urdf"]

        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        (iiwa,) = Parser(plant).AddModelsFromString(urdf, "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(scene["robot"]["base_link"], iiwa),
                         _pose(scene["robot"]["base_pose_in_world"]))
        friction = CoulombFriction(0.9, 0.5)
        g = scene["gripper"]
        wsg = plant.AddModelInstance("wsg")
        gripper = plant.AddRigidBody("gripper", wsg, SpatialInertia.SolidBoxWithMass(1.0, 0.146, 0.0725, 0.05))
        plant.WeldFrames(plant.GetFrameByName(g["attached_to_link"], iiwa), gripper.body_frame(),
                         _pose(g["X_iiwa_link_7_gripper_body"]))
        for c in g["collision_shapes"]:
            plant.RegisterCollisionGeometry(gripper, _pose(c["pose_in_gripper_body"]), _shape(c), c["name"],
                                            friction)
        for o in list(scene["static_obstacles"]) + list(extra):
            plant.RegisterCollisionGeometry(plant.world_body(), _pose(o["pose_in_world"]), _shape(o), o["name"],
                                            friction)
        plant.Finalize()
        self.diagram = builder.Build()
        self.plant, self.scene_graph = plant, scene_graph
        self.root = self.diagram.CreateDefaultContext()
        self.ctx = plant.GetMyMutableContextFromRoot(self.root)
        self.sg_ctx = scene_graph.GetMyContextFromRoot(self.root)
        self.port = scene_graph.get_query_output_port()

        if plant.num_positions() != 7:
            raise SystemExit(f"Drake plant has {plant.num_positions()} positions, expected 7")
        for i, name in enumerate(JOINTS):
            if plant.GetJointByName(name, iiwa).position_start() != i:
                raise SystemExit(f"{name} is not position {i} of the plant")
        self.lower = list(plant.GetPositionLowerLimits())
        self.upper = list(plant.GetPositionUpperLimits())

        inspector = self.port.Eval(self.sg_ctx).inspector()
        self.inspector = inspector
        cands = inspector.GetCollisionCandidates()
        body_pairs = set()
        for a, b in cands:
            na, nb = self._body(a).name(), self._body(b).name()
            if "world" not in (na, nb):
                body_pairs.add(tuple(sorted((na, nb))))
        expected = {tuple(sorted(p)) for p in scene["collision_filtering"]["self_collision_checked_pairs"]}
        self.filtering = {"geometry_pairs": len(cands), "self_body_pairs": len(body_pairs),
                          "self_body_pairs_match_scene_json": body_pairs == expected}
        self.warnings = []
        if not extra and len(cands) != EXPECTED_GEOMETRY_PAIRS:
            self.warnings.append(f"Drake plant has {len(cands)} candidate geometry pairs, "
                                 f"expected {EXPECTED_GEOMETRY_PAIRS}")
        if len(body_pairs) != EXPECTED_SELF_BODY_PAIRS or body_pairs != expected:
            self.warnings.append(f"Drake plant checks {len(body_pairs)} self body pairs, expected the "
                                 f"{EXPECTED_SELF_BODY_PAIRS} of scene.json collision_filtering "
                                 f"(extra {sorted(body_pairs - expected)}, missing {sorted(expected - body_pairs)})")
        # geometry id -> (body frame, X_body_geometry), for the gradient.
        self._geo_cache = {}

    def _body(self, gid):
        return self.plant.GetBodyFromFrameId(self.inspector.GetFrameId(gid))

    def _geo(self, gid):
        x = self._geo_cache.get(gid)
        if x is None:
            x = (self._body(gid).body_frame(), self.inspector.GetPoseInFrame(gid))
            self._geo_cache[gid] = x
        return x

    # The four timed queries. Each sets q and evaluates the query port, as a user would.
    def collision(self, q):
        self.plant.SetPositions(self.ctx, q)
        return self.port.Eval(self.sg_ctx).HasCollisions()

    def min_distance(self, q, max_distance=math.inf):
        self.plant.SetPositions(self.ctx, q)
        pairs = self.port.Eval(self.sg_ctx).ComputeSignedDistancePairwiseClosestPoints(max_distance)
        return min((p.distance for p in pairs), default=math.inf)

    def min_distance_gradient(self, q):
        from pydrake.multibody.tree import JacobianWrtVariable

        plant = self.plant
        plant.SetPositions(self.ctx, q)
        pairs = self.port.Eval(self.sg_ctx).ComputeSignedDistancePairwiseClosestPoints()
        p = min(pairs, key=lambda x: x.distance)
        world = plant.world_frame()
        fa, X_FA = self._geo(p.id_A)
        fb, X_FB = self._geo(p.id_B)
        Ja = plant.CalcJacobianTranslationalVelocity(self.ctx, JacobianWrtVariable.kQDot, fa, X_FA @ p.p_ACa,
                                                     world, world)
        Jb = plant.CalcJacobianTranslationalVelocity(self.ctx, JacobianWrtVariable.kQDot, fb, X_FB @ p.p_BCb,
                                                     world, world)
        return p.distance, p.nhat_BA_W @ (Ja - Jb)

    def pair_names(self, q):
        self.plant.SetPositions(self.ctx, q)
        pairs = self.port.Eval(self.sg_ctx).ComputeSignedDistancePairwiseClosestPoints()
        p = min(pairs, key=lambda x: x.distance)
        return self.inspector.GetName(p.id_A), self.inspector.GetName(p.id_B)


def extra_boxes(n, seed):
    """n axis-aligned boxes (scene.json's static_obstacles format), 2-3 m from the base."""
    import numpy as np
    rng = np.random.default_rng(seed + 1)
    out = []
    for k in range(n):
        r, a = rng.uniform(2.0, 3.0), rng.uniform(0, 2 * math.pi)
        out.append({"name": f"extra_{k}", "shape": "box", "size": [float(v) for v in rng.uniform(0.1, 0.3, 3)],
                    "pose_in_world": {"xyz": [r * math.cos(a), r * math.sin(a), float(rng.uniform(0.1, 1.5))],
                                      "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}})
    return out


def percentile(xs, pct):
    import numpy as np

    return float(np.percentile(np.asarray(xs, dtype=float), pct)) if len(xs) else None


def time_query(fn, qs, reps, label):
    """Per-configuration median (over reps) of the time of fn(q) in microseconds, plus the last results."""
    import numpy as np

    qs = [np.asarray(q, dtype=float) for q in qs]
    for q in qs:  # warm-up
        fn(q)
    times = [[0.0] * reps for _ in qs]
    results = [None] * len(qs)
    pc = time.perf_counter
    t_start = pc()
    for r in range(reps):
        for i, q in enumerate(qs):
            t0 = pc()
            res = fn(q)
            t1 = pc()
            times[i][r] = (t1 - t0) * 1e6
            results[i] = res
    per_config = [statistics.median(t) for t in times]
    out = {"median": statistics.median(per_config), "p90": percentile(per_config, 90),
           "per_config_us": per_config}
    log(f"[drake] {label}: median {out['median']:.1f} us, p90 {out['p90']:.1f} us "
        f"({len(qs)} configs x {reps} reps in {pc() - t_start:.2f} s)")
    return out, results


def gradient_fd_check(scene, qs, h=1e-6):
    """Central differences of the min signed distance vs the Drake gradient, where the minimising pair
    does not change within +-h. Returns the max abs error and the number of configurations used."""
    import numpy as np

    worst, used = 0.0, 0
    for q in qs:
        q = np.asarray(q, dtype=float)
        pair = scene.pair_names(q)
        _, g = scene.min_distance_gradient(q)
        fd = np.zeros(7)
        ok = True
        for j in range(7):
            e = np.zeros(7)
            e[j] = h
            if scene.pair_names(q + e) != pair or scene.pair_names(q - e) != pair:
                ok = False
                break
            fd[j] = (scene.min_distance(q + e) - scene.min_distance(q - e)) / (2 * h)
        if ok:
            used += 1
            worst = max(worst, float(np.max(np.abs(fd - g))))
    return worst, used


def run_drake(scene, qs, reps, reference):
    out = {}
    out["collision_check_us"], flags = time_query(scene.collision, qs, reps, "collision check")
    out["min_distance_us"], dists = time_query(scene.min_distance, qs, reps, "min signed distance")
    out["min_distance_broad_us"], broad = time_query(
        lambda q: scene.min_distance(q, BROAD_MAX_DISTANCE), qs, reps,
        f"min signed distance, max_distance {BROAD_MAX_DISTANCE}")
    out["min_distance_gradient_us"], grads = time_query(scene.min_distance_gradient, qs, reps,
                                                        "min distance + gradient (Drake analog)")
    out["results"] = [{"in_collision": bool(f), "min_distance_m": float(d),
                       "min_distance_broad_m": (float(b) if math.isfinite(b) else None)}
                      for f, d, b in zip(flags, dists, broad)]
    # Internal consistency: HasCollisions vs (min signed distance < 0), inf vs 0.1 query.
    out["hascollisions_vs_negative_distance_mismatches"] = sum(
        bool(f) != (d < 0) for f, d in zip(flags, dists))
    out["broad_query_max_abs_diff_where_within"] = max(
        [abs(b - d) for d, b in zip(dists, broad) if d < BROAD_MAX_DISTANCE] or [0.0])
    out["broad_query_missed"] = sum(1 for d, b in zip(dists, broad)
                                    if d < BROAD_MAX_DISTANCE - 1e-12 and not math.isfinite(b))
    # Gradient: distance of the gradient query equals the plain one; FD check on the reference configs.
    out["gradient_distance_max_abs_diff"] = max(abs(g[0] - d) for g, d in zip(grads, dists))
    worst, used = gradient_fd_check(scene, qs[:len(reference)])
    out["gradient_fd_check"] = {"max_abs_error": worst, "configs": used, "h": 1e-6}
    log(f"[drake] gradient vs central differences: max abs error {worst:.2e} on {used} configs")

    # Against drake_reference.json.
    ref = {"configs": len(reference), "flag_mismatches": [], "hascollisions_mismatches": [],
           "max_abs_distance_diff": 0.0}
    for e, r in zip(reference, out["results"]):
        rd = min(float(e["min_signed_distance_robot_scene"]), float(e["min_signed_distance_self"]))
        ref["max_abs_distance_diff"] = max(ref["max_abs_distance_diff"], abs(r["min_distance_m"] - rd))
        if r["in_collision"] != bool(e["drake_HasCollisions"]):
            ref["hascollisions_mismatches"].append(e["name"])
        if r["in_collision"] != bool(e["in_collision"]):
            ref["flag_mismatches"].append(e["name"])
    out["reference_check"] = ref
    return out


# --------------------------------------------------------------------------------------------------
# ours


def first_line(text):
    for ln in text.splitlines():
        if ln.strip():
            return ln.strip()
    return ""


def parse_json_stdout(text):
    try:
        return json.loads(text)
    except ValueError:
        pass
    for ln in reversed(text.splitlines()):
        ln = ln.strip()
        if ln.startswith("{"):
            try:
                return json.loads(ln)
            except ValueError:
                continue
    return None


def run_ours(binary, configs_path, reps, n, timeout, scene_path=OURS_SCENE):
    if not os.path.exists(binary):
        return {"error": f"{binary} does not exist (cargo build --release)"}
    cmd = [binary, "robot", "bench", "--urdf", OURS_URDF, "--scene", scene_path, "--configs", configs_path,
           "--reps", str(reps)]
    log(f"[ours] {' '.join(cmd)}")
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout} s", "cmd": cmd}
    except OSError as e:
        return {"error": str(e), "cmd": cmd}
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        return {"error": first_line(p.stderr) or f"exit {p.returncode}", "exit": p.returncode, "cmd": cmd}
    out = parse_json_stdout(p.stdout)
    if not isinstance(out, dict):
        return {"error": f"exit 0 but no JSON object on stdout ({first_line(p.stdout)[:80] or 'empty'})",
                "cmd": cmd}
    out["wall_s"] = wall
    out["cmd"] = cmd
    res = out.get("results")
    if not isinstance(res, list) or len(res) != n:
        out["results_problem"] = (f"results has {len(res) if isinstance(res, list) else 'no'} entries, "
                                  f"expected {n}")
    if out.get("configs") not in (None, n):
        out.setdefault("results_problem", f"configs is {out.get('configs')}, expected {n}")
    log(f"[ours] done in {wall:.1f} s: " + ", ".join(
        f"{k} {(out.get(k) or {}).get('median')}" for k in
        ("collision_check_us", "min_distance_us", "min_distance_gradient_us")))
    return out


def agreement(drake, ours, names):
    d, o = drake["results"], ours.get("results")
    if not isinstance(o, list):
        return None
    n = min(len(d), len(o))
    flag_mm, worst, worst_i, worst_free, worst_pen, bad = [], 0.0, None, 0.0, 0.0, 0
    for i in range(n):
        oi = o[i] if isinstance(o[i], dict) else {}
        if bool(oi.get("in_collision")) != d[i]["in_collision"]:
            flag_mm.append(i)
        od = oi.get("min_distance_m")
        if not isinstance(od, (int, float)) or not math.isfinite(od):
            bad += 1
            continue
        diff = abs(float(od) - d[i]["min_distance_m"])
        if diff > worst or worst_i is None:
            worst, worst_i = diff, i
        if d[i]["min_distance_m"] >= 0:
            worst_free = max(worst_free, diff)
        else:
            worst_pen = max(worst_pen, diff)
    return {"compared": n, "flag_mismatches": len(flag_mm),
            "flag_mismatch_configs": [{"index": i, "name": names[i], "drake": d[i]["in_collision"],
                                       "drake_min_distance_m": d[i]["min_distance_m"],
                                       "ours_min_distance_m": (o[i] or {}).get("min_distance_m")}
                                      for i in flag_mm[:20]],
            "max_abs_distance_diff": worst, "max_abs_distance_diff_config": names[worst_i] if worst_i is not None
            else None, "max_abs_distance_diff_drake_nonnegative": worst_free,
            "max_abs_distance_diff_drake_penetrating": worst_pen, "non_numeric_distances": bad}


# --------------------------------------------------------------------------------------------------
# table


def fmt(x, digits=1):
    if not isinstance(x, (int, float)) or x is None:
        return "-"
    return f"{x:.{digits}f}"


def ratio(a, b):
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and b > 0:
        return f"{a / b:.2f}"
    return "-"


def table(drake, ours):
    o = ours if ours and "error" not in ours else {}
    rows = [
        ("collision check", "collision_check_us", "collision_check_us"),
        ("min signed distance (all pairs, max_distance inf)", "min_distance_us", "min_distance_us"),
        (f"min signed distance, Drake max_distance {BROAD_MAX_DISTANCE} (Drake only)", "min_distance_broad_us",
         None),
        ("min distance + gradient (Drake: inf query + 2 CalcJacobianTranslationalVelocity)",
         "min_distance_gradient_us", "min_distance_gradient_us"),
    ]
    head = ["query", "Drake median µs", "ours median µs", "ratio Drake/ours (median)", "Drake p90 µs",
            "ours p90 µs", "ratio Drake/ours (p90)"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for label, dk, ok in rows:
        d = drake.get(dk) or {}
        s = (o.get(ok) or {}) if ok else {}
        dm, dp = d.get("median"), d.get("p90")
        om, op = s.get("median"), s.get("p90")
        lines.append("| " + " | ".join([label, fmt(dm), fmt(om), ratio(dm, om), fmt(dp), fmt(op),
                                        ratio(dp, op)]) + " |")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------


def main(argv):
    ap = argparse.ArgumentParser(description="Compare gcs-planner's robot collision/distance queries with Drake.")
    ap.add_argument("--random", type=int, default=1000, metavar="N",
                    help="random configurations added to the 50 reference ones (default 1000)")
    ap.add_argument("--seed", type=int, default=0, help="numpy default_rng seed of the random ones (default 0)")
    ap.add_argument("--reps", type=int, default=5, help="repetitions per configuration, median (default 5)")
    ap.add_argument("--data", default=DEFAULT_DATA, help=f"iiwa data directory (default {DEFAULT_DATA})")
    ap.add_argument("--ours", help="path of the gcs-planner binary (default target/release/gcs-planner)")
    ap.add_argument("--drake-only", action="store_true", help="do not run gcs-planner")
    ap.add_argument("--timeout", type=float, default=600, help="timeout of our run in s (default 600)")
    ap.add_argument("--json", metavar="OUT", help="write the raw numbers to OUT")
    ap.add_argument("--extra-boxes", type=int, default=0, metavar="N",
                    help="add N random boxes (0.1-0.3 m) 2-3 m from the base, out of the arm's reach, to both "
                         "scenes: the broad phase's cost with a larger scene (default 0)")
    ap.add_argument("--write-configs", metavar="FILE", help="keep the configurations file at FILE")
    args = ap.parse_args(argv)
    if args.reps < 1 or args.random < 0:
        ap.error("--reps must be >= 1 and --random >= 0")

    ensure_drake_venv(__file__, argv)

    with open(os.path.join(args.data, "drake_reference.json")) as f:
        reference = json.load(f)["configurations"]
    lower, upper = urdf_limits(os.path.join(REPO, "urdf", "iiwa14.urdf"))
    names, qs = make_configs(reference, lower, upper, args.random, args.seed)
    workdir = tempfile.mkdtemp(prefix="gcs-robot-queries-")
    configs_path = os.path.abspath(args.write_configs) if args.write_configs else \
        os.path.join(workdir, "configs.json")
    with open(configs_path, "w") as f:
        json.dump({"q": qs}, f)
        f.write("\n")
    log(f"[configs] {len(reference)} reference + {args.random} random (seed {args.seed}) -> {configs_path}")

    from importlib import metadata

    env = {"python": sys.version.split()[0], "drake": metadata.version("drake"), "venv": venv_dir(),
           "reps": args.reps, "configs": len(qs), "reference_configs": len(reference), "random": args.random,
           "seed": args.seed, "data": os.path.abspath(args.data), "loadavg_start": os.getloadavg()[0],
           "cpus": os.cpu_count()}

    extra = extra_boxes(args.extra_boxes, args.seed)
    ours_scene = OURS_SCENE
    if extra:
        with open(os.path.join(REPO, OURS_SCENE)) as f:
            ours = json.load(f)
        ours["obstacles"] += [{"name": o["name"], "shape": {"box": {"size": o["size"]}},
                               "pose": {"xyz": o["pose_in_world"]["xyz"]}} for o in extra]
        ours_scene = os.path.join(workdir, "scene_extra.json")
        with open(ours_scene, "w") as f:
            json.dump(ours, f)
        env["extra_boxes"] = len(extra)
    log("[drake] building the plant")
    scene = DrakeScene(args.data, extra)
    env["drake_filtering"] = scene.filtering
    log(f"[drake] {scene.filtering['geometry_pairs']} candidate geometry pairs, "
        f"{scene.filtering['self_body_pairs']} self body pairs")
    warnings = list(scene.warnings)
    if max(abs(a - b) for a, b in zip(scene.lower + scene.upper, lower + upper)) > 1e-12:
        warnings.append("URDF joint limits differ from the Drake plant's position limits")

    drake = run_drake(scene, qs, args.reps, reference)
    rc = drake["reference_check"]
    if not extra and (rc["flag_mismatches"] or rc["hascollisions_mismatches"]):
        warnings.append(f"Drake does not reproduce drake_reference.json collision flags: in_collision mismatches "
                        f"{rc['flag_mismatches']}, drake_HasCollisions mismatches {rc['hascollisions_mismatches']}")
    if not extra and rc["max_abs_distance_diff"] > 1e-9:
        warnings.append(f"Drake min signed distance differs from drake_reference.json by up to "
                        f"{rc['max_abs_distance_diff']:.3g} m")
    if drake["hascollisions_vs_negative_distance_mismatches"]:
        warnings.append(f"HasCollisions disagrees with (min signed distance < 0) on "
                        f"{drake['hascollisions_vs_negative_distance_mismatches']} configurations")
    if drake["broad_query_missed"] or drake["broad_query_max_abs_diff_where_within"] > 1e-12:
        warnings.append(f"max_distance {BROAD_MAX_DISTANCE} query disagrees with the inf query "
                        f"(missed {drake['broad_query_missed']}, max diff "
                        f"{drake['broad_query_max_abs_diff_where_within']:.3g})")
    if drake["gradient_fd_check"]["max_abs_error"] > 1e-5:
        warnings.append(f"Drake gradient analog differs from central differences by "
                        f"{drake['gradient_fd_check']['max_abs_error']:.3g}")

    ours, agree = None, None
    ours_bin = os.path.abspath(args.ours or os.path.join(REPO, "target", "release", "gcs-planner"))
    if not args.drake_only:
        ours = run_ours(ours_bin, configs_path, args.reps, len(qs), args.timeout, ours_scene)
        if "error" in ours:
            log(f"[ours] unavailable: {ours['error']}")
        else:
            agree = agreement(drake, ours, names)
    env["loadavg_end"] = os.getloadavg()[0]
    env["ours_binary"] = None if args.drake_only else ours_bin

    print(f"Drake {env['drake']} vs gcs-planner ({'not run' if args.drake_only else ours_bin}): iiwa14 + WSG, "
          f"shelves/bins scene; {len(qs)} configurations ({len(reference)} reference + {args.random} random, "
          f"seed {args.seed}), per-configuration median of {args.reps} reps, then median / p90 over "
          f"configurations; 1-min load average {env['loadavg_start']:.1f} -> {env['loadavg_end']:.1f} on "
          f"{env['cpus']} CPUs\n")
    if max(env["loadavg_start"], env["loadavg_end"]) > 0.5 * (env["cpus"] or 1):
        print("**Warning: the machine was busy during the run (load average above half the CPUs); "
              "times are not representative.**\n")
    for w in warnings:
        print(f"**Warning: {w}**\n")
    print(table(drake, ours))
    print()
    f = scene.filtering
    if extra:
        print(f"- {len(extra)} extra boxes out of reach in both scenes ({len(extra) + 16} obstacles): the reference "
              f"check against drake_reference.json does not apply.")
    print(f"- Drake plant: {f['geometry_pairs']} candidate geometry pairs, {f['self_body_pairs']} self body pairs "
          f"({'same as' if f['self_body_pairs_match_scene_json'] else 'DIFFERENT from'} scene.json "
          f"collision_filtering); on the {rc['configs']} reference configurations "
          f"{len(rc['flag_mismatches'])} in_collision / {len(rc['hascollisions_mismatches'])} HasCollisions "
          f"mismatches vs drake_reference.json, min signed distance within {rc['max_abs_distance_diff']:.2g} m.")
    n_coll = sum(r["in_collision"] for r in drake["results"])
    print(f"- Drake: {n_coll}/{len(qs)} configurations in collision; gradient analog vs central differences "
          f"max abs error {drake['gradient_fd_check']['max_abs_error']:.2g} "
          f"({drake['gradient_fd_check']['configs']} reference configs).")
    if args.drake_only:
        print("- ours: not run (--drake-only)")
    elif "error" in ours:
        print(f"- ours: unavailable ({ours['error']})")
    else:
        if ours.get("results_problem"):
            print(f"- ours: {ours['results_problem']}")
        if ours.get("reps") not in (None, args.reps):
            print(f"- ours: reported reps {ours.get('reps')}, asked for {args.reps}")
        if agree:
            print(f"- agreement on {agree['compared']} configurations: {agree['flag_mismatches']} collision-flag "
                  f"mismatches (ours in_collision vs Drake HasCollisions); min distance max |ours - Drake| "
                  f"{agree['max_abs_distance_diff']:.3g} m (at {agree['max_abs_distance_diff_config']}; "
                  f"{agree['max_abs_distance_diff_drake_nonnegative']:.3g} m where Drake >= 0, "
                  f"{agree['max_abs_distance_diff_drake_penetrating']:.3g} m where Drake < 0)"
                  + (f"; {agree['non_numeric_distances']} non-numeric distances" if agree["non_numeric_distances"]
                     else ""))
            for m in agree["flag_mismatch_configs"]:
                print(f"  - {m['name']}: Drake {'collision' if m['drake'] else 'free'} "
                      f"(d = {m['drake_min_distance_m']:.6g}), ours d = {m['ours_min_distance_m']}")
        print(f"- ours: whole process {ours['wall_s']:.2f} s")

    if args.json:
        with open(args.json, "w") as fo:
            json.dump({"env": env, "warnings": warnings, "config_names": names, "configs_file": configs_path,
                       "drake": drake, "ours": ours, "agreement": agree}, fo, indent=1)
            fo.write("\n")
    shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
