#!/usr/bin/env bash
# The lambda sweep benchmark of the scene issue, laid out like the paper's Table 2: the example
# city (or SCENE) rendered at lambda 0 (ground truth, all triangles) and at each lambda, each against
# lambda 0: RMSE (sRGB, svolod compare), memory for geometry and for materials, bake time (cold
# cache) and render time, measured side by side in one run. Writes table.md, table.tsv and two
# gnuplot charts (RMSE against memory, RMSE against render time) into the output directory.
# Needs a build (tools/scripts/setup.sh) and gnuplot for the charts.
# Options (environment): OUT=dir (default out/lambda_sweep) LAMBDAS="1 3 5" SPP=256 WIDTH=640
#   HEIGHT=360 REPEAT=1 (renders per lambda; the fastest counts, these machines are noisy)
#   SCENE=file.json|.gltf|.glb (default: the example city, written into OUT/city)
#   BIN=dir of the svolod executable (default: build/bin).
# For the example city the defaults are the README main job's view at 256 spp, where the noise
# floor (about 0.020) lies below the issue's RMSE target of 0.03; at 64 spp it is 0.035 and the
# RMSE measures noise. About 12 minutes on 2 cores. Another scene has its own floor: the table
# prints it.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="${BIN:-$root/build/bin}"
out="${OUT:-$root/out/lambda_sweep}"
lambdas="${LAMBDAS:-1 3 5}" spp="${SPP:-256}" width="${WIDTH:-640}" height="${HEIGHT:-360}"
repeat="${REPEAT:-1}"
mkdir -p "$out"
rm -rf "$out/cache"  # cold: bake times are part of the table

# One scalar of a stats JSON by its dotted path (the JSON is printed with two-space indents).
json_get() {
  awk -v want="$2" '{
    match($0, /^ */); depth = RLENGTH / 2
    if (match($0, /"[^"]+": /)) {
      key = substr($0, RSTART + 1, RLENGTH - 4); path[depth] = key; p = path[1]
      for (i = 2; i <= depth; i++) p = p "." path[i]
      if (p == want) { v = substr($0, RSTART + RLENGTH); sub(/,$/, "", v); print v; exit }
    }
  }' "$1"
}

if [ -n "${SCENE:-}" ]; then
  scene="$SCENE" title=$(basename "$SCENE" | tr -d '"\\')  # quoted in gnuplot's titles
else
  "$bin/svolod" example-city "$out/city" >/dev/null
  scene="$out/city/city.json" title="Example city"
fi
common=(--width "$width" --height "$height" --spp "$spp" --cache "$out/cache")

render_once() {  # lambda, name, k: run k of that lambda (run 0 bakes, on a cold cache)
  "$bin/svolod" render "$scene" -o "$out/$2.exr" --lambda "$1" "${common[@]}" \
    --stats-json "$out/$2.run$3.json" >/dev/null
}
best_render_s() {  # name: the fastest of its runs
  local best="" t
  for ((k = 0; k < repeat; ++k)); do
    t=$(json_get "$out/$1.run$k.json" time.render_s)
    if [ -z "$best" ] || awk -v a="$t" -v b="$best" 'BEGIN { exit !(a < b) }'; then best=$t; fi
  done
  cp "$out/$1.run0.json" "$out/$1.json"  # memory, groups and the cold bake time
  echo "$best" >"$out/$1.render_s"
}
# Round by round, every lambda once per round, so that the machine's slow drifts (these VMs
# vary by 10-20% over minutes) fall on all of them alike, not on whichever ran last.
for ((k = 0; k < repeat; ++k)); do
  render_once 0 lambda0 "$k"
  for l in $lambdas; do render_once "$l" "lambda$l" "$k"; done
done
best_render_s lambda0
for l in $lambdas; do best_render_s "lambda$l"; done
"$bin/svolod" render "$scene" -o "$out/lambda0_seed1.exr" --lambda 0 "${common[@]}" --seed 1 \
  >/dev/null
noise=$("$bin/svolod" compare "$out/lambda0_seed1.exr" "$out/lambda0.exr" --json |
  sed -n 's/.*"rmse":\([0-9.e+-]*\).*/\1/p')

mib() { awk -v b="$1" 'BEGIN { printf "%.1f", b / 1048576 }'; }
tsv="$out/table.tsv"
printf "lambda\tgroups\ttriangles_replaced\tgeometry_MiB\tgeometry_pct\tmaterial_MiB\tbake_s\trender_s\trender_ratio\trmse\tlod_rmse\n" >"$tsv"
geometry0=$(($(json_get "$out/lambda0.json" memory.triangle_bytes) + $(json_get "$out/lambda0.json" memory.svo_bytes)))
render0=$(cat "$out/lambda0.render_s")
row() {  # lambda name
  local j="$out/$2.json" geometry rmse independent
  geometry=$(($(json_get "$j" memory.triangle_bytes) + $(json_get "$j" memory.svo_bytes)))
  rmse=0 independent=0
  if [ "$2" != lambda0 ]; then
    rmse=$("$bin/svolod" compare "$out/$2.exr" "$out/lambda0.exr" --diff "$out/$2_difference.png" \
      --json | sed -n 's/.*"rmse":\([0-9.e+-]*\).*/\1/p')
    # Against the lambda 0 render of other random numbers, whose noise is independent of this
    # one's (the same seed correlates them), for the LOD error with the noise taken out below.
    independent=$("$bin/svolod" compare "$out/$2.exr" "$out/lambda0_seed1.exr" --json |
      sed -n 's/.*"rmse":\([0-9.e+-]*\).*/\1/p')
  fi
  awk -v l="$1" -v g="$(json_get "$j" lod.groups)" -v tr="$(json_get "$j" lod.triangles_replaced)" \
    -v geo="$geometry" -v geo0="$geometry0" -v mat="$(json_get "$j" memory.material_bytes)" \
    -v bake="$(json_get "$j" time.bake_s)" -v r="$(cat "$out/$2.render_s")" -v r0="$render0" \
    -v e="$rmse" -v ei="$independent" -v n="$noise" 'BEGIN {
      # MSE = bias^2 + the two renders noise variances, and noise^2 (lambda 0 against itself,
      # independent seeds) is the latter when both are as noisy: what remains is the LOD error.
      lod = ei * ei - n * n; lod = lod > 0 ? sqrt(lod) : 0
      printf "%s\t%d\t%d\t%.1f\t%.1f\t%.2f\t%.1f\t%.2f\t%.2f\t%.4f\t%.4f\n",
        l, g, tr, geo / 1048576, 100 * geo / geo0, mat / 1048576, bake, r, r / r0, e, lod }' >>"$tsv"
}
row 0 lambda0
for l in $lambdas; do row "$l" "lambda$l"; done

{
  echo "$title, ${width}x${height}, $spp spp, $(nproc) cores; RMSE against lambda 0 (sRGB);"
  echo "noise floor (lambda 0 against itself with other random numbers): $noise."
  echo "LOD error: the RMSE against that other lambda 0 render with the noise floor taken out"
  echo "in quadrature, sqrt(RMSE^2 - floor^2): the error of the LOD itself, not of $spp spp."
  echo
  echo "| lambda | groups | triangles replaced | geometry MiB (% of lambda 0) | materials MiB | bake s | render s (x lambda 0) | RMSE | LOD error |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  tail -n +2 "$tsv" | awk -F'\t' '{ printf "| %s | %s | %s | %s (%s%%) | %s | %s | %s (%s) | %s | %s |\n",
    $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11 }'
} >"$out/table.md"
cat "$out/table.md"

if command -v gnuplot >/dev/null; then
  gnuplot <<GP
set terminal pngcairo size 720,480
set datafile separator "\t"
set key top left
set grid
set output "$out/rmse_vs_memory.png"
set title "$title: image error against geometry memory"
set xlabel "geometry memory (MiB)"; set ylabel "RMSE against lambda 0"
plot "$tsv" every ::1 using 4:10 with linespoints pt 7 title "RMSE", \\
  "" every ::1 using 4:10:(sprintf("lambda %s", stringcolumn(1))) with labels offset 0,1 notitle, \\
  "" every ::1 using 4:11 with linespoints pt 6 title "LOD error (noise removed)", \\
  $noise with lines dashtype 2 title "noise floor ($spp spp)"
set output "$out/rmse_vs_time.png"
set title "$title: image error against render time"
set xlabel "render time (s)"
plot "$tsv" every ::1 using 8:10 with linespoints pt 7 title "RMSE", \\
  "" every ::1 using 8:10:(sprintf("lambda %s", stringcolumn(1))) with labels offset 0,1 notitle, \\
  "" every ::1 using 8:11 with linespoints pt 6 title "LOD error (noise removed)", \\
  $noise with lines dashtype 2 title "noise floor ($spp spp)"
GP
  echo "charts: $out/rmse_vs_memory.png $out/rmse_vs_time.png"
fi
echo "table: $out/table.md ($out/table.tsv)"
