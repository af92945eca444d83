#!/usr/bin/env bash
# Reproduces the thesis's comparisons (von Wrangel, ch. 4.1-4.2) with the bundled CLI:
#   4.1.1  2-D scene: GCS (convex), GCS + TOPP (the GCS path retimed under |v| ≤ 2, |a| ≤ 1), NGCS
#   4.1.2  hierarchical 2-D cases: passage through a subspace, multiple starts and goals
#   4.2    UAV in a building: |a| ≤ 10 m/s², C⁴, with and without a snap regularization
# Each case writes its trajectory, an SVG (scene for 2-D, velocity/acceleration profiles for all)
# into OUT (default target/thesis), and a table of durations and costs goes to stdout.
# Usage: examples/thesis_comparison.sh [OUT]   (reads tests/data/benchmarks)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bench="${GCS_BENCHMARKS:-$here/tests/data/benchmarks}"
out="${1:-$here/target/thesis}"
mkdir -p "$out"
cargo build --release --quiet --manifest-path "$here/Cargo.toml"
bin="$here/target/release/gcs-planner"

field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); v=d.get(sys.argv[2]); print('-' if v is None else (f'{v:.3f}' if isinstance(v,float) else v))" "$1" "$2"; }

printf '| case | method | status | duration [s] | cost | wall [s] | check |\n|---|---|---|---|---|---|---|\n'
run() { # name problem method
  local name="$1" problem="$2" method="$3" t0 t1
  t0=$(date +%s.%N)
  "$bin" plan "$problem" --out "$out/$name.json" --svg "$out/$name.svg" >/dev/null 2>"$out/$name.err" || true
  t1=$(date +%s.%N)
  local check
  check=$(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); c=d.get('check'); print('-' if not c else ('pass' if c['passed'] else 'FAIL'))" "$out/$name.json")
  printf '| %s | %s | %s | %s | %s | %.2f | %s |\n' "$name" "$method" "$(field "$out/$name.json" status)" \
    "$(field "$out/$name.json" duration)" "$(field "$out/$name.json" cost)" "$(echo "$t1 - $t0" | bc)" "$check"
}

run 2d_gcs "$bench/2d_gcs.json" "GCS (convex)"
if "$bin" retime "$bench/2d_gcs.json" "$out/2d_gcs.json" --max-acceleration 1 --out "$out/2d_gcs_topp.json" >"$out/2d_gcs_topp.txt" 2>&1; then
  printf '| 2d_gcs_topp | GCS + TOPP-RA | retimed | %s | - | - | %s |\n' "$(field "$out/2d_gcs_topp.json" duration)" \
    "$(python3 -c "import json,sys; print('pass' if json.load(open(sys.argv[1]))['check']['passed'] else 'FAIL')" "$out/2d_gcs_topp.json")"
else
  printf '| 2d_gcs_topp | GCS + TOPP-RA | failed: %s | | | | |\n' "$(head -1 "$out/2d_gcs_topp.txt")"
fi
run 2d_ngcs "$bench/2d_ngcs.json" "NGCS"
run 2d_passage "$bench/2d_passage.json" "NGCS, passage subspace"
run 2d_multi "$bench/2d_multi.json" "NGCS, multi start/goal"
run uav_gcs "$bench/uav_gcs.json" "GCS (convex)"
run uav_ngcs "$bench/uav_ngcs.json" "NGCS, C4, a <= 10 m/s²"
run uav_minsnap "$bench/uav_minsnap.json" "NGCS + snap regularization"
echo
echo "Thesis / Drake on the 2-D scene: NGCS 12.60 s < GCS + toppra 16.75 s; GCS alone (5.40 s) violates the acceleration bound."
echo "Files in $out"
