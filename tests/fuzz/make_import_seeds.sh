#!/usr/bin/env bash
# Seed corpora for the importer fuzz targets: OUT/<format>/ gets small valid files (the hostile
# suite's seeds) and the small files of SHARED_DATA (under 64 KiB) of that format.
#   make_import_seeds.sh OUT [SHARED_DATA]
set -euo pipefail
out=${1:?usage: make_import_seeds.sh OUT [SHARED_DATA]}
data=${2:-}
rm -rf "$out"
for f in obj ply off stl gltf drc; do mkdir -p "$out/$f"; done
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3 4/1\nt crease 2/1/0 0 1 2.0\n' >"$out/obj/quad.obj"
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n' >"$out/ply/quad.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n5 0 1 2 3 -1\n' >"$out/ply/strip.ply"
printf 'OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n' >"$out/off/quad.off"
printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' >"$out/stl/tri.stl"
printf '%s' '{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "children": [1]}, {"mesh": 0, "scale": [2, 2, 2]}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "buffers": [{"uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA", "byteLength": 36}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}]}' >"$out/gltf/tri.gltf"
if [ -n "$data" ] && [ -d "$data" ]; then
  for f in obj ply off stl gltf drc; do
    find "$data" -name "*.$f" -size -64k -type f | head -8 | while read -r file; do
      cp "$file" "$out/$f/"
    done
  done
fi
echo "make_import_seeds: $(find "$out" -type f | wc -l) seed files in $out"
