#!/usr/bin/env bash
# `svolod bench --quick` as the test command runs it: the report is written and its figures hold
# what they must. Every asset and size has the four methods; the full mesh's LOD error is 0 over
# a positive noise floor; every error is finite and not negative; each row covers some of the
# image but not all of it (an all-black or empty render fails here); the low-poly lands within
# 10% (at least 1.5 KB) under the memory it was given; at 64 px the 1% low-poly of the smooth
# blob is worse than the low-poly of the LOD's memory; report.md holds the verdict table, the
# paper's Tables 1 and 2 and Figure 5, and the stability suite with every criterion holding.
#   bench_quick.sh SVOLOD WORK_DIR
set -euo pipefail
svolod=${1:?usage: bench_quick.sh SVOLOD WORK_DIR}
work=${2:?usage: bench_quick.sh SVOLOD WORK_DIR}
rm -rf "$work"
"$svolod" bench --quick --out "$work" >/dev/null
csv="$work/results.csv"
head -1 "$csv" | grep -q '^asset,size_px,method,memory_bytes,lod_error,lod_error_object,rmse,noise_floor,render_s,bake_s' ||
  { echo "bench_quick: results.csv lacks the required columns"; exit 1; }
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  function v(name) { return $col[name] }
  {
    key = v("asset") "/" v("size_px"); methods[key] = methods[key] " " v("method")
    e = v("lod_error") + 0; eo = v("lod_error_object") + 0
    if (!(e >= 0 && eo >= 0 && e < 1 && eo < 1)) { print "bad error in " $0; bad = 1 }
    side = 2 * v("size_px"); px = v("object_pixels") + 0
    if (!(px > 0 && px < side * side)) { print "no object or no background in " $0; bad = 1 }
    if (v("method") == "full" && (e != 0 || !(v("noise_floor") > 0))) { print "full row " $0; bad = 1 }
    if (v("method") == "lod") { lod[key] = v("memory_bytes"); lod_svo[key] = v("svo_bytes") }
    if (v("method") == "svo_vmf") svo[key] = v("memory_bytes")
    if (v("method") == "lowpoly") { low[key] = v("memory_bytes"); low_err[key] = eo }
    if (v("method") == "lowpoly_r0.01") r01_err[key] = eo
    if (v("method") == "full") full[key] = v("memory_bytes")
  }
  END {
    n = 0
    for (key in methods) {
      ++n
      split("full lod svo_vmf lowpoly", want, " ")
      for (i in want) if (index(methods[key] " ", " " want[i] " ") == 0) { print key " lacks " want[i]; bad = 1 }
      target = lod_svo[key] > 0 ? lod[key] : svo[key]
      if (target > full[key]) target = full[key]
      # Within 10% below the target, or within the resolution of the measurement: what Embree
      # reports for one small mesh varies run to run by about a kilobyte (its allocation blocks),
      # more than 10% of a target of a few kilobytes.
      slack = 0.1 * target; if (slack < 1536) slack = 1536
      if (!(low[key] <= target * 1.001 && low[key] >= target - slack)) {
        print key ": low-poly memory " low[key] " for a target of " target; bad = 1 }
    }
    if (n != 10) { print "expected 5 assets x 2 sizes, got " n; bad = 1 }
    if (!(r01_err["smooth_blob/64"] > low_err["smooth_blob/64"])) {
      print "smooth_blob/64: the 1% low-poly is not worse than the LOD-memory low-poly"; bad = 1 }
    exit bad
  }' "$csv"
[ "$(grep -Ec '^\| [a-z_]+ \| [0-9]+ \| .* \| >?[0-9.]+x \| [0-9.]+x \|' "$work/report.md")" -eq 10 ] ||
  { echo "bench_quick: report.md lacks the verdict rows"; exit 1; }
# The paper's Table 1: the per-voxel sizes of format 2.0 (6 B of geometry, 1, 6 and 12 B of
# vMF, ellipse and Gauss normals, about 1.5 B of links per inner node).
for row in "vmf 1.00" "ellipse 6.00" "gauss 12.00"; do
  set -- $row
  grep -Eq "^\| $1 \| [0-9]+ \| [0-9]+ \| 1\.[0-9]+ \| 6\.00 \| $2 \(" "$work/report.md" ||
    { echo "bench_quick: Table 1 lacks the $1 row of $2 B normals"; exit 1; }
done
# The paper's Table 2: lambda 0 to 5 of the small city; the lambda 0 row has no LOD error, the
# lambda 5 row fewer geometry bytes than lambda 0.
awk -F'|' '/^\| [0-9] \| [0-9]+ \| [0-9.]+ \(/ {
    gsub(/ /, "", $2); geometry[$2] = $4 + 0; lod[$2] = $9 + 0; ++rows }
  END {
    if (rows != 4) { print "bench_quick: Table 2 has " rows " rows, not 4"; exit 1 }
    if (lod[0] != 0) { print "bench_quick: Table 2 lambda 0 has a LOD error"; exit 1 }
    if (!(geometry[5] < geometry[0])) { print "bench_quick: Table 2 lambda 5 saves no geometry"; exit 1 }
  }' "$work/report.md"
# The paper's Figure 5: the low-poly and the three distributions, each mean JSD above the floor
# and at most 1, with its heat map written.
awk -F'|' '/^\| (lowpoly|svo_vmf|svo_ellipse|svo_gauss) \| [0-9.]+ \| [0-9.]+ \|$/ {
    gsub(/ /, "", $2); jsd = $3 + 0; floor = $4 + 0
    if (!(jsd > floor && jsd <= 1)) { print "bench_quick: Figure 5 " $2 " JSD " jsd " floor " floor; exit 1 }
    ++rows }
  END { if (rows != 4) { print "bench_quick: Figure 5 has " rows " rows, not 4"; exit 1 } }' "$work/report.md"
for method in lowpoly svo_vmf svo_ellipse svo_gauss; do
  [ -s "$work/runs/figure5/${method}_jsd.png" ] || { echo "bench_quick: no $method heat map"; exit 1; }
done
# The stability suite: eight failure modes, each criterion holding, Figure 4 written.
[ "$(grep -Ec '^\| [^|]+ \| [^|]+ \| [^|]+ \| yes \|$' "$work/report.md")" -eq 8 ] ||
  { echo "bench_quick: the stability table lacks eight holding rows"; exit 1; }
[ -s "$work/figure4.png" ] && [ -s "$work/stability.csv" ] ||
  { echo "bench_quick: figure4.png or stability.csv missing"; exit 1; }
# Every method's noise floor is its own (two renders of it), so none is 0.
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  !($col["noise_floor"] > 0) { print "bench_quick: no noise floor in " $0; bad = 1 }
  END { exit bad }' "$csv"
echo "bench_quick: results.csv and report.md hold"
