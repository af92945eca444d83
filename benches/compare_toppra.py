#!/usr/bin/env python3
"""GCS + TOPP baseline: compare `gcs-planner retime` (TOPP-RA in Rust) with the `toppra` package.

Usage:
  python3 benches/compare_toppra.py [PROBLEM.json] [--per-segment 100] [--amax 1] [--vmax V]
                                    [--reps 3] [--ours PATH] [--json OUT.json]

PROBLEM defaults to tests/data/benchmarks/2d_gcs.json in the repository (found from this
script's location). The script

1. creates, if missing, a venv at ${GCS_TOPPRA_VENV:-~/.cache/gcs-planner/toppra-venv} with
   `pip install toppra==0.6.10` (override with GCS_TOPPRA_PIP_SPEC) and re-executes itself in it;
2. runs `gcs-planner plan PROBLEM --out traj.json` (building target/release/gcs-planner with
   `cargo build --release` if it is missing; --ours overrides the binary);
3. runs `gcs-planner retime PROBLEM traj.json --grid N --max-acceleration A` for each junction mode
   (continuous, pointwise) and discretization scheme (collocation, interpolation), N = per-segment * K;
4. runs toppra's TOPPRA (seidel solver wrapper) on *the same geometric path*: the planned Bézier
   segments back to back, segment k on s in [k, k+1] (BezierPath below, evaluated at s = k on
   segment k, as ours in pointwise mode), JointVelocityConstraint from the problem (or --vmax),
   JointAccelerationConstraint(+-A) with the same scheme, and the same N + 1 uniform grid points;
5. prints a markdown table: durations, ratios ours/toppra (same scheme, pointwise junctions),
   the max difference of the s-dot profiles on the grid, and wall times (median of --reps).

toppra only sees the path at grid points, like our pointwise mode: it passes the corners of a
polyline at speed (the velocity jumps there). Our continuous mode keeps q-dot continuous and stops
at corners; the `check` column is our independent check of each result (second differences of the
positions reveal the jumps).
"""
import argparse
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
DEFAULT_PROBLEM = os.path.join(REPO, "tests", "data", "benchmarks", "2d_gcs.json")
DEFAULT_VENV = os.path.join(os.path.expanduser("~"), ".cache", "gcs-planner", "toppra-venv")
TOPPRA_PIP_SPEC = os.environ.get("GCS_TOPPRA_PIP_SPEC", "toppra==0.6.10")
# GCS + TOPP on 2d_gcs in the thesis (toppra 0.6.10, |v| <= 2, |a| <= 1 per axis).
THESIS = {"2d_gcs": 16.75}


def log(*args):
    print(*args, file=sys.stderr, flush=True)


def venv_dir():
    return os.path.abspath(os.environ.get("GCS_TOPPRA_VENV") or DEFAULT_VENV)


def ensure_venv(argv):
    """Re-exec inside the toppra venv (creating it if needed) unless already running there."""
    venv = venv_dir()
    py = os.path.join(venv, "bin", "python")
    if os.path.abspath(sys.prefix) == venv:
        return
    if not os.path.exists(py):
        log(f"creating {venv} with {TOPPRA_PIP_SPEC} ...")
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
        subprocess.run([py, "-m", "pip", "install", "-q", TOPPRA_PIP_SPEC], check=True)
    else:
        ok = subprocess.run([py, "-c", "import toppra"], capture_output=True).returncode == 0
        if not ok:
            log(f"installing {TOPPRA_PIP_SPEC} into {venv} ...")
            subprocess.run([py, "-m", "pip", "install", "-q", TOPPRA_PIP_SPEC], check=True)
    os.execv(py, [py, os.path.abspath(__file__)] + argv)


def ours_binary(path):
    if path:
        return path
    exe = os.path.join(REPO, "target", "release", "gcs-planner")
    if not os.path.exists(exe):
        log("building target/release/gcs-planner ...")
        subprocess.run(["cargo", "build", "--release"], cwd=REPO, check=True)
    return exe


def run(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip().splitlines()[-1:]}")
    return wall, p.stdout


# --------------------------------------------------------------------------------------------------
# The geometric path for toppra


def make_path_class(np, toppra):
    from math import comb

    class BezierPath(toppra.interpolator.AbstractGeometricPath):
        """The planned trajectory's segments back to back: segment k covers s in [k, k+1] with local
        parameter sigma = s - k, q(s) = r_k(sigma), q'(s) = r_k'(sigma), q''(s) = r_k''(sigma). At an
        interior integer s = k the segment k is used (right-continuous), at s = K the last one."""

        def __init__(self, segments):
            self.cps = [np.array(s["control_points"], dtype=float) for s in segments]  # (d+1, n)
            self.K = len(self.cps)
            self.n = self.cps[0].shape[1]
            # Power basis: r(sigma) = sum_m c_m sigma^m, from the Bernstein form.
            self.coef = []
            for P in self.cps:
                d = P.shape[0] - 1
                C = np.zeros((d + 1, self.n))
                for m in range(d + 1):
                    for i in range(m + 1):
                        C[m] += comb(d, m) * comb(m, i) * (-1) ** (m - i) * P[i]
                self.coef.append(C)

        def __call__(self, ss, order=0):
            scalar = np.isscalar(ss)
            ss = np.atleast_1d(np.asarray(ss, dtype=float))
            k = np.clip(np.floor(ss), 0, self.K - 1).astype(int)
            sig = np.clip(ss - k, 0.0, 1.0)
            out = np.zeros((len(ss), self.n))
            for seg in np.unique(k):
                idx = np.nonzero(k == seg)[0]
                C = self.coef[seg]
                x = sig[idx]
                for m in range(order, C.shape[0]):
                    fall = 1.0
                    for r in range(order):
                        fall *= m - r
                    out[idx] += fall * np.outer(x ** (m - order), C[m])
            return out[0] if scalar else out

        @property
        def dof(self):
            return self.n

        @property
        def path_interval(self):
            return np.array([0.0, float(self.K)])

        @property
        def duration(self):
            return float(self.K)

    return BezierPath


def toppra_retime(np, toppra, path, vlim, alim, grid, scheme):
    """Returns (duration, sd_vec, seconds) for TOPPRA on `grid`; duration from the grid as ours."""
    import toppra.constraint as constraint
    import toppra.algorithm as algo

    dt = (constraint.DiscretizationType.Collocation if scheme == "collocation"
          else constraint.DiscretizationType.Interpolation)
    t0 = time.perf_counter()
    pc_vel = constraint.JointVelocityConstraint(vlim)
    pc_acc = constraint.JointAccelerationConstraint(alim, discretization_scheme=dt)
    inst = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid, solver_wrapper="seidel",
                       parametrizer="ParametrizeConstAccel")
    out = inst.compute_parameterization(0.0, 0.0)
    seconds = time.perf_counter() - t0
    sd = out[1]
    if sd is None or np.isnan(sd).any():
        return None, None, seconds
    sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
    duration = float(np.sum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:])))
    return duration, sd, seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problem", nargs="?", default=DEFAULT_PROBLEM)
    ap.add_argument("--per-segment", type=int, default=100, help="grid intervals per segment (default 100)")
    ap.add_argument("--amax", type=float, default=1.0, help="|a_j| <= AMAX per joint (default 1)")
    ap.add_argument("--vmax", type=float, default=None, help="|v_j| <= VMAX (default: the problem's bounds)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--ours", default=None, help="path of the gcs-planner binary")
    ap.add_argument("--json", default=None, help="dump the raw numbers here")
    args = ap.parse_args()

    import numpy as np
    import toppra
    import importlib.metadata as md

    version = md.version("toppra")
    print(f"toppra {version} (numpy {np.__version__}, python {sys.version.split()[0]}, venv {sys.prefix})")
    import logging
    logging.getLogger("toppra").setLevel(logging.WARNING)

    exe = ours_binary(args.ours)
    problem_path = os.path.abspath(args.problem)
    name = os.path.splitext(os.path.basename(problem_path))[0]
    with open(problem_path) as f:
        problem = json.load(f)
    tmp = tempfile.mkdtemp(prefix="compare_toppra_")
    try:
        traj_path = os.path.join(tmp, "traj.json")
        plan_wall, _ = run([exe, "plan", problem_path, "--out", traj_path])
        with open(traj_path) as f:
            traj = json.load(f)
        segments = traj["segments"]
        K = len(segments)
        N = args.per_segment * K
        n = problem["dimension"]
        log(f"{name}: planned {traj['status']}, {K} segments, duration {traj['duration']:.4f} s "
            f"({plan_wall:.2f} s wall)")

        # Velocity bounds: --vmax, else the (single) bounds of the segments' subgraphs.
        subgraphs = {s["name"]: s for s in problem["subgraphs"]}
        defaults = problem.get("defaults", {})
        if args.vmax is not None:
            vlim = np.array([[-args.vmax, args.vmax]] * n)
        else:
            vbs = []
            for s in segments:
                sg = subgraphs[s["subgraph"]]
                vb = sg.get("velocity_bounds", defaults.get("velocity_bounds"))
                if vb is None:
                    raise SystemExit(f"subgraph {s['subgraph']} has no velocity_bounds; give --vmax")
                vbs.append((tuple(vb["lb"]), tuple(vb["ub"])))
            if len(set(vbs)) != 1:
                raise SystemExit("segments have different velocity bounds; give --vmax")
            vlim = np.array(list(zip(vbs[0][0], vbs[0][1])), dtype=float)
        alim = np.array([[-args.amax, args.amax]] * n)
        extra = ["--max-acceleration", repr(args.amax)]
        if args.vmax is not None:
            extra += ["--max-velocity", repr(args.vmax)]

        BezierPath = make_path_class(np, toppra)
        path = BezierPath(segments)
        grid = np.array([i * K / N for i in range(N + 1)], dtype=float)
        grid[-1] = float(K)

        rows = []
        raw = {"problem": problem_path, "toppra": version, "K": K, "N": N, "runs": []}
        toppra_by_scheme = {}
        for scheme in ("collocation", "interpolation"):
            durs, secs, sd = [], [], None
            for _ in range(max(1, args.reps)):
                d, sd, s = toppra_retime(np, toppra, path, vlim, alim, grid, scheme)
                durs.append(d)
                secs.append(s)
            toppra_by_scheme[scheme] = (durs[-1], sd)
            rows.append({"who": f"toppra {version}", "junctions": "pointwise", "scheme": scheme,
                         "points": N + 1, "duration": durs[-1], "wall": statistics.median(secs),
                         "inproc": statistics.median(secs), "check": "-", "sd": sd})
            for junctions in ("pointwise", "continuous"):
                out_path = os.path.join(tmp, f"retimed_{junctions}_{scheme}.json")
                walls, inproc = [], []
                for _ in range(max(1, args.reps)):
                    wall, stdout = run([exe, "retime", problem_path, traj_path, "--out", out_path,
                                        "--grid", str(N), "--junctions", junctions, "--scheme", scheme]
                                       + extra)
                    walls.append(wall)
                    with open(out_path) as f:
                        res = json.load(f)
                    inproc.append(res["timing_s"]["retime"])
                c = res["check"]
                rows.append({"who": "ours", "junctions": junctions, "scheme": scheme,
                             "points": len(res["grid"]["s"]), "duration": res["duration"],
                             "wall": statistics.median(walls), "inproc": statistics.median(inproc),
                             "check": ("passed" if c["passed"] else "FAILED")
                             + f" (v {c['max_velocity_ratio']:.3f}, a {c['max_acceleration_ratio']:.3f}, "
                               f"fd {c['max_fd_acceleration_ratio']:.3g})",
                             "sd": np.array(res["grid"]["sdot"]), "stops": len(res["stops"])})

        ref = THESIS.get(name) if (args.amax == 1.0 and args.vmax in (None, 2.0)) else None
        print()
        print(f"### {name}: GCS path ({K} segments) retimed under |v| <= {vlim[:, 1].tolist()}, "
              f"|a| <= {args.amax}; grid N = {N} ({args.per_segment} per segment)")
        print()
        head = ["retimer", "junctions", "scheme", "grid pts", "duration s", "ours / toppra",
                "max |sd - sd_toppra|"]
        if ref:
            head.append(f"vs thesis {ref} s")
        head += ["retime wall s (process)", "in-process s", "our check"]
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            tdur, tsd = toppra_by_scheme[r["scheme"]]
            ratio = r["duration"] / tdur if (tdur and r["duration"]) else float("nan")
            if r["junctions"] == "pointwise" and r["sd"] is not None and tsd is not None \
                    and len(r["sd"]) == len(tsd):
                sdiff = f"{float(np.max(np.abs(r['sd'] - tsd))):.2e}"
            else:
                sdiff = "-"
            cells = [r["who"], r["junctions"], r["scheme"], str(r["points"]),
                     f"{r['duration']:.4f}" if r["duration"] else "failed",
                     "-" if r["who"] != "ours" else f"{ratio:.5f}", sdiff if r["who"] == "ours" else "-"]
            if ref:
                cells.append(f"{(r['duration'] / ref - 1) * 100:+.2f} %" if r["duration"] else "-")
            cells += [f"{r['wall']:.4f}", f"{r['inproc']:.4f}", r["check"]]
            print("| " + " | ".join(cells) + " |")
            raw["runs"].append({k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in r.items()
                                if k != "sd"})
        print()
        print("toppra's wall time is the TOPPRA construction plus compute_parameterization in this "
              "process; ours is the whole `gcs-planner retime` process (file reading, check, 201 samples, "
              "JSON writing) and, in-process, the retiming alone. Durations use "
              "sum 2*ds/(sd_i + sd_i+1) on the grid for both.")
        if args.json:
            with open(args.json, "w") as f:
                json.dump(raw, f, indent=1)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    ensure_venv(sys.argv[1:])
    main()
