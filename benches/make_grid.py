#!/usr/bin/env python3
"""Write synthetic format-1 benchmark problems: k x k grids of overlapping 2-D boxes.

Usage: python3 benches/make_grid.py OUTDIR [--sizes 5 10 20] [--seed 0]

For each k it writes OUTDIR/grid_{k*k}.json (grid_25.json, grid_100.json, grid_400.json by default):

* cell (i, j) is the unit square [i, i+1] x [j, j+1], inflated by INFLATE = 0.1 on every side, so
  4-neighbours overlap in 0.2-wide strips and diagonal neighbours in 0.2 x 0.2 squares (the region graph
  of the kept cells is 8-connected);
* about REMOVE_FRACTION of the cells are removed, picked with random.Random(seed) (deterministic on
  every platform and Python version), so the graph looks like a maze; a cell is removed only if the
  kept cells stay 4-connected, so there are no islands and a start -> goal path always exists. The
  first cell (0, 0) and the last cell (k-1, k-1) are never removed;
* like ../shared/benchmarks/2d_gcs.json: one "main" subgraph of order 6, h_min 1e-6, h_max 20,
  time + path-length cost (weight 1), velocity bounds +-2; point source at the centre of the first cell,
  point target at the centre of the last; connections source -> main and main -> target;
  solver {nonlinear: false, max_rounded_paths: 5, max_rounding_trials: 100, seed: 0}.

The file name counts the grid (k*k); the actual number of regions is k*k minus the removed cells.
Only standard-library Python is used. The files hold only format-1 keys (the parser rejects unknown
keys), so no description field.
"""
import argparse
import json
import os
import random
import sys

INFLATE = 0.1
REMOVE_FRACTION = 0.35
DEFAULT_SIZES = (5, 10, 20)


def _connected(kept, start):
    """True if every kept cell is reachable from start through 4-neighbours."""
    seen = {start}
    stack = [start]
    while stack:
        i, j = stack.pop()
        for c in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if c in kept and c not in seen:
                seen.add(c)
                stack.append(c)
    return len(seen) == len(kept)


def grid_cells(k, seed=0, remove_fraction=REMOVE_FRACTION):
    """Return the kept cells of the k x k grid, sorted row-major by (j, i)."""
    rng = random.Random(f"gcs-planner grid k={k} seed={seed}")
    start, goal = (0, 0), (k - 1, k - 1)
    kept = {(i, j) for i in range(k) for j in range(k)}
    candidates = sorted(kept - {start, goal})
    rng.shuffle(candidates)
    target_removed = int(round(remove_fraction * k * k))
    removed = 0
    for c in candidates:
        if removed >= target_removed:
            break
        kept.discard(c)
        if _connected(kept, start):
            removed += 1
        else:
            kept.add(c)
    return sorted(kept, key=lambda c: (c[1], c[0]))


def _num(x):
    # Round away float noise such as 2.9000000000000004; keep integers as ints.
    x = round(x, 9)
    return int(x) if x == int(x) else x


def make_problem(k, seed=0, remove_fraction=REMOVE_FRACTION):
    cells = grid_cells(k, seed, remove_fraction)
    regions = [
        {"lb": [_num(i - INFLATE), _num(j - INFLATE)],
         "ub": [_num(i + 1 + INFLATE), _num(j + 1 + INFLATE)]}
        for (i, j) in cells
    ]
    return {
        "format": "gcs-planner/problem@1",
        "dimension": 2,
        "subgraphs": [
            {"name": "source", "order": 0, "regions": [{"point": [0.5, 0.5]}]},
            {
                "name": "main",
                "order": 6,
                "h_min": 1e-06,
                "h_max": 20,
                "regions": regions,
                "edges": "intersecting",
                "costs": {"time": 1.0, "path_length": 1.0},
                "velocity_bounds": {"lb": [-2, -2], "ub": [2, 2]},
            },
            {"name": "target", "order": 0, "regions": [{"point": [_num(k - 0.5), _num(k - 0.5)]}]},
        ],
        "connections": [
            {"from": "source", "to": "main"},
            {"from": "main", "to": "target"},
        ],
        "source": "source",
        "target": "target",
        "solver": {"nonlinear": False, "max_rounded_paths": 5, "max_rounding_trials": 100, "seed": 0},
    }


def write_grids(outdir, sizes=DEFAULT_SIZES, seed=0, quiet=False, remove_fraction=REMOVE_FRACTION):
    """Write grid_{k*k}.json (or full_grid_{k*k}.json when nothing is removed) for every k in
    sizes; return the list of paths."""
    os.makedirs(outdir, exist_ok=True)
    paths = []
    for k in sizes:
        problem = make_problem(k, seed, remove_fraction)
        stem = "full_grid" if remove_fraction == 0 else "grid"
        path = os.path.join(outdir, f"{stem}_{k * k}.json")
        with open(path, "w") as f:
            json.dump(problem, f, indent=1)
            f.write("\n")
        paths.append(path)
        if not quiet:
            n = len(problem["subgraphs"][1]["regions"])
            print(f"{path}: {k}x{k} grid, {n} regions ({k * k - n} removed)", file=sys.stderr)
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES),
                    help="grid side lengths k (default: 5 10 20)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the cell removal (default 0)")
    ap.add_argument("--remove-fraction", type=float, default=REMOVE_FRACTION,
                    help="fraction of cells removed (default 0.35; 0 writes full_grid_{k*k}.json with k*k regions)")
    args = ap.parse_args(argv)
    write_grids(args.outdir, args.sizes, args.seed, remove_fraction=args.remove_fraction)


if __name__ == "__main__":
    main()
