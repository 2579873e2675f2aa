#!/usr/bin/env bash
# The README's main job: write the built-in procedural city (no downloads), then render it with
# `svolod render` at lambda 0 (everything as triangles: the ground truth) and at lambda 1 (the
# groups that Eq. (1)-(2) select are baked lazily into SVOs through the bake cache, the rest
# stays triangles), and compare the two. A second run finds every group in the cache.
# Needs a build (tools/scripts/setup.sh). Options (environment):
#   SVOLOD_OUT=dir (default out/)  WIDTH=640 HEIGHT=360 SPP=16  LAMBDA=1
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$root/build/bin"
out="${SVOLOD_OUT:-$root/out}"
width="${WIDTH:-640}" height="${HEIGHT:-360}" spp="${SPP:-16}" lambda="${LAMBDA:-1}"
mkdir -p "$out"

"$bin/svolod" example-city "$out/city"
common=(--width "$width" --height "$height" --spp "$spp" --cache "$out/cache")
echo "rendering lambda 0 (ground truth, all triangles) ..."
"$bin/svolod" render "$out/city/city.json" -o "$out/city_lambda0.exr" --lambda 0 "${common[@]}" \
  --stats-json "$out/city_lambda0.stats.json" | tee "$out/city_lambda0.log"
echo "rendering lambda $lambda (LOD groups baked into SVOs) ..."
"$bin/svolod" render "$out/city/city.json" -o "$out/city_lambda$lambda.exr" --lambda "$lambda" \
  "${common[@]}" --show-groups "$out/city_groups.png" --stats-json "$out/city_lambda$lambda.stats.json" |
  tee "$out/city_lambda$lambda.log"
# The noise floor: the ground truth again with other random numbers. LOD error shows as the part
# of the RMSE above it.
"$bin/svolod" render "$out/city/city.json" -o "$out/city_lambda0_seed1.exr" --lambda 0 \
  "${common[@]}" --seed 1 >/dev/null
"$bin/svolod" compare "$out/city_lambda$lambda.exr" "$out/city_lambda0.exr" \
  --diff "$out/city_difference.png" --json >"$out/city_compare.json"
"$bin/svolod" compare "$out/city_lambda0_seed1.exr" "$out/city_lambda0.exr" --json \
  >"$out/city_noise_floor.json"
# Against the seed-1 ground truth, whose noise is independent of the LOD render's (the same seed
# correlates them), so that the floor comes out in quadrature: the LOD's own error.
"$bin/svolod" compare "$out/city_lambda$lambda.exr" "$out/city_lambda0_seed1.exr" --json \
  >"$out/city_compare_independent.json"

summary() { grep -E '^(memory|rendered)' "$1" | sed 's/^/      /'; }
rmse() { sed -n 's/.*"rmse":\([0-9.e+-]*\).*/\1/p' "$1"; }

echo
echo "main job done:"
echo "  scene               $out/city/city.json"
echo "  lambda 0            $out/city_lambda0.png"
summary "$out/city_lambda0.log"
echo "  lambda $lambda            $out/city_lambda$lambda.png"
summary "$out/city_lambda$lambda.log"
echo "  LOD groups          $out/city_groups.png (each SVO in its own colour, triangles grey)"
echo "  difference          $out/city_difference.png"
lod_error=$(awk -v e="$(rmse "$out/city_compare_independent.json")" \
  -v n="$(rmse "$out/city_noise_floor.json")" 'BEGIN { d = e * e - n * n; printf "%.4f", (d > 0 ? sqrt(d) : 0) }')
echo "  LOD error           $lod_error (RMSE $(rmse "$out/city_compare_independent.json") against lambda 0 of other random numbers, noise floor at $spp spp $(rmse "$out/city_noise_floor.json") taken out)"
echo "  bake cache          $out/cache (run again: every group is a cache hit)"
