#!/usr/bin/env bash
# Time and peak memory of `gcs-planner plan` against the number of regions: full k×k grids of
# overlapping boxes (25, 100, 400 regions) and the maze grids, one process per problem.
# Usage: benches/scaling.sh [REPS]   (default 3; the median wall time is printed)
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
bin=target/release/gcs-planner
[ -x "$bin" ] || cargo build --release --quiet
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 benches/make_grid.py "$dir" --remove-fraction 0 2>/dev/null
python3 benches/make_grid.py "$dir" 2>/dev/null
echo "| problem | regions | edges | conic vars / rows | cost | relaxation | total [s] (median of $reps) | relaxation [s] | rounding [s] | peak RSS [MiB] |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for f in "$dir"/full_grid_25.json "$dir"/full_grid_100.json "$dir"/full_grid_400.json "$dir"/grid_25.json "$dir"/grid_100.json "$dir"/grid_400.json; do
  rss=0
  totals=()
  for _ in $(seq "$reps"); do
    out="$dir/out.json"
    /usr/bin/time -f "%M" -o "$dir/rss" "$bin" plan "$f" --out "$out" >/dev/null 2>"$dir/err" || true
    r=$(cat "$dir/rss"); [ "$r" -gt "$rss" ] && rss=$r
    totals+=("$(python3 -c "import json;print(json.load(open('$out'))['timing_s']['total'])")")
  done
  python3 - "$f" "$out" "$rss" "${totals[@]}" <<'PY'
import json, statistics, sys
prob, out, rss = sys.argv[1], json.load(open(sys.argv[2])), int(sys.argv[3])
totals = [float(t) for t in sys.argv[4:]]
p = json.load(open(prob))
regions = sum(len(s["regions"]) for s in p["subgraphs"])
s, t = out["stats"], out["timing_s"]
name = prob.rsplit("/", 1)[-1][:-5]
print(f"| {name} | {regions} | {s['edges']} | {s['conic_vars']} / {s['conic_rows']} | {out['cost']:.4f} | "
      f"{out['relaxation_cost']:.4f} | {statistics.median(totals):.4f} | {t['relaxation']:.4f} | "
      f"{t['rounding']:.4f} | {rss / 1024:.0f} |")
PY
done
