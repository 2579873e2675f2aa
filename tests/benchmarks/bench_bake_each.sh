#!/usr/bin/env bash
# bench_bake with every case in a process of its own, as a farm runs one bake per job. In one
# process a case's peak memory depends on what the cases before it left resident (up to 2 MB on
# the bunny at vres 64, whose budget is 8 MB); alone it does not. Prints one line per case and
# writes the JSON of each to OUT (default out/bench_bake_each).
# Usage: bash tests/benchmarks/bench_bake_each.sh [REGEX]   (cases to run; default all)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
bench="$root/build/bin/bench_bake"
out="${OUT:-$root/out/bench_bake_each}"
mkdir -p "$out"
"$bench" --benchmark_list_tests --benchmark_filter="${1:-.}" | while read -r name; do
  file="$out/$(echo "$name" | tr '/:' '__').json"
  "$bench" --benchmark_filter="^${name}\$" --benchmark_format=json >"$file" 2>/dev/null
  python3 - "$file" <<'PY'
import json, sys
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    name = b["name"].replace("/iterations:1/real_time", "")
    if "sampled_over_raw" in b:
        print(f"{name:28s} sampling / raw Embree {b['sampled_over_raw']:.2f}")
    else:
        print(f"{name:28s} {b['real_time']:6.2f} s  peak / budget {b['peak_over_budget']:.2f}"
              f"  ({b['peak_rss_MiB'] - b['start_MiB']:.1f} / {b['budget_MiB']:.1f} MiB)"
              f"  {b['B_per_voxel']:.2f} B/voxel")
PY
done
