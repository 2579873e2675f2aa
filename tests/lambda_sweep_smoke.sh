#!/usr/bin/env bash
# The lambda sweep end to end on a scene of its own (SCENE=), small and fast: a creased rounded
# box, lambda 0 against lambda 1. Checks that the table has both rows, that lambda 1 replaced the
# box by an SVO that takes less geometry memory, that its RMSE and LOD error are numbers within
# [0, 0.5], and that the charts exist when gnuplot does. Usage: lambda_sweep_smoke.sh BIN_DIR OUT
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1 out=$2
rm -rf "$out" && mkdir -p "$out"
cat >"$out/box.json" <<JSON
{"svolod_scene": 1,
 "camera": {"eye": [3, 2, 4], "target": [0, 0, 0], "up": [0, 1, 0], "fov": 40},
 "meshes": [{"name": "box", "path": "$root/pipeline_examples/assets/rounded_box.obj", "subdiv": 6}],
 "nodes": [{"name": "box", "mesh": "box"}]}
JSON
BIN="$bin" SCENE="$out/box.json" OUT="$out/sweep" LAMBDAS=1 WIDTH=64 HEIGHT=48 SPP=4 \
  bash "$root/pipeline_examples/lambda_sweep.sh" >"$out/log.txt"
tsv="$out/sweep/table.tsv"
[ "$(wc -l <"$tsv")" -eq 3 ] || { echo "table.tsv: expected a header and two rows"; cat "$tsv"; exit 1; }
awk -F'\t' 'NR == 2 { geo0 = $4 }
  NR == 3 {
    if ($2 < 1 || $3 < 1) { print "lambda 1 replaced nothing: groups " $2 ", triangles " $3; exit 1 }
    if (!($4 < geo0)) { print "lambda 1 geometry " $4 " MiB is not below lambda 0 " geo0; exit 1 }
    if (!($10 >= 0 && $10 <= 0.5 && $11 >= 0 && $11 <= 0.5)) { print "RMSE " $10 ", LOD " $11; exit 1 }
  }' "$tsv"
if command -v gnuplot >/dev/null; then
  for c in rmse_vs_memory rmse_vs_time; do
    [ -s "$out/sweep/$c.png" ] || { echo "missing chart $c.png"; exit 1; }
  done
fi
grep -q "^| 1 | 1 |" "$out/sweep/table.md" || { echo "table.md lacks the lambda 1 row"; exit 1; }
echo "lambda sweep smoke: ok"
