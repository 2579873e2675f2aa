#!/usr/bin/env bash
# The hostile-input suite: generates broken meshes and scenes of every format and feature
# (truncations, byte flips, huge counts, non-finite and huge values, offsets near 2^64, deep
# nesting, shared subtrees, outputs equal to inputs) and runs svolod on each under a time and an
# address-space limit, asserting the contract:
#   - exit 0, 2 or 3: never a signal, never the time limit, never 1;
#   - on exit 2, exactly one line on stderr, naming the input;
#   - no temporary left in the output directory, and no output unless the exit is 0;
#   - on exit 0, an output that `svolod inspect --verify` accepts.
#   run_hostile.sh SVOLOD WORK_DIR [SHARED_DATA [PART]]
# PART is all (the default), mutations (truncations and byte flips of every format), values
# (non-finite values, counts, indices, offsets, nesting, subtrees) or commands (scenes, command
# line values, sizes, outputs), so that ctest runs the parts side by side. Prints one line per
# failed case and a closing "N passed, N failed"; exits 1 on any failure.
set -uo pipefail
svolod=${1:?usage: run_hostile.sh SVOLOD WORK_DIR [SHARED_DATA]}
work=${2:?usage: run_hostile.sh SVOLOD WORK_DIR [SHARED_DATA]}
data=${3:-}
part=${4:-all}
want() { [ "$part" = all ] || [ "$part" = "$1" ]; }
limit_s=${SVOLOD_HOSTILE_SECONDS:-60}
limit_kb=${SVOLOD_HOSTILE_KB:-12582912}  # 12 GiB of address space

rm -rf "$work"
mkdir -p "$work/in" "$work/out"
passed=0
failed=0

fail() {
  echo "hostile: FAILED $1: $2"
  failed=$((failed + 1))
}

# run_case NAME INPUT ARGS...: runs `svolod ARGS` (the output, if any, under $work/out) and
# checks the contract for INPUT; with EXPECT set, the exit code must also be that.
run_case() {
  local name=$1 input=$2
  shift 2
  rm -rf "$work/out" && mkdir -p "$work/out"
  local err="$work/err.txt"
  (ulimit -v "$limit_kb" && exec timeout -s KILL "$limit_s" "$svolod" "$@") \
    >/dev/null 2>"$err" </dev/null
  local rc=$?
  local ok=1
  if [ -n "${EXPECT:-}" ] && [ "$rc" -ne "$EXPECT" ]; then
    fail "$name" "exit $rc, expected $EXPECT: $(head -c 300 "$err" | tr '\n' '|')"
    return
  fi
  case $rc in
    0 | 3) ;;
    2)
      if [ "$(wc -l <"$err")" -ne 1 ]; then
        fail "$name" "exit 2 with $(wc -l <"$err") lines: $(head -c 300 "$err" | tr '\n' '|')"
        ok=0
      elif ! grep -qF -- "$(basename -- "$input")" "$err"; then
        fail "$name" "exit 2 without naming $(basename -- "$input"): $(head -c 300 "$err")"
        ok=0
      fi
      ;;
    137) fail "$name" "killed: past ${limit_s} s, or out of memory"; ok=0 ;;
    *) fail "$name" "exit $rc: $(head -c 300 "$err" | tr '\n' '|')"; ok=0 ;;
  esac
  if find "$work/out" -name '.*tmp*' -o -name '.*staged*' | grep -q .; then
    fail "$name" "left a temporary: $(find "$work/out" -name '.*tmp*' -o -name '.*staged*' | head -1)"
    ok=0
  fi
  if [ "$rc" -ne 0 ] && find "$work/out" -type f | grep -q .; then
    fail "$name" "exit $rc left an output: $(find "$work/out" -type f | head -1)"
    ok=0
  fi
  if [ "$rc" -eq 0 ]; then
    for svo in "$work"/out/*.svo; do
      [ -e "$svo" ] || continue
      "$svolod" inspect --verify "$svo" >/dev/null 2>&1 || {
        fail "$name" "exit 0 with an output that does not verify"
        ok=0
      }
    done
  fi
  [ "$ok" -eq 1 ] && passed=$((passed + 1))
}

bake() {  # bake NAME FILE: the mesh at --vres 32
  run_case "$1" "$2" bake "$2" -o "$work/out/o.svo" --vres 32
}

# --- the seeds: one small valid file per format ------------------------------------------------
in=$work/in
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 4/2 3/3 2/1\nf 5/1 6/2 7/3 8/1\nf 1 2 6 5\nf 3 4 8 7\nf 1 5 8 4\nf 2 3 7 6\nt crease 2/1/0 0 1 2.0\n' >"$in/cube.obj"
printf 'ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n' >"$in/cube.ply"
printf 'OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n' >"$in/cube.off"
printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' >"$in/quad.stl"
# A binary PLY: the same cube, little endian (float xyz, uchar count, int indices).
{
  printf 'ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n'
  for v in "0 0 0" "1 0 0" "1 1 0" "0 1 0" "0 0 1" "1 0 1" "1 1 1" "0 1 1"; do
    for c in $v; do
      if [ "$c" = 1 ]; then printf '\x00\x00\x80\x3f'; else printf '\x00\x00\x00\x00'; fi
    done
  done
  for f in "0 3 2 1" "4 5 6 7" "0 1 5 4" "2 3 7 6" "0 4 7 3" "1 2 6 5"; do
    printf '\x04'
    for i in $f; do printf "\\x$(printf %02x "$i")\\x00\\x00\\x00"; done
  done
} >"$in/cube_binary.ply"
printf '%s' '{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "buffers": [{"uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA", "byteLength": 36}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}]}' >"$in/tri.gltf"
seeds=("$in/cube.obj" "$in/cube.ply" "$in/cube_binary.ply" "$in/cube.off" "$in/quad.stl" "$in/tri.gltf")
# Real files, when ../shared/data is there: a Draco mesh and a glTF with its buffer.
if [ -n "$data" ] && [ -d "$data" ]; then
  for f in draco/car.drc draco/bunny_gltf.drc; do
    [ -f "$data/$f" ] && cp "$data/$f" "$in/" && seeds+=("$in/$(basename "$f")")
  done
fi

want mutations && for seed in "${seeds[@]}"; do
  EXPECT=0 bake "valid $(basename "$seed")" "$seed"
done

# --- mutations of every seed: truncations and byte flips ---------------------------------------
want mutations && for seed in "${seeds[@]}"; do
  base=$(basename "$seed")
  ext=${base##*.}
  size=$(stat -c %s "$seed")
  for percent in 0 50 90; do
    f="$in/cut${percent}_${base%.*}.$ext"
    head -c $((size * percent / 100)) "$seed" >"$f"
    bake "truncated to $percent% $base" "$f"
  done
  for k in 1 3 5 7; do
    f="$in/flip${k}_${base%.*}.$ext"
    cp "$seed" "$f"
    offset=$(((size * k * 37 / 300) % size))
    byte=$(od -An -tu1 -j "$offset" -N1 "$f" | tr -d ' ')
    printf "\\x$(printf %02x $(((byte ^ (1 << (k % 8))) & 255)))" |
      dd of="$f" bs=1 seek="$offset" conv=notrunc status=none
    bake "byte $offset flipped in $base" "$f"
  done
done

# --- values and counts ---------------------------------------------------------------------------
mutate() {  # mutate NAME SEED SED-EXPRESSION
  local f="$in/$1"
  sed -e "$3" "$2" >"$f"
  bake "$1" "$f"
}
if want values; then
  for v in inf nan 1e19 1e30 3e38 -3e38 x; do
    mutate "value_${v}.obj" "$in/cube.obj" "2s/.*/v $v 0 0/"
    mutate "value_${v}.ply" "$in/cube.ply" "12s/.*/$v 0 0/"
    mutate "value_${v}.off" "$in/cube.off" "4s/.*/$v 0 0/"
    mutate "value_${v}.stl" "$in/quad.stl" "5s/.*/vertex $v 0 0/"
  done
  for n in 4294967295 -1 2147483647 100000000 0; do
    mutate "count_v${n}.ply" "$in/cube.ply" "s/element vertex 8/element vertex $n/"
    mutate "count_f${n}.ply" "$in/cube.ply" "s/element face 6/element face $n/"
    mutate "count_${n}.off" "$in/cube.off" "2s/.*/8 $n 0/"
    mutate "crease_${n}.obj" "$in/cube.obj" "s|t crease 2/1/0 0 1 2.0|t crease $n/1/0 0 1 2.0|"
  done
  for i in 9 -1 8 1000000; do
    mutate "index_${i}.ply" "$in/cube.ply" "\$s/.*/4 1 2 6 $i/"
    mutate "index_${i}.off" "$in/cube.off" "\$s/.*/4 1 2 6 $i/"
    mutate "index_${i}.obj" "$in/cube.obj" "s/^f 2 3 7 6$/f 2 3 7 $i/"
  done
  mutate "degenerate.ply" "$in/cube.ply" '$s/.*/4 1 2 2 5/'
  mutate "noelement.ply" "$in/cube.ply" '/^element/d'
  mutate "unterminated.ply" "$in/cube.ply" '/end_header/d'
  mutate "keyword.ply" "$in/cube.ply" 's/^property float z/proxerty float z/'
  for offset in 18446744073508225024 18446744073709551608 4294967296; do
    mutate "offset_${offset}.gltf" "$in/tri.gltf" "s/\"byteOffset\": 0/\"byteOffset\": $offset/"
  done
  for count in 4611686018427387905 16777216 0; do
    mutate "count_${count}.gltf" "$in/tri.gltf" "s/\"count\": 3/\"count\": $count/"
  done
  # Draco streams (version 2.2) whose counts ask for tables far beyond the file: edgebreaker
  # (traversal 0, 2^27-1 vertices and faces) and sequential (2^28-1 faces and points).
  { printf 'DRACO\x02\x02\x01\x01\x00\x00\x00\xff\xff\xff\x3f\xff\xff\xff\x3f\x01\xff\xff\xff\x3f\x00'
    head -c 270 /dev/zero; } >"$in/counts_edgebreaker.drc"
  EXPECT=2 bake "counts_edgebreaker.drc" "$in/counts_edgebreaker.drc"
  { printf 'DRACO\x02\x02\x01\x00\x00\x00\xff\xff\xff\x7f\xff\xff\xff\x7f\x00'
    head -c 270 /dev/zero; } >"$in/counts_sequential.drc"
  EXPECT=2 bake "counts_sequential.drc" "$in/counts_sequential.drc"
  deep=$(printf '%*s' 50000 '' | tr ' ' '[')$(printf '%*s' 50000 '' | tr ' ' ']')
  mutate "deep.gltf" "$in/tri.gltf" "s/\"asset\"/\"extras\": $deep, \"asset\"/"
  shared='[{"mesh": 0, "children": [1, 1]}'
  for i in $(seq 1 39); do shared+=", {\"mesh\": 0, \"children\": [$((i + 1)), $((i + 1))]}"; done
  shared+=', {"mesh": 0}]'
  mutate "shared.gltf" "$in/tri.gltf" "s/\"nodes\": \[{\"mesh\": 0}\]/\"nodes\": $shared/"
  mutate "cycle.gltf" "$in/tri.gltf" 's/"nodes": \[{"mesh": 0}\]/"nodes": [{"mesh": 0, "children": [0]}]/'
  mutate "scale0.gltf" "$in/tri.gltf" 's/"nodes": \[{"mesh": 0}\]/"nodes": [{"mesh": 0, "scale": [0, 0, 0]}]/'
  # One face of 10,000 vertices, subdivided.
  {
    for i in $(seq 0 9999); do echo "v $((i % 100)) $((i / 100)) 0"; done
    printf 'f'
    for i in $(seq 1 100); do printf ' %d' "$i"; done
    for i in $(seq 200 -1 101); do printf ' %d' "$((i + 9800))"; done
    echo
  } >"$in/bigface.obj"
  run_case "a face of 200 vertices, subdivided" "$in/bigface.obj" bake "$in/bigface.obj" \
    -o "$work/out/o.svo" --vres 32 --subdiv 1
fi

# --- scenes ----------------------------------------------------------------------------------------
scene() {  # scene NAME NODE-JSON [render options]
  local f="$in/$1"
  shift
  local node=$1
  shift
  printf '{"svolod_scene": 1, "meshes": [{"name": "m", "path": "cube.obj"}], "nodes": [{"name": "n", "mesh": "m"%s}]}\n' "$node" >"$f"
  run_case "scene $(basename "$f")" "$f" render "$f" -o "$work/out/o.exr" --spp 1 --width 8 \
    --height 8 --cache "$work/cache" "$@"
}
if want commands; then
  scene translate.json ', "translate": [1e30, 0, 0]'
  scene scale.json ', "scale": [1e20, 1, 1]'
  scene scale0.json ', "scale": [0, 1, 1]'
  scene nan.json ', "translate": [NaN, 0, 0]'
  scene ok.json ''
  for camera in nan,0,5,0,0,0,0,1,0,40 0,0,5,0,0,5,0,1,0,40 0,0,5,0,0,0,0,0,0,40 0,0,5,0,0,0,0,1,0,inf; do
    run_case "render --camera $camera" "--camera" render "$in/cube.obj" -o "$work/out/o.exr" \
      --spp 1 --camera "$camera"
  done
  # Each with a word its one-line error must hold.
  for option in "image:--width 100000 --height 100000" "--spp:--spp 2147483647" \
    "--env-color:--env-color nan,1,1" "--sun:--sun 0,0,0,1,1,1" "aperture:--aperture 1e30"; do
    # shellcheck disable=SC2086
    run_case "render ${option#*:}" "${option%%:*}" render "$in/cube.obj" -o "$work/out/o.exr" \
      ${option#*:}
  done
  for vres in 16384 65536 1000000; do
    run_case "bake --vres $vres" "vres" bake "$in/cube.obj" -o "$work/out/o.svo" --vres "$vres"
  done

  # --- the bake cache's maintenance on what is not a cache --------------------------------------
  EXPECT=2 run_case "cache clean of a missing directory" "nocache" cache clean --cache "$in/nocache"
  EXPECT=2 run_case "cache clean of a file" "cube.obj" cache clean --cache "$in/cube.obj"
  EXPECT=2 run_case "cache clean --max-bytes -1" "max-bytes" cache clean --cache "$work/out" --max-bytes -1

  # --- the low-poly and the bench on what they cannot use ------------------------------------
  EXPECT=2 run_case "lowpoly of a missing mesh" "nomesh.obj" lowpoly "$in/nomesh.obj" -o "$work/out/l.obj" --ratio 0.5
  printf 'garbage\n' >"$in/garbage.obj"
  EXPECT=2 run_case "lowpoly of a mesh without faces" "garbage.obj" lowpoly "$in/garbage.obj" -o "$work/out/l.obj" --ratio 0.5
  EXPECT=2 run_case "lowpoly onto its input" "cube.obj" lowpoly "$in/cube.obj" -o "$in/cube.obj" --ratio 0.5
  EXPECT=2 run_case "bench of a missing mesh" "nomesh.obj" bench --out "$work/out/b" "$in/nomesh.obj"
  EXPECT=2 run_case "bench --out a file" "cube.obj" bench --out "$in/cube.obj" "$in/cube.obj"

  # --- outputs that are inputs --------------------------------------------------------------------
  cp "$in/cube.obj" "$work/out/m.obj"
  (ulimit -v "$limit_kb" && timeout -s KILL "$limit_s" "$svolod" bake "$work/out/m.obj" -o "$work/out/m.obj" --vres 8) \
    >/dev/null 2>"$work/err.txt"
  if [ $? -ne 2 ] || ! cmp -s "$in/cube.obj" "$work/out/m.obj"; then
    fail "bake -o onto its input" "not refused, or the input changed"
  else
    passed=$((passed + 1))
  fi
fi

echo "hostile: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
