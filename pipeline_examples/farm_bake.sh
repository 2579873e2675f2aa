#!/usr/bin/env bash
# A farm bake of the example city, as a pipeline TD would run it: plan the LOD groups a render of
# one view needs, bake them as farm jobs into a store, check the plan, and render from the store
# (every group found, none baked). With ENGINE=slurm the jobs go to the Slurm cluster that
# SLURM_CONF (or /etc/slurm) names, on a file system its nodes share; the default runs them here.
# Needs a build (tools/scripts/setup.sh). Options (environment):
#   SVOLOD_OUT=dir (default out/farm)  ENGINE=local|slurm  WIDTH=640 HEIGHT=360  LAMBDA=1
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
svolod="$root/build/bin/svolod"
out=$(realpath -m "${SVOLOD_OUT:-$root/out/farm}")
engine="${ENGINE:-local}"
view=(--width "${WIDTH:-640}" --height "${HEIGHT:-360}" --lambda "${LAMBDA:-1}")
mkdir -p "$out"

"$svolod" example-city "$out/city"
"$svolod" farm plan "$out/city/city.json" --out "$out/plan" --store "$out/store" "${view[@]}"
if [ "$engine" = slurm ]; then
  "$svolod" farm submit "$out/plan" --engine slurm --wait
else
  "$svolod" farm submit "$out/plan" --engine local
fi
"$svolod" farm status "$out/plan"
"$svolod" render "$out/city/city.json" -o "$out/city.exr" "${view[@]}" --spp 4 --cache "$out/store" |
  tee "$out/render.log"
if ! grep -q '; 0 baked, ' "$out/render.log"; then
  echo "farm_bake: the render baked groups the farm should have baked" >&2
  exit 1
fi
echo "farm bake done: plan $out/plan, store $out/store, image $out/city.png"
