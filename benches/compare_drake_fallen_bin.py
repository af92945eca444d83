#!/usr/bin/env python3
"""The fallen bin (thesis 4.3.2): gcs-planner against Drake + SNOPT on the same path, in one run.

Usage:
  python3 benches/compare_drake_fallen_bin.py [--ours PATH] [--reps 3] [--json OUT.json] [--out DIR]
      [--major-iters 3000] [--influence 0.01] [--drake-samples 16]

Problem: tests/data/benchmarks/iiwa_tour_ngcs.json + robot (urdf/iiwa14.urdf, config/iiwa_scene.json
+ the 0.2 x 0.2 x 0.1 m box of examples/iiwa_experiments.py's fallen_bin case, placed by its code)
+ robot.min_distance 0.01 m. Ours: `gcs-planner plan P --out T.json --samples 0.001 --csv S.csv`
(iiwa_experiments.run), a process per rep; "solve s" = in-process timing_s.total (relaxation,
rounding, restrictions, refinement of up to 5 rounded paths per leg, check); "refine s" =
timing_s.nonlinear, summed over the 5 legs, which the planner plans in parallel. The reps of both
sides alternate; medians are reported.

Drake (drake==1.51.1, benches/drake_venv.py), as the thesis did it: one MathematicalProgram over
OUR route (same regions in the same order; order-5 Bezier control points R_k, durations h_k):
  - linear: control points in their region (A r <= b), h_min <= h <= h_max, r'_i in h*[lb, ub],
    C0, the milestone points (connection subspaces), zero derivatives 1..2 at the connections;
  - nonconvex (ExpressionConstraint): r''_i in h^2*[lb, ub]; inside each leg C1, C2 as
    r_u^(n)(1) h_v^n = r_v^(n)(0) h_u^n (legs meet at rest; continuity_order 0 there);
  - MinimumDistanceLowerBoundConstraint(plant, 0.01, influence_distance_offset 0.01 = Drake's
    default, QuadraticallySmoothedHinge) at s = i/16, i = 0..16, of every segment: the planner's
    samples (the file has no sample_step: 16 intervals, refine.rs DEFAULT_DISTANCE_SAMPLES), on
    auxiliary q variables tied linearly to the control points (r_0 / r_d at the ends; a joint is
    sampled once). Our planner also adds samples where its 1 ms clearance dips below the bound
    ("dense samples"); Drake has only the fixed ones, as in the thesis;
  - cost: time weight * sum h + path-length weight * sum ||r_{i+1} - r_i||_2 (L2NormCost), the
    file's weights (src/trajopt/costs.rs).
Start: the convex restriction on the route, solved here with Clarabel (our planner does not output
its restriction): the program without distance rows, with the planner's surrogates (h0 = 1)
r'' in h*[lb, ub] and r_u^(n)(1) = r_v^(n)(0) (src/trajopt/constraints.rs). SNOPT: major
feasibility and optimality tolerances 1e-6, major iterations limit --major-iters, iterations limit
1e6, a print file for the iteration counts; nothing else. "setup s" = plant, scene graph and
program; "restriction s" = its build and solve; "solve s" = SNOPT's wall time.

Collision model in Drake: urdf/iiwa14.urdf without <visual> (package://drake_models meshes) and
<self_collision_checking>; its <collision> shapes are spheres and a cylinder, which our planner
uses too. Base welded to the world, scene obstacles anchored, the gripper boxes (scene
attachments) on iiwa_link_7. Our distance rows and clearance are robot vs scene only
(self_collision false; links welded to the root skipped, src/robot/collision.rs), so robot-robot
pairs are excluded in the SceneGraph (Drake skips world-welded link_0 itself).

Evaluation of both trajectories by this script: cost (one function), duration, clearance at <= 1 ms
and at the 16 + 1 samples per segment (QueryObject.ComputeSignedDistancePairwiseClosestPoints),
max |q'|/limit and |q''|/limit at <= 1 ms, and a check: control points in regions (1e-6),
velocity/acceleration at 1 ms (relative 1e-6), C0 (1e-6), C1/C2 inside legs (relative 1e-4),
zero derivatives (1e-4) and milestones (1e-6) at the leg joints, clearance >= min_distance - 1e-6
at the samples and >= 0 at 1 ms (the planner checker's rule). Table on stdout; --json raw numbers.
"""
import argparse
import json
import os
import re
import statistics
import sys
import tempfile
import time
from math import comb

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(REPO, "examples"))
from drake_venv import ensure_drake_venv  # noqa: E402
import iiwa_experiments as ie  # noqa: E402

SAMPLES = 16          # distance-sample intervals per segment (refine.rs DEFAULT_DISTANCE_SAMPLES)
DT = 0.001            # evaluation sampling, s
INF = float("inf")


def log(*a):
    print(*a, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------------------
# the problem (iiwa_experiments' fallen_bin construction)

def fallen_bin_problem(out_dir):
    """Plans tour_ngcs, places the fallen bin (iiwa_experiments.fallen_bin_scene), returns the problem."""
    scene = os.path.join(REPO, "config", "iiwa_scene.json")
    ngcs = json.load(open(os.path.join(ie.BENCH, "iiwa_tour_ngcs.json")))
    base = ie.run("tour_ngcs", {**ngcs, "robot": ie.robot(scene)}, out_dir)
    fallen, sc = ie.fallen_bin_scene(base["traj"], scene, out_dir)
    return {**ngcs, "robot": ie.robot(fallen, 0.01)}, sc


def subgraph(problem, name):
    return next(g for g in problem["subgraphs"] if g["name"] == name)


def connection(problem, a, b):
    return next((c for c in problem.get("connections", []) if c["from"] == a and c["to"] == b), None)


# ------------------------------------------------------------------------------------------------
# Bezier helpers (numpy or symbolic arrays of shape (d+1, n))

def bern(d, s):
    return [comb(d, i) * s ** i * (1 - s) ** (d - i) for i in range(d + 1)]


def deriv_cps(R, k):
    for _ in range(k):
        d = R.shape[0] - 1
        R = d * (R[1:] - R[:-1])
    return R


def evaluate(R, s, k=0):
    """k-th derivative of r at parameters s (array): (len(s), n)."""
    import numpy as np
    D = deriv_cps(np.asarray(R, float), k)
    B = np.array([bern(D.shape[0] - 1, x) for x in s])
    return B @ D


# ------------------------------------------------------------------------------------------------
# Drake: plant + scene graph with the planner's collision model

def build_plant(scene):
    import numpy as np
    from pydrake.all import (AddMultibodyPlantSceneGraph, Box, Capsule, CollisionFilterDeclaration,
                             CoulombFriction, Cylinder, DiagramBuilder, GeometrySet, Parser,
                             RigidTransform, RollPitchYaw, RotationMatrix, Sphere)
    text = open(os.path.join(REPO, "urdf", "iiwa14.urdf")).read()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    text = re.sub(r"<self_collision_checking>.*?</self_collision_checking>", "", text, flags=re.S)
    builder = DiagramBuilder()
    plant, sg = AddMultibodyPlantSceneGraph(builder, 0.0)
    Parser(plant).AddModelsFromString(text, "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base"))

    def shape(s):
        (kind, a), = s.items()
        return {"box": lambda: Box(*a["size"]), "sphere": lambda: Sphere(a["radius"]),
                "cylinder": lambda: Cylinder(a["radius"], a["length"]),
                "capsule": lambda: Capsule(a["radius"], a["length"])}[kind]()

    def pose(p):
        p = p or {}
        R = RotationMatrix(np.array(p["R"])) if "R" in p else RotationMatrix(RollPitchYaw(p.get("rpy", [0, 0, 0])))
        return RigidTransform(R, np.array(p.get("xyz", [0, 0, 0]), float))

    fr = CoulombFriction(0.9, 0.5)
    for o in scene["obstacles"]:
        plant.RegisterCollisionGeometry(plant.world_body(), pose(o.get("pose")), shape(o["shape"]), o["name"], fr)
    for a in scene.get("attachments", []):
        for s in a["shapes"]:
            plant.RegisterCollisionGeometry(plant.GetBodyByName(a["link"]), pose(s.get("pose")), shape(s["shape"]),
                                            s["name"], fr)
    plant.Finalize()
    insp = sg.model_inspector()
    robot_ids = [g for g in insp.GetAllGeometryIds() if insp.GetFrameId(g) != insp.world_frame_id()]
    sg.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(robot_ids)))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    joints = [plant.GetJointByName(f"iiwa_joint_{i}").position_start() for i in range(1, 8)]
    assert joints == list(range(7)), joints
    return {"plant": plant, "sg": sg, "diagram": diagram, "ctx": ctx,
            "plant_ctx": plant.GetMyMutableContextFromRoot(ctx), "sg_ctx": sg.GetMyContextFromRoot(ctx),
            "robot_ids": set(robot_ids)}


def clearance(D, qs):
    """Smallest robot-scene signed distance over configurations qs (capped at 1 m)."""
    worst = INF
    port = D["sg"].get_query_output_port()
    for q in qs:
        D["plant"].SetPositions(D["plant_ctx"], q)
        for p in port.Eval(D["sg_ctx"]).ComputeSignedDistancePairwiseClosestPoints(1.0):
            if (p.id_A in D["robot_ids"]) != (p.id_B in D["robot_ids"]):
                worst = min(worst, p.distance)
    return worst


# ------------------------------------------------------------------------------------------------
# Drake: the path program (nonlinear, or the convex restriction)

def path_program(problem, route, D=None, restriction=False, influence=0.01, samples=SAMPLES):
    import numpy as np
    from pydrake.multibody.inverse_kinematics import MinimumDistanceLowerBoundConstraint
    from pydrake.solvers import ExpressionConstraint, MathematicalProgram

    n = problem["dimension"]
    prog = MathematicalProgram()
    segs = []
    for k, (gname, ri) in enumerate(route):
        g = subgraph(problem, gname)
        d = g["order"]
        R = prog.NewContinuousVariables(d + 1, n, f"r{k}")
        h = prog.NewContinuousVariables(1, f"h{k}")[0]
        reg = g["regions"][ri]
        A, b = np.array(reg["A"], float), np.array(reg["b"], float)
        for i in range(d + 1):
            prog.AddLinearConstraint(A, np.full(len(b), -INF), b, R[i])
        prog.AddBoundingBoxConstraint(g["h_min"], g["h_max"], h)
        w = g.get("costs", {})
        if w.get("time"):
            prog.AddLinearCost(np.array([w["time"]]), 0.0, [h])
        if w.get("path_length"):
            M = w["path_length"] * np.hstack([-np.eye(n), np.eye(n)])
            for i in range(d):
                prog.AddL2NormCost(M, np.zeros(n), np.concatenate([R[i], R[i + 1]]))
        vb = g["velocity_bounds"]
        V = deriv_cps(R, 1)
        prog.AddLinearConstraint((V - h * np.array(vb["ub"])).flatten(), np.full(V.size, -INF), np.zeros(V.size))
        prog.AddLinearConstraint((V - h * np.array(vb["lb"])).flatten(), np.zeros(V.size), np.full(V.size, INF))
        for db in g.get("derivative_bounds", []):
            Dk = deriv_cps(R, db["order"])
            scale = h * db.get("h0", 1.0) ** (db["order"] - 1) if restriction else h ** db["order"]
            for bound, lo, hi in ((db["ub"], -INF, 0.0), (db["lb"], 0.0, INF)):
                e = (Dk - scale * np.array(bound)).flatten()
                if restriction:
                    prog.AddLinearConstraint(e, np.full(e.size, lo), np.full(e.size, hi))
                else:
                    c = ExpressionConstraint(e, np.full(e.size, lo), np.full(e.size, hi))
                    prog.AddConstraint(c, c.vars())
        segs.append({"R": R, "h": h, "d": d, "g": g})

    def zero_derivs(seg, at_end, z):
        for order in range(1, z + 1):
            Dk = deriv_cps(seg["R"], order)
            prog.AddLinearEqualityConstraint(Dk[-1 if at_end else 0], np.zeros(n))

    first, last = segs[0], segs[-1]
    for end, seg, at_end in ((problem["source"], first, False), (problem["target"], last, True)):
        pt = np.array(subgraph(problem, end)["regions"][0]["point"], float)
        prog.AddLinearEqualityConstraint(seg["R"][-1 if at_end else 0], pt)
        c = connection(problem, last["g"]["name"], end) if at_end else connection(problem, end, first["g"]["name"])
        zero_derivs(seg, at_end, c.get("zero_derivatives", 0))
    for u, v in zip(segs, segs[1:]):
        prog.AddLinearEqualityConstraint(u["R"][-1] - v["R"][0], np.zeros(n))
        if u["g"]["name"] == v["g"]["name"]:
            order, zero = u["g"].get("continuity_order", 0), 0
        else:
            c = connection(problem, u["g"]["name"], v["g"]["name"])
            if set(c) - {"from", "to", "zero_derivatives", "subspace", "continuity_order"} or \
                    set(c.get("subspace", {"point": 0})) != {"point"}:
                raise SystemExit(f"connection {c['from']}->{c['to']}: only point subspaces are translated")
            if "subspace" in c:
                prog.AddLinearEqualityConstraint(u["R"][-1], np.array(c["subspace"]["point"], float))
            zero = c.get("zero_derivatives", 0)
            zero_derivs(u, True, zero)
            zero_derivs(v, False, zero)
            order = c.get("continuity_order", 0)
        for k in range(zero + 1, min(order, u["d"], v["d"]) + 1):
            a, b = deriv_cps(u["R"], k)[-1], deriv_cps(v["R"], k)[0]
            if restriction:  # surrogate, h0 = 1 on both sides
                prog.AddLinearEqualityConstraint(a - b, np.zeros(n))
            else:
                c = ExpressionConstraint(a * v["h"] ** k - b * u["h"] ** k, np.zeros(n), np.zeros(n))
                prog.AddConstraint(c, c.vars())
    aux = []
    if not restriction:
        md = MinimumDistanceLowerBoundConstraint(D["plant"], problem["robot"]["min_distance"], D["plant_ctx"],
                                                 None, influence)
        for k, seg in enumerate(segs):
            for i in range(1 if k > 0 else 0, samples + 1):
                s = i / samples
                if i in (0, samples):
                    q = seg["R"][0 if i == 0 else -1]
                else:
                    q = prog.NewContinuousVariables(n, f"q{k}_{i}")
                    prog.AddLinearEqualityConstraint(q - np.array(bern(seg["d"], s)) @ seg["R"], np.zeros(n))
                    aux.append((q, k, s))
                prog.AddConstraint(md, q)
    return prog, segs, aux


def to_segments(result, segs, route):
    out, t = [], 0.0
    for seg, (gname, ri) in zip(segs, route):
        h = float(result.GetSolution(seg["h"]))
        out.append({"subgraph": gname, "region": ri, "t_start": t, "duration": h,
                    "control_points": result.GetSolution(seg["R"]).tolist()})
        t += h
    return out


def snopt_counts(path):
    try:
        text = open(path).read()
    except OSError:
        return None, None
    major = re.findall(r"No\. of major iterations\s+(\d+)", text)
    minor = re.findall(r"No\. of iterations\s+(\d+)", text)
    return (int(major[-1]) if major else None), (int(minor[-1]) if minor else None)


def run_drake(problem, scene, route, args, workdir):
    import numpy as np
    from pydrake.solvers import ClarabelSolver, CommonSolverOption, SnoptSolver, SolverOptions

    t0 = time.perf_counter()
    D = build_plant(scene)
    prog, segs, aux = path_program(problem, route, D, influence=args.influence, samples=args.drake_samples)
    setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    rprog, rsegs, _ = path_program(problem, route, restriction=True)
    rres = ClarabelSolver().Solve(rprog)
    restr = time.perf_counter() - t0
    if not rres.is_success():
        return {"status": f"restriction failed: {rres.get_solution_result()}", "setup_s": setup, "restriction_s": restr}
    guess = to_segments(rres, rsegs, route)
    for seg, g in zip(segs, guess):
        prog.SetInitialGuess(seg["R"], np.array(g["control_points"]))
        prog.SetInitialGuess(seg["h"], g["duration"])
    for q, k, s in aux:
        prog.SetInitialGuess(q, evaluate(guess[k]["control_points"], [s])[0])
    snopt = SnoptSolver()
    opts = SolverOptions()
    print_file = os.path.join(workdir, "snopt.out")
    if os.path.exists(print_file):
        os.remove(print_file)
    for key, val in (("Major feasibility tolerance", 1e-6), ("Major optimality tolerance", 1e-6),
                     ("Major iterations limit", args.major_iters), ("Iterations limit", 1000000)):
        opts.SetOption(snopt.id(), key, val)
    opts.SetOption(CommonSolverOption.kPrintFileName, print_file)
    t0 = time.perf_counter()
    res = snopt.Solve(prog, None, opts)
    solve = time.perf_counter() - t0
    major, minor = snopt_counts(print_file)
    return {"status": "solved" if res.is_success() else "failed", "solution_result": str(res.get_solution_result()),
            "snopt_info": int(res.get_solver_details().info), "major_iters": major, "minor_iters": minor,
            "setup_s": setup, "restriction_s": restr, "solve_s": solve, "snopt_cost": res.get_optimal_cost(),
            "restriction_cost": rres.get_optimal_cost(), "segments": to_segments(res, segs, route),
            "restriction_segments": guess, "rows": sum(b.evaluator().num_constraints() for b in prog.GetAllConstraints()),
            "vars": prog.num_vars()}


# ------------------------------------------------------------------------------------------------
# the independent evaluation

def evaluate_traj(problem, segments, D):
    import numpy as np
    cost = 0.0
    rep = {"region_violation": 0.0, "vel_ratio": 0.0, "acc_ratio": 0.0, "C0": 0.0, "C1_rel": 0.0, "C2_rel": 0.0,
           "zero_deriv": 0.0, "milestone": 0.0}
    samples, dense = [], []
    for seg in segments:
        g = subgraph(problem, seg["subgraph"])
        R, h = np.array(seg["control_points"]), seg["duration"]
        w = g.get("costs", {})
        cost += w.get("time", 0) * h + w.get("path_length", 0) * np.linalg.norm(np.diff(R, axis=0), axis=1).sum()
        reg = g["regions"][seg["region"]]
        A, b = np.array(reg["A"]), np.array(reg["b"])
        rep["region_violation"] = max(rep["region_violation"],
                                      float((((R @ A.T) - b) / np.linalg.norm(A, axis=1)).max()))
        s = np.linspace(0, 1, max(2, int(np.ceil(h / DT))) + 1)
        vub = np.array(g["velocity_bounds"]["ub"])
        aub = np.array(next(db["ub"] for db in g["derivative_bounds"] if db["order"] == 2))
        rep["vel_ratio"] = max(rep["vel_ratio"], float((np.abs(evaluate(R, s, 1) / h) / vub).max()))
        rep["acc_ratio"] = max(rep["acc_ratio"], float((np.abs(evaluate(R, s, 2) / h ** 2) / aub).max()))
        dense.extend(evaluate(R, s))
        samples.extend(evaluate(R, np.arange(SAMPLES + 1) / SAMPLES))
    for u, v in zip(segments, segments[1:]):
        Ru, Rv = np.array(u["control_points"]), np.array(v["control_points"])
        rep["C0"] = max(rep["C0"], float(np.abs(Ru[-1] - Rv[0]).max()))
        if u["subgraph"] == v["subgraph"]:
            for k in range(1, subgraph(problem, u["subgraph"]).get("continuity_order", 0) + 1):
                x, y = evaluate(Ru, [1.0], k)[0] / u["duration"] ** k, evaluate(Rv, [0.0], k)[0] / v["duration"] ** k
                key = f"C{k}_rel"
                rep[key] = max(rep.get(key, 0.0), float(np.abs(x - y).max() / max(1.0, np.abs(x).max(), np.abs(y).max())))
        else:
            c = connection(problem, u["subgraph"], v["subgraph"])
            if "subspace" in c:
                rep["milestone"] = max(rep["milestone"], float(np.abs(Ru[-1] - c["subspace"]["point"]).max()))
            for k in range(1, c.get("zero_derivatives", 0) + 1):
                for R, hh, s in ((Ru, u["duration"], 1.0), (Rv, v["duration"], 0.0)):
                    rep["zero_deriv"] = max(rep["zero_deriv"], float(np.abs(evaluate(R, [s], k)[0]).max() / hh ** k))
    for end, seg, s in ((problem["source"], segments[0], 0), (problem["target"], segments[-1], -1)):
        pt = np.array(subgraph(problem, end)["regions"][0]["point"])
        rep["milestone"] = max(rep["milestone"], float(np.abs(np.array(seg["control_points"][s]) - pt).max()))
    rep["cost"] = float(cost)
    rep["duration"] = float(sum(s["duration"] for s in segments))
    rep["clearance_1ms"] = clearance(D, dense)
    rep["clearance_samples"] = clearance(D, samples)
    dmin = problem["robot"]["min_distance"]
    fails = [name for name, bad in (
        ("region", rep["region_violation"] > 1e-6), ("velocity", rep["vel_ratio"] > 1 + 1e-6),
        ("acceleration", rep["acc_ratio"] > 1 + 1e-6), ("C0", rep["C0"] > 1e-6),
        ("C1", rep["C1_rel"] > 1e-4), ("C2", rep["C2_rel"] > 1e-4), ("zero derivatives", rep["zero_deriv"] > 1e-4),
        ("milestones", rep["milestone"] > 1e-6), ("clearance at samples", rep["clearance_samples"] < dmin - 1e-6),
        ("penetration at 1 ms", rep["clearance_1ms"] < 0.0)) if bad]
    rep["verdict"] = "pass" if not fails else "FAIL: " + ", ".join(fails)
    return rep


# ------------------------------------------------------------------------------------------------

def fmt(x, digits=3):
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ours", default=os.path.join(REPO, "target", "release", "gcs-planner"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--json", metavar="OUT")
    ap.add_argument("--out", metavar="DIR", help="keep problem files and trajectories here")
    ap.add_argument("--major-iters", type=int, default=3000, help="SNOPT major iterations limit")
    ap.add_argument("--influence", type=float, default=0.01,
                    help="MinimumDistanceLowerBoundConstraint influence_distance_offset, m (Drake's default)")
    ap.add_argument("--drake-samples", type=int, default=SAMPLES, help="Drake's distance-sample intervals per segment")
    args = ap.parse_args(argv)
    ensure_drake_venv(__file__, argv)
    from importlib import metadata

    ie.BIN = os.path.abspath(args.ours)
    if not os.path.exists(ie.BIN):
        sys.exit(f"no gcs-planner binary at {ie.BIN} (build it, or pass --ours)")
    out_dir = args.out or tempfile.mkdtemp(prefix="gcs-fallen-bin-")
    os.makedirs(out_dir, exist_ok=True)
    load0 = os.getloadavg()[0]
    problem, scene = fallen_bin_problem(out_dir)

    ours_runs, drake_runs, route = [], [], None
    for r in range(args.reps):  # alternating, so that both sides see the same drift of the machine
        log(f"[ours] rep {r + 1}/{args.reps} ...")
        tr = json.load(open(ie.run("fallen_bin", problem, out_dir)["traj"]))
        ours_runs.append({"status": tr["status"], "total_s": tr["timing_s"]["total"],
                          "nonlinear_s": tr["timing_s"].get("nonlinear"), "cost": tr["cost"], "path": tr["path"],
                          "segments": tr["segments"], "check": (tr.get("check") or {}).get("passed"),
                          "scp_iterations": tr.get("stats", {}).get("scp_iterations"), "load": os.getloadavg()[0]})
        log(f"[ours] {tr['status']} cost {tr['cost']} total {tr['timing_s']['total']:.3f} s")
        if tr["status"] != "solved":
            sys.exit(f"our planner did not solve fallen_bin: {tr['status']}")
        if route is None:
            route = [(g, int(i)) for g, i in tr["path"]]
        elif [list(x) for x in route] != tr["path"]:
            log("warning: our route differs between reps; Drake keeps the first one")
        log(f"[drake] rep {r + 1}/{args.reps}: {len(route)} segments ...")
        drake_runs.append(run_drake(problem, scene, route, args, out_dir))
        d = drake_runs[-1]
        d["load"] = os.getloadavg()[0]
        log(f"[drake] {d['status']} {d.get('solution_result')} info {d.get('snopt_info')} "
            f"SNOPT {d.get('solve_s', 0):.2f} s, setup {d['setup_s']:.2f} s, restriction {d['restriction_s']:.2f} s")
    ours = ours_runs[0]
    drake = drake_runs[0]

    D = build_plant(scene)
    ev_ours = evaluate_traj(problem, ours["segments"], D)
    ev_drake = evaluate_traj(problem, drake["segments"], D) if "segments" in drake else None
    ev_restr = evaluate_traj(problem, drake["restriction_segments"], D) if "restriction_segments" in drake else None
    med = lambda runs, key: statistics.median([r[key] for r in runs]) if all(r.get(key) is not None for r in runs) else None  # noqa: E731
    o_total, o_nl = med(ours_runs, "total_s"), med(ours_runs, "nonlinear_s")
    d_solve, d_setup, d_restr = med(drake_runs, "solve_s"), med(drake_runs, "setup_s"), med(drake_runs, "restriction_s")
    load1 = os.getloadavg()[0]

    print(f"fallen bin (thesis 4.3.2), route of {len(route)} segments; Drake {metadata.version('drake')}, "
          f"SNOPT (major feas./opt. tol. 1e-6, major iter. limit {args.major_iters}); ours {ie.BIN}; "
          f"median of {args.reps} alternating reps; 1-min load {load0:.1f} -> {load1:.1f} on {os.cpu_count()} CPUs\n")
    if args.drake_samples != SAMPLES:
        print(f"**Drake gets {args.drake_samples} distance-sample intervals per segment, ours {SAMPLES}.**\n")
    if max(load0, load1) > 0.5 * (os.cpu_count() or 1) + 1:
        print("**Warning: the machine was busy (load average above half the CPUs + 1); times are not representative.**\n")
    head = ["side", "status", "solve s", "refine s (sum over legs)", "setup s", "restriction s", "cost", "duration s",
            "clearance 1 ms, m", "clearance at samples, m", "max abs(q')/limit", "max abs(q'')/limit",
            "SNOPT status (info)", "SNOPT major / minor iters", "check", "speed ratio Drake s / ours s"]
    print("| " + " | ".join(head) + " |\n|" + "---|" * len(head))
    rows = [("ours (gcs-planner)", ours["status"], o_total, o_nl, None, None, ev_ours, "-", "-", "pass" if ours["check"] else "FAIL", "1")]
    if ev_drake:
        ratio = f"{d_solve / o_total:.2f} (SNOPT / ours total); " \
                f"{(d_solve + d_setup + d_restr) / o_total:.2f} (setup + restriction + SNOPT / ours total)"
        rows.append(("Drake + SNOPT", drake["status"], d_solve, None, d_setup, d_restr, ev_drake,
                     f"{drake['solution_result']} ({drake['snopt_info']})",
                     f"{fmt(drake['major_iters'])} / {fmt(drake['minor_iters'])}", "-", ratio))
    for side, status, solve, refine, setup, restr, ev, snopt, iters, own, ratio in rows:
        print("| " + " | ".join([side, status, fmt(solve), fmt(refine), fmt(setup), fmt(restr), fmt(ev["cost"], 4),
                                 fmt(ev["duration"]), fmt(ev["clearance_1ms"], 4), fmt(ev["clearance_samples"], 4),
                                 fmt(ev["vel_ratio"]), fmt(ev["acc_ratio"]), snopt, iters,
                                 f"{ev['verdict']} (planner's own checker: {own})" if own != "-" else ev["verdict"],
                                 ratio]) + " |")
    if not ev_drake:
        print(f"| Drake + SNOPT | {drake['status']} |" + " - |" * (len(head) - 2))
    print(f"\n- our reported cost {ours['cost']:.4f}; Drake's SNOPT objective {drake.get('snopt_cost')}; "
          f"restriction (Drake's start) cost {drake.get('restriction_cost')}, its clearance at samples "
          f"{fmt(ev_restr and ev_restr['clearance_samples'], 4)} m, max abs(q'')/limit {fmt(ev_restr and ev_restr['acc_ratio'])}")
    print(f"- Drake's program: {drake.get('vars')} variables, {drake.get('rows')} constraint rows; "
          f"route {' '.join(f'{g}[{r}]' for g, r in route)}")
    for name, ev in (("ours", ev_ours), ("Drake", ev_drake)):
        if ev:
            print(f"- check {name}: region {ev['region_violation']:.2e}, C0 {ev['C0']:.2e}, C1 {ev['C1_rel']:.2e}, "
                  f"C2 {ev['C2_rel']:.2e}, zero derivatives {ev['zero_deriv']:.2e}, milestones {ev['milestone']:.2e}")
    if args.json:
        json.dump({"problem_dir": out_dir, "route": route, "ours_runs": ours_runs, "drake_runs": drake_runs,
                   "eval": {"ours": ev_ours, "drake": ev_drake, "restriction": ev_restr}}, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
