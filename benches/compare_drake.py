#!/usr/bin/env python3
"""Compare gcs-planner with Drake's GcsTrajectoryOptimization on format-1 problem files.

Usage:
  python3 benches/compare_drake.py [FILE.json ...] [--only NAME ...] [--reps 3] [--rounds 1] [--all]
                                   [--drake-only | --ours-only] [--ours PATH] [--json OUT.json]

With no FILE it runs every *.json in tests/data/benchmarks plus the grids
of benches/make_grid.py written to a temporary directory. By default problems with solver.nonlinear
true are skipped (--all includes them).

Drake side: the script creates, if missing, a venv at ${GCS_DRAKE_VENV:-~/.cache/gcs-planner/drake-venv}
with `pip install drake==1.51.1` (override with GCS_DRAKE_PIP_SPEC) and re-executes itself inside it.
Each problem is translated into pydrake.planning.GcsTrajectoryOptimization (see translate() and
benches/README.md for the mapping and its caveats) and SolvePath is timed with time.perf_counter,
median of --reps, with a new GcsTrajectoryOptimization for every rep.

Our side: `target/release/gcs-planner plan FILE --out OUT.json` (built with `cargo build --release`
if missing; --ours overrides the path), whole-process wall time and the in-process timing_s.total,
median of --reps, each rep a new process ("ours total s": cold caches, thread pool started inside the
timed call). Drake is timed warm, in one process; so ours is also timed warm: `gcs-planner bench
--reps N+1` in one process, the first rep left out, median ("ours warm total s", "speed ratio warm"). Our route ("path") is then re-solved with Drake's SolveConvexRestriction
(--no-cross-check turns that off), so that a cost gap can be put down to the route or to the model.

With --rounds K > 1 each problem is measured in K alternating rounds (Drake's reps, then our cold
and warm reps, K times) and every median is taken over the pooled samples: this machine's speed
drifts by tens of percent within minutes, and alternating puts both sides through the same drift.

Prints a markdown table on stdout (progress on stderr); --json dumps the raw numbers.
"""
import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEFAULT_BENCH_DIR = os.path.join(REPO, "tests", "data", "benchmarks")
FORMAT = "gcs-planner/problem@1"


def log(*args):
    print(*args, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------------------------------
# venv bootstrap


from drake_venv import DEFAULT_VENV, DRAKE_PIP_SPEC, ensure_drake_venv, venv_dir  # noqa: E402,F401


# --------------------------------------------------------------------------------------------------
# format 1 -> Drake


class NotExpressible(Exception):
    """The problem uses a feature that Drake's GcsTrajectoryOptimization cannot express."""


class Unsupported(Exception):
    """The file is not valid format 1 as far as this script understands it."""


SUBGRAPH_KEYS = {"name", "order", "h_min", "h_max", "regions", "edges", "costs", "velocity_bounds",
                 "derivative_bounds", "continuity_order"}
DEFAULT_KEYS = {"costs", "velocity_bounds", "derivative_bounds", "continuity_order"}
CONNECTION_KEYS = {"from", "to", "zero_derivatives", "subspace", "velocity_bounds", "continuity_order"}
TOP_KEYS = {"format", "dimension", "subgraphs", "connections", "source", "target", "obstacles",
            "min_distance", "sample_step", "solver", "defaults"}
SOLVER_KEYS = {"nonlinear", "max_rounded_paths", "max_rounding_trials", "seed", "time_limit_s"}
COST_KEYS = {"time", "path_length", "derivative_regularization"}


def _check_keys(obj, allowed, where):
    if not isinstance(obj, dict):
        raise Unsupported(f"{where}: expected an object")
    unknown = sorted(set(obj) - allowed)
    if unknown:
        raise Unsupported(f"{where}: unknown key(s) {unknown}")


def make_set(r, n, where):
    import numpy as np
    from pydrake.geometry.optimization import HPolyhedron, Point, VPolytope

    keys = set(r) if isinstance(r, dict) else None
    if keys == {"point"}:
        s = Point(np.asarray(r["point"], dtype=float))
    elif keys == {"lb", "ub"}:
        s = HPolyhedron.MakeBox(np.asarray(r["lb"], dtype=float), np.asarray(r["ub"], dtype=float))
    elif keys == {"A", "b"}:
        s = HPolyhedron(np.asarray(r["A"], dtype=float), np.asarray(r["b"], dtype=float))
    elif keys == {"vertices"}:
        s = HPolyhedron(VPolytope(np.asarray(r["vertices"], dtype=float).T))
    else:
        raise Unsupported(f"{where}: a region is one of point | lb+ub | A+b | vertices, got {r!r:.80}")
    if s.ambient_dimension() != n:
        raise Unsupported(f"{where}: dimension {s.ambient_dimension()} != {n}")
    return s


def problem_info(problem):
    """Cheap facts that do not need Drake."""
    solver = problem.get("solver", {})
    regions = sum(len(sg["regions"]) for sg in problem["subgraphs"] if sg.get("order", 0) > 0)
    return {"nonlinear": bool(solver.get("nonlinear", False)), "regions": regions}


def translate(problem):
    """Build a GcsTrajectoryOptimization for a format-1 problem.

    Returns (gcs, subgraphs_by_name, edges_between, notes). Raises NotExpressible or Unsupported.
    notes lists every place where the translation is not one-to-one.
    """
    import numpy as np
    from pydrake.planning import GcsTrajectoryOptimization

    notes = []
    _check_keys(problem, TOP_KEYS, "problem")
    if problem.get("format") != FORMAT:
        raise Unsupported(f"format is {problem.get('format')!r}, expected {FORMAT!r}")
    n = int(problem["dimension"])
    solver = problem.get("solver", {})
    _check_keys(solver, SOLVER_KEYS, "solver")
    nonlinear = bool(solver.get("nonlinear", False))
    defaults = problem.get("defaults", {})
    _check_keys(defaults, DEFAULT_KEYS, "defaults")
    if problem.get("obstacles"):
        notes.append("obstacles/min_distance ignored (no minimum-distance constraint in Drake's GCS)")
    if "time_limit_s" in solver:
        notes.append("solver.time_limit_s ignored")

    gcs = GcsTrajectoryOptimization(n)
    by_name = {}
    for si, sg in enumerate(problem["subgraphs"]):
        where = f"subgraphs[{si}]"
        _check_keys(sg, SUBGRAPH_KEYS, where)
        name = sg["name"]
        if name in by_name:
            raise Unsupported(f"{where}: duplicate name {name!r}")
        order = int(sg["order"])
        regions = [make_set(r, n, f"{where}.regions[{ri}]") for ri, r in enumerate(sg["regions"])]
        if order == 0:
            # Point-like subgraphs: duration 0 (as the anchors and the format say).
            if sg.get("h_min", 0) != 0 or sg.get("h_max", 0) != 0:
                notes.append(f"{name}: order 0, h_min/h_max forced to 0")
            h_min = h_max = 0.0
        else:
            # Drake's defaults; every benchmark file sets both explicitly.
            h_min = float(sg.get("h_min", 1e-6))
            h_max = float(sg.get("h_max", 20.0))
        edges = sg.get("edges", "intersecting")
        if edges == "intersecting":
            sub = gcs.AddRegions(regions, order=order, h_min=h_min, h_max=h_max, name=name)
        elif isinstance(edges, list):
            pairs = [(int(i), int(j)) for i, j in edges]
            sub = gcs.AddRegions(regions, edges_between_regions=pairs, order=order, h_min=h_min,
                                 h_max=h_max, name=name)
        else:
            raise Unsupported(f"{where}.edges: {edges!r}")
        by_name[name] = sub

        def eff(key):
            return sg[key] if key in sg else defaults.get(key)

        if order == 0:
            given = [k for k in ("costs", "velocity_bounds", "derivative_bounds", "continuity_order")
                     if k in sg]
            if given:
                notes.append(f"{name}: {given} ignored on an order-0 subgraph")
            continue

        costs = eff("costs") or {}
        _check_keys(costs, COST_KEYS, f"{where}.costs")
        if costs.get("time"):
            sub.AddTimeCost(float(costs["time"]))
        if costs.get("path_length"):
            sub.AddPathLengthCost(float(costs["path_length"]))
        if costs.get("derivative_regularization"):
            raise NotExpressible("derivative_regularization (Drake has no order-n regularization cost)")

        vb = eff("velocity_bounds")
        if vb:
            sub.AddVelocityBounds(np.asarray(vb["lb"], float), np.asarray(vb["ub"], float))

        for db in eff("derivative_bounds") or []:
            k = int(db["order"])
            if k == 1:
                sub.AddVelocityBounds(np.asarray(db["lb"], float), np.asarray(db["ub"], float))
            elif nonlinear:
                sub.AddNonlinearDerivativeBounds(np.asarray(db["lb"], float), np.asarray(db["ub"], float), k)
                if float(db.get("h0", 1.0)) != 1.0:
                    notes.append(f"{name}: derivative_bounds h0={db['h0']} but Drake's surrogate uses 1")
            else:
                notes.append(f"{name}: derivative_bounds order {k} skipped (solver.nonlinear is false)")

        ck = eff("continuity_order")
        if ck:
            for k in range(1, int(ck) + 1):
                if nonlinear:
                    sub.AddContinuityConstraints(k)  # q(t) continuity: nonlinear, surrogate in relaxation
                else:
                    sub.AddPathContinuityConstraints(k)  # r(s) continuity = Drake's surrogate (h0 = 1)
            if not nonlinear:
                notes.append(f"{name}: continuity_order {ck} as AddPathContinuityConstraints (r(s), convex)")

    edges_between = []
    for ci, c in enumerate(problem.get("connections", [])):
        where = f"connections[{ci}]"
        _check_keys(c, CONNECTION_KEYS, where)
        u, v = by_name[c["from"]], by_name[c["to"]]
        subspace = make_set(c["subspace"], n, f"{where}.subspace") if "subspace" in c else None
        e = gcs.AddEdges(u, v, subspace=subspace)
        zd = int(c.get("zero_derivatives", 0))
        for k in range(1, zd + 1):
            e.AddZeroDerivativeConstraints(k)
        if "velocity_bounds" in c:
            vb = c["velocity_bounds"]
            e.AddVelocityBounds(np.asarray(vb["lb"], float), np.asarray(vb["ub"], float))
        ck = int(c.get("continuity_order", 0))
        for k in range(1, ck + 1):
            if nonlinear:
                e.AddContinuityConstraints(k)
            else:
                e.AddPathContinuityConstraints(k)
        if ck and not nonlinear:
            notes.append(f"{c['from']}->{c['to']}: continuity_order {ck} as AddPathContinuityConstraints")
        edges_between.append(e)
    for key in ("source", "target"):
        if problem[key] not in by_name:
            raise Unsupported(f"{key}: no subgraph named {problem[key]!r}")
        if by_name[problem[key]].size() > 1:
            notes.append(f"{key} subgraph has {by_name[problem[key]].size()} regions: "
                         f"SolvePath adds a dummy vertex and {by_name[problem[key]].size()} edges")
    return gcs, by_name, edges_between, notes


def gcs_options(problem):
    from pydrake.geometry.optimization import GraphOfConvexSetsOptions
    from pydrake.solvers import ClarabelSolver, SnoptSolver

    solver = problem.get("solver", {})
    o = GraphOfConvexSetsOptions()
    o.convex_relaxation = True
    o.preprocessing = True
    o.max_rounded_paths = int(solver.get("max_rounded_paths", 5))
    o.max_rounding_trials = int(solver.get("max_rounding_trials", 100))
    o.rounding_seed = int(solver.get("seed", 0))
    o.solver = ClarabelSolver()  # relaxation (and preprocessing, which falls back to .solver)
    o.restriction_solver = SnoptSolver() if solver.get("nonlinear") else ClarabelSolver()
    return o


def drake_route(gcs, by_name, problem, result):
    """(subgraph, region index) of every vertex on the returned path, following phi > 0.5."""
    g = gcs.graph_of_convex_sets()
    where = {}
    for name, sub in by_name.items():
        for i, v in enumerate(sub.Vertices()):
            where[v.id()] = (name, i)
    active = {}
    for e in g.Edges():
        try:
            if result.GetSolution(e.phi()) > 0.5:
                active.setdefault(e.u().id(), e.v())
        except Exception:
            return None
    src = by_name[problem["source"]].Vertices()
    starts = [v for v in src if v.id() in active]
    if not starts:
        return None
    v, route, seen = starts[0], [], set()
    while v is not None and v.id() not in seen:
        seen.add(v.id())
        if v.id() in where:
            route.append(list(where[v.id()]))
        v = active.get(v.id())
    return route


class _DrakeLog:
    """Collects pydrake's log records (spdlog is forwarded to the Python logger "drake")."""

    def __init__(self):
        import logging

        self.messages = []
        outer = self

        class H(logging.Handler):
            def emit(self, record):
                outer.messages.append(record.getMessage())

        self.handler = H()
        self.logger = logging.getLogger("drake")

    def __enter__(self):
        self.logger.addHandler(self.handler)
        self.logger.propagate = False
        return self

    def __exit__(self, *exc):
        self.logger.removeHandler(self.handler)
        self.logger.propagate = True


def run_drake(problem, reps):
    import re

    info = {}
    dlog = _DrakeLog()
    try:
        build_t, solve_t = [], []
        for _ in range(reps):
            t0 = time.perf_counter()
            gcs, by_name, edges_between, notes = translate(problem)
            opts = gcs_options(problem)
            t1 = time.perf_counter()
            with dlog:
                dlog.messages.clear()
                traj, result = gcs.SolvePath(by_name[problem["source"]], by_name[problem["target"]], opts)
            t2 = time.perf_counter()
            build_t.append(t1 - t0)
            solve_t.append(t2 - t1)
    except NotExpressible as e:
        return {"status": "n/a", "error": str(e)}
    except Exception as e:  # Unsupported, or Drake threw
        return {"status": "error", "error": f"{type(e).__name__}: {e}"}
    g = gcs.graph_of_convex_sets()
    info["vertices"] = len(g.Vertices())
    info["edges"] = len(g.Edges())
    info["edges_internal"] = {name: len(sub.Edges()) for name, sub in by_name.items()}
    info["edges_between"] = [{"from": problem["connections"][i]["from"],
                              "to": problem["connections"][i]["to"], "edges": len(e.Edges())}
                             for i, e in enumerate(edges_between)]
    info["notes"] = notes
    info["success"] = bool(result.is_success())
    info["solution_result"] = str(result.get_solution_result()).split(".")[-1]
    info["status"] = "solved" if result.is_success() else "failed"
    info["cost"] = float(result.get_optimal_cost()) if result.is_success() else None
    if result.is_success() and traj.get_number_of_segments() > 0:
        info["duration"] = float(traj.end_time() - traj.start_time())
    else:
        info["duration"] = None
    info["route"] = drake_route(gcs, by_name, problem, result) if result.is_success() else None
    info["drake_log"] = list(dlog.messages)
    for msg in dlog.messages:
        m = re.search(r"Found (\d+) unique paths", msg)
        if m:
            info["unique_rounded_paths"] = int(m.group(1))
    info["solvepath_s"] = statistics.median(solve_t)
    info["solvepath_s_all"] = solve_t
    info["build_s"] = statistics.median(build_t)
    return info


def drake_on_route(problem, route):
    """Drake's SolveConvexRestriction on a given route (our "path"), to check that a cost difference
    comes from the route and not from the translation. route: [[subgraph, region], ...] of the
    non-point segments; single-region order-0 source/target vertices are added at the ends."""
    try:
        gcs, by_name, _, _ = translate(problem)
        ends = []
        for key in ("source", "target"):
            sub = by_name[problem[key]]
            if sub.size() != 1:
                return {"status": "skipped", "error": f"{key} subgraph has {sub.size()} regions"}
            ends.append(sub.Vertices()[0])
        verts = [by_name[name].Vertices()[int(i)] for name, i in route]
        if not verts or verts[0].id() != ends[0].id():
            verts = [ends[0]] + verts
        if verts[-1].id() != ends[1].id():
            verts = verts + [ends[1]]
        t0 = time.perf_counter()
        traj, result = gcs.SolveConvexRestriction(verts, gcs_options(problem))
        t = time.perf_counter() - t0
    except Exception as e:
        return {"status": "error", "error": f"{type(e).__name__}: {e}"}
    ok = result.is_success()
    return {"status": "solved" if ok else "failed", "cost": float(result.get_optimal_cost()) if ok else None,
            "duration": float(traj.end_time() - traj.start_time()) if ok and traj.get_number_of_segments() else None,
            "restriction_s": t}


# --------------------------------------------------------------------------------------------------
# ours


def find_or_build_ours(path, explicit):
    if os.path.exists(path):
        return path, None
    if explicit:
        return None, f"--ours {path} does not exist"
    log("[ours] target/release/gcs-planner missing: cargo build --release")
    try:
        p = subprocess.run(["cargo", "build", "--release"], cwd=REPO, stdout=sys.stderr,
                           stderr=sys.stderr, timeout=1800)
    except (OSError, subprocess.TimeoutExpired) as e:
        return None, f"cargo build --release: {e}"
    if p.returncode != 0 or not os.path.exists(path):
        return None, f"cargo build --release failed (exit {p.returncode})"
    return path, None


def last_line(text):
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def run_ours(binary, path, reps, timeout, workdir):
    out = os.path.join(workdir, os.path.basename(path).rsplit(".", 1)[0] + ".traj.json")
    walls, totals, traj, err = [], [], None, None
    for _ in range(reps):
        if os.path.exists(out):
            os.remove(out)
        t0 = time.perf_counter()
        try:
            p = subprocess.run([binary, "plan", path, "--out", out], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"status": "timeout", "error": f"timeout after {timeout} s"}
        except OSError as e:
            return {"status": "error", "error": str(e)}
        walls.append(time.perf_counter() - t0)
        traj = None
        if os.path.exists(out):
            try:
                with open(out) as f:
                    traj = json.load(f)
            except (OSError, ValueError) as e:
                err = f"unreadable --out file: {e}"
        if p.returncode != 0:
            err = last_line(p.stderr) or (traj or {}).get("error") or f"exit {p.returncode}"
            break
        if traj is None:
            err = err or f"exit 0 but no trajectory written ({last_line(p.stderr) or 'no stderr'})"
            break
        t = (traj.get("timing_s") or {}).get("total")
        if isinstance(t, (int, float)):
            totals.append(float(t))
    info = {"wall_s": statistics.median(walls) if walls else None, "wall_s_all": walls,
            "total_s": statistics.median(totals) if totals else None, "total_s_all": totals}
    if traj is not None:
        info["status"] = traj.get("status")
        info["cost"] = traj.get("cost")
        info["duration"] = traj.get("duration")
        info["relaxation_cost"] = traj.get("relaxation_cost")
        info["timing_s"] = traj.get("timing_s")
        info["path"] = traj.get("path")
        info["check"] = traj.get("check")
        if traj.get("error"):
            info["error"] = traj["error"]
    if err:
        info["error"] = err
        info.setdefault("status", "error")
    elif info.get("status") == "solved":
        info["warm_total_s"], info["warm_totals_s"] = run_ours_warm(binary, path, reps, timeout, workdir)
    return info


def run_ours_warm(binary, path, reps, timeout, workdir):
    """Our planning time measured as Drake's is: repeated in one process (`gcs-planner bench`), the
    first repetition (cold caches, thread pool start) left out; median of `reps` (None on failure)."""
    out = os.path.join(workdir, "warm.json")
    try:
        subprocess.run([binary, "bench", path, "--all", "--reps", str(reps + 1), "--json", out],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=timeout * (reps + 1))
        with open(out) as f:
            totals = json.load(f)[0]["totals_s"]
    except (OSError, ValueError, KeyError, IndexError, subprocess.TimeoutExpired):
        return None, []
    return (statistics.median(totals[1:]) if len(totals) > 1 else None), totals


def pool_drake(before, now):
    """Drake's result of this round, with its SolvePath and build times pooled with `before`'s (a
    round that did not solve is reported as it is)."""
    if not before or now.get("status") != "solved":
        return now
    now["solvepath_s_all"] = before["solvepath_s_all"] + now["solvepath_s_all"]
    now["solvepath_s"] = statistics.median(now["solvepath_s_all"])
    now["build_s"] = statistics.median([before["build_s"], now["build_s"]])
    return now


def pool_ours(before, now):
    """Our result of this round, with its cold, wall and warm samples pooled with `before`'s (the
    warm samples without each process's first repetition; a round that did not solve is reported
    as it is)."""
    if not before or now.get("status") != "solved":
        return now
    for key in ("total_s", "wall_s"):
        now[key + "_all"] = before[key + "_all"] + now[key + "_all"]
        now[key] = statistics.median(now[key + "_all"]) if now[key + "_all"] else None
    warm = before.get("warm_pooled_s", before.get("warm_totals_s", [])[1:]) + now.get("warm_totals_s", [])[1:]
    now["warm_pooled_s"] = warm
    now["warm_total_s"] = statistics.median(warm) if warm else None
    return now


def verdict(check):
    if check is None:
        return "-"
    if isinstance(check, bool):
        return "pass" if check else "FAIL"
    if isinstance(check, str):
        return check
    if isinstance(check, dict):
        for key in ("verdict", "status", "result"):
            if isinstance(check.get(key), str):
                return check[key]
        for key in ("ok", "passed", "pass"):
            if isinstance(check.get(key), bool):
                return "pass" if check[key] else "FAIL"
    return json.dumps(check, separators=(",", ":"))[:60]


# --------------------------------------------------------------------------------------------------
# table


def fmt(x, digits=3):
    if x is None:
        return "-"
    if isinstance(x, float):
        if x != 0 and (abs(x) < 10 ** -digits or abs(x) >= 1e6):
            return f"{x:.{digits}g}"
        return f"{x:.{digits}f}"
    return str(x)


def esc(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def on_route(r):
    x = r.get("drake_on_ours_route")
    if not x:
        return "-"
    if x.get("status") == "solved":
        return fmt(x["cost"])
    return esc(f"{x.get('status')}: {x.get('error', '')}"[:120])


def table(rows):
    head = ["problem", "regions", "Drake edges", "Drake cost", "ours cost", "cost ratio ours/Drake",
            "Drake duration s", "ours duration s", "Drake SolvePath s", "ours total s",
            "speed ratio Drake/ours", "ours warm total s", "speed ratio warm", "ours wall s",
            "Drake build s", "ours check", "Drake cost on ours' route"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    notes = []
    for r in rows:
        d, o = r.get("drake") or {}, r.get("ours") or {}
        if d.get("status") == "solved":
            dcost = fmt(d["cost"])
        elif d:
            dcost = esc(f"{d.get('status')}: {d.get('error', d.get('solution_result', ''))}")
        else:
            dcost = "(not run)"
        if o.get("status") == "solved" and isinstance(o.get("cost"), (int, float)):
            ocost = fmt(float(o["cost"]))
        elif o:
            ocost = esc(f"{o.get('status')}: {o.get('error', '')}"[:160])
        else:
            ocost = "(not run)"
        ratio = speed = None
        if d.get("status") == "solved" and o.get("status") == "solved" and \
                isinstance(o.get("cost"), (int, float)) and d["cost"]:
            ratio = float(o["cost"]) / d["cost"]
        if d.get("solvepath_s") and o.get("total_s"):
            speed = d["solvepath_s"] / o["total_s"]
        warm = d["solvepath_s"] / o["warm_total_s"] if d.get("solvepath_s") and o.get("warm_total_s") else None
        edges = d.get("edges")
        lines.append("| " + " | ".join([
            r["name"], str(r["regions"]), fmt(edges), dcost, ocost, fmt(ratio),
            fmt(d.get("duration"), 2), fmt(o.get("duration") if o.get("status") == "solved" else None, 2),
            fmt(d.get("solvepath_s")), fmt(o.get("total_s")), fmt(speed, 2), fmt(o.get("warm_total_s")),
            fmt(warm, 2), fmt(o.get("wall_s")),
            fmt(d.get("build_s")), esc(verdict(o.get("check"))) if o else "-", on_route(r)]) + " |")
        for note in d.get("notes", []):
            notes.append(f"- {r['name']}: {note}")
        if d.get("edges_between"):
            parts = [f"{k} {v}" for k, v in d["edges_internal"].items() if v]
            parts += [f"{b['from']}->{b['to']} {b['edges']}" for b in d["edges_between"]]
            extra = ""
            if d.get("unique_rounded_paths") is not None:
                extra = f"; {d['unique_rounded_paths']} unique rounded paths"
            notes.append(f"- {r['name']}: Drake edges = " + ", ".join(parts) + extra)
    return "\n".join(lines) + ("\n\n" + "\n".join(notes) if notes else "")


# --------------------------------------------------------------------------------------------------


def main(argv):
    ap = argparse.ArgumentParser(description="Compare gcs-planner with Drake's GcsTrajectoryOptimization.")
    ap.add_argument("files", nargs="*", help="problem files (default: tests/data/benchmarks/*.json + grids)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these problems (file stems)")
    ap.add_argument("--reps", type=int, default=3, help="repetitions, median reported (default 3)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="alternate Drake's and our reps in this many rounds, pooling the samples (default 1)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--skip-nonlinear", dest="all", action="store_false", default=False,
                   help="skip problems with solver.nonlinear true (default)")
    g.add_argument("--all", dest="all", action="store_true", help="include nonlinear problems")
    m = ap.add_mutually_exclusive_group()
    m.add_argument("--drake-only", action="store_true", help="do not run gcs-planner")
    m.add_argument("--ours-only", action="store_true", help="do not run Drake (no venv needed)")
    ap.add_argument("--ours", help="path of the gcs-planner binary (default target/release/gcs-planner)")
    ap.add_argument("--timeout", type=float, default=900, help="timeout of one `plan` run in s (default 900)")
    ap.add_argument("--json", metavar="OUT", help="write the raw numbers to OUT")
    ap.add_argument("--no-cross-check", dest="cross_check", action="store_false",
                    help="do not re-solve our route with Drake's SolveConvexRestriction")
    ap.add_argument("--keep", metavar="DIR", help="keep generated grids and our trajectories in DIR")
    args = ap.parse_args(argv)

    if not args.ours_only:
        ensure_drake_venv(__file__, argv)

    workdir = args.keep or tempfile.mkdtemp(prefix="gcs-compare-")
    os.makedirs(workdir, exist_ok=True)
    files = list(args.files)
    if not files:
        files = sorted(glob.glob(os.path.join(DEFAULT_BENCH_DIR, "*.json")))
        if not files:
            log(f"warning: no *.json in {DEFAULT_BENCH_DIR}")
        sys.path.insert(0, HERE)
        import make_grid
        files += make_grid.write_grids(os.path.join(workdir, "grids"), quiet=True)
    if args.only:
        wanted = set(args.only)
        files = [f for f in files if os.path.basename(f).rsplit(".", 1)[0] in wanted]
        missing = wanted - {os.path.basename(f).rsplit(".", 1)[0] for f in files}
        if missing:
            log(f"warning: --only names not found: {sorted(missing)}")

    ours_bin, ours_err = None, None
    if not args.drake_only:
        explicit = args.ours is not None
        ours_bin, ours_err = find_or_build_ours(
            os.path.abspath(args.ours or os.path.join(REPO, "target", "release", "gcs-planner")), explicit)

    env = {"python": sys.version.split()[0], "reps": args.reps, "ours_binary": ours_bin,
           "loadavg_start": os.getloadavg()[0], "cpus": os.cpu_count()}
    if not args.ours_only:
        from importlib import metadata
        env["drake"] = metadata.version("drake")
        env["venv"] = venv_dir()

    rows, skipped = [], []
    for path in files:
        name = os.path.basename(path).rsplit(".", 1)[0]
        try:
            with open(path) as f:
                problem = json.load(f)
            info = problem_info(problem)
        except (OSError, ValueError, KeyError, TypeError) as e:
            rows.append({"name": name, "file": path, "regions": "?",
                         "drake": {"status": "error", "error": f"cannot read: {e}"}})
            continue
        if info["nonlinear"] and not args.all:
            skipped.append(name)
            continue
        row = {"name": name, "file": path, "regions": info["regions"], "nonlinear": info["nonlinear"]}
        for k in range(max(1, args.rounds)):
            # Later rounds only for a side whose earlier rounds solved.
            again = lambda side: k == 0 or (row.get(side) or {}).get("status") == "solved"  # noqa: E731
            if not args.ours_only and again("drake"):
                log(f"[drake] {name} (round {k + 1}) ...")
                row["drake"] = pool_drake(row.get("drake"), run_drake(problem, args.reps))
                d = row["drake"]
                log(f"[drake] {name}: {d.get('status')} cost={d.get('cost')} "
                    f"SolvePath={d.get('solvepath_s')} edges={d.get('edges')} {d.get('error', '')}")
            if not args.drake_only and ours_bin and again("ours"):
                log(f"[ours] {name} (round {k + 1}) ...")
                row["ours"] = pool_ours(row.get("ours"), run_ours(ours_bin, path, args.reps, args.timeout, workdir))
        if not args.drake_only:
            if ours_bin:
                o = row["ours"]
                log(f"[ours] {name}: {o.get('status')} cost={o.get('cost')} total={o.get('total_s')} "
                    f"{o.get('error', '')}")
                if args.cross_check and not args.ours_only and o.get("status") == "solved" \
                        and o.get("path") and (row.get("drake") or {}).get("status") in ("solved", "failed"):
                    row["drake_on_ours_route"] = drake_on_route(problem, o["path"])
                    log(f"[drake] {name} on our route: {row['drake_on_ours_route']}")
            else:
                row["ours"] = {"status": "error", "error": ours_err}
        rows.append(row)

    env["loadavg_end"] = os.getloadavg()[0]
    print(f"Drake {env.get('drake', '-')} (Clarabel relaxation; restriction Clarabel, SNOPT if nonlinear), "
          f"median of {args.reps}{f' × {args.rounds} alternating rounds' if args.rounds > 1 else ''}; "
          f"ours: {ours_bin or '-'}; 1-min load average "
          f"{env['loadavg_start']:.1f} -> {env['loadavg_end']:.1f} on {env['cpus']} CPUs\n")
    if max(env["loadavg_start"], env["loadavg_end"]) > 0.5 * (env["cpus"] or 1):
        print("**Warning: the machine was busy during the run (load average above half the CPUs); "
              "times are not representative.**\n")
    print(table(rows))
    if skipped:
        print(f"\nSkipped (solver.nonlinear true; --all includes them): {', '.join(skipped)}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"env": env, "rows": rows, "skipped": skipped}, f, indent=1)
            f.write("\n")
    if not args.keep:
        shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
